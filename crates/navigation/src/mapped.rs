//! Whether a point lies on what the map holds, exactly: the local layer marks only what
//! it does not, and the collision monitor lets the robot near what it does (the plans keep
//! clear of it and it stands still).
//!
//! The world's own distance on a map is a lower bound up to a cell below the truth:
//! good for proving a disk free, useless for this question on coarse cells, where a
//! point half a metre from every blocked cell may get a bound of zero. So the blocked
//! cells near the point are measured one by one.

use geometry::World;
use lidar::LidarConfig;

/// At most this many cells are measured for one point; beyond, the point is called off
/// the map (the cautious answer for both the layer and the monitor).
const MAX_CELLS: usize = 4096;

/// Whether a beam's end `range` metres from the robot lies on what `known` holds: within
/// the range's noise (3σ) and a layer cell of it (where in its cell a mark lies is not
/// known finer, and the odometry frame the point is in drifts from the map's).
pub(crate) fn holds(
    known: &World,
    point: [f64; 2],
    range: f64,
    lidar: &LidarConfig,
    cell: f64,
) -> bool {
    let sigma = lidar.noise_abs.max(lidar.noise_rel * range);
    within(known, point, 3.0 * sigma + cell)
}

/// Whether (x, y) is within `tolerance` of a wall, a shape or a blocking map cell of
/// `world`.
pub(crate) fn within(world: &World, [x, y]: [f64; 2], tolerance: f64) -> bool {
    if !(x.is_finite() && y.is_finite()) {
        return false;
    }
    if world.wall_distance(x, y) <= tolerance
        || world
            .obstacles()
            .iter()
            .any(|o| o.signed_distance(x, y) <= tolerance)
    {
        return true;
    }
    let Some(map) = world.map() else {
        return false;
    };
    // A lower bound beyond the tolerance settles it; so does a cell corner near enough.
    if map.distance(x, y) > tolerance {
        return false;
    }
    let g = map.grid();
    let (s, [ox, oy]) = (g.resolution(), g.origin());
    let (u, w) = ((x - ox) / s, (y - oy) / s);
    let (ci, cj) = (u.round(), w.round());
    if (0.0..=g.cols() as f64).contains(&ci) && (0.0..=g.rows() as f64).contains(&cj) {
        let corner = map.vertex_distance(ci as usize, cj as usize);
        if corner + (u - ci).hypot(w - cj) * s <= tolerance {
            return true;
        }
    }
    let span = |lo: f64, hi: f64, n: usize| -> Option<(usize, usize)> {
        let (a, b) = ((lo / s).floor(), (hi / s).floor());
        (b >= 0.0 && a < n as f64).then(|| (a.max(0.0) as usize, (b as usize).min(n - 1)))
    };
    let (Some((c0, c1)), Some((r0, r1))) = (
        span(x - ox - tolerance, x - ox + tolerance, g.cols()),
        span(y - oy - tolerance, y - oy + tolerance, g.rows()),
    ) else {
        return false;
    };
    if (c1 - c0 + 1).saturating_mul(r1 - r0 + 1) > MAX_CELLS {
        return false;
    }
    (r0..=r1).any(|r| {
        (c0..=c1).any(|c| {
            if !map.blocks(c, r) {
                return false;
            }
            let (x0, y0) = (ox + c as f64 * s, oy + r as f64 * s);
            let dx = (x0 - x).max(x - x0 - s).max(0.0);
            let dy = (y0 - y).max(y - y0 - s).max(0.0);
            dx.hypot(dy) <= tolerance
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::{Cell, GridObstacles, OccupancyGrid};
    use proptest::prelude::*;

    /// A `n × n` map of `s` m cells with the cells `blocked` (column, row) occupied.
    fn map(n: usize, s: f64, blocked: &[(usize, usize)]) -> World {
        let mut cells = vec![Cell::Free; n * n];
        for &(c, r) in blocked {
            cells[r * n + c] = Cell::Occupied;
        }
        let grid = OccupancyGrid::new(n, n, s, [0.0, 0.0], cells).unwrap();
        World::on_map(GridObstacles::new(grid, false), vec![])
    }

    #[test]
    fn a_point_a_metre_from_a_coarse_cell_is_a_metre_from_it() {
        // One 1 m cell at [4, 5]²: here its lower bound is a quarter metre short.
        let world = map(10, 1.0, &[(4, 4)]);
        assert!(world.signed_distance(3.0, 4.25) < 0.8);
        assert!(!within(&world, [3.0, 4.25], 0.9));
        assert!(within(&world, [3.0, 4.25], 1.0));
        assert!(within(&world, [5.05, 4.5], 0.1));
        assert!(within(&world, [5.0, 5.0], 0.0));
    }

    proptest! {
        /// Against brute force over every blocked cell and the room's walls.
        #[test]
        fn agrees_with_brute_force(
            s in 0.05f64..1.0,
            blocked in proptest::collection::vec((0usize..12, 0usize..12), 0..20),
            x in -0.5f64..1.0,
            y in -0.5f64..1.0,
            tolerance in 0.0f64..0.3,
        ) {
            let world = map(12, s, &blocked);
            let (x, y) = (x * 12.0 * s, y * 12.0 * s);
            let wall = world.wall_distance(x, y);
            let cells = blocked.iter().map(|&(c, r)| {
                let (x0, y0) = (c as f64 * s, r as f64 * s);
                let dx = (x0 - x).max(x - x0 - s).max(0.0);
                let dy = (y0 - y).max(y - y0 - s).max(0.0);
                dx.hypot(dy)
            });
            let d = cells.fold(wall, f64::min);
            // Off by a rounding error at the edge at most.
            if (d - tolerance).abs() > 1e-9 {
                prop_assert_eq!(within(&world, [x, y], tolerance), d <= tolerance);
            }
        }
    }
}
