//! Swept checks: conservative advancement of a disk along a constant command against any
//! clearance ([`advance`]), and the first contact of a timed path or of a chain of motions
//! with a world.

use model::{Command, Motion, Path, Pose, integrate};

use crate::{CONTACT_EPS, MAX_STEPS, World};

/// The first time in `[0, dt]` at which `clearance` (a disk's distance to what it may
/// touch, 1-Lipschitz in the position) falls below [`CONTACT_EPS`] along the constant
/// `command` from `pose`, by conservative advancement: each step is the clearance, and an
/// arc is never shorter than its chord, so nothing is stepped over. `None` when the whole
/// motion is free; a NaN clearance (a pose that is not finite) counts as contact. Every
/// swept check — the world's, the exact one, the navigator's against what it saw — is
/// this walk over its own clearance.
pub fn advance(
    pose: Pose,
    command: Command,
    dt: f64,
    clearance: impl Fn(Pose) -> f64,
) -> Option<f64> {
    let speed = command.v.abs();
    let mut tau = 0.0;
    for _ in 0..MAX_STEPS {
        let c = clearance(integrate(pose, command, tau));
        if c.is_nan() || c < CONTACT_EPS {
            return Some(tau);
        }
        if tau >= dt || speed == 0.0 {
            // A disk spinning in place sweeps nothing new.
            return None;
        }
        tau = (tau + c / speed).min(dt);
    }
    Some(tau)
}

/// Where a disk driven along a path (or a chain of motions) first touches something.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathContact {
    /// The time of the contact (s): on the path's clock, or from the start of the chain.
    pub t: f64,
    /// The segment it lies on: the index of the path sample opening it, or of the motion.
    pub segment: usize,
    /// The disk's pose at the contact.
    pub pose: Pose,
}

/// Where something following `path` from its time `from` on first meets what `contact`
/// finds on a constant-command stretch (`contact(pose, command, dt)`: the time into it, as
/// [`advance`] gives it), the first stretch from the reference at `from`. The one walk
/// along a path every path check shares, whatever it checks against.
pub fn path_contact_along(
    path: &Path,
    from: f64,
    contact: impl Fn(Pose, Command, f64) -> Option<f64>,
) -> Option<PathContact> {
    let samples = path.samples();
    let first = path.reference_at(from);
    let (mut pose, mut t) = (first.pose, from);
    for k in first.segment..samples.len().saturating_sub(1) {
        let (command, end) = (samples[k].command, samples[k + 1].t);
        if end > t
            && let Some(tc) = contact(pose, command, end - t)
        {
            return Some(PathContact {
                t: t + tc,
                segment: k,
                pose: integrate(pose, command, tc),
            });
        }
        pose = samples[k + 1].pose;
        t = end;
    }
    None
}

impl World {
    /// Where a disk of `radius` following `path` from its time `from` on first touches
    /// something ([`World::first_contact`] on each segment, the first from the reference
    /// at `from`). `None` when it touches nothing.
    pub fn path_contact(&self, path: &Path, from: f64, radius: f64) -> Option<PathContact> {
        path_contact_along(path, from, |p, c, dt| self.first_contact(p, c, dt, radius))
    }

    /// [`World::path_contact`] judged by the exact distance to a map's cells
    /// ([`World::first_contact_exact`]): whether a path given to the robot keeps a margin,
    /// where the planners' conservative bound would refuse paths that do.
    pub fn path_contact_exact(&self, path: &Path, from: f64, radius: f64) -> Option<PathContact> {
        path_contact_along(path, from, |p, c, dt| {
            self.first_contact_exact(p, c, dt, radius)
        })
    }

    /// Where a disk of `radius` driving `motions` one after another from `start` first
    /// touches something ([`World::first_contact`] on each): `t` from the start of the
    /// chain, `segment` the index of the motion. `None` when the whole chain is free.
    pub fn motions_contact(
        &self,
        start: Pose,
        motions: &[Motion],
        radius: f64,
    ) -> Option<PathContact> {
        let (mut pose, mut t) = (start, 0.0);
        for (segment, m) in motions.iter().enumerate() {
            if let Some(tc) = self.first_contact(pose, m.command, m.duration, radius) {
                return Some(PathContact {
                    t: t + tc,
                    segment,
                    pose: integrate(pose, m.command, tc),
                });
            }
            pose = m.end(pose);
            t += m.duration;
        }
        None
    }
}

/// How far below zero a sampled clearance must be for [`World::surely_touches`] to call
/// it contact (m): far more than the distance queries' rounding.
const SURELY: f64 = 1e-9;

/// How many poses [`World::surely_touches`] samples at most: in the 40 m room of 60
/// shapes 6 made the smoothed lattice plan 21.2 ms, 12 19.4, 24 18.2, 48 17.5, 96 17.1.
const SAMPLED: usize = 48;

impl World {
    /// A cheap test that answers `true` only where [`World::motions_contact`] would find a
    /// contact: a few poses along the chain (its middle, then its quarters, and so on,
    /// where a chain through an obstacle meets it soonest) overlap something. Sound only
    /// where the clearance is an exact distance: in a room of shapes it is 1-Lipschitz,
    /// so conservative advancement cannot step over a pose that overlaps; a map's is a
    /// bound, which advancement may step over, and there it answers `false` (ask the full
    /// check). `false` proves nothing.
    pub fn surely_touches(&self, start: Pose, motions: &[Motion], radius: f64) -> bool {
        if self.map().is_some() {
            return false;
        }
        let total: f64 = motions.iter().map(|m| m.duration).sum();
        let length: f64 = motions.iter().map(|m| m.command.v.abs() * m.duration).sum();
        // No closer than a disk's radius apart: nearer poses overlap the same things.
        let samples = ((length / radius.max(0.05)) as usize).min(SAMPLED);
        (1..=samples).any(|k| {
            let p = pose_at(start, motions, total * halving(k));
            self.clearance(p.x, p.y, radius) < -SURELY
        })
    }
}

/// The k-th point (k ≥ 1) of the sequence 1/2, 1/4, 3/4, 1/8, 3/8, …: each new point
/// halves the widest gap left.
fn halving(k: usize) -> f64 {
    let level = usize::BITS - 1 - k.leading_zeros();
    let offset = k - (1 << level);
    (2 * offset + 1) as f64 / (1u64 << (level + 1)) as f64
}

/// The pose `t` seconds into the chain driven from `start`.
fn pose_at(start: Pose, motions: &[Motion], mut t: f64) -> Pose {
    let mut pose = start;
    for m in motions {
        if t <= m.duration {
            return integrate(pose, m.command, t);
        }
        t -= m.duration;
        pose = m.end(pose);
    }
    pose
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Obstacle;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn a_chain_into_a_wall_touches_it_on_the_motion_that_meets_it() {
        let world = World::new(4.0, 4.0, vec![]).unwrap();
        // 1 m along x, a quarter turn in place, then up: the rim (0.3 m) meets y = 4 at
        // y = 3.7, 1.7 m into the third motion.
        let chain = |up: f64| {
            [
                Motion::new(Command::new(1.0, 0.0), 1.0),
                Motion::new(Command::new(0.0, 1.0), FRAC_PI_2),
                Motion::new(Command::new(1.0, 0.0), up),
            ]
        };
        let start = Pose::new(1.0, 2.0, 0.0);
        let c = world.motions_contact(start, &chain(2.0), 0.3).unwrap();
        assert_eq!(c.segment, 2);
        assert!((c.t - (1.0 + FRAC_PI_2 + 1.7)).abs() < 1e-6, "{c:?}");
        assert!(
            (c.pose.x - 2.0).abs() < 1e-9 && (c.pose.y - 3.7).abs() < 1e-6,
            "{c:?}"
        );
        assert_eq!(world.motions_contact(start, &chain(1.0), 0.3), None);
        assert_eq!(world.motions_contact(start, &[], 0.3), None);
    }

    proptest! {
        /// The chain's contact is the first motion's own, each motion started where the
        /// free ones before it end, on the chain's clock.
        #[test]
        fn a_chain_touches_where_its_first_touching_motion_does(
            x in 0.5..5.5f64, y in 0.5..3.5f64, theta in -3.2..3.2f64,
            legs in prop::collection::vec((-1.0..1.0f64, -2.0..2.0f64, 0.0..3.0f64), 0..5),
        ) {
            let cylinder = Obstacle::cylinder([3.0, 2.0], 0.4).unwrap();
            let world = World::new(6.0, 4.0, vec![cylinder]).unwrap();
            let motions: Vec<Motion> =
                legs.iter().map(|&(v, w, d)| Motion::new(Command::new(v, w), d)).collect();
            let start = Pose::new(x, y, theta);
            let (mut pose, mut t, mut oracle) = (start, 0.0, None);
            for (k, m) in motions.iter().enumerate() {
                if let Some(tc) = world.first_contact(pose, m.command, m.duration, 0.2) {
                    oracle = Some((k, t + tc));
                    break;
                }
                pose = m.end(pose);
                t += m.duration;
            }
            let got = world.motions_contact(start, &motions, 0.2);
            prop_assert_eq!(got.map(|c| (c.segment, c.t)), oracle);
            if let Some(c) = got {
                prop_assert!(world.clearance(c.pose.x, c.pose.y, 0.2) < crate::CONTACT_EPS);
            }
        }

        /// The cheap test never calls a chain touching that the swept check calls free,
        /// among shapes of every kind (that it finds some is the pillar's test below).
        #[test]
        fn a_chain_surely_touching_is_one_the_swept_check_stops(
            x in 0.5..7.5f64, y in 0.5..5.5f64, theta in -3.2..3.2f64,
            legs in prop::collection::vec((0.0..1.0f64, -2.0..2.0f64, 0.0..4.0f64), 1..4),
            radius in 0.05..0.4f64,
        ) {
            let world = World::new(8.0, 6.0, vec![
                Obstacle::cylinder([2.0, 2.0], 0.5).unwrap(),
                Obstacle::rectangle([5.0, 4.0], [1.5, 0.3], 0.7).unwrap(),
                Obstacle::polygon(&[[4.0, 1.0], [6.0, 1.5], [4.5, 2.5]]).unwrap(),
            ]).unwrap();
            let motions: Vec<Motion> =
                legs.iter().map(|&(v, w, d)| Motion::new(Command::new(v, w), d)).collect();
            let start = Pose::new(x, y, theta);
            if world.surely_touches(start, &motions, radius) {
                prop_assert!(world.motions_contact(start, &motions, radius).is_some());
            }
        }
    }

    #[test]
    fn a_straight_line_through_a_pillar_surely_touches_it_and_one_beside_it_does_not() {
        let world = World::new(
            10.0,
            4.0,
            vec![Obstacle::cylinder([5.0, 2.0], 0.5).unwrap()],
        )
        .unwrap();
        let drive = [Motion::new(Command::new(1.0, 0.0), 8.0)];
        assert!(world.surely_touches(Pose::new(1.0, 2.0, 0.0), &drive, 0.2));
        assert!(!world.surely_touches(Pose::new(1.0, 0.8, 0.0), &drive, 0.2));
        assert_eq!(
            world.motions_contact(Pose::new(1.0, 0.8, 0.0), &drive, 0.2),
            None
        );
    }

    #[test]
    fn each_new_sample_halves_the_widest_gap() {
        let got: Vec<f64> = (1..=7).map(halving).collect();
        assert_eq!(got, [0.5, 0.25, 0.75, 0.125, 0.375, 0.625, 0.875]);
    }
}
