//! What the robot's loop runs: the filter fed with odometry and scans, updated when the
//! robot has moved far enough, and its answer kept as the map → odom correction that
//! turns any odometry pose into a map pose.

use std::sync::Arc;

use lidar::{LidarConfig, Scan};
use model::Pose;
use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::cluster::{Confidence, Estimate, estimate};
use crate::filter::{LOST_RADIUS, LOST_UNEXPLAINED};
use crate::matcher::MAX_WINDOW;
use crate::misses::{MISS_REACH, MISS_SAMPLES};

mod rival;
use crate::{
    LikelihoodField, LocalizationConfig, LocalizationError, Particle, ParticleFilter, Step,
};
pub use rival::{Uniqueness, VIEW_APART, VIEWS_JOINED};

/// How much a global search flattens the likelihood ([`ParticleFilter::correct`]).
pub const GLOBAL_TEMPER: f64 = 10.0;

/// The share of update_min_d and update_min_a that triggers an update while searching
/// near where the robot was lost. Not none: a robot standing still would weigh one view
/// of the world again and again.
pub const SEARCH_GATE: f64 = 0.1;

/// While searching, the particles never fall under the global count over this.
pub const SEARCH_FLOOR: usize = 10;

/// Resamplings (updates, at resample_interval 1) after which a search that has not ended
/// widens to the whole map, and again each as many after while it lasts: near where the
/// robot was lost, ten seconds of a lidar's five scans a second.
pub const SEARCH_WIDEN: usize = 50;

/// Consecutive updates the clusters' rule must call `localized` before a search ends and
/// the estimate says so: a second of five scans a second near where the robot was lost,
/// a metre or more over the whole map. (Consecutive, not of one place: a jump from one
/// tight cluster to another between them still counts.)
pub const SEARCH_CONFIRM: usize = 5;

/// How much better (summed log-likelihood) a pose away from a sure estimate must fit a
/// scan for the scan to doubt the estimate: odds of e⁵.
pub const CHECK_MARGIN: f32 = 5.0;

/// The share of a scan's unexplained beams (beam skipping's count) from which the scan
/// matcher checks a sure estimate.
pub const CHECK_HINT: f64 = 0.1;

/// Resamplings running (updates, at resample_interval 1) on which the scan must doubt a
/// sure estimate for it to be lost.
pub const CHECK_RUNS: usize = 3;

/// The share of the weight a lost cloud keeps among a search's new particles.
pub const LOST_KEEP: f64 = 0.5;

/// What a search asks of the scan matcher: eight places at most, none so much worse than
/// the best that a tempered update would give it under e⁻³ of its weight, each half a
/// metre or half a radian from the others (a KLD bin's side).
const MATCHES: crate::MatchSearch = crate::MatchSearch {
    max_matches: 8,
    margin: 3.0 * GLOBAL_TEMPER as f32,
    separation: [0.5, 0.5],
};

/// The heading's spread of the particles round a match (rad): a few of its steps.
const MATCH_HEADING_STD: f64 = 0.03;

/// Whether, and where, the filter searches for the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Search {
    /// It tracks one hypothesis.
    Off,
    /// Lost: near where it last was, every scan.
    Near,
    /// From nowhere, or widened: over the whole map, each update_min_d. Consecutive scans
    /// a few centimetres apart are not independent evidence, and over a whole map of
    /// look-alike places (the depot's racks) counting them as such settles on a wrong
    /// one (measured: 44 of 100 global starts confidently wrong at some point, against 6).
    Everywhere,
}

/// Where the filter starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Initial {
    /// Around a pose, with independent standard deviations of x, y (m) and θ (rad).
    Pose {
        /// The pose (map frame).
        pose: Pose,
        /// Standard deviations of x, y and θ.
        std: [f64; 3],
    },
    /// Around a pose with a full covariance of (x, y, θ), as `/initialpose` gives it.
    Covariance {
        /// The pose (map frame).
        pose: Pose,
        /// Its covariance.
        covariance: Matrix3<f64>,
    },
    /// Nowhere in particular: particles over every free cell (global localization).
    Global,
}

/// The localizer: AMCL between the robot's odometry and lidar and its map.
#[derive(Debug, Clone)]
pub struct Localizer {
    field: Arc<LikelihoodField>,
    config: LocalizationConfig,
    lidar: LidarConfig,
    filter: ParticleFilter,
    /// Odometry at the last update; none before the first.
    last: Option<Pose>,
    /// map → odom.
    correction: Pose,
    estimate: Option<Estimate>,
    /// Whether, and where, it searches (with up to `global_particles`).
    search: Search,
    force: bool,
    /// Whether the next resampling adds particles where the scan fits best over the
    /// whole map: a search from nowhere starting.
    match_everywhere: bool,
    updates: usize,
    since_resample: usize,
    /// Resamplings since a search began.
    searched: usize,
    /// Updates running for which a search's estimate has been `localized`.
    held: usize,
    /// Resamplings running on which the scan matcher found a better place than a sure
    /// estimate.
    doubts: usize,
    beams: Vec<[f64; 2]>,
    /// Points along the beams that returned nothing: weighed by the filter and the scan
    /// matcher alike.
    misses: Vec<[[f64; 2]; MISS_SAMPLES]>,
    /// Earlier updates' points from places apart, for [`Localizer::uniqueness`].
    views: rival::Views,
}

impl Localizer {
    /// A localizer on `world` (what the map shows) for scans from `lidar`, starting from
    /// `initial`, drawing from `seed`.
    ///
    /// # Errors
    /// [`LocalizationError`] for a setting that cannot work or a map too large or with no
    /// free cell.
    pub fn new(
        world: &geometry::World,
        config: &LocalizationConfig,
        lidar: &LidarConfig,
        initial: Initial,
        seed: u64,
    ) -> Result<Self, LocalizationError> {
        let sensor = crate::SensorModel {
            range_max: lidar.range_max,
            ..config.sensor
        };
        let field = Arc::new(LikelihoodField::new(world, &sensor)?);
        Self::on_field(field, config, lidar, initial, seed)
    }

    /// [`Localizer::new`] on a field already built (one field serves many runs).
    ///
    /// # Errors
    /// [`LocalizationError`] for a setting that cannot work or an initial covariance that
    /// is not one.
    pub fn on_field(
        field: Arc<LikelihoodField>,
        config: &LocalizationConfig,
        lidar: &LidarConfig,
        initial: Initial,
        seed: u64,
    ) -> Result<Self, LocalizationError> {
        config.validate()?;
        // Its own stream: the localizer's draws never shift the simulator's.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(0x10c_a112e);
        let mut localizer = Self {
            field,
            config: *config,
            lidar: *lidar,
            filter: ParticleFilter::new(config.sampling, rng),
            last: None,
            correction: Pose::new(0.0, 0.0, 0.0),
            estimate: None,
            search: Search::Off,
            force: false,
            match_everywhere: false,
            updates: 0,
            since_resample: 0,
            searched: 0,
            held: 0,
            doubts: 0,
            beams: Vec::with_capacity(config.max_beams),
            misses: Vec::new(),
            views: rival::Views::default(),
        };
        localizer.reset(initial, None)?;
        Ok(localizer)
    }

    /// Starts again from `initial` (an `/initialpose`, or global localization); with the
    /// odometry pose `odom` at that moment, the correction follows at once.
    ///
    /// # Errors
    /// [`LocalizationError::Conflict`] for a covariance that is not symmetric positive
    /// semi-definite, or a pose or deviation that is not finite.
    pub fn reset(&mut self, initial: Initial, odom: Option<Pose>) -> Result<(), LocalizationError> {
        self.views.clear();
        let (pose, covariance) = match initial {
            Initial::Global => {
                self.filter
                    .reset_global(&self.field, self.config.global_particles);
                self.begin(Search::Everywhere);
                self.match_everywhere = true;
                self.last = None;
                self.estimate = None;
                return Ok(());
            }
            Initial::Pose { pose, std } => {
                (pose, Matrix3::from_diagonal(&std.map(|s| s * s).into()))
            }
            Initial::Covariance { pose, covariance } => (pose, covariance),
        };
        let factor = cholesky(&covariance).filter(|_| pose.is_finite()).ok_or_else(|| {
            LocalizationError::Conflict(
                "the initial pose must be finite and its covariance symmetric positive semi-definite"
                    .into(),
            )
        })?;
        self.filter.reset_gaussian(pose, &factor);
        self.search = Search::Off;
        (self.doubts, self.match_everywhere) = (0, false);
        self.last = None;
        self.estimate = estimate(self.filter.particles());
        if let Some(odom) = odom {
            self.correction = pose.compose(odom.inverse());
        }
        Ok(())
    }

    /// Starts again round `place`, give or take `std` (m, m, rad), the robot at odometry
    /// pose `odom`: the scans themselves put it there (a rival that fits them far better
    /// than a sure estimate), so unlike [`Localizer::reset`] the views that odometry
    /// still joins to this one are kept for [`Localizer::uniqueness`].
    ///
    /// # Errors
    /// [`LocalizationError::Conflict`] for a place or deviation that is not finite.
    pub fn start_again_at(
        &mut self,
        place: Pose,
        std: [f64; 3],
        odom: Pose,
    ) -> Result<(), LocalizationError> {
        let views = std::mem::take(&mut self.views);
        let result = self.reset(Initial::Pose { pose: place, std }, Some(odom));
        self.views = views;
        result
    }

    /// Makes the next scan update the filter whether or not the robot has moved.
    pub fn force_update(&mut self) {
        self.force = true;
    }

    /// Takes in a scan taken with the robot at odometry pose `odom`; updates the filter if
    /// the robot has moved `update_min_d` or turned `update_min_a` since the last update
    /// (or it is the first, or forced). Says whether it did.
    pub fn observe(&mut self, odom: Pose, scan: &Scan) -> bool {
        if !(odom.is_finite() && (self.force || self.moved(odom))) {
            return false;
        }
        if let Some(last) = self.last {
            self.filter
                .predict(&Step::between(last, odom), &self.config.motion);
        }
        if let Some(last) = self.last {
            // The last update's points, before this scan's replace them.
            self.views.keep(last, &self.beams, &self.misses);
        }
        self.take_beams(scan);
        let searching = self.search != Search::Off;
        let temper = if searching { GLOBAL_TEMPER } else { 1.0 };
        let skip = self.config.beam_skip.as_ref();
        self.filter
            .correct(&self.field, &self.beams, &self.misses, temper, skip);
        self.since_resample += 1;
        if self.since_resample >= self.config.resample_interval {
            self.resample(odom);
        }
        self.settle(odom);
        self.last = Some(odom);
        self.force = false;
        self.updates += 1;
        true
    }

    /// Whether the robot has moved far enough since the last update for another. A search
    /// near where the robot was lost takes every scan it has moved for: waiting for
    /// update_min_d would spend metres on each step of it, while the robot drives on a
    /// wrong pose.
    fn moved(&self, odom: Pose) -> bool {
        let gate = if self.search == Search::Near {
            SEARCH_GATE
        } else {
            1.0
        };
        self.last.is_none_or(|last| {
            let d = last.inverse().compose(odom);
            d.x.hypot(d.y) >= gate * self.config.update_min_d
                || d.theta.abs() >= gate * self.config.update_min_a
        })
    }

    /// Resamples, and starts, widens or goes on with a search.
    fn resample(&mut self, odom: Pose) {
        let searching = self.search != Search::Off;
        let cap = if searching {
            self.config.global_particles
        } else {
            self.config.sampling.max_particles
        };
        // Lost: a cloud that was sure of itself and now explains too little.
        let sure = self
            .estimate
            .as_ref()
            .is_some_and(|e| e.confidence == Confidence::Localized);
        if !sure || searching {
            self.doubts = 0;
        }
        let lost = sure
            && !searching
            && (self.filter.unexplained() >= LOST_UNEXPLAINED || self.contradicted(odom));
        // A search keeps a tenth of the global count: KLD alone would shrink two tight
        // rival hypotheses to a few hundred particles, and chance would end the true one
        // before the scans tell them apart.
        let floor = if searching { cap / SEARCH_FLOOR } else { 0 };
        self.filter.resample(&self.field, &self.beams, floor, cap);
        self.since_resample = 0;
        // The recovery drawing from the whole map for a cloud that was sure is a robot
        // carried off, as likely near as anywhere: the search near looks at every pose
        // there and goes on to the whole map if that finds nothing.
        let carried = sure && !searching && self.filter.injected() > 0;
        if lost || carried {
            // Carried off, odometry no longer joins the earlier views to this one.
            self.views.clear();
            // Where the last estimate is now, moved by odometry since.
            let last = self.pose(odom);
            self.search_near(last);
        } else if searching {
            self.widen();
        } else if self.filter.injected() > 0 {
            // The recovery drew from the whole map: search as from nowhere.
            self.begin(Search::Everywhere);
            self.match_everywhere = true;
        }
    }

    /// Whether the scan has fitted some pose within [`LOST_RADIUS`] of the estimate,
    /// away from it, by [`CHECK_MARGIN`] better than the estimate itself, on
    /// [`CHECK_RUNS`] updates running: carried to a place that looks enough like the old
    /// one for the cloud to explain half the beams, which the matcher sees through.
    /// Updates a quarter metre apart are nearly independent evidence; one alone is not
    /// enough where a person or a box the map lacks stands in view.
    fn contradicted(&mut self, odom: Pose) -> bool {
        // A cloud that explains nine beams in ten is where it thinks, or a search would
        // find nothing better: the matcher (milliseconds) runs only on a hint of doubt.
        // Its margin is a log-likelihood's: the product model's. (Unexplained beams are
        // beam skipping's count: without it, no hint.)
        let hint = self.filter.unexplained() >= CHECK_HINT
            && self.field.kind() == crate::FieldModel::Product;
        if !hint {
            self.doubts = 0;
            return false;
        }
        // The last estimate, moved by odometry to where the robot took this scan.
        let pose = self.pose(odom);
        let near = self.field.free_cells_near([pose.x, pose.y], LOST_RADIUS);
        let search = crate::MatchSearch {
            max_matches: 1,
            ..MATCHES
        };
        let best = crate::best_matches(&self.field, &self.beams, &self.misses, &near, &search);
        let own = crate::filter::scan_fit(&self.field, pose, &self.beams, &self.misses);
        let doubt = best.first().is_some_and(|b| {
            b.pose.distance(&pose) > MATCHES.separation[0] && b.score - own > CHECK_MARGIN
        });
        self.doubts = if doubt { self.doubts + 1 } else { 0 };
        self.doubts >= CHECK_RUNS
    }

    /// The estimate, and the correction from it. A search ends only when the estimate
    /// has been `localized` for [`SEARCH_CONFIRM`] updates running: one lucky update can
    /// settle a tempered cloud on a place that merely looks alike.
    fn settle(&mut self, odom: Pose) {
        self.estimate = estimate(self.filter.particles());
        let Some(e) = &mut self.estimate else {
            return;
        };
        if e.confidence != Confidence::Localized {
            self.held = 0;
        } else if self.search != Search::Off {
            self.held += 1;
            if self.held >= SEARCH_CONFIRM {
                self.search = Search::Off;
            } else {
                e.confidence = Confidence::Searching;
            }
        }
        self.correction = e.pose.compose(odom.inverse());
    }

    fn begin(&mut self, search: Search) {
        self.search = search;
        self.searched = 0;
        self.held = 0;
    }

    /// A lost cloud searches again: half the global count of particles scattered
    /// within [`LOST_RADIUS`] of where it last was, and half round the places there
    /// where the scan fits best. The old cloud stays among them with [`LOST_KEEP`] of
    /// the weight, in case it was a crowd, not a carry: a few hundred particles among
    /// fifty thousand would otherwise lose to any look-alike place the matcher found.
    fn search_near(&mut self, last: Pose) {
        let old = self.filter.particles().len();
        let near = self.field.free_cells_near([last.x, last.y], LOST_RADIUS);
        let half = self.config.global_particles / 2;
        self.filter.scatter(&self.field, Some(&near), half);
        self.seed_matches(&near, half);
        self.filter.weigh_first(old, LOST_KEEP);
        self.begin(Search::Near);
    }

    /// Adds `count` particles round the poses among `cells` where the scan fits best
    /// ([`crate::best_matches`]), shared among them.
    fn seed_matches(&mut self, cells: &[usize], count: usize) {
        let found = crate::best_matches(&self.field, &self.beams, &self.misses, cells, &MATCHES);
        if found.is_empty() {
            return;
        }
        let poses: Vec<Pose> = found.iter().map(|m| m.pose).collect();
        let res = self.field.resolution();
        // At least half the search's heading step: on coarse cells or a short lidar the
        // true heading may lie that far from a match's.
        let turn = MATCH_HEADING_STD.max(0.5 * found[0].heading_step);
        self.filter
            .seed_around(&poses, count / poses.len(), [res, res, turn]);
    }

    /// A search that has gone on for [`SEARCH_WIDEN`] resamplings without ending widens
    /// to the whole map, with half the global count, and again every [`SEARCH_WIDEN`]
    /// while it lasts: a search from nowhere that settled on a wrong place gets fresh
    /// particles from everywhere.
    fn widen(&mut self) {
        self.searched += 1;
        if self.searched.is_multiple_of(SEARCH_WIDEN) {
            self.filter
                .scatter(&self.field, None, self.config.global_particles / 2);
            self.search = Search::Everywhere;
            self.match_everywhere = true;
        }
        if std::mem::take(&mut self.match_everywhere)
            && let Some(all) = self.everywhere()
        {
            self.seed_matches(&all, self.config.global_particles / 2);
        }
    }

    /// Every free cell, for the scan matcher to search the whole map; none on a map too
    /// large for its tables, which is not listed cell by cell either.
    fn everywhere(&self) -> Option<Vec<usize>> {
        let n = self.field.free_cells();
        (n <= MAX_WINDOW).then(|| (0..n).collect())
    }

    fn take_beams(&mut self, scan: &Scan) {
        let (beams, misses) = (&mut self.beams, &mut self.misses);
        scan_points(scan, &self.lidar, self.config.max_beams, beams, misses);
    }

    /// The map pose of a robot at odometry pose `odom`: map → odom ∘ `odom`.
    pub fn pose(&self, odom: Pose) -> Pose {
        self.correction.compose(odom)
    }

    /// How well the pose is known: the standard deviations of the estimate's position
    /// (along its widest axis, m) and heading (rad); zero before any estimate.
    pub fn spread(&self) -> [f64; 2] {
        self.estimate
            .as_ref()
            .map_or([0.0; 2], |e| crate::cluster::spread(&e.covariance))
    }

    /// The map → odom transform.
    pub fn map_to_odom(&self) -> Pose {
        self.correction
    }

    /// The latest estimate (none after a global start, before the first update).
    pub fn estimate(&self) -> Option<&Estimate> {
        self.estimate.as_ref()
    }

    /// The particles.
    pub fn particles(&self) -> &[Particle] {
        self.filter.particles()
    }

    /// How many updates it has made.
    pub fn updates(&self) -> usize {
        self.updates
    }

    /// Particles the last resampling drew from the recovery's candidates.
    pub fn injected(&self) -> usize {
        self.filter.injected()
    }

    /// Its settings.
    pub fn config(&self) -> &LocalizationConfig {
        &self.config
    }

    /// The likelihood field it weighs scans on.
    pub fn field(&self) -> &Arc<LikelihoodField> {
        &self.field
    }
}

/// A factor `F` with `F Fᵀ = covariance`, for a symmetric positive semi-definite
/// matrix (a zero variance allowed: that coordinate is then exact).
fn cholesky(covariance: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    if !covariance.iter().all(|v| v.is_finite())
        || (covariance - covariance.transpose()).abs().max()
            > 1e-9 * covariance.abs().max().max(1.0)
    {
        return None;
    }
    let eigen = covariance.symmetric_eigen();
    if eigen.eigenvalues.min() < -1e-12 {
        return None;
    }
    // Q √Λ: a factor even when Λ has zeros, where a Cholesky decomposition fails.
    let roots = eigen.eigenvalues.map(|l| l.max(0.0).sqrt());
    Some(eigen.eigenvectors * Matrix3::from_diagonal(&roots))
}

/// The points a scan gives the filter and the matcher: `max_beams` of its beams, evenly
/// spread, as end points in the robot's frame (`hits`; no return, too near, too far and
/// lost beams left out, as nav2_amcl leaves them), and, for each beam that returned
/// nothing within range, [`MISS_SAMPLES`] points along it out to the range (`misses`):
/// there the map must not put anything. Both are cleared first.
pub fn scan_points(
    scan: &Scan,
    lidar: &LidarConfig,
    max_beams: usize,
    hits: &mut Vec<[f64; 2]>,
    misses: &mut Vec<[[f64; 2]; MISS_SAMPLES]>,
) {
    hits.clear();
    misses.clear();
    let n = scan.ranges.len();
    let step = if max_beams > 1 && n > 1 {
        ((n - 1) / (max_beams - 1)).max(1)
    } else {
        n.max(1)
    };
    let (near, far) = (lidar.range_min, lidar.range_max);
    for k in (0..n).step_by(step) {
        let r = f64::from(scan.ranges[k]);
        let (s, c) = scan.bearing(k).sin_cos();
        if r.is_finite() && r >= near && r < far {
            hits.push([r * c, r * s]);
        } else if r == f64::INFINITY {
            let at = |j: usize| {
                let d = MISS_REACH * far * (j + 1) as f64 / MISS_SAMPLES as f64;
                [d * c, d * s]
            };
            misses.push(std::array::from_fn(at));
        }
    }
}
