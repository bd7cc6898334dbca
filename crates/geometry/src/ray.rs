//! Ray casts against the world, exact for every kind of obstacle: a lidar beam's range.
//!
//! - Walls: the ray's exit from the room rectangle, in closed form.
//! - Shapes: parry2d's ray casts, skipping shapes whose bounding circle the ray misses
//!   or reaches only beyond the nearest hit so far; among many, the index skips whole
//!   groups of them whose box the ray misses or reaches beyond it.
//! - A map: skipping ahead by the distance bound while it is large, then an exact grid
//!   traversal (Amanatides and Woo), one cell boundary at a time, to the first blocked
//!   cell; the range is where the ray enters it.
//!
//! A ray that starts inside anything has range 0.

use parry2d_f64::math::Vector;
use parry2d_f64::query::{Ray, RayCast};

use crate::grid::GridObstacles;
use crate::{Obstacle, Shape, World};

impl World {
    /// The distance from `origin` along `angle` to the first obstacle, map cell or wall,
    /// if it is within `max_range`.
    pub fn ray_cast(&self, origin: [f64; 2], angle: f64, max_range: f64) -> Option<f64> {
        self.ray_cast_along(origin, [angle.cos(), angle.sin()], max_range)
    }

    /// [`World::ray_cast_along`] at time `t`: the walkers where they are then, too.
    pub fn ray_cast_at(
        &self,
        origin: [f64; 2],
        dir: [f64; 2],
        max_range: f64,
        t: f64,
    ) -> Option<f64> {
        let mut best = self.ray_cast_along(origin, dir, max_range);
        for w in self.walkers() {
            if let Some(h) = w.ray_cast(origin, dir, best.unwrap_or(max_range), t) {
                best = Some(best.map_or(h, |b| b.min(h)));
            }
        }
        best
    }

    /// [`World::ray_cast`] along the unit vector `dir` (a lidar turns its beams' table of
    /// directions once per scan instead of taking 360 sines and cosines).
    pub fn ray_cast_along(&self, origin: [f64; 2], dir: [f64; 2], max_range: f64) -> Option<f64> {
        if !(origin[0].is_finite() && origin[1].is_finite() && max_range >= 0.0) {
            return None;
        }
        let mut best = self.wall_exit(origin, dir).filter(|&t| t <= max_range);
        let reach = |best: Option<f64>| best.unwrap_or(max_range);
        if let Some(t) = self
            .map()
            .and_then(|m| grid_cast(m, origin, dir, reach(best)))
        {
            best = Some(best.map_or(t, |b| b.min(t)));
        }
        let obstacles = self.obstacles();
        if obstacles.len() >= crate::INDEXED_FROM && dir[0].is_finite() && dir[1].is_finite() {
            return self
                .index
                .first_hit(origin, dir, max_range, best, |i, reach| {
                    shape_cast(&obstacles[i], origin, dir, reach)
                });
        }
        for o in obstacles {
            if let Some(t) = shape_cast(o, origin, dir, reach(best)) {
                best = Some(best.map_or(t, |b| b.min(t)));
            }
        }
        best
    }

    /// Where a ray from `origin` leaves the room (0 when it starts outside).
    fn wall_exit(&self, origin: [f64; 2], dir: [f64; 2]) -> Option<f64> {
        if !self.contains(origin[0], origin[1]) {
            return Some(0.0);
        }
        let [ox, oy] = self.origin();
        let lo = [ox, oy];
        let hi = [ox + self.width(), oy + self.height()];
        let mut t = f64::INFINITY;
        for k in 0..2 {
            if dir[k] > 0.0 {
                t = t.min((hi[k] - origin[k]) / dir[k]);
            } else if dir[k] < 0.0 {
                t = t.min((lo[k] - origin[k]) / dir[k]);
            }
        }
        t.is_finite().then_some(t.max(0.0))
    }
}

fn shape_cast(o: &Obstacle, origin: [f64; 2], dir: [f64; 2], max: f64) -> Option<f64> {
    // The bounding circle first: a ray that misses it, or meets it beyond `max`, misses.
    let ([cx, cy], r) = o.bound;
    let (px, py) = (cx - origin[0], cy - origin[1]);
    let along = px * dir[0] + py * dir[1];
    let across2 = px * px + py * py - along * along;
    let inside = px * px + py * py <= r * r;
    if !inside && (along < 0.0 || across2 > r * r || along - r > max) {
        return None;
    }
    let ray = Ray::new(
        Vector::new(origin[0], origin[1]),
        Vector::new(dir[0], dir[1]),
    );
    match &o.shape {
        Shape::Ball(s) => s.cast_ray(&o.pose, &ray, max, true),
        Shape::Cuboid(s) => s.cast_ray(&o.pose, &ray, max, true),
        Shape::Polygon(s) => s.cast_ray(&o.pose, &ray, max, true),
    }
}

/// The first blocked cell along the ray within `max`: the range at which the ray enters
/// it. Far from everything the ray skips ahead by the distance bound (no square lies
/// nearer than it, so the skipped stretch is free); within two cells it steps from cell
/// boundary to cell boundary, exactly.
fn grid_cast(m: &GridObstacles, origin: [f64; 2], dir: [f64; 2], max: f64) -> Option<f64> {
    let near = 2.0 * m.grid().resolution();
    let mut t = 0.0;
    while t <= max {
        let p = [origin[0] + t * dir[0], origin[1] + t * dir[1]];
        let d = m.rough_distance(p[0], p[1]);
        // Near something, off the grid (where the bound is through the nearest cell) or
        // NaN: cell by cell from here.
        if d.is_nan() || d <= near || m.grid().locate(p[0], p[1]).is_none() {
            return traverse(m, p, dir, max - t).map(|r| t + r);
        }
        t += d;
    }
    None
}

/// [`grid_cast`]'s exact part: cell boundary to cell boundary (Amanatides and Woo).
fn traverse(m: &GridObstacles, origin: [f64; 2], dir: [f64; 2], max: f64) -> Option<f64> {
    let g = m.grid();
    let s = g.resolution();
    let [ox, oy] = g.origin();
    let (cols, rows) = (g.cols() as i64, g.rows() as i64);
    let u = [(origin[0] - ox) / s, (origin[1] - oy) / s];
    let mut cell = [u[0].floor() as i64, u[1].floor() as i64];
    let step = [dir[0].signum() as i64, dir[1].signum() as i64];
    // Ranges (m) at which the ray crosses the next vertical and horizontal cell boundary,
    // and how far apart successive crossings are.
    let mut next = [0.0; 2];
    let mut delta = [f64::INFINITY; 2];
    for k in 0..2 {
        if dir[k] != 0.0 {
            let boundary = if dir[k] > 0.0 {
                cell[k] as f64 + 1.0
            } else {
                cell[k] as f64
            };
            next[k] = (boundary - u[k]) * s / dir[k];
            delta[k] = s / dir[k].abs();
        } else {
            next[k] = f64::INFINITY;
        }
    }
    let mut t = 0.0;
    loop {
        let on = cell[0] >= 0 && cell[1] >= 0 && cell[0] < cols && cell[1] < rows;
        if on && m.blocks(cell[0] as usize, cell[1] as usize) {
            return Some(t);
        }
        let k = usize::from(next[1] < next[0]);
        t = next[k];
        if t > max || !t.is_finite() {
            return None;
        }
        // Off the grid and heading away from it: nothing more to meet.
        if !on && leaving(cell[k], step[k], if k == 0 { cols } else { rows }) {
            return None;
        }
        cell[k] += step[k];
        next[k] += delta[k];
    }
}

fn leaving(c: i64, step: i64, n: i64) -> bool {
    (c < 0 && step <= 0) || (c >= n && step >= 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Cell, OccupancyGrid};
    use proptest::prelude::*;

    /// Brute force: the slab entry of the ray into every blocked square, the smallest.
    fn brute_grid(m: &GridObstacles, origin: [f64; 2], angle: f64) -> Option<f64> {
        let g = m.grid();
        let (dir, s) = ([angle.cos(), angle.sin()], g.resolution());
        let mut best: Option<f64> = None;
        for r in 0..g.rows() {
            for c in 0..g.cols() {
                if !m.blocks(c, r) {
                    continue;
                }
                let lo = [g.origin()[0] + c as f64 * s, g.origin()[1] + r as f64 * s];
                let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
                for k in 0..2 {
                    if dir[k] == 0.0 {
                        if origin[k] < lo[k] || origin[k] > lo[k] + s {
                            t1 = -1.0;
                        }
                    } else {
                        let a = (lo[k] - origin[k]) / dir[k];
                        let b = (lo[k] + s - origin[k]) / dir[k];
                        t0 = t0.max(a.min(b));
                        t1 = t1.min(a.max(b));
                    }
                }
                if t0 <= t1 {
                    best = Some(best.map_or(t0, |b| b.min(t0)));
                }
            }
        }
        best
    }

    fn random_map() -> impl Strategy<Value = (OccupancyGrid, [f64; 2], f64)> {
        prop_oneof![
            (2usize..30, 2usize..30, 0.0f64..0.3),
            (100usize..200, 100usize..200, 0.0f64..0.003)
        ]
        .prop_flat_map(|(cols, rows, density)| {
            (
                Just((cols, rows)),
                proptest::collection::vec(proptest::bool::weighted(density), cols * rows),
                0.0f64..1.0,
                0.0f64..1.0,
                -3.2f64..3.2,
            )
        })
        .prop_map(|((cols, rows), occ, fx, fy, a)| {
            let cells = occ
                .into_iter()
                .map(|o| if o { Cell::Occupied } else { Cell::Free })
                .collect();
            let g = OccupancyGrid::new(cols, rows, 0.05, [1.0, -2.0], cells).unwrap();
            let o = [
                1.0 + fx * cols as f64 * 0.05,
                -2.0 + fy * rows as f64 * 0.05,
            ];
            (g, o, a)
        })
    }

    #[test]
    fn walls_and_a_cylinder_in_closed_form() {
        let w = World::new(
            10.0,
            4.0,
            vec![Obstacle::cylinder([5.0, 2.0], 1.0).unwrap()],
        )
        .unwrap();
        assert!((w.ray_cast([1.0, 2.0], 0.0, 10.0).unwrap() - 3.0).abs() < 1e-12);
        assert!(
            (w.ray_cast([1.0, 1.0], std::f64::consts::FRAC_PI_2, 10.0)
                .unwrap()
                - 3.0)
                .abs()
                < 1e-12
        );
        assert_eq!(
            w.ray_cast([1.0, 1.0], std::f64::consts::FRAC_PI_2, 2.0),
            None
        );
        assert_eq!(w.ray_cast([5.0, 2.0], 1.0, 2.0), Some(0.0));
    }

    proptest! {
        /// Among random shapes the cast stops exactly on a surface, and nothing is
        /// entered before it: sampled points on the way are outside everything.
        #[test]
        fn shape_casts_stop_on_the_first_surface(
            shapes in proptest::collection::vec((0.5f64..9.5, 0.5f64..9.5, 0.1f64..1.5, 0.1f64..1.5, -3.2f64..3.2, 0u8..3), 0..12),
            x in 0.0f64..10.0, y in 0.0f64..10.0, angle in -3.2f64..3.2, max in 0.0f64..15.0,
        ) {
            let obstacles: Vec<Obstacle> = shapes.iter().map(|&s| crate::tests::shape(s)).collect();
            let world = World::new(10.0, 10.0, obstacles).unwrap();
            let start = world.signed_distance(x, y);
            let at = |t: f64| world.signed_distance(x + t * angle.cos(), y + t * angle.sin());
            match world.ray_cast([x, y], angle, max) {
                Some(t) => {
                    prop_assert!(t <= max);
                    // On a surface: not outside by more than rounding (a point a hair inside
                    // a polygon may report a deep distance, which is only conservative).
                    prop_assert!(start <= 1e-9 || at(t) < 1e-7, "hit at {t} is {} from a surface", at(t));
                    for k in 0..200 {
                        let s = t * f64::from(k) / 200.0;
                        prop_assert!(start <= 0.0 || at(s) > -1e-9, "entered something at {s} < {t}");
                    }
                }
                None => {
                    for k in 0..=200 {
                        prop_assert!(at(max * f64::from(k) / 200.0) > -1e-9);
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// Through the index, a cast hits exactly where casting at every shape in order
        /// (the code before the index) does.
        #[test]
        fn indexed_casts_are_the_scan(
            shapes in crate::index::tests::crowd(),
            rays in proptest::collection::vec((crate::index::tests::point(), -3.2f64..3.2, 0.0f64..30.0), 1..20),
        ) {
            let world = World::new(20.0, 20.0, shapes).unwrap();
            for ((x, y), angle, max) in rays {
                let (origin, dir) = ([x, y], [angle.cos(), angle.sin()]);
                let reach = |b: Option<f64>| b.unwrap_or(max);
                let mut want = world.wall_exit(origin, dir).filter(|&t| t <= max);
                for o in world.obstacles() {
                    if let Some(t) = shape_cast(o, origin, dir, reach(want)) {
                        want = Some(want.map_or(t, |b| b.min(t)));
                    }
                }
                let got = world.ray_cast_along(origin, dir, max);
                prop_assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "from ({}, {}) at {}", x, y, angle);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1500))]
        /// The traversal finds exactly the first blocked square a brute-force slab test
        /// over every square finds (or, first, the room's edge).
        #[test]
        fn grid_casts_match_brute_force((g, origin, angle) in random_map(), max in 0.0f64..8.0) {
            let m = GridObstacles::new(g.clone(), false);
            let world = World::on_map(GridObstacles::new(g, false), vec![]);
            let got = world.ray_cast(origin, angle, max);
            let wall = world.wall_exit(origin, [angle.cos(), angle.sin()]);
            let want = [brute_grid(&m, origin, angle), wall]
                .into_iter()
                .flatten()
                .fold(None, |b: Option<f64>, t| Some(b.map_or(t, |b| b.min(t))))
                .filter(|&t| t <= max);
            match (got, want) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-9, "{a} vs {b}"),
                (a, b) => prop_assert_eq!(a, b),
            }
        }
    }
}
