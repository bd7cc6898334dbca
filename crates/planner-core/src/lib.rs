//! What every planner shares: the [`Problem`] it is given (a room, a robot, start and
//! goal poses known to lie in C_free), the one result type every planner returns
//! ([`Planned`]: the tree or lattice states it grew, the nodes of the path it chose, and
//! the work it did), and [`PlanError`].
//!
//! A planner's path is a chain of [`TreeNode`]s from the root (the start) to the goal,
//! each reached from its parent by an [`Edge`]; [`Planned::motions`] turns that chain
//! into the [`model::Motion`]s a robot drives, and [`Planned::tree_csv`] writes the tree file.
//!
//! ```
//! use geometry::World;
//! use model::{Pose, Robot};
//! use planner_core::{PlanError, Problem};
//! let room = World::new(10.0, 10.0, vec![]).unwrap();
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! assert!(Problem::new(&room, robot, Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0)).is_ok());
//! // 0.1 m from a wall is inside the C-obstacle of a 0.3 m inflation.
//! let err = Problem::new(&room, robot, Pose::new(0.1, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
//! assert!(matches!(err, Err(PlanError::InCollision { which: "start", .. })));
//! ```
#![warn(missing_docs)]

mod tree;

pub mod turning;

pub use tree::{Edge, Planned, TreeNode};

use std::sync::Arc;

use geometry::{Components, World};
use model::{Pose, Robot};

/// The connected part of a map's free space holding the start (and the goal).
#[derive(Debug, Clone)]
pub struct Region {
    components: Arc<Components>,
    label: u32,
    /// Lower-left corner of the rectangle that holds it (m).
    pub low: [f64; 2],
    /// Upper-right corner (m).
    pub high: [f64; 2],
}

impl Region {
    /// True when (x, y) may lie in this part of the free space (its cell does).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.components.at(x, y) == Some(self.label)
    }
}

/// A validated planning problem: the room, the robot, and start and goal poses whose
/// positions lie in C_free (the room shrunk and the obstacles grown by the inflation).
#[derive(Debug, Clone, Copy)]
pub struct Problem<'w> {
    world: &'w World,
    robot: Robot,
    start: Pose,
    goal: Pose,
}

/// Why planning did not produce a path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The start or goal is outside the room or not finite.
    #[error(
        "the {which} ({x}, {y}) is outside the room [{}, {}] × [{}, {}] m",
        low[0], high[0], low[1], high[1]
    )]
    OutsideRoom {
        /// `"start"` or `"goal"`.
        which: &'static str,
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
        /// The room's lower-left corner (m).
        low: [f64; 2],
        /// The room's upper-right corner (m).
        high: [f64; 2],
    },
    /// The start or goal is inside a C-obstacle or closer to a wall than the inflation.
    #[error(
        "the {which} ({x}, {y}) is inside a C-obstacle: {distance:.3} m from {near}, closer than the inflation radius {inflation} m"
    )]
    InCollision {
        /// `"start"` or `"goal"`.
        which: &'static str,
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
        /// Distance to the nearest obstacle or wall (m).
        distance: f64,
        /// What is nearest: `"obstacles[i]"` or `"a wall"`.
        near: String,
        /// Inflation radius (m).
        inflation: f64,
    },
    /// On a map, start and goal lie in different connected parts of the free space.
    #[error(
        "no path: the start and the goal lie in different connected parts of the map's free \
         space for a disk of radius {radius} m"
    )]
    Unreachable {
        /// The disk's radius (m).
        radius: f64,
    },
    /// A configuration field cannot be used.
    #[error("planner configuration: {field} {problem}")]
    BadConfig {
        /// The field, as the scenario file's `[planner]` table names it.
        field: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// The time limit ran out before the goal was reached.
    #[error("no path found within the time limit of {seconds} s ({iterations} iterations)")]
    TimedOut {
        /// The limit (s).
        seconds: f64,
        /// Iterations (or expansions) run.
        iterations: usize,
    },
    /// The path found would have more samples than a path file may hold.
    #[error(
        "the path found is too long to write: {samples} samples at a spacing of {spacing} m, \
         more than the {max} a path may have"
    )]
    TooManySamples {
        /// Samples the path would have.
        samples: usize,
        /// The sample spacing (m).
        spacing: f64,
        /// Samples allowed.
        max: usize,
    },
    /// The path found could not be timed into samples a path file holds.
    #[error("the path found cannot be timed: {problem}")]
    Untimeable {
        /// What went wrong.
        problem: String,
    },
    /// The budget ran out before the goal was reached.
    #[error("no path found in {iterations} iterations (tree of {tree_size} nodes)")]
    NoPath {
        /// Iterations (or expansions) run.
        iterations: usize,
        /// Nodes grown when the budget ran out.
        tree_size: usize,
    },
}

/// The time limit every planner gets unless told otherwise: far beyond any plan of a
/// 100 m map, finite so that no accepted input plans for ever.
pub const DEFAULT_TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(60);

/// A planner's clock: when it started and when it must give up.
#[derive(Debug, Clone, Copy)]
pub struct Deadline {
    started: std::time::Instant,
    limit: Option<std::time::Duration>,
}

impl Deadline {
    /// Starts the clock now.
    pub fn start(limit: Option<std::time::Duration>) -> Self {
        Self {
            started: std::time::Instant::now(),
            limit,
        }
    }

    /// Seconds since the start.
    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The instant it started.
    pub fn started(&self) -> std::time::Instant {
        self.started
    }

    /// False once the limit has passed: the test a phase that cannot return early asks.
    pub fn keep_going(&self) -> bool {
        self.check(0).is_ok()
    }

    /// The [`PlanError::TimedOut`] of a phase [`Deadline::keep_going`] stopped.
    pub fn timed_out(&self, iterations: usize) -> PlanError {
        PlanError::TimedOut {
            seconds: self.limit.map_or(f64::INFINITY, |l| l.as_secs_f64()),
            iterations,
        }
    }

    /// [`PlanError::TimedOut`] once the limit has passed.
    ///
    /// # Errors
    /// When the time is up.
    pub fn check(&self, iterations: usize) -> Result<(), PlanError> {
        match self.limit {
            Some(l) if self.started.elapsed() > l => Err(PlanError::TimedOut {
                seconds: l.as_secs_f64(),
                iterations,
            }),
            _ => Ok(()),
        }
    }
}

impl PlanError {
    /// True when the problem was fine and no path came of it: none exists, or none was
    /// found within the budget or the time limit, or the one found is too long to write.
    /// The rest are unusable inputs.
    pub fn is_no_path(&self) -> bool {
        matches!(
            self,
            Self::NoPath { .. }
                | Self::TimedOut { .. }
                | Self::Unreachable { .. }
                | Self::TooManySamples { .. }
                | Self::Untimeable { .. }
        )
    }

    /// A [`PlanError::BadConfig`] for `field`.
    pub fn bad_config(field: &'static str, problem: impl Into<String>) -> Self {
        Self::BadConfig {
            field,
            problem: problem.into(),
        }
    }
}

/// Checks that `value` is finite and positive; the error names `field`.
///
/// # Errors
/// [`PlanError::BadConfig`].
pub fn positive(field: &'static str, value: f64) -> Result<(), PlanError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PlanError::bad_config(
            field,
            format!("must be a positive finite number, got {value}"),
        ))
    }
}

impl<'w> Problem<'w> {
    /// Checks that start and goal are finite, inside the room and in C_free.
    ///
    /// # Errors
    /// [`PlanError::OutsideRoom`] or [`PlanError::InCollision`], naming which end.
    pub fn new(world: &'w World, robot: Robot, start: Pose, goal: Pose) -> Result<Self, PlanError> {
        for (which, p) in [("start", start), ("goal", goal)] {
            if !p.is_finite() || !world.contains(p.x, p.y) {
                return Err(PlanError::OutsideRoom {
                    which,
                    x: p.x,
                    y: p.y,
                    low: world.origin(),
                    high: [
                        world.origin()[0] + world.width(),
                        world.origin()[1] + world.height(),
                    ],
                });
            }
            let (distance, nearest) = world.nearest(p.x, p.y);
            // NaN (no distance to be had) counts as inside.
            if distance.is_nan() || distance < robot.inflation {
                let near = nearest.to_string();
                return Err(PlanError::InCollision {
                    which,
                    x: p.x,
                    y: p.y,
                    distance,
                    near,
                    inflation: robot.inflation,
                });
            }
        }
        Ok(Self {
            world,
            robot,
            start,
            goal,
        })
    }

    /// The room.
    pub fn world(&self) -> &'w World {
        self.world
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Start pose.
    pub fn start(&self) -> Pose {
        self.start
    }

    /// Goal pose.
    pub fn goal(&self) -> Pose {
        self.goal
    }

    /// On a map, the part of the free space the start lies in: where samples are worth
    /// drawing. `None` on a world without a map.
    ///
    /// # Errors
    /// [`PlanError::Unreachable`] when the goal lies in another part: a grid flood fill,
    /// run once per map and radius, over every cell a disk centre could occupy. It only
    /// ever over-approximates C_free, so it never refuses a solvable problem.
    pub fn region(&self) -> Result<Option<Region>, PlanError> {
        let radius = self.radius();
        let Some(components) = self.world.components(radius) else {
            return Ok(None);
        };
        let (s, g) = (self.start, self.goal);
        match (components.at(s.x, s.y), components.at(g.x, g.y)) {
            (Some(a), Some(b)) if a == b => {
                let (low, high) = components.extent(a);
                Ok(Some(Region {
                    components,
                    label: a,
                    low,
                    high,
                }))
            }
            _ => Err(PlanError::Unreachable { radius }),
        }
    }

    /// The inflation radius: the disk that must stay clear of everything.
    pub fn radius(&self) -> f64 {
        self.robot.inflation
    }
}
