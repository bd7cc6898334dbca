//! The exceptions, one per exit code of the command line: `InputError` where `diffbot`
//! exits 2 on bad input, `NoPathError` where `plan` exits 1, `OutputError` where an output
//! could not be written. Their messages are the command line's.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    _diffbot,
    DiffbotError,
    PyException,
    "Every error diffbot raises."
);
create_exception!(
    _diffbot,
    InputError,
    DiffbotError,
    "Bad input: a scenario, a path file, a shard or an argument (the command line's exit code 2). The message names the file and the field or line."
);
create_exception!(
    _diffbot,
    NoPathError,
    DiffbotError,
    "No path within the budget or the time limit, or the start and goal not connected (plan's exit code 1)."
);
create_exception!(
    _diffbot,
    OutputError,
    DiffbotError,
    "An output could not be written, or would replace an input; nothing was written."
);

/// Adds the exceptions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DiffbotError", py.get_type::<DiffbotError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("NoPathError", py.get_type::<NoPathError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    Ok(())
}

/// Bad input, with `error`'s message.
pub fn input(error: impl std::fmt::Display) -> PyErr {
    InputError::new_err(error.to_string())
}

/// An output not written.
pub fn output(error: impl std::fmt::Display) -> PyErr {
    OutputError::new_err(error.to_string())
}

/// A planner error as the command line reports it: no path (named by the scenario), or
/// bad input (named by the scenario's file).
pub fn plan(s: &scenario::Scenario, file: &str, e: &planning::PlanError) -> PyErr {
    if e.is_no_path() {
        NoPathError::new_err(format!("{}: {e}", scenario::shown(&s.name)))
    } else {
        InputError::new_err(format!("{file}: {e}"))
    }
}
