//! Feedback controllers for the unicycle, from the report's chapter 3 and beyond. They see
//! poses, references and the path — never obstacles: keeping clear is the planner's job,
//! and the inflation margin is what the controller is allowed to use.
//!
//! Tracking laws ([`Law`]):
//! - [`IoLinearization`] (report §3.1): tracks point B at distance b ahead of the axle,
//!   y = (x + b cos θ, y + b sin θ), with u = ẏ_d + K (y_d − y) and [v, ω] = T(θ)⁻¹ u
//!   (eqs. 3.1–3.4). The desired point is either the report's "next sample"
//!   ([`Target::NextSample`]) or point B of the exact reference pose.
//! - [`Kanayama`]: the Lyapunov-stable tracking law with heading correction.
//! - [`PurePursuit`]: regulated pure pursuit (Nav2's controller) on the timed path.
//!
//! At the goal, [`PostureRegulator`] (report §3.2, eq. 3.6) in polar coordinates, in the
//! goal's frame so any goal heading works, until [`GoalTolerance`] holds. A [`ControllerConfig`]
//! bundles one law with the regulator, the saturation and the stop rule; a [`Controller`]
//! runs it along one path to one goal and decides, each period, which phase runs and when
//! the run is over, so a loop needs nothing else; a [`Watchdog`] stops it when the robot
//! does not do what it is told.
//!
//! ```
//! use control::{GoalTolerance, PostureRegulator};
//! use model::{integrate, Pose};
//! let goal = Pose::new(2.0, 1.0, 2.5);
//! let reg = PostureRegulator::REPORT;
//! let mut pose = Pose::new(1.0, 1.5, -0.4);
//! for _ in 0..6000 {
//!     pose = integrate(pose, reg.command(pose, goal), 0.01);
//! }
//! assert!(GoalTolerance::REPORT.reached(pose, goal));
//! ```
#![warn(missing_docs)]

mod controller;
mod io;
mod kanayama;
mod posture;
mod pursuit;
mod settings;
mod watchdog;

pub use controller::{Controller, PARK_ENTRY, PARK_RELEASE, Phase, Step};
pub use io::{IoLinearization, PointB, Target, point_b_velocity};
pub use kanayama::Kanayama;
pub use posture::{GoalTolerance, PostureRegulator};
pub use pursuit::PurePursuit;
pub use settings::{ControllerConfig, Law, Saturation, Tracking};
pub use watchdog::{Fault, Watchdog, WatchdogConfig};

/// A controller configuration that cannot work.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain or distance that must be positive and finite is not.
    #[error("{field} must be a positive finite number, got {value}")]
    NotPositive {
        /// Field name, as in the scenario file.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::{Command, Pose, Reference, integrate};

    #[test]
    fn on_the_reference_the_command_is_the_feed_forward() {
        let r = Reference {
            pose: Pose::new(1.0, 2.0, 0.7),
            command: Command::new(0.2, 0.5),
            segment: 0,
        };
        let c = IoLinearization::REPORT.command(r.pose, &r, 0.05);
        assert!(
            (c.v - 0.2).abs() < 1e-12 && (c.omega - 0.5).abs() < 1e-12,
            "{c:?}"
        );
    }

    #[test]
    fn point_b_error_decays_at_the_gains() {
        // Without saturation the I/O-linearized loop is ẽ = −K ẽ exactly: after 1 s the
        // x error of point B is e^{−k1} of what it was, the y error e^{−k2}.
        let io = IoLinearization::REPORT;
        let b = 0.1;
        let reference = |t: f64| Reference {
            pose: integrate(Pose::new(0.0, 0.0, 0.0), Command::new(0.2, 0.0), t),
            command: Command::new(0.2, 0.0),
            segment: 0,
        };
        let mut pose = Pose::new(-0.02, 0.01, 0.0);
        let e0 = {
            let (px, py) = pose.point_ahead(b);
            let (rx, ry) = reference(0.0).pose.point_ahead(b);
            (rx - px, ry - py)
        };
        let dt = 1e-4;
        for k in 0..10_000 {
            let c = io.command(pose, &reference(k as f64 * dt), b);
            pose = integrate(pose, c, dt);
        }
        let (px, py) = pose.point_ahead(b);
        let (rx, ry) = reference(1.0).pose.point_ahead(b);
        assert!(((rx - px) / e0.0 - (-2.5f64).exp()).abs() < 1e-3);
        assert!(((ry - py) / e0.1 - (-1.0f64).exp()).abs() < 1e-3);
    }

    #[test]
    fn posture_command_at_the_goal_is_zero_for_any_heading() {
        for k in 0..12 {
            let goal = Pose::new(3.0, -1.0, -3.0 + 0.5 * k as f64);
            let c = PostureRegulator::REPORT.command(goal, goal);
            assert!(c.v.abs() < 1e-12 && c.omega.abs() < 1e-12, "{c:?}");
        }
    }

    #[test]
    fn posture_is_invariant_under_rigid_motions() {
        // Moving robot and goal together by the same rotation and translation leaves the
        // command unchanged: the law lives in the goal's frame.
        let reg = PostureRegulator::REPORT;
        let (pose, goal) = (Pose::new(0.3, -0.2, 1.0), Pose::new(0.0, 0.0, 0.0));
        let base = reg.command(pose, goal);
        let (a, tx, ty) = (2.2f64, 4.0, 7.0);
        let (s, c) = a.sin_cos();
        let moved =
            |p: Pose| Pose::new(tx + c * p.x - s * p.y, ty + s * p.x + c * p.y, p.theta + a);
        let other = reg.command(moved(pose), moved(goal));
        assert!((base.v - other.v).abs() < 1e-12 && (base.omega - other.omega).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_field() {
        let bad = ControllerConfig {
            law: Law::IoLinearization(IoLinearization {
                k1: -1.0,
                ..IoLinearization::REPORT
            }),
            ..ControllerConfig::REPORT
        };
        assert_eq!(
            bad.validate(),
            Err(ControlError::NotPositive {
                field: "io_k1",
                value: -1.0
            })
        );
        let bad_b = ControllerConfig {
            law: Law::IoLinearization(IoLinearization {
                b: PointB::Fixed(0.0),
                ..IoLinearization::REPORT
            }),
            ..ControllerConfig::REPORT
        };
        let bad_k2 = ControllerConfig {
            law: Law::IoLinearization(IoLinearization {
                k2: f64::NAN,
                ..IoLinearization::REPORT
            }),
            ..ControllerConfig::REPORT
        };
        assert!(matches!(
            bad_k2.validate(),
            Err(ControlError::NotPositive { field: "io_k2", .. })
        ));
        assert!(matches!(
            bad_b.validate(),
            Err(ControlError::NotPositive { field: "b", .. })
        ));
        assert!(ControllerConfig::REPORT.validate().is_ok());
    }
}
