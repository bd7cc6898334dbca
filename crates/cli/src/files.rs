//! Reading inputs: every file is read up to a size cap (with the scenario reader's
//! [`scenario::read_capped`], so `/dev/zero` or a runaway file is refused, not read until
//! memory runs out), and path files and track logs are checked against their scenario.
//! (Outputs are written by the `atomic-write` crate.)

use std::path::Path as FsPath;

use anyhow::Context as _;
use model::{Path, readable, wrap_angle};
use scenario::{Scenario, read_capped};

/// Largest input file read (bytes): above a 24-hour track log at 20 Hz (about 710 MB) and
/// any path file (at most 10⁶ rows, about 82 MB), far below this machine's memory. A run
/// whose track log would be larger is refused before it is written (`simulate_into`).
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// The text of `file`, at most [`MAX_INPUT_BYTES`] long, valid UTF-8.
///
/// # Errors
/// The file cannot be read, is larger than the cap, or is not text.
pub fn read_text(file: &FsPath) -> anyhow::Result<String> {
    read_capped(file, MAX_INPUT_BYTES)
        .map_err(|problem| anyhow::anyhow!("{}: {problem}", file.display()))
}

/// How far above the wheel limit a row may ask, relative: rounding in the file, no more.
const WHEEL_SLACK: f64 = 1e-9;

/// Largest mismatch between a path file's first row and the scenario's start.
const START_POSITION_TOLERANCE: f64 = 1e-3;
const START_HEADING_TOLERANCE: f64 = 1e-3;
/// A row whose (v, ω) does not carry it within this of the next row is not a unicycle
/// path (the conformance checker's bound).
const KINEMATIC_POSITION_TOLERANCE: f64 = 0.01;
const KINEMATIC_HEADING_TOLERANCE: f64 = 0.02;

/// Checks that a file's first row (line 2), a `what`, is at the scenario's start pose.
fn starts_at_start(
    file: &FsPath,
    what: &str,
    first: model::Pose,
    scenario: &Scenario,
) -> anyhow::Result<()> {
    let s = scenario.start;
    if first.distance(&s) > START_POSITION_TOLERANCE
        || wrap_angle(first.theta - s.theta).abs() > START_HEADING_TOLERANCE
    {
        anyhow::bail!(
            "{}: line 2: the {what} starts at ({}, {}, {}), but the scenario's start is ({}, {}, {}): a {what} of another scenario",
            file.display(),
            readable(first.x),
            readable(first.y),
            readable(first.theta),
            readable(s.x),
            readable(s.y),
            readable(s.theta)
        );
    }
    Ok(())
}

/// Reads a path file and checks that it belongs to `scenario`: it starts at the start pose,
/// ends within the goal range, stays in the room and is consistent with the unicycle.
pub fn read_path(file: &FsPath, scenario: &Scenario) -> anyhow::Result<Path> {
    let text = read_text(file)?;
    let path =
        Path::from_csv(&text).with_context(|| format!("{}: not a path file", file.display()))?;
    let name = file.display();
    starts_at_start(file, "path", path.start(), scenario)?;
    let g = scenario.goal;
    let tolerance = scenario.goal_tolerance;
    let end = path.end();
    if end.distance(&g) > tolerance + 1e-9 {
        anyhow::bail!(
            "{name}: line {}: the path ends at ({}, {}), {:.4} m from the scenario's goal ({}, {}); the goal range is {tolerance} m",
            path.samples().len() + 1,
            readable(end.x),
            readable(end.y),
            end.distance(&g),
            readable(g.x),
            readable(g.y)
        );
    }
    if let Some((i, p)) = path
        .samples()
        .iter()
        .enumerate()
        .find(|(_, p)| !scenario.world.contains(p.pose.x, p.pose.y))
    {
        anyhow::bail!(
            "{name}: line {}: ({}, {}) is outside the scenario's room",
            i + 2,
            readable(p.pose.x),
            readable(p.pose.y)
        );
    }
    let robot = &scenario.robot;
    if let Some((i, row)) = path
        .samples()
        .iter()
        .enumerate()
        .find(|(_, row)| !robot.is_drivable(row.command, WHEEL_SLACK))
    {
        anyhow::bail!(
            "{name}: line {}: (v, omega) = ({}, {}) asks a wheel for {:.4} m/s, above v_max = {} m/s (contract §2, the wheel limit)",
            i + 2,
            readable(row.command.v),
            readable(row.command.omega),
            robot.rim_speed(row.command),
            robot.v_max
        );
    }
    if let Some((dp, dh, line)) = path
        .kinematic_gaps()
        .find(|&(dp, dh, _)| dp > KINEMATIC_POSITION_TOLERANCE || dh > KINEMATIC_HEADING_TOLERANCE)
    {
        anyhow::bail!(
            "{name}: line {line}: its (v, omega) does not carry it to the next row ({dp:.4} m, {dh:.4} rad off); not a unicycle path"
        );
    }
    Ok(path)
}

/// Largest coordinate (m) a track log may hold: a map's origin may lie 1e6 m out, and the
/// map reach 1000 m beyond it.
const MAX_COORDINATE: f64 = 1e6 + ros_map::MAX_EXTENT;

/// Reads a track log with the one reader of the format ([`sim::rows_from_csv`]) and checks
/// it belongs to `scenario`: its first row is at the start, and no pose lies beyond the
/// coordinates a scenario may hold. Every command that reads a track log reads it here.
pub fn read_track(file: &FsPath, scenario: &Scenario) -> anyhow::Result<Vec<sim::Row>> {
    let name = file.display();
    let text = read_text(file)?;
    let rows = sim::rows_from_csv(&text).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    starts_at_start(file, "log", rows[0].pose, scenario)?;
    let far = |p: model::Pose| p.x.abs().max(p.y.abs()) > MAX_COORDINATE;
    if let Some((i, _)) = rows
        .iter()
        .enumerate()
        .find(|(_, r)| far(r.pose) || far(r.reference) || far(r.odometry))
    {
        anyhow::bail!(
            "{name}: line {}: a pose beyond ±{} m, outside any scenario",
            i + 2,
            readable(MAX_COORDINATE)
        );
    }
    Ok(rows)
}

/// Reads and checks a scenario file.
pub(crate) fn load(file: &FsPath) -> anyhow::Result<Scenario> {
    Ok(Scenario::load(file)?)
}

/// An output folder made for this command: removed again (if still empty) unless the
/// command's files were committed into it.
pub struct OutputFolder<'a> {
    path: &'a FsPath,
    created: bool,
}

impl<'a> OutputFolder<'a> {
    /// Creates `path` (and its parents) if missing.
    pub fn create(path: &'a FsPath) -> anyhow::Result<Self> {
        let created = !path.exists();
        std::fs::create_dir_all(path)
            .with_context(|| format!("{}: cannot create the output folder", path.display()))?;
        Ok(Self { path, created })
    }

    /// The command's files are in it: keep it.
    pub fn keep(mut self) {
        self.created = false;
    }
}

impl Drop for OutputFolder<'_> {
    fn drop(&mut self) {
        if self.created {
            // Only an empty folder goes; anything else in it is not ours to remove.
            let _ = std::fs::remove_dir(self.path);
        }
    }
}
