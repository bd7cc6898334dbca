//! The benchmark from Python: whole (`bench_files`), one shard of it (`bench_shard`, what
//! a Ray task or a job array runs), and the shards merged (`bench_merge`); and
//! `write_files`, which commits any set of files together, as the command line does.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::errors;

/// A flag that stops a benchmark or an episodes run early: the Python layer sets it
/// on KeyboardInterrupt (the work runs on a thread of its own meanwhile).
#[pyclass(frozen, module = "diffbot._diffbot")]
#[derive(Debug, Default)]
pub struct Cancel(Arc<AtomicBool>);

#[pymethods]
impl Cancel {
    #[new]
    fn new() -> Self {
        Self::default()
    }

    /// Asks the run to stop; it raises InputError("interrupted") soon after.
    fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

fn flag(cancel: Option<&Cancel>) -> Arc<AtomicBool> {
    cancel.map_or_else(Arc::default, |c| Arc::clone(&c.0))
}

/// A file by name, with its bytes.
type File<'py> = (String, Bound<'py, PyBytes>);

/// `benchmark::Options` from the JSON object the Python layer sends; a field that is
/// absent or null takes the command line's default.
fn options(json: &str) -> PyResult<benchmark::Options> {
    let bad = |field: &str, what: &str| errors::input(format!("bench: {field}: {what}"));
    let v: serde_json::Value =
        serde_json::from_str(json).map_err(|e| errors::input(format!("bench: {e}")))?;
    let field = |name: &str| v.get(name).filter(|x| !x.is_null());
    let mut o = benchmark::Options {
        version: env!("DIFFBOT_VERSION").to_string(),
        ..benchmark::Options::default()
    };
    let files = field("scenarios")
        .and_then(|s| s.as_array())
        .ok_or_else(|| bad("scenarios", "a list of scenario files is needed"))?;
    o.scenarios = files
        .iter()
        .map(|f| {
            f.as_str()
                .map(PathBuf::from)
                .ok_or_else(|| bad("scenarios", "each must be a file name"))
        })
        .collect::<PyResult<_>>()?;
    if let Some(p) = field("planners") {
        let names = p
            .as_array()
            .ok_or_else(|| bad("planners", "a list of planner names"))?;
        o.planners = names
            .iter()
            .map(|n| {
                n.as_str()
                    .and_then(planning::Algorithm::from_name)
                    .ok_or_else(|| {
                        bad(
                            "planners",
                            &format!("{n} is no planner ({})", planning::Algorithm::names()),
                        )
                    })
            })
            .collect::<PyResult<_>>()?;
    }
    if let Some(s) = field("seeds") {
        let pair = s
            .as_array()
            .and_then(|a| Some((a.first()?.as_u64()?, a.get(1)?.as_u64()?)));
        let (a, b) = pair.ok_or_else(|| bad("seeds", "[first, last], inclusive"))?;
        o.seeds = Some(benchmark::parse_seeds(&format!("{a}..{b}")).map_err(|e| bad("seeds", &e))?);
    }
    let number = |name: &str| -> PyResult<Option<f64>> {
        field(name)
            .map(|x| x.as_f64().ok_or_else(|| bad(name, "a number")))
            .transpose()
    };
    let whole = |name: &str| -> PyResult<Option<u64>> {
        field(name)
            .map(|x| x.as_u64().ok_or_else(|| bad(name, "a whole number")))
            .transpose()
    };
    o.budget_ms = number("budget_ms")?.unwrap_or(o.budget_ms);
    o.time_limit = number("time_limit")?;
    if let Some(t) = o.time_limit {
        crate::scenarios::in_range("planner.time_limit", t)?;
    }
    o.clearance_weight = number("clearance_weight")?;
    if let Some(w) = o.clearance_weight {
        crate::scenarios::in_range("planner.clearance_weight", w)?;
    }
    o.jobs = whole("jobs")?.map(|j| usize::try_from(j).unwrap_or(usize::MAX));
    o.pairs = whole("pairs")?.map(|n| usize::try_from(n).unwrap_or(usize::MAX));
    o.pair_seed = whole("pair_seed")?.unwrap_or(o.pair_seed);
    Ok(o)
}

fn bench_error(e: benchmark::BenchError) -> PyErr {
    match e {
        benchmark::BenchError::Figure(f) => errors::output(format!("drawing a figure: {f}")),
        other => errors::input(other),
    }
}

/// Every file of a report, figures included, and its summary table.
fn report_files<'py>(
    py: Python<'py>,
    bench: &benchmark::Benchmark,
    report: &benchmark::Report,
) -> PyResult<Vec<File<'py>>> {
    let figures = py
        .detach(|| report.figure_files(bench))
        .map_err(bench_error)?;
    Ok(report
        .files
        .iter()
        .chain(&figures)
        .map(|(name, bytes)| (name.clone(), PyBytes::new(py, bytes)))
        .collect())
}

/// `bench_files(options_json)`: the whole benchmark (`diffbot bench`): its files and
/// figures by name, and the files it read.
#[pyfunction]
#[pyo3(signature = (options_json, cancel = None))]
pub fn bench_files<'py>(
    py: Python<'py>,
    options_json: &str,
    cancel: Option<&Cancel>,
) -> PyResult<(Vec<File<'py>>, Vec<PathBuf>)> {
    let o = options(options_json)?;
    let stop = flag(cancel);
    let (bench, report) = py
        .detach(|| {
            let bench = benchmark::Benchmark::prepare(&o)?.with_cancel(stop);
            let report = bench.run(&())?;
            Ok((bench, report))
        })
        .map_err(bench_error)?;
    let inputs = bench.inputs().into_iter().map(PathBuf::from).collect();
    Ok((report_files(py, &bench, &report)?, inputs))
}

/// `bench_check(options_json)`: the benchmark's request checked and its scenarios
/// loaded, as before any run; the files it reads.
#[pyfunction]
pub fn bench_check(py: Python<'_>, options_json: &str) -> PyResult<Vec<PathBuf>> {
    let o = options(options_json)?;
    let bench = py
        .detach(|| benchmark::Benchmark::prepare_shard(&o))
        .map_err(bench_error)?;
    Ok(bench.inputs().into_iter().map(PathBuf::from).collect())
}

/// `bench_shard(options_json, index, count)`: shard `index` (1-based) of `count` of the
/// benchmark (`diffbot bench --shard I/N`): the shard file's name and bytes.
#[pyfunction]
#[pyo3(signature = (options_json, index, count, cancel = None))]
pub fn bench_shard<'py>(
    py: Python<'py>,
    options_json: &str,
    index: usize,
    count: usize,
    cancel: Option<&Cancel>,
) -> PyResult<File<'py>> {
    let o = options(options_json)?;
    let shard = shard(index, count)?;
    let stop = flag(cancel);
    let bytes = py
        .detach(|| {
            benchmark::Benchmark::prepare_shard(&o)?
                .with_cancel(stop)
                .run_shard(&o, shard, &())
        })
        .map_err(bench_error)?;
    Ok((shard.file_name(), PyBytes::new(py, &bytes)))
}

/// `bench_merge(shards)`: shard files `(name, bytes)` merged (`diffbot merge`) into the
/// unsharded benchmark's files and figures, and the files it read (which no output may
/// replace).
#[pyfunction]
pub fn bench_merge<'py>(
    py: Python<'py>,
    shards: Vec<(PathBuf, Vec<u8>)>,
) -> PyResult<(Vec<File<'py>>, Vec<PathBuf>)> {
    let (bench, report) = py
        .detach(|| benchmark::merge(&shards))
        .map_err(bench_error)?;
    let inputs = bench.inputs().into_iter().map(PathBuf::from).collect();
    Ok((report_files(py, &bench, &report)?, inputs))
}

/// `write_files(files, inputs)`: writes every `(path, bytes)` together or none of them
/// (each staged beside its destination, then renamed), refusing a destination that is
/// one of `inputs`, a device, a symlink or named twice.
#[pyfunction]
pub fn write_files(
    py: Python<'_>,
    files: Vec<(PathBuf, Vec<u8>)>,
    inputs: Vec<PathBuf>,
) -> PyResult<()> {
    py.detach(|| -> Result<(), atomic_write::WriteError> {
        let mut outputs = atomic_write::Outputs::new();
        outputs.inputs(&inputs.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
        for (dest, _) in &files {
            outputs.declare(dest)?;
        }
        for (dest, bytes) in &files {
            outputs.put(dest, bytes)?;
        }
        outputs.commit()
    })
    .map_err(errors::output)
}

/// The episodes request from the JSON object the Python layer sends.
fn episodes_request(json: &str) -> PyResult<benchmark::episodes::Request> {
    let bad = |field: &str, what: &str| errors::input(format!("episodes: {field}: {what}"));
    let v: serde_json::Value =
        serde_json::from_str(json).map_err(|e| errors::input(format!("episodes: {e}")))?;
    let field = |name: &str| v.get(name).filter(|x| !x.is_null());
    let files = field("scenarios")
        .and_then(|s| s.as_array())
        .ok_or_else(|| bad("scenarios", "a list of scenario files is needed"))?;
    let scenarios = files
        .iter()
        .map(|f| {
            f.as_str()
                .map(PathBuf::from)
                .ok_or_else(|| bad("scenarios", "each must be a file name"))
        })
        .collect::<PyResult<_>>()?;
    let whole = |name: &str, default: u64| -> PyResult<u64> {
        field(name).map_or(Ok(default), |x| {
            x.as_u64().ok_or_else(|| bad(name, "a whole number"))
        })
    };
    let jobs = match field("jobs") {
        Some(j) => Some(j.as_u64().ok_or_else(|| bad("jobs", "a whole number"))?),
        None => None,
    };
    Ok(benchmark::episodes::Request {
        scenarios,
        count: whole("count", benchmark::episodes::DEFAULT_COUNT)?,
        walkers: usize::try_from(whole(
            "walkers",
            benchmark::episodes::DEFAULT_WALKERS as u64,
        )?)
        .unwrap_or(usize::MAX),
        jobs: jobs.map(|j| usize::try_from(j).unwrap_or(usize::MAX)),
        sim: field("sim").and_then(|s| s.as_str()).map(str::to_string),
    })
}

/// `episodes_files(request_json)`: the navigation benchmark (`diffbot episodes`): its
/// files by name, and the files it read.
#[pyfunction]
#[pyo3(signature = (request_json, cancel = None))]
pub fn episodes_files<'py>(
    py: Python<'py>,
    request_json: &str,
    cancel: Option<&Cancel>,
) -> PyResult<(Vec<File<'py>>, Vec<PathBuf>)> {
    let r = episodes_request(request_json)?;
    let stop = flag(cancel);
    let (files, inputs) = py
        .detach(|| {
            let prepared = benchmark::episodes::Prepared::prepare(&r)?.with_cancel(stop);
            let results = prepared.run(&|| {})?;
            let inputs: Vec<PathBuf> = prepared.inputs().into_iter().map(PathBuf::from).collect();
            Ok::<_, benchmark::episodes::EpisodesError>((prepared.files(&results), inputs))
        })
        .map_err(errors::input)?;
    Ok((named(py, &files), inputs))
}

/// `episodes_check(request_json)`: the episodes request checked, its scenarios loaded
/// and their paths planned, as before any episode; the files it reads.
#[pyfunction]
pub fn episodes_check(py: Python<'_>, request_json: &str) -> PyResult<Vec<PathBuf>> {
    let r = episodes_request(request_json)?;
    let prepared = py
        .detach(|| benchmark::episodes::Prepared::prepare(&r))
        .map_err(errors::input)?;
    Ok(prepared.inputs().into_iter().map(PathBuf::from).collect())
}

/// `episodes_shard(request_json, index, count)`: shard `index` of `count` of the
/// episodes (`diffbot episodes --shard I/N`): the shard file's name and bytes.
#[pyfunction]
#[pyo3(signature = (request_json, index, count, cancel = None))]
pub fn episodes_shard<'py>(
    py: Python<'py>,
    request_json: &str,
    index: usize,
    count: usize,
    cancel: Option<&Cancel>,
) -> PyResult<File<'py>> {
    let r = episodes_request(request_json)?;
    let shard = shard(index, count)?;
    let stop = flag(cancel);
    let bytes = py
        .detach(|| {
            benchmark::episodes::Prepared::prepare(&r)?
                .with_cancel(stop)
                .run_shard(shard, &|| {})
        })
        .map_err(errors::input)?;
    Ok((
        format!("episodes-shard-{index}-of-{count}.json"),
        PyBytes::new(py, &bytes),
    ))
}

/// `episodes_merge(shards)`: episodes shard files `(name, bytes)` merged (`diffbot
/// merge`) into the unsharded files, and the scenario files they name.
#[pyfunction]
pub fn episodes_merge<'py>(
    py: Python<'py>,
    shards: Vec<(PathBuf, Vec<u8>)>,
) -> PyResult<(Vec<File<'py>>, Vec<PathBuf>)> {
    let (files, inputs) = py
        .detach(|| {
            let m = benchmark::episodes::merge(&shards)?;
            let files = benchmark::episodes::files(&m.request, &m.results);
            Ok::<_, benchmark::episodes::EpisodesError>((files, m.inputs))
        })
        .map_err(errors::input)?;
    Ok((named(py, &files), inputs))
}

/// Shard `index` of `count`, checked as `--shard I/N` is.
fn shard(index: usize, count: usize) -> PyResult<benchmark::Shard> {
    benchmark::Shard::parse(&format!("{index}/{count}"))
        .map_err(|e| errors::input(format!("shard: {e}")))
}

/// Files by name as Python bytes.
fn named<'py>(py: Python<'py>, files: &[(String, Vec<u8>)]) -> Vec<File<'py>> {
    files
        .iter()
        .map(|(name, bytes)| (name.clone(), PyBytes::new(py, bytes)))
        .collect()
}
