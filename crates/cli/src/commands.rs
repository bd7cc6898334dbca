//! The commands. Each loads and checks its inputs and declares its outputs (none may be
//! an input or another output, each folder must take files) before any work; the outputs
//! are staged and committed together at the end, so bad input or an interruption never
//! leaves a file behind, and a run's files appear together or not at all.

use std::path::{Path as FsPath, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use atomic_write::Outputs;
use planning::Plan;

use crate::figures::{RunData, draw_into};
use crate::files::{OutputFolder, load, read_path};
use crate::flags::{PlanArgs, RunArgs, TrackArgs};
use crate::print::{note, say};
use mission::figures::navigation_figure;
use scenario::{Scenario, file_stem};

const FAILED: u8 = 1;

fn load_with(file: &FsPath, backend: Option<sim::Backend>) -> anyhow::Result<Scenario> {
    Ok(Scenario::load_with(file, backend)?)
}

/// Plans `s` (from `file`) with `seed`, with the wall time it took; when no path came of
/// it, says why and gives the exit code instead. Other planner errors are bad input.
fn plan_scenario(
    file: &FsPath,
    s: &Scenario,
    seed: u64,
) -> anyhow::Result<Result<(Plan, f64), ExitCode>> {
    let started = Instant::now();
    let out = match mission::plan(s, seed) {
        Ok(out) => out,
        Err(e) if e.is_no_path() => {
            note!("diffbot: {}: {e}", crate::shown(&s.name));
            return Ok(Err(ExitCode::from(FAILED)));
        }
        Err(e) => return Err(e).with_context(|| format!("{}", file.display())),
    };
    let elapsed = started.elapsed().as_secs_f64();
    for note in &out.notes {
        note!("note: {note}");
    }
    Ok(Ok((out, elapsed)))
}

/// The scans of a run that has a lidar (a monitor, or navigation), else the error that
/// `--scans` asks for what is not there.
fn check_scans_wanted(s: &Scenario) -> anyhow::Result<()> {
    if s.monitor().is_none() {
        anyhow::bail!(
            "--scans: {} has no lidar to record; set [sim] monitor = true or pass --navigate",
            crate::shown(&s.name)
        );
    }
    Ok(())
}

/// `diffbot plan`.
pub fn plan(args: &PlanArgs) -> anyhow::Result<ExitCode> {
    let file = args.scenario.as_path();
    let (path_file, tree_file, report_file) = (
        args.output.as_path(),
        args.tree.as_deref(),
        args.report.as_deref(),
    );
    let s = args.planner.apply(load(file)?);
    let mut outputs = Outputs::new();
    outputs.inputs(&s.inputs())?;
    let to_stdout = [Some(path_file), tree_file, report_file]
        .iter()
        .flatten()
        .any(|p| p.as_os_str() == "-");
    if args.stats && to_stdout {
        anyhow::bail!("--stats prints to standard output, which an output of - already uses");
    }
    for dest in [Some(path_file), tree_file, report_file]
        .into_iter()
        .flatten()
    {
        outputs.declare(dest)?;
    }
    let seed = args.seed.unwrap_or(s.seed);
    let (out, elapsed) = match plan_scenario(file, &s, seed)? {
        Ok(r) => r,
        Err(code) => return Ok(code),
    };
    outputs.put(path_file, out.path.to_csv().as_bytes())?;
    if let Some(tree) = tree_file {
        outputs.put(tree, out.planned.tree_csv().as_bytes())?;
    }
    let fig = mission::PlanReport::new(&s, seed, &out);
    if let Some(report) = report_file {
        outputs.put(report, fig.to_json().as_bytes())?;
    }
    if args.stats {
        let mut value = serde_json::to_value(&fig)?;
        value["planning_time_s"] = serde_json::json!(elapsed);
        say!("{value}");
    } else {
        let line = format!(
            "{}: path of {:.2} m ({} samples, {:.1} s) from a tree of {} nodes in {} iterations, {:.1} ms -> {}",
            crate::shown(&s.name),
            fig.path_length,
            fig.path_samples,
            fig.path_duration,
            fig.tree_nodes,
            fig.iterations,
            elapsed * 1e3,
            crate::shown(&path_file.display().to_string())
        );
        // Standard output may be the path file itself.
        if to_stdout {
            note!("{line}");
        } else {
            say!("{line}");
        }
    }
    outputs.commit()?;
    Ok(ExitCode::SUCCESS)
}

/// Why a run ended as it did, on stderr: the watchdog's fault, the pilot giving up, an
/// estimate that put the goal where it was not, or where the collision monitor found the
/// way blocked.
fn explain(s: &Scenario, r: &sim::Summary) {
    if let Some(fault) = &r.fault {
        note!(
            "diffbot: {}: stopped at t = {:.2} s: {fault}",
            crate::shown(&s.name),
            r.fault_time.unwrap_or(f64::NAN)
        );
    }
    if let Some(why) = &r.gave_up {
        note!(
            "diffbot: {}: gave up at t = {:.2} s: {why}",
            crate::shown(&s.name),
            r.gave_up_time.unwrap_or(f64::NAN)
        );
    } else if let Some(l) = r.localization.as_ref().filter(|l| {
        // Where the estimate's own error is most of the miss, the robot stopped where it
        // believed the goal was: that, not an old stop of the monitor, is why.
        !r.reached && r.fault.is_none() && l.error_final >= 0.5 * r.final_position_error
    }) {
        note!(
            "diffbot: {}: stopped {:.3} m from the goal, where the estimate ({:.3} m off) put it",
            crate::shown(&s.name),
            r.final_position_error,
            l.error_final
        );
    } else if !r.reached
        && let Some(near) = r.monitor.and_then(|m| m.last_stop_near)
    {
        note!(
            "diffbot: {}: goal blocked by an obstacle the collision monitor saw near ({:.2}, {:.2})",
            crate::shown(&s.name),
            near[0],
            near[1]
        );
    }
}

/// Simulates, stages the track log and summary, prints the outcome; the exit code
/// follows the outcome.
fn simulate_into(
    s: &Scenario,
    path: &model::Path,
    seed: u64,
    outputs: &mut Outputs,
    files: DriveFiles<'_>,
) -> anyhow::Result<(ExitCode, mission::Driven)> {
    let DriveFiles {
        track,
        summary,
        scans,
    } = files;
    let driven = mission::drive(s, path, seed)?;
    let run = &driven.run;
    let json = driven.report(s).to_json();
    let csv = run.to_csv();
    // Never write a log diffbot would refuse to read back (plot, export, compare).
    if csv.len() as u64 > crate::files::MAX_INPUT_BYTES {
        anyhow::bail!(
            "the track log would be {} MiB, more than the {} MiB diffbot reads back; lower [sim] rate_hz or shorten the run",
            csv.len() >> 20,
            crate::files::MAX_INPUT_BYTES >> 20
        );
    }
    outputs.put(track, csv.as_bytes())?;
    outputs.put(summary, json.as_bytes())?;
    if let Some(file) = scans {
        outputs.put(file, run.scans_csv().as_bytes())?;
    }
    let r = &run.summary;
    // Standard output may be one of the files.
    let to_stdout = [Some(track), Some(summary), scans]
        .iter()
        .flatten()
        .any(|p| p.as_os_str() == "-");
    let say = |line: String| -> Result<(), crate::print::StdoutError> {
        if to_stdout {
            note!("{line}");
            Ok(())
        } else {
            crate::print::out(&format!("{line}\n"))
        }
    };
    explain(s, r);
    if let Some(n) = &driven.navigation {
        say(navigation_line(s, n))?;
    }
    say(outcome_line(s, r))?;
    let code = if driven.succeeded() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(FAILED)
    };
    Ok((code, driven))
}

/// How a run ended, in a line: reached or not, the errors, the clearance.
fn outcome_line(s: &Scenario, r: &sim::Summary) -> String {
    format!(
        "{}: {} in {:.1} s; position error peak {:.3} m, mean {:.3} m, final {:.4} m; final heading error {:.3} rad; min clearance {:.3} m{}",
        crate::shown(&s.name),
        if r.fault.is_some() {
            "STOPPED BY THE WATCHDOG"
        } else if r.reached {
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
    )
}

/// What the navigator did, in a line: replans with their planning times, recoveries.
fn navigation_line(s: &Scenario, n: &navigation::NavReport) -> String {
    let mut ms: Vec<f64> = n.replans.iter().map(|r| r.planning_ms).collect();
    ms.sort_by(f64::total_cmp);
    let timing = match (ms.get(ms.len() / 2), ms.last()) {
        (Some(median), Some(max)) => format!(" (planning median {median:.1} ms, max {max:.1} ms)"),
        _ => String::new(),
    };
    format!(
        "{}: navigated with {} replans{timing}, {} that found nothing, {} recoveries, {} cells the map lacks marked in the local layer at the end",
        crate::shown(&s.name),
        n.replans.len(),
        n.failed_replans,
        n.recoveries,
        n.marked_cells
    )
}

/// `diffbot track`.
pub fn track(args: &TrackArgs) -> anyhow::Result<ExitCode> {
    let (path_file, output, summary) = (
        args.path.as_path(),
        args.output.as_path(),
        args.summary.as_path(),
    );
    let scans = args.scans.as_deref();
    let s = args
        .drive
        .apply(load_with(&args.scenario, args.sim.map(Into::into))?);
    if scans.is_some() {
        check_scans_wanted(&s)?;
    }
    let mut outputs = Outputs::new();
    outputs.inputs(&s.inputs())?;
    outputs.inputs(&[path_file])?;
    outputs.declare(output)?;
    outputs.declare(summary)?;
    if let Some(f) = scans {
        outputs.declare(f)?;
    }
    let path = read_path(path_file, &s)?;
    if let Err(e) = mission::check_path(&s, &path) {
        let mission::MissionError::TooClose { segment, .. } = e else {
            return Err(e.into());
        };
        anyhow::bail!("{}: line {}: {e}", path_file.display(), segment + 2);
    }
    let seed = args.seed.unwrap_or(s.seed);
    let files = DriveFiles {
        track: output,
        summary,
        scans,
    };
    let (code, _) = simulate_into(&s, &path, seed, &mut outputs, files)?;
    outputs.commit()?;
    Ok(code)
}

/// Declares the files `run` always writes, and those of `optional` it was asked for.
fn declare_run_files(
    at: &dyn Fn(&str) -> PathBuf,
    optional: &[&Option<PathBuf>],
    outputs: &mut Outputs,
) -> anyhow::Result<()> {
    let always = [
        "path.csv",
        "tree.csv",
        "plan.json",
        "track.csv",
        "summary.json",
    ]
    .map(at);
    for f in always.iter().chain(optional.iter().copied().flatten()) {
        outputs.declare(f)?;
    }
    Ok(())
}

/// `diffbot run`.
pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let (file, out) = (args.scenario.as_path(), args.out.as_path());
    let loaded = load_with(file, args.sim.map(Into::into))?;
    let s = args.drive.apply(args.planner.apply(loaded));
    if args.scans {
        check_scans_wanted(&s)?;
    }
    let folder = OutputFolder::create(out)?;
    let stem = file_stem(&s.name);
    let at = |ext: &str| -> PathBuf { out.join(format!("{stem}.{ext}")) };
    let mut outputs = Outputs::new();
    outputs.inputs(&s.inputs())?;
    let scans_file = args.scans.then(|| at("scans.csv"));
    let mcap_file = args.mcap.then(|| at("mcap"));
    // The localizer's moments, when the robot localizes: the particles the bag and the
    // figures show, which the track log does not keep.
    let localization_file = s.localizes().then(|| at("localization.csv"));
    let optional = [&scans_file, &mcap_file, &localization_file];
    declare_run_files(&at, &optional, &mut outputs)?;
    let seed = args.seed.unwrap_or(s.seed);
    let (planned, elapsed) = match plan_scenario(file, &s, seed)? {
        Ok(r) => r,
        Err(code) => return Ok(code),
    };
    let tree = stage_plan(&s, seed, &planned, elapsed, &at, &mut outputs)?;
    let files = DriveFiles {
        track: &at("track.csv"),
        summary: &at("summary.json"),
        scans: scans_file.as_deref(),
    };
    let (code, driven) = simulate_into(&s, &planned.path, seed, &mut outputs, files)?;
    if let Some(f) = &localization_file {
        outputs.put(f, sim::snapshots_csv(&driven.run.localization).as_bytes())?;
    }
    let written = match mcap_file {
        Some(f) => {
            let run = crate::export::RunFiles {
                path: Some(&planned.path),
                tree_csv: Some(&tree),
                rows: &driven.run.rows,
                scans: &driven.run.scans,
                tracked: true,
                localization: &driven.run.localization,
            };
            Some(crate::export::stage(&s, run, &f, &mut outputs)?)
        }
        None => None,
    };
    let data = RunData {
        path: Some(planned.path),
        tree: Some(tree),
        navigation: navigation_figure(&driven),
        localization: localization_file
            .is_some()
            .then_some(driven.run.localization),
        track: Some(driven.run.rows),
    };
    let figures = draw_into(&s, &data, out, &stem, &mut outputs)?;
    if let Some(topics) = written {
        say!("{topics}");
    }
    let (name, folder_name) = (
        crate::shown(&s.name),
        crate::shown(&out.display().to_string()),
    );
    say!("{name}: {figures} figures in {folder_name}");
    outputs.commit()?;
    folder.keep();
    Ok(code)
}

/// Where a drive's files go.
#[derive(Debug, Clone, Copy)]
struct DriveFiles<'a> {
    /// The track log.
    track: &'a FsPath,
    /// The run summary.
    summary: &'a FsPath,
    /// The lidar's scans, if asked for.
    scans: Option<&'a FsPath>,
}

/// Stages `run`'s path file, tree file and plan report (`at` names each by its
/// extension) and says what was planned; returns the tree file.
fn stage_plan(
    s: &Scenario,
    seed: u64,
    planned: &planning::Plan,
    elapsed: f64,
    at: &dyn Fn(&str) -> PathBuf,
    outputs: &mut Outputs,
) -> anyhow::Result<String> {
    outputs.put(&at("path.csv"), planned.path.to_csv().as_bytes())?;
    let tree = planned.planned.tree_csv();
    outputs.put(&at("tree.csv"), tree.as_bytes())?;
    let fig = mission::PlanReport::new(s, seed, planned).to_json();
    outputs.put(&at("plan.json"), fig.as_bytes())?;
    say!(
        "{}: planned {:.2} m through {} tree nodes ({} iterations) in {:.1} ms",
        crate::shown(&s.name),
        planned.path.length(),
        planned.planned.tree.len(),
        planned.planned.iterations,
        elapsed * 1e3
    );
    Ok(tree)
}
