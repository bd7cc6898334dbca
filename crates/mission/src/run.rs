//! A scenario's mission: its plan, driven blind or navigating, and the reports written
//! beside the path and the track log. The command line's `plan`, `track` and `run` are
//! this module and file handling.

use model::Path;
use planning::{Plan, PlanError};
use scenario::Scenario;
use serde::Serialize;

use crate::clearance_to;

/// Longest simulation accepted, in control steps (a few GB of log at most).
pub const MAX_ROWS: f64 = 2e7;

/// A mission that cannot be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MissionError {
    /// The planner found no path, or refused the problem.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The path would take more control steps than diffbot simulates.
    #[error(
        "the path lasts {duration:.0} s and [sim] posture_timeout is {posture_timeout} s; at [sim] rate_hz = {rate_hz} that is {rows:.3e} control steps, more than the {MAX_ROWS:e} diffbot simulates"
    )]
    TooLong {
        /// The path's duration (s).
        duration: f64,
        /// The posture phase's limit (s).
        posture_timeout: f64,
        /// The control rate (Hz).
        rate_hz: f64,
        /// The control steps it would take.
        rows: f64,
    },
    /// The localizer cannot work on this world.
    #[error("[localization]: {0}")]
    Localization(localization::LocalizationError),
    /// A path that enters the inflated obstacles: planned for another room, or by
    /// something that does not keep the margin.
    #[error(
        "the path comes closer than the inflation radius ({inflation} m) to an obstacle or wall of this scenario"
    )]
    TooClose {
        /// The robot's inflation radius (m).
        inflation: f64,
        /// The path segment where it first does (0: the first).
        segment: usize,
    },
}

/// The plan report written next to the path (`NAME.plan.json`): deterministic, no
/// wall time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    /// The scenario's name.
    pub scenario: String,
    /// The planner.
    pub planner: &'static str,
    /// Whether its path was shortened.
    pub smoothed: bool,
    /// The planner's seed.
    pub seed: u64,
    /// Iterations (or expansions) it took.
    pub iterations: usize,
    /// Nodes in its tree.
    pub tree_nodes: usize,
    /// Nodes on the path through it.
    pub path_nodes: usize,
    /// The timed path's length (m).
    pub path_length: f64,
    /// Its duration (s).
    pub path_duration: f64,
    /// Its samples.
    pub path_samples: usize,
    /// Nodes the A* over the tree expanded.
    pub astar_expanded: usize,
    /// What the planner noted.
    pub notes: Vec<String>,
    /// What clearance was worth to the planners (`[planner] clearance_weight`; 0:
    /// shortest paths).
    pub clearance_weight: f64,
    /// The path's least clearance, the inflated disk's exact distance to everything the
    /// planner knew, every centimetre (m; `planning::clearance::profile`).
    pub least_clearance: f64,
    /// The share of its length within 5 cm of the inflation band.
    pub grazing_share: f64,
    /// Its turns on the spot (`planning::shape`).
    pub turns_in_place: usize,
}

impl PlanReport {
    /// The figures of `plan`, made for `s` with `seed`.
    pub fn new(s: &Scenario, seed: u64, plan: &Plan) -> Self {
        let clearance = planning::clearance::profile(&s.world, &plan.path, s.robot.inflation);
        Self {
            scenario: s.name.clone(),
            planner: s.algorithm.name(),
            smoothed: s.planner.smooth,
            seed,
            iterations: plan.planned.iterations,
            tree_nodes: plan.planned.tree.len(),
            path_nodes: plan.planned.path_nodes.len(),
            path_length: plan.path.length(),
            path_duration: plan.path.duration(),
            path_samples: plan.path.samples().len(),
            astar_expanded: plan.planned.astar_expanded,
            notes: plan.notes.iter().map(ToString::to_string).collect(),
            clearance_weight: s.planner.clearance.weight,
            least_clearance: clearance.least,
            grazing_share: clearance.grazing_share,
            turns_in_place: planning::shape::shape(&plan.path, &s.robot).turns_in_place,
        }
    }

    /// The plan.json file.
    pub fn to_json(&self) -> String {
        json(self)
    }
}

/// Plans `s` with `seed`: its planner, with its settings.
///
/// # Errors
/// [`PlanError`]: no path within the budget (`is_no_path`), or a problem the planner
/// refuses.
pub fn plan(s: &Scenario, seed: u64) -> Result<Plan, PlanError> {
    planning::plan(&s.problem(), s.algorithm, &s.planner, seed)
}

/// Checks that `path` (read from a file) is one for `s`: it keeps the inflation radius
/// from every obstacle and wall the planner knew, judged exactly (on a coarse map the
/// planners' bound is up to most of a cell short, and would refuse their own paths).
///
/// # Errors
/// [`MissionError::TooClose`], with the segment.
pub fn check_path(s: &Scenario, path: &Path) -> Result<(), MissionError> {
    let inflation = s.robot.inflation;
    match s.world.path_contact_exact(path, 0.0, inflation) {
        Some(contact) => Err(MissionError::TooClose {
            inflation,
            segment: contact.segment,
        }),
        None => Ok(()),
    }
}

/// The localizer a run of `s` with `seed` carries, if it localizes: on the world the
/// planner knows, for the lidar the pilot reads, from the start or from nowhere.
///
/// # Errors
/// [`MissionError::Localization`] for a world too large for the likelihood field or
/// with no free cell.
pub fn localizer(s: &Scenario, seed: u64) -> Result<Option<localization::Localizer>, MissionError> {
    let Some(monitor) = s.monitor().filter(|_| s.localizes()) else {
        return Ok(None);
    };
    let setting = &s.localization;
    localization::Localizer::new(
        &s.world,
        &setting.config,
        &monitor.lidar,
        setting.initial(s.start),
        seed,
    )
    .map(Some)
    .map_err(MissionError::Localization)
}

/// A driven path: the simulation and, when it navigated, what the navigator did.
#[derive(Debug, Clone)]
pub struct Driven {
    /// The simulation.
    pub run: sim::Run,
    /// What the navigator did, when the scenario navigated.
    pub navigation: Option<navigation::NavReport>,
}

impl Driven {
    /// The goal was reached without contact: the run succeeded.
    pub fn succeeded(&self) -> bool {
        self.run.summary.reached && !self.run.summary.collided
    }

    /// The summary file's figures for this drive of `s` (the scenario it drove).
    pub fn report<'a>(&'a self, s: &'a Scenario) -> RunReport<'a> {
        RunReport {
            scenario: &s.name,
            controller: s.controller.name(),
            goal: [s.goal.x, s.goal.y, s.goal.theta],
            summary: &self.run.summary,
            min_clearance_unknown: (!s.hidden.is_empty())
                .then(|| clearance_to(&s.hidden, &self.run.rows, s.robot.footprint_radius)),
            navigation: self.navigation.as_ref(),
        }
    }
}

/// What the summary file (`NAME.summary.json`) holds: the run's summary with the scenario,
/// the controller and the goal, the clearance to what the map lacked, and the navigator's
/// report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport<'a> {
    /// The scenario's name.
    pub scenario: &'a str,
    /// The controller.
    pub controller: &'static str,
    /// The goal (x, y, θ).
    pub goal: [f64; 3],
    /// The simulator's figures.
    #[serde(flatten)]
    pub summary: &'a sim::Summary,
    /// Smallest footprint clearance to the obstacles the planner was not told of (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance_unknown: Option<f64>,
    /// What the navigator did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub navigation: Option<&'a navigation::NavReport>,
}

impl RunReport<'_> {
    /// The summary file.
    pub fn to_json(&self) -> String {
        json(self)
    }
}

/// Drives `path` in the true world of `s` with `seed`: blind along it, or navigating when
/// the scenario asks for it. The lidar's scans are kept when there is one.
///
/// # Errors
/// [`MissionError::TooLong`] for a run of more than [`MAX_ROWS`] control steps.
pub fn drive(s: &Scenario, path: &Path, seed: u64) -> Result<Driven, MissionError> {
    let rows = (path.duration() + s.sim.posture_timeout) * s.sim.rate_hz;
    if rows > MAX_ROWS {
        return Err(MissionError::TooLong {
            duration: path.duration(),
            posture_timeout: s.sim.posture_timeout,
            rate_hz: s.sim.rate_hz,
            rows,
        });
    }
    let config = sim::SimConfig {
        record_scans: s.monitor().is_some(),
        ..s.sim
    };
    let trip = sim::Trip {
        world: &s.truth,
        robot: s.robot,
        path,
        goal: s.goal,
        controller: s.controller,
    };
    // The robot drives in the true world; the planner, the navigator and the localizer
    // know only `s.world`.
    let localizer = localizer(s, seed)?;
    let (run, navigation) =
        crate::drive_trip(&trip, &s.world, &config, s.navigation, localizer, seed);
    Ok(Driven { run, navigation })
}

/// A whole mission: the plan and the drive along it.
#[derive(Debug, Clone)]
pub struct Mission {
    /// The plan.
    pub plan: Plan,
    /// Its figures.
    pub plan_report: PlanReport,
    /// The drive along it.
    pub driven: Driven,
}

/// Plans `s` and drives the path, with `seed` for both: what `diffbot run` does, files
/// aside.
///
/// # Errors
/// [`MissionError`]: no path, or a path too long to simulate.
pub fn run(s: &Scenario, seed: u64) -> Result<Mission, MissionError> {
    let plan = plan(s, seed)?;
    let plan_report = PlanReport::new(s, seed, &plan);
    let driven = drive(s, &plan.path, seed)?;
    Ok(Mission {
        plan,
        plan_report,
        driven,
    })
}

/// Pretty JSON with a final newline.
fn json(value: &impl Serialize) -> String {
    let mut text = serde_json::to_string_pretty(value).expect("plain figures serialize");
    text.push('\n');
    text
}
