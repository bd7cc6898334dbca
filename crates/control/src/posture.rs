//! Posture regulation (report §3.2) and the stop rule.

use model::{Command, Pose, wrap_angle};

/// Posture regulation in polar coordinates (report §3.2, eq. 3.6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostureRegulator {
    /// Gain on ρ (1/s), k1 > 0.
    pub k1: f64,
    /// Gain on γ (1/s), k2 > 0.
    pub k2: f64,
    /// Weight of δ in ω.
    pub k3: f64,
}

impl PostureRegulator {
    /// The report's gains: k1 = 2, k2 = 1, k3 = 3 (§4.1).
    pub const REPORT: Self = Self {
        k1: 2.0,
        k2: 1.0,
        k3: 3.0,
    };

    /// The command towards `goal` from `pose`.
    ///
    /// The report's eq. 3.5 assumes the goal at the origin with heading 0; here the pose is
    /// first expressed in the goal's frame, so any goal heading works. With (x, y, θ) the
    /// robot's pose in that frame: ρ = |(x, y)|, γ = atan2(y, x) − θ + π, δ = γ + θ, both
    /// wrapped to (−π, π], and sin γ cos γ / γ takes its limit 1 at γ = 0. Exactly at the
    /// goal position, where γ is undefined, it turns in place: v = 0, ω = −k2 θ.
    pub fn command(&self, pose: Pose, goal: Pose) -> Command {
        let (s, c) = goal.theta.sin_cos();
        let (dx, dy) = (pose.x - goal.x, pose.y - goal.y);
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        let theta = wrap_angle(pose.theta - goal.theta);
        let rho = x.hypot(y);
        if rho < 1e-12 {
            // At the goal position the polar angles are undefined (atan2(0, 0)); only the
            // heading is left to correct, so turn in place towards it.
            return Command::new(0.0, -self.k2 * theta);
        }
        let gamma = wrap_angle(y.atan2(x) - theta + std::f64::consts::PI);
        let delta = wrap_angle(gamma + theta);
        let sc_over_g = if gamma.abs() < 1e-9 {
            1.0
        } else {
            gamma.sin() * gamma.cos() / gamma
        };
        Command::new(
            self.k1 * rho * gamma.cos(),
            self.k2 * gamma + self.k1 * sc_over_g * (gamma + self.k3 * delta),
        )
    }
}

/// When the posture regulator stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalTolerance {
    /// Largest position error (m).
    pub position: f64,
    /// Largest |heading error| (rad).
    pub heading: f64,
}

impl GoalTolerance {
    /// The report's stop rule: 0.05 m and 0.15 rad (fig. 3.3).
    pub const REPORT: Self = Self {
        position: 0.05,
        heading: 0.15,
    };

    /// Tighter than the report's: 5 mm and 0.02 rad, what the profiled trajectories and
    /// the corrected controllers reach.
    pub const FINE: Self = Self {
        position: 0.005,
        heading: 0.02,
    };

    /// True when `pose` is within tolerance of `goal`.
    pub fn reached(&self, pose: Pose, goal: Pose) -> bool {
        pose.distance(&goal) <= self.position
            && wrap_angle(goal.theta - pose.theta).abs() <= self.heading
    }
}
