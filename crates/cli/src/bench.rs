//! `diffbot bench`: the flags of the [`benchmark`] library, its files written atomically
//! into the output folder with one comparison figure per scenario, and its summary
//! printed.

use std::path::{Path as FsPath, PathBuf};
use std::process::ExitCode;

use atomic_write::Outputs;
use indicatif::{ProgressBar, ProgressStyle};

use crate::files::OutputFolder;

/// `diffbot bench`'s arguments (the library's [`benchmark::Options`]).
#[derive(Debug, clap::Args)]
pub struct Options {
    /// Scenario files (TOML).
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Planners to run, comma-separated (rrt-seed, rrt, rrt-star, lattice) [default: all
    /// of them].
    #[arg(long, value_delimiter = ',', value_parser = crate::parse_planner)]
    pub planners: Option<Vec<planning::Algorithm>>,
    /// Seeds, as A..B (inclusive) or one number [default: 1..100, or 1 with --pairs].
    #[arg(long, value_parser = benchmark::parse_seeds)]
    pub seeds: Option<std::ops::RangeInclusive<u64>>,
    /// Time budget of the anytime planners per run, in milliseconds.
    #[arg(long, default_value_t = benchmark::DEFAULT_BUDGET_MS)]
    pub budget_ms: f64,
    /// Output folder.
    #[arg(long, default_value = benchmark::DEFAULT_OUT)]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Give up a run after this many seconds (default: each scenario's
    /// `[planner] time_limit`, else 60).
    #[arg(long, value_parser = crate::parse_time_limit)]
    pub time_limit: Option<f64>,
    /// What clearance is worth to every run, overriding each scenario's `[planner]
    /// clearance_weight` (0: shortest paths).
    #[arg(long, value_parser = crate::parse_clearance_weight)]
    pub clearance_weight: Option<f64>,
    /// Plan N start/goal pairs per scenario, drawn as Nav2's planner benchmark draws
    /// them (free cells at least 3 m apart, random headings), instead of its own; with
    /// it, --seeds defaults to 1.
    #[arg(long, value_name = "N")]
    pub pairs: Option<usize>,
    /// Seed of the --pairs draw.
    #[arg(long, default_value_t = benchmark::DEFAULT_PAIR_SEED, value_name = "S")]
    pub pair_seed: u64,
    /// Run only shard I of N (1-based) and write it as bench-shard-I-of-N.json into
    /// --out; `diffbot merge` joins the N shard files into this command's files.
    #[arg(long, value_name = "I/N", value_parser = benchmark::Shard::parse)]
    pub shard: Option<benchmark::Shard>,
}

impl Options {
    /// The library's options: the flags, and the library's defaults where none is given.
    fn library(&self) -> benchmark::Options {
        let defaults = benchmark::Options::default();
        benchmark::Options {
            scenarios: self.scenarios.clone(),
            planners: self.planners.clone().unwrap_or(defaults.planners),
            seeds: self.seeds.clone(),
            budget_ms: self.budget_ms,
            jobs: self.jobs,
            time_limit: self.time_limit,
            clearance_weight: self.clearance_weight,
            pairs: self.pairs,
            pair_seed: self.pair_seed,
            version: crate::VERSION.to_string(),
        }
    }
}

/// The progress bar of the timed runs, on standard error.
struct Bar(ProgressBar);

impl benchmark::Progress for Bar {
    fn start(&self, runs: u64) {
        self.0.set_length(runs);
    }
    fn advance(&self) {
        self.0.inc(1);
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// `diffbot bench`: everything checked and every output declared before the work, then
/// the files and figures committed together.
pub fn command(o: &Options) -> anyhow::Result<ExitCode> {
    let library = o.library();
    // A shard bounds only its share of the cases; the whole benchmark bounds them all.
    let bench = match o.shard {
        Some(_) => benchmark::Benchmark::prepare_shard(&library)?,
        None => benchmark::Benchmark::prepare(&library)?,
    };
    let folder = OutputFolder::create(&o.out)?;
    let mut outputs = Outputs::new();
    for s in bench.scenarios() {
        outputs.inputs(&s.inputs())?;
    }
    if let Some(shard) = o.shard {
        let file = o.out.join(shard.file_name());
        outputs.declare(&file)?;
        let bytes = bench.run_shard(&library, shard, &bar())?;
        outputs.put(&file, &bytes)?;
        crate::print::out(&format!("shard {shard} -> {}\n", file.display()))?;
        outputs.commit()?;
        folder.keep();
        return Ok(ExitCode::SUCCESS);
    }
    for name in bench.file_names() {
        outputs.declare(&o.out.join(name))?;
    }
    let report = bench.run(&bar())?;
    write_report(&bench, &report, &o.out, outputs)?;
    folder.keep();
    Ok(ExitCode::SUCCESS)
}

/// The progress bar of the timed runs.
fn bar() -> Bar {
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, {eta} left")
            .expect("a valid template"),
    );
    Bar(bar)
}

/// `diffbot merge`: the shard files joined into the files the unsharded `bench` writes.
pub fn merge(shards: &[PathBuf], out: &FsPath) -> anyhow::Result<ExitCode> {
    let mut files = Vec::with_capacity(shards.len());
    for f in shards {
        let bytes = crate::files::read_text(f)?.into_bytes();
        files.push((f.clone(), bytes));
    }
    // The first file says which kind of shard they are; the merge checks the rest.
    let kind = serde_json::from_slice::<serde_json::Value>(&files[0].1)
        .ok()
        .and_then(|v| v["format"].as_str().map(str::to_string));
    if kind.as_deref() == Some(benchmark::episodes::EPISODES_SHARD_FORMAT) {
        return crate::episodes::merge(&files, out);
    }
    let (bench, report) = benchmark::merge(&files)?;
    let folder = OutputFolder::create(out)?;
    let mut outputs = Outputs::new();
    for s in bench.scenarios() {
        outputs.inputs(&s.inputs())?;
    }
    outputs.inputs(&shards.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
    for name in bench.file_names() {
        outputs.declare(&out.join(name))?;
    }
    write_report(&bench, &report, out, outputs)?;
    folder.keep();
    Ok(ExitCode::SUCCESS)
}

/// Stages a report's files and its comparison figures in `out`, prints its summary and
/// commits them together.
fn write_report(
    bench: &benchmark::Benchmark,
    report: &benchmark::Report,
    out: &FsPath,
    mut outputs: Outputs,
) -> anyhow::Result<()> {
    for (name, bytes) in &report.files {
        outputs.put(&out.join(name), bytes)?;
    }
    for (name, bytes) in report.figure_files(bench)? {
        let dest = out.join(name);
        outputs.declare(&dest)?;
        outputs.put(&dest, &bytes)?;
    }
    crate::print::out(report.summary())?;
    outputs.commit()?;
    Ok(())
}
