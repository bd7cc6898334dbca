//! `diffbot export` and `run --mcap`: a run as an MCAP file of ROS 2 messages
//! ([`mcap_export`]), from the run in memory or from the files of an earlier one (the
//! track log, and the path, tree and scans files when there).

use std::path::Path as FsPath;
use std::process::ExitCode;

use model::Path;

use crate::figures::EarlierRun;
use scenario::Scenario;

/// The tree file's edges as line segments, as the figures draw them
/// ([`plot::TreeEdge::points`]); a turn in place draws none.
fn tree_segments(tree_csv: &str) -> anyhow::Result<Vec<[[f64; 2]; 2]>> {
    let tree = plot::Tree::from_csv(tree_csv)?;
    Ok(tree
        .edges
        .iter()
        .flat_map(|e| {
            e.points()
                .windows(2)
                .filter(|w| w[0] != w[1])
                .map(|w| [[w[0].0, w[0].1], [w[1].0, w[1].1]])
                .collect::<Vec<_>>()
        })
        .collect())
}

/// What a run file is made of, besides the scenario.
#[derive(Debug, Clone, Copy)]
pub struct RunFiles<'a> {
    /// The planned path.
    pub path: Option<&'a Path>,
    /// The tree file's text.
    pub tree_csv: Option<&'a str>,
    /// The track log's rows.
    pub rows: &'a [sim::Row],
    /// The lidar's scans (none without a lidar).
    pub scans: &'a [lidar::Scan],
    /// Whether the rows carry the controller's reference: false for a live robot's run.
    pub tracked: bool,
    /// The localizer after each update (none from files, which keep only its estimate).
    pub localization: &'a [sim::Snapshot],
}

/// The MCAP file of a run of `s`, and what each topic got.
pub fn mcap_bytes(
    s: &Scenario,
    run: RunFiles<'_>,
) -> anyhow::Result<(Vec<u8>, Vec<mcap_export::Topic>)> {
    let tree = run
        .tree_csv
        .map(tree_segments)
        .transpose()?
        .unwrap_or_default();
    // The run's lidar; a run whose scans came from `--navigate` on a scenario without
    // one read the monitor the pilot adds for navigation.
    let lidar = onboard::MonitorConfig::running(s.monitor(), true)
        .expect("a navigating pilot has a monitor")
        .lidar;
    let recording = mcap_export::Recording {
        world: &s.world,
        hidden: &s.hidden,
        inflation: s.robot.inflation,
        path: run.path,
        tree: &tree,
        rows: run.rows,
        scans: (!run.scans.is_empty()).then_some(mcap_export::Scans {
            scans: run.scans,
            range: (lidar.range_min, lidar.range_max),
            rate_hz: lidar.rate_hz,
        }),
        walkers: s.truth.walkers(),
        tracked: run.tracked,
        localization: run.localization,
    };
    Ok(mcap_export::write(&recording)?)
}

/// Stages the MCAP file of `run` of `s` as `file`; says what it holds.
pub fn stage(
    s: &Scenario,
    run: RunFiles<'_>,
    file: &FsPath,
    outputs: &mut atomic_write::Outputs,
) -> anyhow::Result<String> {
    let (bytes, topics) = mcap_bytes(s, run)?;
    outputs.put(file, &bytes)?;
    Ok(describe(file, &topics))
}

/// What the file holds, a line per topic.
pub fn describe(file: &FsPath, topics: &[mcap_export::Topic]) -> String {
    let mut out = format!("{}:", crate::shown(&file.display().to_string()));
    for t in topics {
        out.push_str(&format!(
            "\n  {} ({}): {} messages",
            t.name, t.message_type, t.messages
        ));
    }
    out
}

/// `diffbot export SCENARIO DIR`: `NAME.mcap` from the run files in DIR (the track log
/// needed; the path and tree when there).
pub fn export(file: &FsPath, dir: &FsPath) -> anyhow::Result<ExitCode> {
    let EarlierRun {
        s,
        mut outputs,
        stem,
        data,
    } = EarlierRun::open(file, dir)?;
    let track_file = dir.join(format!("{stem}.track.csv"));
    let Some(rows) = &data.track else {
        anyhow::bail!(
            "{}: missing; export needs the run's track log",
            track_file.display()
        );
    };
    let scans_file = dir.join(format!("{stem}.scans.csv"));
    let scans = if scans_file.exists() {
        outputs.inputs(&[&scans_file])?;
        let text = crate::files::read_text(&scans_file)?;
        lidar::from_csv(&text).map_err(|e| anyhow::anyhow!("{}: {e}", scans_file.display()))?
    } else {
        Vec::new()
    };
    let out = dir.join(format!("{stem}.mcap"));
    outputs.declare(&out)?;
    let tree_file = dir.join(format!("{stem}.tree.csv"));
    let run = RunFiles {
        path: data.path.as_ref(),
        tree_csv: data.tree.as_deref(),
        rows,
        scans: &scans,
        tracked: true,
        localization: data.localization.as_deref().unwrap_or_default(),
    };
    let written = stage(&s, run, &out, &mut outputs)
        .map_err(|e| anyhow::anyhow!("{}: {e}", tree_file.display()))?;
    crate::print::say!("{written}");
    outputs.commit()?;
    Ok(ExitCode::SUCCESS)
}
