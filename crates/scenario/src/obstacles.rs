//! The `[[obstacles]]` array and the `[robot]` table.

use geometry::{GeometryError, Obstacle, Walker};
use model::Robot;
use toml::Value;

use super::ScenarioError;
use super::fields::Fields;

pub(super) fn parse_robot(top: &Fields<'_>) -> Result<Robot, ScenarioError> {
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
    robot.validate().map(|()| robot).map_err(|e| match e {
        model::RobotError::InflationBelowFootprint { .. } => r.error("inflation", e.to_string()),
        model::RobotError::NotPositive { field, .. } => r.error(field, e.to_string()),
        _ => r.error("(robot)", e.to_string()),
    })
}

/// The `[[obstacles]]`, each with whether the planner knows of it (`known`, default true).
pub(super) fn parse_obstacles(top: &Fields<'_>) -> Result<Vec<(Obstacle, bool)>, ScenarioError> {
    top.tables("obstacles", super::ranges::MAX_OBSTACLES)?
        .iter()
        .map(|o| {
            let known = o.boolean("known")?.unwrap_or(true);
            Ok((parse_obstacle(o)?, known))
        })
        .collect()
}

/// One `[[obstacles]]` entry.
fn parse_obstacle(o: &Fields<'_>) -> Result<Obstacle, ScenarioError> {
    let kind = o
        .string("kind")?
        .ok_or_else(|| o.error("kind", "missing (cylinder, box or polygon)"))?;
    if o.table.contains_key("height") {
        o.positive("height", None)?;
    }
    let geometry_error = |e: GeometryError| match &e {
        GeometryError::NotPositive { what, .. } | GeometryError::NotFinite { what, .. } => {
            o.error(what, e.to_string())
        }
        GeometryError::BadPolygon(p) => o.error("vertices", p.clone()),
        _ => o.error("kind", e.to_string()),
    };
    match kind {
        "cylinder" => {
            o.only(&["kind", "center", "radius", "height", "known"])?;
            Obstacle::cylinder(o.required_point("center")?, o.positive("radius", None)?)
                .map_err(geometry_error)
        }
        "box" => {
            o.only(&["kind", "center", "size", "yaw", "height", "known"])?;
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
            let yaw = model::wrap_angle(o.number("yaw")?.unwrap_or(0.0));
            Obstacle::rectangle(o.required_point("center")?, size, yaw).map_err(geometry_error)
        }
        "polygon" => {
            o.only(&["kind", "vertices", "height", "known"])?;
            Obstacle::polygon(&vertices(o)?).map_err(geometry_error)
        }
        other => Err(o.error(
            "kind",
            format!("unknown obstacle kind {other:?} (cylinder, box or polygon)"),
        )),
    }
}

/// `[[walkers]]`: people walking by, `radius`, `speed` and a route of `waypoints`.
pub(super) fn parse_walkers(top: &Fields<'_>) -> Result<Vec<Walker>, ScenarioError> {
    top.tables("walkers", super::ranges::MAX_WALKERS)?
        .iter()
        .map(|w| {
            w.only(&["radius", "speed", "waypoints"])?;
            let route = points(w, "waypoints")?;
            if route.is_empty() {
                return Err(w.error("waypoints", "needs one waypoint at least"));
            }
            Walker::new(
                w.positive("radius", None)?,
                w.number("speed")?.unwrap_or(0.0),
                route,
            )
            .map_err(|e| w.error("waypoints", e.to_string()))
        })
        .collect()
}

/// A polygon's `vertices`, each `[x, y]`.
fn vertices(o: &Fields<'_>) -> Result<Vec<[f64; 2]>, ScenarioError> {
    points(o, "vertices")
}

/// A list of `[x, y]` under `key` (polygon vertices, a walker's waypoints).
fn points(o: &Fields<'_>, key: &str) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let vs = match o.table.get(key) {
        Some(Value::Array(a)) => a,
        Some(v) => {
            return Err(o.error(
                key,
                format!("expected an array of [x, y], got {}", v.type_str()),
            ));
        }
        None => {
            return Err(o.error(key, "missing (expected an array of [x, y])"));
        }
    };
    if vs.len() > super::ranges::MAX_VERTICES {
        return Err(o.error(
            key,
            format!(
                "{} points, more than the {} a list may have",
                vs.len(),
                super::ranges::MAX_VERTICES
            ),
        ));
    }
    vs.iter()
        .enumerate()
        .map(|(j, v)| o.point(&format!("{key}[{j}]"), v))
        .collect()
}
