//! Faults the simulator can inject, to prove that the watchdog stops the robot safely:
//! an encoder that stops counting, a wheel that sticks or weakens, a burst of latency,
//! commands that never arrive; and the kidnapped robot, carried off where its encoders
//! cannot tell, for the localizer to find again.

use model::Command;

use crate::actuator::DriveFaults;

/// Which wheel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wheel {
    /// The right wheel.
    Right,
    /// The left wheel.
    Left,
}

/// What goes wrong.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// The encoders stop counting: odometry freezes.
    EncoderDropout,
    /// A wheel's motor follows only `strength` (0 to 1) of its setpoint; 0 is a stuck wheel.
    WeakWheel {
        /// The wheel.
        wheel: Wheel,
        /// Share of the setpoint it follows.
        strength: f64,
    },
    /// Every command reaches the motors `periods` control periods late.
    LatencyBurst {
        /// Extra delay in control periods.
        periods: usize,
    },
    /// No command reaches the base: it keeps the last one received until its command
    /// timeout ([`BASE_TIMEOUT`]), then stops, as ROS base controllers do.
    LostCommands,
    /// The kidnapped robot: at the fault's start it is lifted and put down `distance`
    /// metres away, facing elsewhere, clear of everything, while its encoders count
    /// nothing. (Instantaneous: the duration does not matter.)
    Kidnap {
        /// How far it is carried (m).
        distance: f64,
    },
}

/// Where a robot at `from` with a footprint of `radius` is carried `distance` metres to:
/// the first of 64 draws from `rng` (a direction, and a heading, each uniform) that
/// stands clear of everything by 0.1 m (exact clearance) inside the room. None when no
/// draw is clear.
pub fn carried_off(
    world: &geometry::World,
    from: model::Pose,
    distance: f64,
    radius: f64,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Option<model::Pose> {
    use rand::RngExt;
    (0..64).find_map(|_| {
        let a = std::f64::consts::TAU * rng.random::<f64>();
        let heading = std::f64::consts::PI * (2.0 * rng.random::<f64>() - 1.0);
        let to = model::Pose::new(
            from.x + distance * a.cos(),
            from.y + distance * a.sin(),
            heading,
        );
        (world.contains(to.x, to.y) && world.exact_clearance(to.x, to.y, radius) >= 0.1)
            .then_some(to)
    })
}

/// How long a base keeps driving on its last command when no new one arrives (s), as
/// `diff_drive_controller`'s `cmd_vel_timeout` (0.5 s) does.
pub const BASE_TIMEOUT: f64 = 0.5;

/// A fault from `at` for `duration` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultInjection {
    /// What goes wrong.
    pub kind: FaultKind,
    /// When it starts (s).
    pub at: f64,
    /// How long it lasts (s); infinite for a lasting fault.
    pub duration: f64,
}

impl FaultInjection {
    /// Whether the fault is active at `t`.
    pub fn active(&self, t: f64) -> bool {
        t >= self.at && t < self.at + self.duration
    }
}

/// The fault's effect on the commands and the drive, period by period.
#[derive(Debug, Clone)]
pub(crate) struct Injector {
    fault: Option<FaultInjection>,
    /// The last command delivered to the motors.
    delivered: Command,
    /// When a command last reached the base (s).
    received: f64,
    /// Whether a kidnap has happened.
    carried: bool,
}

impl Injector {
    pub fn new(fault: Option<FaultInjection>) -> Self {
        Self {
            fault,
            delivered: Command::ZERO,
            received: 0.0,
            carried: false,
        }
    }

    fn active(&self, t: f64) -> Option<FaultKind> {
        self.fault.filter(|f| f.active(t)).map(|f| f.kind)
    }

    /// The command the base receives at `t` when `sent` was sent.
    pub fn deliver(&mut self, t: f64, sent: Command) -> Command {
        let command = match self.active(t) {
            Some(FaultKind::LostCommands) if t - self.received >= BASE_TIMEOUT - 1e-9 => {
                Command::ZERO
            }
            Some(FaultKind::LostCommands) => self.delivered,
            _ => {
                self.received = t;
                sent
            }
        };
        self.delivered = command;
        command
    }

    /// What the fault does to the drive at `t`: weak wheels and extra latency go through
    /// the motors' own setpoint and latency queue.
    pub fn drive_faults(&self, t: f64) -> DriveFaults {
        match self.active(t) {
            Some(FaultKind::WeakWheel {
                wheel: Wheel::Right,
                strength,
            }) => DriveFaults {
                factors: (strength, 1.0),
                ..DriveFaults::NONE
            },
            Some(FaultKind::WeakWheel {
                wheel: Wheel::Left,
                strength,
            }) => DriveFaults {
                factors: (1.0, strength),
                ..DriveFaults::NONE
            },
            Some(FaultKind::LatencyBurst { periods }) => DriveFaults {
                extra_latency: periods,
                ..DriveFaults::NONE
            },
            _ => DriveFaults::NONE,
        }
    }

    /// How far the robot is carried off at `t`: once, in the first period the fault is
    /// active.
    pub fn carry(&mut self, t: f64) -> Option<f64> {
        match self.fault {
            Some(FaultInjection {
                kind: FaultKind::Kidnap { distance },
                at,
                ..
            }) if t >= at && !self.carried => {
                self.carried = true;
                Some(distance)
            }
            _ => None,
        }
    }

    /// Whether the encoders count at `t`.
    pub fn encoders_count(&self, t: f64) -> bool {
        self.active(t) != Some(FaultKind::EncoderDropout)
    }
}
