//! Scenarios and what they hold: `Scenario` (a checked scenario file, or its TOML text or
//! a dict of its tables), its `Robot`, its `World` and its `Pose`s.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyByteArray;

use crate::errors;

/// A pose: x, y (m) and heading theta (rad).
#[pyclass(frozen, module = "diffbot._diffbot", get_all, from_py_object)]
#[derive(Debug, Clone, Copy)]
pub struct Pose {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// rad.
    pub theta: f64,
}

#[pymethods]
impl Pose {
    #[new]
    #[pyo3(signature = (x, y, theta = 0.0))]
    fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    fn __repr__(&self) -> String {
        format!("Pose(x={}, y={}, theta={})", self.x, self.y, self.theta)
    }

    fn __eq__(&self, other: &Self) -> bool {
        (self.x, self.y, self.theta) == (other.x, other.y, other.theta)
    }

    /// (x, y, theta).
    fn as_tuple(&self) -> (f64, f64, f64) {
        (self.x, self.y, self.theta)
    }
}

impl From<model::Pose> for Pose {
    fn from(p: model::Pose) -> Self {
        Self {
            x: p.x,
            y: p.y,
            theta: p.theta,
        }
    }
}

impl From<Pose> for model::Pose {
    fn from(p: Pose) -> Self {
        model::Pose::new(p.x, p.y, p.theta)
    }
}

/// A differential-drive robot's numbers (SI units).
#[pyclass(frozen, module = "diffbot._diffbot", get_all)]
#[derive(Debug, Clone, Copy)]
pub struct Robot {
    /// Wheel radius (m).
    pub wheel_radius: f64,
    /// Distance between the wheels (m).
    pub wheel_separation: f64,
    /// Top speed (m/s).
    pub v_max: f64,
    /// Top turn rate (rad/s).
    pub omega_max: f64,
    /// Radius of the disk the robot fits in (m).
    pub footprint_radius: f64,
    /// The disk's radius grown by the safety margin the planners keep (m).
    pub inflation: f64,
}

#[pymethods]
impl Robot {
    fn __repr__(&self) -> String {
        format!(
            "Robot(wheel_radius={}, wheel_separation={}, v_max={}, omega_max={}, footprint_radius={}, inflation={})",
            self.wheel_radius,
            self.wheel_separation,
            self.v_max,
            self.omega_max,
            self.footprint_radius,
            self.inflation
        )
    }
}

/// The world a scenario plans in: a room of shapes or a ROS map.
#[pyclass(frozen, module = "diffbot._diffbot")]
#[derive(Debug)]
pub struct World {
    scenario: Arc<scenario::Scenario>,
}

#[pymethods]
impl World {
    /// Width (m).
    #[getter]
    fn width(&self) -> f64 {
        self.scenario.world.width()
    }

    /// Height (m).
    #[getter]
    fn height(&self) -> f64 {
        self.scenario.world.height()
    }

    /// Whether it is a ROS map (an occupancy grid).
    #[getter]
    fn is_map(&self) -> bool {
        self.scenario.world.map().is_some()
    }

    /// The shapes' count (a map's cells aside).
    #[getter]
    fn obstacle_count(&self) -> usize {
        self.scenario.world.obstacles().len()
    }

    /// The exact clearance of a disk of `radius` at (x, y): the distance from its rim to
    /// the nearest obstacle or wall (m; below 0 where it overlaps one).
    #[pyo3(signature = (x, y, radius = 0.0))]
    fn clearance(&self, x: f64, y: f64, radius: f64) -> PyResult<f64> {
        if !(x.is_finite() && y.is_finite()) {
            return Err(errors::input(format!(
                "clearance: ({x}, {y}) is not a point"
            )));
        }
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(errors::input(format!(
                "clearance: radius must be a distance of at least 0, got {radius}"
            )));
        }
        Ok(self.scenario.world.exact_clearance(x, y, radius))
    }

    /// A map's cells as (bytes, cols, rows, resolution, (origin x, origin y)): one byte a
    /// cell, row by row from the bottom, 0 free, 100 occupied, 255 unknown (as
    /// nav_msgs/OccupancyGrid's -1); None in a room of shapes.
    #[allow(clippy::type_complexity)]
    fn grid<'py>(
        &self,
        py: Python<'py>,
    ) -> Option<(Bound<'py, PyByteArray>, usize, usize, f64, (f64, f64))> {
        let grid = self.scenario.world.map()?.grid();
        let bytes: Vec<u8> = grid
            .cells()
            .iter()
            .map(|c| match c {
                geometry::Cell::Free => 0,
                geometry::Cell::Occupied => 100,
                geometry::Cell::Unknown => 255,
            })
            .collect();
        let [ox, oy] = grid.origin();
        Some((
            PyByteArray::new(py, &bytes),
            grid.cols(),
            grid.rows(),
            grid.resolution(),
            (ox, oy),
        ))
    }
}

/// A checked scenario.
#[pyclass(frozen, module = "diffbot._diffbot")]
#[derive(Debug, Clone)]
pub struct Scenario {
    pub(crate) inner: Arc<scenario::Scenario>,
    /// The file it was read from, or named after, for messages.
    pub(crate) file: PathBuf,
}

/// The `sim` argument: a backend's name.
fn backend(sim: Option<&str>) -> PyResult<Option<sim::Backend>> {
    sim.map(|name| {
        sim::Backend::from_name(name).ok_or_else(|| {
            errors::input(format!(
                "sim: {name:?} is no simulator backend (kinematic, dynamic)"
            ))
        })
    })
    .transpose()
}

/// A value within the range of the scenario `field` it overrides, as the flags check it.
pub(crate) fn in_range(field: &str, value: f64) -> PyResult<()> {
    scenario::ranges::check(field, value).map_err(|e| errors::input(format!("{field}: {e}")))
}

impl Scenario {
    pub(crate) fn with(&self, s: scenario::Scenario) -> Self {
        Self {
            inner: Arc::new(s),
            file: self.file.clone(),
        }
    }

    pub(crate) fn file_name(&self) -> String {
        self.file.display().to_string()
    }

    /// A copy changed by `f`, made with the GIL released: a map's world is large to copy.
    pub(crate) fn changed(
        &self,
        py: Python<'_>,
        f: impl FnOnce(scenario::Scenario) -> scenario::Scenario + Send,
    ) -> Self {
        let inner = &self.inner;
        self.with(py.detach(|| f((**inner).clone())))
    }

    pub(crate) fn with_planner_named(&self, py: Python<'_>, planner: &str) -> PyResult<Self> {
        let a = planning::Algorithm::from_name(planner).ok_or_else(|| {
            errors::input(format!(
                "planner: {planner:?} is no planner ({})",
                planning::Algorithm::names()
            ))
        })?;
        Ok(self.changed(py, |s| s.with_algorithm(a)))
    }
}

#[pymethods]
impl Scenario {
    /// Reads and checks a scenario file; `sim` forces the simulator backend.
    #[staticmethod]
    #[pyo3(signature = (path, sim = None))]
    fn load(py: Python<'_>, path: PathBuf, sim: Option<&str>) -> PyResult<Self> {
        let backend = backend(sim)?;
        let s = py
            .detach(|| scenario::Scenario::load_with(&path, backend))
            .map_err(errors::input)?;
        Ok(Self {
            inner: Arc::new(s),
            file: path,
        })
    }

    /// A scenario from TOML text, as if read from `path` (relative map files are found
    /// beside it, and errors name it).
    #[staticmethod]
    #[pyo3(signature = (text, path = PathBuf::from("<string>.toml"), sim = None))]
    fn from_toml(py: Python<'_>, text: &str, path: PathBuf, sim: Option<&str>) -> PyResult<Self> {
        let backend = backend(sim)?;
        let s = py
            .detach(|| scenario::Scenario::from_toml(text, &path, backend))
            .map_err(errors::input)?;
        Ok(Self {
            inner: Arc::new(s),
            file: path,
        })
    }

    /// A scenario from the JSON text of its tables (what `Scenario.from_dict` sends).
    #[staticmethod]
    #[pyo3(signature = (text, path = PathBuf::from("<dict>.toml"), sim = None))]
    fn from_json(py: Python<'_>, text: &str, path: PathBuf, sim: Option<&str>) -> PyResult<Self> {
        let table: toml::Table = serde_json::from_str(text).map_err(|e| {
            errors::input(format!("{}: not a scenario's tables: {e}", path.display()))
        })?;
        let toml_text = toml::to_string(&table).map_err(|e| {
            errors::input(format!("{}: not a scenario's tables: {e}", path.display()))
        })?;
        Self::from_toml(py, &toml_text, path, sim)
    }

    /// Its name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The seed it plans and simulates with unless told otherwise.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// The start pose.
    #[getter]
    fn start(&self) -> Pose {
        self.inner.start.into()
    }

    /// The goal pose.
    #[getter]
    fn goal(&self) -> Pose {
        self.inner.goal.into()
    }

    /// Its planner's name.
    #[getter]
    fn planner(&self) -> &'static str {
        self.inner.algorithm.name()
    }

    /// The robot.
    #[getter]
    fn robot(&self) -> Robot {
        let r = self.inner.robot;
        Robot {
            wheel_radius: r.wheel_radius,
            wheel_separation: r.wheel_separation,
            v_max: r.v_max,
            omega_max: r.omega_max,
            footprint_radius: r.footprint_radius,
            inflation: r.inflation,
        }
    }

    /// The world the planners see.
    #[getter]
    fn world(&self) -> World {
        World {
            scenario: Arc::clone(&self.inner),
        }
    }

    /// Whether a run navigates (replans round what the map lacks).
    #[getter]
    fn navigates(&self) -> bool {
        self.inner.navigation.is_some()
    }

    /// Whether a run localizes against the map.
    #[getter]
    fn localizes(&self) -> bool {
        self.inner.localizes()
    }

    /// The files it was read from: the scenario, and a map's YAML and image.
    #[getter]
    fn files(&self) -> Vec<PathBuf> {
        self.inner.files.clone()
    }

    /// The same scenario planned with `planner` (rrt-seed, rrt, rrt-star, lattice).
    fn with_planner(&self, py: Python<'_>, planner: &str) -> PyResult<Self> {
        self.with_planner_named(py, planner)
    }

    /// The same scenario with the planner's time limit (s).
    fn with_time_limit(&self, py: Python<'_>, seconds: f64) -> PyResult<Self> {
        in_range("planner.time_limit", seconds)?;
        Ok(self.changed(py, |s| s.with_time_limit(seconds)))
    }

    /// The same scenario with what clearance is worth to the planners (0: shortest).
    fn with_clearance_weight(&self, py: Python<'_>, weight: f64) -> PyResult<Self> {
        in_range("planner.clearance_weight", weight)?;
        Ok(self.changed(py, |s| s.with_clearance_weight(weight)))
    }

    /// The same scenario navigated (the `--navigate` flag).
    fn with_navigation(&self, py: Python<'_>) -> Self {
        self.changed(py, scenario::Scenario::with_navigation)
    }

    /// The same scenario with localization on or off (off: `--no-localization`).
    fn with_localization(&self, py: Python<'_>, on: bool) -> Self {
        self.changed(py, |s| s.with_localization(on))
    }

    /// The same scenario between another start and goal, checked as the file's are.
    fn with_poses(&self, py: Python<'_>, start: Pose, goal: Pose) -> PyResult<Self> {
        for (which, p) in [("start", start), ("goal", goal)] {
            for (axis, v) in [("x", p.x), ("y", p.y), ("theta", p.theta)] {
                in_range(&format!("{which}.{axis}"), v)?;
            }
        }
        let moved = self.changed(py, |mut s| {
            (s.start, s.goal) = (start.into(), goal.into());
            s
        });
        let s = &moved.inner;
        planning::Problem::new(&s.world, s.robot, s.start, s.goal)
            .map_err(|e| errors::input(format!("{}: {e}", self.file_name())))?;
        Ok(moved)
    }

    /// `n` start/goal pairs drawn as Nav2's planner benchmark draws them (free cells at
    /// least 3 m apart, random headings), from `seed`.
    #[pyo3(signature = (n, seed = 1))]
    fn pairs(&self, py: Python<'_>, n: usize, seed: u64) -> PyResult<Vec<(Pose, Pose)>> {
        if !(1..=benchmark::MAX_PAIRS).contains(&n) {
            return Err(errors::input(format!(
                "n: must lie in 1..={}, got {n}",
                benchmark::MAX_PAIRS
            )));
        }
        let s = &self.inner;
        let drawn = py
            .detach(|| planning::pairs::draw(&s.world, s.robot.inflation, n, seed))
            .map_err(|e| errors::input(format!("{}: {e}", self.file_name())))?;
        Ok(drawn
            .into_iter()
            .map(|p| (p.start.into(), p.goal.into()))
            .collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, planner={:?}, file={:?})",
            self.inner.name,
            self.inner.algorithm.name(),
            self.file_name()
        )
    }
}
