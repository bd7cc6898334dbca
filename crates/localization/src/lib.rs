//! Where the robot is on its map, from its lidar and its odometry: AMCL, the adaptive
//! Monte Carlo localization that ROS robots run (nav2_amcl), with its defaults.
//!
//! - [`LikelihoodField`]: the lidar model, from the exact distance to what the map holds;
//! - [`Step`] and [`MotionNoise`]: the differential odometry motion model;
//! - [`ParticleFilter`]: KLD-adaptive sampling (500–2000 particles), low-variance
//!   resampling in O(n), augmented-MCL recovery that injects particles where the scan
//!   fits when the likelihood falls (the kidnapped robot), clusters and the estimate with
//!   its covariance ([`Estimate`]);
//! - [`best_matches`]: a correlative scan matcher, branch and bound over the field's
//!   block maxima: the poses among given free cells where a scan fits best, which a
//!   lost robot's search starts from and which checks a sure estimate;
//! - [`Localizer`]: what the robot's loop runs: scans and odometry in, the map → odom
//!   correction out, updated when the robot has moved `update_min_d` or turned
//!   `update_min_a`, from an initial pose with its covariance or from none at all
//!   (global localization).
//!
//! Every random draw comes from a seeded ChaCha8 generator: the same inputs and seed give
//! the same particles.
//!
//! ```
//! use geometry::{Obstacle, World};
//! use lidar::{Lidar, LidarConfig};
//! use localization::{Initial, LocalizationConfig, Localizer};
//! use model::Pose;
//! // A room with a pillar, a robot whose odometry says it starts at the origin of its
//! // own frame while it really stands at (2, 1.5).
//! let world = World::new(6.0, 4.0, vec![Obstacle::cylinder([4.0, 2.5], 0.3).unwrap()]).unwrap();
//! let truth = Pose::new(2.0, 1.5, 0.2);
//! let config = LocalizationConfig::DEFAULT;
//! let mut localizer = Localizer::new(&world, &config, &LidarConfig::LDS_01,
//!     Initial::Pose { pose: Pose::new(2.1, 1.4, 0.25), std: [0.2, 0.2, 0.1] }, 7).unwrap();
//! let mut lidar = Lidar::new(LidarConfig::LDS_01, 1).unwrap();
//! let odom = Pose::new(0.0, 0.0, 0.0);
//! for k in 0..5 {
//!     let scan = lidar.scan(&world, truth, k as f64 * 0.2);
//!     localizer.force_update();
//!     localizer.observe(odom, &scan);
//! }
//! let estimate = localizer.pose(odom);
//! assert!(estimate.distance(&truth) < 0.1, "{estimate:?}");
//! ```
#![warn(missing_docs)]

mod cluster;
mod field;
mod filter;
mod localizer;
mod matcher;
mod misses;
mod motion;
mod sampling;
#[cfg(test)]
mod test_rooms;

pub use cluster::{
    Confidence, Estimate, HYPOTHESIS_SHARE, Hypothesis, LOCALIZED_HEADING_STD,
    LOCALIZED_POSITION_STD, LOCALIZED_SHARE,
};
pub use field::{LikelihoodField, MAX_CORNERS, SHAPE_RESOLUTION};
pub use filter::{
    BeamSkip, LOST_RADIUS, LOST_UNEXPLAINED, Particle, ParticleFilter, RECOVERY_THRESHOLD,
};
pub use localizer::{
    CHECK_HINT, CHECK_MARGIN, CHECK_RUNS, GLOBAL_TEMPER, Initial, LOST_KEEP, Localizer,
    SEARCH_CONFIRM, SEARCH_FLOOR, SEARCH_GATE, SEARCH_WIDEN, Uniqueness, VIEW_APART, VIEWS_JOINED,
    scan_points,
};
pub use matcher::{HEADING_CELLS, MAX_NODES, MAX_WINDOW, Match, MatchSearch, best_matches};
pub use misses::{MISS_REACH, MISS_SAMPLES};
pub use motion::{MotionNoise, Step};
pub use sampling::Sampling;

use model::{SettingError, at_least_zero, positive};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A localization setting or input that cannot work.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LocalizationError {
    /// A number outside what works, named as the scenario's `[localization]` spells it.
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// Two settings that disagree.
    #[error("[localization] {0}")]
    Conflict(String),
    /// The world is too large for the likelihood field.
    #[error(
        "the likelihood field would have {corners:.3e} corners, more than the {max} diffbot builds"
    )]
    TooLarge {
        /// Corners it would have.
        corners: f64,
        /// The most allowed.
        max: usize,
    },
    /// No cell of the map is free: nowhere to put a particle.
    #[error("the map has no free cell to localize in")]
    NoFreeSpace,
}

/// How the beams' scores make a particle's likelihood.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldModel {
    /// nav2_amcl's `likelihood_field`: `1 + Σ pz³`. Robust, and so flat that a particle
    /// 5 cm off weighs only some 6 % less than one on the truth.
    Nav2,
    /// The product of the beams' `pz` (Thrun, Burgard and Fox's
    /// `likelihood_field_range_finder_model`), summed as logarithms: a few centimetres
    /// tell particles apart.
    Product,
}

impl FieldModel {
    /// The scenario's spelling.
    pub fn name(self) -> &'static str {
        match self {
            FieldModel::Nav2 => "nav2",
            FieldModel::Product => "product",
        }
    }
}

/// The likelihood-field lidar model's settings (nav2_amcl's names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// How the beams' scores combine.
    pub kind: FieldModel,
    /// Weight of the Gaussian around the map's nearest obstacle.
    pub z_hit: f64,
    /// Weight of the uniform term for readings the map does not explain.
    pub z_rand: f64,
    /// Standard deviation of the Gaussian (m).
    pub sigma_hit: f64,
    /// Distance from an obstacle beyond which it no longer counts (m):
    /// `laser_likelihood_max_dist`.
    pub max_dist: f64,
    /// The lidar's longest range (m): the uniform term's density is `1/range_max`.
    pub range_max: f64,
}

impl SensorModel {
    /// nav2_amcl's defaults for the LDS-01's 3.5 m.
    pub const NAV2: Self = Self {
        kind: FieldModel::Nav2,
        z_hit: 0.5,
        z_rand: 0.5,
        sigma_hit: 0.2,
        max_dist: 2.0,
        range_max: 3.5,
    };

    /// Checks every setting.
    ///
    /// # Errors
    /// [`LocalizationError::Setting`] naming the field.
    pub fn validate(&self) -> Result<(), LocalizationError> {
        at_least_zero("z_hit", self.z_hit)?;
        at_least_zero("z_rand", self.z_rand)?;
        positive("sigma_hit", self.sigma_hit)?;
        positive("laser_likelihood_max_dist", self.max_dist)?;
        positive("range_max", self.range_max)?;
        if self.z_hit + self.z_rand <= 0.0 {
            return Err(LocalizationError::Conflict(
                "z_hit and z_rand are both 0: no reading would tell particles apart".into(),
            ));
        }
        Ok(())
    }

    /// A beam's score for an end point `d` (m) from the map's nearest obstacle: `pz³`
    /// ([`FieldModel::Nav2`]) or `ln pz` ([`FieldModel::Product`]), with
    /// `pz = z_hit·exp(−d²/2σ²) + z_rand/range_max`.
    pub fn score(&self, d: f64) -> f32 {
        let d = d.clamp(0.0, self.max_dist);
        let pz = self.z_hit * (-d * d / (2.0 * self.sigma_hit * self.sigma_hit)).exp()
            + self.z_rand / self.range_max;
        match self.kind {
            FieldModel::Nav2 => (pz * pz * pz) as f32,
            FieldModel::Product => pz.ln() as f32,
        }
    }
}

/// Everything the localizer runs with (nav2_amcl's parameters, its names and defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalizationConfig {
    /// The lidar model.
    pub sensor: SensorModel,
    /// The motion model's noise.
    pub motion: MotionNoise,
    /// Particle counts and KLD sampling.
    pub sampling: Sampling,
    /// Beams of each scan the filter weighs, evenly spread.
    pub max_beams: usize,
    /// Translation that triggers an update (m).
    pub update_min_d: f64,
    /// Rotation that triggers an update (rad).
    pub update_min_a: f64,
    /// Updates between resamplings.
    pub resample_interval: usize,
    /// Particles scattered over the free cells for global localization: the first
    /// updates weigh this many, until one hypothesis holds.
    pub global_particles: usize,
    /// Beam skipping (`do_beamskip`), if on.
    pub beam_skip: Option<BeamSkip>,
}

impl LocalizationConfig {
    /// nav2_amcl's defaults, exactly (recovery off); 50 000 particles for a global
    /// start, which nav2 scatters as `max_particles`.
    pub const NAV2: Self = Self {
        sensor: SensorModel::NAV2,
        motion: MotionNoise::NAV2,
        sampling: Sampling::NAV2,
        max_beams: 60,
        update_min_d: 0.25,
        update_min_a: 0.2,
        resample_interval: 1,
        global_particles: 50_000,
        beam_skip: None,
    };

    /// diffbot's defaults: nav2_amcl's, with the beams' likelihoods multiplied
    /// ([`FieldModel::Product`]) rather than their cubes summed, less motion noise
    /// ([`MotionNoise::DEFAULT`]), recovery on ([`Sampling::DEFAULT`]) and beam skipping on
    /// ([`BeamSkip::NAV2`]): the product is harsh on beams that hit what the map lacks.
    pub const DEFAULT: Self = Self {
        sensor: SensorModel {
            kind: FieldModel::Product,
            ..SensorModel::NAV2
        },
        motion: MotionNoise::DEFAULT,
        sampling: Sampling::DEFAULT,
        beam_skip: Some(BeamSkip::DEFAULT),
        ..Self::NAV2
    };

    /// Most particles any setting may ask for.
    pub const MAX_PARTICLES: usize = 1_000_000;

    /// Checks every setting.
    ///
    /// # Errors
    /// [`LocalizationError`] naming the field.
    pub fn validate(&self) -> Result<(), LocalizationError> {
        self.sensor.validate()?;
        let m = &self.motion;
        for (name, a) in [
            ("alpha1", m.alpha1),
            ("alpha2", m.alpha2),
            ("alpha3", m.alpha3),
            ("alpha4", m.alpha4),
        ] {
            at_least_zero(name, a)?;
        }
        self.sampling.validate()?;
        at_least_zero("update_min_d", self.update_min_d)?;
        at_least_zero("update_min_a", self.update_min_a)?;
        let count = |name: &'static str, n: usize, lo: usize, hi: usize| {
            if (lo..=hi).contains(&n) {
                Ok(())
            } else {
                Err(LocalizationError::Conflict(format!(
                    "{name} = {n}: it must be from {lo} to {hi}"
                )))
            }
        };
        count("max_beams", self.max_beams, 1, 1 << 16)?;
        count("resample_interval", self.resample_interval, 1, 1 << 20)?;
        count(
            "global_particles",
            self.global_particles,
            1,
            Self::MAX_PARTICLES,
        )
    }
}

/// Standard normal draws from a seeded generator, two at a time (Marsaglia's polar
/// method), and its uniform draws.
#[derive(Debug, Clone)]
pub(crate) struct Normal {
    pub(crate) rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Normal {
    pub(crate) fn new(rng: ChaCha8Rng) -> Self {
        Self { rng, spare: None }
    }

    /// One standard normal draw.
    pub(crate) fn draw(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        loop {
            let u = 2.0 * self.rng.random::<f64>() - 1.0;
            let v = 2.0 * self.rng.random::<f64>() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let k = (-2.0 * s.ln() / s).sqrt();
                self.spare = Some(v * k);
                return u * k;
            }
        }
    }

    /// Three draws.
    pub(crate) fn three(&mut self) -> [f64; 3] {
        [self.draw(), self.draw(), self.draw()]
    }
}
