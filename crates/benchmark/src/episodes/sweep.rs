//! The navigation benchmark as a request (what `diffbot episodes` is asked), whole or in
//! shards: episode `k` of scenario `s` is unit `s · count + k` of the canonical order and
//! goes to shard `(s · count + k) mod N + 1`. A shard file records every number of its
//! episodes exactly; [`merge`] joins N of them into the unsharded files, byte for byte
//! (`episodes-timing.csv`, the replans' wall times, aside).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use super::{Episode, MAX_EPISODES, MAX_WALKERS, Results, Setup};
use crate::sharding::{Envelope, Exact, Shard, Wrong};

/// What an episodes shard file says it is.
pub const EPISODES_SHARD_FORMAT: &str = "diffbot-episodes-shard";
/// Its layout's version.
pub const EPISODES_SHARD_VERSION: u32 = 1;

/// What `diffbot episodes` is asked: each field is the flag of the same name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Request {
    /// Scenario files (TOML).
    pub scenarios: Vec<PathBuf>,
    /// Episodes per scenario (seeds 0..count).
    pub count: u64,
    /// People crossing the path in each episode.
    pub walkers: usize,
    /// Worker threads (`None`: one per core); not part of what a shard file defines.
    #[serde(skip)]
    pub jobs: Option<usize>,
    /// Simulator backend, overriding the scenarios' (`"kinematic"`, `"dynamic"`).
    pub sim: Option<String>,
}

/// Why episodes cannot run, or shards cannot merge.
#[derive(Debug, thiserror::Error)]
pub enum EpisodesError {
    /// A count or limit is out of range (the message names the flag).
    #[error("{0}")]
    Range(String),
    /// A scenario file is unusable.
    #[error(transparent)]
    Scenario(#[from] scenario::ScenarioError),
    /// A scenario has no path to drop obstacles on.
    #[error("{}: no path to drop obstacles on", file.display())]
    NoPath {
        /// The scenario file.
        file: PathBuf,
        /// Why.
        #[source]
        source: planning::PlanError,
    },
    /// The worker threads did not start.
    #[error("starting the worker threads")]
    Threads(#[source] rayon::ThreadPoolBuildError),
    /// Stopped before its episodes were done ([`Prepared::with_cancel`]).
    #[error("interrupted")]
    Cancelled,
    /// A shard file that cannot be merged (or an input it could not record).
    #[error("{}: {problem}", file.display())]
    Shard {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

fn wrong((file, problem): Wrong) -> EpisodesError {
    EpisodesError::Shard { file, problem }
}

/// A checked request: its scenarios loaded (navigating) and their paths planned.
#[derive(Debug)]
pub struct Prepared {
    /// The request.
    pub request: Request,
    /// The scenarios, in the order given.
    pub scenarios: Vec<scenario::Scenario>,
    setups: Vec<Setup>,
    cancel: Option<Arc<AtomicBool>>,
}

/// The counts within their ranges (a shard file's as well as the flags').
fn check(r: &Request) -> Result<(), EpisodesError> {
    if !(1..=MAX_EPISODES).contains(&r.count) {
        return Err(EpisodesError::Range(format!(
            "--count must lie in 1..={MAX_EPISODES}, got {}",
            r.count
        )));
    }
    if r.walkers > MAX_WALKERS {
        return Err(EpisodesError::Range(format!(
            "--walkers must be at most {MAX_WALKERS}, got {}",
            r.walkers
        )));
    }
    if let Some(j) = r.jobs
        && !(1..=crate::MAX_JOBS).contains(&j)
    {
        let max = crate::MAX_JOBS;
        return Err(EpisodesError::Range(format!(
            "--jobs must lie in 1..={max}, got {j}"
        )));
    }
    let units = (r.scenarios.len() as u64).saturating_mul(r.count);
    if units > crate::MAX_RUNS as u64 {
        return Err(EpisodesError::Range(format!(
            "{units} episodes, more than the {} a run makes",
            crate::MAX_RUNS
        )));
    }
    Ok(())
}

fn backend(sim: Option<&str>) -> Result<Option<sim::Backend>, EpisodesError> {
    sim.map(|name| {
        sim::Backend::from_name(name).ok_or_else(|| {
            EpisodesError::Range(format!(
                "--sim: {name:?} is no backend (kinematic, dynamic)"
            ))
        })
    })
    .transpose()
}

impl Prepared {
    /// Checks the counts, loads every scenario (navigating) and plans its path.
    ///
    /// # Errors
    /// [`EpisodesError`]: a count out of range, a bad scenario, a scenario without a path.
    pub fn prepare(r: &Request) -> Result<Self, EpisodesError> {
        check(r)?;
        let backend = backend(r.sim.as_deref())?;
        let mut scenarios = Vec::new();
        let mut setups = Vec::new();
        for f in &r.scenarios {
            let s = scenario::Scenario::load_with(f, backend)?.with_navigation();
            let setup =
                Setup::from_scenario(&s, r.walkers).map_err(|source| EpisodesError::NoPath {
                    file: f.clone(),
                    source,
                })?;
            scenarios.push(s);
            setups.push(setup);
        }
        Ok(Self {
            request: r.clone(),
            scenarios,
            setups,
            cancel: None,
        })
    }

    /// Every file the scenarios were read from.
    pub fn inputs(&self) -> Vec<&Path> {
        self.scenarios
            .iter()
            .flat_map(scenario::Scenario::inputs)
            .collect()
    }

    fn pool(&self) -> Result<rayon::ThreadPool, EpisodesError> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.request.jobs.unwrap_or(0))
            .build()
            .map_err(EpisodesError::Threads)
    }

    fn results(&self, episodes: Vec<Vec<Episode>>) -> Vec<Results> {
        self.scenarios
            .iter()
            .zip(episodes)
            .map(|(s, episodes)| Results {
                name: s.name.clone(),
                backend: s.sim.backend.as_str(),
                episodes,
            })
            .collect()
    }

    /// The same request, stopped early ([`EpisodesError::Cancelled`]) once `flag` is set.
    pub fn with_cancel(mut self, flag: Arc<AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    fn cancelled(&self) -> bool {
        crate::is_set(self.cancel.as_ref())
    }

    /// Episodes `units` (scenario · count + index), in parallel on the worker threads,
    /// `done` after each.
    fn episodes(
        &self,
        units: &[u64],
        done: &(dyn Fn() + Sync),
    ) -> Result<Vec<Episode>, EpisodesError> {
        use rayon::prelude::*;
        let count = self.request.count;
        let pool = self.pool()?;
        let episodes: Vec<Option<Episode>> = pool.install(|| {
            units
                .par_iter()
                .map(|&g| {
                    // Once cancelled, the episodes left are skipped.
                    if self.cancelled() {
                        return None;
                    }
                    let e = super::run(&self.setups[(g / count) as usize], g % count);
                    done();
                    Some(e)
                })
                .collect()
        });
        episodes
            .into_iter()
            .collect::<Option<Vec<_>>>()
            .ok_or(EpisodesError::Cancelled)
    }

    /// Every episode of every scenario, on the worker threads; `done` after each.
    ///
    /// # Errors
    /// [`EpisodesError::Threads`]; [`EpisodesError::Cancelled`].
    pub fn run(&self, done: &(dyn Fn() + Sync)) -> Result<Vec<Results>, EpisodesError> {
        let count = self.request.count;
        let units: Vec<u64> = (0..self.setups.len() as u64 * count).collect();
        let mut all = self.episodes(&units, done)?.into_iter();
        let runs = (0..self.setups.len())
            .map(|_| all.by_ref().take(count as usize).collect())
            .collect();
        Ok(self.results(runs))
    }

    /// The files of `results`: see [`files`].
    pub fn files(&self, results: &[Results]) -> Vec<(String, Vec<u8>)> {
        files(&self.request, results)
    }

    /// Runs shard `shard`'s episodes and returns its shard file's bytes.
    ///
    /// # Errors
    /// [`EpisodesError::Threads`]; [`EpisodesError::Shard`] when an input cannot be read
    /// again.
    pub fn run_shard(
        &self,
        shard: Shard,
        done: &(dyn Fn() + Sync),
    ) -> Result<Vec<u8>, EpisodesError> {
        let inputs = crate::sharding::hashed_inputs(&self.inputs()).map_err(wrong)?;
        let count = self.request.count;
        let units: Vec<u64> = (0..self.setups.len() as u64 * count)
            .filter(|&g| shard.owns(g as usize))
            .collect();
        let ran = self.episodes(&units, done)?;
        let episodes: Vec<Recorded> = units
            .iter()
            .zip(&ran)
            .map(|(&g, e)| Recorded::of(g, e))
            .collect();
        let file = EpisodesShard {
            format: EPISODES_SHARD_FORMAT.to_string(),
            format_version: EPISODES_SHARD_VERSION,
            shard: [shard.index, shard.count],
            options: self.request.clone(),
            inputs,
            body: Body { episodes },
        };
        // Only a scenario path that is not UTF-8 fails to serialize.
        serde_json::to_vec_pretty(&file).map_err(|e| {
            let first = self.request.scenarios.first().cloned().unwrap_or_default();
            wrong((first, format!("a shard names its scenarios in UTF-8: {e}")))
        })
    }
}

/// The files of `results` of `request`: `episodes.csv`, `episodes.md` and
/// `episodes-timing.csv`, by name.
pub fn files(request: &Request, results: &[Results]) -> Vec<(String, Vec<u8>)> {
    let md = super::table(results, request.count, request.walkers);
    vec![
        ("episodes.csv".to_string(), super::episodes_csv(results)),
        ("episodes.md".to_string(), md.into_bytes()),
        (
            "episodes-timing.csv".to_string(),
            super::timing_csv(results),
        ),
    ]
}

/// Merges episodes shard files (`(name, bytes)`): checks that they are the N shards of
/// one request on the same inputs, holding every episode once; loads the scenarios again
/// (their names and backends) and returns the request, every scenario's episodes and the
/// files read.
///
/// # Errors
/// [`EpisodesError::Shard`] naming the file; the scenario errors when they no longer load.
pub fn merge(files: &[(PathBuf, Vec<u8>)]) -> Result<Merged, EpisodesError> {
    let shards: Vec<(&PathBuf, EpisodesShard)> =
        crate::sharding::parse_all(files, EPISODES_SHARD_FORMAT, EPISODES_SHARD_VERSION)
            .map_err(wrong)?;
    let (first_file, first) = (shards[0].0, &shards[0].1);
    let request = first.options.clone();
    check(&request).map_err(|e| wrong((first_file.clone(), e.to_string())))?;
    let backend = backend(request.sim.as_deref())?;
    let mut scenarios = Vec::new();
    for f in &request.scenarios {
        scenarios.push(scenario::Scenario::load_with(f, backend)?.with_navigation());
    }
    let inputs: Vec<&Path> = scenarios
        .iter()
        .flat_map(scenario::Scenario::inputs)
        .collect();
    let read: Vec<PathBuf> = inputs.iter().map(|p| p.to_path_buf()).collect();
    if crate::sharding::hashed_inputs(&inputs).map_err(wrong)? != first.inputs {
        return Err(wrong((
            first_file.clone(),
            "its inputs are not the files here now (a scenario or map changed since)".to_string(),
        )));
    }
    let total = scenarios.len() * request.count as usize;
    let mut slots: Vec<Option<Episode>> = vec![None; total];
    for (file, shard) in &shards {
        let owner = Shard {
            index: shard.shard[0],
            count: shard.shard[1],
        };
        for r in &shard.body.episodes {
            let g = r.unit as usize;
            if g >= total || !owner.owns(g) || slots[g].is_some() {
                let problem =
                    format!("episode unit {g} is not shard {owner}'s to give, or given twice");
                return Err(wrong(((*file).clone(), problem)));
            }
            slots[g] = Some(
                r.episode(r.unit % request.count)
                    .map_err(|p| wrong(((*file).clone(), p)))?,
            );
        }
    }
    if let Some(g) = slots.iter().position(Option::is_none) {
        return Err(wrong((
            first_file.clone(),
            format!("episode unit {g} is missing"),
        )));
    }
    let mut episodes = slots.into_iter().flatten();
    let results = scenarios
        .iter()
        .map(|s| Results {
            name: s.name.clone(),
            backend: s.sim.backend.as_str(),
            episodes: episodes.by_ref().take(request.count as usize).collect(),
        })
        .collect();
    Ok(Merged {
        request,
        results,
        inputs: read,
    })
}

/// Merged episodes shards.
#[derive(Debug)]
pub struct Merged {
    /// What the shards were asked (threads aside).
    pub request: Request,
    /// Every scenario's episodes, in order.
    pub results: Vec<Results>,
    /// Every file the scenarios were read from (maps included), which no output may
    /// replace.
    pub inputs: Vec<PathBuf>,
}

/// An episodes shard file.
type EpisodesShard = Envelope<Request, Body>;

#[derive(Debug, Serialize, Deserialize)]
struct Body {
    episodes: Vec<Recorded>,
}

/// One episode as a shard records it: its unit and every field, floats exact.
#[derive(Debug, Serialize, Deserialize)]
struct Recorded {
    unit: u64,
    counts: [usize; 7],
    reached: bool,
    collided: bool,
    reason: String,
    figures: [Exact; 3],
    planning_ms: Vec<Exact>,
    localization: Option<Localized>,
}

/// A localization summary, floats exact.
#[derive(Debug, Serialize, Deserialize)]
struct Localized {
    counts: [usize; 3],
    figures: [Exact; 7],
    converged: [Option<Exact>; 2],
    confidence: String,
}

impl Recorded {
    fn of(unit: u64, e: &Episode) -> Self {
        let counts = [
            e.obstacles,
            e.walkers,
            e.hit_while_stopped,
            e.replans,
            e.failed_replans,
            e.recoveries,
            e.monitor_stops,
        ];
        let figures = [e.min_clearance_unknown, e.min_clearance_walkers, e.duration].map(Exact);
        let localization = e.localization.as_ref().map(|l| Localized {
            counts: [l.updates, l.hypotheses, l.particles],
            figures: [
                l.error_median,
                l.error_p95,
                l.error_max,
                l.error_final,
                l.heading_error_median,
                l.heading_error_p95,
                l.heading_error_final,
            ]
            .map(Exact),
            converged: [l.converged_time.map(Exact), l.converged_distance.map(Exact)],
            confidence: l.confidence.to_string(),
        });
        Self {
            unit,
            counts,
            reached: e.reached,
            collided: e.collided,
            reason: e.reason.clone(),
            figures,
            planning_ms: e.planning_ms.iter().copied().map(Exact).collect(),
            localization,
        }
    }

    fn episode(&self, index: u64) -> Result<Episode, String> {
        let [
            obstacles,
            walkers,
            hit_while_stopped,
            replans,
            failed_replans,
            recoveries,
            monitor_stops,
        ] = self.counts;
        let [min_clearance_unknown, min_clearance_walkers, duration] = self.figures.map(|x| x.0);
        let localization = match &self.localization {
            None => None,
            Some(l) => {
                let known = sim::CONFIDENCES;
                let confidence = known
                    .into_iter()
                    .find(|c| *c == l.confidence)
                    .ok_or_else(|| format!("confidence {:?} is none of {known:?}", l.confidence))?;
                let [m, p95, max, fin, hm, hp95, hfin] = l.figures.map(|x| x.0);
                Some(sim::LocalizationSummary {
                    updates: l.counts[0],
                    error_median: m,
                    error_p95: p95,
                    error_max: max,
                    error_final: fin,
                    heading_error_median: hm,
                    heading_error_p95: hp95,
                    heading_error_final: hfin,
                    converged_time: l.converged[0].map(|x| x.0),
                    converged_distance: l.converged[1].map(|x| x.0),
                    confidence,
                    hypotheses: l.counts[1],
                    particles: l.counts[2],
                })
            }
        };
        Ok(Episode {
            index,
            obstacles,
            walkers,
            reached: self.reached,
            collided: self.collided,
            hit_while_stopped,
            replans,
            failed_replans,
            recoveries,
            monitor_stops,
            reason: self.reason.clone(),
            min_clearance_unknown,
            min_clearance_walkers,
            duration,
            planning_ms: self.planning_ms.iter().map(|x| x.0).collect(),
            localization,
        })
    }
}
