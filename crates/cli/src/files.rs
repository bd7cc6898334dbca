//! Reading path files with their scenario checks. (Outputs are written by the
//! `atomic-write` crate.)

use std::path::Path as FsPath;

use anyhow::Context as _;
use model::{Path, wrap_angle};

use crate::scenario::Scenario;

/// Largest mismatch between a path file's first row and the scenario's start.
const START_POSITION_TOLERANCE: f64 = 1e-3;
const START_HEADING_TOLERANCE: f64 = 1e-3;
/// A row whose (v, ω) does not carry it within this of the next row is not a unicycle
/// path (the conformance checker's bound).
const KINEMATIC_POSITION_TOLERANCE: f64 = 0.01;
const KINEMATIC_HEADING_TOLERANCE: f64 = 0.02;

/// Reads a path file and checks that it belongs to `scenario`: it starts at the start pose,
/// ends within the goal range, stays in the room and is consistent with the unicycle.
pub fn read_path(file: &FsPath, scenario: &Scenario) -> anyhow::Result<Path> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("{}: cannot read", file.display()))?;
    let path =
        Path::from_csv(&text).with_context(|| format!("{}: not a path file", file.display()))?;
    let name = file.display();
    let first = path.start();
    let (s, g) = (scenario.start, scenario.goal);
    if first.distance(&s) > START_POSITION_TOLERANCE
        || wrap_angle(first.theta - s.theta).abs() > START_HEADING_TOLERANCE
    {
        anyhow::bail!(
            "{name}: line 2: the path starts at ({}, {}, {}), but the scenario's start is ({}, {}, {})",
            first.x,
            first.y,
            first.theta,
            s.x,
            s.y,
            s.theta
        );
    }
    let tolerance = scenario.goal_tolerance;
    let end = path.end();
    if end.distance(&g) > tolerance + 1e-9 {
        anyhow::bail!(
            "{name}: line {}: the path ends at ({}, {}), {:.4} m from the scenario's goal ({}, {}); the goal range is {tolerance} m",
            path.samples().len() + 1,
            end.x,
            end.y,
            end.distance(&g),
            g.x,
            g.y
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
            p.pose.x,
            p.pose.y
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
