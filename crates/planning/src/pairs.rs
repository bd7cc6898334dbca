//! Start and goal pairs drawn as Nav2's planner benchmark draws them
//! (`tools/planner_benchmarking/metrics.py`): cells drawn uniformly away from the map's
//! sides, kept when the robot's inflated disk fits at the cell's centre, start and goal at
//! least 3 m apart, headings uniform. Seeded: the same map and seed give the same pairs.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{Pose, World};

/// Start and goal at least this far apart (m), as Nav2's benchmark has them.
pub const MIN_SEPARATION: f64 = 3.0;

/// Cells kept clear of the map's sides, as Nav2's benchmark does (or a tenth of a side,
/// when that is less).
const SIDE_BUFFER: usize = 100;

/// Draws tried per pair before giving up: a map with almost no free space fails fast
/// instead of hanging.
const DRAWS_PER_PAIR: usize = 100_000;

/// One drawn start and goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Where the robot starts.
    pub start: Pose,
    /// Where it is to go.
    pub goal: Pose,
}

/// Why pairs could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "drew only {drawn} of {wanted} start/goal pairs in {tries} tries: the free space is too small or too narrow for pairs {MIN_SEPARATION} m apart"
)]
pub struct PairsError {
    /// Pairs wanted.
    pub wanted: usize,
    /// Pairs drawn before giving up.
    pub drawn: usize,
    /// Draws tried.
    pub tries: usize,
}

/// `n` start/goal pairs in `world` for a disk of `radius`, drawn with `seed`. On a map the
/// cells are the map's; in a room of shapes, a 5 cm grid over the room.
///
/// # Errors
/// [`PairsError`] when the draws run out.
pub fn draw(world: &World, radius: f64, n: usize, seed: u64) -> Result<Vec<Pair>, PairsError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (cell, cols, rows) = match world.map() {
        Some(m) => (m.grid().resolution(), m.grid().cols(), m.grid().rows()),
        None => {
            let cell = 0.05;
            let n = |l: f64| ((l / cell).floor() as usize).max(1);
            (cell, n(world.width()), n(world.height()))
        }
    };
    let buffer = SIDE_BUFFER.min(cols / 10).min(rows / 10);
    let [ox, oy] = world.origin();
    let tries = n.saturating_mul(DRAWS_PER_PAIR);
    let mut used = 0;
    let mut draw_one = |used: &mut usize| -> Option<Pose> {
        while *used < tries {
            *used += 1;
            let c = rng.random_range(buffer..cols - buffer);
            let r = rng.random_range(buffer..rows - buffer);
            let x = ox + (c as f64 + 0.5) * cell;
            let y = oy + (r as f64 + 0.5) * cell;
            let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            if world.clearance(x, y, radius) > 0.0 {
                return Some(Pose::new(x, y, theta));
            }
        }
        None
    };
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let (Some(start), Some(goal)) = (draw_one(&mut used), draw_one(&mut used)) else {
            return Err(PairsError {
                wanted: n,
                drawn: out.len(),
                tries,
            });
        };
        if start.distance(&goal) >= MIN_SEPARATION {
            out.push(Pair { start, goal });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_free_apart_and_reproducible() {
        let world = geometry::layouts::seed1();
        let a = draw(&world, 0.3, 20, 7).unwrap();
        assert_eq!(a, draw(&world, 0.3, 20, 7).unwrap());
        assert_ne!(a, draw(&world, 0.3, 20, 8).unwrap());
        for Pair { start: s, goal: g } in &a {
            assert!(s.distance(g) >= MIN_SEPARATION);
            assert!(world.is_free(s.x, s.y, 0.3) && world.is_free(g.x, g.y, 0.3));
        }
    }

    #[test]
    fn a_room_too_small_for_pairs_fails_fast() {
        let world = World::new(2.0, 2.0, vec![]).unwrap();
        let e = draw(&world, 0.3, 3, 1).unwrap_err();
        assert_eq!(e.drawn, 0);
    }
}
