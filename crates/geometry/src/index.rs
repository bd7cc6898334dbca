//! A bounding-volume hierarchy over a world's shapes, so that a query among n of them
//! costs O(log n) where the shapes are spread out, not O(n).
//!
//! Each shape gets an axis-aligned box holding it; the boxes are split at the median of
//! their centres, along the longer side, down to leaves of a few shapes. A query walks
//! the tree nearer child first and skips every subtree whose box cannot beat the best
//! answer so far. A box's signed distance is a lower bound on the signed distance of
//! anything in it (outside, the distance to the box is at most that to a shape inside
//! it; inside, the box is at least as deep), so the skipped shapes could not have
//! changed the minimum: the answers are the plain scan's, bit for bit, not an
//! approximation of them. The boxes are grown by a rounding margin so that a bound
//! computed in floating point never exceeds a distance parry computes.
//!
//! The split is by a total order (centre, then index), so the same shapes give the same
//! tree, and the same answers, every time.

use crate::Obstacle;

/// Shapes per leaf: below this a scan is cheaper than descending further.
const LEAF: usize = 4;

/// The deepest a traversal's stack gets: a median split halves the shapes at each
/// level, so 2^64 shapes would be needed to overflow it.
const STACK: usize = 64;

/// A box holding a shape: lower-left and upper-right corners (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Aabb {
    pub(crate) lo: [f64; 2],
    pub(crate) hi: [f64; 2],
}

impl Aabb {
    const EMPTY: Self = Self {
        lo: [f64::INFINITY; 2],
        hi: [f64::NEG_INFINITY; 2],
    };

    /// The smallest box holding `points`.
    pub(crate) fn around(points: impl IntoIterator<Item = [f64; 2]>) -> Self {
        points
            .into_iter()
            .fold(Self::EMPTY, |b, p| b.union(&Self { lo: p, hi: p }))
    }

    fn union(&self, o: &Self) -> Self {
        Self {
            lo: [self.lo[0].min(o.lo[0]), self.lo[1].min(o.lo[1])],
            hi: [self.hi[0].max(o.hi[0]), self.hi[1].max(o.hi[1])],
        }
    }

    /// The box grown on every side by a margin far above the rounding of any distance
    /// computed near it, and far below any physical size.
    fn padded(&self) -> Self {
        let scale = 1.0
            + self.lo[0]
                .abs()
                .max(self.lo[1].abs())
                .max(self.hi[0].abs())
                .max(self.hi[1].abs());
        let m = 1e-9 * scale;
        Self {
            lo: [self.lo[0] - m, self.lo[1] - m],
            hi: [self.hi[0] + m, self.hi[1] + m],
        }
    }

    fn centre(&self, axis: usize) -> f64 {
        0.5 * (self.lo[axis] + self.hi[axis])
    }

    /// Signed distance from (x, y) to the box: a lower bound on that to anything in it.
    fn signed_distance(&self, x: f64, y: f64) -> f64 {
        let dx = (self.lo[0] - x).max(x - self.hi[0]);
        let dy = (self.lo[1] - y).max(y - self.hi[1]);
        if dx <= 0.0 && dy <= 0.0 {
            dx.max(dy)
        } else {
            let (dx, dy) = (dx.max(0.0), dy.max(0.0));
            (dx * dx + dy * dy).sqrt()
        }
    }

    /// The range along the ray `origin + s·dir` at which it enters the box; infinite
    /// when it misses it, 0 when it starts inside (Kay and Kajiya's slabs).
    fn ray_entry(&self, origin: [f64; 2], dir: [f64; 2]) -> f64 {
        let (mut enter, mut leave) = (0.0f64, f64::INFINITY);
        for k in 0..2 {
            if dir[k] == 0.0 {
                if origin[k] < self.lo[k] || origin[k] > self.hi[k] {
                    return f64::INFINITY;
                }
            } else {
                let a = (self.lo[k] - origin[k]) / dir[k];
                let b = (self.hi[k] - origin[k]) / dir[k];
                enter = enter.max(a.min(b));
                leave = leave.min(a.max(b));
            }
        }
        if enter <= leave { enter } else { f64::INFINITY }
    }
}

#[derive(Debug, Clone, Copy)]
struct Node {
    bbox: Aabb,
    /// A leaf: the range `[a, b)` of `items`. Inside: the children's node indices.
    a: usize,
    b: usize,
    leaf: bool,
}

/// The hierarchy over one list of obstacles; indices are positions in that list.
#[derive(Clone)]
pub(crate) struct ShapeIndex {
    nodes: Vec<Node>,
    items: Vec<usize>,
}

impl std::fmt::Debug for ShapeIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "ShapeIndex({} shapes, {} nodes)",
            self.items.len(),
            self.nodes.len()
        )
    }
}

impl ShapeIndex {
    /// The hierarchy over `obstacles`.
    pub(crate) fn new(obstacles: &[Obstacle]) -> Self {
        let boxes: Vec<Aabb> = obstacles.iter().map(|o| o.aabb().padded()).collect();
        let mut index = Self {
            nodes: Vec::with_capacity(2 * obstacles.len().div_ceil(LEAF)),
            items: (0..obstacles.len()).collect(),
        };
        if !obstacles.is_empty() {
            index.build(&boxes, 0, obstacles.len());
        }
        index
    }

    /// Builds the subtree over `items[a..b]` and returns its node's index.
    fn build(&mut self, boxes: &[Aabb], a: usize, b: usize) -> usize {
        let items = &mut self.items[a..b];
        let bbox = items.iter().fold(Aabb::EMPTY, |u, &i| u.union(&boxes[i]));
        let id = self.nodes.len();
        self.nodes.push(Node {
            bbox,
            a,
            b,
            leaf: true,
        });
        if b - a <= LEAF {
            return id;
        }
        let centres = Aabb::around(
            items
                .iter()
                .map(|&i| [boxes[i].centre(0), boxes[i].centre(1)]),
        );
        let axis = usize::from(centres.hi[1] - centres.lo[1] > centres.hi[0] - centres.lo[0]);
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |&i, &j| {
            boxes[i]
                .centre(axis)
                .total_cmp(&boxes[j].centre(axis))
                .then(i.cmp(&j))
        });
        let left = self.build(boxes, a, a + mid);
        let right = self.build(boxes, a + mid, b);
        self.nodes[id] = Node {
            bbox,
            a: left,
            b: right,
            leaf: false,
        };
        id
    }

    /// Visits the shapes whose box's `lower` bound is `worth` it, nearer subtrees first,
    /// calling `leaf` on each; `worth` sees the state `leaf` updates.
    fn descend<S>(
        &self,
        state: &mut S,
        lower: impl Fn(&Aabb) -> f64,
        worth: impl Fn(&S, f64) -> bool,
        mut leaf: impl FnMut(&mut S, usize),
    ) {
        let Some(root) = self.nodes.first() else {
            return;
        };
        let mut stack = [(0usize, 0.0f64); STACK];
        let mut top = 0;
        let push = |stack: &mut [(usize, f64); STACK], top: &mut usize, entry| {
            // Unreachable for a median-split tree; dropping the entry would lose a shape,
            // so a full stack is a bug the tests would see, not a silent miss.
            debug_assert!(
                *top < STACK,
                "a median-split tree is shallower than {STACK}"
            );
            if *top < STACK {
                stack[*top] = entry;
                *top += 1;
            }
        };
        push(&mut stack, &mut top, (0, lower(&root.bbox)));
        while top > 0 {
            top -= 1;
            let (id, bound) = stack[top];
            if !worth(state, bound) {
                continue;
            }
            let node = self.nodes[id];
            if node.leaf {
                for &i in &self.items[node.a..node.b] {
                    leaf(state, i);
                }
                continue;
            }
            let (l, r) = (
                lower(&self.nodes[node.a].bbox),
                lower(&self.nodes[node.b].bbox),
            );
            // The nearer child goes on top, to be searched first.
            let (near, far) = if r < l {
                ((node.b, r), (node.a, l))
            } else {
                ((node.a, l), (node.b, r))
            };
            if worth(state, far.1) {
                push(&mut stack, &mut top, far);
            }
            if worth(state, near.1) {
                push(&mut stack, &mut top, near);
            }
        }
    }

    /// The smallest of `d` and the signed distances from (x, y), a finite point, to the
    /// shapes: the plain minimum over all of them.
    pub(crate) fn min_distance(&self, obstacles: &[Obstacle], x: f64, y: f64, d: f64) -> f64 {
        let slack = query_slack(x, y);
        let mut best = d;
        self.descend(
            &mut best,
            |b| b.signed_distance(x, y) - slack,
            |best, bound| bound < *best,
            |best, i| *best = best.min(obstacles[i].signed_distance(x, y)),
        );
        best
    }

    /// The shape nearest (x, y), a finite point, if it is nearer than `d`: its distance
    /// and index, the lowest index among shapes equally near, as a scan in order that
    /// keeps the first strict improvement finds.
    pub(crate) fn nearest(
        &self,
        obstacles: &[Obstacle],
        x: f64,
        y: f64,
        d: f64,
    ) -> Option<(f64, usize)> {
        let slack = query_slack(x, y);
        let mut best: (f64, Option<usize>) = (d, None);
        self.descend(
            &mut best,
            |b| b.signed_distance(x, y) - slack,
            |best, bound| bound <= best.0,
            |best, i| {
                let di = obstacles[i].signed_distance(x, y);
                if di < best.0 || (di == best.0 && best.1.is_some_and(|j| i < j)) {
                    *best = (di, Some(i));
                }
            },
        );
        best.1.map(|i| (best.0, i))
    }

    /// The first hit of the ray `origin + s·dir` (a finite origin) on the shapes within
    /// `reach(best)`, where `best` starts as `start` and `cast` gives a shape's hit
    /// within a range: the minimum over every shape, as the plain scan finds it.
    pub(crate) fn first_hit(
        &self,
        origin: [f64; 2],
        dir: [f64; 2],
        max_range: f64,
        start: Option<f64>,
        cast: impl Fn(usize, f64) -> Option<f64>,
    ) -> Option<f64> {
        let slack = query_slack(origin[0], origin[1]);
        let mut best = start;
        self.descend(
            &mut best,
            |b| b.ray_entry(origin, dir) - slack,
            |best, entry| entry <= best.unwrap_or(max_range),
            |best, i| {
                if let Some(t) = cast(i, best.unwrap_or(max_range)) {
                    *best = Some(best.map_or(t, |b| b.min(t)));
                }
            },
        );
        best
    }
}

/// How far below a box's bound a distance from (x, y) may be computed by rounding alone.
fn query_slack(x: f64, y: f64) -> f64 {
    1e-9 * (1.0 + x.abs() + y.abs())
}

/// Shapes with their index, for a caller that measures against a set of obstacles apart
/// from a world's walls and map (the navigator's check of a path against what it saw).
#[derive(Debug, Clone)]
pub struct Shapes {
    obstacles: Vec<Obstacle>,
    index: ShapeIndex,
}

impl Shapes {
    /// The shapes, indexed.
    pub fn new(obstacles: Vec<Obstacle>) -> Self {
        let index = ShapeIndex::new(&obstacles);
        Self { obstacles, index }
    }

    /// The shapes, given back.
    pub fn into_obstacles(self) -> Vec<Obstacle> {
        self.obstacles
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// The smallest signed distance from (x, y) to the shapes (∞ with none, NaN for a
    /// point that is not finite): the plain minimum over all of them, in O(log n).
    pub fn signed_distance(&self, x: f64, y: f64) -> f64 {
        if !(x.is_finite() && y.is_finite()) {
            return f64::NAN;
        }
        self.index
            .min_distance(&self.obstacles, x, y, f64::INFINITY)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::{Nearest, World};
    use proptest::prelude::*;

    /// Random shapes, many of them on a coarse lattice and some repeated, so that ties
    /// (equal distances to different shapes) and points on and inside shapes are common.
    pub(crate) fn crowd() -> impl Strategy<Value = Vec<Obstacle>> {
        let one = (
            0u32..40,
            0u32..40,
            0.01f64..1.5,
            0.01f64..1.5,
            -3.2f64..3.2,
            0u8..3,
            any::<bool>(),
        );
        proptest::collection::vec(one, 0..300).prop_map(|raw| {
            let mut shapes: Vec<Obstacle> = raw
                .iter()
                .map(|&(i, j, a, b, yaw, kind, snap)| {
                    let (a, b) = if snap { (0.25, 0.25) } else { (a, b) };
                    let yaw = if snap { 0.0 } else { yaw };
                    crate::tests::shape((f64::from(i) * 0.5, f64::from(j) * 0.5, a, b, yaw, kind))
                })
                .collect();
            // Copies of the first few: exactly equal distances at every point.
            let copies: Vec<Obstacle> = shapes.iter().take(5).cloned().collect();
            shapes.extend(copies);
            shapes
        })
    }

    /// A query point: on the lattice (shape centres, corners) or anywhere, in and
    /// around the room.
    pub(crate) fn point() -> impl Strategy<Value = (f64, f64)> {
        prop_oneof![
            (0u32..40, 0u32..40).prop_map(|(i, j)| (f64::from(i) * 0.5, f64::from(j) * 0.5)),
            (-2.0f64..22.0, -2.0f64..22.0),
        ]
    }

    /// What scanning every shape in order gives (the code before the index).
    fn scan_nearest(world: &World, x: f64, y: f64) -> (f64, Nearest) {
        let mut best = (world.wall_distance(x, y), Nearest::Wall);
        for (i, o) in world.obstacles().iter().enumerate() {
            let d = o.signed_distance(x, y);
            if d < best.0 {
                best = (d, Nearest::Obstacle(i));
            }
        }
        best
    }

    /// The same number to the bit, but for the sign of a zero: a point on two surfaces
    /// may be +0 from one and −0 from the other, and `f64::min` may keep either.
    pub(crate) fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// The indexed distance and nearest shape are the scan's, bit for bit, ties
        /// going to the lowest index as in the scan.
        #[test]
        fn indexed_queries_are_the_scan(shapes in crowd(), points in proptest::collection::vec(point(), 1..20)) {
            let world = World::new(20.0, 20.0, shapes).unwrap();
            for (x, y) in points {
                let plain = world
                    .obstacles()
                    .iter()
                    .fold(world.wall_distance(x, y), |d, o| d.min(o.signed_distance(x, y)));
                prop_assert!(same(world.signed_distance(x, y), plain), "at ({}, {}): {} vs {}", x, y, world.signed_distance(x, y), plain);
                let (d, which) = world.nearest(x, y);
                let (d0, which0) = scan_nearest(&world, x, y);
                prop_assert_eq!(d.to_bits(), d0.to_bits());
                prop_assert_eq!(which, which0, "at ({}, {})", x, y);
            }
        }
    }

    #[test]
    fn points_that_are_not_finite_get_the_scans_answer() {
        let shapes = (0..50)
            .map(|k| {
                Obstacle::cylinder([f64::from(k % 10) + 0.5, f64::from(k / 10) + 0.5], 0.2).unwrap()
            })
            .collect();
        let world = World::new(10.0, 10.0, shapes).unwrap();
        for (x, y) in [
            (f64::NAN, 1.0),
            (1.0, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NAN),
        ] {
            let plain = world
                .obstacles()
                .iter()
                .fold(world.wall_distance(x, y), |d, o| {
                    d.min(o.signed_distance(x, y))
                });
            assert!(same(world.signed_distance(x, y), plain));
            let (d, w) = world.nearest(x, y);
            let (d0, w0) = scan_nearest(&world, x, y);
            assert_eq!((d.to_bits(), w), (d0.to_bits(), w0));
        }
    }

    /// How many shapes a distance query measures among 10 000 spread over a room: a
    /// handful near the point, not all of them (the scan before the index looked at
    /// every one).
    #[test]
    fn a_query_among_many_shapes_measures_few() {
        let shapes: Vec<Obstacle> = (0..10_000)
            .map(|k| {
                let (i, j) = (f64::from(k % 100), f64::from(k / 100));
                Obstacle::cylinder([0.1 * i + 0.05, 0.1 * j + 0.05], 0.01).unwrap()
            })
            .collect();
        let index = ShapeIndex::new(&shapes);
        for (x, y) in [(0.0, 0.0), (5.03, 5.07), (9.99, 0.01), (3.3, 8.8)] {
            let mut measured = 0usize;
            let mut best = f64::INFINITY;
            let slack = query_slack(x, y);
            index.descend(
                &mut best,
                |b| b.signed_distance(x, y) - slack,
                |best, bound| bound < *best,
                |best, i| {
                    measured += 1;
                    *best = best.min(shapes[i].signed_distance(x, y));
                },
            );
            assert_eq!(best, index.min_distance(&shapes, x, y, f64::INFINITY));
            assert!(measured <= 64, "{measured} shapes measured at ({x}, {y})");
        }
    }

    #[test]
    fn the_tree_is_shallow_and_holds_every_shape_once() {
        let shapes: Vec<Obstacle> = (0..5000)
            .map(|k| Obstacle::cylinder([f64::from(k) * 1e-3, 0.0], 1e-4).unwrap())
            .collect();
        let index = ShapeIndex::new(&shapes);
        let mut seen = vec![0u8; shapes.len()];
        let mut depth = vec![0usize; index.nodes.len()];
        for (id, n) in index.nodes.iter().enumerate() {
            if n.leaf {
                for &i in &index.items[n.a..n.b] {
                    seen[i] += 1;
                }
            } else {
                depth[n.a] = depth[id] + 1;
                depth[n.b] = depth[id] + 1;
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        assert!(depth.iter().all(|&d| d <= 12), "{:?}", depth.iter().max());
    }
}
