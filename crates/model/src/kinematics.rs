use std::f64::consts::PI;

/// A planar pose of the unicycle: the axle midpoint (x, y) in metres and the heading θ in
/// radians, measured from the x axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// x of the axle midpoint (m).
    pub x: f64,
    /// y of the axle midpoint (m).
    pub y: f64,
    /// Heading (rad).
    pub theta: f64,
}

impl Pose {
    /// A pose from its three coordinates.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// Euclidean distance between the positions of two poses (headings ignored).
    pub fn distance(&self, other: &Pose) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    /// The point at distance `b` ahead of the axle along the heading (report eq. 3.1).
    pub fn point_ahead(&self, b: f64) -> (f64, f64) {
        let (s, c) = self.theta.sin_cos();
        (self.x + b * c, self.y + b * s)
    }

    /// True when every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// `self ∘ b`: the pose `b`, given in the frame `self` places, in `self`'s parent
    /// frame (map → odom composed with odom → base is map → base).
    pub fn compose(&self, b: Pose) -> Pose {
        let (s, c) = self.theta.sin_cos();
        Pose::new(
            self.x + c * b.x - s * b.y,
            self.y + s * b.x + c * b.y,
            wrap_angle(self.theta + b.theta),
        )
    }

    /// The pose that undoes this one: `a.compose(a.inverse())` is the identity.
    pub fn inverse(&self) -> Pose {
        let (s, c) = self.theta.sin_cos();
        Pose::new(
            -c * self.x - s * self.y,
            s * self.x - c * self.y,
            -self.theta,
        )
    }
}

/// The unicycle's inputs: driving velocity v (m/s) and steering velocity ω (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Driving velocity (m/s).
    pub v: f64,
    /// Steering velocity (rad/s).
    pub omega: f64,
}

impl Command {
    /// A command from (v, ω).
    pub const fn new(v: f64, omega: f64) -> Self {
        Self { v, omega }
    }

    /// Standing still.
    pub const ZERO: Command = Command { v: 0.0, omega: 0.0 };

    /// The same curve driven `s` times as fast (v and ω scaled together, so v/ω is kept).
    pub fn scaled(self, s: f64) -> Self {
        Self::new(self.v * s, self.omega * s)
    }
}

/// A command held for a duration: the one piece every planner, smoother and timing step
/// works in (a motion primitive, a Dubins arc or straight, a timed path row).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// The command held.
    pub command: Command,
    /// How long it is held (s).
    pub duration: f64,
}

impl Motion {
    /// `command` held for `duration` seconds.
    pub const fn new(command: Command, duration: f64) -> Self {
        Self { command, duration }
    }

    /// Distance driven (m); 0 for a turn in place.
    pub fn length(&self) -> f64 {
        self.command.v.abs() * self.duration
    }

    /// Where the motion ends when driven from `from`.
    pub fn end(&self, from: Pose) -> Pose {
        integrate(from, self.command, self.duration)
    }
}

/// Distance driven along `motions` (m).
pub fn length(motions: &[Motion]) -> f64 {
    motions.iter().map(Motion::length).sum()
}

/// Where `motions` end when driven one after another from `start`.
pub fn drive(start: Pose, motions: &[Motion]) -> Pose {
    motions.iter().fold(start, |p, m| m.end(p))
}

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    // rem_euclid maps to [0, 2π), so w lies in [−π, π): move the closed end to +π.
    if w <= -PI { w + 2.0 * PI } else { w }
}

/// Below this |ω·dt| the arc formula loses digits to cancellation; the series is exact to
/// far below a nanometre there.
const SMALL_TURN: f64 = 1e-6;

/// Exact solution of the unicycle (report eq. 1.3) from `pose` under the constant
/// `command` for `dt` seconds: a circular arc of radius v/ω, or a straight segment when
/// ω = 0. Negative `dt` integrates backwards.
pub fn integrate(pose: Pose, command: Command, dt: f64) -> Pose {
    let Command { v, omega } = command;
    let dtheta = omega * dt;
    let theta1 = pose.theta + dtheta;
    let (dx, dy) = if dtheta.abs() < SMALL_TURN {
        // sin(φ+Δ)−sin φ over Δ/dt expanded: the chord along the mid heading, with the
        // sinc correction, which keeps the error O(Δ^4).
        let mid = pose.theta + 0.5 * dtheta;
        let chord = v * dt * (1.0 - dtheta * dtheta / 24.0);
        (chord * mid.cos(), chord * mid.sin())
    } else {
        let r = v / omega;
        (
            r * (theta1.sin() - pose.theta.sin()),
            r * (pose.theta.cos() - theta1.cos()),
        )
    };
    Pose::new(pose.x + dx, pose.y + dy, theta1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn composing_with_the_inverse_gives_the_identity() {
        let identity =
            |p: Pose| p.x.abs() < 1e-12 && p.y.abs() < 1e-12 && wrap_angle(p.theta).abs() < 1e-12;
        for p in [
            Pose::new(1.0, -2.0, 0.7),
            Pose::new(-0.064, 0.0, std::f64::consts::PI),
            Pose::new(3.0, 4.0, -2.5),
        ] {
            assert!(identity(p.compose(p.inverse())), "{p:?}");
            assert!(identity(p.inverse().compose(p)), "{p:?}");
        }
        // A point a metre ahead of a robot at (1, 2) facing +y is at (1, 3).
        let q = Pose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2).compose(Pose::new(1.0, 0.0, 0.0));
        assert!((q.x - 1.0).abs() < 1e-12 && (q.y - 3.0).abs() < 1e-12);
    }

    #[test]
    fn wrap_angle_lands_in_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(2.5 * PI) - 0.5 * PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5 * PI) + 0.5 * PI).abs() < 1e-15);
        assert_eq!(wrap_angle(0.0), 0.0);
    }

    #[test]
    fn full_circle_returns_to_start() {
        let start = Pose::new(1.0, -2.0, 0.3);
        for &(v, w) in &[(0.26, 1.82), (0.1, -0.5), (-0.2, 0.9)] {
            let period = 2.0 * PI / f64::abs(w);
            let end = integrate(start, Command::new(v, w), period);
            assert!(end.distance(&start) < 1e-12, "{end:?}");
            assert!(wrap_angle(end.theta - start.theta).abs() < 1e-12);
        }
    }

    #[test]
    fn half_circle_lands_one_diameter_away() {
        // Radius v/ω = 0.5 m to the left from heading 0: ends at (0, 1) facing −x.
        let end = integrate(Pose::new(0.0, 0.0, 0.0), Command::new(0.5, 1.0), PI);
        assert!(end.x.abs() < 1e-12 && (end.y - 1.0).abs() < 1e-12);
        assert!((end.theta - PI).abs() < 1e-15);
    }

    #[test]
    fn straight_line_and_spin() {
        let end = integrate(Pose::new(1.0, 1.0, PI / 4.0), Command::new(0.26, 0.0), 2.0);
        let d = 0.52 / 2f64.sqrt();
        assert!((end.x - 1.0 - d).abs() < 1e-15 && (end.y - 1.0 - d).abs() < 1e-15);
        let spun = integrate(Pose::new(3.0, 4.0, 0.0), Command::new(0.0, 1.5), 1.0);
        assert_eq!((spun.x, spun.y, spun.theta), (3.0, 4.0, 1.5));
    }

    proptest! {
        #[test]
        fn integration_composes(x in -5.0..5.0f64, y in -5.0..5.0f64, th in -4.0..4.0f64,
                                v in -0.3..0.3f64, w in -2.0..2.0f64,
                                t1 in 0.0..3.0f64, t2 in 0.0..3.0f64) {
            let p = Pose::new(x, y, th);
            let c = Command::new(v, w);
            let once = integrate(p, c, t1 + t2);
            let twice = integrate(integrate(p, c, t1), c, t2);
            prop_assert!(once.distance(&twice) < 1e-9);
            prop_assert!((once.theta - twice.theta).abs() < 1e-9);
        }

        #[test]
        fn integration_runs_backwards(x in -5.0..5.0f64, y in -5.0..5.0f64, th in -4.0..4.0f64,
                                      v in -0.3..0.3f64, w in -2.0..2.0f64, t in 0.0..3.0f64) {
            let p = Pose::new(x, y, th);
            let c = Command::new(v, w);
            let back = integrate(integrate(p, c, t), c, -t);
            prop_assert!(back.distance(&p) < 1e-9);
        }

        #[test]
        fn tiny_turns_agree_with_the_arc_formula(w in 1e-7..1e-5f64, t in 0.01..1.0f64) {
            // Both branches of integrate describe the same curve around the switch-over.
            let p = Pose::new(0.0, 0.0, 0.7);
            let c = Command::new(0.26, w);
            let a = integrate(p, c, t);
            let r = 0.26 / w;
            let exact_x = r * ((0.7 + w * t).sin() - 0.7f64.sin());
            let exact_y = r * (0.7f64.cos() - (0.7 + w * t).cos());
            prop_assert!((a.x - exact_x).abs() < 1e-7 && (a.y - exact_y).abs() < 1e-7);
        }
    }
}
