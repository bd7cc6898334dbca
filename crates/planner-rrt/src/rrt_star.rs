//! `rrt-star`: RRT* on Dubins curves. Each new node takes the cheapest collision-free
//! parent among its neighbours and then rewires the neighbours it reaches more cheaply;
//! every connection to the goal pose is kept, and the cheapest (after all rewiring) wins.
//! Anytime: it runs for `star_iterations` or until `time_budget`.
//!
//! Dubins distance is asymmetric: every cost here is the length of the curve in the
//! direction the robot will drive it — parent to child when choosing a parent, new node to
//! neighbour when rewiring — never a symmetric stand-in.

use model::{Dubins, Motion, Pose};
use planner_core::{Deadline, Edge, PlanError, Planned, Problem, TreeNode};
use rand::Rng;

use crate::steer::{Extension, Sampler, connect, extend};
use crate::{KdTree, SteeredConfig, extract};

/// Grows and rewires until `star_iterations` (or the time budget) run out, then extracts
/// the best connection to the goal found with A*.
///
/// # Errors
/// [`PlanError::NoPath`] when no node connected to the goal, [`PlanError::BadConfig`] for
/// an unusable configuration.
pub fn rrt_star<R: Rng + ?Sized>(
    problem: &Problem<'_>,
    config: &SteeredConfig,
    rng: &mut R,
) -> Result<Planned, PlanError> {
    let deadline = Deadline::start(config.time_limit);
    let started = deadline.started();
    config.validate()?;
    let sampler = Sampler::new(problem)?;
    let world = problem.world();
    let radius = problem.radius();
    let (start, goal) = (problem.start(), problem.goal());
    let mut star = Star::new(problem, config.rho);
    // Candidate final edges: (node, curve to the goal, its length); the best is chosen
    // by the node's cost at the end, after all rewiring.
    let mut goal_edges: Vec<(usize, Vec<Motion>, f64)> = Vec::new();
    let mut first_solution = f64::NAN;
    if let Some(segs) = connect(world, radius, config.rho, start, goal) {
        let l = planner_core::turning::time_cost(&segs, config.rho);
        goal_edges.push((0, segs, l));
        first_solution = deadline.elapsed();
    }
    let (mut iterations, mut improving) = (0, 0);
    let gamma = sampler.rewire_gamma(world);
    let mut progress = Progress::default();
    progress.note(&deadline, &star.cost, &goal_edges);
    loop {
        // The improvement budget counts from the first solution; until then the search is
        // bounded as `rrt`'s is.
        let solved = !goal_edges.is_empty();
        if (solved && improving >= config.star_iterations)
            || (!solved && iterations >= config.max_iterations)
            || config.time_budget.is_some_and(|b| started.elapsed() >= b)
        {
            break;
        }
        if let Err(e) = deadline.check(iterations) {
            if solved {
                break;
            }
            return Err(e);
        }
        iterations += 1;
        improving += usize::from(solved);
        let Some(ext) = extend(problem, config, &star.tree, &star.index, &sampler, rng) else {
            continue;
        };
        // Neighbours within the shrinking RRT* radius (in the plane; Dubins cost ≥ it).
        let n = star.tree.len() as f64;
        let r = (gamma * (n.ln().max(1.0) / n).sqrt()).min(3.0 * config.extend);
        let end = ext.end;
        let neighbours = star.index.within([end.x, end.y], r * r);
        let (p, s, c) = star.choose_parent(ext, &neighbours);
        let new = star.add(end, p, s, c);
        star.rewire(new, &neighbours);
        if let Some(s) = connect(world, radius, config.rho, end, goal) {
            let l = planner_core::turning::time_cost(&s, config.rho);
            goal_edges.push((new, s, l));
            if first_solution.is_nan() {
                first_solution = deadline.elapsed();
            }
            progress.note(&deadline, &star.cost, &goal_edges);
        } else if iterations.is_multiple_of(PROGRESS_EVERY) {
            // Rewiring lowers the cost of goal edges already found.
            progress.note(&deadline, &star.cost, &goal_edges);
        }
    }
    progress.note(&deadline, &star.cost, &goal_edges);
    let mut planned = finish(star, goal_edges, goal, iterations, first_solution)?;
    planned.progress = progress.samples;
    Ok(planned)
}

/// The tree with the goal hung from the cheapest of its connections (after all
/// rewiring), and the path to it.
fn finish(
    star: Star<'_>,
    goal_edges: Vec<(usize, Vec<Motion>, f64)>,
    goal: Pose,
    iterations: usize,
    first_solution: f64,
) -> Result<Planned, PlanError> {
    let Star { mut tree, cost, .. } = star;
    let Some((node, segs, l)) = goal_edges.into_iter().min_by(|a, b| {
        (cost[a.0] + a.2)
            .total_cmp(&(cost[b.0] + b.2))
            .then(a.0.cmp(&b.0))
    }) else {
        return Err(PlanError::NoPath {
            iterations,
            tree_size: tree.len(),
        });
    };
    tree.push(TreeNode {
        pose: goal,
        parent: Some(node),
        edge: Edge::Curve(segs),
        length: l,
    });
    Ok(extract::planned(tree, iterations, first_solution))
}

/// Iterations between looks at the best cost, besides every new connection to the goal.
const PROGRESS_EVERY: usize = 32;

/// The best cost over time: a sample at each improvement found.
#[derive(Debug, Default)]
struct Progress {
    samples: Vec<(f64, f64)>,
}

impl Progress {
    fn note(
        &mut self,
        deadline: &Deadline,
        cost: &[f64],
        goal_edges: &[(usize, Vec<Motion>, f64)],
    ) {
        let best = goal_edges
            .iter()
            .map(|(n, _, l)| cost[*n] + l)
            .fold(f64::INFINITY, f64::min);
        let t = deadline.elapsed();
        let better = self
            .samples
            .last()
            .is_none_or(|&(t0, c)| best < c && t > t0);
        if best.is_finite() && better {
            self.samples.push((t, best));
        }
    }
}

/// The growing tree with each node's cost from the root and its children (for rewiring).
struct Star<'w> {
    world: &'w geometry::World,
    radius: f64,
    rho: f64,
    tree: Vec<TreeNode>,
    cost: Vec<f64>,
    children: Vec<Vec<usize>>,
    index: KdTree,
}

impl<'w> Star<'w> {
    fn new(problem: &Problem<'w>, rho: f64) -> Self {
        let start = problem.start();
        let mut index = KdTree::new();
        index.insert([start.x, start.y], 0);
        Self {
            world: problem.world(),
            radius: problem.radius(),
            rho,
            tree: vec![TreeNode::root(start)],
            cost: vec![0.0],
            children: vec![Vec::new()],
            index,
        }
    }

    /// The cheapest collision-free parent among `neighbours` for the extension's end, by
    /// exact forward Dubins length: (parent, curve, cost through it).
    fn choose_parent(&self, ext: Extension, neighbours: &[usize]) -> (usize, Vec<Motion>, f64) {
        let (near, end) = (ext.near, ext.end);
        let mut parent = (near, ext.segs, self.cost[near] + ext.length);
        let mut candidates: Vec<(f64, usize, Dubins)> = neighbours
            .iter()
            .filter(|&&k| k != near)
            .filter_map(|&k| {
                Dubins::shortest(self.tree[k].pose, end, self.rho)
                    .map(|d| (self.cost[k] + d.length(), k, d))
            })
            .filter(|(c, _, _)| *c < parent.2)
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (c, k, d) in candidates {
            let s: Vec<Motion> = d.motions().collect();
            if self
                .world
                .motions_free(self.tree[k].pose, &s, self.radius)
                .is_some()
            {
                parent = (k, s, c);
                break;
            }
        }
        parent
    }

    /// Adds a node at `end` hanging from `parent` by `curve`, at cost `cost`.
    fn add(&mut self, end: Pose, parent: usize, curve: Vec<Motion>, cost: f64) -> usize {
        let new = self.tree.len();
        let edge_len = planner_core::turning::time_cost(&curve, self.rho);
        self.tree.push(TreeNode {
            pose: end,
            parent: Some(parent),
            edge: Edge::Curve(curve),
            length: edge_len,
        });
        self.cost.push(cost);
        self.children.push(Vec::new());
        self.children[parent].push(new);
        self.index.insert([end.x, end.y], new);
        new
    }

    /// Hangs every neighbour reached more cheaply through `new` from it, and passes the
    /// saving down its subtree.
    fn rewire(&mut self, new: usize, neighbours: &[usize]) {
        let (end, c) = (self.tree[new].pose, self.cost[new]);
        let p = self.tree[new].parent.expect("a new node has a parent");
        for &k in neighbours {
            if k == 0 || k == p {
                continue;
            }
            let Some(d) = Dubins::shortest(end, self.tree[k].pose, self.rho) else {
                continue;
            };
            let through = c + d.length();
            if through + 1e-9 >= self.cost[k] {
                continue;
            }
            let s: Vec<Motion> = d.motions().collect();
            if self.world.motions_free(end, &s, self.radius).is_none() {
                continue;
            }
            let old = self.tree[k].parent.expect("not the root");
            self.children[old].retain(|&x| x != k);
            self.children[new].push(k);
            self.tree[k].parent = Some(new);
            self.tree[k].length = model::length(&s);
            self.tree[k].edge = Edge::Curve(s);
            let delta = self.cost[k] - through;
            let mut stack = vec![k];
            while let Some(x) = stack.pop() {
                self.cost[x] -= delta;
                stack.extend(self.children[x].iter().copied());
            }
        }
    }
}
