//! The beams that returned nothing: along each, the map must not put anything within the
//! lidar's range. A ray the map blocks at one of its points costs a pose the unexplained
//! reading's score (the product model's far score), as a beam ending far from anything
//! would. They tell a pose that sees down an aisle from one that puts a wall across it,
//! which the end points alone cannot.
//!
//! Weighing a cloud, most points cannot be blocked for any of its particles: those far
//! enough from the map, placed from one particle, that the cloud's spread cannot carry
//! them into it. [`Bands`] keeps only the others, so a sure cloud pays for the few points
//! near a wall's end and a search pays for all, with the same weights.

use model::{Pose, wrap_angle};

use crate::filter::placed;
use crate::{LikelihoodField, Particle};

/// Points sampled along a beam that returned nothing.
pub const MISS_SAMPLES: usize = 4;

/// How far along a beam that returned nothing its points reach, as a share of the range:
/// short of it, since a wall just past the range rounds onto the last corner before it.
pub const MISS_REACH: f64 = 0.9;

/// What the beams that returned nothing cost `pose`: the unexplained reading's score for
/// each whose ray the map blocks.
pub(crate) fn seen_through(
    field: &LikelihoodField,
    pose: Pose,
    misses: &[[[f64; 2]; MISS_SAMPLES]],
) -> f32 {
    let mut rays = Rays::default();
    rays.keep_all(misses);
    rays.cost(field, pose, pose.theta.sin_cos())
}

/// Rays' points in the robot's frame, each ray a run of them.
#[derive(Debug, Clone, Default)]
pub(crate) struct Rays {
    points: Vec<[f64; 2]>,
    /// Where each ray's run ends in `points`.
    ends: Vec<usize>,
}

impl Rays {
    /// Every point of `misses`.
    fn keep_all(&mut self, misses: &[[[f64; 2]; MISS_SAMPLES]]) {
        self.points.clear();
        self.ends.clear();
        for ray in misses {
            self.points.extend_from_slice(ray);
            self.ends.push(self.points.len());
        }
    }

    /// The points of `misses` the map may block for a robot within `apart` of
    /// `reference` and turned at most `turned` from it; the others are clear for every
    /// such pose. A point of the robot's frame at |b| lies within `apart + |b|·turned`
    /// of where `reference` places it.
    fn possibly_blocked(
        &mut self,
        field: &LikelihoodField,
        reference: Pose,
        (apart, turned): (f64, f64),
        misses: &[[[f64; 2]; MISS_SAMPLES]],
        norms: &[[f64; MISS_SAMPLES]],
    ) {
        self.points.clear();
        self.ends.clear();
        let turn = reference.theta.sin_cos();
        // The rays' points mostly lie at the same few distances: their scores once each.
        let mut below = [(f64::NAN, None); MISS_SAMPLES];
        for (ray, norm) in misses.iter().zip(norms) {
            let before = self.points.len();
            for (j, &b) in ray.iter().enumerate() {
                let radius = apart + norm[j] * turned;
                if below[j].0 != radius {
                    below[j] = (radius, field.clear_beyond(radius));
                }
                let (x, y) = placed(reference, turn, b);
                if !below[j].1.is_some_and(|s| field.clear_around(x, y, s)) {
                    self.points.push(b);
                }
            }
            if self.points.len() > before {
                self.ends.push(self.points.len());
            }
        }
    }

    /// What the rays cost `pose`, whose heading's sine and cosine are `turn`.
    pub(crate) fn cost(&self, field: &LikelihoodField, pose: Pose, turn: (f64, f64)) -> f32 {
        // Only the product's far score is a cost (a negative logarithm); nav2_amcl's sum
        // of cubes would count it as a reward.
        if self.ends.is_empty() || field.far_score() > 0.0 {
            return 0.0;
        }
        let mut start = 0;
        let mut blocked = 0usize;
        for &end in &self.ends {
            let hit = self.points[start..end].iter().any(|&b| {
                let (x, y) = placed(pose, turn, b);
                field.blocked_at(x, y)
            });
            blocked += usize::from(hit);
            start = end;
        }
        if blocked == 0 {
            0.0
        } else {
            blocked as f32 * field.far_score()
        }
    }
}

/// Widest band of headings [`Bands`] gives one set of rays (rad): at the LDS-01's 3.5 m
/// a band turns a far point by 3 cm either way.
const BAND_WIDTH: f64 = 0.02;

/// Most bands: a cloud turned wider than this many of [`BAND_WIDTH`] has wider bands.
const MAX_BANDS: usize = 512;

/// The misses made ready to weigh a cloud: the points each band of its headings may
/// block ([`Rays::possibly_blocked`]). Far points move with the heading, so one band for
/// the whole cloud would keep nearly all of them; the cloud's position spread is shared.
#[derive(Debug, Clone, Default)]
pub(crate) struct Bands {
    bands: Vec<Rays>,
    /// Each particle's band.
    of: Vec<u32>,
    /// Each particle's heading less the first's, while the bands are made.
    offsets: Vec<f64>,
    /// The length of each miss's points' vectors.
    norms: Vec<[f64; MISS_SAMPLES]>,
    /// Which bands hold a particle.
    used: Vec<bool>,
}

impl Bands {
    /// Ready for `particles`, which must not change until they are weighed.
    pub(crate) fn prepare(
        &mut self,
        field: &LikelihoodField,
        particles: &[Particle],
        misses: &[[[f64; 2]; MISS_SAMPLES]],
    ) {
        let Some(first) = particles.first().map(|p| p.pose) else {
            self.bands.clear();
            self.of.clear();
            return;
        };
        // Positions measured from the middle of their bounding box, headings from the
        // first's.
        let (mut low, mut high, mut turned) = ([first.x, first.y], [first.x, first.y], 0.0_f64);
        self.offsets.clear();
        for p in particles {
            low = [low[0].min(p.pose.x), low[1].min(p.pose.y)];
            high = [high[0].max(p.pose.x), high[1].max(p.pose.y)];
            let off = wrap_angle(p.pose.theta - first.theta);
            turned = turned.max(off.abs());
            self.offsets.push(off);
        }
        let middle = [(low[0] + high[0]) / 2.0, (low[1] + high[1]) / 2.0];
        let apart = particles
            .iter()
            .fold(0.0_f64, |a, p| {
                a.max((p.pose.x - middle[0]).powi(2) + (p.pose.y - middle[1]).powi(2))
            })
            .sqrt();
        let n = ((2.0 * turned / BAND_WIDTH).ceil() as usize).clamp(1, MAX_BANDS);
        let width = 2.0 * turned / n as f64;
        self.bands.resize_with(n, Rays::default);
        // Only the bands some particle is in: the tails of a cloud's headings are sparse.
        let mut used = std::mem::take(&mut self.used);
        used.clear();
        used.resize(n, false);
        self.of.clear();
        for &off in &self.offsets {
            let k = if width > 0.0 {
                (((off + turned) / width) as usize).min(n - 1)
            } else {
                0
            };
            used[k] = true;
            // At most MAX_BANDS.
            self.of.push(k as u32);
        }
        self.norms.clear();
        let norms = misses.iter().map(|ray| ray.map(|b| b[0].hypot(b[1])));
        self.norms.extend(norms);
        // Rounding may put a heading a hair past its band's edge.
        let half = width / 2.0 + 1e-9;
        for (k, rays) in self.bands.iter_mut().enumerate() {
            if used[k] {
                let centre = -turned + (k as f64 + 0.5) * width;
                let reference = Pose::new(middle[0], middle[1], first.theta + centre);
                rays.possibly_blocked(field, reference, (apart, half), misses, &self.norms);
            } else {
                rays.points.clear();
                rays.ends.clear();
            }
        }
        self.used = used;
    }

    /// What the misses cost `pose` (heading's sine and cosine `turn`), the `i`-th of the
    /// particles made ready for.
    pub(crate) fn cost(
        &self,
        field: &LikelihoodField,
        i: usize,
        pose: Pose,
        turn: (f64, f64),
    ) -> f32 {
        let band = self.of.get(i).map_or(usize::MAX, |&k| k as usize);
        self.bands
            .get(band)
            .map_or(0.0, |rays| rays.cost(field, pose, turn))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::{GridObstacles, OccupancyGrid, World};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A 3 m room of random boxes, off the cells' multiples.
    fn room(rng: &mut ChaCha8Rng) -> LikelihoodField {
        let n = 60;
        let boxes = crate::test_rooms::random_boxes(rng, 8, [0..n - 4, 0..n - 4]);
        let cells = crate::test_rooms::cells(n, n, false, &boxes);
        let grid = OccupancyGrid::new(n, n, 0.05, [0.013, -0.021], cells).unwrap();
        let world = World::on_map(GridObstacles::new(grid, false), vec![]);
        let model = crate::SensorModel {
            range_max: 1.6,
            ..crate::LocalizationConfig::DEFAULT.sensor
        };
        LikelihoodField::new(&world, &model).unwrap()
    }

    #[test]
    fn leaving_out_the_points_no_particle_can_block_changes_no_weight() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut pruned, mut all) = (Bands::default(), Rays::default());
        let (mut left_out, mut total, mut costly) = (0, 0, 0);
        for case in 0..300 {
            let field = room(&mut rng);
            let misses: Vec<[[f64; 2]; MISS_SAMPLES]> = (0..12)
                .map(|_| {
                    let (a, r) = (rng.random::<f64>() * 6.3, rng.random::<f64>() * 1.5);
                    std::array::from_fn(|k| {
                        let d = r * (k + 1) as f64 / MISS_SAMPLES as f64;
                        [d * a.cos(), d * a.sin()]
                    })
                })
                .collect();
            // From a centimetre to a metre, and from a hundredth of a radian to a turn.
            let (spread, turn) = (
                10f64.powf(-2.0 + 2.0 * rng.random::<f64>()),
                10f64.powf(-2.0 + 2.5 * rng.random::<f64>()),
            );
            let centre = [
                0.3 + 2.4 * rng.random::<f64>(),
                0.3 + 2.4 * rng.random::<f64>(),
            ];
            let particles: Vec<Particle> = (0..50)
                .map(|_| Particle {
                    pose: Pose::new(
                        centre[0] + spread * (rng.random::<f64>() - 0.5),
                        centre[1] + spread * (rng.random::<f64>() - 0.5),
                        turn * (rng.random::<f64>() - 0.5),
                    ),
                    weight: 0.02,
                })
                .collect();
            pruned.prepare(&field, &particles, &misses);
            all.keep_all(&misses);
            let kept: usize = pruned.bands.iter().map(|b| b.points.len()).sum();
            total += all.points.len() * pruned.bands.len();
            left_out += all.points.len() * pruned.bands.len() - kept;
            for (i, p) in particles.iter().enumerate() {
                costly += usize::from(all.cost(&field, p.pose, p.pose.theta.sin_cos()) < 0.0);
                assert_eq!(
                    pruned.cost(&field, i, p.pose, p.pose.theta.sin_cos()),
                    all.cost(&field, p.pose, p.pose.theta.sin_cos()),
                    "case {case}, pose {:?}",
                    p.pose
                );
            }
        }
        // The comparison means something only if points were left out, and some poses
        // had rays blocked.
        eprintln!("left out {left_out} of {total}, {costly} poses blocked");
        assert!(left_out > total / 4, "{left_out} of {total}");
        assert!(costly > 300 * 5, "{costly}");
    }
}
