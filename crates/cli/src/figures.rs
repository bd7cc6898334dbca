//! The figures: drawing a run (from `run`, or from an earlier run's files for `plot`,
//! `animate` and `export`), and `compare`'s figure of several track logs.

use std::path::Path as FsPath;
use std::process::ExitCode;

use anyhow::Context as _;
use atomic_write::Outputs;

use crate::files::{OutputFolder, load, read_path, read_text, read_track};
use crate::print::say;
use mission::figures::{limits, scene, track_series};
use scenario::{Scenario, file_stem};

/// What the figures of a run are drawn from: the path, the tree file as text and the track
/// log's rows.
pub(crate) struct RunData {
    pub(crate) path: Option<model::Path>,
    pub(crate) tree: Option<String>,
    /// The track log's rows.
    pub(crate) track: Option<Vec<sim::Row>>,
    /// What a navigating run saw and replanned (only from a run, not from its files).
    pub(crate) navigation: Option<plot::Navigation>,
    /// The localizer after each update (`STEM.localization.csv`), when it localized.
    pub(crate) localization: Option<Vec<sim::Snapshot>>,
}

impl RunData {
    /// The files `STEM.path.csv`, `STEM.tree.csv`, `STEM.track.csv` in `dir`, those that
    /// exist; `inputs` gets the ones read.
    pub(crate) fn read(
        s: &Scenario,
        dir: &FsPath,
        stem: &str,
        outputs: &mut Outputs,
    ) -> anyhow::Result<Self> {
        let at = |ext: &str| dir.join(format!("{stem}.{ext}"));
        // Present when anything is there by the name, a dangling link included (so it
        // is an error, not a file silently left out).
        let present = |p: &FsPath| !matches!(std::fs::symlink_metadata(p), Err(e) if e.kind() == std::io::ErrorKind::NotFound);
        let read = |p: &FsPath| present(p).then(|| read_text(p)).transpose();
        for ext in ["path.csv", "tree.csv", "track.csv", "localization.csv"] {
            if at(ext).exists() {
                outputs.inputs(&[&at(ext)])?;
            }
        }
        let path = if at("path.csv").exists() {
            Some(read_path(&at("path.csv"), s)?)
        } else {
            None
        };
        Ok(Self {
            path,
            tree: read(&at("tree.csv"))?,
            track: present(&at("track.csv"))
                .then(|| read_track(&at("track.csv"), s))
                .transpose()?,
            navigation: None,
            localization: present(&at("localization.csv"))
                .then(|| crate::files::read_localization(&at("localization.csv")))
                .transpose()?,
        })
    }
}

/// Stages every figure `data` has into `dir`; returns how many.
pub(crate) fn draw_into(
    s: &Scenario,
    data: &RunData,
    dir: &FsPath,
    stem: &str,
    outputs: &mut Outputs,
) -> anyhow::Result<usize> {
    with_figures(s, data, dir, stem, |figures| {
        stage_figures(figures, dir, stem, &plot::Kind::ALL, outputs)
    })
}

/// Calls `f` with the figures of `data` (its tree file and track log parsed; an error
/// names the file in `dir` that is broken).
fn with_figures<T>(
    s: &Scenario,
    data: &RunData,
    dir: &FsPath,
    stem: &str,
    f: impl FnOnce(&plot::Figures<'_>) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    let at = |ext: &str| dir.join(format!("{stem}.{ext}"));
    let tree = data
        .tree
        .as_deref()
        .map(plot::Tree::from_csv)
        .transpose()
        .with_context(|| format!("{}: not a tree file", at("tree.csv").display()))?;
    let track = data.track.as_deref().map(track_series);
    let localization = data
        .localization
        .as_deref()
        .map(mission::figures::localization_figure);
    let figures = plot::Figures {
        scene: scene(s),
        limits: limits(s),
        tree: tree.as_ref(),
        path: data.path.as_ref(),
        track: track.as_ref(),
        comparison: &[],
        controllers: &[],
        navigation: data.navigation.as_ref(),
        localization: localization.as_ref(),
    };
    f(&figures)
}

/// An earlier run's files in its folder, read for a command that works from them (`plot`,
/// `animate`, `export`), with the outputs it may stage beside them.
pub(crate) struct EarlierRun {
    pub(crate) s: Scenario,
    pub(crate) outputs: Outputs,
    pub(crate) stem: String,
    pub(crate) data: RunData,
}

impl EarlierRun {
    /// The scenario in `file` and its run's files in `dir`.
    pub(crate) fn open(file: &FsPath, dir: &FsPath) -> anyhow::Result<Self> {
        let s = load(file)?;
        if !dir.is_dir() {
            anyhow::bail!("{}: not a folder", dir.display());
        }
        let mut outputs = Outputs::new();
        outputs.inputs(&s.inputs())?;
        let stem = file_stem(&s.name);
        let data = RunData::read(&s, dir, &stem, &mut outputs)?;
        Ok(Self {
            s,
            outputs,
            stem,
            data,
        })
    }
}

/// `diffbot animate SCENARIO DIR`: `NAME.gif` in DIR from the run's files there.
pub fn animate(file: &FsPath, dir: &FsPath, width: u32) -> anyhow::Result<ExitCode> {
    let EarlierRun {
        s,
        mut outputs,
        stem,
        data,
    } = EarlierRun::open(file, dir)?;
    if data.track.is_none() && data.tree.is_none() {
        anyhow::bail!(
            "{}: neither {stem}.track.csv nor {stem}.tree.csv is there to animate",
            dir.display()
        );
    }
    let gif = with_figures(&s, &data, dir, &stem, |f| Ok(f.animate(width)?))?;
    let out = dir.join(format!("{stem}.gif"));
    outputs.declare(&out)?;
    outputs.put(&out, &gif)?;
    say!(
        "{}: {} ({} kB)",
        crate::shown(&s.name),
        crate::shown(&out.display().to_string()),
        gif.len().div_ceil(1024)
    );
    outputs.commit()?;
    Ok(ExitCode::SUCCESS)
}

/// Renders `kinds` and stages each file in `dir`; returns how many files.
pub fn stage_figures(
    figures: &plot::Figures<'_>,
    dir: &FsPath,
    stem: &str,
    kinds: &[plot::Kind],
    outputs: &mut Outputs,
) -> anyhow::Result<usize> {
    let rendered = figures.render(stem, kinds)?;
    for (name, bytes) in &rendered {
        let dest = dir.join(name);
        outputs.declare(&dest)?;
        outputs.put(&dest, bytes)?;
    }
    Ok(rendered.len())
}

/// `diffbot compare`.
pub fn compare(file: &FsPath, tracks: &[String], out: &FsPath) -> anyhow::Result<ExitCode> {
    let s = load(file)?;
    let mut outputs = Outputs::new();
    outputs.inputs(&s.inputs())?;
    let mut logs = Vec::with_capacity(tracks.len());
    for spec in tracks {
        let (label, path) = spec
            .split_once('=')
            .with_context(|| format!("{spec}: expected LABEL=TRACK.csv"))?;
        outputs.inputs(&[FsPath::new(path)])?;
        let rows = read_track(FsPath::new(path), &s)?;
        logs.push((label.to_string(), track_series(&rows)));
    }
    let folder = OutputFolder::create(out)?;
    let figures = plot::Figures {
        scene: scene(&s),
        limits: limits(&s),
        tree: None,
        path: None,
        track: None,
        comparison: &[],
        controllers: &logs,
        navigation: None,
        localization: None,
    };
    let stem = file_stem(&s.name);
    stage_figures(
        &figures,
        out,
        &stem,
        &[plot::Kind::Controllers],
        &mut outputs,
    )?;
    for ext in ["svg", "png"] {
        let figure = out.join(format!("{stem}.10-controllers.{ext}"));
        say!("{}", crate::shown(&figure.display().to_string()));
    }
    outputs.commit()?;
    folder.keep();
    Ok(ExitCode::SUCCESS)
}

/// `diffbot plot`.
pub fn plot(file: &FsPath, dir: &FsPath) -> anyhow::Result<ExitCode> {
    let EarlierRun {
        s,
        mut outputs,
        stem,
        data,
    } = EarlierRun::open(file, dir)?;
    let n = draw_into(&s, &data, dir, &stem, &mut outputs)?;
    say!(
        "{}: {n} figures in {}",
        crate::shown(&s.name),
        crate::shown(&dir.display().to_string())
    );
    outputs.commit()?;
    Ok(ExitCode::SUCCESS)
}
