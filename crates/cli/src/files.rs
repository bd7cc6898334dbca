//! Reading inputs: every file is read up to a size cap (with the scenario reader's
//! [`scenario::read_capped`], so `/dev/zero` or a runaway file is refused, not read until
//! memory runs out), and path files and track logs are checked against their scenario.
//! (Outputs are written by the `atomic-write` crate.)

use std::path::Path as FsPath;

use anyhow::Context as _;
use model::Path;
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

/// Reads a path file and checks that it belongs to `scenario`
/// ([`mission::check_path_file`]).
pub fn read_path(file: &FsPath, scenario: &Scenario) -> anyhow::Result<Path> {
    let text = read_text(file)?;
    let path =
        Path::from_csv(&text).with_context(|| format!("{}: not a path file", file.display()))?;
    mission::check_path_file(&path, scenario)
        .map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
    Ok(path)
}

/// Reads a track log with the one reader of the format ([`sim::rows_from_csv`]) and checks
/// it belongs to `scenario` ([`mission::check_track_log`]). Every command that reads a
/// track log reads it here.
pub fn read_track(file: &FsPath, scenario: &Scenario) -> anyhow::Result<Vec<sim::Row>> {
    let name = file.display();
    let text = read_text(file)?;
    let rows = sim::rows_from_csv(&text).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    mission::check_track_log(&rows, scenario).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    Ok(rows)
}

/// Reads a localization file (`NAME.localization.csv`).
pub fn read_localization(file: &FsPath) -> anyhow::Result<Vec<sim::Snapshot>> {
    let text = read_text(file)?;
    sim::snapshots_from_csv(&text).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))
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
