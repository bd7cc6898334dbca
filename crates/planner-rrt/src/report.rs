//! The report's RRT (§2.3, contract §4): one iteration draws q_rand uniformly in the room,
//! takes the tree node nearest to it in (x, y) (a k-d tree), and extends that node with one
//! primitive — forward with probability `p_forward`, otherwise left or right with equal
//! odds (the report's two coin flips). The extension is rejected if the disk of the
//! inflation radius touches anything anywhere along the arc (an exact swept check,
//! [`geometry::World::first_contact`]) or if it ends within `duplicate_distance` of an
//! existing node. When an accepted extension passes within `goal_tolerance` of the goal it
//! is cut at its point nearest the goal, and that point is joined to the goal by a straight
//! segment (a turn in place, then a straight line, so the join is drivable by a unicycle).

use geometry::World;
use model::{Command, Motion, Pose, integrate};
use planner_core::{Deadline, Edge, PlanError, Planned, Problem, TreeNode};
use rand::{Rng, RngExt};

use crate::{KdTree, ReportConfig, extract};

/// Grows the report's RRT from the start until it reaches the goal, then extracts the
/// path with A*.
///
/// # Errors
/// [`PlanError::NoPath`] when `max_iterations` run out, [`PlanError::BadConfig`] for an
/// unusable configuration.
pub fn report<R: Rng + ?Sized>(
    problem: &Problem<'_>,
    config: &ReportConfig,
    rng: &mut R,
) -> Result<Planned, PlanError> {
    let deadline = Deadline::start(config.time_limit);
    config.validate()?;
    // The report samples the whole room; on a map only the connectivity check applies.
    problem.region()?;
    let mut growth = Growth::new(problem.start());
    let mut reached = false;
    let mut iterations = 0;
    while iterations < config.max_iterations && !reached {
        deadline.check(iterations)?;
        iterations += 1;
        let (near, primitive) = growth.draw(problem.world(), config, rng);
        reached = growth.extend(problem, config, near, primitive);
    }
    if !reached {
        return Err(PlanError::NoPath {
            iterations,
            tree_size: growth.tree.len(),
        });
    }

    Ok(extract::planned(
        growth.tree,
        iterations,
        deadline.elapsed(),
    ))
}

/// The report's tree as it grows, and the index of its nodes' positions.
struct Growth {
    tree: Vec<TreeNode>,
    index: KdTree,
}

impl Growth {
    fn new(start: Pose) -> Self {
        let mut index = KdTree::new();
        index.insert([start.x, start.y], 0);
        Self {
            tree: vec![TreeNode::root(start)],
            index,
        }
    }

    /// One iteration's draws, in the report's order: q_rand uniformly in the room (its
    /// nearest node is the one extended), then the primitive by the two coin flips.
    fn draw<R: Rng + ?Sized>(
        &self,
        world: &World,
        config: &ReportConfig,
        rng: &mut R,
    ) -> (usize, Motion) {
        let q = [
            world.origin()[0] + rng.random::<f64>() * world.width(),
            world.origin()[1] + rng.random::<f64>() * world.height(),
        ];
        let (near, _) = self
            .index
            .nearest(q)
            .expect("the tree always holds its root");
        let turn = config.turn.command;
        let primitive = if rng.random_bool(config.p_forward) {
            config.forward
        } else if rng.random_bool(0.5) {
            config.turn
        } else {
            Motion::new(Command::new(turn.v, -turn.omega), config.turn.duration)
        };
        (near, primitive)
    }

    /// Extends node `near` by `primitive` unless that touches something or ends on an
    /// existing node; true when the extension reached the goal and the tree now ends there.
    fn extend(
        &mut self,
        problem: &Problem<'_>,
        config: &ReportConfig,
        near: usize,
        primitive: Motion,
    ) -> bool {
        let (world, radius, goal) = (problem.world(), problem.radius(), problem.goal());
        let Motion { command, duration } = primitive;
        let from = self.tree[near].pose;
        if world
            .first_contact(from, command, duration, radius)
            .is_some()
        {
            return false;
        }
        let end = integrate(from, command, duration);
        let dup2 = config.duplicate_distance * config.duplicate_distance;
        if self
            .index
            .nearest([end.x, end.y])
            .is_some_and(|(_, d2)| d2 < dup2)
        {
            return false;
        }
        let (tau, miss) = closest_approach(from, command, duration, goal);
        if miss <= config.goal_tolerance
            && join_is_free(world, integrate(from, command, tau), goal, radius)
        {
            self.join_goal(near, command, tau, miss, goal);
            return true;
        }
        self.push(
            end,
            near,
            Edge::Motion(primitive),
            command.v.abs() * duration,
        );
        false
    }

    /// Ends the tree at the goal: the extension from `near` cut at `tau`, where it passes
    /// `miss` metres from the goal, then the straight join.
    fn join_goal(&mut self, near: usize, command: Command, tau: f64, miss: f64, goal: Pose) {
        let cut = integrate(self.tree[near].pose, command, tau);
        let mut parent = near;
        if tau > 0.0 {
            parent = self.push(
                cut,
                near,
                Edge::Motion(Motion::new(command, tau)),
                command.v.abs() * tau,
            );
        }
        let heading = (goal.y - cut.y).atan2(goal.x - cut.x);
        let goal_pose = if miss > 0.0 {
            Pose::new(goal.x, goal.y, heading)
        } else {
            Pose::new(goal.x, goal.y, cut.theta)
        };
        self.push(goal_pose, parent, Edge::Join, miss);
    }

    fn push(&mut self, pose: Pose, parent: usize, edge: Edge, length: f64) -> usize {
        let i = self.tree.len();
        self.tree.push(TreeNode {
            pose,
            parent: Some(parent),
            edge,
            length,
        });
        self.index.insert([pose.x, pose.y], i);
        i
    }
}

/// The straight join from `cut` to `goal` (a turn in place sweeps nothing for a disk).
fn join_is_free(world: &World, cut: Pose, goal: Pose, radius: f64) -> bool {
    let d = cut.distance(&goal);
    let heading = (goal.y - cut.y).atan2(goal.x - cut.x);
    world
        .first_contact(
            Pose::new(cut.x, cut.y, heading),
            Command::new(1.0, 0.0),
            d,
            radius,
        )
        .is_none()
}

/// The time in `[0, dt]` at which the motion from `pose` under `command` is nearest to
/// `target`'s position, and that distance. Exact for lines and arcs.
pub fn closest_approach(pose: Pose, command: Command, dt: f64, target: Pose) -> (f64, f64) {
    let dist = |tau: f64| integrate(pose, command, tau).distance(&target);
    let mut candidates = vec![0.0, dt];
    let Command { v, omega } = command;
    if omega.abs() * dt < 1e-9 {
        // A line: project the target onto it.
        if v != 0.0 {
            let (s, c) = pose.theta.sin_cos();
            let along = (target.x - pose.x) * c + (target.y - pose.y) * s;
            candidates.push((along / v).clamp(0.0, dt));
        }
    } else if v != 0.0 {
        // An arc about centre c = p + R(−sin θ, cos θ), R = v/ω: the point at heading φ is
        // c + R(sin φ, −cos φ). The nearest point to the target is the one on the ray from
        // c through the target, at φ* with (sin φ*, −cos φ*) = sign(R)(target − c)/|target − c|.
        let r = v / omega;
        let (cx, cy) = (pose.x - r * pose.theta.sin(), pose.y + r * pose.theta.cos());
        let (ux, uy) = (r.signum() * (target.x - cx), r.signum() * (target.y - cy));
        if ux != 0.0 || uy != 0.0 {
            let phi = ux.atan2(-uy);
            let period = 2.0 * std::f64::consts::PI / omega.abs();
            let tau = ((phi - pose.theta) / omega).rem_euclid(period);
            if tau <= dt {
                candidates.push(tau);
            }
        }
    }
    candidates
        .into_iter()
        .map(|tau| (tau, dist(tau)))
        .fold(
            (0.0, f64::INFINITY),
            |best, c| if c.1 < best.1 { c } else { best },
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_approach_on_a_line_and_an_arc() {
        let p = Pose::new(0.0, 0.0, 0.0);
        let (tau, d) = closest_approach(p, Command::new(0.5, 0.0), 10.0, Pose::new(2.0, 0.3, 0.0));
        assert!((tau - 4.0).abs() < 1e-12 && (d - 0.3).abs() < 1e-12);
        // Past the end of the segment the end is nearest.
        let (tau, _) = closest_approach(p, Command::new(0.5, 0.0), 1.0, Pose::new(2.0, 0.3, 0.0));
        assert_eq!(tau, 1.0);
        // Unit circle to the left about (0, 1); the target (1, 1) + (0.5, 0) is nearest at
        // the quarter turn, 0.5 m away.
        let (tau, d) = closest_approach(p, Command::new(1.0, 1.0), 3.0, Pose::new(1.5, 1.0, 0.0));
        assert!((tau - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{tau}");
        assert!((d - 0.5).abs() < 1e-12);
        // Turning right: circle about (0, −1), target (−1.5, −1) nearest at three quarters.
        let (tau, d) =
            closest_approach(p, Command::new(1.0, -1.0), 6.0, Pose::new(-1.5, -1.0, 0.0));
        assert!((tau - 1.5 * std::f64::consts::PI).abs() < 1e-12, "{tau}");
        assert!((d - 0.5).abs() < 1e-12);
    }
}
