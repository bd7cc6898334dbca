//! The tree a planner grew and the path it chose through it.

use std::fmt::Write as _;

use model::{Command, Motion, Pose, Robot, wrap_angle};

/// How a tree node was reached from its parent.
#[derive(Debug, Clone, PartialEq)]
pub enum Edge {
    /// The root has no edge.
    Root,
    /// One motion primitive (or the part of one up to the goal cut), as the report's RRT
    /// grows them.
    Motion(Motion),
    /// The report's straight join from the cut point to the goal: a turn in place, then a
    /// straight line, timed by [`Planned::motions`] at the robot's limits.
    Join,
    /// A sequence of motions at unit speed (a Dubins curve or part of one); drivable
    /// whenever each piece's curvature is at most 1/ρ.
    Curve(Vec<Motion>),
}

impl Edge {
    /// The tree file's name of the edge kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Edge::Root => "root",
            Edge::Motion(_) => "motion",
            Edge::Join => "join",
            Edge::Curve(_) => "curve",
        }
    }

    /// The motions of the edge as planned (none for the root and the join, which
    /// [`Planned::motions`] times from the robot).
    pub fn planned_motions(&self) -> &[Motion] {
        match self {
            Edge::Root | Edge::Join => &[],
            Edge::Motion(m) => std::slice::from_ref(m),
            Edge::Curve(ms) => ms,
        }
    }
}

/// A node of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeNode {
    /// Pose at the node.
    pub pose: Pose,
    /// Parent index (`None` for the root).
    pub parent: Option<usize>,
    /// How the parent reached it.
    pub edge: Edge,
    /// The edge's cost from the parent, in metres of driving time: its length, plus ρ
    /// for every radian the steered planners turn in place (turning at ω_max = v_max / ρ
    /// takes as long as driving ρ). For every other edge, its length (m).
    pub length: f64,
}

impl TreeNode {
    /// The root at `pose`.
    pub fn root(pose: Pose) -> Self {
        Self {
            pose,
            parent: None,
            edge: Edge::Root,
            length: 0.0,
        }
    }
}

/// What every planner returns: the nodes it grew (root first) and the ones its path runs
/// through, with the work it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// Every node grown, root first. A lattice planner, which grows no tree, gives the
    /// chain of its path.
    pub tree: Vec<TreeNode>,
    /// Tree indices of the path, root to goal; each is the parent of the next.
    pub path_nodes: Vec<usize>,
    /// Iterations (sampling planners) or expansions (search planners) run.
    pub iterations: usize,
    /// Nodes A* expanded to choose the path.
    pub astar_expanded: usize,
    /// Wall time from the start of planning until a path to the goal first existed (s);
    /// for information only, never written to deterministic outputs.
    pub first_solution_time: f64,
    /// An anytime planner's best path cost over time: (wall time since the start of
    /// planning (s), cost), each an improvement on the last; empty for the others. For
    /// information only, as `first_solution_time`.
    pub progress: Vec<(f64, f64)>,
}

/// Spins of the join are at the fastest rate the wheels allow, its straight at v_max.
fn join_motions(from: Pose, node: &TreeNode, robot: &Robot, out: &mut Vec<Motion>) {
    let turn = wrap_angle(node.pose.theta - from.theta);
    let spin = robot.omega_limit();
    if turn != 0.0 {
        out.push(Motion::new(
            Command::new(0.0, spin.copysign(turn)),
            turn.abs() / spin,
        ));
    }
    if node.length > 0.0 {
        out.push(Motion::new(
            Command::new(robot.v_max, 0.0),
            node.length / robot.v_max,
        ));
    }
}

impl Planned {
    /// Length of the path along the tree's edges (m); turns in place add nothing.
    pub fn path_length(&self) -> f64 {
        self.path_nodes
            .iter()
            .map(|&i| {
                let node = &self.tree[i];
                match &node.edge {
                    Edge::Root | Edge::Join => node.length,
                    edge => model::length(edge.planned_motions()),
                }
            })
            .sum()
    }

    /// The path as the motions a robot drives, from the root's pose. The join to the goal
    /// becomes a turn in place towards the goal, at the fastest spin the wheels allow, then
    /// a straight line at v_max.
    pub fn motions(&self, robot: &Robot) -> Vec<Motion> {
        let mut out = Vec::with_capacity(self.path_nodes.len() + 1);
        for &i in self.path_nodes.iter().skip(1) {
            let node = &self.tree[i];
            match &node.edge {
                Edge::Join => {
                    let from = self.tree[node.parent.expect("a join has a parent")].pose;
                    join_motions(from, node, robot, &mut out);
                }
                edge => out.extend_from_slice(edge.planned_motions()),
            }
        }
        out
    }

    /// The tree file: `index,parent,x,y,theta,edge,v,omega,duration,length,on_path,segments`,
    /// one row per node (parent −1 for the root). `edge` is `root`, `motion`, `join` or
    /// `curve`; `v,omega,duration` give a motion's command (a curve's first piece), and
    /// `segments` every piece of the edge as `v:omega:duration`, `;`-separated.
    pub fn tree_csv(&self) -> String {
        let mut text =
            String::from("index,parent,x,y,theta,edge,v,omega,duration,length,on_path,segments\n");
        let mut on_path = vec![false; self.tree.len()];
        for &i in &self.path_nodes {
            on_path[i] = true;
        }
        for (i, n) in self.tree.iter().enumerate() {
            let parent = n.parent.map_or(-1, |p| p as i64);
            let pieces = n.edge.planned_motions();
            let first = pieces.first().copied().unwrap_or_default();
            let list: Vec<String> = pieces
                .iter()
                .map(|m| format!("{}:{}:{}", m.command.v, m.command.omega, m.duration))
                .collect();
            let _ = writeln!(
                text,
                "{i},{parent},{},{},{},{},{},{},{},{},{},{}",
                n.pose.x,
                n.pose.y,
                n.pose.theta,
                n.edge.kind(),
                first.command.v,
                first.command.omega,
                first.duration,
                n.length,
                u8::from(on_path[i]),
                list.join(";")
            );
        }
        text
    }
}
