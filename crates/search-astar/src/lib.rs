//! A* search (report §2.4) that knows nothing of robots: the caller gives the start node,
//! a `successors` function yielding `(neighbour, edge cost)`, an admissible `heuristic`
//! and a `success` test; [`astar`] returns the cheapest path and its cost.
//!
//! Contracts, as for any A*: edge costs are non-negative, and the heuristic never
//! overestimates the remaining cost (admissible). Under them the returned path is
//! optimal. With a heuristic that is also consistent no node is expanded twice; with one
//! that is only admissible a node may be reopened, which this implementation handles.
//!
//! Floats are not totally ordered, so costs are any `Ord` type: integers, or a float
//! wrapper such as `ordered_float::OrderedFloat<f64>`.
//!
//! ```
//! use search_astar::astar;
//! // Shortest way from 1 to 17 on the integers, moving ±1 or doubling, each at cost 1.
//! let (path, cost) = astar(
//!     &1i32,
//!     |&n| [(n + 1, 1u32), (n - 1, 1), (n * 2, 1)],
//!     |_| 0,
//!     |&n| n == 17,
//! )
//! .unwrap();
//! assert_eq!(cost, 5);
//! assert_eq!(path, vec![1, 2, 4, 8, 16, 17]);
//! ```
#![warn(missing_docs)]

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;
use std::collections::hash_map::Entry;
use std::hash::Hash;
use std::ops::Add;

/// Node indices are looked up once per successor: a fast fixed-seed hash (foldhash)
/// instead of SipHash, which guards against attackers the search does not have. Fixed
/// seeds keep runs deterministic (the map's order is never used anyway).
type HashMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::FixedState>;

/// Cost types: totally ordered, copyable, addable, with `Default` as zero.
pub trait Cost: Copy + Ord + Add<Output = Self> + Default {}
impl<C: Copy + Ord + Add<Output = C> + Default> Cost for C {}

/// An open-list entry. Ties in f are broken towards the larger g (the node nearer the
/// goal), then by insertion order, so the search is deterministic.
struct Open<C> {
    f: C,
    g: C,
    order: usize,
    index: usize,
}

impl<C: Ord> PartialEq for Open<C> {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl<C: Ord> Eq for Open<C> {}
impl<C: Ord> PartialOrd for Open<C> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<C: Ord> Ord for Open<C> {
    // BinaryHeap is a max-heap: the smallest f must compare greatest.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .cmp(&self.f)
            .then_with(|| self.g.cmp(&other.g))
            .then_with(|| Reverse(self.order).cmp(&Reverse(other.order)))
    }
}

/// Search statistics of one [`astar_with_stats`] run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Nodes taken off the open list and expanded.
    pub expanded: usize,
    /// Distinct nodes ever reached.
    pub discovered: usize,
}

/// The cheapest path from `start` to a node satisfying `success`, and its cost; `None`
/// when no such node is reachable. The path includes both ends.
pub fn astar<N, C, FN, IN, FH, FS>(
    start: &N,
    successors: FN,
    heuristic: FH,
    success: FS,
) -> Option<(Vec<N>, C)>
where
    N: Eq + Hash + Clone,
    C: Cost,
    FN: FnMut(&N) -> IN,
    IN: IntoIterator<Item = (N, C)>,
    FH: FnMut(&N) -> C,
    FS: FnMut(&N) -> bool,
{
    astar_with_stats(start, successors, heuristic, success).0
}

/// [`astar`], also returning how much work the search did.
pub fn astar_with_stats<N, C, FN, IN, FH, FS>(
    start: &N,
    mut successors: FN,
    mut heuristic: FH,
    mut success: FS,
) -> (Option<(Vec<N>, C)>, Stats)
where
    N: Eq + Hash + Clone,
    C: Cost,
    FN: FnMut(&N) -> IN,
    IN: IntoIterator<Item = (N, C)>,
    FH: FnMut(&N) -> C,
    FS: FnMut(&N) -> bool,
{
    let mut search = Search::new(start, heuristic(start));
    while let Some(Open { g, index: i, .. }) = search.open.pop() {
        if g > search.best[i].0 {
            continue; // a stale entry: this node was reached more cheaply since
        }
        if success(&search.nodes[i]) {
            let path = search.path_to(i);
            return (Some((path, g)), search.stats);
        }
        search.stats.expanded += 1;
        let here = search.nodes[i].clone();
        for (next, cost) in successors(&here) {
            let g_next = g + cost;
            if let Some(j) = search.reach(next, g_next, i) {
                let f = g_next + heuristic(&search.nodes[j]);
                search.push(j, g_next, f);
            }
        }
    }
    (None, search.stats)
}

/// One search's memory: nodes live in `nodes` and the map gives each its index; per
/// node, the best g found and its parent's index (`usize::MAX` for the start).
struct Search<N, C> {
    nodes: Vec<N>,
    best: Vec<(C, usize)>,
    index: HashMap<N, usize>,
    open: BinaryHeap<Open<C>>,
    /// Entries pushed so far: the tie-break that keeps the search deterministic.
    order: usize,
    stats: Stats,
}

impl<N: Eq + Hash + Clone, C: Cost> Search<N, C> {
    fn new(start: &N, h: C) -> Self {
        let mut index: HashMap<N, usize> = HashMap::default();
        index.insert(start.clone(), 0);
        let mut open = BinaryHeap::new();
        open.push(Open {
            f: h,
            g: C::default(),
            order: 0,
            index: 0,
        });
        Self {
            nodes: vec![start.clone()],
            best: vec![(C::default(), usize::MAX)],
            index,
            open,
            order: 0,
            stats: Stats {
                expanded: 0,
                discovered: 1,
            },
        }
    }

    /// Records that `next` is reached at cost `g` from node `parent`: its index, or `None`
    /// when it was already reached at least as cheaply.
    fn reach(&mut self, next: N, g: C, parent: usize) -> Option<usize> {
        match self.index.entry(next) {
            Entry::Vacant(e) => {
                let j = self.nodes.len();
                self.nodes.push(e.key().clone());
                e.insert(j);
                self.best.push((g, parent));
                self.stats.discovered += 1;
                Some(j)
            }
            Entry::Occupied(e) => {
                let j = *e.get();
                if g >= self.best[j].0 {
                    return None;
                }
                self.best[j] = (g, parent);
                Some(j)
            }
        }
    }

    fn push(&mut self, index: usize, g: C, f: C) {
        self.order += 1;
        self.open.push(Open {
            f,
            g,
            order: self.order,
            index,
        });
    }

    /// The nodes from the start to node `i`, both included.
    fn path_to(&self, i: usize) -> Vec<N> {
        let mut path = vec![self.nodes[i].clone()];
        let mut k = i;
        while self.best[k].1 != usize::MAX {
            k = self.best[k].1;
            path.push(self.nodes[k].clone());
        }
        path.reverse();
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ordered_float::OrderedFloat;
    use proptest::prelude::*;

    /// Textbook Dijkstra over an adjacency list, written independently of `astar`.
    fn dijkstra(adj: &[Vec<(usize, u64)>], s: usize, t: usize) -> Option<u64> {
        let mut dist = vec![u64::MAX; adj.len()];
        let mut done = vec![false; adj.len()];
        dist[s] = 0;
        loop {
            let u = (0..adj.len())
                .filter(|&u| !done[u] && dist[u] != u64::MAX)
                .min_by_key(|&u| dist[u])?;
            if u == t {
                return Some(dist[u]);
            }
            done[u] = true;
            for &(v, c) in &adj[u] {
                dist[v] = dist[v].min(dist[u] + c);
            }
        }
    }

    fn graph() -> impl Strategy<Value = (Vec<Vec<(usize, u64)>>, usize, usize)> {
        (2usize..30).prop_flat_map(|n| {
            (
                proptest::collection::vec((0..n, 0..n, 0u64..20), 0..n * 4),
                0..n,
                0..n,
            )
                .prop_map(move |(edges, s, t)| {
                    let mut adj = vec![Vec::new(); n];
                    for (a, b, c) in edges {
                        adj[a].push((b, c));
                    }
                    (adj, s, t)
                })
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]
        #[test]
        fn matches_dijkstra_on_random_graphs((adj, s, t) in graph()) {
            let got = astar(&s, |&u| adj[u].clone(), |_| 0u64, |&u| u == t);
            let want = dijkstra(&adj, s, t);
            prop_assert_eq!(got.as_ref().map(|(_, c)| *c), want);
            if let Some((path, cost)) = got {
                // The path is a real walk in the graph whose edges add up to its cost.
                prop_assert_eq!(path[0], s);
                prop_assert_eq!(*path.last().unwrap(), t);
                let mut total = 0;
                for w in path.windows(2) {
                    total += adj[w[0]].iter().filter(|e| e.0 == w[1]).map(|e| e.1).min().unwrap();
                }
                prop_assert_eq!(total, cost);
            }
        }

        #[test]
        fn euclidean_heuristic_keeps_optimality(points in proptest::collection::vec((0.0..10.0f64, 0.0..10.0f64), 2..25),
                                               edges in proptest::collection::vec((0usize..25, 0usize..25, 1.0..2.0f64), 0..100)) {
            // Edge cost = stretch × straight distance ≥ distance, so Euclidean h is admissible.
            let n = points.len();
            let d = |a: usize, b: usize| (points[a].0 - points[b].0).hypot(points[a].1 - points[b].1);
            let mut adj = vec![Vec::new(); n];
            for (a, b, stretch) in edges {
                let (a, b) = (a % n, b % n);
                // Integer micrometres give Dijkstra exact arithmetic to compare against.
                adj[a].push((b, (d(a, b) * stretch * 1e6).round() as u64));
            }
            let t = n - 1;
            let got = astar(&0, |&u| adj[u].iter().map(|&(v, c)| (v, OrderedFloat(c as f64))).collect::<Vec<_>>(),
                            |&u| OrderedFloat((d(u, t) * 1e6 - 1.0).max(0.0)), |&u| u == t);
            prop_assert_eq!(got.map(|(_, c)| c.0 as u64), dijkstra(&adj, 0, t));
        }
    }

    #[test]
    fn unreachable_goal_is_none() {
        let (res, stats) = astar_with_stats(
            &0u8,
            |&n| if n < 5 { vec![(n + 1, 1u32)] } else { vec![] },
            |_| 0,
            |&n| n == 9,
        );
        assert!(res.is_none());
        assert_eq!(stats.discovered, 6);
    }

    #[test]
    fn start_can_be_the_goal() {
        assert_eq!(
            astar(&3u8, |_| Vec::<(u8, u32)>::new(), |_| 0, |&n| n == 3),
            Some((vec![3], 0))
        );
    }
}

/// Lazy A*: like [`astar_with_stats`], but an edge's validity is checked only when the
/// search is about to commit to it — when its target comes off the open list — by
/// `valid(from, to)`. Successors are proposed optimistically with their exact costs.
/// Where validity is expensive (a collision check per motion) and most proposed edges are
/// never used, this checks far fewer of them, and the result is the same: the cheapest
/// path made of valid edges (same contracts as [`astar`]).
///
/// Every proposed edge gets its own open-list entry (none is pruned when pushed), so an
/// edge found invalid never hides a valid alternative.
pub fn astar_lazy<N, C, FN, IN, FV, FH, FS>(
    start: &N,
    mut successors: FN,
    mut valid: FV,
    mut heuristic: FH,
    mut success: FS,
) -> (Option<(Vec<N>, C)>, Stats)
where
    N: Eq + Hash + Clone,
    C: Cost,
    FN: FnMut(&N) -> IN,
    IN: IntoIterator<Item = (N, C)>,
    FV: FnMut(&N, &N) -> bool,
    FH: FnMut(&N) -> C,
    FS: FnMut(&N) -> bool,
{
    let mut nodes: Vec<N> = vec![start.clone()];
    let mut index: HashMap<N, usize> = HashMap::default();
    index.insert(start.clone(), 0);
    // Per node: the g and parent it was closed with, once it is.
    let mut closed: Vec<Option<(C, usize)>> = vec![None];
    // Open entries carry their own parent: (f, g, order, node, parent).
    let mut open = BinaryHeap::new();
    let mut parents: Vec<usize> = Vec::new();
    let mut order = 0;
    open.push(Open {
        f: heuristic(start),
        g: C::default(),
        order,
        index: 0,
    });
    parents.push(usize::MAX);
    let mut stats = Stats {
        expanded: 0,
        discovered: 1,
    };
    while let Some(Open {
        g,
        index: i,
        order: o,
        ..
    }) = open.pop()
    {
        if closed[i].is_some_and(|(gc, _)| gc <= g) {
            continue;
        }
        let parent = parents[o];
        if parent != usize::MAX && !valid(&nodes[parent], &nodes[i]) {
            continue;
        }
        closed[i] = Some((g, parent));
        if success(&nodes[i]) {
            let mut path = vec![nodes[i].clone()];
            let mut k = i;
            while let Some((_, p)) = closed[k] {
                if p == usize::MAX {
                    break;
                }
                path.push(nodes[p].clone());
                k = p;
            }
            path.reverse();
            return (Some((path, g)), stats);
        }
        stats.expanded += 1;
        let here = nodes[i].clone();
        for (next, cost) in successors(&here) {
            let g_next = g + cost;
            let j = match index.entry(next) {
                Entry::Vacant(e) => {
                    let j = nodes.len();
                    nodes.push(e.key().clone());
                    e.insert(j);
                    closed.push(None);
                    stats.discovered += 1;
                    j
                }
                Entry::Occupied(e) => *e.get(),
            };
            if closed[j].is_some_and(|(gc, _)| gc <= g_next) {
                continue;
            }
            order += 1;
            parents.push(i);
            let f = g_next + heuristic(&nodes[j]);
            open.push(Open {
                f,
                g: g_next,
                order,
                index: j,
            });
        }
    }
    (None, stats)
}

#[cfg(test)]
mod lazy_tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        /// Lazy A* with some edges invalid equals eager A* on the graph without them.
        #[test]
        fn lazy_equals_eager_without_the_invalid_edges(
            n in 2usize..25,
            edges in proptest::collection::vec((0usize..25, 0usize..25, 0u64..20, proptest::bool::weighted(0.7)), 0..100),
        ) {
            let mut all = vec![Vec::new(); n];
            let mut good = vec![Vec::new(); n];
            let mut ok = std::collections::HashSet::new();
            for (a, b, c, v) in edges {
                let (a, b) = (a % n, b % n);
                all[a].push((b, c));
                if v {
                    good[a].push((b, c));
                    ok.insert((a, b, c));
                }
            }
            // Validity is per (from, to): an edge pair is valid if its cheapest copy is.
            let valid_pair = |a: usize, b: usize| {
                let cheapest = all[a].iter().filter(|e| e.0 == b).map(|e| e.1).min();
                cheapest.is_some_and(|c| ok.contains(&(a, b, c)))
            };
            // The eager graph keeps, for each pair, only its cheapest copy if that is valid.
            let eager_adj: Vec<Vec<(usize, u64)>> = (0..n).map(|a| {
                let mut m: std::collections::BTreeMap<usize, u64> = Default::default();
                for &(b, c) in &all[a] { let e = m.entry(b).or_insert(c); *e = (*e).min(c); }
                m.into_iter().filter(|&(b, _)| valid_pair(a, b)).collect()
            }).collect();
            let lazy_adj: Vec<Vec<(usize, u64)>> = (0..n).map(|a| {
                let mut m: std::collections::BTreeMap<usize, u64> = Default::default();
                for &(b, c) in &all[a] { let e = m.entry(b).or_insert(c); *e = (*e).min(c); }
                m.into_iter().collect()
            }).collect();
            let t = n - 1;
            let eager = astar(&0usize, |&u| eager_adj[u].clone(), |_| 0u64, |&u| u == t).map(|(_, c)| c);
            let (lazy, _) = astar_lazy(&0usize, |&u| lazy_adj[u].clone(), |&a, &b| valid_pair(a, b), |_| 0u64, |&u| u == t);
            prop_assert_eq!(lazy.as_ref().map(|(_, c)| *c), eager);
            if let Some((path, _)) = lazy {
                for w in path.windows(2) {
                    prop_assert!(valid_pair(w[0], w[1]), "the path uses only valid edges");
                }
            }
        }
    }
}
