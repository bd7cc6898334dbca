//! `diffbot episodes`: the navigation benchmark. For each scenario, its planned path, then
//! `--count` seeded episodes with 1 to 5 obstacles the map does not show dropped on or
//! near the path (a way always left, never on the start or goal) and `--walkers` people
//! crossing it; the robot navigates each in parallel. Writes every episode as CSV and a
//! table (Markdown, also printed): reached, collisions the robot caused, walkers that ran
//! into it standing, replans. Both are the same bytes for the same inputs; the replans'
//! wall time goes to `episodes-timing.csv` and standard output only.

use std::fmt::Write as _;
use std::path::{Path as FsPath, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use atomic_write::Outputs;
use indicatif::{ProgressBar, ProgressStyle};
use mission::episodes::{self, Episode, Setup};
use rayon::prelude::*;

use crate::commands::OutputFolder;
use benchmark::stats::{quantile, sorted};
use scenario::Scenario;

/// Most episodes per scenario.
pub const MAX_EPISODES: u64 = 100_000;
/// Most walkers per episode.
pub const MAX_WALKERS: usize = 20;

/// The arguments of `diffbot episodes`.
#[derive(Debug, Clone, clap::Args)]
pub struct Options {
    /// Scenario files (TOML).
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Episodes per scenario (seeds 0..count).
    #[arg(long, default_value_t = 500)]
    pub count: u64,
    /// People crossing the path in each episode.
    #[arg(long, default_value_t = 0)]
    pub walkers: usize,
    /// Output folder.
    #[arg(long, default_value = "out/episodes")]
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
    let setups = files
        .iter()
        .map(|f| setup(f, options))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let folder = OutputFolder::create(out)?;
    let mut outputs = Outputs::new();
    for (s, _) in &setups {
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
    let results = pool.install(|| run_all(&setups, options.count));
    outputs.put(&csv_path, &episodes_csv(&setups, &results)?)?;
    let md = table(&setups, &results, options);
    outputs.put(&md_path, md.as_bytes())?;
    outputs.put(&timing_path, &timing_csv(&setups, &results)?)?;
    crate::print::out(&md)?;
    crate::print::out(&timing_lines(&setups, &results))?;
    outputs.commit()?;
    folder.keep();
    Ok(ExitCode::SUCCESS)
}

/// A scenario, its planned path and the navigator's settings.
fn setup(file: &FsPath, options: &Options) -> anyhow::Result<(Scenario, Setup)> {
    let s = Scenario::load_with(file, options.sim.map(Into::into))?.with_navigation();
    let plan = planning::plan(&s.problem(), s.algorithm, &s.planner, s.seed)
        .with_context(|| format!("{}: no path to drop obstacles on", file.display()))?;
    let setup = Setup {
        known: s.world.clone(),
        robot: s.robot,
        start: s.start,
        goal: s.goal,
        path: plan.path,
        tracker: s.tracker,
        sim: s.sim,
        nav: s.navigation.expect("with_navigation sets it"),
        walkers: options.walkers,
    };
    Ok((s, setup))
}

/// Every episode of every scenario, in parallel, in order.
fn run_all(setups: &[(Scenario, Setup)], count: u64) -> Vec<Vec<Episode>> {
    let bar = ProgressBar::new(setups.len() as u64 * count);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} episodes, {elapsed} elapsed, {eta} left",
        )
        .expect("a valid template"),
    );
    let results = setups
        .iter()
        .map(|(_, setup)| {
            (0..count)
                .into_par_iter()
                .map(|i| {
                    let e = episodes::run(setup, i);
                    bar.inc(1);
                    e
                })
                .collect()
        })
        .collect();
    bar.finish_and_clear();
    results
}

/// `episodes.csv`: one line per episode, quoted where a field needs it (RFC 4180: a
/// reason holds commas), through the csv crate as `bench-runs.csv` is.
fn episodes_csv(setups: &[(Scenario, Setup)], results: &[Vec<Episode>]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "scenario",
        "episode",
        "obstacles",
        "walkers",
        "reached",
        "collided",
        "hit_while_stopped",
        "replans",
        "failed_replans",
        "recoveries",
        "monitor_stops",
        "min_clearance_unknown",
        "min_clearance_walkers",
        "duration",
        "reason",
    ])?;
    for ((s, _), episodes) in setups.iter().zip(results) {
        for e in episodes {
            let mut record = vec![s.name.clone(), e.index.to_string()];
            record.extend([e.obstacles, e.walkers].map(|n| n.to_string()));
            record.extend([e.reached, e.collided].map(|b| b.to_string()));
            record.extend(
                [
                    e.hit_while_stopped,
                    e.replans,
                    e.failed_replans,
                    e.recoveries,
                    e.monitor_stops,
                ]
                .map(|n| n.to_string()),
            );
            record.extend(
                [e.min_clearance_unknown, e.min_clearance_walkers, e.duration]
                    .map(|x| x.to_string()),
            );
            record.push(e.reason.clone());
            w.write_record(&record)?;
        }
    }
    w.into_inner()
        .map_err(|e| anyhow::anyhow!("episodes.csv: {e}"))
}

/// `episodes-timing.csv`: the wall time of every replan, one row each. Kept apart from
/// the results, which are the same bytes for the same inputs; these never are.
fn timing_csv(setups: &[(Scenario, Setup)], results: &[Vec<Episode>]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["scenario", "episode", "replan", "planning_ms"])?;
    for ((s, _), episodes) in setups.iter().zip(results) {
        for e in episodes {
            for (k, ms) in e.planning_ms.iter().enumerate() {
                w.write_record([
                    &s.name,
                    &e.index.to_string(),
                    &k.to_string(),
                    &ms.to_string(),
                ])?;
            }
        }
    }
    w.into_inner()
        .map_err(|e| anyhow::anyhow!("episodes-timing.csv: {e}"))
}

/// The replan times per scenario, for standard output (wall time: not in the results).
fn timing_lines(setups: &[(Scenario, Setup)], results: &[Vec<Episode>]) -> String {
    let mut text = String::new();
    for ((s, _), episodes) in setups.iter().zip(results) {
        let times = sorted(episodes.iter().flat_map(|e| e.planning_ms.iter().copied()));
        if times.is_empty() {
            let _ = writeln!(text, "{}: no replans", crate::shown(&s.name));
        } else {
            let _ = writeln!(
                text,
                "{}: {} replans, planning time median {:.2} ms, p95 {:.2} ms (wall time)",
                crate::shown(&s.name),
                times.len(),
                quantile(&times, 0.5),
                quantile(&times, 0.95)
            );
        }
    }
    text
}

/// The Markdown table, one row per scenario.
fn table(setups: &[(Scenario, Setup)], results: &[Vec<Episode>], options: &Options) -> String {
    let mut md = format!(
        "# Navigation episodes\n\n{} episodes per scenario, 1 to 5 unknown obstacles on or near the path, {} walker(s) crossing at up to 0.5 m/s.\n\n",
        options.count, options.walkers
    );
    md.push_str("| scenario | backend | episodes | reached | collisions (robot's) | hit while stopped | not reached | replans / episode | recoveries | min clearance to unknown |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for ((s, _), episodes) in setups.iter().zip(results) {
        let n = episodes.len() as f64;
        let reached = episodes.iter().filter(|e| e.reached).count();
        let collided = episodes.iter().filter(|e| e.collided).count();
        let stopped_hits: usize = episodes.iter().map(|e| e.hit_while_stopped).sum();
        let missed = episodes.iter().filter(|e| !e.reached).count();
        let replans: usize = episodes.iter().map(|e| e.replans).sum();
        let recoveries: usize = episodes.iter().map(|e| e.recoveries).sum();
        let clearance = episodes
            .iter()
            .map(|e| e.min_clearance_unknown)
            .fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} % | {collided} | {stopped_hits} | {missed} | {:.2} | {recoveries} | {clearance:.3} m |",
            crate::shown(&s.name).replace('|', "\\|"),
            s.sim.backend.as_str(),
            episodes.len(),
            100.0 * reached as f64 / n,
            replans as f64 / n,
        );
    }
    let failures: Vec<String> = setups
        .iter()
        .zip(results)
        .flat_map(|((s, _), episodes)| {
            episodes
                .iter()
                .filter(|e| !e.reached || e.collided)
                .map(move |e| {
                    format!(
                        "- {} episode {}: {}{}",
                        crate::shown(&s.name),
                        e.index,
                        if e.collided { "COLLIDED; " } else { "" },
                        if e.reason.is_empty() {
                            "reached the goal"
                        } else {
                            &e.reason
                        }
                    )
                })
        })
        .collect();
    if !failures.is_empty() {
        md.push_str("\nEpisodes that did not reach the goal, or collided:\n\n");
        for f in failures.iter().take(50) {
            md.push_str(f);
            md.push('\n');
        }
    }
    md
}
