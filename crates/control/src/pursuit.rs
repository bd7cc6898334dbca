//! Regulated pure pursuit.

use model::{Command, Path, Pose};

/// Regulated pure pursuit (Macenski et al., "Regulated pure pursuit for robot path
/// tracking", Autonomous Robots 2023 — Nav2's controller on TurtleBots), adapted to a
/// timed reference: the carrot is the reference pose `lookahead_time` seconds ahead
/// (but at least `min_lookahead` metres), the curvature to reach it is κ = 2 y / ℓ² with
/// (x, y) the carrot in the robot's frame and ℓ its distance, and the speed is the
/// reference's plus `kx` times the along-track error (to stay on schedule), *regulated*
/// down on tight curves (radius below `min_radius`). ω = κ v.
///
/// It follows the path's shape rather than its timing, so it lags a time-indexed
/// reference more than the tracking laws; it never needs the reference heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PurePursuit {
    /// How far ahead in time the carrot is (s).
    pub lookahead_time: f64,
    /// Shortest carrot distance (m).
    pub min_lookahead: f64,
    /// Along-track gain (1/s).
    pub kx: f64,
    /// Curvature radius below which the speed is scaled down (m).
    pub min_radius: f64,
}

impl PurePursuit {
    /// 0.6 s ahead (16 cm at full speed), at least 12 cm; k_x = 1.5 /s; slowing below 0.3 m
    /// radius, Nav2's default regulation radius for small robots.
    pub const DEFAULT: Self = Self {
        lookahead_time: 0.6,
        min_lookahead: 0.12,
        kx: 1.5,
        min_radius: 0.3,
    };

    /// The command at time `t` from `pose` along `path`.
    pub fn command(&self, pose: Pose, path: &Path, t: f64) -> Command {
        let now = path.reference_at(t);
        let mut ahead = self.lookahead_time;
        let mut carrot = path.reference_at(t + ahead).pose;
        // Push the carrot out to the minimum distance (or the end of the path).
        while carrot.distance(&pose) < self.min_lookahead && t + ahead < path.duration() {
            ahead += 0.1;
            carrot = path.reference_at(t + ahead).pose;
        }
        let (s, c) = pose.theta.sin_cos();
        let (dx, dy) = (carrot.x - pose.x, carrot.y - pose.y);
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        let l2 = x * x + y * y;
        if l2 < 1e-12 {
            return Command::ZERO;
        }
        let kappa = 2.0 * y / l2;
        let r = now.pose;
        let ex = c * (r.x - pose.x) + s * (r.y - pose.y);
        let mut v = (now.command.v + self.kx * ex).max(0.0);
        if kappa.abs() * self.min_radius > 1.0 {
            v /= kappa.abs() * self.min_radius;
        }
        Command::new(v, kappa * v)
    }
}
