//! The three commands. Each loads and checks its inputs completely before it writes
//! anything, so bad input never leaves a file behind.

use std::path::{Path as FsPath, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use atomic_write::write_atomic;
use planning::{Algorithm, Plan, PlanError};
use serde::Serialize;

use crate::files::read_path;
use crate::scenario::{self, Scenario};

const FAILED: u8 = 1;

/// Longest simulation accepted, in control steps (a few GB of log at most).
const MAX_ROWS: f64 = 2e7;

fn load(file: &FsPath) -> anyhow::Result<Scenario> {
    Ok(scenario::load(file)?)
}

fn load_with(file: &FsPath, backend: Option<sim::Backend>) -> anyhow::Result<Scenario> {
    Ok(scenario::load_with(file, backend)?)
}

/// Planning figures, as written next to the path (deterministic: no wall time).
#[derive(Debug, Serialize)]
struct PlanFigures<'a> {
    scenario: &'a str,
    planner: &'static str,
    smoothed: bool,
    seed: u64,
    iterations: usize,
    tree_nodes: usize,
    path_nodes: usize,
    path_length: f64,
    path_duration: f64,
    path_samples: usize,
    astar_expanded: usize,
    notes: Vec<String>,
}

fn figures<'a>(s: &'a Scenario, seed: u64, out: &Plan) -> PlanFigures<'a> {
    PlanFigures {
        scenario: &s.name,
        planner: s.algorithm.name(),
        smoothed: s.planner.smooth,
        seed,
        iterations: out.planned.iterations,
        tree_nodes: out.planned.tree.len(),
        path_nodes: out.planned.path_nodes.len(),
        path_length: out.path.length(),
        path_duration: out.path.duration(),
        path_samples: out.path.samples().len(),
        astar_expanded: out.planned.astar_expanded,
        notes: out.notes.iter().map(ToString::to_string).collect(),
    }
}

/// The plan.json file.
fn plan_json(figures: &PlanFigures<'_>) -> anyhow::Result<String> {
    let mut json = serde_json::to_string_pretty(figures)?;
    json.push('\n');
    Ok(json)
}

/// Plans; on success returns the output and the wall time in seconds.
fn plan_scenario(s: &Scenario, seed: u64) -> Result<(Plan, f64), PlanError> {
    let started = Instant::now();
    let out = planning::plan(&s.problem(), s.algorithm, &s.planner, seed)?;
    let elapsed = started.elapsed().as_secs_f64();
    for note in &out.notes {
        eprintln!("note: {note}");
    }
    Ok((out, elapsed))
}

fn no_path(s: &Scenario, e: &PlanError) -> ExitCode {
    eprintln!("diffbot: {}: {e}", s.name);
    ExitCode::from(FAILED)
}

/// `diffbot plan`.
pub fn plan(
    file: &FsPath,
    output: &FsPath,
    seed: Option<u64>,
    tree: Option<&FsPath>,
    summary: Option<&FsPath>,
    stats: bool,
    planner: Option<Algorithm>,
) -> anyhow::Result<ExitCode> {
    let mut s = load(file)?;
    if let Some(a) = planner {
        s = s.with_algorithm(a);
    }
    let seed = seed.unwrap_or(s.seed);
    let (out, elapsed) = match plan_scenario(&s, seed) {
        Ok(r) => r,
        Err(e @ PlanError::NoPath { .. }) => return Ok(no_path(&s, &e)),
        Err(e) => return Err(e).with_context(|| format!("{}", file.display())),
    };
    write_atomic(output, out.path.to_csv().as_bytes())?;
    if let Some(tree) = tree {
        write_atomic(tree, out.planned.tree_csv().as_bytes())?;
    }
    let fig = figures(&s, seed, &out);
    if let Some(summary) = summary {
        write_atomic(summary, plan_json(&fig)?.as_bytes())?;
    }
    if stats {
        let mut value = serde_json::to_value(&fig)?;
        value["planning_time_s"] = serde_json::json!(elapsed);
        println!("{value}");
    } else {
        println!(
            "{}: path of {:.2} m ({} samples, {:.1} s) from a tree of {} nodes in {} iterations, {:.1} ms -> {}",
            s.name,
            fig.path_length,
            fig.path_samples,
            fig.path_duration,
            fig.tree_nodes,
            fig.iterations,
            elapsed * 1e3,
            output.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, Serialize)]
struct TrackReport<'a> {
    scenario: &'a str,
    controller: &'static str,
    goal: [f64; 3],
    #[serde(flatten)]
    summary: &'a sim::Summary,
}

fn simulate_and_write(
    s: &Scenario,
    path: &model::Path,
    seed: u64,
    track: &FsPath,
    summary: &FsPath,
) -> anyhow::Result<ExitCode> {
    let run = sim::simulate(&s.world, &s.robot, path, s.goal, &s.tracker, &s.sim, seed);
    let report = TrackReport {
        scenario: &s.name,
        controller: s.tracker.name(),
        goal: [s.goal.x, s.goal.y, s.goal.theta],
        summary: &run.summary,
    };
    let mut json = serde_json::to_string_pretty(&report)?;
    json.push('\n');
    write_atomic(track, run.to_csv().as_bytes())?;
    write_atomic(summary, json.as_bytes())?;
    let r = &run.summary;
    println!(
        "{}: {} in {:.1} s; position error peak {:.3} m, mean {:.3} m, final {:.4} m; final heading error {:.3} rad; min clearance {:.3} m{}",
        s.name,
        if r.reached {
            "reached the goal"
        } else {
            "did NOT reach the goal"
        },
        r.duration,
        r.peak_position_error,
        r.mean_position_error,
        r.final_position_error,
        r.final_heading_error,
        r.min_clearance,
        if r.collided { "; COLLIDED" } else { "" }
    );
    Ok(if r.reached && !r.collided {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(FAILED)
    })
}

/// `diffbot track`.
pub fn track(
    file: &FsPath,
    path_file: &FsPath,
    output: &FsPath,
    summary: &FsPath,
    seed: Option<u64>,
    backend: Option<sim::Backend>,
) -> anyhow::Result<ExitCode> {
    let s = load_with(file, backend)?;
    let path = read_path(path_file, &s)?;
    let rows = (path.duration() + s.sim.posture_timeout) * s.sim.rate_hz;
    if rows > MAX_ROWS {
        anyhow::bail!(
            "{}: the path lasts {:.0} s; at {} Hz that is {rows:.0} control steps, more than the {MAX_ROWS:.0} diffbot simulates",
            path_file.display(),
            path.duration(),
            s.sim.rate_hz
        );
    }
    // A path that enters the inflated obstacles is the planner's fault, not the
    // tracker's: say so, then simulate anyway.
    let robot = &s.robot;
    if let Some(line) = path.samples().windows(2).position(|w| {
        s.world
            .first_contact(w[0].pose, w[0].command, w[1].t - w[0].t, robot.inflation)
            .is_some()
    }) {
        eprintln!(
            "warning: {}: line {}: the path comes closer than the inflation radius ({} m) to an obstacle or wall",
            path_file.display(),
            line + 2,
            robot.inflation
        );
    }
    let seed = seed.unwrap_or(s.seed);
    simulate_and_write(&s, &path, seed, output, summary)
}

/// A file name made from a scenario name: letters, digits, `.`, `-` and `_` kept.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `diffbot run`.
pub fn run(
    file: &FsPath,
    out: &FsPath,
    seed: Option<u64>,
    backend: Option<sim::Backend>,
    planner: Option<Algorithm>,
) -> anyhow::Result<ExitCode> {
    let mut s = load_with(file, backend)?;
    if let Some(a) = planner {
        s = s.with_algorithm(a);
    }
    let seed = seed.unwrap_or(s.seed);
    let (planned, elapsed) = match plan_scenario(&s, seed) {
        Ok(r) => r,
        Err(e @ PlanError::NoPath { .. }) => return Ok(no_path(&s, &e)),
        Err(e) => return Err(e).with_context(|| format!("{}", file.display())),
    };
    std::fs::create_dir_all(out)
        .with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let stem = file_stem(&s.name);
    let at = |ext: &str| -> PathBuf { out.join(format!("{stem}.{ext}")) };
    write_atomic(&at("path.csv"), planned.path.to_csv().as_bytes())?;
    write_atomic(&at("tree.csv"), planned.planned.tree_csv().as_bytes())?;
    let fig = plan_json(&figures(&s, seed, &planned))?;
    write_atomic(&at("plan.json"), fig.as_bytes())?;
    println!(
        "{}: planned {:.2} m through {} tree nodes ({} iterations) in {:.1} ms",
        s.name,
        planned.path.length(),
        planned.planned.tree.len(),
        planned.planned.iterations,
        elapsed * 1e3
    );
    let code = simulate_and_write(
        &s,
        &planned.path,
        seed,
        &at("track.csv"),
        &at("summary.json"),
    )?;
    let written = draw(&s, out, &stem)?;
    println!("{}: {} figures in {}", s.name, written.len(), out.display());
    Ok(code)
}

/// Draws every figure whose data is in `dir` (`STEM.path.csv`, `STEM.tree.csv`,
/// `STEM.track.csv`), into `dir`.
fn draw(s: &Scenario, dir: &FsPath, stem: &str) -> anyhow::Result<Vec<PathBuf>> {
    let at = |ext: &str| dir.join(format!("{stem}.{ext}"));
    let read = |p: PathBuf| -> anyhow::Result<Option<String>> {
        match std::fs::read_to_string(&p) {
            Ok(t) => Ok(Some(t)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e).with_context(|| format!("{}: cannot read", p.display())),
        }
    };
    let path = if at("path.csv").exists() {
        Some(read_path(&at("path.csv"), s)?)
    } else {
        None
    };
    let tree = read(at("tree.csv"))?
        .map(|t| plot::Tree::from_csv(&t))
        .transpose()
        .with_context(|| format!("{}: not a tree file", at("tree.csv").display()))?;
    let track = read(at("track.csv"))?
        .map(|t| plot::Track::from_csv(&t))
        .transpose()
        .with_context(|| format!("{}: not a track log", at("track.csv").display()))?;
    let figures = plot::Figures {
        scene: scene(s),
        limits: limits(s),
        tree: tree.as_ref(),
        path: path.as_ref(),
        track: track.as_ref(),
        comparison: &[],
        controllers: &[],
    };
    Ok(figures.write(dir, stem)?)
}

/// What every map figure of `s` shows.
pub fn scene(s: &Scenario) -> plot::Scene<'_> {
    plot::Scene {
        name: &s.name,
        world: &s.world,
        inflation: s.robot.inflation,
        footprint: s.robot.footprint_radius,
        start: s.start,
        goal: s.goal,
        goal_tolerance: s.goal_tolerance,
    }
}

/// The velocity limits drawn on the figures of `s`.
pub fn limits(s: &Scenario) -> plot::Limits {
    plot::Limits {
        v_max: s.robot.v_max,
        omega_max: s.robot.omega_max,
    }
}

/// `diffbot compare`.
pub fn compare(file: &FsPath, tracks: &[String], out: &FsPath) -> anyhow::Result<ExitCode> {
    let s = load(file)?;
    let mut logs = Vec::with_capacity(tracks.len());
    for spec in tracks {
        let (label, path) = spec
            .split_once('=')
            .with_context(|| format!("{spec}: expected LABEL=TRACK.csv"))?;
        let text = std::fs::read_to_string(path).with_context(|| format!("{path}: cannot read"))?;
        let track =
            plot::Track::from_csv(&text).with_context(|| format!("{path}: not a track log"))?;
        logs.push((label.to_string(), track));
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let figures = plot::Figures {
        scene: scene(&s),
        limits: limits(&s),
        tree: None,
        path: None,
        track: None,
        comparison: &[],
        controllers: &logs,
    };
    for f in figures.write_only(out, &file_stem(&s.name), &[plot::Kind::Controllers])? {
        println!("{}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `diffbot plot`.
pub fn plot(file: &FsPath, dir: &FsPath) -> anyhow::Result<ExitCode> {
    let s = load(file)?;
    if !dir.is_dir() {
        anyhow::bail!("{}: not a folder", dir.display());
    }
    let written = draw(&s, dir, &file_stem(&s.name))?;
    for w in &written {
        println!("{}", w.display());
    }
    Ok(ExitCode::SUCCESS)
}
