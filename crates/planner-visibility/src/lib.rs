//! A lower bound on the length of any collision-free path: the shortest path of a *point*
//! through C_free, found on a visibility graph.
//!
//! The C-obstacles are replaced by polygons *inscribed* in them (vertices on the grown
//! boundary), so the replaced free space contains the true one and every path in C_free
//! is also a path around the polygons: the shortest path around them is at most the true
//! shortest, and it ignores the robot's turning radius, which only makes paths longer.
//! Hence a lower bound, tight to the chord error of the polygons (≈ 4 mm at 32 vertices
//! per circle of 0.8 m). The walls become the room shrunk by the inflation.
//!
//! On the visibility graph (start, goal, polygon vertices; an edge wherever the segment
//! enters no polygon's interior and stays in the shrunk room) A* with the Euclidean
//! heuristic gives the shortest path. `diffbot bench` measures every planner's path
//! against it.
//!
//! ```
//! use geometry::World;
//! let room = World::new(10.0, 10.0, vec![]).unwrap();
//! let d = planner_visibility::shortest_point_path(&room, 0.3, [1.0, 1.0], [9.0, 9.0]).unwrap();
//! assert!((d - 8.0 * 2f64.sqrt()).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

mod grid;

pub use grid::{GRID_STRETCH, GridDistances, MOVES, StopAt, grid_lower_bound};

use ordered_float::OrderedFloat;

use geometry::World;

/// Vertices used for a rounded corner or a circle's full turn.
const ARC_VERTICES: usize = 32;

/// Length of the shortest path for a point from `start` to `goal` keeping `radius` from
/// every obstacle and wall, to within the inscribed-polygon error; `None` when none exists
/// (the ends are not in C_free or are separated).
pub fn shortest_point_path(
    world: &World,
    radius: f64,
    start: [f64; 2],
    goal: [f64; 2],
) -> Option<f64> {
    if world.clearance(start[0], start[1], radius) < -1e-9
        || world.clearance(goal[0], goal[1], radius) < -1e-9
    {
        return None;
    }
    let [ox, oy] = world.origin();
    let (lo, hi) = (
        [ox + radius, oy + radius],
        [ox + world.width() - radius, oy + world.height() - radius],
    );
    // Inscribed polygons: the grown outline's vertices lie on the C-obstacle boundary and
    // the C-obstacle is convex, so their convex hull lies inside it.
    let polygons: Vec<Vec<[f64; 2]>> = world
        .obstacles()
        .iter()
        .map(|o| o.outline(radius, ARC_VERTICES * 4))
        .collect();
    let inside_room = |p: [f64; 2]| {
        p[0] >= lo[0] - 1e-12
            && p[0] <= hi[0] + 1e-12
            && p[1] >= lo[1] - 1e-12
            && p[1] <= hi[1] + 1e-12
    };
    let mut nodes = vec![start, goal];
    for (i, poly) in polygons.iter().enumerate() {
        for &v in poly {
            // A vertex inside another polygon, or outside the room, is never on a shortest path.
            let hidden = polygons
                .iter()
                .enumerate()
                .any(|(j, q)| j != i && strictly_inside(q, v));
            if !hidden && inside_room(v) {
                nodes.push(v);
            }
        }
    }
    let visible =
        |a: [f64; 2], b: [f64; 2]| polygons.iter().all(|poly| !crosses_interior(poly, a, b));
    let n = nodes.len();
    let mut adjacency: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in (i + 1)..n {
            if visible(nodes[i], nodes[j]) {
                let d = (nodes[i][0] - nodes[j][0]).hypot(nodes[i][1] - nodes[j][1]);
                adjacency[i].push((j, d));
                adjacency[j].push((i, d));
            }
        }
    }
    let goal_pt = nodes[1];
    let h = |i: usize| OrderedFloat((nodes[i][0] - goal_pt[0]).hypot(nodes[i][1] - goal_pt[1]));
    let (_, cost) = search_astar::astar(
        &0usize,
        |&i| {
            adjacency[i]
                .iter()
                .map(|&(j, d)| (j, OrderedFloat(d)))
                .collect::<Vec<_>>()
        },
        |&i| h(i),
        |&i| i == 1,
    )?;
    Some(cost.0)
}

/// `p` is strictly inside the convex CCW polygon (not on its boundary).
fn strictly_inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = poly.len();
    (0..n).all(|k| {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) > 1e-9
    })
}

/// The segment a–b passes through the interior of the convex CCW polygon (touching its
/// boundary or running along an edge does not count). Cyrus–Beck clipping.
fn crosses_interior(poly: &[[f64; 2]], a: [f64; 2], b: [f64; 2]) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let n = poly.len();
    for k in 0..n {
        let (p, q) = (poly[k], poly[(k + 1) % n]);
        // Inside is to the left of p→q: cross(q − p, x − p) > 0.
        let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
        let num = ex * (a[1] - p[1]) - ey * (a[0] - p[0]);
        let den = ex * dy - ey * dx;
        let scale = ex.hypot(ey);
        if den.abs() < 1e-15 * scale {
            if num <= 1e-9 * scale {
                return false; // parallel, on or outside this edge's line
            }
            continue;
        }
        let t = -num / den;
        if den > 0.0 {
            t0 = t0.max(t);
        } else {
            t1 = t1.min(t);
        }
        if t1 - t0 <= 1e-9 {
            return false;
        }
    }
    // The clipped piece must reach a positive depth into the polygon, not graze it.
    let mid = [a[0] + dx * (t0 + t1) / 2.0, a[1] + dy * (t0 + t1) / 2.0];
    strictly_inside(poly, mid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::Obstacle;

    #[test]
    fn empty_room_is_the_straight_line() {
        let w = World::new(10.0, 10.0, vec![]).unwrap();
        let d = shortest_point_path(&w, 0.3, [1.0, 1.0], [9.0, 9.0]).unwrap();
        assert!((d - 8.0 * 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn around_a_disk_is_tangent_arc_tangent() {
        // A disk of grown radius R centred between the ends: the exact shortest path is
        // two tangents and an arc; the inscribed polygon gives slightly less, never more.
        let w = World::new(
            10.0,
            10.0,
            vec![Obstacle::cylinder([5.0, 5.0], 0.5).unwrap()],
        )
        .unwrap();
        let (r, big) = (0.3, 0.8);
        let d = shortest_point_path(&w, r, [2.0, 5.0], [8.0, 5.0]).unwrap();
        // Each end is 3 m from the centre: tangent length √(3² − R²), and the arc between
        // the tangent points spans π − 2 acos(R / 3).
        let half = 3.0f64;
        let tangent = (half * half - big * big).sqrt();
        let beta = (big / half).acos();
        let exact = 2.0 * tangent + big * (std::f64::consts::PI - 2.0 * beta);
        assert!(d <= exact + 1e-9, "{d} > {exact}");
        assert!(d > exact - 0.01, "{d} far below {exact}");
    }

    #[test]
    fn segment_interior_tests() {
        let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(crosses_interior(&sq, [-1.0, 0.5], [2.0, 0.5]));
        assert!(
            !crosses_interior(&sq, [-1.0, 1.0], [2.0, 1.0]),
            "along an edge"
        );
        assert!(
            !crosses_interior(&sq, [-1.0, 2.0], [0.0, 1.0]),
            "ends on a corner"
        );
        assert!(!crosses_interior(&sq, [2.0, 0.0], [3.0, 1.0]), "misses it");
        assert!(
            !crosses_interior(&sq, [1.0, 1.0], [2.0, 2.0]),
            "from a corner outwards"
        );
        assert!(!crosses_interior(&sq, [0.0, 1.0], [1.0, 2.0]));
        assert!(
            crosses_interior(&sq, [0.0, 0.0], [1.0, 1.0]),
            "the diagonal"
        );
    }
}
