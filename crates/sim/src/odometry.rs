//! Wheel odometry as the robot measures it: encoder ticks of each wheel, read once per
//! control period, turned into a pose by integrating the unicycle.

use model::{Command, Pose, Robot, integrate};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Encoder and noise settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryConfig {
    /// Encoder resolution (ticks per wheel revolution); 0 reads the exact angle.
    pub ticks_per_rev: u32,
    /// Standard deviation of each encoder reading's error, in ticks (electrical noise
    /// and backlash), independent per reading.
    pub encoder_noise: f64,
    /// Standard deviation of the relative ground slip of each wheel per control period
    /// (kinematic backend): the wheel turns, the ground moves `1 + ε` times as far.
    /// The dynamic backend's slip comes from its tyre model instead.
    pub slip: f64,
}

impl OdometryConfig {
    /// The exact pose, as issue 2's loop had it.
    pub const PERFECT: Self = Self {
        ticks_per_rev: 0,
        encoder_noise: 0.0,
        slip: 0.0,
    };

    /// The Waffle's XM430 encoders (4096 ticks per revolution) on a floor that does not
    /// slip: the kinematic backend's default, where only quantization separates odometry
    /// from the truth.
    pub const WAFFLE: Self = Self {
        ticks_per_rev: 4096,
        encoder_noise: 0.0,
        slip: 0.0,
    };

    /// The same encoders with half a tick of reading noise: the dynamic backend's default,
    /// whose tyres add the slip.
    pub const WAFFLE_NOISY: Self = Self {
        ticks_per_rev: 4096,
        encoder_noise: 0.5,
        slip: 0.0,
    };

    /// True when odometry is the exact pose.
    pub fn is_perfect(&self) -> bool {
        *self == Self::PERFECT
    }
}

/// A standard normal sample (Box–Muller), so no distribution crate is needed.
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Dead reckoning from wheel encoders.
#[derive(Debug, Clone)]
pub(crate) struct Odometry {
    config: OdometryConfig,
    robot: Robot,
    pose: Pose,
    last: (f64, f64),
}

impl Odometry {
    pub fn new(
        config: OdometryConfig,
        robot: Robot,
        start: Pose,
        wheel_angles: (f64, f64),
    ) -> Self {
        let mut o = Self {
            config,
            robot,
            pose: start,
            last: (0.0, 0.0),
        };
        o.last = (o.quantize(wheel_angles.0), o.quantize(wheel_angles.1));
        o
    }

    fn quantize(&self, angle: f64) -> f64 {
        if self.config.ticks_per_rev == 0 {
            return angle;
        }
        let tick = std::f64::consts::TAU / f64::from(self.config.ticks_per_rev);
        (angle / tick).floor() * tick
    }

    /// Reads the encoders (true wheel angles, rad) after `dt` seconds and returns the new
    /// odometry pose.
    pub fn update(&mut self, wheel_angles: (f64, f64), dt: f64, rng: &mut ChaCha8Rng) -> Pose {
        let tick = if self.config.ticks_per_rev == 0 {
            0.0
        } else {
            std::f64::consts::TAU / f64::from(self.config.ticks_per_rev)
        };
        let mut read = |a: f64| {
            let noise = if self.config.encoder_noise > 0.0 {
                self.config.encoder_noise * tick * normal(rng)
            } else {
                0.0
            };
            self.quantize(a) + noise
        };
        let now = (read(wheel_angles.0), read(wheel_angles.1));
        let (dr, dl) = (now.0 - self.last.0, now.1 - self.last.1);
        self.last = now;
        let c = self.robot.command_from_wheels(dr / dt, dl / dt);
        self.pose = integrate(self.pose, Command::new(c.v, c.omega), dt);
        self.pose
    }
}
