//! The node's own localizer: AMCL on the map it plans on and the scans it drives by, kept
//! by the brain across goals (a goal's pilot gets map poses, never a localizer of its
//! own), and what of it goes on the wire after each update.

use geometry::World;
use lidar::{LidarConfig, Scan};
use localization::{Confidence, Initial, LocalizationConfig, Localizer};
use model::Pose;
use nalgebra::Matrix3;

use crate::NodeConfig;

/// Most particles a `/particle_cloud` carries: every k-th of the filter's.
pub const MAX_CLOUD: usize = sim::SNAPSHOT_PARTICLES;

/// The covariance an `/initialpose` gets when its own cannot be used: 0.25 m in x and y,
/// 0.25 rad in θ, loose enough for a pose clicked by hand.
const FALLBACK_STD: [f64; 3] = [0.25, 0.25, 0.25];

/// Largest variance an `/initialpose` may ask for (m², rad²): beyond it the particles
/// would be spread far past any map, which is a global start in disguise.
const MAX_VARIANCE: f64 = 1e4;

/// Largest coordinate an `/initialpose` may have (m).
const MAX_COORDINATE: f64 = 1e6;

/// What came of an `/initialpose`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialPose {
    /// Taken, with its covariance.
    Taken,
    /// Taken, but its covariance was not one (not finite, not symmetric positive
    /// semi-definite, or absurdly wide): a small diagonal one was used instead.
    CovarianceReplaced,
    /// Refused: the pose is not a finite place.
    Refused,
}

/// `covariance` if an initial pose can be spread by it, else the fallback; and whether
/// it was replaced.
pub fn initial_covariance(covariance: Matrix3<f64>) -> (Matrix3<f64>, bool) {
    let fallback = Matrix3::from_diagonal(&FALLBACK_STD.map(|s| s * s).into());
    let finite = covariance.iter().all(|v| v.is_finite());
    let symmetric = finite
        && (covariance - covariance.transpose()).abs().max()
            <= 1e-9 * covariance.abs().max().max(1.0);
    let bounded = finite && covariance.diagonal().iter().all(|&v| v <= MAX_VARIANCE);
    let psd = symmetric && bounded && covariance.symmetric_eigen().eigenvalues.min() >= -1e-12;
    if psd {
        (covariance, false)
    } else {
        (fallback, true)
    }
}

/// The localizer's state in the brain.
#[derive(Debug)]
pub(crate) struct Localization {
    config: LocalizationConfig,
    lidar: LidarConfig,
    seed: u64,
    /// Where the filter starts when the map comes.
    start: Initial,
    localizer: Option<Localizer>,
    /// Why the localizer could not be made on the map.
    failed: Option<String>,
    /// The latest update, for `/amcl_pose` and `/particle_cloud`.
    update: Option<sim::Snapshot>,
    /// The filter has weighed a scan since it was made or reset: until then map → odom
    /// may be the identity still (a map that came before the odometry).
    anchored: bool,
}

impl Localization {
    /// The node's, when its settings localize.
    pub(crate) fn new(config: &NodeConfig) -> Option<Self> {
        let lidar = config
            .pilot
            .monitor
            .unwrap_or(onboard::MonitorConfig::LDS_01)
            .lidar;
        Some(Self {
            config: config.localization?,
            lidar,
            seed: config.seed,
            start: config.initial_pose.unwrap_or(Initial::Global),
            localizer: None,
            failed: None,
            update: None,
            anchored: false,
        })
    }

    pub(crate) fn localizer(&self) -> Option<&Localizer> {
        self.localizer.as_ref()
    }

    /// Builds the filter on `world`. A filter already running carries its belief over
    /// to the new map rather than start again from the scenario's start.
    pub(crate) fn set_map(&mut self, world: &World, odom: Option<Pose>) {
        if let Some(e) = self.localizer.as_ref().and_then(Localizer::estimate) {
            self.start = Initial::Covariance {
                pose: e.pose,
                covariance: e.covariance,
            };
        }
        match Localizer::new(world, &self.config, &self.lidar, self.start, self.seed) {
            Ok(mut l) => {
                if let Some(odom) = odom {
                    // Cannot fail: the same start was just taken.
                    let _ = l.reset(self.start, Some(odom));
                }
                self.localizer = Some(l);
                self.failed = None;
                self.anchored = false;
            }
            Err(e) => {
                self.localizer = None;
                self.failed = Some(format!("cannot localize on this map: {e}"));
            }
        }
    }

    /// Takes in a scan (base_footprint frame) seen at odometry pose `odom`; the new
    /// map → odom when the filter updated.
    pub(crate) fn observe(&mut self, now: f64, odom: Pose, scan: &Scan) -> Option<Pose> {
        let l = self.localizer.as_mut()?;
        if !l.observe(odom, scan) {
            return None;
        }
        self.update = sim::Snapshot::of(l, now);
        self.anchored = true;
        Some(l.map_to_odom())
    }

    /// Starts the filter again round `pose`; the new map → odom when the odometry is
    /// known and the filter runs.
    pub(crate) fn reset(
        &mut self,
        pose: Pose,
        covariance: Matrix3<f64>,
        odom: Option<Pose>,
    ) -> (InitialPose, Option<Pose>) {
        let finite =
            pose.is_finite() && pose.x.abs() <= MAX_COORDINATE && pose.y.abs() <= MAX_COORDINATE;
        if !finite {
            return (InitialPose::Refused, None);
        }
        let (covariance, replaced) = initial_covariance(covariance);
        let initial = Initial::Covariance { pose, covariance };
        self.start = initial;
        let taken = if replaced {
            InitialPose::CovarianceReplaced
        } else {
            InitialPose::Taken
        };
        let Some(l) = self.localizer.as_mut() else {
            return (taken, None);
        };
        if l.reset(initial, odom).is_err() {
            return (InitialPose::Refused, None);
        }
        self.anchored = false;
        (taken, odom.map(|_| l.map_to_odom()))
    }

    /// Why a new goal must wait (or cannot be driven), if it must: the filter is not
    /// sure where the robot is, or has not weighed a scan since it started.
    pub(crate) fn not_ready(&self) -> Option<NotReady> {
        if let Some(why) = &self.failed {
            return Some(NotReady::Failed(why.clone()));
        }
        let confidence = self
            .localizer
            .as_ref()
            .and_then(Localizer::estimate)
            .map(|e| e.confidence);
        (!self.anchored || confidence != Some(Confidence::Localized))
            .then_some(NotReady::Localizing)
    }

    pub(crate) fn take_update(&mut self) -> Option<sim::Snapshot> {
        self.update.take()
    }
}

/// Why a goal cannot start yet.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum NotReady {
    /// The filter searches or holds several places: wait.
    Localizing,
    /// There is no filter: give up.
    Failed(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_covariance_that_is_not_one_is_replaced() {
        let good = Matrix3::from_diagonal(&[0.25, 0.25, 0.0685].into());
        assert_eq!(initial_covariance(good), (good, false));
        assert!(!initial_covariance(Matrix3::zeros()).1);
        let mut nan = good;
        nan[(0, 1)] = f64::NAN;
        let negative = Matrix3::from_diagonal(&[-1.0, 0.25, 0.1].into());
        let mut asymmetric = good;
        asymmetric[(0, 2)] = 0.1;
        let wide = Matrix3::from_diagonal(&[1e300, 1e300, 1.0].into());
        for bad in [
            nan,
            negative,
            asymmetric,
            wide,
            Matrix3::repeat(f64::INFINITY),
        ] {
            let (c, replaced) = initial_covariance(bad);
            assert!(replaced, "{bad}");
            assert!(c.iter().all(|v| v.is_finite()));
        }
    }
}
