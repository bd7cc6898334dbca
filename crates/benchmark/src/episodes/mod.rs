//! Random navigation episodes, for the benchmark: the planned path of a scenario, then
//! 1 to 5 obstacles the map does not show dropped on or near it (never on the start or
//! the goal, and always leaving a way in the true world: a planner must find one), and
//! optionally people crossing it; the robot navigates, and the episode records what
//! happened. Every draw comes from the episode's seed.

use geometry::{Obstacle, Walker};
use model::{Path, Pose, Robot};
use planning::{Algorithm, Config, ControllerConfig, Problem, World};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use sim::SimConfig;

use navigation::NavConfig;

use mission::clearance_to;

mod files;
mod sweep;

pub use files::{
    DEFAULT_COUNT, DEFAULT_OUT, DEFAULT_WALKERS, MAX_EPISODES, MAX_WALKERS, Results, episodes_csv,
    table, timing_csv, timing_lines,
};
pub use sweep::{
    EPISODES_SHARD_FORMAT, EPISODES_SHARD_VERSION, EpisodesError, Merged, Prepared, Request, files,
    merge,
};

/// What every episode of one scenario shares.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The world as the planner knows it.
    pub known: World,
    /// The robot.
    pub robot: Robot,
    /// Start and goal.
    pub start: Pose,
    /// Goal.
    pub goal: Pose,
    /// The planned path, on `known`.
    pub path: Path,
    /// The controller.
    pub controller: ControllerConfig,
    /// The simulator (a monitor is added if it has none).
    pub sim: SimConfig,
    /// The navigator.
    pub nav: NavConfig,
    /// People crossing the path, per episode.
    pub walkers: usize,
    /// The localizer each episode carries, when the scenario localizes: its likelihood
    /// field (built once), settings, lidar, and the start's spread.
    pub localization: Option<Localizing>,
}

/// What a localizing setup's episodes share.
#[derive(Debug, Clone)]
pub struct Localizing {
    /// The likelihood field of the known world.
    pub field: std::sync::Arc<localization::LikelihoodField>,
    /// The scenario's `[localization]`.
    pub setting: scenario::LocalizationSetting,
    /// The lidar it reads.
    pub lidar: lidar::LidarConfig,
}

impl Setup {
    /// Episode `index`'s localizer, if the setup localizes: from the start (or from
    /// nowhere), drawing from the episode's seed.
    pub fn localizer(&self, index: u64) -> Option<localization::Localizer> {
        let l = self.localization.as_ref()?;
        let initial = l.setting.initial(self.start);
        localization::Localizer::on_field(
            l.field.clone(),
            &l.setting.config,
            &l.lidar,
            initial,
            index,
        )
        .ok()
    }
}

impl Setup {
    /// `s`'s setup: its path planned with its planner and seed, its navigator's settings
    /// (the defaults when it has no `[navigation]`), and `walkers` people per episode.
    ///
    /// # Errors
    /// [`planning::PlanError`] when the scenario has no path to drop obstacles on.
    pub fn from_scenario(
        s: &scenario::Scenario,
        walkers: usize,
    ) -> Result<Self, planning::PlanError> {
        let plan = mission::plan(s, s.seed)?;
        // Episodes always navigate, so they always have a lidar: the scenario's rule
        // for localizing is that of a navigating run.
        let navigating = s.clone().with_navigation();
        let localization = mission::localizer(&navigating, s.seed)
            .ok()
            .flatten()
            .zip(navigating.monitor())
            .map(|(l, m)| Localizing {
                field: l.field().clone(),
                setting: navigating.localization,
                lidar: m.lidar,
            });
        Ok(Self {
            known: s.world.clone(),
            robot: s.robot,
            start: s.start,
            goal: s.goal,
            path: plan.path,
            controller: s.controller,
            sim: s.sim,
            nav: s.navigation.unwrap_or_default(),
            walkers,
            localization,
        })
    }
}

/// One episode's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Episode {
    /// Episode number (its seed).
    pub index: u64,
    /// Unknown obstacles dropped.
    pub obstacles: usize,
    /// People crossing.
    pub walkers: usize,
    /// The goal was reached.
    pub reached: bool,
    /// The robot caused a collision (with a shape, a wall, or driving into a walker).
    pub collided: bool,
    /// Walkers ran into the robot while it stood.
    pub hit_while_stopped: usize,
    /// Replans.
    pub replans: usize,
    /// Replans that found nothing.
    pub failed_replans: usize,
    /// Recoveries driven.
    pub recoveries: usize,
    /// Monitor stops.
    pub monitor_stops: usize,
    /// Why the robot gave up, or did not reach the goal.
    pub reason: String,
    /// Smallest footprint clearance to the unknown obstacles (m).
    pub min_clearance_unknown: f64,
    /// Smallest footprint clearance to walkers (m; ∞ without any).
    pub min_clearance_walkers: f64,
    /// Simulated duration (s).
    pub duration: f64,
    /// Wall time of each replan (ms).
    #[serde(skip)]
    pub planning_ms: Vec<f64>,
    /// How well the robot knew where it was, when it localized.
    pub localization: Option<sim::LocalizationSummary>,
}

/// Draws at most this many obstacle sets before settling for fewer obstacles.
const DRAWS: usize = 30;

/// What episode `index` of `setup` hides from the planner: the obstacles the map lacks,
/// and the people crossing. A live run (`diffbot robot`) can put them in its world.
pub fn draw(setup: &Setup, index: u64) -> (Vec<Obstacle>, Vec<Walker>) {
    let mut rng = ChaCha8Rng::seed_from_u64(index ^ 0x0065_7069_736f_6465);
    let count = rng.random_range(1..=5usize);
    let hidden = draw_obstacles(setup, count, &mut rng);
    let walkers: Vec<Walker> = (0..setup.walkers)
        .map(|_| draw_walker(&setup.path, &mut rng))
        .collect();
    (hidden, walkers)
}

/// Runs episode `index` of `setup`.
pub fn run(setup: &Setup, index: u64) -> Episode {
    let (hidden, walkers) = draw(setup, index);
    let truth = setup
        .known
        .with_more_obstacles(hidden.iter().cloned())
        .with_walkers(walkers);
    let trip = sim::Trip {
        world: &truth,
        robot: setup.robot,
        path: &setup.path,
        goal: setup.goal,
        controller: setup.controller,
    };
    let (run, report) = mission::drive_trip(
        &trip,
        &setup.known,
        &setup.sim,
        Some(setup.nav),
        setup.localizer(index),
        index,
    );
    let report = report.expect("a navigating drive reports");
    let s = &run.summary;
    let min_clearance_unknown = clearance_to(&hidden, &run.rows, setup.robot.footprint_radius);
    let reason = match (&s.gave_up, s.reached, &s.fault) {
        (Some(why), _, _) => why.clone(),
        (None, true, _) => String::new(),
        (None, false, Some(f)) => f.clone(),
        (None, false, None) => "did not reach the goal".to_string(),
    };
    Episode {
        index,
        obstacles: hidden.len(),
        walkers: setup.walkers,
        reached: s.reached,
        collided: s.collided,
        hit_while_stopped: s.walkers.map_or(0, |w| w.hit_while_stopped),
        replans: report.replans.len(),
        failed_replans: report.failed_replans,
        recoveries: report.recoveries,
        monitor_stops: s.monitor.map_or(0, |m| m.stops),
        reason,
        min_clearance_unknown,
        min_clearance_walkers: s.walkers.map_or(f64::INFINITY, |w| w.min_clearance),
        duration: s.duration,
        planning_ms: report.planning_ms,
        localization: s.localization.clone(),
    }
}

/// `count` obstacles on or near the path, clear of the start and goal, with a way left:
/// the lattice, then `rrt`, must find a path in the world with them. Fewer when no such
/// set turns up in [`DRAWS`] draws.
fn draw_obstacles(setup: &Setup, count: usize, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    for want in (1..=count).rev() {
        for _ in 0..DRAWS {
            let set: Vec<Obstacle> = (0..want)
                .filter_map(|_| draw_obstacle(setup, rng))
                .collect();
            if set.len() == want && leaves_a_way(setup, &set) {
                return set;
            }
        }
    }
    Vec::new()
}

/// A box or a cylinder 0.2–0.6 m across, centred within 0.4 m of a point of the path at
/// least a metre from either end, that keeps a robot's length off the start and goal.
fn draw_obstacle(setup: &Setup, rng: &mut ChaCha8Rng) -> Option<Obstacle> {
    let samples = setup.path.samples();
    let p = samples[rng.random_range(0..samples.len())].pose;
    let (dx, dy) = (rng.random_range(-0.4..0.4), rng.random_range(-0.4..0.4));
    let c = [p.x + dx, p.y + dy];
    let size = rng.random_range(0.2..0.6);
    let o = if rng.random_bool(0.5) {
        Obstacle::cylinder(c, size / 2.0).ok()?
    } else {
        let yaw = rng.random_range(0.0..std::f64::consts::PI);
        Obstacle::rectangle(c, [size, rng.random_range(0.2..0.6)], yaw).ok()?
    };
    let keep = setup.robot.inflation + 0.5;
    let clear_of = |q: Pose| o.signed_distance(q.x, q.y) > keep;
    (clear_of(setup.start) && clear_of(setup.goal) && setup.known.contains(c[0], c[1])).then_some(o)
}

/// Whether a planner finds a way in the known world with `set` added.
fn leaves_a_way(setup: &Setup, set: &[Obstacle]) -> bool {
    let world = setup.known.with_more_obstacles(set.iter().cloned());
    let Ok(problem) = Problem::new(&world, setup.robot, setup.start, setup.goal) else {
        return false;
    };
    [Algorithm::Lattice, Algorithm::Rrt].into_iter().any(|a| {
        let config = Config::for_algorithm(&setup.robot, a);
        planning::plan(&problem, a, &config, 1).is_ok()
    })
}

/// A person crossing the path at a random point, angle, reach and speed up to 0.5 m/s.
fn draw_walker(path: &Path, rng: &mut ChaCha8Rng) -> Walker {
    let s = path.samples();
    let p = s[((s.len() - 1) as f64 * rng.random_range(0.2..0.8)) as usize].pose;
    let a = p.theta + std::f64::consts::FRAC_PI_2 + rng.random_range(-0.5..0.5);
    let reach = rng.random_range(1.0..3.0);
    let speed = rng.random_range(0.1..0.5);
    Walker::across([p.x, p.y], a, reach, 0.25, speed).expect("a valid walker")
}
