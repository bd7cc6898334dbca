//! `diffbot episodes`: the navigation benchmark. For each scenario, its planned path, then
//! `--count` seeded episodes with 1 to 5 obstacles the map does not show dropped on or
//! near the path (a way always left, never on the start or goal) and `--walkers` people
//! crossing it; the robot navigates each in parallel. Writes every episode as CSV and a
//! table (Markdown, also printed): reached, collisions the robot caused, walkers that ran
//! into it standing, replans. Both are the same bytes for the same inputs; the replans'
//! wall time goes to `episodes-timing.csv` and standard output only.

use std::path::{Path as FsPath, PathBuf};
use std::process::ExitCode;

use atomic_write::Outputs;
use benchmark::episodes::{self, Results};
use indicatif::{ProgressBar, ProgressStyle};

use crate::files::OutputFolder;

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
    /// Run only shard I of N (1-based) and write it as episodes-shard-I-of-N.json into
    /// --out; `diffbot merge` joins the N shard files into this command's files.
    #[arg(long, value_name = "I/N", value_parser = benchmark::Shard::parse)]
    pub shard: Option<benchmark::Shard>,
}

/// `diffbot episodes`.
pub fn episodes(options: &Options) -> anyhow::Result<ExitCode> {
    let out = options.out.as_path();
    let request = episodes::Request {
        scenarios: options.scenarios.clone(),
        count: options.count,
        walkers: options.walkers,
        jobs: options.jobs,
        sim: options
            .sim
            .map(|b| sim::Backend::from(b).as_str().to_string()),
    };
    let prepared = episodes::Prepared::prepare(&request)?;
    let folder = OutputFolder::create(out)?;
    let mut outputs = Outputs::new();
    outputs.inputs(&prepared.inputs())?;
    let units = prepared.scenarios.len() as u64 * options.count;
    // A shard runs every N-th episode of them.
    let shown = options.shard.map_or(units, |s| {
        (0..units).filter(|&g| s.owns(g as usize)).count() as u64
    });
    let bar = ProgressBar::new(shown);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} episodes, {elapsed} elapsed, {eta} left",
        )
        .expect("a valid template"),
    );
    if let Some(shard) = options.shard {
        let file = out.join(format!(
            "episodes-shard-{}-of-{}.json",
            shard.index, shard.count
        ));
        outputs.declare(&file)?;
        let bytes = prepared.run_shard(shard, &|| bar.inc(1))?;
        bar.finish_and_clear();
        outputs.put(&file, &bytes)?;
        crate::print::out(&format!("shard {shard} -> {}\n", file.display()))?;
        outputs.commit()?;
        folder.keep();
        return Ok(ExitCode::SUCCESS);
    }
    let results = prepared.run(&|| bar.inc(1))?;
    bar.finish_and_clear();
    write_results(&prepared.files(&results), &results, out, outputs)?;
    folder.keep();
    Ok(ExitCode::SUCCESS)
}

/// Stages the episodes' files in `out`, prints the table and the replans' times, and
/// commits them together.
pub fn write_results(
    files: &[(String, Vec<u8>)],
    results: &[Results],
    out: &FsPath,
    mut outputs: Outputs,
) -> anyhow::Result<()> {
    for (name, _) in files {
        outputs.declare(&out.join(name))?;
    }
    for (name, bytes) in files {
        outputs.put(&out.join(name), bytes)?;
        if name == "episodes.md" {
            crate::print::out(std::str::from_utf8(bytes).expect("the table is text"))?;
        }
    }
    crate::print::out(&episodes::timing_lines(results))?;
    outputs.commit()?;
    Ok(())
}

/// `diffbot merge` of episodes shards.
pub fn merge(shards: &[(PathBuf, Vec<u8>)], out: &FsPath) -> anyhow::Result<ExitCode> {
    let merged = episodes::merge(shards)?;
    let folder = OutputFolder::create(out)?;
    let mut outputs = Outputs::new();
    let names: Vec<&FsPath> = shards.iter().map(|(f, _)| f.as_path()).collect();
    outputs.inputs(&names)?;
    outputs.inputs(
        &merged
            .inputs
            .iter()
            .map(PathBuf::as_path)
            .collect::<Vec<_>>(),
    )?;
    let files = episodes::files(&merged.request, &merged.results);
    write_results(&files, &merged.results, out, outputs)?;
    folder.keep();
    Ok(ExitCode::SUCCESS)
}
