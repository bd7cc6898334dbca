//! Input/output feedback linearization about point B (report §3.1).

use model::{Command, Path, Pose, Reference};

/// Input/output feedback linearization about point B (report §3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IoLinearization {
    /// Gain on the x error of point B (1/s), k1 > 0.
    pub k1: f64,
    /// Gain on the y error of point B (1/s), k2 > 0.
    pub k2: f64,
    /// Rule for b, the distance of point B ahead of the axle.
    pub b: PointB,
    /// Where the desired point B comes from.
    pub target: Target,
}

impl IoLinearization {
    /// The report's controller (§4.1): k1 = 2.5, k2 = 1, b = the sample spacing (at least
    /// 2 cm), the next sample as target.
    pub const REPORT: Self = Self {
        k1: 2.5,
        k2: 1.0,
        b: PointB::REPORT,
        target: Target::NextSample,
    };

    /// The corrected linearization: point B of the exact reference pose moving with it
    /// (so the feed-forward is exact), b = 0.1 m — about half the footprint radius, far
    /// enough ahead for ω to stay moderate, near enough for the axle to follow — and
    /// k1 = k2 = 2 (a 0.5 s error time constant on both axes).
    pub const CORRECTED: Self = Self {
        k1: 2.0,
        k2: 2.0,
        b: PointB::Fixed(0.1),
        target: Target::ReferencePose,
    };

    /// The command at time `t` from `pose` along `path`: the b used and the command.
    ///
    /// The segment is chosen by time (the path file is timed); the report's loop advanced
    /// one sample per control tick, which is the same thing when samples are one control
    /// period apart.
    pub fn track(&self, pose: Pose, path: &Path, reference: &Reference) -> (f64, Command) {
        let b = self.b.at(path, reference.segment);
        let command = match self.target {
            Target::ReferencePose => self.command(pose, reference, b),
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
                self.command_to(pose, (next.pose.x, next.pose.y), yd_dot, b)
            }
        };
        (b, command)
    }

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

/// How the controller chooses b, the distance of point B ahead of the axle.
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
    /// The report's rule: the sample spacing, at least 2 cm.
    pub const REPORT: Self = Self::SampleSpacing { min: 0.02 };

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
