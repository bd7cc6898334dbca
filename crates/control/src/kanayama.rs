//! Kanayama's tracking law.

use model::{Command, Pose, Reference, wrap_angle};

/// Kanayama's tracking law (Kanayama et al., "A stable tracking control method for an
/// autonomous mobile robot", ICRA 1990): with the error (e_x, e_y, e_θ) of the reference
/// pose in the robot's frame,
///
/// v = v_r cos e_θ + k_x e_x,  ω = ω_r + v_r (k_y e_y + k_θ sin e_θ).
///
/// For k_x, k_y, k_θ > 0 and a reference moving forward (v_r > 0) the error converges to
/// zero: V = e_x² + e_y² + 2 (1 − cos e_θ) / k_y is a Lyapunov function with
/// V̇ = −2 k_x e_x² − 2 v_r k_θ sin² e_θ / k_y ≤ 0. Unlike point-B linearization it
/// corrects the heading too, so the robot arrives aligned with the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kanayama {
    /// Along-track gain (1/s).
    pub kx: f64,
    /// Cross-track gain (1/m²).
    pub ky: f64,
    /// Heading gain (1/m).
    pub ktheta: f64,
}

impl Kanayama {
    /// Gains for the Waffle at up to 0.26 m/s: k_x = 3 /s; k_y = 40 /m² and k_θ = 8 /m,
    /// which at 0.2 m/s put the cross-track dynamics at ω_n = √(v k_y) ≈ 2.8 rad/s with
    /// damping k_θ / (2√k_y) ≈ 0.63.
    pub const DEFAULT: Self = Self {
        kx: 3.0,
        ky: 40.0,
        ktheta: 8.0,
    };

    /// The command that brings `pose` onto `reference`.
    pub fn command(&self, pose: Pose, reference: &Reference) -> Command {
        let r = reference.pose;
        let (s, c) = pose.theta.sin_cos();
        let (dx, dy) = (r.x - pose.x, r.y - pose.y);
        let (ex, ey) = (c * dx + s * dy, -s * dx + c * dy);
        let et = wrap_angle(r.theta - pose.theta);
        let Command { v: vr, omega: wr } = reference.command;
        Command::new(
            vr * et.cos() + self.kx * ex,
            wr + vr * (self.ky * ey + self.ktheta * et.sin()),
        )
    }
}
