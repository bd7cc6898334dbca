//! What stands between a command and the wheels: latency of whole control periods, the
//! wheel speed limit, and a first-order motor lag with an acceleration limit.

use std::collections::VecDeque;

use model::{Command, Robot};

/// Motor and drive-train settings (both backends).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorConfig {
    /// Time constant of the wheel-speed response (s); 0 for an instant response.
    pub time_constant: f64,
    /// Largest wheel angular acceleration (rad/s²); infinite for none.
    pub wheel_acceleration: f64,
    /// Commands reach the motors this many control periods late.
    pub latency_periods: u32,
}

impl MotorConfig {
    /// No lag, no acceleration limit, no latency: the exact kinematic reference.
    pub const IDEAL: Self = Self {
        time_constant: 0.0,
        wheel_acceleration: f64::INFINITY,
        latency_periods: 0,
    };

    /// A TurtleBot3-like drive: the XM430 servos' velocity loop settles in about 0.1 s
    /// (τ = 30 ms), the firmware limits linear acceleration to about 1 m/s² (30 rad/s² at
    /// the 33 mm wheels), and one control period of latency from command to motor.
    pub const WAFFLE: Self = Self {
        time_constant: 0.03,
        wheel_acceleration: 30.0,
        latency_periods: 1,
    };

    /// True when this is [`MotorConfig::IDEAL`].
    pub fn is_ideal(&self) -> bool {
        self.time_constant == 0.0
            && self.wheel_acceleration.is_infinite()
            && self.latency_periods == 0
    }
}

/// Turns commands into wheel-speed setpoints and tracks the wheels' actual speeds.
#[derive(Debug, Clone)]
pub(crate) struct Motors {
    config: MotorConfig,
    robot: Robot,
    queue: VecDeque<(f64, f64)>,
    /// Actual wheel angular speeds (right, left), rad/s.
    pub speeds: (f64, f64),
    setpoint: (f64, f64),
    /// Injected faults of the drive (none when healthy).
    pub faults: DriveFaults,
}

/// What an injected fault does to the drive: each wheel follows a share of its setpoint,
/// and commands queue for extra periods on top of the latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DriveFaults {
    /// Share of its setpoint each wheel follows (right, left).
    pub factors: (f64, f64),
    /// Periods of latency added to the drive's own.
    pub extra_latency: usize,
}

impl DriveFaults {
    /// A healthy drive.
    pub const NONE: Self = Self {
        factors: (1.0, 1.0),
        extra_latency: 0,
    };
}

impl Motors {
    pub fn new(config: MotorConfig, robot: Robot) -> Self {
        let queue = std::iter::repeat_n((0.0, 0.0), config.latency_periods as usize).collect();
        Self {
            config,
            robot,
            queue,
            speeds: (0.0, 0.0),
            setpoint: (0.0, 0.0),
            faults: DriveFaults::NONE,
        }
    }

    /// Takes this period's command; the setpoint becomes the one sent `latency` periods ago
    /// (plus any injected extra latency), each wheel clipped to v_max / r.
    pub fn command(&mut self, command: Command) {
        let limit = self.robot.v_max / self.robot.wheel_radius;
        let (r, l) = self.robot.wheel_speeds(command);
        self.queue
            .push_back((r.clamp(-limit, limit), l.clamp(-limit, limit)));
        // A queue longer than the latency (a burst ending) drains to the newest due
        // command; one shorter (a burst under way) holds the setpoint while it fills.
        let latency = self.config.latency_periods as usize + self.faults.extra_latency;
        let mut due = None;
        while self.queue.len() > latency {
            due = self.queue.pop_front();
        }
        if let Some((r, l)) = due {
            let (fr, fl) = self.faults.factors;
            self.setpoint = (r * fr, l * fl);
        }
    }

    /// Stops the wheels at once (the robot lifted and set down); commands already
    /// queued still arrive.
    pub fn stop(&mut self) {
        self.speeds = (0.0, 0.0);
    }

    /// The setpoint the motors are following now (the tests check latency through it).
    #[cfg(test)]
    pub fn setpoint(&self) -> (f64, f64) {
        self.setpoint
    }

    /// Advances the wheel speeds by `h` seconds towards the setpoint: the exact step of
    /// the first-order lag, then the acceleration limit.
    pub fn advance(&mut self, h: f64) {
        let blend = if self.config.time_constant > 0.0 {
            1.0 - (-h / self.config.time_constant).exp()
        } else {
            1.0
        };
        let max_change = self.config.wheel_acceleration * h;
        let step = |speed: f64, target: f64| {
            speed + ((target - speed) * blend).clamp(-max_change, max_change)
        };
        self.speeds = (
            step(self.speeds.0, self.setpoint.0),
            step(self.speeds.1, self.setpoint.1),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lag_reaches_63_percent_after_one_time_constant() {
        let cfg = MotorConfig {
            time_constant: 0.05,
            wheel_acceleration: f64::INFINITY,
            latency_periods: 0,
        };
        let mut m = Motors::new(cfg, Robot::TURTLEBOT3_WAFFLE);
        m.command(Command::new(0.1, 0.0));
        let target = 0.1 / 0.033;
        for _ in 0..50 {
            m.advance(0.001);
        }
        assert!((m.speeds.0 / target - (1.0 - (-1.0f64).exp())).abs() < 1e-9);
    }

    #[test]
    fn acceleration_limit_and_latency() {
        let cfg = MotorConfig {
            time_constant: 0.0,
            wheel_acceleration: 10.0,
            latency_periods: 2,
        };
        let mut m = Motors::new(cfg, Robot::TURTLEBOT3_WAFFLE);
        m.command(Command::new(0.2, 0.0));
        assert_eq!(m.setpoint(), (0.0, 0.0));
        m.command(Command::new(0.2, 0.0));
        assert_eq!(m.setpoint(), (0.0, 0.0));
        m.command(Command::new(0.2, 0.0));
        let sp = m.setpoint().0;
        assert!((sp - 0.2 / 0.033).abs() < 1e-12);
        m.advance(0.1);
        assert!((m.speeds.0 - 1.0).abs() < 1e-12, "10 rad/s² for 0.1 s");
        // Wheel clipping at v_max / r.
        let mut m = Motors::new(MotorConfig::IDEAL, Robot::TURTLEBOT3_WAFFLE);
        m.command(Command::new(0.26, 1.82));
        assert!((m.setpoint().0 - 0.26 / 0.033).abs() < 1e-12);
    }
}
