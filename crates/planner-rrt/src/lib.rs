//! The RRT family: the report's RRT with unicycle motion primitives ([`report`]), and the
//! steered planners on exact Dubins curves, [`rrt`] (first solution) and [`rrt_star`]
//! (anytime, rewiring). Each grows a tree from the start, then extracts the path from root
//! to goal with A* (the report's §2.4), and returns the [`Planned`] every diffbot planner
//! returns. Timing and smoothing are not theirs: see the `trajectory` and `planning` crates.
//!
//! All randomness comes from the generator the caller passes in: the same seed grows the
//! same tree. Nearest-node queries use an incremental 2-D k-d tree ([`KdTree`]).
//!
//! ```
//! use geometry::{Obstacle, World};
//! use model::{Pose, Robot};
//! use planner_core::Problem;
//! use planner_rrt::{ReportConfig, report};
//! use rand::SeedableRng;
//! let world = World::new(10.0, 10.0, vec![Obstacle::cylinder([4.0, 4.0], 0.5).unwrap()]).unwrap();
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! let problem = Problem::new(&world, robot, Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0)).unwrap();
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let planned = report(&problem, &ReportConfig::for_robot(&robot), &mut rng).unwrap();
//! let goal = planned.tree[*planned.path_nodes.last().unwrap()].pose;
//! assert!(goal.distance(&Pose::new(9.0, 9.0, 0.0)) < 1e-9);
//! ```
#![warn(missing_docs)]

mod extract;
mod kdtree;
mod report;
mod rrt;
mod rrt_star;
mod steer;

pub use kdtree::KdTree;
pub use planner_core::{Edge, PlanError, Planned, Problem, TreeNode};
pub use report::{closest_approach, report};
pub use rrt::rrt;
pub use rrt_star::rrt_star;

use geometry::ClearanceCost;
use model::{Command, Motion, Robot};
use planner_core::positive;

/// The report's RRT (contract §4). [`ReportConfig::for_robot`] gives the report's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportConfig {
    /// Iteration budget (report: 10 000).
    pub max_iterations: usize,
    /// An extension passing this close to the goal ends the search (m; report: 0.1).
    pub goal_tolerance: f64,
    /// The straight primitive (report: v_max for 1 s, 0.26 m). Its geometry is what
    /// matters; the timing decides how fast the robot drives it.
    pub forward: Motion,
    /// The left-turn primitive; the right turn mirrors it (report: v_max, ω_max, 0.44 s).
    pub turn: Motion,
    /// Probability of the straight primitive (report: 1/2).
    pub p_forward: f64,
    /// Extensions ending this close to an existing node are rejected (m; report: 1 mm).
    pub duplicate_distance: f64,
    /// Wall-clock limit; `None` for none.
    pub time_limit: Option<std::time::Duration>,
}

impl ReportConfig {
    /// The report's planner for `robot`: primitives at v_max, turns at ±ω_max for 0.44 s
    /// (≈ 0.8 rad, "about 45°"), forward 1 s.
    pub fn for_robot(robot: &Robot) -> Self {
        Self {
            max_iterations: 10_000,
            goal_tolerance: 0.1,
            forward: Motion::new(Command::new(robot.v_max, 0.0), 1.0),
            turn: Motion::new(Command::new(robot.v_max, robot.omega_max), 0.44),
            p_forward: 0.5,
            duplicate_distance: 1e-3,
            time_limit: Some(planner_core::DEFAULT_TIME_LIMIT),
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`PlanError::BadConfig`] naming the field.
    pub fn validate(&self) -> Result<(), PlanError> {
        at_least_one("max_iterations", self.max_iterations)?;
        positive("goal_tolerance", self.goal_tolerance)?;
        for (field, m) in [("forward", self.forward), ("turn", self.turn)] {
            let c = m.command;
            if !(c.v.is_finite() && c.v > 0.0 && c.omega.is_finite()) {
                return Err(PlanError::bad_config(
                    field,
                    "needs v > 0 and a finite omega",
                ));
            }
            positive(field, m.duration)?;
        }
        share("p_forward", self.p_forward, true)?;
        non_negative("duplicate_distance", self.duplicate_distance)
    }
}

/// The steered planners, `rrt` and `rrt-star`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteeredConfig {
    /// Iteration budget of `rrt`, and of `rrt-star` until its first solution.
    pub max_iterations: usize,
    /// Turning radius of the Dubins curves (m).
    pub rho: f64,
    /// Probability of sampling the goal pose.
    pub goal_bias: f64,
    /// Longest extension (m).
    pub extend: f64,
    /// Extensions ending this close to an existing node are rejected (m).
    pub duplicate_distance: f64,
    /// Improvement iterations of `rrt-star`, counted from its first solution.
    pub star_iterations: usize,
    /// Wall-clock budget of `rrt-star`'s improvement; `None` for iterations only
    /// (deterministic).
    pub time_budget: Option<std::time::Duration>,
    /// Wall-clock limit on finding a path; `None` for none.
    pub time_limit: Option<std::time::Duration>,
    /// What clearance is worth to `rrt-star`'s cost (`rrt` looks for any path).
    pub clearance: ClearanceCost,
}

impl SteeredConfig {
    /// For `robot`: ρ = v_max / ω_max (the report's turning primitive's radius), 10 %
    /// goal bias, extensions up to 1.5 m, 10 000 iterations for `rrt` and 1500 for
    /// `rrt-star`.
    pub fn for_robot(robot: &Robot) -> Self {
        Self {
            max_iterations: 10_000,
            rho: robot.v_max / robot.omega_max,
            goal_bias: 0.1,
            extend: 1.5,
            duplicate_distance: 1e-3,
            star_iterations: 1500,
            time_budget: None,
            time_limit: Some(planner_core::DEFAULT_TIME_LIMIT),
            clearance: ClearanceCost::OFF,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`PlanError::BadConfig`] naming the field.
    pub fn validate(&self) -> Result<(), PlanError> {
        at_least_one("max_iterations", self.max_iterations)?;
        at_least_one("star_iterations", self.star_iterations)?;
        positive("rho", self.rho)?;
        share("goal_bias", self.goal_bias, false)?;
        positive("extend", self.extend)?;
        non_negative("duplicate_distance", self.duplicate_distance)?;
        self.clearance
            .validate()
            .map_err(|(field, problem)| PlanError::bad_config(field, problem))
    }
}

fn at_least_one(field: &'static str, value: usize) -> Result<(), PlanError> {
    if value == 0 {
        return Err(PlanError::bad_config(field, "must be at least 1"));
    }
    Ok(())
}

/// A probability in [0, 1], or in [0, 1) when the upper end is open.
fn share(field: &'static str, value: f64, closed: bool) -> Result<(), PlanError> {
    let ok = value >= 0.0 && (value < 1.0 || (closed && value == 1.0));
    if ok {
        return Ok(());
    }
    let range = if closed { "[0, 1]" } else { "[0, 1)" };
    Err(PlanError::bad_config(
        field,
        format!("must lie in {range}, got {value}"),
    ))
}

fn non_negative(field: &'static str, value: f64) -> Result<(), PlanError> {
    if value.is_finite() && value >= 0.0 {
        return Ok(());
    }
    Err(PlanError::bad_config(
        field,
        format!("must be a finite number of at least 0, got {value}"),
    ))
}
