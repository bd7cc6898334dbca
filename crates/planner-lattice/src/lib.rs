//! `lattice`: A* ([`search_astar`]) over a state lattice — positions on a square grid,
//! headings in equal steps — whose edges are motion primitives that join lattice states
//! exactly (the Hybrid-A* / state-lattice idea behind Nav2's Smac planners).
//!
//! - **Primitives**: for every start heading, the exact Dubins curves (radius ρ) to the
//!   lattice states a few cells ahead (within 30° of straight on) whose heading differs by
//!   at most one step, kept when they are at most 25 % longer than the straight line; and,
//!   since a differential drive turns in place, a turn of one heading step either way.
//!   They are computed once per problem and translated; their curvature never exceeds
//!   1/ρ, so every path is drivable.
//! - **Costs** are metres of driving time: a curve's length, plus ρ per radian turned in
//!   place (turning at ω_max = v_max / ρ takes as long as driving ρ); with a clearance
//!   cost ([`LatticeConfig::clearance`]) a curve also pays its clearance's price
//!   ([`geometry::ClearanceCost`]), by the trapezoid rule over points every 5 cm, which
//!   are computed once per primitive and translated.
//! - **Start and goal** lie off the lattice: the start joins nearby lattice states, and
//!   every expansion near the goal tries the goal pose itself (the analytic expansion),
//!   heading included, each by the cheaper collision-free of the exact Dubins curve and
//!   turning in place, driving straight and turning.
//! - **Heuristic**: the largest of the straight-line distance to the goal, ρ times the
//!   heading still to turn (both lower bounds on what is left), and a grid distance
//!   through C_free (a search from the goal on the lattice's cells, a cell blocked only
//!   when it lies wholly inside a C-obstacle, 16-connected, headed for the start by A*
//!   and stopped once its keys pass 1.1 times the start's distance, which every point of
//!   the best grid path is within) times [`LatticeConfig::weight`], less two cell
//!   diagonals. Heading for the start settles an ellipse round the two ends instead of a
//!   disk round the goal: on Nav2's 100 m map, 50 pairs, the lattice's median time to a
//!   path was 41 ms with a disk 1.3 times the start's distance, 28.7 ms with such an
//!   ellipse and 16.9 ms with this one, every path the same. The grid term is
//!   within 2.75 % of a lower bound; weighted, it makes the search weighted A*, whose
//!   path costs at most `weight × 1.0275` times the lattice's best. With a clearance
//!   cost the grid prices its moves too ([`GridDistances::priced`]), an estimate rather
//!   than a bound: without it the search, told only of lengths, expanded the depot's
//!   states by the thousand.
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

use geometry::{ClearanceCost, World};
use model::{Command, Dubins, Motion, Pose, Robot};
use ordered_float::OrderedFloat;
use planner_core::turning::{time_cost, turn_drive_turn};
use planner_core::{Deadline, Edge, PlanError, Planned, Problem, TreeNode, positive};
use planner_visibility::{GridDistances, StopAt};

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
    /// Weight of the grid term of the heuristic (≥ 1): weighted A*, whose paths cost at
    /// most this many times the lattice's best (times 1.0275, the grid's own stretch).
    pub weight: f64,
    /// Wall-clock limit; `None` for none.
    pub time_limit: Option<std::time::Duration>,
    /// What clearance is worth: edges cost their length plus its penalty, and the grid
    /// heuristic prices its moves the same way ([`ClearanceCost::OFF`]: shortest paths).
    pub clearance: ClearanceCost,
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
            // An 8-heading lattice drives most directions as a zigzag a few per cent
            // longer than the grid's line, so an exact heuristic leaves a band of states
            // as good to within that; 1.1 cut the median expansions on Nav2's 100 m map
            // from 7500 to 90 with the same smoothed path lengths (`diffbot bench
            // scenarios/maps/nav2-100by100.toml --pairs 100 --planners lattice`).
            weight: 1.1,
            time_limit: Some(planner_core::DEFAULT_TIME_LIMIT),
            clearance: ClearanceCost::OFF,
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
        if !(self.weight.is_finite() && self.weight >= 1.0) {
            return Err(PlanError::bad_config(
                "weight",
                format!("must be a finite number of at least 1, got {}", self.weight),
            ));
        }
        self.clearance
            .validate()
            .map_err(|(field, problem)| PlanError::bad_config(field, problem))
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
    /// Its clearance cost's quadrature: points along it as offsets from its start, each
    /// with the length it stands for (empty when clearance is not priced).
    samples: Vec<Sample>,
}

/// A point of a primitive's quadrature: its offset from the primitive's start (m) and
/// the length of travel it stands for (m).
struct Sample {
    dx: f64,
    dy: f64,
    weight: f64,
}

/// The trapezoid rule's points along `motions` driven from `start`: both ends of every
/// motion that covers ground and points between at most [`geometry::COST_SPACING`]
/// apart, each weighted by half the travel to its neighbours; none for turns in place.
fn samples_along(start: Pose, motions: &[Motion]) -> Vec<Sample> {
    let mut out: Vec<Sample> = Vec::new();
    let mut p = start;
    for m in motions {
        let len = (m.command.v * m.duration).abs();
        if len > 0.0 {
            let n = (len / geometry::COST_SPACING).ceil() as usize;
            let step = len / n as f64;
            for k in 0..=n {
                let q = model::integrate(p, m.command, m.duration * k as f64 / n as f64);
                let ends = if k == 0 || k == n { 0.5 } else { 1.0 };
                out.push(Sample {
                    dx: q.x - start.x,
                    dy: q.y - start.y,
                    weight: ends * step,
                });
            }
        }
        p = model::integrate(p, m.command, m.duration);
    }
    out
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
    /// Grid distances to the goal, for the heuristic.
    grid: GridDistances,

    /// Where lattice state (0, 0) sits: the room's corner.
    origin: [f64; 2],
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

    fn heuristic(&self, node: Node) -> f64 {
        let p = self.pose(node);
        if node == Node::Goal {
            return 0.0;
        }
        // Every motion's cost is at least the ground it covers, and at least ρ per radian
        // its heading turns (an arc of radius ≥ ρ turns 1/ρ per metre, a turn in place
        // costs ρ per radian): both bound what is left.
        let turn = self.rho * model::wrap_angle(self.goal.theta - p.theta).abs();
        let dubins = p.distance(&self.goal).max(turn);
        // The grid distance itself, not shrunk by the 2.75 % a grid path may overstate a
        // curve, and weighted: A* is then ε-admissible, and spared the whole band of
        // near-optimal states a 50 m search would otherwise expand.
        let grid = self.grid.at(p.x, p.y);
        let grid_bound = self.cfg.weight * grid - 2.0 * std::f64::consts::SQRT_2 * self.cfg.cell;
        dubins.max(grid_bound).max(0.0)
    }
}

/// Builds the primitives for every start heading.
fn primitives(cfg: &LatticeConfig, rho: f64) -> Vec<Vec<Primitive>> {
    let n = cfg.headings as i32;
    let priced = !cfg.clearance.is_off();
    (0..n)
        .map(|h0| {
            let theta0 = h0 as f64 * TAU / n as f64;
            let mut out = Vec::new();
            for dx in -cfg.reach..=cfg.reach {
                for dy in -cfg.reach..=cfg.reach {
                    if dx == 0 && dy == 0 {
                        continue;
                    }
                    // Ends within 30° of straight ahead: the sideways S-curves are
                    // compositions of these, and each primitive costs a collision check.
                    // Judged before any curve is found: most ends are not ahead.
                    let ahead = model::wrap_angle((dy as f64).atan2(dx as f64) - theta0).abs()
                        <= std::f64::consts::FRAC_PI_6 + 1e-9;
                    if !ahead {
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
                        if d.length() <= 1.25 * straight {
                            let start = Pose::new(0.0, 0.0, theta0);
                            let motions: Vec<Motion> = d.motions().collect();
                            out.push(Primitive {
                                dx,
                                dy,
                                heading: h1,
                                length: d.length(),
                                samples: if priced {
                                    samples_along(start, &motions)
                                } else {
                                    Vec::new()
                                },
                                motions,
                            });
                        }
                    }
                }
            }
            // A base turns in place: one heading step either way, priced by its time.
            let step = TAU / n as f64;
            for dh in [-1, 1] {
                out.push(Primitive {
                    dx: 0,
                    dy: 0,
                    heading: (h0 + dh).rem_euclid(n) as u16,
                    length: rho * step,
                    motions: vec![Motion::new(Command::new(0.0, f64::from(dh)), step)],
                    samples: Vec::new(),
                });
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
    let out_of_budget = std::cell::Cell::new(false);
    // Edges are proposed with their exact lengths and checked for collision only when A*
    // is about to use one (lazy A*): most proposed primitives are never used.
    let (found, stats) = search_astar::astar_lazy(
        &Node::Start,
        |node: &Node| {
            expansions += 1;
            // Out of budget or time, the search drains its open list without growing it.
            if expansions > config.max_expansions || out_of_time.get() {
                // The budget is spent: the rest of the open list drains unchecked.
                out_of_budget.set(true);
                return Vec::new();
            }
            if expansions.is_multiple_of(64) && deadline.check(expansions).is_err() {
                out_of_time.set(true);
                return Vec::new();
            }
            lattice.successors(*node, expansions)
        },
        // Out of time, no edge is worth checking: the open list drains at once.
        |from: &Node, to: &Node| {
            !out_of_time.get() && !out_of_budget.get() && lattice.valid(*from, *to)
        },
        |n| OrderedFloat(lattice.heuristic(*n)),
        |n| *n == Node::Goal,
    );
    if out_of_time.get() {
        // Time only goes on: the clock still says so.
        deadline.check(expansions)?;
    }
    let Some((nodes, _)) = found else {
        let run = expansions.min(config.max_expansions);
        return Err(PlanError::NoPath {
            iterations: run,
            tree_size: run,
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
        progress: Vec::new(),
    })
}

impl<'a> Lattice<'a> {
    fn new(
        problem: &Problem<'a>,
        cfg: LatticeConfig,
        deadline: &Deadline,
    ) -> Result<Self, PlanError> {
        let world = problem.world();
        Ok(Lattice {
            world,
            radius: problem.radius(),
            rho: cfg.rho,
            cfg,
            start: problem.start(),
            goal: problem.goal(),
            primitives: primitives(&cfg, cfg.rho),
            // The search only needs the grid around the start's way to the goal: it heads
            // for the start and stops a tenth again beyond it; what it never reached gets
            // what A* knows of it.
            grid: GridDistances::priced(
                world,
                problem.radius(),
                cfg.cell,
                [problem.goal().x, problem.goal().y],
                Some(StopAt {
                    point: [problem.start().x, problem.start().y],
                    margin: 1.1,
                    directed: true,
                }),
                cfg.clearance,
                &mut || deadline.check(0).is_ok(),
            )
            .ok_or_else(|| deadline.check(0).expect_err("stopped by the clock"))?,
            origin: world.origin(),
        })
    }

    /// The exact curve of an edge: a primitive between lattice states, else the cheapest
    /// collision-free connection ([`Lattice::connections`]); `None` when every one collides.
    fn curve(&self, from: Node, to: Node) -> Option<Vec<Motion>> {
        if let (Node::State(i0, j0, h0), Node::State(i1, j1, h1)) = (from, to) {
            return self.primitives[h0 as usize]
                .iter()
                .find(|p| p.dx == i1 - i0 && p.dy == j1 - j0 && p.heading == h1)
                .map(|p| p.motions.clone());
        }
        let a = self.pose(from);
        self.connections(a, self.pose(to))
            .into_iter()
            .find(|segs| self.world.motions_contact(a, segs, self.radius).is_none())
    }

    /// The ways from `a` to the pose `b` off the lattice, cheapest first: the shortest
    /// Dubins curve, and turning in place, driving straight and turning.
    fn connections(&self, a: Pose, b: Pose) -> Vec<Vec<Motion>> {
        let mut out: Vec<Vec<Motion>> = Dubins::shortest(a, b, self.rho)
            .map(|d| d.motions().collect())
            .into_iter()
            .chain([turn_drive_turn(a, b)])
            .collect();
        if self.cfg.clearance.is_off() {
            out.sort_by(|x, y| time_cost(x, self.rho).total_cmp(&time_cost(y, self.rho)));
        } else {
            let mut priced: Vec<(f64, Vec<Motion>)> =
                out.into_iter().map(|m| (self.cost(a, &m), m)).collect();
            priced.sort_by(|x, y| x.0.total_cmp(&y.0));
            out = priced.into_iter().map(|(_, m)| m).collect();
        }
        out
    }

    /// The cost of driving `motions` from `a`: their time, plus their clearance's price.
    fn cost(&self, a: Pose, motions: &[Motion]) -> f64 {
        time_cost(motions, self.rho)
            + self
                .cfg
                .clearance
                .extra(self.world, self.radius, a, motions)
    }

    /// The cheapest connection's cost, unchecked: what A* is offered.
    fn connection_cost(&self, a: Pose, b: Pose) -> f64 {
        if !self.cfg.clearance.is_off() {
            return self
                .connections(a, b)
                .first()
                .map_or(f64::INFINITY, |m| self.cost(a, m));
        }
        self.connection_time(a, b)
    }

    /// The quickest connection's time cost, unpriced.
    fn connection_time(&self, a: Pose, b: Pose) -> f64 {
        let turning = time_cost(&turn_drive_turn(a, b), self.rho);
        Dubins::shortest(a, b, self.rho).map_or(turning, |d| d.length().min(turning))
    }

    /// A primitive's cost from `here`: its length plus its clearance's price.
    fn primitive_cost(&self, here: Pose, prim: &Primitive) -> f64 {
        let cost = &self.cfg.clearance;
        let extra: f64 = prim
            .samples
            .iter()
            .map(|s| {
                let c = self
                    .world
                    .clearance(here.x + s.dx, here.y + s.dy, self.radius);
                s.weight * cost.penalty(c)
            })
            .sum();
        prim.length + extra
    }

    /// The edges out of `node` with their exact lengths, unchecked; `expansion` counts
    /// the expansions so far.
    fn successors(&self, node: Node, expansion: usize) -> Vec<(Node, OrderedFloat<f64>)> {
        let mut out = Vec::new();
        let here = self.pose(node);
        // The analytic expansion: near the goal, or every 8th expansion.
        if node != Node::Goal && (here.distance(&self.goal) < 2.0 || expansion % 8 == 1) {
            out.push((
                Node::Goal,
                OrderedFloat(self.connection_cost(here, self.goal)),
            ));
        }
        match node {
            Node::Goal => {}
            Node::Start => self.join_lattice(here, &mut out),
            Node::State(i, j, h) => {
                for prim in &self.primitives[h as usize] {
                    let to = Node::State(i + prim.dx, j + prim.dy, prim.heading);
                    let p = self.pose(to);
                    if self.world.contains(p.x, p.y) {
                        out.push((to, OrderedFloat(self.primitive_cost(here, prim))));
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
                    // Turning in place may take up to 2πρ more than the straight line.
                    if self.connection_time(here, p) <= 1.5 * p.distance(&here) + TAU * self.rho {
                        out.push((to, OrderedFloat(self.connection_cost(here, p))));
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
                    || self.world.motions_contact(a, &segs, self.radius).is_none()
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
            let l = time_cost(&segs, self.rho);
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
