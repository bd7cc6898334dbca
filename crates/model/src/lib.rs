//! The bottom of diffbot: what a differential-drive robot *is*, independent of any room,
//! planner or controller.
//!
//! - [`Pose`] and [`Command`] (the unicycle's state and its inputs (v, ω), report eq. 1.3),
//!   and [`Motion`], a command held for a duration;
//! - [`integrate`]: the exact solution of the unicycle for a constant command — an arc, or
//!   a straight line when ω = 0 — which every other crate uses, so that the planner, the
//!   path file and the simulator agree to rounding;
//! - [`Robot`]: physical numbers (TurtleBot3 Waffle preset), the wheel mapping both ways
//!   (report §1.1.1) and the wheel-speed limit of contract §2;
//! - [`Dubins`]: shortest forward paths between poses for a given turning radius;
//! - [`Path`]: a timed sequence of poses with the command that carries each sample to the
//!   next, and its CSV file format (contract §7).
//!
//! ```
//! use model::{integrate, Command, Pose};
//! // A quarter circle of radius 1 m to the left.
//! let end = integrate(Pose::new(0.0, 0.0, 0.0), Command::new(1.0, 1.0), std::f64::consts::FRAC_PI_2);
//! assert!((end.x - 1.0).abs() < 1e-12 && (end.y - 1.0).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

pub mod dubins;
mod kinematics;
mod path;
mod robot;
mod setting;

pub use dubins::Dubins;
pub use kinematics::{Command, Motion, Pose, drive, integrate, length, wrap_angle};
pub use path::{PATH_HEADER, Path, PathError, PathSample, Reference};
pub use robot::{Robot, RobotError};
pub use setting::{SettingError, at_least_zero, positive};

/// A number as a person reads it in a message: `1e308` and `1e-300`, not 309 digits.
pub fn readable(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
