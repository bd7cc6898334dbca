//! The planner benchmark: every planner on every scenario and seed, in parallel, against
//! the lower bound of [`planning::shortest_point_path`]. It returns what `diffbot bench`
//! writes: the runs as CSV (`bench-runs.csv`), a summary table (`bench.md`, Markdown) and one
//! OMPL benchmark log per scenario (`bench-NAME.log`), so the results load into Planner
//! Arena beside OMPL's planners; and per scenario the paths its figure draws. The
//! navigation benchmark, random episodes with obstacles the map lacks and people walking
//! by, is [`episodes`].
//!
//! Timings are wall-clock and depend on the machine and on what else runs; everything
//! else is deterministic except `rrt-star`, whose work is bounded by the time budget.
//!
//! [`Benchmark::prepare`] loads and checks everything (so a caller can refuse its outputs
//! before any work); [`Benchmark::run`] does the work. A benchmark too large for one
//! machine splits into [`Shard`]s: [`Benchmark::run_shard`] runs one (after
//! [`Benchmark::prepare_shard`]) and [`merge`] joins N of them into the same files
//! (the episodes likewise: [`episodes::Prepared::run_shard`], [`episodes::merge`]).
//!
//! ```no_run
//! let options = benchmark::Options {
//!     scenarios: vec!["scenarios/seed-1.toml".into()],
//!     seeds: Some(1..=10),
//!     ..benchmark::Options::default()
//! };
//! let report = benchmark::Benchmark::prepare(&options)?.run(&())?;
//! print!("{}", report.summary());
//! # Ok::<(), benchmark::BenchError>(())
//! ```
#![warn(missing_docs)]

mod cases;
pub mod episodes;
mod host;
mod markdown;
mod ompl;
mod runs;
mod shard;
mod sharding;
pub mod stats;

use std::ops::RangeInclusive;
use std::path::{Path as FsPath, PathBuf};
use std::time::{Duration, Instant};

use planning::{Algorithm, Pose};
use scenario::{Scenario, ScenarioError, file_stem, shown};

use cases::Case;
pub use host::utc;
pub use shard::{SHARD_FORMAT, SHARD_VERSION, merge};
pub use sharding::{MAX_SHARDS, Shard};

/// The planners run when none are named: all of them.
pub const DEFAULT_PLANNERS: [Algorithm; 4] = Algorithm::ALL;
/// The seeds run when none are named.
pub const DEFAULT_SEEDS: RangeInclusive<u64> = 1..=100;
/// The seeds run with `pairs` when none are named: the many drawn pairs are the
/// repetitions.
pub const DEFAULT_PAIR_SEEDS: RangeInclusive<u64> = 1..=1;
/// The anytime planners' time budget per run (ms) when none is given.
pub const DEFAULT_BUDGET_MS: f64 = 50.0;
/// The seed of the pairs' draw when none is given.
pub const DEFAULT_PAIR_SEED: u64 = 1;
/// The output folder `diffbot bench` writes when none is given.
pub const DEFAULT_OUT: &str = "out/bench";

/// Most seeds one benchmark runs per planner and scenario.
pub const MAX_SEEDS: u64 = 100_000;
/// Most runs of one benchmark (scenarios × planners × seeds × pairs).
pub const MAX_RUNS: usize = 1_000_000;
/// Most worker threads.
pub const MAX_JOBS: usize = 256;
/// Longest time budget of an anytime run (ms): an hour.
pub const MAX_BUDGET_MS: f64 = 3_600_000.0;
/// Most pairs drawn per scenario.
pub const MAX_PAIRS: usize = 100_000;

/// The runs, one CSV line each.
pub const RUNS_FILE: &str = "bench-runs.csv";
/// The summary table.
pub const SUMMARY_FILE: &str = "bench.md";

/// What to benchmark. Each field is the `diffbot bench` flag of the same name, and an
/// error about one names that flag.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario files (TOML).
    pub scenarios: Vec<PathBuf>,
    /// Planners to run, each once.
    pub planners: Vec<Algorithm>,
    /// Seeds, inclusive (`None`: [`DEFAULT_SEEDS`], or [`DEFAULT_PAIR_SEEDS`] with
    /// `pairs`).
    pub seeds: Option<RangeInclusive<u64>>,
    /// Wall-clock budget of the anytime planner per run (ms), in (0, [`MAX_BUDGET_MS`]].
    pub budget_ms: f64,
    /// Worker threads (`None`: one per core).
    pub jobs: Option<usize>,
    /// Time limit of every run (s; `None`: each scenario's `[planner] time_limit`).
    pub time_limit: Option<f64>,
    /// What clearance is worth to every run (`None`: each scenario's own, whose default
    /// is the world's: `planning::default_clearance`).
    pub clearance_weight: Option<f64>,
    /// Plan this many start/goal pairs per scenario, drawn as Nav2's planner benchmark
    /// draws them, instead of the scenario's own.
    pub pairs: Option<usize>,
    /// Seed of the pairs' draw.
    pub pair_seed: u64,
    /// The version the OMPL logs say wrote them (`diffbot version …`).
    pub version: String,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            scenarios: Vec::new(),
            planners: DEFAULT_PLANNERS.to_vec(),
            seeds: None,
            budget_ms: DEFAULT_BUDGET_MS,
            jobs: None,
            time_limit: None,
            clearance_weight: None,
            pairs: None,
            pair_seed: DEFAULT_PAIR_SEED,
            version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }
}

/// A benchmark that cannot run, or whose worker threads did not start.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A scenario file is unusable.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The seeds, the time limit or the clearance weight is out of range.
    #[error("{0}")]
    Option(String),
    /// The budget is out of range.
    #[error("--budget-ms must lie in (0, {MAX_BUDGET_MS}] milliseconds, got {0}")]
    Budget(f64),
    /// The pair count is out of range.
    #[error("--pairs must lie in 1..={MAX_PAIRS}, got {0}")]
    Pairs(usize),
    /// A planner is named twice (its runs would be counted twice).
    #[error("--planners names {0} twice")]
    PlannerTwice(&'static str),
    /// Two scenarios' names make the same log file name.
    #[error(
        "two scenarios would write bench-{stem}.log ({first} and {second}); give them different names"
    )]
    SameLog {
        /// The common file stem.
        stem: String,
        /// The earlier scenario's name, as printed.
        first: String,
        /// The later one's.
        second: String,
    },
    /// More runs than [`MAX_RUNS`].
    #[error("{0} runs, more than the {MAX_RUNS} a benchmark makes")]
    TooManyRuns(usize),
    /// The thread count is out of range.
    #[error("--jobs must lie in 1..={MAX_JOBS}, got {0}")]
    Jobs(usize),
    /// The pairs could not be drawn in a scenario.
    #[error("{}: --pairs", file.display())]
    Draw {
        /// The scenario file.
        file: PathBuf,
        /// Why.
        #[source]
        source: planning::pairs::PairsError,
    },
    /// The worker threads did not start.
    #[error("starting the worker threads")]
    Threads(#[source] rayon::ThreadPoolBuildError),
    /// Stopped before its runs were done ([`Benchmark::with_cancel`]).
    #[error("interrupted")]
    Cancelled,
    /// A figure could not be drawn.
    #[error("drawing a figure")]
    Figure(#[from] plot::PlotError),
    /// A shard file that cannot be merged (or a shard that cannot be recorded).
    #[error("{}: {problem}", file.display())]
    Shard {
        /// The shard file (or the input it could not record).
        file: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

/// Parses `A..B` (inclusive) or a single seed, at most [`MAX_SEEDS`] of them.
///
/// # Errors
/// A message saying what is wrong with `text`.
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

/// What a caller sees of the timed runs under way (the cli draws a progress bar).
pub trait Progress: Sync {
    /// `runs` timed runs are about to start.
    fn start(&self, runs: u64);
    /// One more has finished (called from the worker threads).
    fn advance(&self);
    /// All have finished.
    fn finish(&self);
}

/// No progress shown.
impl Progress for () {
    fn start(&self, _: u64) {}
    fn advance(&self) {}
    fn finish(&self) {}
}

/// A checked benchmark, ready to run: its scenarios loaded, its pairs drawn.
#[derive(Debug)]
pub struct Benchmark {
    scenarios: Vec<Scenario>,
    planners: Vec<Algorithm>,
    seeds: RangeInclusive<u64>,
    budget: Duration,
    jobs: Option<usize>,
    /// What is planned: per scenario its own start and goal, or its drawn pairs.
    cases: Vec<Case>,
    /// Per scenario: loading it (parse and distance transform) and labelling its map's
    /// components (s).
    load_s: Vec<(f64, f64)>,
    version: String,
    /// Set from elsewhere (a signal, a Python KeyboardInterrupt) to stop the runs early.
    cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// One scenario's figure: every planner's path for the first seed, on its first pair
/// whose start and goal are connected.
#[derive(Debug, Clone)]
pub struct PathsFigure {
    /// Index of the scenario (as in [`Benchmark::scenarios`]).
    pub scenario: usize,
    /// The figure files' stem (`bench-NAME`).
    pub stem: String,
    /// The pair's start.
    pub start: Pose,
    /// The pair's goal.
    pub goal: Pose,
    /// Each planner that found a path, labelled, with its path; empty when none did.
    pub paths: Vec<(String, planning::Path)>,
}

/// What a benchmark produced.
#[derive(Debug, Clone)]
pub struct Report {
    /// The files, by name in the output folder, as [`Benchmark::file_names`] lists them.
    pub files: Vec<(String, Vec<u8>)>,
    /// The figures to draw (one per scenario that has a pair).
    pub figures: Vec<PathsFigure>,
}

impl Report {
    /// The comparison figure of each scenario (`bench-NAME.N-planners.svg` and `.png`),
    /// by name in the output folder, drawn from [`Report::figures`].
    ///
    /// # Errors
    /// [`BenchError::Figure`] when a figure cannot be drawn.
    pub fn figure_files(&self, bench: &Benchmark) -> Result<Vec<(String, Vec<u8>)>, BenchError> {
        let mut files = Vec::new();
        for f in &self.figures {
            let s = &bench.scenarios[f.scenario];
            let mut scene = mission::figures::scene(s);
            (scene.start, scene.goal) = (f.start, f.goal);
            let figures = plot::Figures {
                scene,
                limits: mission::figures::limits(s),
                tree: None,
                path: None,
                track: None,
                comparison: &f.paths,
                controllers: &[],
                navigation: None,
                localization: None,
            };
            // Only the comparison figure: the scenario figure is left to `diffbot run`.
            files.extend(figures.render(&f.stem, &[plot::Kind::Comparison])?);
        }
        Ok(files)
    }

    /// The summary table ([`SUMMARY_FILE`]'s text).
    pub fn summary(&self) -> &str {
        self.files
            .iter()
            .find(|(name, _)| name == SUMMARY_FILE)
            .map_or("", |(_, bytes)| {
                std::str::from_utf8(bytes).expect("the summary is built as a String")
            })
    }
}

/// The OMPL log of a scenario named `name`.
fn log_file(name: &str) -> String {
    format!("bench-{}.log", file_stem(name))
}

impl Benchmark {
    /// Loads the scenarios and checks the request: the budget, the pairs, planners named
    /// once, distinct log names, at most [`MAX_RUNS`] runs and [`MAX_JOBS`] threads; then
    /// draws the pairs and their lower bounds (in parallel).
    ///
    /// # Errors
    /// [`BenchError`], in that order.
    pub fn prepare(o: &Options) -> Result<Self, BenchError> {
        let mut bench = Self::prepare_shard(o)?;
        cases::bound(&bench.scenarios, &mut bench.cases, &|_| true, &|_| true);
        Ok(bench)
    }

    /// [`Benchmark::prepare`] without the lower bounds and best clearances: what a shard
    /// starts from ([`Benchmark::run_shard`] bounds its share of them), and the cheap
    /// check of a request before its shards are sent out.
    ///
    /// # Errors
    /// As [`Benchmark::prepare`].
    pub fn prepare_shard(o: &Options) -> Result<Self, BenchError> {
        let seeds = o.seeds.clone().unwrap_or(if o.pairs.is_some() {
            DEFAULT_PAIR_SEEDS
        } else {
            DEFAULT_SEEDS
        });
        check_numbers(o, &seeds)?;
        let budget = budget(o.budget_ms)?;
        let mut load_s = Vec::new();
        let scenarios: Vec<Scenario> = o
            .scenarios
            .iter()
            .map(|f| {
                let t0 = Instant::now();
                let s = Scenario::load(f)?;
                let loaded = t0.elapsed().as_secs_f64();
                let t1 = Instant::now();
                s.world.components(s.robot.inflation);
                load_s.push((loaded, t1.elapsed().as_secs_f64()));
                let s = match o.time_limit {
                    Some(t) => s.with_time_limit(t),
                    None => s,
                };
                Ok(match o.clearance_weight {
                    Some(w) => s.with_clearance_weight(w),
                    None => s,
                })
            })
            .collect::<Result<_, BenchError>>()?;
        if let Some(n) = o.pairs
            && !(1..=MAX_PAIRS).contains(&n)
        {
            return Err(BenchError::Pairs(n));
        }
        check_work(
            &scenarios,
            &o.planners,
            &seeds,
            o.pairs.unwrap_or(1),
            o.jobs,
        )?;
        let pairs = o.pairs.map(|n| (n, o.pair_seed));
        let cases = cases::draw(&scenarios, &o.scenarios, pairs)?;
        Ok(Self {
            scenarios,
            planners: o.planners.clone(),
            seeds,
            budget,
            jobs: o.jobs,
            cases,
            load_s,
            version: o.version.clone(),
            cancel: None,
        })
    }

    /// The same benchmark, stopped early (its runs left undone, and [`Benchmark::run`]
    /// and [`Benchmark::run_shard`] returning [`BenchError::Cancelled`]) once `flag` is
    /// set.
    pub fn with_cancel(mut self, flag: std::sync::Arc<std::sync::atomic::AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    /// Whether someone asked it to stop.
    pub(crate) fn cancelled(&self) -> bool {
        is_set(self.cancel.as_ref())
    }

    /// The scenarios, in the order given.
    pub fn scenarios(&self) -> &[Scenario] {
        &self.scenarios
    }

    /// Every file the scenarios were read from, which no output may replace (as
    /// `atomic_write::Outputs::inputs` takes them).
    pub fn inputs(&self) -> Vec<&FsPath> {
        self.scenarios.iter().flat_map(Scenario::inputs).collect()
    }

    /// The files [`Benchmark::run`] returns, by name in the output folder (the figures
    /// aside: their files are the drawing's).
    pub fn file_names(&self) -> Vec<String> {
        [RUNS_FILE.to_string(), SUMMARY_FILE.to_string()]
            .into_iter()
            .chain(self.scenarios.iter().map(|s| log_file(&s.name)))
            .collect()
    }

    /// Runs every (case, planner, seed) on the worker threads, then plans each figure's
    /// paths; see the crate documentation.
    ///
    /// # Errors
    /// [`BenchError::Threads`] when the worker threads cannot start.
    pub fn run(&self, progress: &dyn Progress) -> Result<Report, BenchError> {
        let pool = self.pool()?;
        let started = Instant::now();
        let work = runs::work(self);
        let runs = pool.install(|| runs::run_items(self, &work, progress));
        if self.cancelled() {
            return Err(BenchError::Cancelled);
        }
        let total_s = started.elapsed().as_secs_f64();
        Ok(pool.install(|| self.report(&runs, total_s, pool.current_num_threads())))
    }

    /// The worker threads: `jobs` of them, or one per core.
    fn pool(&self) -> Result<rayon::ThreadPool, BenchError> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.jobs.unwrap_or(0))
            .build()
            .map_err(BenchError::Threads)
    }

    /// The files and figures of `runs` (every run, in the canonical order), which took
    /// `total_s` of wall time on `threads` threads.
    fn report(&self, runs: &[runs::RunRecord], total_s: f64, threads: usize) -> Report {
        let host = host::Host::here();
        // The summary first: its peak memory is the timed runs', not the figures'.
        let mut md = markdown::summary(self, runs, total_s, threads);
        let figures = runs::figures(self);
        md.push_str(&markdown::missing_figures(self, &figures));
        let mut files = vec![
            (RUNS_FILE.to_string(), runs::runs_csv(self, runs)),
            (SUMMARY_FILE.to_string(), md.into_bytes()),
        ];
        for (i, s) in self.scenarios.iter().enumerate() {
            let log = ompl::ompl_log(self, i, runs, &host);
            files.push((log_file(&s.name), log.into_bytes()));
        }
        Report { files, figures }
    }
}

/// Whether a cancel flag (a benchmark's, the episodes') has been set.
pub(crate) fn is_set(flag: Option<&std::sync::Arc<std::sync::atomic::AtomicBool>>) -> bool {
    flag.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
}

/// The seeds, the time limit and the clearance weight within their ranges (a library
/// caller's or a shard file's options are not the flags' parsed ones).
fn check_numbers(o: &Options, seeds: &RangeInclusive<u64>) -> Result<(), BenchError> {
    parse_seeds(&format!("{}..{}", seeds.start(), seeds.end()))
        .map_err(|e| BenchError::Option(format!("--seeds: {e}")))?;
    for (field, flag, value) in [
        ("planner.time_limit", "--time-limit", o.time_limit),
        (
            "planner.clearance_weight",
            "--clearance-weight",
            o.clearance_weight,
        ),
    ] {
        if let Some(v) = value {
            scenario::ranges::check(field, v)
                .map_err(|e| BenchError::Option(format!("{flag}: {e}")))?;
        }
    }
    Ok(())
}

/// The budget as a duration, within (0, [`MAX_BUDGET_MS`]].
fn budget(ms: f64) -> Result<Duration, BenchError> {
    if !(ms.is_finite() && ms > 0.0 && ms <= MAX_BUDGET_MS) {
        return Err(BenchError::Budget(ms));
    }
    Ok(Duration::from_secs_f64(ms / 1e3))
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
) -> Result<(), BenchError> {
    for (i, p) in planners.iter().enumerate() {
        if planners[..i].contains(p) {
            return Err(BenchError::PlannerTwice(p.name()));
        }
    }
    for (i, s) in scenarios.iter().enumerate() {
        if let Some(t) = scenarios[..i]
            .iter()
            .find(|t| file_stem(&t.name) == file_stem(&s.name))
        {
            return Err(BenchError::SameLog {
                stem: file_stem(&s.name),
                first: shown(&t.name),
                second: shown(&s.name),
            });
        }
    }
    let per =
        usize::try_from(seeds.end() - seeds.start()).map_or(usize::MAX, |n| n.saturating_add(1));
    let runs = per
        .saturating_mul(planners.len())
        .saturating_mul(scenarios.len())
        .saturating_mul(pairs.max(1));
    if runs > MAX_RUNS {
        return Err(BenchError::TooManyRuns(runs));
    }
    if let Some(j) = jobs
        && !(1..=MAX_JOBS).contains(&j)
    {
        return Err(BenchError::Jobs(j));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
