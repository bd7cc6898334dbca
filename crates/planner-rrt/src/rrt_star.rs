//! `rrt-star`: RRT* on Dubins curves. Each new node takes the cheapest collision-free
//! parent among its neighbours and then rewires the neighbours it reaches more cheaply;
//! every connection to the goal pose is kept, and the cheapest (after all rewiring) wins.
//! Anytime: it runs for `star_iterations` or until `time_budget`.
//!
//! With a clearance cost ([`SteeredConfig::clearance`]) every edge also pays its
//! clearance's price ([`geometry::ClearanceCost::extra`]); the plain length, never above
//! the priced cost, screens candidates before they are priced and checked.
//!
//! Dubins distance is asymmetric: every cost here is the length of the curve in the
//! direction the robot will drive it — parent to child when choosing a parent, new node to
//! neighbour when rewiring — never a symmetric stand-in.

use geometry::ClearanceCost;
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
    config.validate()?;
    let sampler = Sampler::new(problem)?;
    let goal = problem.goal();
    let mut star = Star::new(problem, config.rho, config.clearance);
    let mut goals = Goals::new();
    goals.try_connect(&star, 0, goal, &deadline);
    let (mut iterations, mut improving) = (0, 0);
    let gamma = sampler.rewire_gamma(problem.world());
    goals.note(&deadline, &star.cost);
    loop {
        // The improvement budget counts from the first solution; until then the search is
        // bounded as `rrt`'s is.
        let solved = !goals.edges.is_empty();
        if spent(config, &deadline, solved, iterations, improving) {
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
        let new = star.insert(ext, gamma, 3.0 * config.extend);
        // Rewiring lowers the cost of goal edges already found, so the best cost is looked
        // at now and then besides at each new connection.
        if goals.try_connect(&star, new, goal, &deadline)
            || iterations.is_multiple_of(PROGRESS_EVERY)
        {
            goals.note(&deadline, &star.cost);
        }
    }
    goals.note(&deadline, &star.cost);
    let progress = std::mem::take(&mut goals.progress.samples);
    let mut planned = finish(star, goals, goal, iterations)?;
    planned.progress = progress;
    Ok(planned)
}

/// True once the budget is spent: the improvement iterations after a first solution, the
/// iterations before one, or the time budget.
fn spent(
    config: &SteeredConfig,
    deadline: &Deadline,
    solved: bool,
    iterations: usize,
    improving: usize,
) -> bool {
    (solved && improving >= config.star_iterations)
        || (!solved && iterations >= config.max_iterations)
        || config
            .time_budget
            .is_some_and(|b| deadline.started().elapsed() >= b)
}

/// The tree with the goal hung from the cheapest of its connections (after all
/// rewiring), and the path to it.
fn finish(
    star: Star<'_>,
    goals: Goals,
    goal: Pose,
    iterations: usize,
) -> Result<Planned, PlanError> {
    let Star { mut tree, cost, .. } = star;
    let Some(best) = goals.edges.into_iter().min_by(|a, b| {
        (cost[a.node] + a.cost)
            .total_cmp(&(cost[b.node] + b.cost))
            .then(a.node.cmp(&b.node))
    }) else {
        return Err(PlanError::NoPath {
            iterations,
            tree_size: tree.len(),
        });
    };
    tree.push(TreeNode {
        pose: goal,
        parent: Some(best.node),
        edge: Edge::Curve(best.curve),
        length: best.length,
    });
    Ok(extract::planned(tree, iterations, goals.first_solution))
}

/// Iterations between looks at the best cost, besides every new connection to the goal.
const PROGRESS_EVERY: usize = 32;

/// A candidate final edge: from `node`, the curve to the goal pose, its length and its
/// cost. The best is chosen by the node's cost at the end, after all rewiring.
struct GoalEdge {
    node: usize,
    curve: Vec<Motion>,
    length: f64,
    cost: f64,
}

/// Every connection to the goal found so far, when the first was, and the best cost
/// over time.
struct Goals {
    edges: Vec<GoalEdge>,
    /// Seconds from the start to the first connection; NaN until there is one.
    first_solution: f64,
    progress: Progress,
}

impl Goals {
    fn new() -> Self {
        Self {
            edges: Vec::new(),
            first_solution: f64::NAN,
            progress: Progress::default(),
        }
    }

    /// Tries the exact Dubins curve from `node` to the goal pose; true when it is free.
    fn try_connect(
        &mut self,
        star: &Star<'_>,
        node: usize,
        goal: Pose,
        deadline: &Deadline,
    ) -> bool {
        let from = star.tree[node].pose;
        let Some(curve) = connect(star.world, star.radius, star.rho, from, goal) else {
            return false;
        };
        let length = planner_core::turning::time_cost(&curve, star.rho);
        let cost = length + star.price(from, &curve);
        self.edges.push(GoalEdge {
            node,
            curve,
            length,
            cost,
        });
        if self.first_solution.is_nan() {
            self.first_solution = deadline.elapsed();
        }
        true
    }

    fn note(&mut self, deadline: &Deadline, cost: &[f64]) {
        self.progress.note(deadline, cost, &self.edges);
    }
}

/// The best cost over time: a sample at each improvement found.
#[derive(Debug, Default)]
struct Progress {
    samples: Vec<(f64, f64)>,
}

impl Progress {
    fn note(&mut self, deadline: &Deadline, cost: &[f64], goal_edges: &[GoalEdge]) {
        let best = goal_edges
            .iter()
            .map(|e| cost[e.node] + e.cost)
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

/// The parent a new node hangs from: the curve from it and the cost through it.
struct Parent {
    node: usize,
    curve: Vec<Motion>,
    cost: f64,
}

/// The growing tree with each node's cost from the root and its children (for rewiring).
struct Star<'w> {
    world: &'w geometry::World,
    radius: f64,
    rho: f64,
    clearance: ClearanceCost,
    tree: Vec<TreeNode>,
    cost: Vec<f64>,
    children: Vec<Vec<usize>>,
    index: KdTree,
}

impl<'w> Star<'w> {
    fn new(problem: &Problem<'w>, rho: f64, clearance: ClearanceCost) -> Self {
        let start = problem.start();
        let mut index = KdTree::new();
        index.insert([start.x, start.y], 0);
        Self {
            world: problem.world(),
            radius: problem.radius(),
            rho,
            clearance,
            tree: vec![TreeNode::root(start)],
            cost: vec![0.0],
            children: vec![Vec::new()],
            index,
        }
    }

    /// The clearance's price of driving `motions` from `from` (0 when it is not priced).
    fn price(&self, from: Pose, motions: &[Motion]) -> f64 {
        self.clearance.extra(self.world, self.radius, from, motions)
    }

    /// Adds the extension's end as a node: hung from the cheapest collision-free of its
    /// neighbours within the shrinking RRT* radius (`gamma`, at most `max_radius`; in the
    /// plane, which Dubins cost is never below), which are then rewired through it.
    fn insert(&mut self, ext: Extension, gamma: f64, max_radius: f64) -> usize {
        let n = self.tree.len() as f64;
        let r = (gamma * (n.ln().max(1.0) / n).sqrt()).min(max_radius);
        let end = ext.end;
        let neighbours = self.index.within([end.x, end.y], r * r);
        let parent = self.choose_parent(ext, &neighbours);
        let new = self.add(end, parent);
        self.rewire(new, &neighbours);
        new
    }

    /// The cheapest collision-free parent among `neighbours` for the extension's end, by
    /// exact forward Dubins length (and its clearance's price).
    fn choose_parent(&self, ext: Extension, neighbours: &[usize]) -> Parent {
        let (near, end) = (ext.near, ext.end);
        let from = self.tree[near].pose;
        let mut parent = Parent {
            node: near,
            cost: self.cost[near] + ext.length + self.price(from, &ext.segs),
            curve: ext.segs,
        };
        let mut candidates: Vec<(f64, usize, Vec<Motion>)> = neighbours
            .iter()
            .filter(|&&k| k != near)
            .filter_map(|&k| {
                Dubins::shortest(self.tree[k].pose, end, self.rho)
                    .map(|d| (self.cost[k] + d.length(), k, d))
            })
            .filter(|(c, _, _)| *c < parent.cost)
            .map(|(c, k, d)| {
                let s: Vec<Motion> = d.motions().collect();
                (c + self.price(self.tree[k].pose, &s), k, s)
            })
            .filter(|(c, _, _)| *c < parent.cost)
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (c, k, s) in candidates {
            if self
                .world
                .motions_contact(self.tree[k].pose, &s, self.radius)
                .is_none()
            {
                parent = Parent {
                    node: k,
                    curve: s,
                    cost: c,
                };
                break;
            }
        }
        parent
    }

    /// Adds a node at `end` hanging from `parent`.
    fn add(&mut self, end: Pose, parent: Parent) -> usize {
        let new = self.tree.len();
        let edge_len = planner_core::turning::time_cost(&parent.curve, self.rho);
        self.tree.push(TreeNode {
            pose: end,
            parent: Some(parent.node),
            edge: Edge::Curve(parent.curve),
            length: edge_len,
        });
        self.cost.push(parent.cost);
        self.children.push(Vec::new());
        self.children[parent.node].push(new);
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
            let length = c + d.length();
            if length + 1e-9 >= self.cost[k] {
                continue;
            }
            let s: Vec<Motion> = d.motions().collect();
            let through = length + self.price(end, &s);
            if through + 1e-9 >= self.cost[k]
                || self.world.motions_contact(end, &s, self.radius).is_some()
            {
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
