//! Writing outputs so that a reader sees all of them or none, and nothing is destroyed
//! on the way.
//!
//! - [`write_atomic`]: one file. The bytes go to a temporary file in the destination's
//!   folder, are synced to disk, and the file is renamed over the destination (a rename
//!   within one file system is atomic).
//! - [`Outputs`]: the files of one command. Each destination is checked before any work
//!   is done ([`Outputs::declare`]: not an input, not declared twice, its folder
//!   writable); the contents are staged in temporary files ([`Outputs::put`]) and renamed
//!   into place together at the end ([`Outputs::commit`]). [`abandon`] — what a signal
//!   handler calls — removes every staged file and waits for a commit under way, so an
//!   interrupted command leaves either all of its files or none.
//!
//! Destinations that are not regular files are never replaced: a device or FIFO (such as
//! `/dev/null`) is written to directly, a symlink's target is replaced and the link kept,
//! and `-` means standard output.
//!
//! ```
//! let dir = tempfile::tempdir().unwrap();
//! let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.json"));
//! let mut out = atomic_write::Outputs::new();
//! out.declare(&a).unwrap();
//! out.declare(&b).unwrap();
//! assert!(out.declare(&a).is_err(), "one destination, one output");
//! out.put(&a, b"t,x\n0,1\n").unwrap();
//! out.put(&b, b"{}\n").unwrap();
//! assert!(!a.exists(), "nothing appears before the commit");
//! out.commit().unwrap();
//! assert_eq!(std::fs::read(&a).unwrap(), b"t,x\n0,1\n");
//! ```
#![warn(missing_docs)]

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// An output that could not be written; the destination is unchanged.
#[derive(Debug, thiserror::Error)]
// The reason is shown in the message and not also given as `source()`, so a report that
// prints the chain (anyhow's `{:#}`) does not say it twice.
#[error("{}: {what}: {cause}", path.display())]
pub struct WriteError {
    /// The destination.
    pub path: PathBuf,
    /// Which step failed.
    pub what: &'static str,
    /// The system's reason.
    pub cause: std::io::Error,
}

impl WriteError {
    fn new(path: &Path, what: &'static str, cause: std::io::Error) -> Self {
        Self {
            path: path.to_path_buf(),
            what,
            cause,
        }
    }

    fn refused(path: &Path, what: &'static str) -> Self {
        Self::new(path, what, std::io::Error::other("refused"))
    }
}

/// Temporary files staged and not yet renamed, for [`abandon`]. Held while a commit
/// renames, so that an interruption sees either every file staged or none.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn staged() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    STAGED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Removes every staged temporary file of this process and returns; a commit under way
/// finishes first. What a SIGINT or SIGTERM handler calls before exiting. Returns how many
/// files it removed.
pub fn abandon() -> usize {
    let mut list = staged();
    let n = list.len();
    for p in list.drain(..) {
        let _ = std::fs::remove_file(p);
    }
    // Keep the lock: nothing may be staged or committed after this.
    std::mem::forget(list);
    n
}

/// Where the bytes of a destination go.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Target {
    /// Standard output (`-`).
    Stdout,
    /// A device, FIFO or socket: opened and written, never replaced.
    Special(PathBuf),
    /// A regular file (or none yet) at this path, symlinks resolved.
    File(PathBuf),
}

/// Resolves `dest`: `-`, a non-regular file, or the regular file a chain of symlinks ends
/// at (which need not exist yet).
fn target(dest: &Path) -> Result<Target, WriteError> {
    if dest.as_os_str() == "-" {
        return Ok(Target::Stdout);
    }
    let mut path = dest.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Target::File(path)),
            Err(e) => return Err(WriteError::new(dest, "cannot inspect", e)),
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&path)
                    .map_err(|e| WriteError::new(dest, "cannot read the link", e))?;
                path = match path.parent() {
                    Some(parent) => parent.join(link),
                    None => link,
                };
            }
            Ok(m) if m.is_dir() => return Err(WriteError::refused(dest, "is a folder")),
            Ok(m) if m.is_file() => return Ok(Target::File(path)),
            Ok(_) => return Ok(Target::Special(path)),
        }
    }
    Err(WriteError::refused(
        dest,
        "too many levels of symbolic links",
    ))
}

/// The identity of a path for comparisons: its canonical form, or its folder's canonical
/// form and its name when it does not exist yet.
fn identity(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let name = path.file_name()?;
    let parent = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(parent.canonicalize().ok()?.join(name))
}

/// True when `a` and `b` name the same file (after links; the same inode for hard links).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    match (identity(a), identity(b)) {
        (Some(x), Some(y)) => x == y,
        _ => false,
    }
}

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// A temporary file beside `file`, registered for [`abandon`].
fn stage(file: &Path, dest: &Path, contents: &[u8]) -> Result<PathBuf, WriteError> {
    let mut list = staged();
    let mut builder = tempfile::Builder::new();
    builder.prefix(".diffbot-").suffix(".tmp");
    // The usual mode of a new file, 0666 less the umask (the kernel applies it), not
    // the 0600 a temporary file gets: the output is a file like any other.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut tmp = builder
        .tempfile_in(folder_of(file))
        .map_err(|e| WriteError::new(dest, "cannot create a temporary file beside it", e))?;
    tmp.write_all(contents)
        .and_then(|()| tmp.as_file().sync_all())
        .map_err(|e| WriteError::new(dest, "cannot write", e))?;
    let (_, path) = tmp
        .keep()
        .map_err(|e| WriteError::new(dest, "cannot keep the temporary file", e.error))?;
    list.push(path.clone());
    Ok(path)
}

fn unstage(path: &Path) {
    staged().retain(|p| p != path);
}

/// Writes `contents` to `dest` atomically (temporary file in the same folder, sync,
/// rename); a device or FIFO is written directly, a symlink's target replaced, `-` is
/// standard output.
///
/// # Errors
/// [`WriteError`] naming `dest` and the step that failed.
pub fn write_atomic(dest: &Path, contents: &[u8]) -> Result<(), WriteError> {
    let mut out = Outputs::new();
    out.declare(dest)?;
    out.put(dest, contents)?;
    out.commit()
}

/// The outputs of one command; see the crate documentation.
#[derive(Debug, Default)]
pub struct Outputs {
    /// (as given, resolved, staged temporary file or bytes for a direct write).
    entries: Vec<Entry>,
    inputs: Vec<PathBuf>,
}

#[derive(Debug)]
struct Entry {
    dest: PathBuf,
    target: Target,
    staged: Option<Staged>,
}

#[derive(Debug)]
enum Staged {
    Temp(PathBuf),
    Bytes(Vec<u8>),
}

impl Outputs {
    /// No outputs yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Files the command reads: no output may be one of them.
    ///
    /// # Errors
    /// [`WriteError`] when an output already declared is one of them.
    pub fn inputs(&mut self, inputs: &[&Path]) -> Result<(), WriteError> {
        for input in inputs {
            if let Some(e) = self.entries.iter().find(|e| same_file(&e.dest, input)) {
                return Err(WriteError::refused(&e.dest, "is also an input"));
            }
            self.inputs.push(input.to_path_buf());
        }
        Ok(())
    }

    /// Declares an output and checks it: not an input, not declared before, at most one
    /// standard output, and (for a file) a folder that exists and takes new files.
    ///
    /// # Errors
    /// [`WriteError`] naming `dest`.
    pub fn declare(&mut self, dest: &Path) -> Result<(), WriteError> {
        let target = target(dest)?;
        if self.inputs.iter().any(|i| same_file(dest, i)) {
            return Err(WriteError::refused(dest, "is also an input"));
        }
        let clash = self.entries.iter().any(|e| match (&e.target, &target) {
            (Target::Stdout, Target::Stdout) => true,
            (Target::Stdout, _) | (_, Target::Stdout) => false,
            _ => same_file(&e.dest, dest),
        });
        if clash {
            return Err(WriteError::refused(dest, "is given for two outputs"));
        }
        if let Target::File(file) = &target {
            // Create and drop a probe, so a folder that is missing or read-only is found
            // now, before any work.
            tempfile::Builder::new()
                .prefix(".diffbot-")
                .suffix(".probe")
                .tempfile_in(folder_of(file))
                .map_err(|e| WriteError::new(dest, "cannot create a file in its folder", e))?;
        }
        self.entries.push(Entry {
            dest: dest.to_path_buf(),
            target,
            staged: None,
        });
        Ok(())
    }

    /// Stages the contents of a declared output.
    ///
    /// # Errors
    /// [`WriteError`] when `dest` was not declared or cannot be staged.
    pub fn put(&mut self, dest: &Path, contents: &[u8]) -> Result<(), WriteError> {
        let entry = self
            .entries
            .iter_mut()
            .find(|e| e.dest == dest)
            .ok_or_else(|| WriteError::refused(dest, "was not declared as an output"))?;
        if let Some(Staged::Temp(old)) = entry.staged.take() {
            let _ = std::fs::remove_file(&old);
            unstage(&old);
        }
        entry.staged = Some(match &entry.target {
            Target::File(file) => Staged::Temp(stage(file, dest, contents)?),
            Target::Stdout | Target::Special(_) => Staged::Bytes(contents.to_vec()),
        });
        Ok(())
    }

    /// Writes standard output and devices, then moves every staged file into place, in
    /// declaration order; outputs declared but never staged are left alone. An interruption ([`abandon`]) waits for it.
    ///
    /// # Errors
    /// [`WriteError`] for the first output that could not be moved or written.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let mut list = staged();
        // Standard output and devices first: they are the writes that can fail (a closed
        // pipe, a full disk), and while they do no file has been moved into place.
        for entry in &mut self.entries {
            if let Some(Staged::Bytes(bytes)) = &entry.staged {
                write_direct(&entry.target, bytes)
                    .map_err(|e| WriteError::new(&entry.dest, "cannot write", e))?;
                entry.staged = None;
            }
        }
        for entry in &mut self.entries {
            if let (Some(Staged::Temp(tmp)), Target::File(file)) =
                (entry.staged.take(), &entry.target)
            {
                list.retain(|p| p != &tmp);
                std::fs::rename(&tmp, file).map_err(|e| {
                    let _ = std::fs::remove_file(&tmp);
                    WriteError::new(&entry.dest, "cannot move into place", e)
                })?;
            }
        }
        Ok(())
    }
}

/// Writes `bytes` to standard output or a device, flushed.
fn write_direct(target: &Target, bytes: &[u8]) -> std::io::Result<()> {
    match target {
        Target::Stdout => {
            let mut out = std::io::stdout().lock();
            out.write_all(bytes).and_then(|()| out.flush())
        }
        Target::Special(path) | Target::File(path) => std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|mut f| f.write_all(bytes)),
    }
}

impl Drop for Outputs {
    /// Outputs never committed leave nothing behind.
    fn drop(&mut self) {
        for entry in &mut self.entries {
            if let Some(Staged::Temp(tmp)) = entry.staged.take() {
                let _ = std::fs::remove_file(&tmp);
                unstage(&tmp);
            }
        }
    }
}
