//! Exact distances to a map's blocked squares, for the simulator's contact truth.
//!
//! [`GridObstacles::distance`] is a lower bound, up to ~0.7 cell short between lattice
//! points: right for planners (it never calls an overlapping disk free), wrong for judging
//! whether a robot *did* touch something. The exact distance here brackets the truth
//! between that bound `b` and an upper bound `U` from the lattice (`D(v) + |p − v|` at a
//! lattice vertex v, the triangle inequality), so only squares in the annulus `b ≤ d ≤ U`
//! can be nearest: per column, two short runs of rows, not the whole disk. Planners keep
//! the conservative queries; worlds without a map answer exactly as before.

use model::{Command, Pose};

use crate::{CONTACT_EPS, GridObstacles, World};

/// Widens the annulus past rounding in the bounds (m): far below a cell, far above the
/// error of a few float operations at map scale.
const SLACK: f64 = 1e-9;

impl GridObstacles {
    /// The exact Euclidean distance (m) from (x, y) to the nearest blocking square: 0 on
    /// or inside one, infinite when nothing blocks, NaN for a point that is not finite.
    pub fn exact_distance(&self, x: f64, y: f64) -> f64 {
        let bound = self.distance(x, y);
        if bound.is_nan() || bound == f64::INFINITY {
            return bound;
        }
        let g = self.grid();
        if g.locate(x, y).is_some_and(|(c, r)| self.blocks(c, r)) {
            return 0.0;
        }
        let inner = (bound - SLACK).max(0.0);
        let outer = self.upper_distance(x, y) + SLACK;
        let (s, [ox, oy]) = (g.resolution(), g.origin());
        let Some((c0, c1)) = span(x - ox - outer, x - ox + outer, s, g.cols()) else {
            return f64::INFINITY;
        };
        let mut best = f64::INFINITY;
        for c in c0..=c1 {
            let x0 = ox + c as f64 * s;
            let dx = (x0 - x).max(x - x0 - s).max(0.0);
            if dx > outer {
                continue;
            }
            let reach = (outer * outer - dx * dx).sqrt();
            // Squares nearer than the lower bound cannot block: skip the rows wholly
            // inside the inner disk's chord.
            let hole = (inner * inner - dx * dx).max(0.0).sqrt();
            let Some((r0, r1)) = span(y - oy - reach, y - oy + reach, s, g.rows()) else {
                continue;
            };
            let skip_lo = ((y - oy - hole) / s).floor() + 1.0;
            let skip_hi = ((y - oy + hole) / s).floor() - 1.0;
            for r in r0..=r1 {
                let rf = r as f64;
                if hole > 0.0 && rf >= skip_lo && rf <= skip_hi {
                    continue;
                }
                if self.blocks(c, r) {
                    let y0 = oy + rf * s;
                    let dy = (y0 - y).max(y - y0 - s).max(0.0);
                    best = best.min(dx.hypot(dy));
                }
            }
        }
        best
    }

    /// An upper bound (m) on the distance from (x, y) to the nearest blocking square:
    /// the best of the four half-cell lattice points around it (clamped to the grid).
    fn upper_distance(&self, x: f64, y: f64) -> f64 {
        let g = self.grid();
        let half = 0.5 * g.resolution();
        let u = ((x - g.origin()[0]) / half).max(0.0);
        let w = ((y - g.origin()[1]) / half).max(0.0);
        let fi = (u as usize).min(2 * g.cols() - 1);
        let fj = (w as usize).min(2 * g.rows() - 1);
        let mut best = f64::INFINITY;
        for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let vx = g.origin()[0] + (fi + di) as f64 * half;
            let vy = g.origin()[1] + (fj + dj) as f64 * half;
            best = best.min(self.vertex(fi + di, fj + dj) + (x - vx).hypot(y - vy));
        }
        best
    }
}

/// The cells `[a, b]` of `n` of side `s` meeting `[lo, hi]` (relative to the origin);
/// `None` when none does.
fn span(lo: f64, hi: f64, s: f64, n: usize) -> Option<(usize, usize)> {
    let (a, b) = ((lo / s).floor(), (hi / s).floor());
    (b >= 0.0 && a < n as f64).then(|| (a.max(0.0) as usize, (b.min((n - 1) as f64)) as usize))
}

impl World {
    /// [`World::signed_distance`] with the map's blocked squares measured exactly
    /// ([`GridObstacles::exact_distance`]: 0 inside one) instead of bounded; the same
    /// query, bit for bit, in a world without a map. For judging contact, not planning.
    pub fn exact_signed_distance(&self, x: f64, y: f64) -> f64 {
        let Some(m) = &self.map else {
            return self.signed_distance(x, y);
        };
        let d = self.wall_distance(x, y).min(m.exact_distance(x, y));
        if self.indexed(x, y) {
            return self.index.min_distance(&self.obstacles, x, y, d);
        }
        self.obstacles
            .iter()
            .fold(d, |d, o| d.min(o.signed_distance(x, y)))
    }

    /// [`World::clearance`] measured exactly on a map ([`World::exact_signed_distance`]).
    pub fn exact_clearance(&self, x: f64, y: f64, radius: f64) -> f64 {
        self.exact_signed_distance(x, y) - radius
    }

    /// [`World::first_contact`] with contact judged by the exact distance: where the
    /// conservative bound says the disk is within [`CONTACT_EPS`], the exact clearance
    /// confirms it, and if it is free the advancement steps by the exact clearance. The
    /// same query in a world without a map.
    pub fn first_contact_exact(
        &self,
        pose: Pose,
        command: Command,
        dt: f64,
        radius: f64,
    ) -> Option<f64> {
        if self.map.is_none() {
            return self.first_contact(pose, command, dt, radius);
        }
        crate::advance(pose, command, dt, |p| {
            let c = self.clearance(p.x, p.y, radius);
            if c.is_nan() || c < CONTACT_EPS {
                // Still NaN for a pose that is not finite: that counts as contact.
                self.exact_clearance(p.x, p.y, radius)
            } else {
                c
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::{Cell, GridObstacles, OccupancyGrid, World};
    use model::{Command, Pose};
    use proptest::prelude::*;

    /// The distance from (x, y) to the nearest blocking square, by trying every one.
    fn brute(o: &GridObstacles, x: f64, y: f64) -> f64 {
        let g = o.grid();
        let (s, [ox, oy]) = (g.resolution(), g.origin());
        let mut best = f64::INFINITY;
        for r in 0..g.rows() {
            for c in 0..g.cols() {
                if o.blocks(c, r) {
                    let (x0, y0) = (ox + c as f64 * s, oy + r as f64 * s);
                    let dx = (x0 - x).max(x - x0 - s).max(0.0);
                    let dy = (y0 - y).max(y - y0 - s).max(0.0);
                    best = best.min(dx.hypot(dy));
                }
            }
        }
        best
    }

    /// Small grids of coarse cells (0.2–1.0 m), some unknown, and points up to a metre
    /// off them.
    fn coarse() -> impl Strategy<Value = (GridObstacles, f64, f64)> {
        (
            1usize..12,
            1usize..12,
            0.0f64..0.5,
            0.2f64..1.0,
            any::<bool>(),
        )
            .prop_flat_map(|(cols, rows, density, s, unknown_free)| {
                (
                    Just((cols, rows, s, unknown_free)),
                    proptest::collection::vec(
                        (proptest::bool::weighted(density), any::<bool>()),
                        cols * rows,
                    ),
                    -1.0f64..1.0,
                    -1.0f64..1.0,
                    0.0f64..1.0,
                    0.0f64..1.0,
                )
            })
            .prop_map(|((cols, rows, s, unknown_free), cells, ox, oy, fx, fy)| {
                let cells = cells
                    .into_iter()
                    .map(|(b, occ)| match (b, occ) {
                        (false, _) => Cell::Free,
                        (true, true) => Cell::Occupied,
                        (true, false) => Cell::Unknown,
                    })
                    .collect();
                let g = OccupancyGrid::new(cols, rows, s, [ox, oy], cells).unwrap();
                let x = ox - 1.0 + fx * (cols as f64 * s + 2.0);
                let y = oy - 1.0 + fy * (rows as f64 * s + 2.0);
                (GridObstacles::new(g, unknown_free), x, y)
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]
        /// The exact query is the minimum over every blocking square, and the bound
        /// planners use never exceeds it.
        #[test]
        fn exact_distance_is_the_brute_force_minimum((o, x, y) in coarse()) {
            let truth = brute(&o, x, y);
            let exact = o.exact_distance(x, y);
            if truth.is_infinite() {
                prop_assert!(exact.is_infinite());
            } else {
                prop_assert!((exact - truth).abs() <= 1e-12, "exact {exact}, truth {truth}");
            }
            prop_assert!(o.distance(x, y) <= exact + 1e-12);
        }

        /// Lattice vertices and cell edges, where the bound is already exact and rounding
        /// sits on the annulus' edges.
        #[test]
        fn exact_distance_on_the_lattice((o, _, _) in coarse(), i in 0usize..30, j in 0usize..30) {
            let g = o.grid();
            let half = 0.5 * g.resolution();
            let (x, y) = (g.origin()[0] + i as f64 * half, g.origin()[1] + j as f64 * half);
            let truth = brute(&o, x, y);
            let exact = o.exact_distance(x, y);
            prop_assert!(exact == truth || (exact - truth).abs() <= 1e-12, "{exact} vs {truth}");
        }
    }

    #[test]
    fn a_world_without_a_map_answers_as_before() {
        let w = World::new(
            4.0,
            3.0,
            vec![crate::Obstacle::cylinder([2.0, 1.5], 0.4).unwrap()],
        )
        .unwrap();
        for (x, y) in [(0.1, 0.2), (1.3, 1.5), (2.0, 1.5), (3.9, 2.9), (-1.0, 5.0)] {
            assert_eq!(
                w.exact_signed_distance(x, y).to_bits(),
                w.signed_distance(x, y).to_bits()
            );
        }
        let (p, c) = (Pose::new(0.5, 1.5, 0.0), Command::new(0.3, 0.1));
        assert_eq!(
            w.first_contact_exact(p, c, 5.0, 0.3),
            w.first_contact(p, c, 5.0, 0.3)
        );
        let nan = (
            w.exact_signed_distance(f64::NAN, 1.0),
            w.signed_distance(f64::NAN, 1.0),
        );
        assert_eq!(nan.0.to_bits(), nan.1.to_bits());
    }

    #[test]
    fn a_drive_parallel_to_a_coarse_wall_is_free_exactly() {
        // 1 m cells, a wall along row 0 (y ∈ [0, 1]); the disk's rim runs 0.1 m above it.
        let mut cells = vec![Cell::Free; 10 * 5];
        cells[..10].fill(Cell::Occupied);
        let g = OccupancyGrid::new(10, 5, 1.0, [0.0, 0.0], cells).unwrap();
        let w = World::on_map(GridObstacles::new(g, false), vec![]);
        let (p, c) = (Pose::new(2.0, 1.4, 0.0), Command::new(0.5, 0.0));
        assert!(
            w.first_contact(p, c, 10.0, 0.3).is_some(),
            "the bound alone calls it contact"
        );
        assert_eq!(w.first_contact_exact(p, c, 10.0, 0.3), None);
        assert!((w.exact_clearance(4.25, 1.4, 0.3) - 0.1).abs() < 1e-12);
        // Driving into the wall is still caught, where the rim meets it.
        let down = Pose::new(5.0, 2.5, -std::f64::consts::FRAC_PI_2);
        let t = w.first_contact_exact(down, c, 10.0, 0.3).unwrap();
        assert!((2.5 - 0.5 * t - 1.3).abs() < 1e-6, "{t}");
    }
}
