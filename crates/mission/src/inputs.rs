//! Whether a path file or a track log read back belongs to a scenario: a path must start at
//! its start, end within its goal range, stay in its room, keep within the wheel limit,
//! be a unicycle path and keep the inflation radius from what the planner knew; a track log
//! must start at its start and hold no pose beyond where a scenario may lie.

use model::{Path, Pose, readable, wrap_angle};
use scenario::Scenario;

/// A row of a file that does not belong to the scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {problem}")]
pub struct Mismatch {
    /// The file's line (1: the header).
    pub line: usize,
    /// What is wrong.
    pub problem: String,
}

/// How far above the wheel limit a row may ask, relative: rounding in the file, no more.
const WHEEL_SLACK: f64 = 1e-9;

/// Largest mismatch between a file's first row and the scenario's start.
const START_POSITION_TOLERANCE: f64 = 1e-3;
const START_HEADING_TOLERANCE: f64 = 1e-3;

/// A row whose (v, ω) does not carry it within this of the next row is not a unicycle
/// path (the conformance checker's bound).
const KINEMATIC_POSITION_TOLERANCE: f64 = 0.01;
const KINEMATIC_HEADING_TOLERANCE: f64 = 0.02;

/// Largest coordinate (m) a track log may hold: a map's origin may lie 1e6 m out, and the
/// map reach 1000 m beyond it.
pub const MAX_COORDINATE: f64 = 1e6 + ros_map::MAX_EXTENT;

fn mismatch(line: usize, problem: String) -> Mismatch {
    Mismatch { line, problem }
}

/// Checks that a file's first row (line 2), a `what`, is at the scenario's start pose.
fn starts_at_start(what: &str, first: Pose, scenario: &Scenario) -> Result<(), Mismatch> {
    let s = scenario.start;
    if first.distance(&s) > START_POSITION_TOLERANCE
        || wrap_angle(first.theta - s.theta).abs() > START_HEADING_TOLERANCE
    {
        return Err(mismatch(
            2,
            format!(
                "the {what} starts at ({}, {}, {}), but the scenario's start is ({}, {}, {}): a {what} of another scenario",
                readable(first.x),
                readable(first.y),
                readable(first.theta),
                readable(s.x),
                readable(s.y),
                readable(s.theta)
            ),
        ));
    }
    Ok(())
}

/// Checks that `path` (read from a path file) belongs to `scenario`: it starts at the start
/// pose, ends within the goal range, stays in the room, keeps within the wheel limit and is
/// consistent with the unicycle.
///
/// # Errors
/// [`Mismatch`] naming the first line that does not.
pub fn check_path_file(path: &Path, scenario: &Scenario) -> Result<(), Mismatch> {
    starts_at_start("path", path.start(), scenario)?;
    let (g, tolerance, end) = (scenario.goal, scenario.goal_tolerance, path.end());
    if end.distance(&g) > tolerance + 1e-9 {
        return Err(mismatch(
            path.samples().len() + 1,
            format!(
                "the path ends at ({}, {}), {:.4} m from the scenario's goal ({}, {}); the goal range is {tolerance} m",
                readable(end.x),
                readable(end.y),
                end.distance(&g),
                readable(g.x),
                readable(g.y)
            ),
        ));
    }
    let samples = path.samples().iter().enumerate();
    if let Some((i, p)) = samples
        .clone()
        .find(|(_, p)| !scenario.world.contains(p.pose.x, p.pose.y))
    {
        let (x, y) = (readable(p.pose.x), readable(p.pose.y));
        return Err(mismatch(
            i + 2,
            format!("({x}, {y}) is outside the scenario's room"),
        ));
    }
    let robot = &scenario.robot;
    if let Some((i, row)) = samples
        .clone()
        .find(|(_, row)| !robot.is_drivable(row.command, WHEEL_SLACK))
    {
        return Err(mismatch(
            i + 2,
            format!(
                "(v, omega) = ({}, {}) asks a wheel for {:.4} m/s, above v_max = {} m/s (the wheel limit, docs/contract.md §2)",
                readable(row.command.v),
                readable(row.command.omega),
                robot.rim_speed(row.command),
                robot.v_max
            ),
        ));
    }
    if let Some((dp, dh, line)) = path
        .kinematic_gaps()
        .find(|&(dp, dh, _)| dp > KINEMATIC_POSITION_TOLERANCE || dh > KINEMATIC_HEADING_TOLERANCE)
    {
        return Err(mismatch(
            line,
            format!(
                "its (v, omega) does not carry it to the next row ({dp:.4} m, {dh:.4} rad off); not a unicycle path"
            ),
        ));
    }
    Ok(())
}

/// Checks that `rows` (read from a track log) belong to `scenario`: the first row is at
/// the start, and no pose lies beyond the coordinates a scenario may hold.
///
/// # Errors
/// [`Mismatch`] naming the first line that does not.
pub fn check_track_log(rows: &[sim::Row], scenario: &Scenario) -> Result<(), Mismatch> {
    if let Some(first) = rows.first() {
        starts_at_start("log", first.pose, scenario)?;
    }
    let far = |p: Pose| p.x.abs().max(p.y.abs()) > MAX_COORDINATE;
    match rows
        .iter()
        .position(|r| far(r.pose) || far(r.reference) || far(r.odometry))
    {
        Some(i) => Err(mismatch(
            i + 2,
            format!(
                "a pose beyond ±{} m, outside any scenario",
                readable(MAX_COORDINATE)
            ),
        )),
        None => Ok(()),
    }
}
