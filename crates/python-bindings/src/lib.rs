//! The native module of the Python package `diffbot` (`diffbot._diffbot`). It is thin:
//! every call goes to the libraries the command line uses (`scenario`, `mission`,
//! `benchmark`), so a plan, a track log or a benchmark from Python holds the same numbers
//! and writes the same bytes as `diffbot` for the same seed. The package's Python layer
//! (`python/diffbot`) turns the packed columns handed over here into numpy arrays.
//!
//! Work runs with the GIL released (`Python::detach`), so Python threads plan in
//! parallel; errors become Python exceptions carrying the command line's messages.
//!
//! ```python
//! import diffbot
//! s = diffbot.Scenario.load("scenarios/seed-1.toml")
//! result = diffbot.plan(s, planner="lattice", seed=1)
//! print(result.path.x[-1], result.report["path_length"])
//! ```

use pyo3::prelude::*;

mod columns;
mod errors;
mod runs;
mod scenarios;
mod sweeps;

/// `file_stem(name)`: the stem the command line names a scenario's files by.
#[pyfunction]
fn file_stem(name: &str) -> String {
    scenario::file_stem(name)
}

/// The module `diffbot._diffbot`.
#[pymodule]
fn _diffbot(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenarios::Pose>()?;
    m.add_class::<scenarios::Robot>()?;
    m.add_class::<scenarios::World>()?;
    m.add_class::<scenarios::Scenario>()?;
    m.add_class::<runs::Planned>()?;
    m.add_class::<runs::Driven>()?;
    m.add_class::<sweeps::Cancel>()?;
    m.add_function(wrap_pyfunction!(runs::plan, m)?)?;
    m.add_function(wrap_pyfunction!(runs::drive, m)?)?;
    m.add_function(wrap_pyfunction!(runs::read_path, m)?)?;
    m.add_function(wrap_pyfunction!(columns::csv_columns, m)?)?;
    m.add_function(wrap_pyfunction!(file_stem, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::bench_files, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::bench_check, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::bench_shard, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::bench_merge, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::episodes_files, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::episodes_check, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::episodes_shard, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::episodes_merge, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::write_files, m)?)?;
    Ok(())
}
