//! The world a robot moves in: a rectangular room `[0, width] × [0, height]` with walls on
//! all four sides, and obstacles (cylinders, yawed boxes, convex polygons) held as parry2d
//! shapes.
//!
//! Every query reduces to one number, the signed distance from a point to the nearest
//! obstacle or wall ([`World::signed_distance`]). A disk robot of radius r at point p is
//! free exactly when that distance is at least r: the C-obstacle of a convex shape is its
//! Minkowski sum with the disk (report §2.1, parry's "round shape"), and the distance to
//! that sum is the distance to the shape minus r. So the planner (r = inflation) and the
//! simulator's collision truth (r = footprint) share one query. Among many shapes it,
//! and every other query over them, walks a bounding-volume hierarchy (`index`): a few
//! shapes near the point are measured, not all of them, with the same answer.
//!
//! [`World::first_contact`] checks a whole unicycle motion, not samples of it, by
//! conservative advancement: at each point of the arc the clearance c says the robot can
//! travel at least c further along it (arc length ≥ chord) before anything can be touched,
//! so stepping by c never steps over an obstacle. It reports contact once the clearance
//! falls below [`CONTACT_EPS`], which makes it exact to a nanometre, with few steps where
//! the robot is far from everything.
//!
//! One convention for every check: an `Option` it returns is `Some` for what was found —
//! a contact, a hit — and `None` when the way is clear. [`World::first_contact`] gives the
//! time of contact along one motion; [`World::motions_contact`] (a chain of motions),
//! [`World::path_contact`] and [`World::path_contact_exact`] (a timed path) give a
//! [`PathContact`]: when, on which segment, at which pose; [`World::ray_cast`] gives the
//! distance to the first thing a ray hits.
//!
//! ```
//! use geometry::{Obstacle, World};
//! use model::{Command, Pose};
//! let world = World::new(10.0, 10.0, vec![Obstacle::cylinder([4.0, 4.0], 0.5).unwrap()]).unwrap();
//! assert!((world.signed_distance(1.0, 4.0) - 1.0).abs() < 1e-12); // the wall is nearest
//! // Driving straight through the cylinder's C-obstacle is caught, wherever the samples fall.
//! let hit = world.first_contact(Pose::new(2.0, 4.0, 0.0), Command::new(0.26, 0.0), 20.0, 0.3);
//! assert!(hit.is_some());
//! ```
#![warn(missing_docs)]

mod cost;
pub use cost::{COST_SPACING, ClearanceCost};
mod exact;
pub mod grid;
mod index;
pub use index::Shapes;
pub mod layouts;
mod obstacle;
pub(crate) use obstacle::Shape;
pub use obstacle::{Obstacle, ObstacleKind};
mod ray;
mod sweep;
pub use sweep::{PathContact, advance, path_contact_along};
mod transform;
mod walker;

use std::sync::Arc;

pub use grid::{Cell, Components, GridObstacles, OccupancyGrid};
use index::{Aabb, ShapeIndex};
pub use walker::Walker;

use model::{Command, Pose, integrate};
use parry2d_f64::math::{Pose as Iso, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::{Ball, ConvexPolygon, Cuboid};

/// Clearance below which a motion counts as touching (m). Far below any physical
/// tolerance, and far above rounding in a 10 m room.
pub const CONTACT_EPS: f64 = 1e-9;

/// Step budget of one [`advance`] (and so [`World::first_contact`]) query; a motion that needs more is
/// reported as touching at the point reached, which is conservative.
const MAX_STEPS: usize = 100_000;

/// Obstacles from which queries walk the index rather than scan them all.
const INDEXED_FROM: usize = 4;

/// A shape or room that does not describe one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A size that must be positive and finite.
    #[error("{what} must be a positive finite number, got {value}")]
    NotPositive {
        /// Which quantity (`radius`, `size`, `width`, …).
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A coordinate that must be finite.
    #[error("{what} must be finite, got {value}")]
    NotFinite {
        /// Which quantity (`center`, `yaw`, `vertices`).
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A polygon that is not convex, is degenerate, or has fewer than three vertices.
    #[error("vertices: {0}")]
    BadPolygon(String),
    /// An occupancy grid whose sizes do not fit together.
    #[error("grid: {0}")]
    BadGrid(String),
    /// A walker that cannot walk.
    #[error("{0}")]
    BadWalker(String),
}

fn positive(what: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(GeometryError::NotPositive { what, value })
    }
}

fn finite(what: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(GeometryError::NotFinite { what, value })
    }
}

/// A rectangular room with walls and obstacles, and perhaps an occupancy grid whose
/// extent is the room.
#[derive(Debug, Clone)]
pub struct World {
    origin: [f64; 2],
    width: f64,
    height: f64,
    obstacles: Vec<Obstacle>,
    /// The hierarchy over `obstacles` every query walks (clones share it).
    index: Arc<ShapeIndex>,
    map: Option<Arc<GridObstacles>>,
    /// A map's connectivity labels per radius, computed on first use (clones share them:
    /// they share the map and the shapes too), carving the first `labelled` obstacles.
    components: Arc<std::sync::Mutex<ComponentCache>>,
    /// How many of the obstacles, from the first, the labels carve: worlds with more
    /// obstacles added share the labels of the one they grew from.
    labelled: usize,
    /// People walking by: in the world, out of every static query.
    walkers: Vec<Walker>,
}

/// Connectivity labels by the bits of their radius.
type ComponentCache = Vec<(u64, Arc<Components>)>;

/// What is nearest to a point: the answer to "inside what?" in error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nearest {
    /// One of the room's four walls (the map's edge on a map).
    Wall,
    /// A blocking cell of the map.
    Map,
    /// The obstacle with this index, in scenario order.
    Obstacle(usize),
}

impl std::fmt::Display for Nearest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Wall => f.write_str("a wall"),
            Self::Map => f.write_str("a blocked map cell"),
            Self::Obstacle(i) => write!(f, "obstacles[{i}]"),
        }
    }
}

impl World {
    /// A room `[0, width] × [0, height]` holding `obstacles`.
    ///
    /// # Errors
    /// When a side is not positive and finite.
    pub fn new(width: f64, height: f64, obstacles: Vec<Obstacle>) -> Result<Self, GeometryError> {
        positive("width", width)?;
        positive("height", height)?;
        Ok(Self {
            origin: [0.0, 0.0],
            width,
            height,
            labelled: obstacles.len(),
            index: Arc::new(ShapeIndex::new(&obstacles)),
            obstacles,
            map: None,
            components: Arc::default(),
            walkers: Vec::new(),
        })
    }

    /// The room a map covers, its blocking cells as obstacles, with `obstacles` on top.
    pub fn on_map(map: GridObstacles, obstacles: Vec<Obstacle>) -> Self {
        let g = map.grid();
        Self {
            origin: g.origin(),
            width: g.cols() as f64 * g.resolution(),
            height: g.rows() as f64 * g.resolution(),
            labelled: obstacles.len(),
            index: Arc::new(ShapeIndex::new(&obstacles)),
            obstacles,
            map: Some(Arc::new(map)),
            components: Arc::default(),
            walkers: Vec::new(),
        }
    }

    /// The same room and map with `obstacles` instead: what a planner is told of a world
    /// whose truth holds more (the map is shared, not copied).
    pub fn with_obstacles(&self, obstacles: Vec<Obstacle>) -> Self {
        Self {
            labelled: obstacles.len(),
            index: Arc::new(ShapeIndex::new(&obstacles)),
            obstacles,
            components: Arc::default(),
            ..self.clone()
        }
    }

    /// The same world with `extra` obstacles added, sharing its connectivity labels,
    /// those computed and those to come, which leave the extra obstacles out: labels of
    /// fewer obstacles are still a superset of C_free, so they still never refuse a
    /// solvable problem, and a navigator adding what its sensors saw pays for a labelling
    /// of the whole map once per radius, not at every replan.
    pub fn with_more_obstacles(&self, extra: impl IntoIterator<Item = Obstacle>) -> Self {
        let mut obstacles = self.obstacles.clone();
        obstacles.extend(extra);
        Self {
            index: Arc::new(ShapeIndex::new(&obstacles)),
            obstacles,
            ..self.clone()
        }
    }

    /// The same world with `walkers` walking in it.
    pub fn with_walkers(mut self, walkers: Vec<Walker>) -> Self {
        self.walkers = walkers;
        self
    }

    /// The people walking by.
    pub fn walkers(&self) -> &[Walker] {
        &self.walkers
    }

    /// The room's lower-left corner (m): (0, 0), or a map's origin.
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// Room width (m).
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Room height (m).
    pub fn height(&self) -> f64 {
        self.height
    }

    /// The obstacles, in scenario order.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// How far [`World::signed_distance`] may be below the true distance (m): 0 in a
    /// room of shapes (parry's distances are exact), under half a cell diagonal on a map.
    pub fn distance_slack(&self) -> f64 {
        self.map.as_ref().map_or(0.0, |m| {
            m.grid().resolution() * std::f64::consts::FRAC_1_SQRT_2
        })
    }

    /// On a map, the connected components of the cells a disk of `radius` may occupy —
    /// the map's cells and the shapes on top both carve them — cached per radius. A
    /// superset of C_free: different labels prove that no path exists. `None` without a
    /// map.
    pub fn components(&self, radius: f64) -> Option<Arc<Components>> {
        let map = self.map.as_ref()?;
        let key = radius.to_bits();
        let mut cache = self.components.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, c)) = cache.iter().find(|(k, _)| *k == key) {
            return Some(Arc::clone(c));
        }
        let mut open = grid::open_cells(map, radius);
        self.carve_shapes(map, radius, &mut open);
        let c = Arc::new(Components::label(map, open));
        cache.push((key, Arc::clone(&c)));
        Some(c)
    }

    /// Closes the cells wholly inside a shape's C-obstacle: only cells near a shape are
    /// looked at, and a cell stays open while any of its points may be free.
    fn carve_shapes(&self, map: &GridObstacles, radius: f64, open: &mut [bool]) {
        let g = map.grid();
        let (s, [ox, oy]) = (g.resolution(), g.origin());
        let half = s * std::f64::consts::FRAC_1_SQRT_2;
        for o in &self.obstacles[..self.labelled] {
            for (k, [x, y]) in o.cells_near(radius, s, [ox, oy], [g.cols(), g.rows()]) {
                if o.signed_distance(x, y) + half < radius {
                    open[k] = false;
                }
            }
        }
    }

    /// The occupancy grid, if the world is a map.
    pub fn map(&self) -> Option<&GridObstacles> {
        self.map.as_deref()
    }

    /// True when (x, y) lies in the closed room rectangle.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let [ox, oy] = self.origin;
        (ox..=ox + self.width).contains(&x) && (oy..=oy + self.height).contains(&y)
    }

    /// Signed distance to the nearest wall: positive inside the room.
    pub fn wall_distance(&self, x: f64, y: f64) -> f64 {
        let (u, w) = (x - self.origin[0], y - self.origin[1]);
        u.min(self.width - u).min(w).min(self.height - w)
    }

    /// Signed distance from (x, y) to the nearest obstacle, map cell or wall, and which it
    /// is. On a map the distance is a lower bound within a cell of the truth
    /// ([`GridObstacles::distance`]).
    pub fn nearest(&self, x: f64, y: f64) -> (f64, Nearest) {
        let mut best = (self.wall_distance(x, y), Nearest::Wall);
        if let Some(m) = &self.map {
            let d = m.distance(x, y);
            if d < best.0 || d.is_nan() {
                best = (d, Nearest::Map);
            }
        }
        if best.0.is_nan() {
            // Nothing compares below NaN: the scan would keep it too.
            return best;
        }
        if self.indexed(x, y) {
            return self
                .index
                .nearest(&self.obstacles, x, y, best.0)
                .map_or(best, |(d, i)| (d, Nearest::Obstacle(i)));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let d = o.signed_distance(x, y);
            if d < best.0 {
                best = (d, Nearest::Obstacle(i));
            }
        }
        best
    }

    /// Whether a query at (x, y) walks the index: among a few shapes a scan is as
    /// quick, and a point that is not finite has no place in the tree (the scan's
    /// answer, whatever NaN makes of it, stays the answer).
    fn indexed(&self, x: f64, y: f64) -> bool {
        self.obstacles.len() >= INDEXED_FROM && x.is_finite() && y.is_finite()
    }

    /// Signed distance from (x, y) to the nearest obstacle, map cell or wall. Among many
    /// shapes only those the index cannot rule out are measured (the minimum is the
    /// same: see the `index` module).
    pub fn signed_distance(&self, x: f64, y: f64) -> f64 {
        let mut d = self.wall_distance(x, y);
        if let Some(m) = &self.map {
            d = d.min(m.distance(x, y));
        }
        if self.indexed(x, y) {
            return self.index.min_distance(&self.obstacles, x, y, d);
        }
        self.obstacles
            .iter()
            .fold(d, |d, o| d.min(o.signed_distance(x, y)))
    }

    /// Clearance of a disk robot of `radius` centred at (x, y): how far its rim is from
    /// the nearest obstacle or wall; negative when it overlaps one.
    pub fn clearance(&self, x: f64, y: f64, radius: f64) -> f64 {
        self.signed_distance(x, y) - radius
    }

    /// True when a disk of `radius` at (x, y) touches nothing (its centre is in C_free).
    pub fn is_free(&self, x: f64, y: f64, radius: f64) -> bool {
        self.clearance(x, y, radius) >= 0.0
    }

    /// The first time in `[0, dt]` at which a disk of `radius`, driven from `pose` by the
    /// constant `command`, comes within [`CONTACT_EPS`] of an obstacle or wall; `None` when
    /// the whole motion is free. Exact: see the crate documentation.
    pub fn first_contact(&self, pose: Pose, command: Command, dt: f64, radius: f64) -> Option<f64> {
        advance(pose, command, dt, |p| self.clearance(p.x, p.y, radius))
    }

    /// The smallest clearance of a disk of `radius` along a motion, to within
    /// `resolution` metres of travel (the exact minimum is at most `resolution` lower).
    /// Used for reporting; [`World::first_contact`] decides collisions.
    pub fn min_clearance_along(
        &self,
        pose: Pose,
        command: Command,
        dt: f64,
        radius: f64,
        resolution: f64,
    ) -> f64 {
        let length = command.v.abs() * dt;
        let steps = ((length / resolution.max(1e-6)).ceil() as usize).clamp(1, 100_000);
        (0..=steps)
            .map(|k| {
                let p = integrate(pose, command, dt * k as f64 / steps as f64);
                self.clearance(p.x, p.y, radius)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::Path;
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_PI_4, PI};

    use crate::layouts::seed2;

    #[test]
    fn a_path_into_a_wall_touches_it_where_the_rim_meets_it() {
        use model::PathSample;
        let world = World::new(3.0, 4.0, vec![]).unwrap();
        // 1 m along x at 0.2 m/s, then 2 m more: the rim (0.3 m) meets x = 3 at x = 2.7.
        let sample = |t: f64, x: f64, v: f64| PathSample {
            t,
            pose: Pose::new(x, 2.0, 0.0),
            command: Command::new(v, 0.0),
        };
        let path = Path::new(vec![
            sample(0.0, 1.0, 0.2),
            sample(5.0, 2.0, 0.2),
            sample(15.0, 4.0, 0.0),
        ])
        .unwrap();
        let PathContact {
            t,
            segment,
            pose: at,
        } = world.path_contact(&path, 0.0, 0.3).unwrap();
        assert_eq!(segment, 1);
        assert!(
            (at.x - 2.7).abs() < 1e-3 && (t - 8.5).abs() < 1e-2,
            "{t} {at:?}"
        );
        // From halfway along the first segment, the same contact; short of it, none.
        assert_eq!(
            world.path_contact(&path, 2.5, 0.3).map(|c| c.segment),
            Some(1)
        );
        let wide = World::new(10.0, 4.0, vec![]).unwrap();
        assert_eq!(wide.path_contact(&path, 0.0, 0.3), None);
    }

    /// A shape from drawn numbers: a cylinder, a yawed box or a right triangle at (cx, cy).
    pub(crate) fn shape((cx, cy, a, b, yaw, kind): (f64, f64, f64, f64, f64, u8)) -> Obstacle {
        match kind {
            0 => Obstacle::cylinder([cx, cy], a).unwrap(),
            1 => Obstacle::rectangle([cx, cy], [a, b], yaw).unwrap(),
            _ => Obstacle::polygon(&[[cx, cy], [cx + a, cy], [cx, cy + b]]).unwrap(),
        }
    }

    #[test]
    fn the_centre_of_a_cylinder_is_deepest_inside() {
        let c = Obstacle::cylinder([4.0, 4.0], 0.5).unwrap();
        assert_eq!(c.signed_distance(4.0, 4.0), -0.5);
        let w = World::new(10.0, 10.0, vec![c]).unwrap();
        assert_eq!(w.nearest(4.0, 4.0), (-0.5, Nearest::Obstacle(0)));
        assert!(!w.is_free(4.0, 4.0, 0.3));
    }

    #[test]
    fn analytic_distances() {
        let c = Obstacle::cylinder([4.0, 4.0], 0.5).unwrap();
        assert!((c.signed_distance(4.0, 6.0) - 1.5).abs() < 1e-12);
        assert!((c.signed_distance(4.0, 4.2) + 0.3).abs() < 1e-12);
        // A box rotated by −45°: its long axis runs from upper left to lower right.
        let b = Obstacle::rectangle([5.0, 5.0], [2.5, 1.0], -FRAC_PI_4).unwrap();
        // Along the short axis (direction (1, 1)/√2) the face is 0.5 m from the centre.
        let d = 2.0 / 2f64.sqrt();
        assert!((b.signed_distance(5.0 + d, 5.0 + d) - 1.5).abs() < 1e-12);
        // Along the long axis (1, −1)/√2 the face is 1.25 m away.
        assert!((b.signed_distance(5.0 + d, 5.0 - d) - 0.75).abs() < 1e-12);
        assert!((b.signed_distance(5.0, 5.0) + 0.5).abs() < 1e-12);
        // Beyond a corner the distance is to the corner point.
        let corner = [
            5.0 + (1.25 + 0.5) / 2f64.sqrt(),
            5.0 + (-1.25 + 0.5) / 2f64.sqrt(),
        ];
        let p = [corner[0] + 0.3, corner[1] - 0.4];
        let expected = 0.5;
        let got = b.signed_distance(p[0], p[1]);
        assert!(got <= expected + 1e-12 && got > 0.0, "{got}");
    }

    #[test]
    fn a_point_on_a_slivers_edge_is_on_its_surface() {
        // parry's EPA put this point 1 m deep, at the far vertex.
        let sliver =
            Obstacle::polygon(&[[8.0, 1.5], [9.466328552093922, 1.5], [8.0, 1.51]]).unwrap();
        let d = sliver.signed_distance(9.0, 1.5);
        assert!(d.abs() < 1e-12, "{d}");
        // Inside, the depth is to the nearest edge: here the long one, 1 mm below.
        let d = sliver.signed_distance(8.5, 1.501);
        assert!((d + 0.001).abs() < 1e-9, "{d}");
        let sq = Obstacle::polygon(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]).unwrap();
        assert!((sq.signed_distance(0.5, 1.0) + 0.5).abs() < 1e-12);
    }

    #[test]
    fn walls_count_as_obstacles() {
        let w = World::new(10.0, 8.0, vec![]).unwrap();
        assert_eq!(w.signed_distance(1.0, 4.0), 1.0);
        assert_eq!(w.signed_distance(5.0, 7.5), 0.5);
        assert!(w.signed_distance(-1.0, 4.0) < 0.0);
        assert!(!w.is_free(0.2, 4.0, 0.3));
        assert!(w.is_free(0.3, 4.0, 0.3));
    }

    #[test]
    fn polygon_validation() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let p = Obstacle::polygon(&sq).unwrap();
        assert!((p.signed_distance(0.5, 2.0) - 1.0).abs() < 1e-12);
        assert!((p.signed_distance(0.5, 0.5) + 0.5).abs() < 1e-12);
        // Clockwise input is accepted and stored counter-clockwise.
        let cw: Vec<_> = sq.iter().rev().copied().collect();
        let q = Obstacle::polygon(&cw).unwrap();
        assert_eq!(q.kind(), p.kind());
        assert!(Obstacle::polygon(&sq[..2]).is_err());
        let dart = [[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [1.0, 1.0]];
        assert!(matches!(
            Obstacle::polygon(&dart),
            Err(GeometryError::BadPolygon(_))
        ));
        let flat = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert!(Obstacle::polygon(&flat).is_err());
        let star = [[0.0, 0.0], [2.0, 0.0], [0.0, 1.0], [2.0, 1.0]];
        assert!(Obstacle::polygon(&star).is_err());
        assert!(Obstacle::cylinder([0.0, f64::NAN], 1.0).is_err());
        assert!(Obstacle::cylinder([0.0, 0.0], -1.0).is_err());
        assert!(Obstacle::rectangle([0.0, 0.0], [1.0, 0.0], 0.0).is_err());
    }

    #[test]
    fn grown_outline_keeps_its_distance() {
        let w = seed2();
        for o in w.obstacles() {
            for p in o.outline(0.3, 64) {
                let d = o.signed_distance(p[0], p[1]);
                assert!((d - 0.3).abs() < 1e-9, "{d}");
            }
        }
    }

    #[test]
    fn contact_on_a_grazing_arc() {
        // A straight line passing exactly 0.31 m from a cylinder's C-obstacle centre…
        let w = World::new(
            10.0,
            10.0,
            vec![Obstacle::cylinder([5.0, 5.0], 0.5).unwrap()],
        )
        .unwrap();
        let miss = w.first_contact(
            Pose::new(1.0, 5.81, 0.0),
            Command::new(0.26, 0.0),
            30.0,
            0.3,
        );
        assert_eq!(miss, None);
        let hit = w
            .first_contact(
                Pose::new(1.0, 5.79, 0.0),
                Command::new(0.26, 0.0),
                30.0,
                0.3,
            )
            .unwrap();
        // …and one 1 cm closer hits where the line enters the grown circle.
        let x_entry = 5.0 - (0.8f64.powi(2) - 0.79f64.powi(2)).sqrt();
        assert!((1.0 + 0.26 * hit - x_entry).abs() < 1e-6, "{hit}");
    }

    proptest! {
        /// Pruning by bounding circles never changes the distance: it equals the plain
        /// minimum over walls and every shape, for random shapes and points.
        #[test]
        fn pruned_distance_is_the_plain_minimum(
            shapes in proptest::collection::vec((0.0f64..20.0, 0.0f64..20.0, 0.1f64..2.0, 0.1f64..2.0, -3.2f64..3.2, 0u8..3), 0..40),
            x in -1.0f64..21.0, y in -1.0f64..21.0,
        ) {
            let obstacles: Vec<Obstacle> = shapes.iter().map(|&s| shape(s)).collect();
            let world = World::new(20.0, 20.0, obstacles.clone()).unwrap();
            let plain = obstacles
                .iter()
                .fold(world.wall_distance(x, y), |d, o| d.min(o.signed_distance(x, y)));
            prop_assert_eq!(world.signed_distance(x, y), plain);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        #[test]
        fn swept_check_agrees_with_dense_sampling(x in 0.5..9.5f64, y in 0.5..9.5f64, th in -PI..PI,
                                                  w in -1.82..1.82f64, dt in 0.05..3.0f64) {
            let world = seed2();
            let pose = Pose::new(x, y, th);
            let cmd = Command::new(0.26, w);
            let contact = world.first_contact(pose, cmd, dt, 0.3);
            let n = 2000;
            let sampled_min = (0..=n)
                .map(|k| { let p = integrate(pose, cmd, dt * k as f64 / n as f64); world.clearance(p.x, p.y, 0.3) })
                .fold(f64::INFINITY, f64::min);
            match contact {
                // Never a miss: when the samples see a collision the check saw it first.
                None => prop_assert!(sampled_min > 0.0, "missed: {sampled_min}"),
                // Never a false alarm: at the reported time the disk is touching.
                Some(t) => {
                    let p = integrate(pose, cmd, t);
                    prop_assert!(world.clearance(p.x, p.y, 0.3) < CONTACT_EPS);
                    let step = 0.26 * dt / n as f64;
                    prop_assert!(sampled_min < CONTACT_EPS + step);
                }
            }
        }
    }
}
