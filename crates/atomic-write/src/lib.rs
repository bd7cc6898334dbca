//! Writing an output so that a reader sees all of it or none of it: the bytes go to a
//! temporary file in the destination's folder, are synced to disk, and the file is renamed
//! over the destination (a rename within one file system is atomic). A failed or
//! interrupted write leaves the destination as it was. Every file diffbot writes goes
//! through [`write_atomic`].
//!
//! ```
//! let dir = tempfile::tempdir().unwrap();
//! let file = dir.path().join("out.csv");
//! atomic_write::write_atomic(&file, b"t,x\n0,1\n").unwrap();
//! assert_eq!(std::fs::read(&file).unwrap(), b"t,x\n0,1\n");
//! ```
#![warn(missing_docs)]

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// An output that could not be written; the destination is unchanged.
#[derive(Debug, thiserror::Error)]
#[error("{}: {what}: {source}", path.display())]
pub struct WriteError {
    /// The destination.
    pub path: PathBuf,
    /// Which step failed.
    pub what: &'static str,
    /// The system's reason.
    pub source: std::io::Error,
}

/// Writes `contents` to `dest` atomically (temporary file in the same folder, sync,
/// rename).
///
/// # Errors
/// [`WriteError`] naming `dest` and the step that failed.
pub fn write_atomic(dest: &Path, contents: &[u8]) -> Result<(), WriteError> {
    let err = |what| {
        move |source| WriteError {
            path: dest.to_path_buf(),
            what,
            source,
        }
    };
    let dir = match dest.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".diffbot-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(err("cannot create a temporary file beside it"))?;
    tmp.write_all(contents)
        .and_then(|()| tmp.as_file().sync_all())
        .map_err(err("cannot write"))?;
    tmp.persist(dest)
        .map_err(|e| e.error)
        .map_err(err("cannot move into place"))?;
    Ok(())
}
