//! An incremental 2-D k-d tree for the RRT's nearest-node query.
//!
//! Written here rather than taken from `kiddo`: kiddo's bucketed trees refuse a point once
//! more than a bucket's worth share one coordinate (`UnsplittableBucket`), and an RRT
//! grown from heading 0 puts every forward primitive of its first branch on the same
//! y. A plain point-per-node tree has no such limit, and insertion order is random enough
//! (RRT samples are uniform) to keep it shallow.

const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct Node {
    point: [f64; 2],
    item: usize,
    children: [u32; 2],
}

/// Points in the plane with an item each; nearest-neighbour queries by Euclidean distance.
#[derive(Debug, Clone, Default)]
pub struct KdTree {
    nodes: Vec<Node>,
}

impl KdTree {
    /// An empty tree.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of points held.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when no point is held.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Adds `point` carrying `item`.
    pub fn insert(&mut self, point: [f64; 2], item: usize) {
        let new = self.nodes.len() as u32;
        self.nodes.push(Node {
            point,
            item,
            children: [NONE, NONE],
        });
        if new == 0 {
            return;
        }
        let (mut at, mut axis) = (0usize, 0usize);
        loop {
            let side = usize::from(point[axis] >= self.nodes[at].point[axis]);
            let next = self.nodes[at].children[side];
            if next == NONE {
                self.nodes[at].children[side] = new;
                return;
            }
            at = next as usize;
            axis ^= 1;
        }
    }

    /// The item nearest to `query` with its squared distance; among equally near points
    /// the smallest item, so the answer does not depend on the tree's shape.
    pub fn nearest(&self, query: [f64; 2]) -> Option<(usize, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = (usize::MAX, f64::INFINITY);
        // (node, axis, squared distance from the query to the node's half-plane)
        let mut stack: Vec<(u32, usize, f64)> = vec![(0, 0, 0.0)];
        while let Some((at, axis, bound)) = stack.pop() {
            if bound > best.1 {
                continue;
            }
            let node = &self.nodes[at as usize];
            let (dx, dy) = (node.point[0] - query[0], node.point[1] - query[1]);
            let d2 = dx * dx + dy * dy;
            if d2 < best.1 || (d2 == best.1 && node.item < best.0) {
                best = (node.item, d2);
            }
            let diff = query[axis] - node.point[axis];
            let (near, far) = if diff >= 0.0 { (1, 0) } else { (0, 1) };
            // Push the far side first so the near side is searched first.
            if node.children[far] != NONE {
                stack.push((node.children[far], axis ^ 1, diff * diff));
            }
            if node.children[near] != NONE {
                stack.push((node.children[near], axis ^ 1, 0.0));
            }
        }
        Some(best)
    }
}

impl KdTree {
    /// Items within squared distance `r2` of `query`, in increasing item order.
    pub fn within(&self, query: [f64; 2], r2: f64) -> Vec<usize> {
        let mut out = Vec::new();
        if self.nodes.is_empty() {
            return out;
        }
        let mut stack: Vec<(u32, usize)> = vec![(0, 0)];
        while let Some((at, axis)) = stack.pop() {
            let node = &self.nodes[at as usize];
            let (dx, dy) = (node.point[0] - query[0], node.point[1] - query[1]);
            if dx * dx + dy * dy <= r2 {
                out.push(node.item);
            }
            let diff = query[axis] - node.point[axis];
            let (near, far) = if diff >= 0.0 { (1, 0) } else { (0, 1) };
            if node.children[near] != NONE {
                stack.push((node.children[near], axis ^ 1));
            }
            if node.children[far] != NONE && diff * diff <= r2 {
                stack.push((node.children[far], axis ^ 1));
            }
        }
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn agrees_with_brute_force(points in proptest::collection::vec((0.0..10.0f64, 0.0..10.0f64), 1..300),
                                   queries in proptest::collection::vec((-1.0..11.0f64, -1.0..11.0f64), 1..50),
                                   snap in proptest::bool::ANY) {
            let mut tree = KdTree::new();
            // Snapping puts many points on shared coordinates, as RRT chains do.
            let pts: Vec<[f64; 2]> = points.iter().map(|&(x, y)| if snap { [(x * 2.0).round() / 2.0, (y * 2.0).round() / 2.0] } else { [x, y] }).collect();
            for (i, p) in pts.iter().enumerate() {
                tree.insert(*p, i);
            }
            for (qx, qy) in queries {
                let (item, d2) = tree.nearest([qx, qy]).unwrap();
                let brute = pts.iter().enumerate()
                    .map(|(i, p)| ((p[0] - qx).powi(2) + (p[1] - qy).powi(2), i))
                    .fold((f64::INFINITY, usize::MAX), |a, b| if b.0 < a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a });
                prop_assert_eq!((item, d2), (brute.1, brute.0));
                let r2 = 2.0;
                let want: Vec<usize> = pts.iter().enumerate()
                    .filter(|(_, p)| (p[0] - qx).powi(2) + (p[1] - qy).powi(2) <= r2).map(|(i, _)| i).collect();
                prop_assert_eq!(tree.within([qx, qy], r2), want);
            }
        }
    }

    #[test]
    fn collinear_points_are_fine() {
        let mut tree = KdTree::new();
        for i in 0..5000 {
            tree.insert([i as f64 * 0.26, 1.0], i);
        }
        assert_eq!(tree.nearest([100.3, 1.2]).unwrap().0, 386);
        assert_eq!(tree.len(), 5000);
        assert!(KdTree::new().nearest([0.0, 0.0]).is_none());
    }
}
