//! Whether a point lies on what the map holds, exactly: the local layer marks only what
//! it does not, and the collision monitor lets the robot near what it does (the plans keep
//! clear of it and it stands still).
//!
//! The world's own distance on a map is a lower bound up to a cell below the truth:
//! good for proving a disk free, useless for this question on coarse cells, where a
//! point half a metre from every blocked cell may get a bound of zero. So the question is
//! asked of geometry's exact distance to the cells' squares.

use geometry::World;
use lidar::LidarConfig;

/// Whether a beam's end `range` metres from the robot lies on what `known` holds: within
/// the range's noise (3σ) and a layer cell of it (where in its cell a mark lies is not
/// known finer, and the odometry frame the point is in drifts from the map's), and
/// twice the pose's own spread there (`spread`: the position's and the heading's
/// standard deviations, when a localizer gives them; zero on odometry alone).
pub(crate) fn holds(
    known: &World,
    point: [f64; 2],
    range: f64,
    lidar: &LidarConfig,
    cell: f64,
    spread: [f64; 2],
) -> bool {
    let sigma = lidar.noise_abs.max(lidar.noise_rel * range);
    let pose = 2.0 * (spread[0] + range * spread[1]);
    within(known, point, 3.0 * sigma + cell + pose)
}

/// Whether (x, y) is within `tolerance` of a wall, a shape or a blocking map cell of
/// `world`, by [`World::exact_signed_distance`]; the world's lower bound, when it is
/// beyond the tolerance already, settles it without measuring cells.
pub(crate) fn within(world: &World, [x, y]: [f64; 2], tolerance: f64) -> bool {
    x.is_finite()
        && y.is_finite()
        && world.signed_distance(x, y) <= tolerance
        && world.exact_signed_distance(x, y) <= tolerance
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
