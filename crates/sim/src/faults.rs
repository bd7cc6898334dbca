//! Faults the simulator can inject, to prove that the watchdog stops the robot safely:
//! an encoder that stops counting, a wheel that sticks or weakens, a burst of latency,
//! commands that never arrive.

use std::collections::VecDeque;

use model::Command;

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

/// The fault's effect on the commands and wheels, period by period.
#[derive(Debug, Clone)]
pub(crate) struct Injector {
    fault: Option<FaultInjection>,
    /// Commands sent, newest last, for a latency burst.
    sent: VecDeque<Command>,
    /// The last command delivered to the motors.
    delivered: Command,
    /// When a command last reached the base (s).
    received: f64,
}

impl Injector {
    pub fn new(fault: Option<FaultInjection>) -> Self {
        Self {
            fault,
            sent: VecDeque::new(),
            delivered: Command::ZERO,
            received: 0.0,
        }
    }

    fn active(&self, t: f64) -> Option<FaultKind> {
        self.fault.filter(|f| f.active(t)).map(|f| f.kind)
    }

    /// The command the motors receive at `t` when `sent` was sent.
    pub fn deliver(&mut self, t: f64, sent: Command) -> Command {
        let command = match self.active(t) {
            Some(FaultKind::LostCommands) if t - self.received >= BASE_TIMEOUT - 1e-9 => {
                Command::ZERO
            }
            Some(FaultKind::LostCommands) => self.delivered,
            Some(FaultKind::LatencyBurst { periods }) => {
                self.sent.push_back(sent);
                while self.sent.len() > periods + 1 {
                    self.sent.pop_front();
                }
                self.sent.front().copied().unwrap_or(sent)
            }
            _ => {
                self.sent.clear();
                self.received = t;
                sent
            }
        };
        self.delivered = command;
        command
    }

    /// Share of the setpoint each wheel follows at `t` (right, left).
    pub fn wheel_factors(&self, t: f64) -> (f64, f64) {
        match self.active(t) {
            Some(FaultKind::WeakWheel {
                wheel: Wheel::Right,
                strength,
            }) => (strength, 1.0),
            Some(FaultKind::WeakWheel {
                wheel: Wheel::Left,
                strength,
            }) => (1.0, strength),
            _ => (1.0, 1.0),
        }
    }

    /// Whether the encoders count at `t`.
    pub fn encoders_count(&self, t: f64) -> bool {
        self.active(t) != Some(FaultKind::EncoderDropout)
    }
}
