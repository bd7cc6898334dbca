//! The `[navigation]` table: its presence turns navigation on (a lidar, the local layer,
//! replanning, recovery), with every setting defaulting to [`NavConfig::default`].

use navigation::NavConfig;
use planning::Algorithm;

use super::ScenarioError;
use super::fields::Fields;

/// `[navigation]`, if the file has one.
pub(super) fn parse_navigation(top: &Fields<'_>) -> Result<Option<NavConfig>, ScenarioError> {
    let Some(n) = top.sub("navigation")? else {
        return Ok(None);
    };
    n.only(&[
        "planner",
        "fallback",
        "max_iterations",
        "window",
        "resolution",
        "plan_margin",
        "lead",
        "recovery_after",
        "backup_distance",
        "backup_speed",
        "max_recoveries",
        "timeout_factor",
    ])?;
    let mut c = NavConfig::default();
    let planner = |key: &str| -> Result<Option<Algorithm>, ScenarioError> {
        n.string(key)?
            .map(|name| {
                Algorithm::from_name(name).ok_or_else(|| {
                    n.error(
                        key,
                        format!("unknown planner {name:?} (known: {})", Algorithm::names()),
                    )
                })
            })
            .transpose()
    };
    if let Some(a) = planner("planner")? {
        c.planner = a;
    }
    match n.string("fallback")? {
        Some("none") => c.fallback = None,
        Some(_) => c.fallback = planner("fallback")?,
        None => {}
    }
    c.max_iterations = usize::try_from(n.integer("max_iterations", c.max_iterations as u64, 1)?)
        .map_err(|_| n.error("max_iterations", "too large"))?;
    c.layer.size = n.positive("window", Some(c.layer.size))?;
    c.layer.resolution = n.positive("resolution", Some(c.layer.resolution))?;
    if c.layer.size / c.layer.resolution > 2000.0 {
        return Err(n.error(
            "resolution",
            format!(
                "a {} m window at {} m is more than 2000 cells a side",
                c.layer.size, c.layer.resolution
            ),
        ));
    }
    c.plan_margin = n.number("plan_margin")?.unwrap_or(c.plan_margin);
    c.lead = n.positive("lead", Some(c.lead))?;
    c.recovery_after = n.positive("recovery_after", Some(c.recovery_after))?;
    c.backup_distance = n.number("backup_distance")?.unwrap_or(c.backup_distance);
    c.backup_speed = n.positive("backup_speed", Some(c.backup_speed))?;
    c.max_recoveries = n.integer("max_recoveries", c.max_recoveries as u64, 0)? as usize;
    c.timeout_factor = n.positive("timeout_factor", Some(c.timeout_factor))?;
    Ok(Some(c))
}
