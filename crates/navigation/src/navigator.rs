//! The hook a navigator plugs into the robot's loop (`onboard`'s pilot): at each scan it is
//! shown what the robot knows (its odometry, the scan, the path it follows) and decides
//! whether to keep going, follow a new path, drive a recovery motion, hold still, or give
//! up. [`crate::Replanner`] is diffbot's; the loop takes any.

use lidar::Scan;
use model::{Command, Path, Pose};

/// What a navigator is shown at a scan: only what a real robot would know.
#[derive(Debug, Clone, Copy)]
pub struct Sensing<'a> {
    /// Time (s) on the robot's clock.
    pub t: f64,
    /// The pose the robot believes it has (odometry, or the localizer's map pose): the
    /// scan's origin as the robot knows it. The scan's own `pose` is the body's (in the simulator, the truth) and is
    /// not for a navigator's use.
    pub odometry: Pose,
    /// The scan just taken: bearings from the robot's heading, REP 117 ranges.
    pub scan: &'a Scan,
    /// The path being followed.
    pub path: &'a Path,
    /// Where along it the reference is (s).
    pub path_time: f64,
    /// The command the base was last given.
    pub command: Command,
    /// The collision monitor is holding the robot still.
    pub monitor_stopped: bool,
    /// How well the pose is known: the standard deviations of its position (m) and
    /// heading (rad), when a localizer gives them; zero on odometry alone.
    pub spread: [f64; 2],
    /// The raw odometry pose (odom frame), where the local layer places the scan: smooth
    /// where a localizer's map pose jumps. `odometry` itself on odometry alone.
    pub odom: Pose,
    /// map → odom: `odometry` is this composed with `odom` (the identity on odometry
    /// alone).
    pub map_to_odom: Pose,
}

/// What the navigator wants done until its next decision.
#[derive(Debug, Clone, PartialEq)]
pub enum Decision {
    /// Carry on as before.
    Keep,
    /// Follow this path from now on (its time 0 is now); it should start at the current
    /// reference, or at the robot, so that the commanded velocity does not jump.
    Follow(Path),
    /// Drive this twist (a recovery: backing up, turning in place), through the monitor.
    Drive(Command),
    /// Stand still.
    Hold,
    /// Stop for good: the goal cannot be reached, for this reason.
    GiveUp(String),
}

/// A navigator, called at every scan.
pub trait Navigator {
    /// The decision for what `sensing` shows.
    fn decide(&mut self, sensing: &Sensing<'_>) -> Decision;

    /// Whether a scan point (odometry frame), `range` metres from the robot, lies on what
    /// the map this navigator plans on holds, within the range's noise: something its
    /// plans already keep clear of, that stands still. The collision monitor does not
    /// allow for such a point coming at the robot. None does, unless a navigator says so.
    fn on_map(&self, _point: [f64; 2], _range: f64) -> bool {
        false
    }

    /// What it did so far, for a body that reports it live; none unless a navigator keeps
    /// one.
    fn report(&self) -> Option<&crate::NavReport> {
        None
    }

    /// What it has seen that the map lacks, for a body that shows it live.
    fn layer(&self) -> Option<&crate::LocalLayer> {
        None
    }
}

/// A navigator lent to the loop is one.
impl<N: Navigator + ?Sized> Navigator for &mut N {
    fn decide(&mut self, sensing: &Sensing<'_>) -> Decision {
        (**self).decide(sensing)
    }

    fn on_map(&self, point: [f64; 2], range: f64) -> bool {
        (**self).on_map(point, range)
    }

    fn report(&self) -> Option<&crate::NavReport> {
        (**self).report()
    }

    fn layer(&self) -> Option<&crate::LocalLayer> {
        (**self).layer()
    }
}
