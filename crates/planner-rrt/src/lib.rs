//! The report's planner (§2.3–2.4): an RRT grown with unicycle motion primitives, A* over
//! the resulting graph, and the step that turns the chosen motions into a timed path the
//! wheels can drive.
//!
//! One iteration: draw q_rand uniformly in the room; take the tree node nearest to it in
//! (x, y) (a k-d tree); extend that node with one primitive — forward with probability
//! `p_forward`, otherwise left or right with equal odds (the report's two coin flips);
//! reject the extension if the disk of the inflation radius touches anything anywhere
//! along the arc (an exact swept check, [`geometry::World::first_contact`]) or if it ends
//! within `duplicate_distance` of an existing node. When an accepted extension passes
//! within `goal_tolerance` of the goal it is cut at its point nearest the goal, and that
//! point is joined to the goal by a straight segment (a turn in place, then a straight
//! line, so the join is drivable by a unicycle).
//!
//! All randomness comes from the generator the caller passes in: the same seed grows the
//! same tree.
//!
//! ```
//! use geometry::{Obstacle, World};
//! use model::{Pose, Robot};
//! use planner_rrt::{plan, Config, Problem};
//! use rand::SeedableRng;
//! let world = World::new(10.0, 10.0, vec![Obstacle::cylinder([4.0, 4.0], 0.5).unwrap()]).unwrap();
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! let problem = Problem::new(&world, robot, Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0)).unwrap();
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let out = plan(&problem, &Config::seed(&robot), &mut rng).unwrap();
//! assert!(out.path.end().distance(&Pose::new(9.0, 9.0, 0.0)) < 1e-9);
//! ```
#![warn(missing_docs)]

mod kdtree;
mod lattice;
pub mod smooth;
mod steered;
mod timing;

pub use kdtree::KdTree;
pub use lattice::LatticeConfig;
pub use timing::{Profile, Segment, TimingNote, segments_for, time_path, time_profiled};

use geometry::World;
use model::{Command, Pose, Robot, integrate};
use ordered_float::OrderedFloat;
use rand::Rng;

/// A motion primitive as the planner sees it: a command held for a duration. Its
/// geometry is what matters; [`time_path`] decides how fast the robot drives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Primitive {
    /// Driving velocity (m/s).
    pub v: f64,
    /// Steering velocity (rad/s); the right turn uses −omega.
    pub omega: f64,
    /// Duration (s).
    pub duration: f64,
}

/// Planner parameters. [`Config::seed`] gives the report's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Iteration budget (report: 10 000).
    pub max_iterations: usize,
    /// An extension passing this close to the goal ends the search (m; report: 0.1).
    pub goal_tolerance: f64,
    /// The straight primitive (report: v_max for 1 s, 0.26 m).
    pub forward: Primitive,
    /// The left-turn primitive; the right turn mirrors it (report: v_max, ω_max, 0.44 s).
    pub turn: Primitive,
    /// Probability of the straight primitive (report: 1/2).
    pub p_forward: f64,
    /// Extensions ending this close to an existing node are rejected (m; report: 1 mm).
    pub duplicate_distance: f64,
    /// Largest spacing of the path file's samples along the path (m).
    pub sample_spacing: f64,
    /// Turning radius of the Dubins planners and the smoother (m).
    pub rho: f64,
    /// Probability of sampling the goal pose (steered planners).
    pub goal_bias: f64,
    /// Longest extension of a steered planner (m).
    pub extend: f64,
    /// Iteration budget of `rrt-star`.
    pub star_iterations: usize,
    /// Wall-clock budget of `rrt-star`; `None` for iterations only (deterministic).
    pub time_budget: Option<std::time::Duration>,
    /// Shorten the path with Dubins shortcuts ([`smooth::shortcut`]) before timing it.
    pub smooth: bool,
    /// Resolution of the `lattice` planner.
    pub lattice: LatticeConfig,
    /// Velocity profile of the path file; `None` drives every motion at the highest
    /// drivable speed, as the report did.
    pub profile: Option<Profile>,
}

impl Config {
    /// The report's planner (SPEC §4) for `robot`: primitives at v_max, turns at ±ω_max for
    /// 0.44 s (≈ 0.8 rad, "about 45°"), forward 1 s.
    pub fn seed(robot: &Robot) -> Self {
        Self {
            max_iterations: 10_000,
            goal_tolerance: 0.1,
            forward: Primitive {
                v: robot.v_max,
                omega: 0.0,
                duration: 1.0,
            },
            turn: Primitive {
                v: robot.v_max,
                omega: robot.omega_max,
                duration: 0.44,
            },
            p_forward: 0.5,
            duplicate_distance: 1e-3,
            sample_spacing: 0.05,
            // The report's turning primitive's radius, v_max / ω_max.
            rho: robot.v_max / robot.omega_max,
            goal_bias: 0.1,
            extend: 1.5,
            star_iterations: 1500,
            time_budget: None,
            smooth: false,
            lattice: LatticeConfig::DEFAULT,
            profile: None,
        }
    }

    fn validate(&self) -> Result<(), PlanError> {
        let bad = |what: &str| Err(PlanError::BadConfig(what.to_string()));
        if self.max_iterations == 0 {
            return bad("max_iterations must be at least 1");
        }
        if !(self.goal_tolerance.is_finite() && self.goal_tolerance > 0.0) {
            return bad("goal_tolerance must be a positive finite number");
        }
        for (name, p) in [("forward", self.forward), ("turn", self.turn)] {
            if !(p.v.is_finite()
                && p.v > 0.0
                && p.omega.is_finite()
                && p.duration.is_finite()
                && p.duration > 0.0)
            {
                return bad(&format!(
                    "the {name} primitive needs v > 0, a finite omega and a duration > 0"
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.p_forward) {
            return bad("p_forward must lie in [0, 1]");
        }
        if !(self.duplicate_distance >= 0.0 && self.duplicate_distance.is_finite()) {
            return bad("duplicate_distance must be a non-negative finite number");
        }
        if !(self.sample_spacing.is_finite() && self.sample_spacing > 0.0) {
            return bad("sample_spacing must be a positive finite number");
        }
        if !(self.rho.is_finite() && self.rho > 0.0) {
            return bad("rho must be a positive finite number");
        }
        if !(0.0..1.0).contains(&self.goal_bias) {
            return bad("goal_bias must lie in [0, 1)");
        }
        if !(self.extend.is_finite() && self.extend > 0.0) {
            return bad("extend must be a positive finite number");
        }
        Ok(())
    }
}

/// A validated planning problem: the room, the robot, and start and goal poses whose
/// positions lie in C_free (the room shrunk and the obstacles grown by the inflation).
#[derive(Debug, Clone, Copy)]
pub struct Problem<'w> {
    world: &'w World,
    robot: Robot,
    start: Pose,
    goal: Pose,
}

/// Why planning did not produce a path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The start or goal is outside the room or not finite.
    #[error("the {which} ({x}, {y}) is outside the {width} × {height} m room")]
    OutsideRoom {
        /// `"start"` or `"goal"`.
        which: &'static str,
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
        /// Room width (m).
        width: f64,
        /// Room height (m).
        height: f64,
    },
    /// The start or goal is inside a C-obstacle or closer to a wall than the inflation.
    #[error(
        "the {which} ({x}, {y}) is inside a C-obstacle: {distance:.3} m from {near}, closer than the inflation radius {inflation} m"
    )]
    InCollision {
        /// `"start"` or `"goal"`.
        which: &'static str,
        /// x (m).
        x: f64,
        /// y (m).
        y: f64,
        /// Distance to the nearest obstacle or wall (m).
        distance: f64,
        /// What is nearest: `"obstacles[i]"` or `"a wall"`.
        near: String,
        /// Inflation radius (m).
        inflation: f64,
    },
    /// The configuration cannot be used.
    #[error("planner configuration: {0}")]
    BadConfig(String),
    /// The iteration budget ran out before the tree reached the goal.
    #[error("no path found in {iterations} iterations (tree of {tree_size} nodes)")]
    NoPath {
        /// Iterations run.
        iterations: usize,
        /// Nodes in the tree when the budget ran out.
        tree_size: usize,
    },
}

impl<'w> Problem<'w> {
    /// Checks that start and goal are finite, inside the room and in C_free.
    ///
    /// # Errors
    /// [`PlanError::OutsideRoom`] or [`PlanError::InCollision`], naming which end.
    pub fn new(world: &'w World, robot: Robot, start: Pose, goal: Pose) -> Result<Self, PlanError> {
        for (which, p) in [("start", start), ("goal", goal)] {
            if !p.is_finite() || !world.contains(p.x, p.y) {
                return Err(PlanError::OutsideRoom {
                    which,
                    x: p.x,
                    y: p.y,
                    width: world.width(),
                    height: world.height(),
                });
            }
            let (distance, nearest) = world.nearest(p.x, p.y);
            if distance < robot.inflation {
                let near =
                    nearest.map_or_else(|| "a wall".to_string(), |i| format!("obstacles[{i}]"));
                return Err(PlanError::InCollision {
                    which,
                    x: p.x,
                    y: p.y,
                    distance,
                    near,
                    inflation: robot.inflation,
                });
            }
        }
        Ok(Self {
            world,
            robot,
            start,
            goal,
        })
    }

    /// The room.
    pub fn world(&self) -> &'w World {
        self.world
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Start pose.
    pub fn start(&self) -> Pose {
        self.start
    }

    /// Goal pose (the planner aims at its position; the tracker's posture regulator
    /// brings the heading).
    pub fn goal(&self) -> Pose {
        self.goal
    }
}

/// How a tree node was reached from its parent.
#[derive(Debug, Clone, PartialEq)]
pub enum Edge {
    /// The root has no edge.
    Root,
    /// A primitive (or the part of one up to the goal cut) held for `duration`.
    Motion {
        /// The primitive's command, as the planner grew it.
        command: Command,
        /// How long it was held (s).
        duration: f64,
    },
    /// The straight join from the cut point to the goal.
    Join,
    /// A sequence of constant-command pieces (a Dubins curve or part of one), each at the
    /// planner's speed; drivable whenever each piece's curvature is at most 1/ρ.
    Curve {
        /// The pieces, in driving order.
        segments: Vec<Segment>,
    },
}

/// A node of the RRT.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeNode {
    /// Pose at the node.
    pub pose: Pose,
    /// Parent index (`None` for the root).
    pub parent: Option<usize>,
    /// How the parent reached it.
    pub edge: Edge,
    /// Length of the edge from the parent (m): the A* edge cost.
    pub length: f64,
}

/// What [`plan`] found.
#[derive(Debug, Clone)]
pub struct PlanOutput {
    /// Every node grown, root first; the goal node is last.
    pub tree: Vec<TreeNode>,
    /// Children of each node (the graph A* searched).
    pub children: Vec<Vec<usize>>,
    /// Tree indices of the path A* extracted, root to goal.
    pub path_nodes: Vec<usize>,
    /// The timed path (the path file's content).
    pub path: model::Path,
    /// Iterations used.
    pub iterations: usize,
    /// Nodes expanded by A*.
    pub astar_expanded: usize,
    /// Where the timing had to slow a primitive down to respect the wheel limit.
    pub notes: Vec<TimingNote>,
    /// Wall time from the start of planning until a path to the goal first existed (s);
    /// for information only, never written to deterministic outputs.
    pub first_solution_time: f64,
}

impl PlanOutput {
    /// Length of the extracted path along the tree's edges (m).
    pub fn path_length(&self) -> f64 {
        self.path_nodes.iter().map(|&i| self.tree[i].length).sum()
    }

    /// The tree file: `index,parent,x,y,theta,edge,v,omega,duration,length,on_path,segments`,
    /// one row per node (parent −1 for the root). `edge` is `root`, `motion`, `join` or
    /// `curve`; `v,omega,duration` give a motion's command (a curve's first piece), and
    /// `segments` every piece of the edge as `v:omega:duration`, `;`-separated.
    pub fn tree_csv(&self) -> String {
        use std::fmt::Write as _;
        let mut text =
            String::from("index,parent,x,y,theta,edge,v,omega,duration,length,on_path,segments\n");
        let mut on_path = vec![false; self.tree.len()];
        for &i in &self.path_nodes {
            on_path[i] = true;
        }
        for (i, n) in self.tree.iter().enumerate() {
            let parent = n.parent.map_or(-1, |p| p as i64);
            let pieces: Vec<Segment> = match &n.edge {
                Edge::Root | Edge::Join => Vec::new(),
                &Edge::Motion { command, duration } => vec![Segment { command, duration }],
                Edge::Curve { segments } => segments.clone(),
            };
            let kind = match n.edge {
                Edge::Root => "root",
                Edge::Motion { .. } => "motion",
                Edge::Join => "join",
                Edge::Curve { .. } => "curve",
            };
            let first = pieces.first().map_or((0.0, 0.0, 0.0), |s| {
                (s.command.v, s.command.omega, s.duration)
            });
            let list: Vec<String> = pieces
                .iter()
                .map(|s| format!("{}:{}:{}", s.command.v, s.command.omega, s.duration))
                .collect();
            let _ = writeln!(
                text,
                "{i},{parent},{},{},{},{kind},{},{},{},{},{},{}",
                n.pose.x,
                n.pose.y,
                n.pose.theta,
                first.0,
                first.1,
                first.2,
                n.length,
                u8::from(on_path[i]),
                list.join(";")
            );
        }
        text
    }
}

/// The planners, by the names the scenario file and `--planner` use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// The report's RRT with motion primitives ([`plan`]).
    RrtSeed,
    /// Steered RRT on Dubins curves with goal bias and an exact goal connection.
    Rrt,
    /// RRT* on Dubins curves: rewiring, anytime within its budget.
    RrtStar,
    /// A* over a state lattice of Dubins primitives, with an analytic goal expansion.
    Lattice,
}

impl Algorithm {
    /// Every planner.
    pub const ALL: [Algorithm; 4] = [
        Algorithm::RrtSeed,
        Algorithm::Rrt,
        Algorithm::RrtStar,
        Algorithm::Lattice,
    ];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::RrtSeed => "rrt-seed",
            Algorithm::Rrt => "rrt",
            Algorithm::RrtStar => "rrt-star",
            Algorithm::Lattice => "lattice",
        }
    }

    /// The planner called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// Plans with `algorithm`.
///
/// # Errors
/// As [`plan`].
pub fn plan_with<R: Rng + ?Sized>(
    algorithm: Algorithm,
    problem: &Problem<'_>,
    config: &Config,
    rng: &mut R,
) -> Result<PlanOutput, PlanError> {
    config.validate()?;
    let grown = match algorithm {
        Algorithm::RrtSeed => return plan(problem, config, rng),
        Algorithm::Rrt => steered::rrt(problem, config, rng)?,
        Algorithm::RrtStar => steered::rrt_star(problem, config, rng)?,
        Algorithm::Lattice => {
            let (tree, expansions, expanded, first) = lattice::plan(problem, config)?;
            // A* ran in the lattice; the chain it returns needs no second search.
            let mut out = finish(problem, config, tree, expansions, first);
            out.astar_expanded = expanded;
            return Ok(out);
        }
    };
    if !grown.reached {
        return Err(PlanError::NoPath {
            iterations: grown.iterations,
            tree_size: grown.tree.len(),
        });
    }
    Ok(finish(
        problem,
        config,
        grown.tree,
        grown.iterations,
        grown.first_solution,
    ))
}

/// Extracts the path from a tree whose last node is the goal with A*, optionally smooths
/// it, and times it.
fn finish(
    problem: &Problem<'_>,
    config: &Config,
    tree: Vec<TreeNode>,
    iterations: usize,
    first_solution_time: f64,
) -> PlanOutput {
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
    let mut segments = segments_for(&tree, &path_nodes, &problem.robot);
    if config.smooth {
        segments = smooth::shortcut(
            problem.world,
            problem.robot.inflation,
            config.rho,
            problem.start,
            &segments,
        );
    }
    let (path, notes) = match &config.profile {
        None => time_path(
            problem.start,
            &segments,
            &problem.robot,
            config.sample_spacing,
        ),
        Some(profile) => (
            time_profiled(
                problem.start,
                &segments,
                &problem.robot,
                config.sample_spacing,
                profile,
            ),
            Vec::new(),
        ),
    };
    PlanOutput {
        tree,
        children,
        path_nodes,
        path,
        iterations,
        astar_expanded: stats.expanded,
        notes,
        first_solution_time,
    }
}

/// Grows the report's RRT from the start until it reaches the goal, then extracts the
/// path with A* and times it.
///
/// # Errors
/// [`PlanError::NoPath`] when `max_iterations` run out, [`PlanError::BadConfig`] for an
/// unusable configuration.
pub fn plan<R: Rng + ?Sized>(
    problem: &Problem<'_>,
    config: &Config,
    rng: &mut R,
) -> Result<PlanOutput, PlanError> {
    let started = std::time::Instant::now();
    config.validate()?;
    let world = problem.world;
    let radius = problem.robot.inflation;
    let goal = problem.goal;
    let mut tree = vec![TreeNode {
        pose: problem.start,
        parent: None,
        edge: Edge::Root,
        length: 0.0,
    }];
    let mut index = KdTree::new();
    index.insert([problem.start.x, problem.start.y], 0);
    let turn_left = Command::new(config.turn.v, config.turn.omega);
    let turn_right = Command::new(config.turn.v, -config.turn.omega);
    let forward = Command::new(config.forward.v, config.forward.omega);
    let dup2 = config.duplicate_distance * config.duplicate_distance;

    let mut reached = false;
    let mut iterations = 0;
    while iterations < config.max_iterations && !reached {
        iterations += 1;
        let q = [
            rng.random::<f64>() * world.width(),
            rng.random::<f64>() * world.height(),
        ];
        let (near, _) = index.nearest(q).expect("the tree always holds its root");
        let (command, duration) = if rng.random_bool(config.p_forward) {
            (forward, config.forward.duration)
        } else if rng.random_bool(0.5) {
            (turn_left, config.turn.duration)
        } else {
            (turn_right, config.turn.duration)
        };
        let from = tree[near].pose;
        if world
            .first_contact(from, command, duration, radius)
            .is_some()
        {
            continue;
        }
        let end = integrate(from, command, duration);
        if index
            .nearest([end.x, end.y])
            .is_some_and(|(_, d2)| d2 < dup2)
        {
            continue;
        }
        let (tau, miss) = closest_approach(from, command, duration, goal);
        if miss <= config.goal_tolerance {
            let cut = integrate(from, command, tau);
            if join_is_free(world, cut, goal, radius) {
                let mut parent = near;
                if tau > 0.0 {
                    parent = push(
                        &mut tree,
                        &mut index,
                        cut,
                        near,
                        Edge::Motion {
                            command,
                            duration: tau,
                        },
                        command.v.abs() * tau,
                    );
                }
                let heading = (goal.y - cut.y).atan2(goal.x - cut.x);
                let goal_pose = if miss > 0.0 {
                    Pose::new(goal.x, goal.y, heading)
                } else {
                    Pose::new(goal.x, goal.y, cut.theta)
                };
                push(&mut tree, &mut index, goal_pose, parent, Edge::Join, miss);
                reached = true;
                continue;
            }
        }
        push(
            &mut tree,
            &mut index,
            end,
            near,
            Edge::Motion { command, duration },
            command.v.abs() * duration,
        );
    }
    if !reached {
        return Err(PlanError::NoPath {
            iterations,
            tree_size: tree.len(),
        });
    }

    Ok(finish(
        problem,
        config,
        tree,
        iterations,
        started.elapsed().as_secs_f64(),
    ))
}

fn push(
    tree: &mut Vec<TreeNode>,
    index: &mut KdTree,
    pose: Pose,
    parent: usize,
    edge: Edge,
    length: f64,
) -> usize {
    let i = tree.len();
    tree.push(TreeNode {
        pose,
        parent: Some(parent),
        edge,
        length,
    });
    index.insert([pose.x, pose.y], i);
    i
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
