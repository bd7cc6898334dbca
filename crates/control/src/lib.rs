//! Feedback controllers for the unicycle, from the report's chapter 3. They see poses,
//! references and the path — never obstacles: keeping clear is the planner's job, and the
//! inflation margin is what the controller is allowed to use.
//!
//! - [`IoLinearization`] (report §3.1): tracks point B at distance b ahead of the axle,
//!   y = (x + b cos θ, y + b sin θ), with u = ẏ_d + K (y_d − y) and [v, ω] = T(θ)⁻¹ u
//!   (eqs. 3.1–3.4). The desired point is either the report's "next sample"
//!   ([`Target::NextSample`], the seed) or point B of the exact reference pose.
//! - [`PostureRegulator`] (report §3.2, eq. 3.6) in polar coordinates, expressed in the
//!   goal's frame so any goal heading works.
//! - [`Tracker`]: the two in sequence with the rule that picks b, as the seed profile runs
//!   them.
//!
//! ```
//! use control::{GoalTolerance, PostureRegulator};
//! use model::{integrate, Pose};
//! let goal = Pose::new(2.0, 1.0, 2.5);
//! let reg = PostureRegulator::SEED;
//! let mut pose = Pose::new(1.0, 1.5, -0.4);
//! for _ in 0..6000 {
//!     pose = integrate(pose, reg.command(pose, goal), 0.01);
//! }
//! assert!(GoalTolerance::SEED.reached(pose, goal));
//! ```
#![warn(missing_docs)]

use model::{Command, Path, Pose, Reference, wrap_angle};

/// Input/output feedback linearization about point B (report §3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IoLinearization {
    /// Gain on the x error of point B (1/s), k1 > 0.
    pub k1: f64,
    /// Gain on the y error of point B (1/s), k2 > 0.
    pub k2: f64,
}

impl IoLinearization {
    /// The report's gains: k1 = 2.5, k2 = 1 (§4.1).
    pub const SEED: Self = Self { k1: 2.5, k2: 1.0 };

    /// The command that drives point B (at distance `b` ahead of the axle) onto point B of
    /// the reference pose with the reference's feed-forward velocity (eqs. 3.2–3.4).
    /// `b` must not be 0 (T(θ) is singular there); [`PointB`] keeps it away from 0.
    pub fn command(&self, pose: Pose, reference: &Reference, b: f64) -> Command {
        let r = reference.pose;
        self.command_to(
            pose,
            r.point_ahead(b),
            point_b_velocity(r.theta, reference.command, b),
            b,
        )
    }

    /// The command that drives point B towards the desired point `yd` moving at `yd_dot`:
    /// u = ẏ_d + K (y_d − y), [v, ω] = T(θ)⁻¹ u (eqs. 3.3–3.4).
    pub fn command_to(&self, pose: Pose, yd: (f64, f64), yd_dot: (f64, f64), b: f64) -> Command {
        let (s, c) = pose.theta.sin_cos();
        let (y1, y2) = pose.point_ahead(b);
        let u1 = yd_dot.0 + self.k1 * (yd.0 - y1);
        let u2 = yd_dot.1 + self.k2 * (yd.1 - y2);
        Command::new(u1 * c + u2 * s, (-u1 * s + u2 * c) / b)
    }
}

/// Velocity of point B for a unicycle at heading `theta` driven by `command`: T(θ)[v, ω]
/// (eq. 3.2).
pub fn point_b_velocity(theta: f64, command: Command, b: f64) -> (f64, f64) {
    let (s, c) = theta.sin_cos();
    (
        command.v * c - command.omega * b * s,
        command.v * s + command.omega * b * c,
    )
}

/// Where the desired point B comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The report's code (fig. 3.1): y_d is the position of the *next* path sample, held
    /// for the whole segment, and ẏ_d is computed from the current sample's (v, ω, θ).
    /// On a straight segment with b equal to the sample spacing this is point B of the
    /// segment's first sample.
    NextSample,
    /// Point B of the exact reference pose at the current time, moving with it.
    ReferencePose,
}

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

/// The path-tracking law of a [`Tracker`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// Input/output linearization about point B (with [`Tracker::b`], [`Tracker::target`]).
    IoLinearization(IoLinearization),
    /// Kanayama's nonlinear tracking law.
    Kanayama(Kanayama),
    /// Regulated pure pursuit.
    PurePursuit(PurePursuit),
}

/// How the tracker chooses b, the distance of point B ahead of the axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointB {
    /// The report's choice: the distance between the two path samples around the current
    /// time, but never less than `min` (a turn in place has samples 0 m apart).
    SampleSpacing {
        /// Lower bound on b (m).
        min: f64,
    },
    /// A fixed distance (m).
    Fixed(f64),
}

impl PointB {
    /// The seed rule: the sample spacing, at least 2 cm.
    pub const SEED: Self = Self::SampleSpacing { min: 0.02 };

    /// The b to use on the path segment that starts at sample `segment`.
    pub fn at(&self, path: &Path, segment: usize) -> f64 {
        match *self {
            Self::Fixed(b) => b,
            Self::SampleSpacing { min } => {
                let s = path.samples();
                let k = segment.min(s.len() - 2);
                s[k].pose.distance(&s[k + 1].pose).max(min)
            }
        }
    }
}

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
    pub const SEED: Self = Self {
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
    pub const SEED: Self = Self {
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

/// How commands beyond the limits are treated before they reach the base.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Saturation {
    /// Leave it to the base, which clips v and ω separately and then each wheel (the
    /// report's behaviour): the robot leaves the curve it was asked to drive.
    Clip,
    /// Scale v and ω together into the wheel diamond, so the commanded curvature v/ω is
    /// kept and only the speed drops.
    Scale,
}

impl Saturation {
    /// The command to send for `command`.
    pub fn apply(self, robot: &model::Robot, command: Command) -> Command {
        match self {
            Saturation::Clip => command,
            Saturation::Scale => command.scaled(robot.drivable_scale(command)),
        }
    }
}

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

/// The seed pipeline's controller: input/output linearization along the path, then posture
/// regulation at its end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracker {
    /// Path tracking.
    pub law: Law,
    /// Rule for b.
    pub b: PointB,
    /// Where the desired point B comes from.
    pub target: Target,
    /// How a command beyond the robot's limits is brought back within them.
    pub saturation: Saturation,
    /// Once inside the position tolerance, turn in place to the goal heading instead of
    /// running the polar law, which is singular at ρ = 0 and, asked for a fine heading
    /// there, spins without end (the report's regulator does not do this).
    pub align_in_place: bool,
    /// Goal regulation.
    pub posture: PostureRegulator,
    /// Stop rule.
    pub tolerance: GoalTolerance,
}

impl Tracker {
    /// The report's controller and gains (SPEC §4).
    pub const SEED: Self = Self {
        law: Law::IoLinearization(IoLinearization::SEED),
        b: PointB::SEED,
        target: Target::NextSample,
        saturation: Saturation::Clip,
        align_in_place: false,
        posture: PostureRegulator::SEED,
        tolerance: GoalTolerance::SEED,
    };

    /// The corrected I/O linearization: point B of the exact reference pose moving with
    /// it (so the feed-forward is exact), b = 0.1 m — about half the footprint radius,
    /// far enough ahead for ω to stay moderate, near enough for the axle to follow — and
    /// saturation that keeps the curve. Gains k1 = k2 = 2 (a 0.5 s error time constant on
    /// both axes), posture regulation as the seed.
    pub const CORRECTED: Self = Self {
        law: Law::IoLinearization(IoLinearization { k1: 2.0, k2: 2.0 }),
        b: PointB::Fixed(0.1),
        target: Target::ReferencePose,
        saturation: Saturation::Scale,
        align_in_place: true,
        posture: PostureRegulator::SEED,
        tolerance: GoalTolerance::FINE,
    };

    /// Kanayama's law with curve-keeping saturation and the seed posture regulator.
    pub const KANAYAMA: Self = Self {
        law: Law::Kanayama(Kanayama::DEFAULT),
        b: PointB::Fixed(0.1),
        target: Target::ReferencePose,
        saturation: Saturation::Scale,
        align_in_place: true,
        posture: PostureRegulator::SEED,
        tolerance: GoalTolerance::FINE,
    };

    /// Regulated pure pursuit with curve-keeping saturation and the fine stop rule.
    pub const PURE_PURSUIT: Self = Self {
        law: Law::PurePursuit(PurePursuit::DEFAULT),
        b: PointB::Fixed(0.1),
        target: Target::ReferencePose,
        saturation: Saturation::Scale,
        align_in_place: true,
        posture: PostureRegulator::SEED,
        tolerance: GoalTolerance::FINE,
    };

    /// The posture-phase command from `pose` towards `goal`.
    pub fn regulate(&self, pose: Pose, goal: Pose) -> Command {
        if self.align_in_place && pose.distance(&goal) <= self.tolerance.position {
            return Command::new(0.0, self.posture.k2 * wrap_angle(goal.theta - pose.theta));
        }
        self.posture.command(pose, goal)
    }

    /// The law's name, as the scenario file spells it.
    pub fn name(&self) -> &'static str {
        match (self.law, self.target) {
            (Law::Kanayama(_), _) => "kanayama",
            (Law::PurePursuit(_), _) => "pure-pursuit",
            (Law::IoLinearization(_), Target::NextSample) => "io-linearization-seed",
            (Law::IoLinearization(_), Target::ReferencePose) => "io-linearization",
        }
    }

    /// Checks every gain, distance and tolerance. k3 may be any finite number.
    ///
    /// # Errors
    /// [`ControlError::NotPositive`] naming the field.
    pub fn validate(self) -> Result<Self, ControlError> {
        let b = match self.b {
            PointB::Fixed(b) => ("b", b),
            PointB::SampleSpacing { min } => ("b_min", min),
        };
        let (g1, g2, g3) = match self.law {
            Law::IoLinearization(io) => (("io_k1", io.k1), ("io_k2", io.k2), ("io_k2", io.k2)),
            Law::Kanayama(k) => (("kx", k.kx), ("ky", k.ky), ("ktheta", k.ktheta)),
            Law::PurePursuit(p) => (
                ("lookahead_time", p.lookahead_time),
                ("min_lookahead", p.min_lookahead),
                ("min_radius", p.min_radius),
            ),
        };
        for (field, value) in [
            g1,
            g2,
            g3,
            b,
            ("posture_k1", self.posture.k1),
            ("posture_k2", self.posture.k2),
            ("position_tolerance", self.tolerance.position),
            ("heading_tolerance", self.tolerance.heading),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ControlError::NotPositive { field, value });
            }
        }
        if !self.posture.k3.is_finite() {
            return Err(ControlError::NotPositive {
                field: "posture_k3",
                value: self.posture.k3,
            });
        }
        Ok(self)
    }

    /// The tracking command at time `t` from `pose`: the reference there, the b used, and
    /// the (unsaturated) command.
    ///
    /// The segment is chosen by time (the path file is timed); the report's loop advanced
    /// one sample per control tick, which is the same thing when samples are one control
    /// period apart.
    pub fn track(&self, pose: Pose, path: &Path, t: f64) -> (Reference, f64, Command) {
        let reference = path.reference_at(t);
        let b = self.b.at(path, reference.segment);
        let io = match self.law {
            Law::Kanayama(k) => return (reference, 0.0, k.command(pose, &reference)),
            Law::PurePursuit(p) => return (reference, 0.0, p.command(pose, path, t)),
            Law::IoLinearization(io) => io,
        };
        let command = match self.target {
            Target::ReferencePose => io.command(pose, &reference, b),
            Target::NextSample => {
                let samples = path.samples();
                let k = reference.segment.min(samples.len() - 2);
                let (here, next) = (samples[k], samples[k + 1]);
                // Past the end of the path the reference is at rest.
                let feed = if reference.command == Command::ZERO {
                    Command::ZERO
                } else {
                    here.command
                };
                let yd_dot = point_b_velocity(here.pose.theta, feed, b);
                io.command_to(pose, (next.pose.x, next.pose.y), yd_dot, b)
            }
        };
        (reference, b, command)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::integrate;

    #[test]
    fn on_the_reference_the_command_is_the_feed_forward() {
        let r = Reference {
            pose: Pose::new(1.0, 2.0, 0.7),
            command: Command::new(0.2, 0.5),
            segment: 0,
        };
        let c = IoLinearization::SEED.command(r.pose, &r, 0.05);
        assert!(
            (c.v - 0.2).abs() < 1e-12 && (c.omega - 0.5).abs() < 1e-12,
            "{c:?}"
        );
    }

    #[test]
    fn point_b_error_decays_at_the_gains() {
        // Without saturation the I/O-linearized loop is ẽ = −K ẽ exactly: after 1 s the
        // x error of point B is e^{−k1} of what it was, the y error e^{−k2}.
        let io = IoLinearization::SEED;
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
            let c = PostureRegulator::SEED.command(goal, goal);
            assert!(c.v.abs() < 1e-12 && c.omega.abs() < 1e-12, "{c:?}");
        }
    }

    #[test]
    fn posture_is_invariant_under_rigid_motions() {
        // Moving robot and goal together by the same rotation and translation leaves the
        // command unchanged: the law lives in the goal's frame.
        let reg = PostureRegulator::SEED;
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
        let bad = Tracker {
            law: Law::IoLinearization(IoLinearization { k1: -1.0, k2: 1.0 }),
            ..Tracker::SEED
        };
        assert_eq!(
            bad.validate(),
            Err(ControlError::NotPositive {
                field: "io_k1",
                value: -1.0
            })
        );
        let bad_b = Tracker {
            b: PointB::Fixed(0.0),
            ..Tracker::SEED
        };
        assert!(matches!(
            bad_b.validate(),
            Err(ControlError::NotPositive { field: "b", .. })
        ));
        assert!(Tracker::SEED.validate().is_ok());
    }
}
