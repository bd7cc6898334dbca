//! `rrt`: a steered RRT on Dubins curves that stops at its first solution. From every new
//! node it tries the exact Dubins curve to the goal pose, heading included; the start tries
//! it first, so an open room is solved in one curve.

use planner_core::{Deadline, Edge, PlanError, Planned, Problem, TreeNode};
use rand::Rng;

use crate::steer::{Extension, Sampler, connect, extend};
use crate::{KdTree, SteeredConfig, extract};

/// Grows the tree until a node connects to the goal pose, then extracts the path with A*.
///
/// # Errors
/// [`PlanError::NoPath`] when `max_iterations` run out, [`PlanError::BadConfig`] for an
/// unusable configuration.
pub fn rrt<R: Rng + ?Sized>(
    problem: &Problem<'_>,
    config: &SteeredConfig,
    rng: &mut R,
) -> Result<Planned, PlanError> {
    let deadline = Deadline::start(config.time_limit);
    config.validate()?;
    let sampler = Sampler::new(problem)?;
    let world = problem.world();
    let radius = problem.robot().inflation;
    let (start, goal) = (problem.start(), problem.goal());
    let rho = config.rho;
    let mut tree = vec![TreeNode::root(start)];
    let mut index = KdTree::new();
    index.insert([start.x, start.y], 0);
    if let Some(segs) = connect(world, radius, rho, start, goal) {
        let l = planner_core::turning::time_cost(&segs, config.rho);
        tree.push(TreeNode {
            pose: goal,
            parent: Some(0),
            edge: Edge::Curve(segs),
            length: l,
        });
        return Ok(extract::planned(tree, 0, deadline.elapsed()));
    }
    for it in 1..=config.max_iterations {
        deadline.check(it - 1)?;
        let Some(Extension {
            near,
            segs,
            length: l,
            end,
        }) = extend(problem, config, &tree, &index, &sampler, rng)
        else {
            continue;
        };
        let new = tree.len();
        tree.push(TreeNode {
            pose: end,
            parent: Some(near),
            edge: Edge::Curve(segs),
            length: l,
        });
        index.insert([end.x, end.y], new);
        if let Some(segs) = connect(world, radius, rho, end, goal) {
            let l = planner_core::turning::time_cost(&segs, config.rho);
            tree.push(TreeNode {
                pose: goal,
                parent: Some(new),
                edge: Edge::Curve(segs),
                length: l,
            });
            return Ok(extract::planned(tree, it, deadline.elapsed()));
        }
    }
    Err(PlanError::NoPath {
        iterations: config.max_iterations,
        tree_size: tree.len(),
    })
}
