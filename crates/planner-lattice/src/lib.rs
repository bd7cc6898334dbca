//! `lattice`: A* ([`search_astar`]) over a state lattice — positions on a square grid,
//! headings in equal steps — whose edges are motion primitives that join lattice states
//! exactly (the Hybrid-A* / state-lattice idea behind Nav2's Smac planners).
//!
//! - **Primitives**: for every start heading, the exact Dubins curves (radius ρ) to the
//!   lattice states a few cells ahead (within 30° of straight on) whose heading differs by
//!   at most one step, kept when they are at most 25 % longer than the straight line. They are computed once per
//!   problem and translated; their curvature never exceeds 1/ρ, so every path is drivable.
//! - **Start and goal** lie off the lattice: the start joins nearby lattice states by
//!   exact Dubins curves, and every expansion near the goal tries the exact Dubins curve
//!   to the goal pose (the analytic expansion), heading included.
//! - **Heuristic**: the larger of the obstacle-free Dubins distance to the goal and a
//!   grid distance through C_free (Dijkstra from the goal on the lattice's cells, a cell
//!   blocked only when it lies wholly inside a C-obstacle, 16-connected) divided by 1.0275
//!   — the most such a grid path overstates a curve's length — less two cell diagonals. Both are
//!   lower bounds on the remaining length of any lattice path, so the heuristic is
//!   admissible.
//!
//! The search is lazy ([`search_astar::astar_lazy`]): primitives are proposed with their
//! exact lengths and collision-checked only when A* is about to use one.
//!
//! Deterministic: no randomness at all. It grows no tree: its [`Planned`] holds the chain
//! of lattice states on its path.
//!
//! ```
//! use geometry::World;
//! use model::{Pose, Robot};
//! use planner_core::Problem;
//! use planner_lattice::{LatticeConfig, plan};
//! let room = World::new(6.0, 4.0, vec![]).unwrap();
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! let goal = Pose::new(5.0, 3.0, 1.0);
//! let problem = Problem::new(&room, robot, Pose::new(1.0, 1.0, 0.0), goal).unwrap();
//! let planned = plan(&problem, &LatticeConfig::for_robot(&robot)).unwrap();
//! assert_eq!(planned.tree.last().unwrap().pose, goal);
//! ```
#![warn(missing_docs)]

use std::f64::consts::TAU;

use geometry::World;
use model::{Dubins, Motion, Pose, Robot};
use ordered_float::OrderedFloat;
use planner_core::{Deadline, Edge, PlanError, Planned, Problem, TreeNode, positive};

/// The lattice planner's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeConfig {
    /// Turning radius of the primitives (m).
    pub rho: f64,
    /// Grid spacing (m).
    pub cell: f64,
    /// Number of heading steps in a full turn.
    pub headings: usize,
    /// Farthest primitive end, in cells.
    pub reach: i32,
    /// Expansion budget.
    pub max_expansions: usize,
    /// Wall-clock limit; `None` for none.
    pub time_limit: Option<std::time::Duration>,
}

impl LatticeConfig {
    /// For `robot`: ρ = v_max / ω_max; 25 cm cells, 8 headings (45°), primitives up to 2
    /// cells away: the fastest of the resolutions measured on the seed layouts (the
    /// smoother then removes the lattice's corners).
    pub fn for_robot(robot: &Robot) -> Self {
        Self {
            rho: robot.v_max / robot.omega_max,
            cell: 0.25,
            headings: 8,
            reach: 2,
            max_expansions: 1_000_000,
            time_limit: Some(planner_core::DEFAULT_TIME_LIMIT),
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`PlanError::BadConfig`] naming the field.
    pub fn validate(&self) -> Result<(), PlanError> {
        positive("rho", self.rho)?;
        positive("cell", self.cell)?;
        if !(1..=u16::MAX as usize).contains(&self.headings) {
            return Err(PlanError::bad_config("headings", "must lie in 1..=65535"));
        }
        if self.reach < 1 {
            return Err(PlanError::bad_config("reach", "must be at least 1"));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Node {
    Start,
    State(i32, i32, u16),
    Goal,
}

struct Primitive {
    dx: i32,
    dy: i32,
    heading: u16,
    length: f64,
    motions: Vec<Motion>,
}

struct Lattice<'a> {
    world: &'a World,
    radius: f64,
    rho: f64,
    cfg: LatticeConfig,
    start: Pose,
    goal: Pose,
    /// primitives[h]: from heading h.
    primitives: Vec<Vec<Primitive>>,
    /// Grid distance to the goal per cell (m), for the heuristic.
    grid: Vec<f64>,

    /// Where lattice state (0, 0) sits: the room's corner.
    origin: [f64; 2],
    nx: i32,
    ny: i32,
}

impl Lattice<'_> {
    fn heading(&self, h: u16) -> f64 {
        h as f64 * TAU / self.cfg.headings as f64
    }

    fn pose(&self, node: Node) -> Pose {
        match node {
            Node::Start => self.start,
            Node::Goal => self.goal,
            Node::State(i, j, h) => Pose::new(
                self.origin[0] + i as f64 * self.cfg.cell,
                self.origin[1] + j as f64 * self.cfg.cell,
                self.heading(h),
            ),
        }
    }

    fn cell_index(&self, x: f64, y: f64) -> Option<usize> {
        let (i, j) = (
            ((x - self.origin[0]) / self.cfg.cell).round() as i32,
            ((y - self.origin[1]) / self.cfg.cell).round() as i32,
        );
        (i >= 0 && j >= 0 && i < self.nx && j < self.ny).then(|| (j * self.nx + i) as usize)
    }

    fn heuristic(&self, node: Node) -> f64 {
        let p = self.pose(node);
        if node == Node::Goal {
            return 0.0;
        }
        // Near the goal the turning radius dominates; far away the grid does, and the
        // Dubins distance (six closed forms) is not worth its cost.
        let near = p.distance(&self.goal) < 4.0 * self.rho + 2.0 * self.cfg.cell;
        let dubins = if near {
            Dubins::shortest(p, self.goal, self.rho).map_or(0.0, |d| d.length())
        } else {
            p.distance(&self.goal)
        };
        let grid = self.cell_index(p.x, p.y).map_or(0.0, |k| self.grid[k]);
        let grid_bound =
            grid / planner_visibility::GRID_STRETCH - 2.0 * std::f64::consts::SQRT_2 * self.cfg.cell;
        dubins.max(grid_bound).max(0.0)
    }
}

/// Builds the primitives for every start heading.
fn primitives(cfg: &LatticeConfig, rho: f64) -> Vec<Vec<Primitive>> {
    let n = cfg.headings as i32;
    (0..n)
        .map(|h0| {
            let theta0 = h0 as f64 * TAU / n as f64;
            let mut out = Vec::new();
            for dx in -cfg.reach..=cfg.reach {
                for dy in -cfg.reach..=cfg.reach {
                    if dx == 0 && dy == 0 {
                        continue;
                    }
                    for dh in -1..=1 {
                        let h1 = (h0 + dh).rem_euclid(n) as u16;
                        let goal = Pose::new(
                            dx as f64 * cfg.cell,
                            dy as f64 * cfg.cell,
                            h1 as f64 * TAU / n as f64,
                        );
                        let Some(d) = Dubins::shortest(Pose::new(0.0, 0.0, theta0), goal, rho)
                        else {
                            continue;
                        };
                        let straight = (goal.x).hypot(goal.y);
                        // Ends within 30° of straight ahead: the sideways S-curves are
                        // compositions of these, and each primitive costs a collision check.
                        let ahead = model::wrap_angle(goal.y.atan2(goal.x) - theta0).abs()
                            <= std::f64::consts::FRAC_PI_6 + 1e-9;
                        if ahead && d.length() <= 1.25 * straight {
                            out.push(Primitive {
                                dx,
                                dy,
                                heading: h1,
                                length: d.length(),
                                motions: d.motions().collect(),
                            });
                        }
                    }
                }
            }
            out
        })
        .collect()
}

/// Plans on the lattice with lazy A*; `problem`'s goal heading is reached exactly.
///
/// # Errors
/// [`PlanError::NoPath`] when the search exhausts the lattice or its expansion budget,
/// [`PlanError::BadConfig`] for an unusable configuration.
pub fn plan(problem: &Problem<'_>, config: &LatticeConfig) -> Result<Planned, PlanError> {
    let deadline = Deadline::start(config.time_limit);
    config.validate()?;
    problem.region()?;
    let lattice = Lattice::new(problem, *config, &deadline)?;
    let mut expansions = 0usize;
    let out_of_time = std::cell::Cell::new(false);
    // Edges are proposed with their exact lengths and checked for collision only when A*
    // is about to use one (lazy A*): most proposed primitives are never used.
    let (found, stats) = search_astar::astar_lazy(
        &Node::Start,
        |node: &Node| {
            expansions += 1;
            // Out of budget or time, the search drains its open list without growing it.
            if expansions > config.max_expansions || out_of_time.get() {
                return Vec::new();
            }
            if expansions.is_multiple_of(64) && deadline.check(expansions).is_err() {
                out_of_time.set(true);
                return Vec::new();
            }
            lattice.successors(*node, expansions)
        },
        // Out of time, no edge is worth checking: the open list drains at once.
        |from: &Node, to: &Node| !out_of_time.get() && lattice.valid(*from, *to),
        |n| OrderedFloat(lattice.heuristic(*n)),
        |n| *n == Node::Goal,
    );
    if out_of_time.get() {
        // Time only goes on: the clock still says so.
        deadline.check(expansions)?;
    }
    let Some((nodes, _)) = found else {
        return Err(PlanError::NoPath {
            iterations: expansions,
            tree_size: expansions,
        });
    };
    let first_solution = deadline.elapsed();
    let tree = lattice.chain(&nodes);
    Ok(Planned {
        path_nodes: (0..tree.len()).collect(),
        tree,
        iterations: expansions,
        astar_expanded: stats.expanded,
        first_solution_time: first_solution,
    })
}

impl<'a> Lattice<'a> {
    fn new(
        problem: &Problem<'a>,
        cfg: LatticeConfig,
        deadline: &Deadline,
    ) -> Result<Self, PlanError> {
        let world = problem.world();
        let nx = (world.width() / cfg.cell).floor() as i32 + 1;
        let ny = (world.height() / cfg.cell).floor() as i32 + 1;
        Ok(Lattice {
            world,
            radius: problem.radius(),
            rho: cfg.rho,
            cfg,
            start: problem.start(),
            goal: problem.goal(),
            primitives: primitives(&cfg, cfg.rho),
            grid: planner_visibility::grid_distances(
                world,
                problem.radius(),
                cfg.cell,
                [problem.goal().x, problem.goal().y],
                (nx, ny),
                &mut || deadline.check(0).is_ok(),
            )
            .ok_or_else(|| deadline.check(0).expect_err("stopped by the clock"))?,
            origin: world.origin(),
            nx,
            ny,
        })
    }

    /// The exact curve of an edge: a primitive between lattice states, else a Dubins curve.
    fn curve(&self, from: Node, to: Node) -> Option<Vec<Motion>> {
        if let (Node::State(i0, j0, h0), Node::State(i1, j1, h1)) = (from, to) {
            return self.primitives[h0 as usize]
                .iter()
                .find(|p| p.dx == i1 - i0 && p.dy == j1 - j0 && p.heading == h1)
                .map(|p| p.motions.clone());
        }
        Dubins::shortest(self.pose(from), self.pose(to), self.rho).map(|d| d.motions().collect())
    }

    /// The edges out of `node` with their exact lengths, unchecked; `expansion` counts
    /// the expansions so far.
    fn successors(&self, node: Node, expansion: usize) -> Vec<(Node, OrderedFloat<f64>)> {
        let mut out = Vec::new();
        let here = self.pose(node);
        // The analytic expansion: near the goal, or every 8th expansion.
        if node != Node::Goal
            && (here.distance(&self.goal) < 2.0 || expansion % 8 == 1)
            && let Some(d) = Dubins::shortest(here, self.goal, self.rho)
        {
            out.push((Node::Goal, OrderedFloat(d.length())));
        }
        match node {
            Node::Goal => {}
            Node::Start => self.join_lattice(here, &mut out),
            Node::State(i, j, h) => {
                for prim in &self.primitives[h as usize] {
                    let to = Node::State(i + prim.dx, j + prim.dy, prim.heading);
                    let p = self.pose(to);
                    if self.world.contains(p.x, p.y) {
                        out.push((to, OrderedFloat(prim.length)));
                    }
                }
            }
        }
        out
    }

    /// From the start off the lattice: every state within reach, every heading.
    fn join_lattice(&self, here: Pose, out: &mut Vec<(Node, OrderedFloat<f64>)>) {
        let cfg = &self.cfg;
        let (ci, cj) = (
            ((here.x - self.origin[0]) / cfg.cell).round() as i32,
            ((here.y - self.origin[1]) / cfg.cell).round() as i32,
        );
        for i in (ci - cfg.reach)..=(ci + cfg.reach) {
            for j in (cj - cfg.reach)..=(cj + cfg.reach) {
                for h in 0..cfg.headings as u16 {
                    let to = Node::State(i, j, h);
                    let p = self.pose(to);
                    if p.distance(&here) < 0.5 * cfg.cell || !self.world.contains(p.x, p.y) {
                        continue;
                    }
                    let Some(d) = Dubins::shortest(here, p, self.rho) else {
                        continue;
                    };
                    if d.length() <= 1.5 * p.distance(&here) + self.rho {
                        out.push((to, OrderedFloat(d.length())));
                    }
                }
            }
        }
    }

    /// Whether the edge is collision-free; a curve shorter than the clearance at its start
    /// cannot reach anything.
    fn valid(&self, from: Node, to: Node) -> bool {
        let a = self.pose(from);
        let clearance = self.world.clearance(a.x, a.y, self.radius) - geometry::CONTACT_EPS;
        match self.curve(from, to) {
            Some(segs) => {
                model::length(&segs) < clearance
                    || self.world.motions_free(a, &segs, self.radius).is_some()
            }
            None => false,
        }
    }

    /// The path as a chain of tree nodes, each edge the exact curve A* used.
    fn chain(&self, nodes: &[Node]) -> Vec<TreeNode> {
        let mut tree = vec![TreeNode::root(self.start)];
        for w in nodes.windows(2) {
            let segs = self
                .curve(w[0], w[1])
                .expect("the edge was checked when A* used it");
            let l = model::length(&segs);
            let parent = tree.len() - 1;
            tree.push(TreeNode {
                pose: self.pose(w[1]),
                parent: Some(parent),
                edge: Edge::Curve(segs),
                length: l,
            });
        }
        tree
    }
}
