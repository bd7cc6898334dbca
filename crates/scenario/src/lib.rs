//! The mission as a library: scenario files (TOML) read into a checked [`Scenario`],
//! everything the planner, controller, simulator and navigator need. Every field is checked
//! by name (an unknown one is an error) and against its range ([`ranges`]); the defaults
//! are decided here, once. An error names the file, the field (as a dotted path such as
//! `obstacles[2].radius`, or a line and column for bad TOML) and what is wrong.
//!
//! ```
//! use scenario::Scenario;
//!
//! let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/seed-1.toml");
//! let s = Scenario::load(file.as_ref())?;
//! assert_eq!((s.goal.x, s.goal.y), (9.0, 9.0));
//! // The planning problem it poses, ready for `planning::plan`.
//! let _problem = s.problem();
//! # Ok::<(), scenario::ScenarioError>(())
//! ```
//!
//! One module per part of the file: `fields` reads values, `obstacles` the robot and the
//! obstacles, `planner`, `controller`, `sim` and `nav` their tables. [`text`] holds the
//! bounded file read and the safe printing of names that the cli shares.
#![warn(missing_docs)]

mod controller;
mod fields;
mod localize;
mod nav;
mod obstacles;
mod planner;
pub mod ranges;
mod sim;
pub mod text;

use std::path::{Path as FsPath, PathBuf};

use ::sim::{Backend, SimConfig};
use control::ControllerConfig;
use planning::{Algorithm, Config, PlanError, Pose, Problem, Robot, World};
use toml::Table;

use fields::Fields;
pub use localize::LocalizationSetting;
pub use planner::PlannerSettings;
pub use text::{ReadError, file_stem, read_capped, shown};

/// A scenario that cannot be used, located to the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {field}: {problem}", file.display())]
pub struct ScenarioError {
    /// The scenario file.
    pub file: PathBuf,
    /// Dotted path of the field (`(file)` for the whole file).
    pub field: String,
    /// What is wrong.
    pub problem: String,
}

/// A checked scenario: everything the planner, controller and simulator need.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name (the `name` field, or the file stem).
    pub name: String,
    /// The room, as the planner knows it.
    pub world: World,
    /// The room as it is: with the obstacles marked `known = false` too. The simulator
    /// drives in it; the planner never sees them.
    pub truth: World,
    /// The obstacles marked `known = false`.
    pub hidden: Vec<planning::Obstacle>,
    /// The robot.
    pub robot: Robot,
    /// Start pose.
    pub start: Pose,
    /// Goal pose.
    pub goal: Pose,
    /// The goal range of the report's planner and of a path file's end (m).
    pub goal_tolerance: f64,
    /// Planner (`[planner] algorithm`, default `rrt`; `rrt-seed` is the report's).
    pub algorithm: Algorithm,
    /// Planner parameters: the algorithm's defaults with the file's settings.
    pub planner: Config,
    /// Planner seed (`[planner] seed`, default 1).
    pub seed: u64,
    /// Controller: the file's, else the algorithm's default.
    pub controller: ControllerConfig,
    /// Simulator.
    pub sim: SimConfig,
    /// Navigation (`[navigation]`, or `--navigate`): sense, replan, recover.
    pub navigation: Option<navigation::NavConfig>,
    /// Localization (`[localization]`): whether the robot localizes, and how.
    pub localization: LocalizationSetting,
    /// The files it was read from: the scenario, and a map's YAML and image. Inputs of
    /// every command that loads it, which no output may replace.
    pub files: Vec<PathBuf>,
    /// What the file's `[planner]` table set.
    settings: PlannerSettings,
    /// The file's `[controller]`, if it has one.
    file_controller: Option<ControllerConfig>,
}

impl Scenario {
    /// The scenario planned with `algorithm` instead (the `--planner` flag): that planner's
    /// defaults, smoothing, timing and controller, under whatever the file sets.
    pub fn with_algorithm(mut self, algorithm: Algorithm) -> Self {
        self.algorithm = algorithm;
        self.planner = self.config_for(algorithm);
        self.controller = self
            .file_controller
            .unwrap_or_else(|| planning::controller_for(algorithm));
        self.navigation = self.navigation.map(|n| self.navigating(n));
        self
    }

    /// `nav` replanning with what clearance is worth to this scenario's planners.
    fn navigating(&self, nav: ::navigation::NavConfig) -> ::navigation::NavConfig {
        ::navigation::NavConfig {
            clearance: Some(self.settings.clearance()),
            ..nav
        }
    }

    /// The planner configuration `algorithm` gets here: its defaults under the file's
    /// settings (what [`Scenario::with_algorithm`] installs, without copying the scenario).
    pub fn config_for(&self, algorithm: Algorithm) -> Config {
        self.settings
            .config(&self.robot, algorithm, self.goal_tolerance)
    }

    /// The scenario with clearance worth `weight` to its planners (the
    /// `--clearance-weight` flag; 0 plans shortest paths); it holds whatever planner is
    /// chosen later.
    pub fn with_clearance_weight(mut self, weight: f64) -> Self {
        self.settings.clearance_weight = Some(weight);
        let algorithm = self.algorithm;
        self.with_algorithm(algorithm)
    }

    /// What clearance is worth to this scenario's planners.
    pub fn clearance(&self) -> planning::ClearanceCost {
        self.settings.clearance()
    }

    /// The scenario with the planners' time limit set to `seconds` (the `--time-limit`
    /// flag); it holds whatever planner is chosen later.
    pub fn with_time_limit(mut self, seconds: f64) -> Self {
        self.settings.time_limit = Some(seconds);
        let algorithm = self.algorithm;
        self.with_algorithm(algorithm)
    }

    /// The scenario navigating (the `--navigate` flag): its `[navigation]` settings, else
    /// the defaults (the pilot adds the monitor's lidar it senses with, `onboard::Pilot::new`).
    pub fn with_navigation(mut self) -> Self {
        let nav = self.navigation.unwrap_or_default();
        self.navigation = Some(self.navigating(nav));
        self
    }

    /// The collision monitor its runs have, and so the lidar they read: the `[sim]`
    /// one, or the one the pilot adds for navigation or localization
    /// ([`onboard::MonitorConfig::running`]).
    pub fn monitor(&self) -> Option<onboard::MonitorConfig> {
        onboard::MonitorConfig::running(
            self.sim.monitor,
            self.navigation.is_some() || self.localizes(),
        )
    }

    /// Whether its runs localize: as `[localization] enabled` (or `--no-localization`)
    /// says, and otherwise when the robot drives a map with a lidar (a `[sim]` monitor or
    /// `[navigation]`).
    pub fn localizes(&self) -> bool {
        self.localization.enabled.unwrap_or(
            self.world.map().is_some() && (self.sim.monitor.is_some() || self.navigation.is_some()),
        )
    }

    /// The scenario with localization on or off (`--no-localization`), whatever the file
    /// says.
    pub fn with_localization(mut self, on: bool) -> Self {
        self.localization.enabled = Some(on);
        self
    }

    /// The files it was read from, as `atomic_write::Outputs::inputs` takes them.
    pub fn inputs(&self) -> Vec<&FsPath> {
        self.files.iter().map(PathBuf::as_path).collect()
    }

    /// The planning problem this scenario poses. Start and goal were checked on load.
    pub fn problem(&self) -> Problem<'_> {
        Problem::new(&self.world, self.robot, self.start, self.goal)
            .expect("checked when the scenario was loaded")
    }
}

/// Largest scenario file read (bytes): thousands of obstacles fit in far less.
pub const MAX_SCENARIO_BYTES: u64 = 4 << 20;

impl Scenario {
    /// Reads and checks a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError`] for an unreadable file, bad TOML, a missing, unknown or
    /// out-of-range field, or a start or goal outside the room or inside a C-obstacle.
    pub fn load(file: &FsPath) -> Result<Scenario, ScenarioError> {
        Self::load_with(file, None)
    }

    /// [`Scenario::load`], with the simulator backend forced to `backend` (the `--sim`
    /// flag): the backend's defaults apply, then whatever the `[sim]` table sets.
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub fn load_with(file: &FsPath, backend: Option<Backend>) -> Result<Scenario, ScenarioError> {
        let text = read_capped(file, MAX_SCENARIO_BYTES).map_err(|problem| ScenarioError {
            file: file.to_path_buf(),
            field: "(file)".to_string(),
            problem: problem.to_string(),
        })?;
        Self::from_toml(&text, file, backend)
    }

    /// A scenario from TOML `text`, as if read from `file`: relative map paths are taken
    /// from `file`'s folder, and errors name `file`.
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub fn from_toml(
        text: &str,
        file: &FsPath,
        backend: Option<Backend>,
    ) -> Result<Scenario, ScenarioError> {
        let err = |field: &str, problem: String| ScenarioError {
            file: file.to_path_buf(),
            field: field.to_string(),
            problem,
        };
        if text.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(err(
                "(file)",
                format!("larger than the {MAX_SCENARIO_BYTES} bytes a scenario may take"),
            ));
        }
        let table: Table = text.parse().map_err(|e: toml::de::Error| {
            err(
                "(file)",
                format!(
                    "not valid TOML: {}{}",
                    toml_at(text, &e),
                    e.message().trim()
                ),
            )
        })?;
        parse(file, &table, backend)
    }
}

/// Where in `text` a TOML error lies, as `line L, column C: ` (with the offending text
/// when it is short and on one line), or nothing when the parser gives no place.
fn toml_at(text: &str, e: &toml::de::Error) -> String {
    e.span().map_or_else(String::new, |span| {
        let before = &text[..span.start.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        let what = text.get(span).unwrap_or_default().trim();
        if what.is_empty() || what.len() > 40 || what.contains('\n') {
            format!("line {line}, column {column}: ")
        } else {
            format!("line {line}, column {column}, at `{}`: ", shown(what))
        }
    })
}

const TOP_LEVEL: [&str; 13] = [
    "name",
    "room",
    "map",
    "robot",
    "start",
    "goal",
    "obstacles",
    "walkers",
    "planner",
    "controller",
    "sim",
    "navigation",
    "localization",
];

fn parse(file: &FsPath, root: &Table, backend: Option<Backend>) -> Result<Scenario, ScenarioError> {
    let top = Fields {
        file,
        at: String::new(),
        table: root,
    };
    top.only(&TOP_LEVEL)?;
    let name = match top.string("name")? {
        Some(n) if !n.trim().is_empty() => n.to_string(),
        Some(_) => return Err(top.error("name", "must not be empty")),
        None => file.file_stem().map_or_else(
            || "scenario".to_string(),
            |s| s.to_string_lossy().into_owned(),
        ),
    };
    let robot = obstacles::parse_robot(&top)?;
    let Room {
        world,
        truth,
        hidden,
        files: map_files,
    } = parse_room(&top, &robot)?;
    let truth = truth.with_walkers(obstacles::parse_walkers(&top)?);
    let (start, goal, goal_tolerance) = parse_poses(&top)?;
    let settings = planner::parse_planner(&top, &robot, goal_tolerance, &world)?;
    let controller = controller::parse_controller(&top)?;
    let sim = sim::parse_sim(&top, backend)?;
    let navigation = nav::parse_navigation(&top)?;
    let localization = localize::parse_localization(&top)?;
    // The planner's world first, then the true one: the robot must start free of both.
    for (w, note) in [
        (&world, ""),
        (&truth, " (counting the obstacles with known = false)"),
    ] {
        if let Err(e) = Problem::new(w, robot, start, goal) {
            let field = match &e {
                PlanError::OutsideRoom { which, .. } | PlanError::InCollision { which, .. } => {
                    *which
                }
                _ => "(file)",
            };
            return Err(top.error(field, format!("{e}{note}")));
        }
    }
    check_walkers_clear_of_start(&top, &truth, &robot, start)?;
    // The default is the best pipeline; the report's (`rrt-seed`, with its controller and
    // flat-out timing) is one setting away.
    let algorithm = settings.algorithm.unwrap_or(Algorithm::Rrt);
    let scenario = Scenario {
        name,
        world,
        truth,
        hidden,
        robot,
        start,
        goal,
        goal_tolerance,
        algorithm,
        planner: Config::report(&robot),
        seed: settings.seed.unwrap_or(1),
        controller: ControllerConfig::REPORT,
        sim,
        navigation,
        localization,
        files: std::iter::once(file.to_path_buf())
            .chain(map_files)
            .collect(),
        settings,
        file_controller: controller,
    };
    Ok(scenario.with_algorithm(algorithm))
}

/// `[room]` or `[map]`, and `[[obstacles]]`: the world as the planner knows it, and the
/// true one (every obstacle, `known = false` ones too).
/// The worlds a scenario describes, and the map files they came from.
struct Room {
    /// As the planner knows it.
    world: World,
    /// As it is, with the obstacles marked `known = false`.
    truth: World,
    /// The obstacles marked `known = false`.
    hidden: Vec<planning::Obstacle>,
    /// A map's YAML and image (none for a `[room]`).
    files: Vec<PathBuf>,
}

fn parse_room(top: &Fields<'_>, robot: &Robot) -> Result<Room, ScenarioError> {
    let (obstacles, known): (Vec<_>, Vec<_>) = obstacles::parse_obstacles(top)?.into_iter().unzip();
    let mut files = Vec::new();
    let world = if let Some(map) = top.sub("map")? {
        if top.sub("room")?.is_some() {
            return Err(top.error(
                "room",
                "a scenario with a [map] takes its room from the map's extent; remove [room]",
            ));
        }
        let (world, yaml, image) = parse_map(top.file, &map, obstacles)?;
        files = vec![yaml, image];
        world
    } else {
        let room = top.required_sub("room")?;
        room.only(&["width", "height"])?;
        let (width, height) = (
            room.positive("width", None)?,
            room.positive("height", None)?,
        );
        World::new(width, height, obstacles).map_err(|e| room.error("width", e.to_string()))?
    };
    let (width, height) = (world.width(), world.height());
    let (seen, hidden): (Vec<_>, Vec<_>) = world
        .obstacles()
        .iter()
        .cloned()
        .zip(&known)
        .partition(|(_, k)| **k);
    let strip = |v: Vec<(planning::Obstacle, &bool)>| v.into_iter().map(|(o, _)| o).collect();
    let (seen, hidden): (Vec<_>, Vec<_>) = (strip(seen), strip(hidden));
    if 2.0 * robot.inflation >= width.min(height) {
        return Err(top.error(
            "robot.inflation",
            format!(
                "{} m leaves no free space in a {} × {} m room",
                robot.inflation,
                model::readable(width),
                model::readable(height)
            ),
        ));
    }
    // Without unknown obstacles both are the one world (and share its caches).
    let known = if hidden.is_empty() {
        world.clone()
    } else {
        world.with_obstacles(seen)
    };
    Ok(Room {
        world: known,
        truth: world,
        hidden,
        files,
    })
}

/// A run cannot begin inside a person: a walker overlapping the footprint at the start at
/// t = 0 is refused, naming it.
fn check_walkers_clear_of_start(
    top: &Fields<'_>,
    truth: &World,
    robot: &Robot,
    start: Pose,
) -> Result<(), ScenarioError> {
    for (i, w) in truth.walkers().iter().enumerate() {
        let c = w.at(0.0);
        let gap = (c[0] - start.x).hypot(c[1] - start.y) - w.radius() - robot.footprint_radius;
        if gap < 0.0 {
            return Err(top.error(
                &format!("walkers[{i}]"),
                format!(
                    "at t = 0 it stands at ({}, {}) with radius {} m, overlapping the robot's footprint (radius {} m) at the start by {:.3} m; a run cannot begin inside a person",
                    model::readable(c[0]),
                    model::readable(c[1]),
                    model::readable(w.radius()),
                    robot.footprint_radius,
                    -gap
                ),
            ));
        }
    }
    Ok(())
}

/// `[map]`: a map_server YAML file (relative to the scenario) and what unknown cells are.
fn parse_map(
    file: &FsPath,
    map: &Fields<'_>,
    obstacles: Vec<planning::Obstacle>,
) -> Result<(World, PathBuf, PathBuf), ScenarioError> {
    map.only(&["yaml", "unknown"])?;
    let yaml = match map.string("yaml")? {
        Some(y) if !y.is_empty() => y,
        _ => return Err(map.error("yaml", "must name the map's YAML file")),
    };
    let unknown_free = match map.string("unknown")? {
        None | Some("occupied") => false,
        Some("free") => true,
        Some(other) => {
            return Err(map.error(
                "unknown",
                format!("{:?} is not \"occupied\" or \"free\"", shown(other)),
            ));
        }
    };
    let path = file.parent().unwrap_or(FsPath::new("")).join(yaml);
    let (grid, image) = ros_map::load_with_image(&path).map_err(|e| ScenarioError {
        file: e.file,
        field: e.key,
        problem: e.problem,
    })?;
    let world = World::on_map(planning::GridObstacles::new(grid, unknown_free), obstacles);
    Ok((world, path, image))
}

/// `[start]` and `[goal]`: the two poses and the goal range.
fn parse_poses(top: &Fields<'_>) -> Result<(Pose, Pose, f64), ScenarioError> {
    let start = top.required_sub("start")?;
    start.only(&["x", "y", "theta"])?;
    // Headings are wrapped on input: a heading of 1e16 rad is some heading in (−π, π].
    let start_pose = Pose::new(
        start.required("x")?,
        start.required("y")?,
        model::wrap_angle(start.number("theta")?.unwrap_or(0.0)),
    );
    let goal = top.required_sub("goal")?;
    goal.only(&["x", "y", "theta", "tolerance"])?;
    let goal_pose = Pose::new(
        goal.required("x")?,
        goal.required("y")?,
        model::wrap_angle(goal.number("theta")?.unwrap_or(0.0)),
    );
    let tolerance = goal.positive("tolerance", Some(0.1))?;
    Ok((start_pose, goal_pose, tolerance))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repo(file: &str) -> PathBuf {
        FsPath::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(file)
    }

    #[test]
    fn seed_files_are_the_seed_layouts() {
        for (file, world) in [
            ("scenarios/seed-1.toml", geometry::layouts::seed1()),
            ("scenarios/seed-2.toml", geometry::layouts::seed2()),
        ] {
            let s = Scenario::load(&repo(file)).unwrap();
            let kinds = |w: &World| {
                w.obstacles()
                    .iter()
                    .map(|o| o.kind().clone())
                    .collect::<Vec<_>>()
            };
            assert_eq!(kinds(&s.world), kinds(&world), "{file}");
            assert_eq!((s.world.width(), s.world.height()), (10.0, 10.0));
            assert_eq!(s.start, Pose::new(1.0, 1.0, 0.0));
            assert_eq!(s.goal, Pose::new(9.0, 9.0, 0.0));
            assert_eq!(s.robot, Robot::TURTLEBOT3_WAFFLE);
            assert_eq!(s.algorithm, Algorithm::Rrt);
            assert_eq!(s.controller, ControllerConfig::KANAYAMA);
            // The report profile is the report's planner, controller and timing.
            let report = s.clone().with_algorithm(Algorithm::ReportRrt);
            // The files set the report's 10 000 iterations, which bound every planner.
            let mut expected = Config::report(&report.robot);
            expected.set_max_iterations(10_000);
            assert_eq!(report.planner, expected);
            assert_eq!(report.controller, ControllerConfig::REPORT);
            assert_eq!(s.seed, 1);
        }
    }

    #[test]
    fn optional_sections_take_their_defaults() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("tiny.toml");
        std::fs::write(&f, "[room]\nwidth = 3\nheight = 2\n[start]\nx = 0.5\ny = 0.5\n[goal]\nx = 2.5\ny = 1.5\ntheta = 1\n").unwrap();
        let s = Scenario::load(&f).unwrap();
        assert_eq!(s.name, "tiny");
        assert_eq!(s.goal, Pose::new(2.5, 1.5, 1.0));
        assert_eq!(s.goal_tolerance, 0.1);
        assert!(s.world.obstacles().is_empty());
    }
}
