//! The particle filter: particles moved by the motion model, weighed by the likelihood
//! field, and resampled by the low-variance (systematic) scheme — one random offset, then
//! one pass over the cumulative weights, O(n + m) for m particles drawn from n — to as
//! many as KLD sampling says the spread needs. When the likelihood falls short of its long
//! run average (augmented MCL), a share of the draws is replaced by poses where the
//! current scan fits best among candidates scattered over the free cells.

use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hasher};

use model::{Pose, wrap_angle};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::misses::{Bands, MISS_SAMPLES};
use crate::{FieldModel, LikelihoodField, MotionNoise, Normal, Sampling, Step};

/// A pose hypothesis and its weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    /// Where it puts the robot (map frame).
    pub pose: Pose,
    /// Its weight; a filter's weights sum to 1.
    pub weight: f64,
}

/// The KLD histogram's bins: nav2_amcl's 0.5 m × 0.5 m × 10°.
pub(crate) const BIN_XY: f64 = 0.5;
/// Headings per turn in the histogram (10° bins).
pub(crate) const BIN_HEADINGS: i64 = 36;

/// The histogram bin of a pose, packed in one integer.
pub(crate) fn bin(p: Pose) -> (i64, i64, i64) {
    let a = ((wrap_angle(p.theta) + std::f64::consts::PI) / std::f64::consts::TAU
        * BIN_HEADINGS as f64)
        .floor() as i64;
    (
        (p.x / BIN_XY).floor() as i64,
        (p.y / BIN_XY).floor() as i64,
        a.rem_euclid(BIN_HEADINGS),
    )
}

/// A quick hasher for bins (the multiply–rotate of rustc's FxHash): SipHash's defence
/// against chosen keys buys nothing here, and its cost is most of a resampling.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct BinHasher(u64);

impl Hasher for BinHasher {
    fn write(&mut self, bytes: &[u8]) {
        bytes.iter().for_each(|&b| self.write_u64(u64::from(b)));
    }

    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_i64(&mut self, i: i64) {
        self.write_u64(i as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// Bins hashed with [`BinHasher`].
pub(crate) type BinSet = HashSet<(i64, i64, i64), BuildHasherDefault<BinHasher>>;

/// The share of a scan's beams a tight cloud cannot explain from which it is lost: the
/// map has changed less than that, or the robot was carried off. (A wide cloud, just
/// started, explains few beams anyway.)
pub const LOST_UNEXPLAINED: f64 = 0.5;

/// How far from where it was a lost robot searches first (m): a lost cloud's new
/// particles go within this of its last estimate (a robot pushed, slid or carried a
/// few steps); a search that has not ended after [`crate::SEARCH_WIDEN`] resamplings adds
/// particles anywhere on the map (carried off).
pub const LOST_RADIUS: f64 = 5.0;

/// The recovery share below which nothing is injected.
pub const RECOVERY_THRESHOLD: f64 = 0.3;

/// Candidates drawn for each particle the recovery injects.
const CANDIDATES_PER_INJECTED: usize = 25;

/// AMCL's particle set and its recovery averages.
#[derive(Debug, Clone)]
pub struct ParticleFilter {
    particles: Vec<Particle>,
    scratch: Vec<Particle>,
    /// Each particle's score, while weighing.
    scores: Vec<f32>,
    /// Each particle's score of each beam, while skipping beams.
    matrix: Vec<f32>,
    /// Each particle's heading's sine and cosine, while it is weighed.
    turns: Vec<(f64, f64)>,
    /// The share of the last scan's beams that too few particles explained.
    unexplained: f64,
    draw: Normal,
    sampling: Sampling,
    w_slow: f64,
    w_fast: f64,
    /// How many particles the last resampling replaced by recovery draws.
    injected: usize,
    /// The points of the misses being weighed that may be blocked.
    rays: Bands,
}

impl ParticleFilter {
    /// An empty filter drawing from `rng`; give it particles with [`Self::reset_gaussian`]
    /// or [`Self::reset_global`].
    pub fn new(sampling: Sampling, rng: ChaCha8Rng) -> Self {
        Self {
            particles: Vec::new(),
            scratch: Vec::new(),
            scores: Vec::new(),
            matrix: Vec::new(),
            turns: Vec::new(),
            unexplained: 0.0,
            draw: Normal::new(rng),
            sampling,
            w_slow: 0.0,
            w_fast: 0.0,
            rays: Bands::default(),
            injected: 0,
        }
    }

    /// The particles (weights summing to 1).
    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }

    /// How many the last resampling drew from the recovery's candidates.
    pub fn injected(&self) -> usize {
        self.injected
    }

    /// `max_particles` particles around `pose`, drawn with the covariance `F Fᵀ` of
    /// (x, y, θ) for the factor `F` given.
    pub fn reset_gaussian(&mut self, pose: Pose, factor: &nalgebra::Matrix3<f64>) {
        let n = self.sampling.max_particles;
        let draw = &mut self.draw;
        self.particles = (0..n)
            .map(|_| {
                let z = nalgebra::Vector3::from(draw.three());
                let d = factor * z;
                Particle {
                    pose: Pose::new(pose.x + d.x, pose.y + d.y, wrap_angle(pose.theta + d.z)),
                    weight: 1.0 / n as f64,
                }
            })
            .collect();
        self.forget_averages();
    }

    /// `n` particles spread evenly over the free cells, every heading alike.
    pub fn reset_global(&mut self, field: &LikelihoodField, n: usize) {
        let rng = &mut self.draw.rng;
        self.particles = (0..n)
            .map(|_| Particle {
                pose: random_pose(field, rng),
                weight: 1.0 / n as f64,
            })
            .collect();
        self.forget_averages();
    }

    /// Adds `n` particles spread evenly over the free cells `cells` (indices as
    /// [`LikelihoodField::free_cell`]'s; all of them when `None`), every heading alike,
    /// and weighs every particle alike: a lost cloud searching again, its old hypothesis
    /// kept among the new.
    pub fn scatter(&mut self, field: &LikelihoodField, cells: Option<&[usize]>, n: usize) {
        if cells.is_some_and(<[usize]>::is_empty) {
            return;
        }
        let rng = &mut self.draw.rng;
        self.particles.extend((0..n).map(|_| {
            let pose = match cells {
                Some(cells) => pose_in(field, cells[rng.random_range(0..cells.len())], rng),
                None => random_pose(field, rng),
            };
            Particle { pose, weight: 0.0 }
        }));
        let w = 1.0 / self.particles.len().max(1) as f64;
        self.particles.iter_mut().for_each(|p| p.weight = w);
    }

    /// Adds `n` particles around each of `poses`, drawn with independent standard
    /// deviations `std` of x, y and θ, and weighs every particle alike: a search's
    /// hypotheses from a scan matcher, among the cloud already there.
    pub fn seed_around(&mut self, poses: &[Pose], n: usize, std: [f64; 3]) {
        for &pose in poses {
            for _ in 0..n {
                let [a, b, c] = self.draw.three();
                let p = Pose::new(
                    pose.x + std[0] * a,
                    pose.y + std[1] * b,
                    wrap_angle(pose.theta + std[2] * c),
                );
                self.particles.push(Particle {
                    pose: p,
                    weight: 0.0,
                });
            }
        }
        let w = 1.0 / self.particles.len().max(1) as f64;
        self.particles.iter_mut().for_each(|p| p.weight = w);
    }

    /// Gives the first `n` particles `share` of the weight and the rest the rest, evenly
    /// within each part (all alike when either part is empty).
    pub fn weigh_first(&mut self, n: usize, share: f64) {
        let share = if share.is_finite() {
            share.clamp(0.0, 1.0)
        } else {
            0.5
        };
        let total = self.particles.len();
        let n = n.min(total);
        let (a, b) = if n == 0 || n == total {
            (1.0 / total.max(1) as f64, 1.0 / total.max(1) as f64)
        } else {
            (share / n as f64, (1.0 - share) / (total - n) as f64)
        };
        for (k, p) in self.particles.iter_mut().enumerate() {
            p.weight = if k < n { a } else { b };
        }
    }

    fn forget_averages(&mut self) {
        self.w_slow = 0.0;
        self.w_fast = 0.0;
    }

    /// Moves every particle by the odometry `step`, each with its own noise.
    pub fn predict(&mut self, step: &Step, noise: &MotionNoise) {
        let spread = step.spread(noise);
        for p in &mut self.particles {
            p.pose = step.sample(p.pose, spread, self.draw.three());
        }
    }

    /// Weighs every particle by how well the beams' end points (`beams`, in the robot's
    /// frame) fit the map — nav2_amcl's `1 + Σ pz³`, or `Π pz` — and normalizes. Returns
    /// the best particle's likelihood, per beam for the product, which the recovery's
    /// averages follow.
    ///
    /// `temper` (≥ 1) flattens the product's likelihood as if the beams were that many
    /// times fewer: while searching from nowhere, a first scan that fits many places
    /// must not settle on one of them.
    ///
    /// `misses` are beams that returned nothing, as points along each (robot frame): a
    /// particle for which the map puts something on one of them earns, for that beam,
    /// what a reading the map cannot explain earns. nav2_amcl ignores them; a robot
    /// searching from nowhere learns from them where it is not (not by a wall).
    pub fn correct(
        &mut self,
        field: &LikelihoodField,
        beams: &[[f64; 2]],
        misses: &[[[f64; 2]; MISS_SAMPLES]],
        temper: f64,
        skip: Option<&BeamSkip>,
    ) -> f64 {
        // Each heading's sine and cosine once, for the beams and the misses alike.
        self.turns.clear();
        self.turns
            .extend(self.particles.iter().map(|p| p.pose.theta.sin_cos()));
        self.score_beams(field, beams, skip);
        if field.far_score() <= 0.0 {
            self.rays.prepare(field, &self.particles, misses);
            let each = self.particles.iter().zip(&self.turns);
            for (i, (score, (p, &turn))) in self.scores.iter_mut().zip(each).enumerate() {
                *score += self.rays.cost(field, i, p.pose, turn);
            }
        }
        let top = self
            .scores
            .iter()
            .copied()
            .fold(f32::NEG_INFINITY, f32::max);
        let (total, best) = match field.kind() {
            FieldModel::Nav2 => {
                let mut total = 0.0;
                for (p, &s) in self.particles.iter_mut().zip(&self.scores) {
                    p.weight *= 1.0 + f64::from(s);
                    total += p.weight;
                }
                (total, 1.0 + f64::from(top))
            }
            FieldModel::Product => {
                // Relative to the best, so that sixty small factors do not underflow.
                let mut total = 0.0;
                for (p, &s) in self.particles.iter_mut().zip(&self.scores) {
                    p.weight *= (f64::from(s - top) / temper).exp();
                    total += p.weight;
                }
                (total, (f64::from(top) / beams.len().max(1) as f64).exp())
            }
        };
        if !(total > 0.0 && total.is_finite()) {
            let w = 1.0 / self.particles.len().max(1) as f64;
            self.particles.iter_mut().for_each(|p| p.weight = w);
        } else {
            for p in &mut self.particles {
                p.weight /= total;
            }
        }
        // The recovery watches the best particle's likelihood, where nav2_amcl watches
        // the mean: the mean falls whenever the cloud spreads (after a turn, or once the
        // start's tight cloud has diffused), which reads as being lost; the best fit
        // falls only when no particle explains the scan.
        if self.sampling.alpha_slow > 0.0 && best.is_finite() {
            if self.w_slow == 0.0 {
                (self.w_slow, self.w_fast) = (best, best);
            } else {
                self.w_slow += self.sampling.alpha_slow * (best - self.w_slow);
                self.w_fast += self.sampling.alpha_fast * (best - self.w_fast);
            }
        }
        best
    }

    /// Each particle's summed score over the beams, leaving out (with `skip`) the beams
    /// that too few particles explain: those hit what the map lacks.
    fn score_beams(
        &mut self,
        field: &LikelihoodField,
        beams: &[[f64; 2]],
        skip: Option<&BeamSkip>,
    ) {
        self.scores.clear();
        self.unexplained = 0.0;
        let Some(skip) = skip.filter(|_| !beams.is_empty()) else {
            let each = self.particles.iter().zip(&self.turns);
            let fits = each.map(|(p, &turn)| fit_turned(field, p.pose, turn, beams));
            self.scores.extend(fits);
            return;
        };
        let b = beams.len();
        self.matrix.clear();
        for (p, &turn) in self.particles.iter().zip(&self.turns) {
            self.matrix.extend(beams.iter().map(|&b| {
                let (x, y) = placed(p.pose, turn, b);
                field.score_at(x, y)
            }));
        }
        let explained = field.model().score(skip.distance);
        let mut counts = vec![0usize; b];
        for row in self.matrix.chunks_exact(b) {
            for (n, &v) in counts.iter_mut().zip(row) {
                *n += usize::from(v >= explained);
            }
        }
        let need = skip.threshold * self.particles.len() as f64;
        let mut keep: Vec<bool> = counts.iter().map(|&n| n as f64 >= need).collect();
        self.unexplained = keep.iter().filter(|k| !**k).count() as f64 / b as f64;
        // Nearly every beam unexplained: the particles are lost, not the beams.
        if (keep.iter().filter(|k| !**k).count() as f64) > skip.error_threshold * b as f64 {
            keep.iter_mut().for_each(|k| *k = true);
        }
        self.scores.extend(self.matrix.chunks_exact(b).map(|row| {
            row.iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(v, _)| v)
                .sum::<f32>()
        }));
    }

    /// The share of draws the recovery takes: `1 − w_fast / w_slow`, when positive.
    pub fn recovery_share(&self) -> f64 {
        if self.sampling.alpha_slow > 0.0 && self.w_slow > 0.0 {
            (1.0 - self.w_fast / self.w_slow).max(0.0)
        } else {
            0.0
        }
    }

    /// The share of the last scan's beams that too few particles explained (beam
    /// skipping's count; 0 without it).
    pub fn unexplained(&self) -> f64 {
        self.unexplained
    }

    /// Draws a new set by the low-variance scheme, as many as KLD sampling asks (at most
    /// `cap`), a [`Self::recovery_share`] of them from where `beams` fit best among
    /// candidates scattered over `field`'s free cells; never fewer than `floor`.
    pub fn resample(
        &mut self,
        field: &LikelihoodField,
        beams: &[[f64; 2]],
        floor: usize,
        cap: usize,
    ) {
        if self.particles.is_empty() {
            return;
        }
        let cap = cap.max(self.sampling.min_particles);
        let k = self.bins_drawn(cap);
        let n = self.sampling.kld_count(k, cap).max(floor.min(cap));
        // A likelihood a little under its average is noise (a person passing, a box the
        // map lacks); only a clear fall calls for particles from elsewhere, which in a
        // symmetric room would otherwise grow into rival hypotheses.
        let share = Some(self.recovery_share())
            .filter(|&s| s >= RECOVERY_THRESHOLD)
            .unwrap_or(0.0);
        let injected = ((share * n as f64).round() as usize).min(n);
        let drawn = n - injected;
        self.scratch.clear();
        systematic(
            &self.particles,
            drawn,
            &mut self.draw.rng,
            &mut self.scratch,
        );
        self.inject(field, beams, injected);
        let w = 1.0 / self.scratch.len() as f64;
        self.scratch.iter_mut().for_each(|p| p.weight = w);
        std::mem::swap(&mut self.particles, &mut self.scratch);
        // The averages go on (nav2_amcl resets them here): a robot carried off keeps
        // drawing from where its scans fit until its likelihood is back.
        self.injected = injected;
    }

    /// The bins a systematic draw of `cap` particles would fill: the support KLD sizes
    /// the next set for (one pass, no draw kept).
    fn bins_drawn(&mut self, cap: usize) -> usize {
        let mut bins =
            BinSet::with_capacity_and_hasher(cap.min(self.particles.len()), Default::default());
        let step = 1.0 / cap as f64;
        let mut u = self.draw.rng.random::<f64>() * step;
        let mut cumulative = 0.0;
        for p in &self.particles {
            cumulative += p.weight;
            if u < cumulative {
                bins.insert(bin(p.pose));
                while u < cumulative {
                    u += step;
                }
            }
        }
        bins.len()
    }

    /// Appends `count` particles, each the best-fitting of
    /// [`CANDIDATES_PER_INJECTED`] random poses over the free cells.
    fn inject(&mut self, field: &LikelihoodField, beams: &[[f64; 2]], count: usize) {
        for _ in 0..count {
            let mut best = (f32::NEG_INFINITY, Pose::new(0.0, 0.0, 0.0));
            for _ in 0..CANDIDATES_PER_INJECTED {
                let pose = random_pose(field, &mut self.draw.rng);
                let f = fit(field, pose, beams);
                if f > best.0 {
                    best = (f, pose);
                }
            }
            self.scratch.push(Particle {
                pose: best.1,
                weight: 0.0,
            });
        }
    }
}

/// nav2_amcl's beam skipping: a beam whose end point fewer than `threshold` of the
/// particles put within `distance` of the map is left out for all of them (it hit
/// something the map lacks), unless more than `error_threshold` of the beams would be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSkip {
    /// `beam_skip_distance` (m).
    pub distance: f64,
    /// `beam_skip_threshold`.
    pub threshold: f64,
    /// `beam_skip_error_threshold`.
    pub error_threshold: f64,
}

impl BeamSkip {
    /// nav2_amcl's values (it ships beam skipping off).
    pub const NAV2: Self = Self {
        distance: 0.5,
        threshold: 0.3,
        error_threshold: 0.9,
    };

    /// diffbot's: nav2's with a distance of 0.1 m. The product model punishes a beam that
    /// hit what the map lacks many times harder than nav2's sum of cubes, and in a room
    /// of pillars a metre apart nearly every end point is within 0.5 m of the map;
    /// measured on the TurtleBot3 world's navigation episodes, 0.5 m left 60 % of them
    /// stuck with the estimate 8 cm off, 0.1 m none (docs/localization.md).
    pub const DEFAULT: Self = Self {
        distance: 0.1,
        threshold: 0.3,
        error_threshold: 0.9,
    };
}

/// The summed scores of the beams' end points seen from `pose`.
#[inline]
pub(crate) fn fit(field: &LikelihoodField, pose: Pose, beams: &[[f64; 2]]) -> f32 {
    fit_turned(field, pose, pose.theta.sin_cos(), beams)
}

/// What `pose` scores for a scan's end points `beams` and its `misses`, untempered: what
/// the filter weighs a particle there by, and what the scan matcher scores a place.
pub(crate) fn scan_fit(
    field: &LikelihoodField,
    pose: Pose,
    beams: &[[f64; 2]],
    misses: &[[[f64; 2]; MISS_SAMPLES]],
) -> f32 {
    fit(field, pose, beams) + crate::misses::seen_through(field, pose, misses)
}

/// [`fit`], the sine and cosine of `pose`'s heading given.
#[inline]
fn fit_turned(field: &LikelihoodField, pose: Pose, turn: (f64, f64), beams: &[[f64; 2]]) -> f32 {
    beams
        .iter()
        .map(|&b| {
            let (x, y) = placed(pose, turn, b);
            field.score_at(x, y)
        })
        .sum()
}

/// A point `[bx, by]` of the robot's frame in the map, the robot at `pose` whose
/// heading's sine and cosine are `(s, c)` (worked out once per particle, not per beam).
#[inline]
pub(crate) fn placed(pose: Pose, (s, c): (f64, f64), [bx, by]: [f64; 2]) -> (f64, f64) {
    (pose.x + c * bx - s * by, pose.y + s * bx + c * by)
}

/// A pose uniformly in a random free cell, with a uniform heading.
fn random_pose(field: &LikelihoodField, rng: &mut ChaCha8Rng) -> Pose {
    let k = rng.random_range(0..field.free_cells());
    pose_in(field, k, rng)
}

/// A pose uniformly in free cell `k`, with a uniform heading.
fn pose_in(field: &LikelihoodField, k: usize, rng: &mut ChaCha8Rng) -> Pose {
    let ([x, y], side) = field.free_cell(k);
    Pose::new(
        x + side * rng.random::<f64>(),
        y + side * rng.random::<f64>(),
        std::f64::consts::PI * (2.0 * rng.random::<f64>() - 1.0),
    )
}

/// Low-variance resampling: `n` draws from `from` with one random offset and one pass,
/// each particle drawn ⌊n·w⌋ or ⌈n·w⌉ times.
fn systematic(from: &[Particle], n: usize, rng: &mut ChaCha8Rng, into: &mut Vec<Particle>) {
    if n == 0 {
        return;
    }
    let step = 1.0 / n as f64;
    let mut u = rng.random::<f64>() * step;
    let mut cumulative = 0.0;
    let last = from.len() - 1;
    let mut i = 0;
    for _ in 0..n {
        // Rounding may leave the cumulative sum a hair under 1: the last particle takes
        // what is left.
        while i < last && cumulative + from[i].weight <= u {
            cumulative += from[i].weight;
            i += 1;
        }
        into.push(from[i]);
        u += step;
    }
}

#[cfg(test)]
mod tests;
