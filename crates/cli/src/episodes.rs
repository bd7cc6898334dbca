//! `diffbot episodes`: the navigation benchmark. For each scenario, its planned path, then
//! `--count` seeded episodes with 1 to 5 obstacles the map does not show dropped on or
//! near the path (a way always left, never on the start or goal) and `--walkers` people
//! crossing it; the robot navigates each in parallel. Writes every episode as CSV and a
//! table (Markdown, also printed): reached, collisions the robot caused, walkers that ran
//! into it standing, replans. Both are the same bytes for the same inputs; the replans'
//! wall time goes to `episodes-timing.csv` and standard output only.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use atomic_write::Outputs;
use benchmark::episodes::{self, MAX_EPISODES, MAX_WALKERS, Results, Setup};
use indicatif::{ProgressBar, ProgressStyle};

use crate::files::OutputFolder;
use scenario::Scenario;

/// The arguments of `diffbot episodes`.
#[derive(Debug, Clone, clap::Args)]
pub struct Options {
    /// Scenario files (TOML).
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Episodes per scenario (seeds 0..count).
    #[arg(long, default_value_t = episodes::DEFAULT_COUNT)]
    pub count: u64,
    /// People crossing the path in each episode.
    #[arg(long, default_value_t = episodes::DEFAULT_WALKERS)]
    pub walkers: usize,
    /// Output folder.
    #[arg(long, default_value = episodes::DEFAULT_OUT)]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Simulator backend, overriding the scenarios' `[sim] backend`.
    #[arg(long, value_enum)]
    pub sim: Option<crate::SimBackend>,
}

/// `diffbot episodes`.
pub fn episodes(options: &Options) -> anyhow::Result<ExitCode> {
    let (files, out) = (options.scenarios.as_slice(), options.out.as_path());
    check(options)?;
    let setups = files
        .iter()
        .map(|f| {
            let s = Scenario::load_with(f, options.sim.map(Into::into))?.with_navigation();
            let setup = Setup::from_scenario(&s, options.walkers)
                .with_context(|| format!("{}: no path to drop obstacles on", f.display()))?;
            Ok((s, setup))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let (scenarios, setups): (Vec<Scenario>, Vec<Setup>) = setups.into_iter().unzip();
    let folder = OutputFolder::create(out)?;
    let mut outputs = Outputs::new();
    for s in &scenarios {
        outputs.inputs(&s.inputs())?;
    }
    let (csv_path, md_path) = (out.join("episodes.csv"), out.join("episodes.md"));
    let timing_path = out.join("episodes-timing.csv");
    for f in [&csv_path, &md_path, &timing_path] {
        outputs.declare(f)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let bar = ProgressBar::new(setups.len() as u64 * options.count);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} episodes, {elapsed} elapsed, {eta} left",
        )
        .expect("a valid template"),
    );
    let runs = pool.install(|| episodes::run_all(&setups, options.count, &|| bar.inc(1)));
    bar.finish_and_clear();
    let results: Vec<Results> = scenarios
        .iter()
        .zip(runs)
        .map(|(s, episodes)| Results {
            name: s.name.clone(),
            backend: s.sim.backend.as_str(),
            episodes,
        })
        .collect();
    outputs.put(&csv_path, &episodes::episodes_csv(&results))?;
    let md = episodes::table(&results, options.count, options.walkers);
    outputs.put(&md_path, md.as_bytes())?;
    outputs.put(&timing_path, &episodes::timing_csv(&results))?;
    crate::print::out(&md)?;
    crate::print::out(&episodes::timing_lines(&results))?;
    outputs.commit()?;
    folder.keep();
    Ok(ExitCode::SUCCESS)
}

/// The counts within their ranges.
fn check(options: &Options) -> anyhow::Result<()> {
    if !(1..=MAX_EPISODES).contains(&options.count) {
        anyhow::bail!(
            "--count must lie in 1..={MAX_EPISODES}, got {}",
            options.count
        );
    }
    if options.walkers > MAX_WALKERS {
        anyhow::bail!(
            "--walkers must be at most {MAX_WALKERS}, got {}",
            options.walkers
        );
    }
    if let Some(j) = options.jobs
        && !(1..=benchmark::MAX_JOBS).contains(&j)
    {
        anyhow::bail!("--jobs must lie in 1..={}, got {j}", benchmark::MAX_JOBS);
    }
    Ok(())
}
