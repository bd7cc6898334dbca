//! Planning and driving: `plan` (what `diffbot plan` does), `drive` (what `diffbot track`
//! does, and with `plan` what `diffbot run` does), and what they return. The file texts
//! are the command line's to the byte; reports are computed when first asked for, so a
//! plan from Python costs the planner's time and little more.

use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Instant;

use pyo3::prelude::*;
use pyo3::types::PyByteArray;

use crate::columns::columns;
use crate::errors;
use crate::scenarios::{Scenario, in_range};

/// A path: planned (with its tree and report), or read from a path file.
#[pyclass(frozen, module = "diffbot._diffbot")]
#[derive(Debug)]
pub struct Planned {
    scenario: Scenario,
    /// The seed it was planned with (the scenario's when read from a file).
    #[pyo3(get)]
    seed: u64,
    path: model::Path,
    plan: Option<planning::Plan>,
    /// Wall time of the planner call alone (s); None for a path read from a file.
    #[pyo3(get)]
    planning_time_s: Option<f64>,
    report: OnceLock<String>,
}

#[pymethods]
impl Planned {
    /// The path file's text (`diffbot plan -o`).
    fn path_csv(&self) -> String {
        self.path.to_csv()
    }

    /// The tree file's text (`--tree`); None for a path read from a file.
    fn tree_csv(&self) -> Option<String> {
        self.plan.as_ref().map(|p| p.planned.tree_csv())
    }

    /// The plan report's JSON (`--report`, `run`'s NAME.plan.json); None for a path read
    /// from a file.
    fn report_json(&self, py: Python<'_>) -> Option<String> {
        let plan = self.plan.as_ref()?;
        let s = &self.scenario.inner;
        // The report measures the path's clearance: with the GIL released.
        Some(py.detach(|| {
            self.report
                .get_or_init(|| mission::PlanReport::new(s, self.seed, plan).to_json())
                .clone()
        }))
    }

    /// The path file's columns (see `csv_columns`), straight from the samples: the file
    /// writes each number in its shortest round-trip form, so these are its bits.
    fn path_columns<'py>(&self, py: Python<'py>) -> Vec<(String, &'static str, Bound<'py, PyAny>)> {
        let samples = self.path.samples();
        let fields: [fn(&model::PathSample) -> f64; 6] = [
            |s| s.t,
            |s| s.pose.x,
            |s| s.pose.y,
            |s| s.pose.theta,
            |s| s.command.v,
            |s| s.command.omega,
        ];
        model::PATH_HEADER
            .split(',')
            .zip(fields)
            .map(|(name, field)| {
                let bytes: Vec<u8> = samples
                    .iter()
                    .flat_map(|s| field(s).to_le_bytes())
                    .collect();
                (
                    name.to_string(),
                    "f8",
                    PyByteArray::new(py, &bytes).into_any(),
                )
            })
            .collect()
    }

    /// The path's length (m).
    #[getter]
    fn length(&self) -> f64 {
        self.path.length()
    }

    /// The path's duration (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.path.duration()
    }

    /// The planner's notes (what it could not honour), as the command line prints them.
    fn notes(&self) -> Vec<String> {
        self.plan
            .iter()
            .flat_map(|p| p.notes.iter().map(ToString::to_string))
            .collect()
    }
}

/// Plans `scenario` (`diffbot plan`): with its planner, or `planner`; with its seed, or
/// `seed`; `time_limit` (s) and `clearance_weight` override its `[planner]` fields.
#[pyfunction]
#[pyo3(signature = (scenario, planner = None, seed = None, time_limit = None, clearance_weight = None))]
pub fn plan(
    py: Python<'_>,
    scenario: &Scenario,
    planner: Option<&str>,
    seed: Option<u64>,
    time_limit: Option<f64>,
    clearance_weight: Option<f64>,
) -> PyResult<Planned> {
    let mut s = scenario.clone();
    if let Some(p) = planner {
        s = s.with_planner_named(py, p)?;
    }
    if let Some(t) = time_limit {
        in_range("planner.time_limit", t)?;
        s = s.changed(py, |x| x.with_time_limit(t));
    }
    if let Some(w) = clearance_weight {
        in_range("planner.clearance_weight", w)?;
        s = s.changed(py, |x| x.with_clearance_weight(w));
    }
    let seed = seed.unwrap_or(s.inner.seed);
    let inner = &s.inner;
    let (result, elapsed) = py.detach(|| {
        let t0 = Instant::now();
        let result = mission::plan(inner, seed);
        (result, t0.elapsed().as_secs_f64())
    });
    let plan = result.map_err(|e| errors::plan(inner, &s.file_name(), &e))?;
    Ok(Planned {
        path: plan.path.clone(),
        plan: Some(plan),
        scenario: s,
        seed,
        planning_time_s: Some(elapsed),
        report: OnceLock::new(),
    })
}

/// Reads a path file for `scenario` and checks it as `diffbot track` does.
#[pyfunction]
pub fn read_path(py: Python<'_>, scenario: &Scenario, file: PathBuf) -> PyResult<Planned> {
    let s = &scenario.inner;
    let path = py.detach(|| -> Result<model::Path, String> {
        let name = file.display();
        let text = scenario::read_capped(&file, 1 << 30).map_err(|e| format!("{name}: {e}"))?;
        let path =
            model::Path::from_csv(&text).map_err(|e| format!("{name}: not a path file: {e}"))?;
        mission::check_path_file(&path, s).map_err(|e| format!("{name}: {e}"))?;
        if let Err(e) = mission::check_path(s, &path) {
            return Err(match e {
                mission::MissionError::TooClose { segment, .. } => {
                    format!("{name}: line {}: {e}", segment + 2)
                }
                other => format!("{name}: {other}"),
            });
        }
        Ok(path)
    });
    Ok(Planned {
        path: path.map_err(errors::input)?,
        plan: None,
        scenario: scenario.clone(),
        seed: s.seed,
        planning_time_s: None,
        report: OnceLock::new(),
    })
}

/// A drive along a path: the simulation and, when it navigated, the navigator's report.
#[pyclass(frozen, module = "diffbot._diffbot")]
#[derive(Debug)]
pub struct Driven {
    scenario: Scenario,
    /// The simulator's seed.
    #[pyo3(get)]
    seed: u64,
    driven: mission::Driven,
}

#[pymethods]
impl Driven {
    /// The track log's text (`diffbot track -o`, `run`'s NAME.track.csv).
    fn track_csv(&self, py: Python<'_>) -> String {
        py.detach(|| self.driven.run.to_csv())
    }

    /// The run summary's JSON (`--summary`, `run`'s NAME.summary.json).
    fn summary_json(&self, py: Python<'_>) -> String {
        py.detach(|| self.driven.report(&self.scenario.inner).to_json())
    }

    /// The localizer's moments (`run`'s NAME.localization.csv); None when the run did
    /// not localize.
    fn localization_csv(&self, py: Python<'_>) -> Option<String> {
        let run = &self.driven.run;
        self.scenario
            .inner
            .localizes()
            .then(|| py.detach(|| sim::snapshots_csv(&run.localization)))
    }

    /// The lidar's scans (`--scans`); None without a lidar.
    fn scans_csv(&self, py: Python<'_>) -> Option<String> {
        let run = &self.driven.run;
        self.scenario
            .inner
            .monitor()
            .map(|_| py.detach(|| run.scans_csv()))
    }

    /// The track log's columns (see `csv_columns`).
    fn track_columns<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Vec<(String, &'static str, Bound<'py, PyAny>)>> {
        columns(py, &self.track_csv(py))
    }

    /// The goal was reached without contact (the command line's exit code 0).
    #[getter]
    fn succeeded(&self) -> bool {
        self.driven.succeeded()
    }
}

/// Drives `path` (a `Planned`) in `scenario`'s true world with `seed` (the scenario's
/// when None): blind along it, or navigating when the scenario navigates.
#[pyfunction]
#[pyo3(signature = (scenario, path, seed = None))]
pub fn drive(
    py: Python<'_>,
    scenario: &Scenario,
    path: &Planned,
    seed: Option<u64>,
) -> PyResult<Driven> {
    let seed = seed.unwrap_or(scenario.inner.seed);
    let s = &scenario.inner;
    let file = scenario.file_name();
    let driven = py.detach(|| {
        // A path planned for another scenario (or read for one) is checked as a path
        // file is: it must start at this start, end at this goal and keep clear here.
        if !std::sync::Arc::ptr_eq(s, &path.scenario.inner) {
            mission::check_path_file(&path.path, s)
                .map_err(|e| format!("{file}: the path is not this scenario's: {e}"))?;
            mission::check_path(s, &path.path)
                .map_err(|e| format!("{file}: the path is not this scenario's: {e}"))?;
        }
        mission::drive(s, &path.path, seed).map_err(|e| format!("{file}: {e}"))
    });
    let driven = driven.map_err(errors::input)?;
    Ok(Driven {
        scenario: scenario.clone(),
        seed,
        driven,
    })
}
