//! A mission from the library: a planned path driven in the simulator, blind or with the
//! navigator (`navigation`'s [`Replanner`] inside `onboard`'s pilot) replanning round
//! what the map lacks: what `diffbot plan`, `track` and `run` do, files aside ([`run`]).
//!
//! ```
//! use navigation::NavConfig;
//! use planning::{Algorithm, Config, Obstacle, Pose, Problem, Robot, World};
//! let known = World::new(8.0, 4.0, vec![]).unwrap();
//! // A box the map does not show, on the straight way.
//! let hidden = Obstacle::rectangle([4.0, 2.0], [0.5, 0.5], 0.0).unwrap();
//! let truth = known.with_obstacles(vec![hidden.clone()]);
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! let (start, goal) = (Pose::new(1.0, 2.0, 0.0), Pose::new(7.0, 2.0, 0.0));
//! let config = Config::for_algorithm(&robot, Algorithm::Lattice);
//! let plan = planning::plan(&Problem::new(&known, robot, start, goal).unwrap(), Algorithm::Lattice, &config, 1).unwrap();
//! let trip = sim::Trip { world: &truth, robot, path: &plan.path, goal, controller: planning::controller_for(Algorithm::Lattice) };
//! let (run, report) = mission::navigate(&trip, &known, &sim::SimConfig::KINEMATIC, NavConfig::default(), 1);
//! assert!(run.summary.reached && !run.summary.collided);
//! assert!(!report.replans.is_empty());
//! assert!(mission::clearance_to(&[hidden], &run.rows, robot.footprint_radius) > 0.0);
//! ```
#![warn(missing_docs)]

pub mod figures;
mod inputs;
mod run;

pub use inputs::{MAX_COORDINATE, Mismatch, check_path_file, check_track_log};
pub use run::{
    Driven, MAX_ROWS, Mission, MissionError, PlanReport, RunReport, check_path, drive, localizer,
    plan, run,
};

use navigation::{NavConfig, NavReport, Replanner};
use planning::World;

/// Drives `trip` (in the true world) with a [`Replanner`] under `nav` that plans on
/// `known`, in the simulator set by `sim`; `seed` drives the simulator's noise and the
/// replans.
pub fn navigate(
    trip: &sim::Trip<'_>,
    known: &World,
    sim: &sim::SimConfig,
    nav: NavConfig,
    seed: u64,
) -> (sim::Run, NavReport) {
    let (run, report) = drive_trip(trip, known, sim, Some(nav), None, seed);
    (run, report.expect("a navigator reports"))
}

/// The general drive of `trip` (in the true world): navigating with a [`Replanner`] on
/// `known` when `nav` is given, localizing with `localizer` when it is, blind along the
/// path otherwise; `seed` drives the simulator's noise and the replans.
pub fn drive_trip(
    trip: &sim::Trip<'_>,
    known: &World,
    sim: &sim::SimConfig,
    nav: Option<NavConfig>,
    localizer: Option<localization::Localizer>,
    seed: u64,
) -> (sim::Run, Option<NavReport>) {
    let Some(nav) = nav else {
        return (sim::drive(trip, sim, seed, None, localizer), None);
    };
    let mut navigator = Replanner::new(
        known,
        trip.robot,
        trip.goal,
        nav,
        trip.path.duration(),
        seed,
    );
    let run = sim::drive(trip, sim, seed, Some(&mut navigator), localizer);
    (run, Some(navigator.into_report()))
}

/// The smallest clearance of a footprint of `radius` to `obstacles` over a run's rows
/// (m; ∞ without obstacles).
pub fn clearance_to(obstacles: &[geometry::Obstacle], rows: &[sim::Row], radius: f64) -> f64 {
    rows.iter()
        .flat_map(|r| {
            obstacles
                .iter()
                .map(move |o| o.signed_distance(r.pose.x, r.pose.y))
        })
        .fold(f64::INFINITY, f64::min)
        - radius
}
