//! A benchmark split across machines: shard `I/N` runs the k-th (case, planner, seed) of
//! the canonical order for every k with `k % N == I − 1`, and writes what it measured as
//! one shard file; [`merge`] checks that N shard files belong together and cover every
//! run once, and writes exactly the files the unsharded benchmark writes (bar the wall
//! times). Any batch engine can run the shards: Ray (the Python package's `sweep`),
//! Slurm job arrays, Kubernetes indexed jobs, or a shell loop.
//!
//! A shard file is JSON. It carries the options that define the runs and a hash of every
//! input file, so shards of another benchmark, or of a scenario edited between shards,
//! are refused rather than merged. Every float is written as its shortest round-trip
//! decimal text (`NaN` and `inf` included), so a merged run is bit for bit the shard's.

use std::path::PathBuf;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::runs::RunRecord;
use crate::sharding::{Envelope, Exact, Shard};
use crate::{BenchError, Benchmark, Options, Progress, Report};

/// What a shard file says it is.
pub const SHARD_FORMAT: &str = "diffbot-bench-shard";
/// The shard file layout's version.
pub const SHARD_VERSION: u32 = 1;

/// The options that define the runs (threads aside), as a shard file records them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Defined {
    scenarios: Vec<String>,
    planners: Vec<String>,
    seeds: Option<[u64; 2]>,
    budget_ms: String,
    time_limit: Option<String>,
    clearance_weight: Option<String>,
    pairs: Option<usize>,
    pair_seed: u64,
    version: String,
}

impl Defined {
    fn of(o: &Options) -> Result<Self, BenchError> {
        let scenarios = o
            .scenarios
            .iter()
            .map(|f| {
                f.to_str()
                    .map(str::to_string)
                    .ok_or_else(|| BenchError::Shard {
                        file: f.clone(),
                        problem: "a shard names its scenarios in UTF-8; this path is not"
                            .to_string(),
                    })
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            scenarios,
            planners: o.planners.iter().map(|p| p.name().to_string()).collect(),
            seeds: o.seeds.clone().map(|r| [*r.start(), *r.end()]),
            budget_ms: o.budget_ms.to_string(),
            time_limit: o.time_limit.map(|t| t.to_string()),
            clearance_weight: o.clearance_weight.map(|w| w.to_string()),
            pairs: o.pairs,
            pair_seed: o.pair_seed,
            version: o.version.clone(),
        })
    }

    /// The options back (one thread per core for the merge's own work).
    fn options(&self) -> Option<Options> {
        let number = |t: &str| t.parse::<f64>().ok();
        let planners = self
            .planners
            .iter()
            .map(|p| planning::Algorithm::from_name(p))
            .collect::<Option<Vec<_>>>()?;
        Some(Options {
            scenarios: self.scenarios.iter().map(PathBuf::from).collect(),
            planners,
            seeds: self.seeds.map(|[a, b]| a..=b),
            budget_ms: number(&self.budget_ms)?,
            jobs: None,
            time_limit: match &self.time_limit {
                Some(t) => Some(number(t)?),
                None => None,
            },
            clearance_weight: match &self.clearance_weight {
                Some(w) => Some(number(w)?),
                None => None,
            },
            pairs: self.pairs,
            pair_seed: self.pair_seed,
            version: self.version.clone(),
        })
    }
}

/// One run as a shard file records it: its place `k` in the canonical order and what it
/// measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Run {
    k: usize,
    solved: bool,
    first_solution_ms: Exact,
    total_ms: Exact,
    length: Exact,
    unsimplified_length: Exact,
    simplification_ms: Exact,
    tree_nodes: usize,
    iterations: usize,
    progress: Vec<(Exact, Exact)>,
    /// Least clearance and grazing share.
    clearance: Option<(Exact, Exact)>,
    /// Turns in place, turns on the way, time ratio.
    shape: Option<(usize, usize, Exact)>,
}

/// A bench shard file.
type ShardFile = Envelope<Defined, Body>;

/// What a bench shard holds besides the envelope.
#[derive(Debug, Serialize, Deserialize)]
struct Body {
    /// The lower bound and connectivity of the cases it owns (case `c` is shard
    /// `c mod N + 1`'s), and the best clearance of every case of the scenarios it owns
    /// (scenario `s` is shard `s mod N + 1`'s): a merge need not bound them again.
    bounds: Vec<(usize, Option<Exact>, bool)>,
    best: Vec<(usize, Option<Exact>)>,
    /// The shard's wall time (s) and threads: what the merged summary's totals add up.
    wall_s: Exact,
    threads: usize,
    runs: Vec<Run>,
}

/// Every input of `bench` with its hash.
fn hashed_inputs(bench: &Benchmark) -> Result<Vec<(String, String)>, BenchError> {
    crate::sharding::hashed_inputs(&bench.inputs()).map_err(wrong)
}

/// A shard problem as the benchmark's error.
fn wrong((file, problem): crate::sharding::Wrong) -> BenchError {
    BenchError::Shard { file, problem }
}

impl Run {
    fn of(k: usize, r: &RunRecord) -> Self {
        Self {
            k,
            solved: r.solved,
            first_solution_ms: Exact(r.first_solution_ms),
            total_ms: Exact(r.total_ms),
            length: Exact(r.length),
            unsimplified_length: Exact(r.unsimplified_length),
            simplification_ms: Exact(r.simplification_ms),
            tree_nodes: r.tree_nodes,
            iterations: r.iterations,
            progress: r
                .progress
                .iter()
                .map(|&(t, c)| (Exact(t), Exact(c)))
                .collect(),
            clearance: r
                .clearance
                .map(|c| (Exact(c.least), Exact(c.grazing_share))),
            shape: r
                .shape
                .map(|s| (s.turns_in_place, s.turns_on_the_way, Exact(s.time_ratio))),
        }
    }

    /// The record of the k-th run, whose (case, planner, seed) the benchmark knows.
    fn record(&self, bench: &Benchmark, work: (usize, planning::Algorithm, u64)) -> RunRecord {
        let (case, planner, seed) = work;
        RunRecord {
            scenario: bench.cases[case].scenario,
            case,
            planner,
            seed,
            solved: self.solved,
            first_solution_ms: self.first_solution_ms.0,
            total_ms: self.total_ms.0,
            length: self.length.0,
            unsimplified_length: self.unsimplified_length.0,
            simplification_ms: self.simplification_ms.0,
            tree_nodes: self.tree_nodes,
            iterations: self.iterations,
            progress: self.progress.iter().map(|(t, c)| (t.0, c.0)).collect(),
            clearance: self.clearance.map(|(least, grazing)| {
                planning::clearance::ClearanceProfile {
                    least: least.0,
                    grazing_share: grazing.0,
                }
            }),
            shape: self
                .shape
                .map(|(inplace, on_the_way, ratio)| planning::shape::PathShape {
                    turns_in_place: inplace,
                    turns_on_the_way: on_the_way,
                    time_ratio: ratio.0,
                }),
        }
    }
}

impl Benchmark {
    /// Runs shard `shard` of the benchmark prepared from `options` (which must be the
    /// options `self` was prepared from, best by [`Benchmark::prepare_shard`]), bounds its
    /// share of the cases, and returns its shard file's bytes.
    ///
    /// # Errors
    /// [`BenchError::Threads`] when the worker threads cannot start;
    /// [`BenchError::Shard`] when an input cannot be read again or named in UTF-8.
    pub fn run_shard(
        &self,
        options: &Options,
        shard: Shard,
        progress: &dyn Progress,
    ) -> Result<Vec<u8>, BenchError> {
        let defined = Defined::of(options)?;
        let inputs = hashed_inputs(self)?;
        let pool = self.pool()?;
        let work: Vec<(usize, _)> = crate::runs::work(self)
            .into_iter()
            .enumerate()
            .filter(|(k, _)| shard.owns(*k))
            .collect();
        let started = Instant::now();
        let items: Vec<_> = work.iter().map(|&(_, w)| w).collect();
        let records = pool.install(|| crate::runs::run_items(self, &items, progress));
        if self.cancelled() {
            return Err(BenchError::Cancelled);
        }
        let mut cases = self.cases.clone();
        let (owns_case, owns_scenario) = (|c: usize| shard.owns(c), |s: usize| shard.owns(s));
        pool.install(|| {
            crate::cases::bound(&self.scenarios, &mut cases, &owns_case, &owns_scenario)
        });
        let bounds = (0..cases.len())
            .filter(|&c| shard.owns(c))
            .map(|c| (c, cases[c].bound.map(Exact), cases[c].connected))
            .collect();
        let best = (0..cases.len())
            .filter(|&c| shard.owns(cases[c].scenario))
            .map(|c| (c, cases[c].best_clearance.map(Exact)))
            .collect();
        let file = ShardFile {
            format: SHARD_FORMAT.to_string(),
            format_version: SHARD_VERSION,
            shard: [shard.index, shard.count],
            options: defined,
            inputs,
            body: Body {
                bounds,
                best,
                wall_s: Exact(started.elapsed().as_secs_f64()),
                threads: pool.current_num_threads(),
                runs: work
                    .iter()
                    .zip(&records)
                    .map(|(&(k, _), r)| Run::of(k, r))
                    .collect(),
            },
        };
        Ok(serde_json::to_vec_pretty(&file).expect("a shard serializes to memory"))
    }
}

/// Merges shard files (`(name, bytes)`, the name for messages): checks that they are
/// the N shards of one benchmark, each once, on the same inputs, and that together they
/// hold every run once; then prepares the benchmark again from their options and writes
/// its files and figures from their runs, as [`Benchmark::run`] would have.
///
/// # Errors
/// [`BenchError::Shard`] naming the file and what is wrong; the errors of
/// [`Benchmark::prepare`] when the scenarios no longer load.
pub fn merge(files: &[(PathBuf, Vec<u8>)]) -> Result<(Benchmark, Report), BenchError> {
    let shards: Vec<(&PathBuf, ShardFile)> =
        crate::sharding::parse_all(files, SHARD_FORMAT, SHARD_VERSION).map_err(wrong)?;
    let (first_file, first) = (shards[0].0, &shards[0].1);
    let options = first.options.options().ok_or_else(|| BenchError::Shard {
        file: first_file.clone(),
        problem: "its options do not parse".to_string(),
    })?;
    // A scenario that no longer loads names itself; any other refusal is the shard's.
    let mut bench = Benchmark::prepare_shard(&options).map_err(|e| match e {
        BenchError::Scenario(_) => e,
        other => BenchError::Shard {
            file: first_file.clone(),
            problem: other.to_string(),
        },
    })?;
    let inputs = hashed_inputs(&bench)?;
    if inputs != first.inputs {
        return Err(BenchError::Shard {
            file: first_file.clone(),
            problem: "its inputs are not the files here now (a scenario or map changed since, or a path names another file)".to_string(),
        });
    }
    fill_cases(&mut bench, &shards)?;
    let work = crate::runs::work(&bench);
    let mut slots: Vec<Option<RunRecord>> = vec![None; work.len()];
    for (file, shard) in &shards {
        let owner = Shard {
            index: shard.shard[0],
            count: shard.shard[1],
        };
        for run in &shard.body.runs {
            let problem = if run.k >= work.len() || !owner.owns(run.k) {
                Some(format!("run {} is not shard {owner}'s", run.k))
            } else if slots[run.k].is_some() {
                Some(format!("run {} is there twice", run.k))
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(BenchError::Shard {
                    file: (*file).clone(),
                    problem,
                });
            }
            slots[run.k] = Some(run.record(&bench, work[run.k]));
        }
    }
    if let Some(k) = slots.iter().position(Option::is_none) {
        let owner = k % first.shard[1] + 1;
        return Err(BenchError::Shard {
            file: shards[owner - 1].0.clone(),
            problem: format!("run {k} is missing from shard {owner}/{}", first.shard[1]),
        });
    }
    let runs: Vec<RunRecord> = slots.into_iter().flatten().collect();
    let wall_s = shards.iter().map(|(_, s)| s.body.wall_s.0).sum();
    let threads = shards.iter().map(|(_, s)| s.body.threads).sum();
    let report = bench.report(&runs, wall_s, threads);
    Ok((bench, report))
}

/// The cases' bounds and best clearances from the shards that computed them, each case
/// from exactly one shard.
fn fill_cases(bench: &mut Benchmark, shards: &[(&PathBuf, ShardFile)]) -> Result<(), BenchError> {
    let n = bench.cases.len();
    let (mut bounded, mut bested) = (vec![false; n], vec![false; n]);
    for (file, shard) in shards {
        let wrong = |problem: String| BenchError::Shard {
            file: (*file).clone(),
            problem,
        };
        let owner = Shard {
            index: shard.shard[0],
            count: shard.shard[1],
        };
        for &(c, bound, connected) in &shard.body.bounds {
            if c >= n || !owner.owns(c) || std::mem::replace(&mut bounded[c], true) {
                return Err(wrong(format!("case {c}'s bound is not its to give")));
            }
            (bench.cases[c].bound, bench.cases[c].connected) = (bound.map(|b| b.0), connected);
        }
        for &(c, best) in &shard.body.best {
            let theirs = c < n && owner.owns(bench.cases[c].scenario);
            if !theirs || std::mem::replace(&mut bested[c], true) {
                return Err(wrong(format!(
                    "case {c}'s best clearance is not its to give"
                )));
            }
            bench.cases[c].best_clearance = best.map(|b| b.0);
        }
    }
    if let Some(c) = (0..n).find(|&c| !(bounded[c] && bested[c])) {
        return Err(BenchError::Shard {
            file: shards[0].0.clone(),
            problem: format!("no shard gives case {c}'s bounds"),
        });
    }
    Ok(())
}
