//! The differential odometry motion model (Thrun, Burgard and Fox's `sample_motion_model_odometry`,
//! as nav2_amcl's `DifferentialMotionModel` has it): the step odometry measured, split into
//! a turn, a straight run and a turn, each disturbed in proportion to the motion.

use model::{Pose, wrap_angle};

/// How much noise each part of a step earns: nav2_amcl's `alpha1`–`alpha4`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionNoise {
    /// Rotation noise from rotation.
    pub alpha1: f64,
    /// Rotation noise from translation.
    pub alpha2: f64,
    /// Translation noise from translation.
    pub alpha3: f64,
    /// Translation noise from rotation.
    pub alpha4: f64,
}

impl MotionNoise {
    /// nav2_amcl's defaults (and TurtleBot3's parameter files): all 0.2, a spread of
    /// 45 % of the distance driven, for wheels that slip on any floor.
    pub const NAV2: Self = Self {
        alpha1: 0.2,
        alpha2: 0.2,
        alpha3: 0.2,
        alpha4: 0.2,
    };

    /// diffbot's: 0.05, and 0.01 for the distance driven. A spread of 22 % of each turn
    /// and 10 % of the distance is still many times what worn tyres and slip do to the
    /// Waffle's odometry. With nav2's 0.2 the cloud spreads along a corridor (where a
    /// 3.5 m lidar sees one wall) faster than the scans can pull it back, and the
    /// watchdog stops the robot (docs/localization.md).
    pub const DEFAULT: Self = Self {
        alpha1: 0.05,
        alpha2: 0.05,
        alpha3: 0.01,
        alpha4: 0.05,
    };
}

/// One step of odometry, from `from` to `to` (both in the odometry frame), in the
/// rotate–translate–rotate form the model disturbs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    rot1: f64,
    trans: f64,
    rot2: f64,
    /// The turns' sizes as noise sees them: a turn by nearly π while driving backwards is
    /// a small turn.
    rot1_noise: f64,
    rot2_noise: f64,
}

impl Step {
    /// The step between two odometry poses.
    pub fn between(from: Pose, to: Pose) -> Self {
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let trans = dx.hypot(dy);
        // Below a centimetre the direction of travel is noise.
        let rot1 = if trans < 0.01 {
            0.0
        } else {
            wrap_angle(dy.atan2(dx) - from.theta)
        };
        let rot2 = wrap_angle(to.theta - from.theta - rot1);
        let small = |a: f64| {
            wrap_angle(a)
                .abs()
                .min(wrap_angle(a - std::f64::consts::PI).abs())
        };
        Self {
            rot1,
            trans,
            rot2,
            rot1_noise: small(rot1),
            rot2_noise: small(rot2),
        }
    }

    /// The step's translation (m).
    pub fn translation(&self) -> f64 {
        self.trans
    }

    /// The standard deviations of the first turn, the run and the second turn under
    /// `noise`.
    pub fn spread(&self, noise: &MotionNoise) -> [f64; 3] {
        let t2 = self.trans * self.trans;
        let (r1, r2) = (self.rot1_noise.powi(2), self.rot2_noise.powi(2));
        [
            (noise.alpha1 * r1 + noise.alpha2 * t2).sqrt(),
            (noise.alpha3 * t2 + noise.alpha4 * (r1 + r2)).sqrt(),
            (noise.alpha1 * r2 + noise.alpha2 * t2).sqrt(),
        ]
    }

    /// Moves `pose` by the step, its turn, run and turn disturbed by `spread` (from
    /// [`Step::spread`]) times the standard normal draws `z`.
    pub fn sample(&self, pose: Pose, spread: [f64; 3], z: [f64; 3]) -> Pose {
        let rot1 = self.rot1 - spread[0] * z[0];
        let trans = self.trans - spread[1] * z[1];
        let rot2 = self.rot2 - spread[2] * z[2];
        let heading = pose.theta + rot1;
        Pose::new(
            pose.x + trans * heading.cos(),
            pose.y + trans * heading.sin(),
            wrap_angle(heading + rot2),
        )
    }

    /// Moves `pose` by the step exactly (no noise).
    pub fn apply(&self, pose: Pose) -> Pose {
        self.sample(pose, [0.0; 3], [0.0; 3])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Normal;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn without_noise_a_step_carries_any_pose_as_odometry_moved() {
        let (from, to) = (Pose::new(1.0, 2.0, 0.3), Pose::new(1.4, 2.3, 1.1));
        let step = Step::between(from, to);
        let there = step.apply(from);
        assert!(there.distance(&to) < 1e-12 && wrap_angle(there.theta - to.theta).abs() < 1e-12);
        // The same step from elsewhere is the same motion in that pose's frame.
        let other = Pose::new(-3.0, 0.5, -2.0);
        let moved = step.apply(other);
        let expect = other.compose(from.inverse().compose(to));
        assert!(moved.distance(&expect) < 1e-12);
        assert!(wrap_angle(moved.theta - expect.theta).abs() < 1e-12);
    }

    #[test]
    fn the_spread_grows_with_the_motion_as_the_alphas_say() {
        let step = Step::between(Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 0.0, 0.0));
        let mut normal = Normal::new(ChaCha8Rng::seed_from_u64(1));
        let n = 20_000;
        let spread = step.spread(&MotionNoise::NAV2);
        let xs: Vec<f64> = (0..n)
            .map(|_| {
                step.sample(Pose::new(0.0, 0.0, 0.0), spread, normal.three())
                    .x
            })
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        // Translation noise: sqrt(alpha3 · 1²) ≈ 0.447 m; the heading's noise shortens x
        // a little on average.
        assert!((sd - 0.2f64.sqrt()).abs() < 0.03, "{sd}");
        assert!((mean - 1.0).abs() < 0.1, "{mean}");
        // Standing still, nothing moves.
        let still = Step::between(Pose::new(1.0, 1.0, 1.0), Pose::new(1.0, 1.0, 1.0));
        let spread = still.spread(&MotionNoise::NAV2);
        let p = still.sample(Pose::new(5.0, 5.0, 0.0), spread, normal.three());
        assert_eq!(p, Pose::new(5.0, 5.0, 0.0));
    }

    #[test]
    fn driving_backwards_is_not_a_half_turn_of_noise() {
        let step = Step::between(Pose::new(0.0, 0.0, 0.0), Pose::new(-0.5, 0.0, 0.0));
        assert!((step.rot1.abs() - std::f64::consts::PI).abs() < 1e-12);
        assert!(step.rot1_noise < 1e-12 && step.rot2_noise < 1e-12);
    }
}
