//! Scenario files (SPEC §7): TOML read into a table, every field checked by name, then
//! turned into the validated types the libraries take. Errors name the file, the field
//! (as a dotted path such as `obstacles[2].radius`) and what is wrong.

use std::path::{Path as FsPath, PathBuf};

use control::{GoalTolerance, IoLinearization, Kanayama, Law, PointB, PostureRegulator, Tracker};
use geometry::{GeometryError, Obstacle, World};
use model::{Pose, Robot};
use planner_rrt::{Algorithm, Config, PlanError, Problem, Profile};
use sim::{Backend, SimConfig};
use toml::{Table, Value};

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
    /// The room.
    pub world: World,
    /// The robot.
    pub robot: Robot,
    /// Start pose.
    pub start: Pose,
    /// Goal pose.
    pub goal: Pose,
    /// Planner parameters.
    pub planner: Config,
    /// Planner seed (`[planner] seed`, default 1).
    pub seed: u64,
    /// Planner (`[planner] algorithm`, default `rrt`; `rrt-seed` is the report's).
    pub algorithm: Algorithm,
    /// `[planner] smooth` as written, if it was.
    pub smooth_setting: Option<bool>,
    /// A velocity profile the file asks for, if it does.
    pub profile_setting: Option<Profile>,
    /// The file has a `[controller]` table.
    pub controller_setting: bool,
    /// Controller.
    pub tracker: Tracker,
    /// Simulator.
    pub sim: SimConfig,
}

impl Scenario {
    /// The scenario planned with `algorithm` instead (the `--planner` flag); smoothing and
    /// the controller follow the new planner unless the file sets them.
    pub fn with_algorithm(mut self, algorithm: Algorithm) -> Self {
        self.algorithm = algorithm;
        self.planner.smooth = self
            .smooth_setting
            .unwrap_or(algorithm != Algorithm::RrtSeed);
        if !self.controller_setting {
            self.tracker = default_tracker(algorithm);
        }
        self.planner.profile = self.profile_setting.or_else(|| default_profile(algorithm));
        self
    }

    /// The planning problem this scenario poses. Start and goal were checked on load.
    pub fn problem(&self) -> Problem<'_> {
        Problem::new(&self.world, self.robot, self.start, self.goal)
            .expect("checked when the scenario was loaded")
    }
}

/// Reads and checks a scenario file.
///
/// # Errors
/// [`ScenarioError`] for an unreadable file, bad TOML, a missing, unknown or out-of-range
/// field, or a start or goal outside the room or inside a C-obstacle.
pub fn load(file: &FsPath) -> Result<Scenario, ScenarioError> {
    load_with(file, None)
}

/// [`load`], with the simulator backend forced to `backend` (the `--sim` flag): the
/// backend's defaults apply, then whatever the `[sim]` table sets.
///
/// # Errors
/// As [`load`].
pub fn load_with(file: &FsPath, backend: Option<Backend>) -> Result<Scenario, ScenarioError> {
    let err = |field: &str, problem: String| ScenarioError {
        file: file.to_path_buf(),
        field: field.to_string(),
        problem,
    };
    let text =
        std::fs::read_to_string(file).map_err(|e| err("(file)", format!("cannot read: {e}")))?;
    let table: Table = text.parse().map_err(|e: toml::de::Error| {
        err("(file)", format!("not valid TOML: {}", e.message().trim()))
    })?;
    parse(file, &table, backend)
}

/// A table being read, with its dotted location for messages.
struct Fields<'a> {
    file: &'a FsPath,
    at: String,
    table: &'a Table,
}

impl<'a> Fields<'a> {
    fn path(&self, key: &str) -> String {
        if self.at.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.at)
        }
    }

    fn error(&self, key: &str, problem: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.to_path_buf(),
            field: self.path(key),
            problem: problem.into(),
        }
    }

    fn only(&self, allowed: &[&str]) -> Result<(), ScenarioError> {
        match self.table.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(k) => Err(self.error(
                k,
                format!("unknown field (expected one of: {})", allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }

    fn sub(&self, key: &str) -> Result<Option<Fields<'a>>, ScenarioError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::Table(t)) => Ok(Some(Fields {
                file: self.file,
                at: self.path(key),
                table: t,
            })),
            Some(v) => Err(self.error(key, format!("expected a table, got {}", v.type_str()))),
        }
    }

    fn required_sub(&self, key: &str) -> Result<Fields<'a>, ScenarioError> {
        self.sub(key)?
            .ok_or_else(|| self.error(key, "missing (a required table)"))
    }

    fn number(&self, key: &str) -> Result<Option<f64>, ScenarioError> {
        let value = match self.table.get(key) {
            None => return Ok(None),
            Some(Value::Float(f)) => *f,
            Some(Value::Integer(i)) => *i as f64,
            Some(v) => {
                return Err(self.error(key, format!("expected a number, got {}", v.type_str())));
            }
        };
        if !value.is_finite() {
            return Err(self.error(key, format!("must be a finite number, got {value}")));
        }
        Ok(Some(value))
    }

    fn required(&self, key: &str) -> Result<f64, ScenarioError> {
        self.number(key)?
            .ok_or_else(|| self.error(key, "missing (a required number)"))
    }

    fn positive(&self, key: &str, default: Option<f64>) -> Result<f64, ScenarioError> {
        let v = match default {
            Some(d) => self.number(key)?.unwrap_or(d),
            None => self.required(key)?,
        };
        if v <= 0.0 {
            return Err(self.error(key, format!("must be positive, got {v}")));
        }
        Ok(v)
    }

    fn integer(&self, key: &str, default: u64, min: u64) -> Result<u64, ScenarioError> {
        match self.table.get(key) {
            None => Ok(default),
            Some(Value::Integer(i)) if *i >= min as i64 => Ok(*i as u64),
            Some(Value::Integer(i)) => {
                Err(self.error(key, format!("must be at least {min}, got {i}")))
            }
            Some(v) => Err(self.error(key, format!("expected an integer, got {}", v.type_str()))),
        }
    }

    fn string(&self, key: &str) -> Result<Option<&'a str>, ScenarioError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.error(key, format!("expected a string, got {}", v.type_str()))),
        }
    }

    fn point(&self, key: &str, value: &Value) -> Result<[f64; 2], ScenarioError> {
        let bad = || {
            self.error(
                key,
                format!("expected [x, y], two finite numbers, got {value}"),
            )
        };
        let Value::Array(a) = value else {
            return Err(bad());
        };
        let num = |v: &Value| match v {
            Value::Float(f) if f.is_finite() => Some(*f),
            Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        match a.as_slice() {
            [x, y] => Ok([num(x).ok_or_else(bad)?, num(y).ok_or_else(bad)?]),
            _ => Err(bad()),
        }
    }

    fn required_point(&self, key: &str) -> Result<[f64; 2], ScenarioError> {
        let v = self
            .table
            .get(key)
            .ok_or_else(|| self.error(key, "missing (expected [x, y])"))?;
        self.point(key, v)
    }
}

fn parse(file: &FsPath, root: &Table, backend: Option<Backend>) -> Result<Scenario, ScenarioError> {
    let top = Fields {
        file,
        at: String::new(),
        table: root,
    };
    top.only(&[
        "name",
        "room",
        "robot",
        "start",
        "goal",
        "obstacles",
        "planner",
        "controller",
        "sim",
    ])?;
    let name = match top.string("name")? {
        Some(n) if !n.trim().is_empty() => n.to_string(),
        Some(_) => return Err(top.error("name", "must not be empty")),
        None => file.file_stem().map_or_else(
            || "scenario".to_string(),
            |s| s.to_string_lossy().into_owned(),
        ),
    };

    let room = top.required_sub("room")?;
    room.only(&["width", "height"])?;
    let (width, height) = (
        room.positive("width", None)?,
        room.positive("height", None)?,
    );

    let robot = parse_robot(&top)?;

    let start = top.required_sub("start")?;
    start.only(&["x", "y", "theta"])?;
    let start_pose = Pose::new(
        start.required("x")?,
        start.required("y")?,
        start.number("theta")?.unwrap_or(0.0),
    );
    let goal = top.required_sub("goal")?;
    goal.only(&["x", "y", "theta", "tolerance"])?;
    let goal_pose = Pose::new(
        goal.required("x")?,
        goal.required("y")?,
        goal.number("theta")?.unwrap_or(0.0),
    );
    let tolerance = goal.positive("tolerance", Some(0.1))?;

    let obstacles = parse_obstacles(&top)?;
    let world =
        World::new(width, height, obstacles).map_err(|e| room.error("width", e.to_string()))?;
    if 2.0 * robot.inflation >= width.min(height) {
        return Err(top.error(
            "robot.inflation",
            format!(
                "{} m leaves no free space in a {width} × {height} m room",
                robot.inflation
            ),
        ));
    }

    let mut planner = Config {
        goal_tolerance: tolerance,
        ..Config::seed(&robot)
    };
    let mut seed = 1;
    // The default is the best pipeline; the report's (`rrt-seed`, with its controller and
    // flat-out timing: the seed profile) is one setting away.
    let mut algorithm = Algorithm::Rrt;
    let mut smooth = None;
    let mut profile_setting = None;
    if let Some(p) = top.sub("planner")? {
        p.only(&[
            "algorithm",
            "max_iterations",
            "seed",
            "sample_spacing",
            "p_forward",
            "smooth",
            "rho",
            "goal_bias",
            "extend",
            "star_iterations",
            "speed_factor",
            "acceleration",
            "angular_acceleration",
        ])?;
        if let Some(name) = p.string("algorithm")? {
            algorithm = Algorithm::from_name(name).ok_or_else(|| {
                let known: Vec<&str> = Algorithm::ALL.iter().map(|a| a.name()).collect();
                p.error(
                    "algorithm",
                    format!("unknown planner {name:?} (known: {})", known.join(", ")),
                )
            })?;
        }
        planner.max_iterations =
            p.integer("max_iterations", planner.max_iterations as u64, 1)? as usize;
        seed = p.integer("seed", seed, 0)?;
        planner.sample_spacing = p.positive("sample_spacing", Some(planner.sample_spacing))?;
        planner.p_forward = p.number("p_forward")?.unwrap_or(planner.p_forward);
        if !(0.0..=1.0).contains(&planner.p_forward) {
            return Err(p.error(
                "p_forward",
                format!("must lie in [0, 1], got {}", planner.p_forward),
            ));
        }
        smooth = match p.table.get("smooth") {
            None => None,
            Some(Value::Boolean(b)) => Some(*b),
            Some(v) => {
                return Err(p.error(
                    "smooth",
                    format!("expected true or false, got {}", v.type_str()),
                ));
            }
        };
        planner.rho = p.positive("rho", Some(planner.rho))?;
        planner.goal_bias = p.number("goal_bias")?.unwrap_or(planner.goal_bias);
        if !(0.0..1.0).contains(&planner.goal_bias) {
            return Err(p.error(
                "goal_bias",
                format!("must lie in [0, 1), got {}", planner.goal_bias),
            ));
        }
        planner.extend = p.positive("extend", Some(planner.extend))?;
        planner.star_iterations =
            p.integer("star_iterations", planner.star_iterations as u64, 1)? as usize;
        let d = Profile::DEFAULT;
        let given = ["speed_factor", "acceleration", "angular_acceleration"]
            .iter()
            .any(|k| p.table.contains_key(*k));
        let speed_factor = p.positive("speed_factor", Some(d.speed_factor))?;
        if speed_factor > 1.0 {
            return Err(p.error(
                "speed_factor",
                format!("is a share of the drivable speed, at most 1, got {speed_factor}"),
            ));
        }
        profile_setting = given.then_some(Profile {
            speed_factor,
            acceleration: p.positive("acceleration", Some(d.acceleration))?,
            angular_acceleration: p
                .positive("angular_acceleration", Some(d.angular_acceleration))?,
        });
    }
    // The report's planner runs as the report did; the others are smoothed unless told not.
    planner.smooth = smooth.unwrap_or(algorithm != Algorithm::RrtSeed);
    planner.profile = profile_setting.or_else(|| default_profile(algorithm));

    let tracker = parse_controller(&top)?;
    let sim = parse_sim(&top, backend)?;

    if let Err(e) = Problem::new(&world, robot, start_pose, goal_pose) {
        let field = match &e {
            PlanError::OutsideRoom { which, .. } | PlanError::InCollision { which, .. } => *which,
            _ => "(file)",
        };
        return Err(top.error(field, e.to_string()));
    }
    Ok(Scenario {
        name,
        world,
        robot,
        start: start_pose,
        goal: goal_pose,
        planner,
        seed,
        algorithm,
        smooth_setting: smooth,
        profile_setting,
        controller_setting: top.table.contains_key("controller"),
        tracker: if top.table.contains_key("controller") {
            tracker
        } else {
            default_tracker(algorithm)
        },
        sim,
    })
}

fn parse_robot(top: &Fields<'_>) -> Result<Robot, ScenarioError> {
    let Some(r) = top.sub("robot")? else {
        return Ok(Robot::TURTLEBOT3_WAFFLE);
    };
    r.only(&[
        "preset",
        "inflation",
        "footprint_radius",
        "v_max",
        "omega_max",
        "wheel_radius",
        "wheel_separation",
    ])?;
    let base = match r.string("preset")? {
        None | Some("turtlebot3-waffle") => Robot::TURTLEBOT3_WAFFLE,
        Some(other) => {
            return Err(r.error(
                "preset",
                format!("unknown preset {other:?} (known: turtlebot3-waffle)"),
            ));
        }
    };
    let robot = Robot {
        inflation: r.positive("inflation", Some(base.inflation))?,
        footprint_radius: r.positive("footprint_radius", Some(base.footprint_radius))?,
        v_max: r.positive("v_max", Some(base.v_max))?,
        omega_max: r.positive("omega_max", Some(base.omega_max))?,
        wheel_radius: r.positive("wheel_radius", Some(base.wheel_radius))?,
        wheel_separation: r.positive("wheel_separation", Some(base.wheel_separation))?,
    };
    robot.validate().map_err(|e| match e {
        model::RobotError::InflationBelowFootprint { .. } => r.error("inflation", e.to_string()),
        model::RobotError::NotPositive { field, .. } => r.error(field, e.to_string()),
        _ => r.error("(robot)", e.to_string()),
    })
}

fn parse_obstacles(top: &Fields<'_>) -> Result<Vec<Obstacle>, ScenarioError> {
    let list = match top.table.get("obstacles") {
        None => return Ok(Vec::new()),
        Some(Value::Array(a)) => a,
        Some(v) => {
            return Err(top.error(
                "obstacles",
                format!(
                    "expected an array of tables [[obstacles]], got {}",
                    v.type_str()
                ),
            ));
        }
    };
    let mut out = Vec::with_capacity(list.len());
    for (i, item) in list.iter().enumerate() {
        let at = format!("obstacles[{i}]");
        let Value::Table(t) = item else {
            return Err(top.error(&at, format!("expected a table, got {}", item.type_str())));
        };
        let o = Fields {
            file: top.file,
            at,
            table: t,
        };
        let kind = o
            .string("kind")?
            .ok_or_else(|| o.error("kind", "missing (cylinder, box or polygon)"))?;
        if t.contains_key("height") {
            o.positive("height", None)?;
        }
        let geometry_error = |e: GeometryError| match &e {
            GeometryError::NotPositive { what, .. } | GeometryError::NotFinite { what, .. } => {
                o.error(what, e.to_string())
            }
            GeometryError::BadPolygon(p) => o.error("vertices", p.clone()),
            _ => o.error("kind", e.to_string()),
        };
        let obstacle = match kind {
            "cylinder" => {
                o.only(&["kind", "center", "radius", "height"])?;
                Obstacle::cylinder(o.required_point("center")?, o.positive("radius", None)?)
                    .map_err(geometry_error)?
            }
            "box" => {
                o.only(&["kind", "center", "size", "yaw", "height"])?;
                let size = o.required_point("size")?;
                if size[0] <= 0.0 || size[1] <= 0.0 {
                    return Err(o.error(
                        "size",
                        format!(
                            "both sides must be positive, got [{}, {}]",
                            size[0], size[1]
                        ),
                    ));
                }
                let yaw = o.number("yaw")?.unwrap_or(0.0);
                Obstacle::rectangle(o.required_point("center")?, size, yaw)
                    .map_err(geometry_error)?
            }
            "polygon" => {
                o.only(&["kind", "vertices", "height"])?;
                let vs = match t.get("vertices") {
                    Some(Value::Array(a)) => a,
                    Some(v) => {
                        return Err(o.error(
                            "vertices",
                            format!("expected an array of [x, y], got {}", v.type_str()),
                        ));
                    }
                    None => {
                        return Err(o.error("vertices", "missing (expected an array of [x, y])"));
                    }
                };
                let points = vs
                    .iter()
                    .enumerate()
                    .map(|(j, v)| o.point(&format!("vertices[{j}]"), v))
                    .collect::<Result<Vec<_>, _>>()?;
                Obstacle::polygon(&points).map_err(geometry_error)?
            }
            other => {
                return Err(o.error(
                    "kind",
                    format!("unknown obstacle kind {other:?} (cylinder, box or polygon)"),
                ));
            }
        };
        out.push(obstacle);
    }
    Ok(out)
}

/// The `[sim]` table: the backend, then every setting defaulting to that backend's.
fn parse_sim(top: &Fields<'_>, forced: Option<Backend>) -> Result<SimConfig, ScenarioError> {
    let preset = |b: Backend| match b {
        Backend::Kinematic => SimConfig::KINEMATIC,
        Backend::Dynamic => SimConfig::DYNAMIC,
    };
    let Some(s) = top.sub("sim")? else {
        return Ok(preset(forced.unwrap_or(Backend::Kinematic)));
    };
    s.only(&[
        "backend",
        "rate_hz",
        "physics_hz",
        "posture_timeout",
        "motor_time_constant",
        "wheel_acceleration",
        "latency_periods",
        "encoder_ticks_per_rev",
        "encoder_noise",
        "slip",
        "mass",
        "inertia",
        "wheel_inertia",
        "torque_limit",
        "friction",
        "longitudinal_stiffness",
        "lateral_stiffness",
        "drive_load",
        "tyre_radius_error",
    ])?;
    let named = match s.string("backend")? {
        None | Some("kinematic") => Backend::Kinematic,
        Some("dynamic") => Backend::Dynamic,
        Some(other) => {
            return Err(s.error(
                "backend",
                format!("unknown backend {other:?} (kinematic or dynamic)"),
            ));
        }
    };
    let mut sim = preset(forced.unwrap_or(named));
    sim.rate_hz = s.positive("rate_hz", Some(sim.rate_hz))?;
    sim.physics_hz = s.positive("physics_hz", Some(sim.physics_hz))?;
    sim.posture_timeout = s.positive("posture_timeout", Some(sim.posture_timeout))?;
    sim.motor.time_constant = s
        .number("motor_time_constant")?
        .unwrap_or(sim.motor.time_constant);
    if let Some(a) = s.number("wheel_acceleration")? {
        // 0 means "no limit", as a TOML file cannot spell infinity portably.
        sim.motor.wheel_acceleration = if a == 0.0 { f64::INFINITY } else { a };
    }
    sim.motor.latency_periods =
        u32::try_from(s.integer("latency_periods", u64::from(sim.motor.latency_periods), 0)?)
            .map_err(|_| s.error("latency_periods", "too large"))?;
    sim.odometry.ticks_per_rev = u32::try_from(s.integer(
        "encoder_ticks_per_rev",
        u64::from(sim.odometry.ticks_per_rev),
        0,
    )?)
    .map_err(|_| s.error("encoder_ticks_per_rev", "too large"))?;
    sim.odometry.encoder_noise = s
        .number("encoder_noise")?
        .unwrap_or(sim.odometry.encoder_noise);
    sim.odometry.slip = s.number("slip")?.unwrap_or(sim.odometry.slip);
    let d = &mut sim.dynamic;
    d.mass = s.positive("mass", Some(d.mass))?;
    d.inertia = s.positive("inertia", Some(d.inertia))?;
    d.wheel_inertia = s.positive("wheel_inertia", Some(d.wheel_inertia))?;
    d.torque_limit = s.positive("torque_limit", Some(d.torque_limit))?;
    d.friction = s.positive("friction", Some(d.friction))?;
    d.longitudinal_stiffness =
        s.positive("longitudinal_stiffness", Some(d.longitudinal_stiffness))?;
    d.lateral_stiffness = s.positive("lateral_stiffness", Some(d.lateral_stiffness))?;
    d.drive_load = s.positive("drive_load", Some(d.drive_load))?;
    if d.drive_load > 1.0 {
        return Err(s.error(
            "drive_load",
            format!("is a share of the weight, at most 1, got {}", d.drive_load),
        ));
    }
    if let Some(v) = s.table.get("tyre_radius_error") {
        let [r, l] = s.point("tyre_radius_error", v)?;
        if r.abs() >= 0.5 || l.abs() >= 0.5 {
            return Err(s.error(
                "tyre_radius_error",
                format!("relative errors must lie within ±0.5, got [{r}, {l}]"),
            ));
        }
        d.tyre_radius_error = (r, l);
    }
    sim.validate().map_err(|e| match e {
        sim::SimError::NotPositive { field, .. }
        | sim::SimError::Negative { field, .. }
        | sim::SimError::TooHigh { field, .. } => s.error(field, e.to_string()),
        _ => s.error("(sim)", e.to_string()),
    })
}

/// The report's planner drives every motion flat out, as the report did; the others plan
/// a velocity profile from rest to rest with room to spare for the controller.
fn default_profile(algorithm: Algorithm) -> Option<Profile> {
    (algorithm != Algorithm::RrtSeed).then_some(Profile::DEFAULT)
}

/// The controller when the file names none: the report's planner runs with the report's
/// controller (the seed profile); the other planners' paths run along the C-obstacles'
/// edges, where the seed controller's 0.2 m errors would touch, so they get the most
/// accurate tracker measured (`cargo xtask controllers`): Kanayama's.
fn default_tracker(algorithm: Algorithm) -> Tracker {
    if algorithm == Algorithm::RrtSeed {
        Tracker::SEED
    } else {
        Tracker::KANAYAMA
    }
}

fn parse_controller(top: &Fields<'_>) -> Result<Tracker, ScenarioError> {
    let Some(c) = top.sub("controller")? else {
        return Ok(Tracker::SEED);
    };
    let mut t = match c.string("kind")? {
        None | Some("io-linearization-seed") => Tracker::SEED,
        Some("io-linearization") => Tracker::CORRECTED,
        Some("kanayama") => Tracker::KANAYAMA,
        Some("pure-pursuit") => Tracker::PURE_PURSUIT,
        Some(other) => {
            return Err(c.error(
                "kind",
                format!("unknown controller {other:?} (io-linearization-seed, io-linearization, kanayama, pure-pursuit)"),
            ));
        }
    };
    c.only(&[
        "kind",
        "io_k1",
        "io_k2",
        "kx",
        "ky",
        "ktheta",
        "b",
        "b_min",
        "posture_k1",
        "posture_k2",
        "posture_k3",
        "position_tolerance",
        "heading_tolerance",
    ])?;
    t.law = match t.law {
        Law::IoLinearization(io) => {
            for k in ["kx", "ky", "ktheta"] {
                if c.table.contains_key(k) {
                    return Err(c.error(k, "is a gain of kind = \"kanayama\""));
                }
            }
            Law::IoLinearization(IoLinearization {
                k1: c.positive("io_k1", Some(io.k1))?,
                k2: c.positive("io_k2", Some(io.k2))?,
            })
        }
        Law::PurePursuit(p) => {
            for key in ["io_k1", "io_k2", "b", "b_min", "kx", "ky", "ktheta"] {
                if c.table.contains_key(key) {
                    return Err(c.error(key, "is not a setting of kind = \"pure-pursuit\""));
                }
            }
            Law::PurePursuit(p)
        }
        Law::Kanayama(k) => {
            for key in ["io_k1", "io_k2", "b", "b_min"] {
                if c.table.contains_key(key) {
                    return Err(c.error(key, "is a setting of the io-linearization controllers"));
                }
            }
            Law::Kanayama(Kanayama {
                kx: c.positive("kx", Some(k.kx))?,
                ky: c.positive("ky", Some(k.ky))?,
                ktheta: c.positive("ktheta", Some(k.ktheta))?,
            })
        }
    };
    t.b = match (c.number("b")?, c.number("b_min")?) {
        (Some(_), Some(_)) => {
            return Err(c.error(
                "b",
                "give either b (fixed) or b_min (sample spacing, bounded), not both",
            ));
        }
        (Some(_), None) => PointB::Fixed(c.positive("b", None)?),
        (None, Some(_)) => PointB::SampleSpacing {
            min: c.positive("b_min", None)?,
        },
        (None, None) => t.b,
    };
    t.posture = PostureRegulator {
        k1: c.positive("posture_k1", Some(t.posture.k1))?,
        k2: c.positive("posture_k2", Some(t.posture.k2))?,
        k3: c.number("posture_k3")?.unwrap_or(t.posture.k3),
    };
    t.tolerance = GoalTolerance {
        position: c.positive("position_tolerance", Some(t.tolerance.position))?,
        heading: c.positive("heading_tolerance", Some(t.tolerance.heading))?,
    };
    t.validate().map_err(|e| match e {
        control::ControlError::NotPositive { field, .. } => c.error(field, e.to_string()),
        _ => c.error("(controller)", e.to_string()),
    })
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
            let s = load(&repo(file)).unwrap();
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
            assert_eq!(s.tracker, Tracker::KANAYAMA);
            // The seed profile is the report's planner, controller and timing.
            let seed = s.clone().with_algorithm(Algorithm::RrtSeed);
            assert_eq!(seed.planner, Config::seed(&seed.robot));
            assert_eq!(seed.tracker, Tracker::SEED);
            assert_eq!(s.seed, 1);
        }
    }

    #[test]
    fn optional_sections_take_their_defaults() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("tiny.toml");
        std::fs::write(&f, "[room]\nwidth = 3\nheight = 2\n[start]\nx = 0.5\ny = 0.5\n[goal]\nx = 2.5\ny = 1.5\ntheta = 1\n").unwrap();
        let s = load(&f).unwrap();
        assert_eq!(s.name, "tiny");
        assert_eq!(s.goal, Pose::new(2.5, 1.5, 1.0));
        assert_eq!(s.planner.goal_tolerance, 0.1);
        assert!(s.world.obstacles().is_empty());
    }
}
