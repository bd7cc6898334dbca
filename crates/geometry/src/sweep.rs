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
    }
}
