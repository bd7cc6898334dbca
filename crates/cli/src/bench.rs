//! `diffbot bench`: every planner on every scenario and seed, in parallel, against the
//! lower bound of [`planning::shortest_point_path`]. Writes the runs as CSV, a
//! summary table (Markdown, also printed), and one OMPL benchmark log per scenario so the
//! results load into Planner Arena beside OMPL's planners.
//!
//! Timings are wall-clock and depend on the machine and on what else runs; everything
//! else is deterministic except `rrt-star`, whose work is bounded by the time budget.

use std::fmt::Write as _;
use std::ops::RangeInclusive;
use std::path::{Path as FsPath, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use atomic_write::Outputs;
use indicatif::{ProgressBar, ProgressStyle};
use planning::{Algorithm, Plan, PlanError};
use rayon::prelude::*;

use crate::commands::{OutputFolder, file_stem};
use crate::figures::stage_figures;
use scenario::Scenario;

mod markdown;
mod ompl;
use markdown::summary;
use ompl::{Host, ompl_log};

/// One planner run.
#[derive(Debug, Clone)]
struct RunRecord {
    scenario: usize,
    case: usize,
    planner: Algorithm,
    seed: u64,
    solved: bool,
    first_solution_ms: f64,
    total_ms: f64,
    length: f64,
    /// The length before smoothing (m).
    unsimplified_length: f64,
    simplification_ms: f64,
    tree_nodes: usize,
    iterations: usize,
    /// An anytime planner's best cost over time: (s, cost).
    progress: Vec<(f64, f64)>,
}

/// `diffbot bench`'s arguments.
#[derive(Debug, clap::Args)]
pub struct Options {
    /// Scenario files (TOML).
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Planners to run, comma-separated (rrt-seed, rrt, rrt-star, lattice).
    #[arg(long, value_delimiter = ',', value_parser = crate::parse_planner, default_value = "rrt-seed,rrt,rrt-star,lattice")]
    pub planners: Vec<planning::Algorithm>,
    /// Seeds, as A..B (inclusive) or one number [default: 1..100, or 1 with --pairs].
    #[arg(long, value_parser = parse_seeds)]
    pub seeds: Option<std::ops::RangeInclusive<u64>>,
    /// Time budget of the anytime planners per run, in milliseconds.
    #[arg(long, default_value_t = 50.0)]
    pub budget_ms: f64,
    /// Output folder.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Give up a run after this many seconds (default: each scenario's
    /// `[planner] time_limit`, else 60).
    #[arg(long, value_parser = crate::parse_time_limit)]
    pub time_limit: Option<f64>,
    /// Plan N start/goal pairs per scenario, drawn as Nav2's planner benchmark draws
    /// them (free cells at least 3 m apart, random headings), instead of its own; with
    /// it, --seeds defaults to 1.
    #[arg(long, value_name = "N")]
    pub pairs: Option<usize>,
    /// Seed of the --pairs draw.
    #[arg(long, default_value_t = 1, value_name = "S")]
    pub pair_seed: u64,
}

/// `diffbot bench`: [`bench()`] with the arguments' defaults.
pub fn command(o: &Options) -> anyhow::Result<ExitCode> {
    bench(
        &o.scenarios,
        &o.planners,
        Limits {
            // Many drawn pairs are the repetitions; one seed each, unless asked.
            seeds: o
                .seeds
                .clone()
                .unwrap_or(if o.pairs.is_some() { 1..=1 } else { 1..=100 }),
            budget: budget(o.budget_ms)?,
            jobs: o.jobs,
            time_limit: o.time_limit,
            pairs: o.pairs.map(|n| (n, o.pair_seed)),
        },
        &o.out,
    )
}

/// Most seeds one benchmark runs per planner and scenario.
pub const MAX_SEEDS: u64 = 100_000;
/// Most runs of one benchmark (scenarios × planners × seeds).
pub const MAX_RUNS: usize = 1_000_000;
/// Most worker threads.
pub const MAX_JOBS: usize = 256;
/// Longest time budget of an anytime run (ms): an hour.
pub const MAX_BUDGET_MS: f64 = 3_600_000.0;

/// The `--budget-ms` value as a duration, within (0, [`MAX_BUDGET_MS`]].
pub fn budget(ms: f64) -> anyhow::Result<Duration> {
    if !(ms.is_finite() && ms > 0.0 && ms <= MAX_BUDGET_MS) {
        anyhow::bail!("--budget-ms must lie in (0, {MAX_BUDGET_MS}] milliseconds, got {ms}");
    }
    Ok(Duration::from_secs_f64(ms / 1e3))
}

/// Parses `A..B` (inclusive) or a single seed.
pub fn parse_seeds(text: &str) -> Result<RangeInclusive<u64>, String> {
    let parse = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|_| format!("{t:?} is not a seed"))
    };
    match text.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (parse(a)?, parse(b.trim_start_matches('='))?);
            if a > b {
                return Err(format!("{text}: the range is empty"));
            }
            if b - a >= MAX_SEEDS {
                return Err(format!(
                    "{text}: {} seeds, more than the {MAX_SEEDS} a benchmark runs",
                    u128::from(b - a) + 1
                ));
            }
            Ok(a..=b)
        }
        None => parse(text).map(|s| s..=s),
    }
}

/// The `q` quantile of `sorted` by nearest rank; NaN when empty.
pub(crate) fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    // Nearest rank, so p95 of 100 runs is the 95th smallest.
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// The finite values of `v`, in order.
pub(crate) fn sorted(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = v.filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Refuses a benchmark that could not finish or would overwrite its own files: duplicate
/// planners, two scenarios whose names make the same file name, too many runs or
/// threads.
fn check_work(
    scenarios: &[Scenario],
    planners: &[Algorithm],
    seeds: &RangeInclusive<u64>,
    pairs: usize,
    jobs: Option<usize>,
) -> anyhow::Result<()> {
    for (i, p) in planners.iter().enumerate() {
        if planners[..i].contains(p) {
            anyhow::bail!("--planners names {} twice", p.name());
        }
    }
    for (i, s) in scenarios.iter().enumerate() {
        if let Some(t) = scenarios[..i]
            .iter()
            .find(|t| file_stem(&t.name) == file_stem(&s.name))
        {
            anyhow::bail!(
                "two scenarios would write bench-{}.log ({} and {}); give them different names",
                file_stem(&s.name),
                crate::shown(&t.name),
                crate::shown(&s.name)
            );
        }
    }
    let per =
        usize::try_from(seeds.end() - seeds.start()).map_or(usize::MAX, |n| n.saturating_add(1));
    let runs = per
        .saturating_mul(planners.len())
        .saturating_mul(scenarios.len())
        .saturating_mul(pairs.max(1));
    if runs > MAX_RUNS {
        anyhow::bail!("{runs} runs, more than the {MAX_RUNS} a benchmark makes");
    }
    if let Some(j) = jobs
        && !(1..=MAX_JOBS).contains(&j)
    {
        anyhow::bail!("--jobs must lie in 1..={MAX_JOBS}, got {j}");
    }
    Ok(())
}

/// One benchmark run: the scenario with `planner`'s defaults, the anytime planner bounded
/// by `budget` of wall time as OMPL's benchmarks bound them.
fn bench_plan(
    s: &Scenario,
    case: &Case,
    planner: Algorithm,
    seed: u64,
    budget: Duration,
) -> Result<Plan, PlanError> {
    // No copy of the scenario: the timed run measures planning, not cloning the world.
    let config = s.config_for(planner).anytime(budget);
    planning::plan(&case.problem(s)?, planner, &config, seed)
}

/// One start/goal pair to plan: the scenario's own, or one drawn by `--pairs`.
#[derive(Debug, Clone)]
struct Case {
    scenario: usize,
    /// Index among the drawn pairs; `None` for the scenario's own start and goal.
    pair: Option<usize>,
    start: planning::Pose,
    goal: planning::Pose,
    /// Lower bound on the path length ([`planning::lower_bound`]).
    bound: Option<f64>,
    /// On a map, whether the connectivity check lets the pair through.
    connected: bool,
}

impl Case {
    fn problem<'s>(&self, s: &'s Scenario) -> Result<planning::Problem<'s>, PlanError> {
        planning::Problem::new(&s.world, s.robot, self.start, self.goal)
    }
}

/// How much a benchmark does: seeds per planner and scenario, the anytime planners'
/// budget, worker threads, and each run's time limit (s).
#[derive(Debug, Clone)]
pub struct Limits {
    /// Seeds, inclusive.
    pub seeds: RangeInclusive<u64>,
    /// Wall-clock budget of `rrt-star`.
    pub budget: Duration,
    /// Worker threads (`None`: one per core).
    pub jobs: Option<usize>,
    /// Time limit of every run (`None`: each scenario's).
    pub time_limit: Option<f64>,
    /// `--pairs N` and `--pair-seed`: plan N drawn start/goal pairs per scenario instead
    /// of its own.
    pub pairs: Option<(usize, u64)>,
}

/// Most pairs `--pairs` draws per scenario.
pub const MAX_PAIRS: usize = 100_000;

/// What the benchmark is asked to do.
struct Bench<'a> {
    scenarios: Vec<Scenario>,
    planners: &'a [Algorithm],
    seeds: RangeInclusive<u64>,
    budget: Duration,
    /// What is planned: per scenario its own start and goal, or its drawn pairs.
    cases: Vec<Case>,
    /// Per scenario: loading it (parse and distance transform) and labelling its map's
    /// components (s).
    load_s: Vec<(f64, f64)>,
}

/// Runs the benchmark; see the module documentation.
pub fn bench(
    files: &[PathBuf],
    planners: &[Algorithm],
    limits: Limits,
    out: &FsPath,
) -> anyhow::Result<ExitCode> {
    let Limits {
        seeds,
        budget,
        jobs,
        time_limit,
        pairs,
    } = limits;
    let mut load_s = Vec::new();
    let scenarios: Vec<Scenario> = files
        .iter()
        .map(|f| {
            let t0 = Instant::now();
            let s = Scenario::load(f)?;
            let loaded = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            s.world.components(s.robot.inflation);
            load_s.push((loaded, t1.elapsed().as_secs_f64()));
            Ok(match time_limit {
                Some(t) => s.with_time_limit(t),
                None => s,
            })
        })
        .collect::<anyhow::Result<_>>()?;
    if let Some((n, _)) = pairs
        && !(1..=MAX_PAIRS).contains(&n)
    {
        anyhow::bail!("--pairs must lie in 1..={MAX_PAIRS}, got {n}");
    }
    check_work(&scenarios, planners, &seeds, pairs.map_or(1, |p| p.0), jobs)?;
    let cases = cases(&scenarios, files, pairs)?;
    let folder = OutputFolder::create(out)?;
    let mut outputs = Outputs::new();
    for s in &scenarios {
        outputs.inputs(&s.inputs())?;
    }
    let log_name = |s: &Scenario| out.join(format!("bench-{}.log", file_stem(&s.name)));
    outputs.declare(&out.join("bench-runs.csv"))?;
    outputs.declare(&out.join("bench.md"))?;
    for s in &scenarios {
        outputs.declare(&log_name(s))?;
    }
    let plan = Bench {
        scenarios,
        planners,
        seeds,
        budget,
        cases,
        load_s,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let host = Host::here();
    let started = Instant::now();
    let runs = pool.install(|| run_all(&plan));
    let total_s = started.elapsed().as_secs_f64();
    outputs.put(&out.join("bench-runs.csv"), &runs_csv(&plan, &runs)?)?;
    let mut md = summary(&plan, &runs, total_s, pool.current_num_threads());
    md.push_str(&draw_paths(&plan, out, &mut outputs)?);
    outputs.put(&out.join("bench.md"), md.as_bytes())?;
    for (i, s) in plan.scenarios.iter().enumerate() {
        let log = ompl_log(&plan, i, &runs, &host);
        outputs.put(&log_name(s), log.as_bytes())?;
    }
    crate::print::out(&md)?;
    outputs.commit()?;
    folder.keep();
    Ok(ExitCode::SUCCESS)
}

/// What each scenario plans: its own start and goal, or `pairs` drawn in it, each with
/// its lower bound (computed in parallel: on a 100 m map each is a grid search).
fn cases(
    scenarios: &[Scenario],
    files: &[PathBuf],
    pairs: Option<(usize, u64)>,
) -> anyhow::Result<Vec<Case>> {
    let mut cases = Vec::new();
    for (i, s) in scenarios.iter().enumerate() {
        match pairs {
            None => cases.push((i, None, s.start, s.goal)),
            Some((n, seed)) => {
                let drawn = planning::pairs::draw(&s.world, s.robot.inflation, n, seed)
                    .with_context(|| format!("{}: --pairs", files[i].display()))?;
                cases.extend(
                    drawn
                        .into_iter()
                        .enumerate()
                        .map(|(k, (a, b))| (i, Some(k), a, b)),
                );
            }
        }
    }
    Ok(cases
        .into_par_iter()
        .map(|(scenario, pair, start, goal)| {
            let s = &scenarios[scenario];
            let problem = planning::Problem::new(&s.world, s.robot, start, goal).ok();
            let bound = problem.as_ref().and_then(planning::lower_bound);
            // A room has no connectivity labels; there the lower bound's search says
            // whether any way joins the two.
            let connected = bound.is_some() && problem.is_some_and(|p| p.region().is_ok());
            Case {
                scenario,
                pair,
                start,
                goal,
                bound,
                connected,
            }
        })
        .collect())
}

/// Every (case, planner, seed), in parallel, with a progress bar.
fn run_all(plan: &Bench<'_>) -> Vec<RunRecord> {
    let mut work: Vec<(usize, Algorithm, u64)> = Vec::new();
    for i in 0..plan.cases.len() {
        for &a in plan.planners {
            work.extend(plan.seeds.clone().map(|s| (i, a, s)));
        }
    }
    let bar = ProgressBar::new(work.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, {eta} left")
            .expect("a valid template"),
    );
    let runs = work
        .par_iter()
        .map(|&(i, planner, seed)| {
            let case = &plan.cases[i];
            let s = &plan.scenarios[case.scenario];
            let t0 = Instant::now();
            let result = bench_plan(s, case, planner, seed, plan.budget);
            let total_ms = t0.elapsed().as_secs_f64() * 1e3;
            bar.inc(1);
            let mut record = RunRecord {
                scenario: case.scenario,
                case: i,
                planner,
                seed,
                solved: false,
                first_solution_ms: f64::NAN,
                total_ms,
                length: f64::NAN,
                unsimplified_length: f64::NAN,
                simplification_ms: f64::NAN,
                tree_nodes: 0,
                iterations: 0,
                progress: Vec::new(),
            };
            if let Ok(o) = result {
                record.solved = true;
                record.first_solution_ms = o.planned.first_solution_time * 1e3;
                record.length = o.path.length();
                record.unsimplified_length = o.unsimplified_length;
                record.simplification_ms = o.simplification_time * 1e3;
                record.tree_nodes = o.planned.tree.len();
                record.iterations = o.planned.iterations;
                record.progress = o.planned.progress;
            }
            record
        })
        .collect();
    bar.finish_and_clear();
    runs
}

/// `bench-runs.csv`: one line per run, quoted where a field needs it (RFC 4180), so a
/// scenario named `room A, v2` stays one field in pandas.
fn runs_csv(plan: &Bench<'_>, runs: &[RunRecord]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "scenario",
        "planner",
        "seed",
        "solved",
        "first_solution_ms",
        "total_ms",
        "length",
        "lower_bound",
        "gap",
        "tree_nodes",
        "iterations",
        "pair",
        "start_x",
        "start_y",
        "start_theta",
        "goal_x",
        "goal_y",
        "goal_theta",
        "unsimplified_length",
        "simplification_ms",
    ])?;
    for r in runs {
        let case = &plan.cases[r.case];
        let lb = case.bound.unwrap_or(f64::NAN);
        let (a, b) = (case.start, case.goal);
        let mut record = vec![
            plan.scenarios[r.scenario].name.clone(),
            r.planner.name().to_string(),
            r.seed.to_string(),
            r.solved.to_string(),
        ];
        // Empty where there is no number (as pandas reads a missing value), never "NaN".
        let cell = |x: f64| {
            if x.is_finite() {
                x.to_string()
            } else {
                String::new()
            }
        };
        record.extend([r.first_solution_ms, r.total_ms, r.length, lb, r.length / lb].map(cell));
        record.extend([r.tree_nodes, r.iterations].map(|n| n.to_string()));
        record.push(case.pair.map_or_else(String::new, |k| k.to_string()));
        record.extend(
            [
                a.x,
                a.y,
                a.theta,
                b.x,
                b.y,
                b.theta,
                r.unsimplified_length,
                r.simplification_ms,
            ]
            .map(cell),
        );
        w.write_record(&record)?;
    }
    w.into_inner()
        .map_err(|e| anyhow::anyhow!("bench-runs.csv: {e}"))
}

/// One figure per scenario: every planner's path for the first seed, on the first pair
/// whose start and goal are connected. Says which scenarios have none to draw.
fn draw_paths(plan: &Bench<'_>, out: &FsPath, outputs: &mut Outputs) -> anyhow::Result<String> {
    let seed = *plan.seeds.start();
    let mut missing = String::new();
    for (i, s) in plan.scenarios.iter().enumerate() {
        let mut cases = plan.cases.iter().filter(|c| c.scenario == i);
        let Some(case) = cases.clone().find(|c| c.connected).or_else(|| cases.next()) else {
            continue;
        };
        let mut paths = Vec::new();
        for &p in plan.planners {
            if let Ok(o) = bench_plan(s, case, p, seed, plan.budget) {
                paths.push((format!("{} (seed {seed})", p.name()), o.path));
            }
        }
        let mut scene = crate::figures::scene(s);
        (scene.start, scene.goal) = (case.start, case.goal);
        let figures = plot::Figures {
            scene,
            limits: crate::figures::limits(s),
            tree: None,
            path: None,
            track: None,
            comparison: &paths,
            controllers: &[],
            navigation: None,
        };
        // Only the comparison figure: the scenario figure is left to `diffbot run`.
        let stem = format!("bench-{}", file_stem(&s.name));
        if stage_figures(&figures, out, &stem, &[plot::Kind::Comparison], outputs)? == 0 {
            let why = if case.connected {
                format!("no planner found a path with seed {seed}")
            } else {
                "no pair has its start and goal connected".to_string()
            };
            let _ = writeln!(
                missing,
                "- {}: no planners figure: {why}",
                crate::shown(&s.name)
            );
        }
    }
    Ok(missing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_and_quantiles() {
        assert_eq!(parse_seeds("1..100"), Ok(1..=100));
        assert_eq!(parse_seeds("1..=3"), Ok(1..=3));
        assert_eq!(parse_seeds("7"), Ok(7..=7));
        assert!(parse_seeds("5..1").is_err());
        assert!(parse_seeds("a..b").is_err());
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), 50.0);
        assert_eq!(quantile(&v, 0.95), 95.0);
    }
}
