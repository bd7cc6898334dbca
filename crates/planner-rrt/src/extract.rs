//! The report's second step (§2.4): A* over the graph the tree spans, from the root to the
//! goal node (the tree's last), with the straight-line distance to the goal as heuristic.
//! On a tree A* retraces parent pointers; it is kept because it is the report's method and
//! its expansion count is part of the plan report.

use ordered_float::OrderedFloat;
use planner_core::{Planned, TreeNode};

/// The planner's result for `tree`, whose last node is the goal.
pub(crate) fn planned(tree: Vec<TreeNode>, iterations: usize, first_solution_time: f64) -> Planned {
    let goal_index = tree.len() - 1;
    let goal = tree[goal_index].pose;
    let mut children = vec![Vec::new(); tree.len()];
    for (i, n) in tree.iter().enumerate() {
        if let Some(p) = n.parent {
            children[p].push(i);
        }
    }
    let (found, stats) = search_astar::astar_with_stats(
        &0usize,
        |&i| {
            children[i]
                .iter()
                .map(|&c| (c, OrderedFloat(tree[c].length)))
                .collect::<Vec<_>>()
        },
        |&i| OrderedFloat(tree[i].pose.distance(&goal)),
        |&i| i == goal_index,
    );
    let (path_nodes, _) = found.expect("the goal node hangs from the root, so A* reaches it");
    Planned {
        tree,
        path_nodes,
        iterations,
        astar_expanded: stats.expanded,
        first_solution_time,
        progress: Vec::new(),
    }
}
