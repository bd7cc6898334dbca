//! A controller: one path-tracking law, then posture regulation at the goal, with the
//! saturation and stop rule that go with them.

use model::{Command, Path, Pose, Reference, Robot, wrap_angle};

use crate::{
    ControlError, GoalTolerance, IoLinearization, Kanayama, PointB, PostureRegulator, PurePursuit,
};

/// The path-tracking law of a [`ControllerConfig`], each with its own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// Input/output linearization about point B.
    IoLinearization(IoLinearization),
    /// Kanayama's nonlinear tracking law.
    Kanayama(Kanayama),
    /// Regulated pure pursuit.
    PurePursuit(PurePursuit),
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
    pub fn apply(self, robot: &Robot, command: Command) -> Command {
        match self {
            Saturation::Clip => command,
            Saturation::Scale => command.scaled(robot.drivable_scale(command)),
        }
    }
}

/// A controller configuration: a tracking law along the path, then posture regulation at
/// its end. [`crate::Controller`] runs one in a loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    /// Path tracking.
    pub law: Law,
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

impl ControllerConfig {
    /// The report's controller and gains (contract §4).
    pub const REPORT: Self = Self {
        law: Law::IoLinearization(IoLinearization::REPORT),
        saturation: Saturation::Clip,
        align_in_place: false,
        posture: PostureRegulator::REPORT,
        tolerance: GoalTolerance::REPORT,
    };

    /// The corrected I/O linearization ([`IoLinearization::CORRECTED`]) with saturation
    /// that keeps the curve, the fine stop rule and the report's posture regulator.
    pub const CORRECTED: Self = Self {
        law: Law::IoLinearization(IoLinearization::CORRECTED),
        ..Self::FINE
    };

    /// Kanayama's law with curve-keeping saturation and the report's posture regulator.
    pub const KANAYAMA: Self = Self {
        law: Law::Kanayama(Kanayama::DEFAULT),
        ..Self::FINE
    };

    /// Regulated pure pursuit with curve-keeping saturation and the fine stop rule.
    pub const PURE_PURSUIT: Self = Self {
        law: Law::PurePursuit(PurePursuit::DEFAULT),
        ..Self::FINE
    };

    /// What the corrected controllers share.
    const FINE: Self = Self {
        law: Law::Kanayama(Kanayama::DEFAULT),
        saturation: Saturation::Scale,
        align_in_place: true,
        posture: PostureRegulator::REPORT,
        tolerance: GoalTolerance::FINE,
    };

    /// Every preset, by the name the scenario file gives it.
    pub const PRESETS: [(&'static str, ControllerConfig); 4] = [
        ("io-linearization-seed", Self::REPORT),
        ("io-linearization", Self::CORRECTED),
        ("kanayama", Self::KANAYAMA),
        ("pure-pursuit", Self::PURE_PURSUIT),
    ];

    /// The preset called `name`.
    pub fn preset(name: &str) -> Option<Self> {
        Self::PRESETS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, t)| t)
    }

    /// The posture-phase command from `pose` towards `goal`.
    pub fn regulate(&self, pose: Pose, goal: Pose) -> Command {
        if self.align_in_place && pose.distance(&goal) <= self.tolerance.position {
            return Command::new(0.0, self.posture.k2 * wrap_angle(goal.theta - pose.theta));
        }
        self.posture.command(pose, goal)
    }

    /// The law's name, as the scenario file spells it.
    pub fn name(&self) -> &'static str {
        match self.law {
            Law::Kanayama(_) => "kanayama",
            Law::PurePursuit(_) => "pure-pursuit",
            Law::IoLinearization(io) => match io.target {
                crate::Target::NextSample => "io-linearization-seed",
                crate::Target::ReferencePose => "io-linearization",
            },
        }
    }

    /// Checks every gain, distance and tolerance. k3 may be any finite number.
    ///
    /// # Errors
    /// [`ControlError::NotPositive`] naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        let law: Vec<(&'static str, f64)> = match self.law {
            Law::IoLinearization(io) => vec![
                ("io_k1", io.k1),
                ("io_k2", io.k2),
                match io.b {
                    PointB::Fixed(b) => ("b", b),
                    PointB::SampleSpacing { min } => ("b_min", min),
                },
            ],
            Law::Kanayama(k) => vec![("kx", k.kx), ("ky", k.ky), ("ktheta", k.ktheta)],
            Law::PurePursuit(p) => vec![
                ("lookahead_time", p.lookahead_time),
                ("min_lookahead", p.min_lookahead),
                ("kx", p.kx),
                ("min_radius", p.min_radius),
            ],
        };
        let common = [
            ("posture_k1", self.posture.k1),
            ("posture_k2", self.posture.k2),
            ("position_tolerance", self.tolerance.position),
            ("heading_tolerance", self.tolerance.heading),
        ];
        for (field, value) in law.into_iter().chain(common) {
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
        Ok(())
    }

    /// The tracking command at time `t` from `pose`.
    pub fn track(&self, pose: Pose, path: &Path, t: f64) -> Tracking {
        let reference = path.reference_at(t);
        let (b, command) = match self.law {
            Law::Kanayama(k) => (0.0, k.command(pose, &reference)),
            Law::PurePursuit(p) => (0.0, p.command(pose, path, t)),
            Law::IoLinearization(io) => io.track(pose, path, &reference),
        };
        Tracking {
            reference,
            b,
            command,
        }
    }
}

/// One tracking decision ([`ControllerConfig::track`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracking {
    /// The path's reference at the time asked.
    pub reference: Reference,
    /// The point-B offset used (m); 0 for the laws without a point B.
    pub b: f64,
    /// The command the law asks for, before saturation.
    pub command: Command,
}
