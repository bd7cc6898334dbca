//! diffbot's planners behind one call: pick an [`Algorithm`], take its defaults from
//! [`Config::for_algorithm`], and [`plan`] returns a timed [`Path`] a controller can follow,
//! with the tree and the work behind it. This is the one crate a library user needs to
//! plan: it re-exports the types a caller names ([`World`], [`Pose`], [`Robot`], …), and
//! randomness is a `u64` seed.
//!
//! The pipeline, for every planner: grow a tree (or search a lattice) and extract the path
//! with A* ([`planner_rrt`], [`planner_lattice`]); optionally shorten it by exact Dubins
//! shortcuts ([`smooth::shortcut`]); time it ([`trajectory`]): flat out as the report did,
//! or as a velocity profile from rest to rest. [`controller_for`] names the controller each
//! planner's trajectories are tracked with by default.
//!
//! ```
//! use planning::{Algorithm, Config, Obstacle, Pose, Problem, Robot, World, plan, controller_for};
//! let world = World::new(10.0, 10.0, vec![Obstacle::cylinder([4.0, 4.0], 0.5).unwrap()]).unwrap();
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
//! let problem = Problem::new(&world, robot, start, goal).unwrap();
//! let config = Config::for_algorithm(&robot, Algorithm::Rrt);
//! let plan = plan(&problem, Algorithm::Rrt, &config, 1).unwrap();
//! assert!(plan.path.end().distance(&goal) < 1e-6);
//! assert!(plan.path.length() >= 8.0 * 2f64.sqrt()); // never shorter than the straight line
//! let controller = controller_for(Algorithm::Rrt); // the controller to follow it with
//! ```
//!
//! Tracking the plan is `sim`'s job: `crates/sim/examples/plan_and_track.rs` plans and
//! tracks a room from the libraries alone.
#![warn(missing_docs)]

pub mod clearance;
pub mod pairs;
pub mod shape;
pub mod smooth;

pub use control::ControllerConfig;
pub use geometry::{Cell, ClearanceCost, GridObstacles, Obstacle, OccupancyGrid, World};
pub use model::{Command, Motion, Path, Pose, Robot};
pub use planner_core::{Edge, PlanError, Planned, Problem, TreeNode};
pub use planner_lattice::LatticeConfig;
pub use planner_rrt::{ReportConfig, SteeredConfig};
pub use planner_visibility::{grid_lower_bound, shortest_point_path};
pub use trajectory::{MAX_SAMPLES, Profile, TimingNote};

use planner_core::{Deadline, positive};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use trajectory::TimingError;

/// The planners, by the names the scenario file and `--planner` use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// The report's RRT with motion primitives ([`planner_rrt::report`]), `rrt-seed`.
    ReportRrt,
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
        Algorithm::ReportRrt,
        Algorithm::Rrt,
        Algorithm::RrtStar,
        Algorithm::Lattice,
    ];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::ReportRrt => "rrt-seed",
            Algorithm::Rrt => "rrt",
            Algorithm::RrtStar => "rrt-star",
            Algorithm::Lattice => "lattice",
        }
    }

    /// The planner called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Every planner's name, comma-separated (for messages and `--help`).
    pub fn names() -> String {
        Self::ALL.map(Algorithm::name).join(", ")
    }
}

/// Everything a planning run is configured by: each family's settings, then smoothing
/// and timing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// The report's RRT.
    pub report: ReportConfig,
    /// `rrt` and `rrt-star`.
    pub steered: SteeredConfig,
    /// `lattice`.
    pub lattice: LatticeConfig,
    /// Shorten the path with Dubins shortcuts ([`smooth::shortcut`]) before timing it.
    pub smooth: bool,
    /// Largest spacing of the path file's samples along the path (m).
    pub sample_spacing: f64,
    /// Velocity profile of the path file; `None` drives every motion at the highest
    /// drivable speed, as the report did.
    pub profile: Option<Profile>,
    /// What clearance is worth to the smoother; [`Config::set_clearance`] sets it for
    /// the planners that price it too (the lattice and `rrt-star`).
    pub clearance: ClearanceCost,
}

impl Config {
    /// The report's pipeline (contract §4): its RRT, no smoothing, every motion flat out.
    pub fn report(robot: &Robot) -> Self {
        Self {
            report: ReportConfig::for_robot(robot),
            steered: SteeredConfig::for_robot(robot),
            lattice: LatticeConfig::for_robot(robot),
            smooth: false,
            sample_spacing: 0.05,
            profile: None,
            clearance: ClearanceCost::OFF,
        }
    }

    /// The defaults that go with `algorithm`: the report's planner runs as the report did;
    /// every other planner's path is smoothed and timed as a velocity profile from rest to
    /// rest ([`Profile::DEFAULT`]), leaving the controller room to catch up.
    pub fn for_algorithm(robot: &Robot, algorithm: Algorithm) -> Self {
        let modern = algorithm != Algorithm::ReportRrt;
        Self {
            smooth: modern,
            profile: modern.then_some(Profile::DEFAULT),
            ..Self::report(robot)
        }
    }

    /// The turning radius of the Dubins planners and the smoother (m).
    pub fn rho(&self) -> f64 {
        self.steered.rho
    }

    /// Sets the turning radius of the Dubins planners and the smoother.
    pub fn set_rho(&mut self, rho: f64) {
        self.steered.rho = rho;
        self.lattice.rho = rho;
    }

    /// Sets what clearance is worth to the lattice, `rrt-star` and the smoother (`rrt`
    /// and the report's RRT look for any path; the smoother then eases theirs).
    pub fn set_clearance(&mut self, cost: ClearanceCost) {
        self.clearance = cost;
        self.steered.clearance = cost;
        self.lattice.clearance = cost;
    }

    /// The same configuration with the clearance cost `world` gets by default
    /// ([`default_clearance`]).
    pub fn for_world(mut self, world: &World) -> Self {
        self.set_clearance(default_clearance(world));
        self
    }

    /// Sets the iteration budget of every planner: the report's RRT, `rrt` (and `rrt-star`
    /// until its first solution), and the lattice's expansions.
    pub fn set_max_iterations(&mut self, n: usize) {
        self.report.max_iterations = n;
        self.steered.max_iterations = n;
        self.lattice.max_expansions = n;
    }

    /// Sets every planner's wall-clock limit (`None`: none).
    pub fn set_time_limit(&mut self, limit: Option<std::time::Duration>) {
        self.report.time_limit = limit;
        self.steered.time_limit = limit;
        self.lattice.time_limit = limit;
    }

    /// The wall-clock limit (the same for every planner unless set apart).
    pub fn time_limit(&self) -> Option<std::time::Duration> {
        self.steered.time_limit
    }

    /// The same, with `rrt-star` bounded by wall-clock time instead of iterations (as
    /// OMPL benchmarks anytime planners); its result then depends on the machine.
    pub fn anytime(mut self, budget: std::time::Duration) -> Self {
        self.steered.time_budget = Some(budget);
        self.steered.star_iterations = usize::MAX;
        self
    }

    /// Checks every field of every family, smoothing and timing.
    ///
    /// # Errors
    /// [`PlanError::BadConfig`] naming the field.
    pub fn validate(&self) -> Result<(), PlanError> {
        self.report.validate()?;
        self.steered.validate()?;
        self.lattice.validate()?;
        self.validate_timing()
    }

    /// Checks the sample spacing and the profile.
    fn validate_timing(&self) -> Result<(), PlanError> {
        positive("sample_spacing", self.sample_spacing)?;
        self.clearance
            .validate()
            .map_err(|(field, problem)| PlanError::bad_config(field, problem))?;
        if let Some(p) = self.profile {
            positive("speed_factor", p.speed_factor)?;
            if p.speed_factor > 1.0 {
                return Err(PlanError::bad_config(
                    "speed_factor",
                    format!(
                        "is a share of the drivable speed, at most 1, got {}",
                        p.speed_factor
                    ),
                ));
            }
            positive("acceleration", p.acceleration)?;
            positive("angular_acceleration", p.angular_acceleration)?;
        }
        Ok(())
    }
}

/// What [`plan`] found: the planner's result, the motions that were timed (after
/// smoothing), and the timed path.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The tree, the path's nodes and the work done.
    pub planned: Planned,
    /// The path's geometry as driven: the tree's edges, shortened if smoothing was on.
    pub motions: Vec<Motion>,
    /// The timed path (the path file's content).
    pub path: Path,
    /// Where the timing had to slow a planned motion down to respect the wheel limit.
    pub notes: Vec<TimingNote>,
    /// The path's length as the planner found it, before smoothing (m).
    pub unsimplified_length: f64,
    /// Wall time the smoothing took (s; 0 without smoothing); for information only,
    /// never written to deterministic outputs.
    pub simplification_time: f64,
}

/// Plans `problem` with `algorithm`; `seed` drives every random choice, so the same
/// inputs and seed give the same plan. The planner's time limit covers the whole
/// pipeline: the search, the smoothing and the timing each stop when it has passed.
///
/// # Errors
/// [`PlanError::NoPath`] when the planner's budget runs out, [`PlanError::TimedOut`] when
/// the time limit passes in any phase, [`PlanError::TooManySamples`] when the path would
/// have more than [`trajectory::MAX_SAMPLES`] rows, [`PlanError::BadConfig`] for an
/// unusable configuration.
pub fn plan(
    problem: &Problem<'_>,
    algorithm: Algorithm,
    config: &Config,
    seed: u64,
) -> Result<Plan, PlanError> {
    let deadline = Deadline::start(match algorithm {
        Algorithm::ReportRrt => config.report.time_limit,
        Algorithm::Rrt | Algorithm::RrtStar => config.steered.time_limit,
        Algorithm::Lattice => config.lattice.time_limit,
    });
    config.validate_timing()?;
    let planned = search(problem, algorithm, config, seed)?;
    let timed_out = || deadline.timed_out(planned.iterations);
    let mut keep_going = || deadline.keep_going();
    let mut motions = planned.motions(problem.robot());
    let unsimplified_length = motions.iter().map(|m| m.command.v.abs() * m.duration).sum();
    let smoothing = std::time::Instant::now();
    if config.smooth {
        motions = smooth::shortcut_priced(
            problem.world(),
            problem.radius(),
            config.rho(),
            config.clearance,
            problem.start(),
            &motions,
            &mut keep_going,
        )
        .ok_or_else(timed_out)?;
    }
    let simplification_time = if config.smooth {
        smoothing.elapsed().as_secs_f64()
    } else {
        0.0
    };
    let (path, notes) = time(problem, config, &motions, &mut keep_going).map_err(|e| match e {
        TimingError::TooManySamples { needed, max } => PlanError::TooManySamples {
            samples: needed,
            spacing: config.sample_spacing,
            max,
        },
        TimingError::Stopped => timed_out(),
        TimingError::Invalid(problem) => PlanError::Untimeable { problem },
    })?;
    Ok(Plan {
        planned,
        motions,
        path,
        notes,
        unsimplified_length,
        simplification_time,
    })
}

/// The planner's search alone: the tree and the path through it, untimed.
fn search(
    problem: &Problem<'_>,
    algorithm: Algorithm,
    config: &Config,
    seed: u64,
) -> Result<Planned, PlanError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    match algorithm {
        Algorithm::ReportRrt => planner_rrt::report(problem, &config.report, &mut rng),
        Algorithm::Rrt => planner_rrt::rrt(problem, &config.steered, &mut rng),
        Algorithm::RrtStar => planner_rrt::rrt_star(problem, &config.steered, &mut rng),
        Algorithm::Lattice => planner_lattice::plan(problem, &config.lattice),
    }
}

/// Times `motions` from the start as `config` asks: flat out (with a note wherever a
/// motion had to slow down), or as its velocity profile from rest to rest.
fn time(
    problem: &Problem<'_>,
    config: &Config,
    motions: &[Motion],
    keep_going: &mut dyn FnMut() -> bool,
) -> Result<(Path, Vec<TimingNote>), TimingError> {
    let (start, robot, spacing) = (problem.start(), problem.robot(), config.sample_spacing);
    let mut budget = trajectory::Budget::new(keep_going);
    match &config.profile {
        None => trajectory::try_time_path(start, motions, robot, spacing, &mut budget),
        Some(profile) => trajectory::try_time_profiled_from(
            start,
            motions,
            robot,
            spacing,
            profile,
            0.0,
            &mut budget,
        )
        .map(|path| (path, Vec::new())),
    }
}

/// A lower bound (m) on the length of any path `problem` has, for optimality gaps: the
/// shortest path of a point around the shapes' C-obstacles ([`shortest_point_path`]), and
/// on a map also the grid bound through its cells ([`grid_lower_bound`]); both are lower
/// bounds, so the larger is. `None` when either finds no way at all.
pub fn lower_bound(problem: &Problem<'_>) -> Option<f64> {
    let (world, r) = (problem.world(), problem.radius());
    let (s, g) = (problem.start(), problem.goal());
    let shapes = shortest_point_path(world, r, [s.x, s.y], [g.x, g.y])?;
    match world.map() {
        None => Some(shapes),
        Some(_) => grid_lower_bound(world, r, [s.x, s.y], [g.x, g.y]).map(|b| b.max(shapes)),
    }
}

/// The clearance cost a planner gets in `world` unless told otherwise: on a map,
/// [`ClearanceCost::DEFAULT`] (real maps have corridors and corners a robot owner wants
/// driven down the middle of, measured in docs/maps.md); in a room of shapes none, so
/// the seed scenarios keep their shortest paths and their bytes.
pub fn default_clearance(world: &World) -> ClearanceCost {
    if world.map().is_some() {
        ClearanceCost::DEFAULT
    } else {
        ClearanceCost::OFF
    }
}

/// The controller `algorithm`'s trajectories are tracked with when nothing else is asked
/// for: the report's planner with the report's controller (its flat-out timing is what
/// that controller was tuned on); every other planner's paths run along the C-obstacles'
/// edges, where the report controller's 0.2 m errors would touch, so they get the most
/// accurate controller measured (`cargo xtask controllers`), Kanayama's.
pub fn controller_for(algorithm: Algorithm) -> ControllerConfig {
    if algorithm == Algorithm::ReportRrt {
        ControllerConfig::REPORT
    } else {
        ControllerConfig::KANAYAMA
    }
}
