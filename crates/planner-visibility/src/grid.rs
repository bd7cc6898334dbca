//! Grid distances through C_free: the lattice's heuristic and, on maps, a lower bound on
//! the length of any path.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use geometry::World;
use ordered_float::OrderedFloat;

/// The 16 moves of the grid heuristic: king's and knight's moves. Their directions are at
/// most atan(1/2) = 26.57° apart, so a grid path overstates a curve by at most
/// 1 / cos(13.28°) = 1.0275.
pub const MOVES: [(i32, i32); 16] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
    (2, 1),
    (2, -1),
    (-2, 1),
    (-2, -1),
    (1, 2),
    (1, -2),
    (-1, 2),
    (-1, -2),
];
/// The most a 16-connected grid path overstates the length of a curve it follows.
pub const GRID_STRETCH: f64 = 1.0275;

/// Dijkstra from `goal` over the 16-connected points `origin + (i, j)·cell` of an
/// `nx × ny` grid, each standing for the square of side `cell` around it; a square is
/// blocked only when even its farthest corner is inside a C-obstacle of `radius`, so every
/// free point's square is open. Distances (m) per point, row by row; 0 where the goal is
/// unreachable (no information, which keeps it a lower bound). `None` once `keep_going`
/// says stop (it is asked row by row and every 65 536 pops).
pub fn grid_distances(
    world: &World,
    radius: f64,
    cell: f64,
    goal: [f64; 2],
    (nx, ny): (i32, i32),
    keep_going: &mut dyn FnMut() -> bool,
) -> Option<Vec<f64>> {
    // On a map the distance is a lower bound up to `distance_slack` below the truth; a
    // square with a free point must never be called blocked.
    let half_diag = cell * std::f64::consts::SQRT_2 / 2.0 + world.distance_slack();
    let [ox, oy] = world.origin();
    // A large room has millions of cells: the clock is checked row by row.
    let mut open = Vec::with_capacity((nx * ny) as usize);
    for j in 0..ny {
        if !keep_going() {
            return None;
        }
        open.extend((0..nx).map(|i| {
            let (x, y) = (ox + i as f64 * cell, oy + j as f64 * cell);
            world.clearance(x, y, radius) > -half_diag
        }));
    }
    let mut dist = vec![f64::INFINITY; (nx * ny) as usize];
    let gi = (((goal[0] - ox) / cell).round() as i32).clamp(0, nx - 1);
    let gj = (((goal[1] - oy) / cell).round() as i32).clamp(0, ny - 1);
    let g = (gj * nx + gi) as usize;
    dist[g] = 0.0;
    let mut heap = BinaryHeap::from([(Reverse(OrderedFloat(0.0)), g)]);
    let mut popped = 0usize;
    while let Some((Reverse(OrderedFloat(d)), k)) = heap.pop() {
        popped += 1;
        if popped.is_multiple_of(1 << 16) {
            if !keep_going() {
            return None;
        }
        }
        if d > dist[k] {
            continue;
        }
        let (i, j) = (k as i32 % nx, k as i32 / nx);
        for (di, dj) in MOVES {
            let (a, b) = (i + di, j + dj);
            if a < 0 || b < 0 || a >= nx || b >= ny {
                continue;
            }
            let m = (b * nx + a) as usize;
            if !open[m] {
                continue;
            }
            // A knight's move crosses two cells between its ends; both must be open.
            if di.abs() + dj.abs() == 3 {
                let (mi, mj) = (i + di / 2, j + dj / 2);
                let (ni, nj) = (i + di - di / 2, j + dj - dj / 2);
                let (c1, c2) = ((mj * nx + mi) as usize, (nj * nx + ni) as usize);
                if !open[c1] || !open[c2] {
                    continue;
                }
            }
            let step = cell * f64::from(di * di + dj * dj).sqrt();
            if d + step < dist[m] {
                dist[m] = d + step;
                heap.push((Reverse(OrderedFloat(d + step)), m));
            }
        }
    }
    // The goal's own cell may be unreachable from blocked neighbours; treat unknown as 0
    // (no information) rather than infinity, which would not be a lower bound.
    Some(dist
        .iter()
        .map(|&d| if d.is_finite() { d } else { 0.0 })
        .collect())
}


/// Points of the grid [`grid_lower_bound`] searches, at most: a 100 m map gets 20 cm cells.
const BOUND_POINTS: f64 = 250_000.0;

/// A lower bound (m) on the length of any path of a disk of `radius` from `start` to
/// `goal`: the 16-connected grid distance through the squares that may hold a free point,
/// shrunk by [`GRID_STRETCH`] (the most a grid path overstates a curve) and by two square
/// diagonals (the ends are off the grid points), and never below the straight line.
/// `None` when the grid finds no way at all.
pub fn grid_lower_bound(world: &World, radius: f64, start: [f64; 2], goal: [f64; 2]) -> Option<f64> {
    let area = world.width() * world.height();
    let fine = world.map().map_or(0.05, |m| m.grid().resolution());
    let cell = fine.max((area / BOUND_POINTS).sqrt());
    let nx = (world.width() / cell).floor() as i32 + 1;
    let ny = (world.height() / cell).floor() as i32 + 1;
    let dist = grid_distances(world, radius, cell, goal, (nx, ny), &mut || true)?;
    let [ox, oy] = world.origin();
    let i = (((start[0] - ox) / cell).round() as i32).clamp(0, nx - 1);
    let j = (((start[1] - oy) / cell).round() as i32).clamp(0, ny - 1);
    let straight = (goal[0] - start[0]).hypot(goal[1] - start[1]);
    let d = dist[(j * nx + i) as usize];
    if d == 0.0 && straight > 2.0 * std::f64::consts::SQRT_2 * cell {
        // The goal's point was never reached from here: no grid way, so no path.
        return None;
    }
    Some((d / GRID_STRETCH - 2.0 * std::f64::consts::SQRT_2 * cell).max(straight))
}
