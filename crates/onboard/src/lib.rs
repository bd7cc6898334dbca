//! What runs on the robot every control period, whatever the body: the [`Pilot`] takes
//! what a real robot gives — the time, odometry (pose and twist), lidar scans — and
//! returns the wheel command. Inside it the controller (`control`) tracks the path and
//! regulates to the goal, the watchdog stops a robot that does not do what it is told, the
//! collision monitor ([`Monitor`]) limits every command to what the robot can stop from
//! before anything its lidar sees, and a navigator (`navigation`'s [`Navigator`], such as
//! its [`navigation::Replanner`] with its local layer, replans, detours and recoveries)
//! decides at each scan whether to keep the path. With a localizer that does not know
//! where the robot starts, it turns in place and then drives to look, guarded by the
//! monitor, until the scans tell the place apart, and comes back along its track to the
//! path's start ([`Pilot::with_localizer`]).
//!
//! It knows no simulator. `sim` is one body that feeds it (truth, plant, sensors, people
//! walking by); a ROS 2 node is another; the tests drive it with a hand-written one.
//!
//! ```
//! use model::{Command, Path, PathSample, Pose, Robot, integrate};
//! use onboard::{Odometry, Pilot, PilotConfig};
//! // One metre straight on at 0.2 m/s, on a body that does exactly what it is told.
//! let (start, goal) = (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 0.0, 0.0));
//! let path = Path::new(vec![
//!     PathSample { t: 0.0, pose: start, command: Command::new(0.2, 0.0) },
//!     PathSample { t: 5.0, pose: goal, command: Command::ZERO },
//! ]).unwrap();
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! let config = PilotConfig { reaction: 0.05, ..PilotConfig::DEFAULT };
//! let mut pilot = Pilot::new(robot, control::ControllerConfig::KANAYAMA, path, goal, config, None).unwrap();
//! let (mut pose, mut twist) = (start, Command::ZERO);
//! for k in 0..2000 {
//!     let tick = pilot.tick(Odometry { t: k as f64 * 0.05, pose, twist });
//!     if tick.done { break; }
//!     pose = integrate(pose, tick.command, 0.05);
//!     twist = tick.command;
//! }
//! assert!(pilot.reached(pose));
//! ```
#![warn(missing_docs)]

mod explore;
mod monitor;
mod pilot;

pub use explore::{EXPLORE_LIMIT, EXPLORE_SPEED};
pub use monitor::{Monitor, MonitorConfig, MonitorReport};
pub use navigation::{Decision, Navigator, Sensing};
pub use pilot::{
    EXPLORE_TIME, FIRST_TURN, JUMP_SIGMAS, LOCALIZE_LIMIT, LOCALIZE_TURN, Odometry, Pilot,
    PilotConfig, PilotReport, RIVAL_WINS, TOLD_APART, TOLD_RUNS, Tick,
};

use model::{SettingError, at_least_zero, positive};

/// What the robot was doing at a control instant, for the track log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Activity {
    /// Following the path.
    #[default]
    Following,
    /// Took a new path at this instant.
    Replanned,
    /// Held still: by the collision monitor, or waiting for a way.
    Stopped,
    /// Driving a recovery motion.
    Recovering,
}

impl Activity {
    /// The track log's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Activity::Following => "follow",
            Activity::Replanned => "replan",
            Activity::Stopped => "stopped",
            Activity::Recovering => "recovery",
        }
    }
}

/// A pilot setting that cannot work.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PilotError {
    /// A number outside what works.
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// A lidar setting that cannot work.
    #[error(transparent)]
    Lidar(lidar::LidarError),
}

impl MonitorConfig {
    /// The monitor a pilot runs, given the one configured: that one, or, for a pilot
    /// with a navigator (which senses with the lidar), the LDS-01 monitor; none otherwise.
    /// The one rule for which lidar a run reads.
    pub fn running(configured: Option<Self>, navigating: bool) -> Option<Self> {
        configured.or(navigating.then_some(Self::LDS_01))
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`PilotError`] naming the field (as the scenario file spells it).
    pub fn validate(&self) -> Result<(), PilotError> {
        positive("monitor_horizon", self.horizon)?;
        positive("monitor_deceleration", self.deceleration)?;
        at_least_zero("monitor_margin", self.stop_margin)?;
        at_least_zero("monitor_obstacle_speed", self.obstacle_speed)?;
        at_least_zero("monitor_moving_speed", self.moving_speed)?;
        self.lidar.validate().map_err(PilotError::Lidar)
    }
}

impl PilotConfig {
    /// 20 Hz, a minute for the posture phase, the watchdog on, no monitor; `reaction` is
    /// the body's to say (zero here).
    pub const DEFAULT: Self = Self {
        rate_hz: 20.0,
        posture_timeout: 60.0,
        watchdog: true,
        reaction: 0.0,
        monitor: None,
    };

    /// Checks every setting.
    ///
    /// # Errors
    /// [`PilotError`] naming the field.
    pub fn validate(&self) -> Result<(), PilotError> {
        positive("rate_hz", self.rate_hz)?;
        positive("posture_timeout", self.posture_timeout)?;
        at_least_zero("reaction", self.reaction)?;
        self.monitor
            .as_ref()
            .map_or(Ok(()), MonitorConfig::validate)
    }
}
