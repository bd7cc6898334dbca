//! diffbot live on ROS 2. Two halves, each a library first and a command second:
//!
//! - the navigator as a ROS 2 node ([`run_node`], `diffbot node`): its [`Brain`] takes what
//!   a ROS 2 base gives (`/map`, `/odom`, `/scan`, `/tf`, `/goal_pose`, `/initialpose`),
//!   plans, and drives the goal through `onboard`'s pilot (controller, watchdog, collision
//!   monitor, the navigator's replans and recoveries) exactly as in simulation, returning
//!   `/cmd_vel`, `/plan`, the local layer and a status; with
//!   [`NodeConfig::localization`] it localizes too (AMCL), publishing map → odom,
//!   `/amcl_pose` and `/particle_cloud`;
//! - diffbot's simulator as a ROS 2 robot ([`run_robot`], `diffbot robot`): `sim`'s body
//!   publishing what Gazebo's TurtleBot3 publishes and following `/cmd_vel`, with the
//!   truth kept to judge the run.
//!
//! The brain knows no DDS, so it is driven here by hand, as a test drives it:
//!
//! ```
//! use model::{Command, Pose, integrate};
//! use planning::{Algorithm, World};
//! use ros2_node::{Brain, NodeConfig, Outcome};
//! let world = World::new(6.0, 4.0, vec![]).unwrap();
//! let mut brain = Brain::new(NodeConfig::turtlebot3(Algorithm::Lattice));
//! brain.set_map(world.clone());
//! let mut lidar = lidar::Lidar::new(lidar::LidarConfig::LDS_01, 1).unwrap();
//! let (mut pose, mut twist) = (Pose::new(1.0, 2.0, 0.0), Command::ZERO);
//! brain.odometry(0.0, pose, twist);
//! brain.goal(0.0, Pose::new(4.5, 2.0, 0.0));
//! let mut outcome = None;
//! for k in 0..2000 {
//!     let t = k as f64 * 0.05;
//!     brain.odometry(t, pose, twist);
//!     if k % 4 == 0 {
//!         brain.scan(t, &lidar.scan(&world, pose, t));
//!     }
//!     let out = brain.tick(t);
//!     if let Some(o) = out.outcome { outcome = Some(o); break; }
//!     twist = out.command.unwrap_or(Command::ZERO);
//!     pose = integrate(pose, twist, 0.05);
//! }
//! assert_eq!(outcome, Some(Outcome::Reached));
//! ```
#![warn(missing_docs)]

mod brain;
pub mod frames;
mod localize;
pub mod messages;
mod node;
mod robot;
mod status;
pub mod timing;

pub use brain::{Brain, Outcome, Output};
pub use localize::{InitialPose, MAX_CLOUD, initial_covariance};
pub use node::{Ended, NodeOptions, NodeRun, run_node};
pub use robot::{CMD_TIMEOUT, LiveRow, LiveRun, LiveSummary, RobotOptions, run_robot};
pub use ros2_dds::Network;
pub use status::Status;
pub use timing::Timing;

/// What stops a node or a robot on the wire.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NodeError {
    /// The DDS participant, a topic, or a write failed.
    #[error(transparent)]
    Dds(#[from] ros2_dds::DdsError),
    /// A simulator setting that cannot work.
    #[error(transparent)]
    Sim(#[from] sim::SimError),
}

use control::ControllerConfig;
use model::Robot;
use navigation::NavConfig;
use onboard::{MonitorConfig, PilotConfig};
use planning::{Algorithm, Config};

/// The navigator node's settings: the robot, how it plans, tracks and navigates, and when
/// it stops for stale inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeConfig {
    /// The robot.
    pub robot: Robot,
    /// The planner of each goal's first path.
    pub planner: Algorithm,
    /// Its settings.
    pub planning: Config,
    /// The controller.
    pub controller: ControllerConfig,
    /// The navigator's settings (replans, the local layer, recoveries). Its `clearance`
    /// also prices the first plan; `None` is the map's default.
    pub navigation: NavConfig,
    /// The pilot's: control rate, posture timeout, watchdog, monitor, reaction time.
    pub pilot: PilotConfig,
    /// Odometry or scans older than this stop the robot (s).
    pub stale_after: f64,
    /// The planners' seed, and the localizer's.
    pub seed: u64,
    /// Localize on `/map` and `/scan` (AMCL) and publish map → odom, `/amcl_pose` and
    /// `/particle_cloud`; `None` takes map → odom from `/tf` or `/initialpose` instead.
    pub localization: Option<localization::LocalizationConfig>,
    /// Where the localizer starts when the map comes; `None` is nowhere
    /// ([`localization::Initial::Global`]) unless an `/initialpose` came first.
    pub initial_pose: Option<localization::Initial>,
}

/// How long a ROS 2 base takes to act on a command (s), beyond two control periods (the
/// node's, and the base's before it applies the command): the wire, the motors' lag, and
/// their acceleration limit (a TurtleBot3's 30 rad/s² at the wheels takes 0.2 s to
/// reverse a 1.5 rad/s turn), and a replan's time on the wall.
pub const BASE_REACTION: f64 = 0.15;

/// The drive's reaction time the watchdog and the monitor allow at `rate_hz`: a command
/// leaves at the node's period, the base takes it up at its own next one, and odometry
/// shows it a period later at best, plus [`BASE_REACTION`].
fn reaction(rate_hz: f64) -> f64 {
    2.0 / rate_hz + BASE_REACTION
}

/// The finest stop rule a live loop is given: 2 cm and 0.05 rad. Nearer the goal than
/// that, the posture regulator's turn rate swings with the bearing to the goal, and a
/// base that shows it two or three periods late turns it into an oscillation that ends
/// farther off than it began (measured: 0.2 rad past the goal heading with 5 mm and 0.02
/// rad). Still well inside contract §4's 5 cm and 0.15 rad, by which a run is judged.
pub const LIVE_TOLERANCE: control::GoalTolerance = control::GoalTolerance {
    position: 0.02,
    heading: 0.05,
};

/// The goal regulator of a live loop: the report's (k1 = 2, k2 = 1, k3 = 3) turns at up
/// to k1 + k2 + k1·k3 = 9 rad/s per radian off near the goal, which a loop that sees the
/// robot 0.25 s late cannot hold (phase margin π/2 − 9 · 0.25 < 0: it swings, and stops
/// past the goal heading). These gains sum to 2 (45° of margin up to 0.39 s of delay);
/// the approach is slower, well within the posture phase's minute.
pub const LIVE_POSTURE: control::PostureRegulator = control::PostureRegulator {
    k1: 0.6,
    k2: 0.5,
    k3: 1.5,
};

/// The longest a live replan may take on the wall: at 20 Hz half a period, so that a
/// replan that would take longer (the lattice's p95 on seed-1's episodes is 159 ms)
/// gives up until the next scan instead of leaving the base on its last command for
/// several periods.
pub const LIVE_REPLAN_LIMIT: std::time::Duration = std::time::Duration::from_millis(25);

/// `navigation` with replans bounded by [`LIVE_REPLAN_LIMIT`] on the wall.
fn live_navigation(navigation: NavConfig) -> NavConfig {
    NavConfig {
        replan_time_limit: Some(LIVE_REPLAN_LIMIT),
        ..navigation
    }
}

/// `controller` with its stop rule no finer than [`LIVE_TOLERANCE`], regulating to the
/// goal with [`LIVE_POSTURE`].
fn live(mut controller: ControllerConfig) -> ControllerConfig {
    controller.posture = LIVE_POSTURE;
    let t = &mut controller.tolerance;
    t.position = t.position.max(LIVE_TOLERANCE.position);
    t.heading = t.heading.max(LIVE_TOLERANCE.heading);
    controller
}

/// Odometry or scans older than this stop the robot by default (s).
pub const STALE_AFTER: f64 = 0.5;

impl NodeConfig {
    /// A TurtleBot3 Waffle planned with `planner` (its defaults for the Waffle), tracked by
    /// that planner's controller, navigating with the default navigator, at 20 Hz with the
    /// LDS-01 collision monitor, stopping for inputs older than [`STALE_AFTER`].
    pub fn turtlebot3(planner: Algorithm) -> Self {
        let robot = Robot::TURTLEBOT3_WAFFLE;
        let pilot = PilotConfig {
            reaction: reaction(PilotConfig::DEFAULT.rate_hz),
            monitor: Some(MonitorConfig::LDS_01),
            ..PilotConfig::DEFAULT
        };
        Self {
            robot,
            planner,
            planning: Config::for_algorithm(&robot, planner),
            controller: live(planning::controller_for(planner)),
            navigation: live_navigation(NavConfig::default()),
            pilot,
            stale_after: STALE_AFTER,
            seed: 1,
            localization: None,
            initial_pose: None,
        }
    }

    /// The same node localizing (with its localization settings, else diffbot's
    /// defaults, [`localization::LocalizationConfig::DEFAULT`]) or not. What `diffbot
    /// node` runs unless told `--no-localization`: a TurtleBot3 needs no other localizer.
    pub fn with_localization(mut self, on: bool) -> Self {
        self.localization = on.then(|| {
            self.localization
                .unwrap_or(localization::LocalizationConfig::DEFAULT)
        });
        self
    }

    /// What a scenario says of the robot, its planner, controller, navigator, control rate,
    /// monitor and localization: the node localizes as `[localization] enabled` says,
    /// and otherwise when the world is a map, from the scenario's start (or globally,
    /// with `global = true`). Its world and goal are not the node's.
    pub fn from_scenario(s: &scenario::Scenario) -> Self {
        let pilot = PilotConfig {
            rate_hz: s.sim.rate_hz,
            posture_timeout: s.sim.posture_timeout,
            watchdog: s.sim.watchdog,
            reaction: reaction(s.sim.rate_hz),
            monitor: MonitorConfig::running(s.sim.monitor, true),
        };
        Self {
            robot: s.robot,
            planner: s.algorithm,
            planning: s.planner,
            controller: live(s.controller),
            navigation: live_navigation(NavConfig {
                clearance: Some(s.clearance()),
                ..s.navigation.unwrap_or_default()
            }),
            pilot,
            stale_after: STALE_AFTER,
            seed: s.seed,
            // As the scenario's own rule (a map and a lidar, which the node always has):
            // in the test rooms the LDS-01's 3.5 m sees few walls, and the corrections'
            // few centimetres trip the live loop's 8 cm tracking watchdog (seed-1).
            localization: s
                .localization
                .enabled
                .unwrap_or(s.world.map().is_some())
                .then_some(s.localization.config),
            initial_pose: Some(s.localization.initial(s.start)),
        }
    }
}
