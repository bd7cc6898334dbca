//! The `[planner]` table. What the file sets is kept as settings over the chosen
//! planner's defaults ([`planning::Config::for_algorithm`]), so `--planner` can swap the
//! planner and keep the file's choices.

use planning::{Algorithm, ClearanceCost, Config, PlanError, Profile, Robot};

use super::ScenarioError;
use super::fields::Fields;

/// What the `[planner]` table sets; `None` leaves the planner's default.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlannerSettings {
    /// `algorithm`.
    pub algorithm: Option<Algorithm>,
    /// `seed`.
    pub seed: Option<u64>,
    max_iterations: Option<usize>,
    sample_spacing: Option<f64>,
    p_forward: Option<f64>,
    smooth: Option<bool>,
    rho: Option<f64>,
    goal_bias: Option<f64>,
    extend: Option<f64>,
    star_iterations: Option<usize>,
    profile: Option<Profile>,
    /// `time_limit` (s), or the `--time-limit` flag.
    pub time_limit: Option<f64>,
    /// `clearance_weight`, or the `--clearance-weight` flag.
    pub clearance_weight: Option<f64>,
    /// The clearance cost when the file sets no weight: the world's default
    /// ([`planning::default_clearance`]).
    pub default_clearance: ClearanceCost,
}

impl PlannerSettings {
    /// The configuration of `algorithm` for `robot` with these settings applied.
    pub fn config(&self, robot: &Robot, algorithm: Algorithm, goal_tolerance: f64) -> Config {
        let mut c = Config::for_algorithm(robot, algorithm);
        c.report.goal_tolerance = goal_tolerance;
        if let Some(n) = self.max_iterations {
            c.set_max_iterations(n);
        }
        if let Some(rho) = self.rho {
            c.set_rho(rho);
        }
        let set = |slot: &mut f64, value: Option<f64>| *slot = value.unwrap_or(*slot);
        set(&mut c.sample_spacing, self.sample_spacing);
        set(&mut c.report.p_forward, self.p_forward);
        set(&mut c.steered.goal_bias, self.goal_bias);
        set(&mut c.steered.extend, self.extend);
        c.steered.star_iterations = self.star_iterations.unwrap_or(c.steered.star_iterations);
        c.smooth = self.smooth.unwrap_or(c.smooth);
        c.profile = self.profile.or(c.profile);
        if let Some(seconds) = self.time_limit {
            c.set_time_limit(Some(std::time::Duration::from_secs_f64(seconds)));
        }
        c.set_clearance(self.clearance());
        c
    }

    /// What clearance is worth: the file's (or the flag's) weight, else the world's
    /// default.
    pub fn clearance(&self) -> ClearanceCost {
        let d = self.default_clearance;
        self.clearance_weight
            .map_or(d, |weight| ClearanceCost { weight, ..d })
    }
}

const FIELDS: [&str; 15] = [
    "time_limit",
    "clearance_weight",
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
];

/// Reads `[planner]` and checks the result by building a planner configuration from it:
/// values are validated once, by the planners' own rules.
pub(super) fn parse_planner(
    top: &Fields<'_>,
    robot: &Robot,
    goal_tolerance: f64,
    world: &planning::World,
) -> Result<PlannerSettings, ScenarioError> {
    let default_clearance = planning::default_clearance(world);
    let Some(p) = top.sub("planner")? else {
        return Ok(PlannerSettings {
            default_clearance,
            ..PlannerSettings::default()
        });
    };
    p.only(&FIELDS)?;
    let algorithm = match p.string("algorithm")? {
        None => None,
        Some(name) => Some(Algorithm::from_name(name).ok_or_else(|| {
            p.error(
                "algorithm",
                format!("unknown planner {name:?} (known: {})", Algorithm::names()),
            )
        })?),
    };
    let count = |key: &str| -> Result<Option<usize>, ScenarioError> {
        if !p.table.contains_key(key) {
            return Ok(None);
        }
        let n = p.integer(key, 0, 1)?;
        usize::try_from(n)
            .map(Some)
            .map_err(|_| p.error(key, "too large"))
    };
    let settings = PlannerSettings {
        algorithm,
        seed: p
            .table
            .contains_key("seed")
            .then(|| p.integer("seed", 0, 0))
            .transpose()?,
        max_iterations: count("max_iterations")?,
        sample_spacing: p.number("sample_spacing")?,
        p_forward: p.number("p_forward")?,
        smooth: p.boolean("smooth")?,
        rho: p.number("rho")?,
        goal_bias: p.number("goal_bias")?,
        extend: p.number("extend")?,
        star_iterations: count("star_iterations")?,
        profile: profile(&p)?,
        time_limit: p.number("time_limit")?,
        clearance_weight: p.number("clearance_weight")?,
        default_clearance,
    };
    // `Config::validate` checks every family whatever the algorithm, and the algorithms'
    // defaults differ only in smoothing and a default profile: one configuration with a
    // profile (the file's, else the default) covers them all.
    settings
        .config(robot, Algorithm::Rrt, goal_tolerance)
        .validate()
        .map_err(|e| config_error(&p, top, e))?;
    Ok(settings)
}

/// A velocity profile if the table sets any of its fields (the others default).
fn profile(p: &Fields<'_>) -> Result<Option<Profile>, ScenarioError> {
    let keys = ["speed_factor", "acceleration", "angular_acceleration"];
    if !keys.iter().any(|k| p.table.contains_key(*k)) {
        return Ok(None);
    }
    let d = Profile::DEFAULT;
    Ok(Some(Profile {
        speed_factor: p.number("speed_factor")?.unwrap_or(d.speed_factor),
        acceleration: p.number("acceleration")?.unwrap_or(d.acceleration),
        angular_acceleration: p
            .number("angular_acceleration")?
            .unwrap_or(d.angular_acceleration),
    }))
}

/// A planner's objection, located in the file.
fn config_error(p: &Fields<'_>, top: &Fields<'_>, e: PlanError) -> ScenarioError {
    match e {
        PlanError::BadConfig {
            field: "goal_tolerance",
            problem,
        } => top.error("goal.tolerance", problem),
        PlanError::BadConfig { field, problem } => p.error(field, problem),
        other => p.error("(planner)", other.to_string()),
    }
}
