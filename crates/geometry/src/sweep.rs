//! Swept checks: conservative advancement of a disk along a constant command against any
//! clearance ([`advance`]), and a timed path's first contact with a world.

use model::{Command, Path, Pose, integrate};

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

impl World {
    /// Where a disk of `radius` following `path` from its time `from` on first touches
    /// something ([`World::first_contact`] on each segment, the first from the reference
    /// at `from`): the time on the path, the segment (the index of the sample opening it)
    /// and the pose there. `None` when it touches nothing.
    pub fn path_contact(&self, path: &Path, from: f64, radius: f64) -> Option<(f64, usize, Pose)> {
        self.path_contact_by(path, from, radius, Self::first_contact)
    }

    /// [`World::path_contact`] judged by the exact distance to a map's cells
    /// ([`World::first_contact_exact`]): whether a path given to the robot keeps a margin,
    /// where the planners' conservative bound would refuse paths that do.
    pub fn path_contact_exact(
        &self,
        path: &Path,
        from: f64,
        radius: f64,
    ) -> Option<(f64, usize, Pose)> {
        self.path_contact_by(path, from, radius, Self::first_contact_exact)
    }

    fn path_contact_by(
        &self,
        path: &Path,
        from: f64,
        radius: f64,
        contact: fn(&Self, Pose, Command, f64, f64) -> Option<f64>,
    ) -> Option<(f64, usize, Pose)> {
        let samples = path.samples();
        let first = path.reference_at(from);
        let (mut pose, mut t) = (first.pose, from);
        for k in first.segment..samples.len().saturating_sub(1) {
            let (command, end) = (samples[k].command, samples[k + 1].t);
            if end > t
                && let Some(tc) = contact(self, pose, command, end - t, radius)
            {
                return Some((t + tc, k, integrate(pose, command, tc)));
            }
            pose = samples[k + 1].pose;
            t = end;
        }
        None
    }
}
