//! `rrt-star`: RRT* on Dubins curves. Each new node takes the cheapest collision-free
//! parent among its neighbours and then rewires the neighbours it reaches more cheaply;
//! every connection to the goal pose is kept, and the cheapest (after all rewiring) wins.
//! Anytime: it runs for `star_iterations` or until `time_budget`.
//!
//! Dubins distance is asymmetric: every cost here is the length of the curve in the
//! direction the robot will drive it — parent to child when choosing a parent, new node to
//! neighbour when rewiring — never a symmetric stand-in.

use std::time::Instant;

use model::{Dubins, Motion};
use planner_core::{Edge, PlanError, Planned, Problem, TreeNode};
use rand::Rng;

use crate::steer::{Extension, connect, curve, extend};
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
    let started = Instant::now();
    config.validate()?;
    let world = problem.world();
    let radius = problem.robot().inflation;
    let (start, goal) = (problem.start(), problem.goal());
    let rho = config.rho;
    let mut tree = vec![TreeNode::root(start)];
    let mut cost = vec![0.0];
    let mut children: Vec<Vec<usize>> = vec![Vec::new()];
    let mut index = KdTree::new();
    index.insert([start.x, start.y], 0);
    // Candidate final edges: (node, curve to the goal, its length); the best is chosen
    // by the node's cost at the end, after all rewiring.
    let mut goal_edges: Vec<(usize, Vec<Motion>, f64)> = Vec::new();
    let mut first_solution = f64::NAN;
    if let Some(segs) = connect(world, radius, rho, start, goal) {
        let l = model::length(&segs);
        goal_edges.push((0, segs, l));
        first_solution = started.elapsed().as_secs_f64();
    }
    let mut iterations = 0;
    let gamma = 2.5 * (world.width() * world.height() / std::f64::consts::PI).sqrt();
    while iterations < config.star_iterations {
        if config.time_budget.is_some_and(|b| started.elapsed() >= b) {
            break;
        }
        iterations += 1;
        let Some(Extension {
            near,
            segs,
            length: l,
            end,
        }) = extend(problem, config, &tree, &index, rng)
        else {
            continue;
        };
        // Neighbours within the shrinking RRT* radius (in the plane; Dubins cost ≥ it).
        let n = tree.len() as f64;
        let r = (gamma * (n.ln().max(1.0) / n).sqrt()).min(3.0 * config.extend);
        let neighbours = index.within([end.x, end.y], r * r);
        // Choose the cheapest collision-free parent, by exact forward Dubins length.
        let mut parent = (near, segs, cost[near] + l);
        let mut candidates: Vec<(f64, usize, Dubins)> = neighbours
            .iter()
            .filter(|&&k| k != near)
            .filter_map(|&k| {
                Dubins::shortest(tree[k].pose, end, rho).map(|d| (cost[k] + d.length(), k, d))
            })
            .filter(|(c, _, _)| *c < parent.2)
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (c, k, d) in candidates {
            let s = curve(&d);
            if world.motions_free(tree[k].pose, &s, radius).is_some() {
                parent = (k, s, c);
                break;
            }
        }
        let new = tree.len();
        let (p, s, c) = parent;
        let edge_len = model::length(&s);
        tree.push(TreeNode {
            pose: end,
            parent: Some(p),
            edge: Edge::Curve(s),
            length: edge_len,
        });
        cost.push(c);
        children.push(Vec::new());
        children[p].push(new);
        index.insert([end.x, end.y], new);
        // Rewire: neighbours reached more cheaply through the new node.
        for &k in &neighbours {
            if k == 0 || k == p {
                continue;
            }
            let Some(d) = Dubins::shortest(end, tree[k].pose, rho) else {
                continue;
            };
            let through = c + d.length();
            if through + 1e-9 >= cost[k] {
                continue;
            }
            let s = curve(&d);
            if world.motions_free(end, &s, radius).is_none() {
                continue;
            }
            let old = tree[k].parent.expect("not the root");
            children[old].retain(|&x| x != k);
            children[new].push(k);
            tree[k].parent = Some(new);
            tree[k].length = model::length(&s);
            tree[k].edge = Edge::Curve(s);
            // Propagate the saving down the subtree.
            let delta = cost[k] - through;
            let mut stack = vec![k];
            while let Some(x) = stack.pop() {
                cost[x] -= delta;
                stack.extend(children[x].iter().copied());
            }
        }
        if let Some(s) = connect(world, radius, rho, end, goal) {
            let l = model::length(&s);
            goal_edges.push((new, s, l));
            if first_solution.is_nan() {
                first_solution = started.elapsed().as_secs_f64();
            }
        }
    }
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
