//! Printing is output too. What a command says on standard output goes through [`out`]
//! (the `say!` macro), which returns an error instead of panicking: a command prints
//! before it commits its files, so a closed pipe or a full disk drops the staged files and
//! none appear. `main` ends a closed pipe quietly with exit 141 (128 + SIGPIPE, what a
//! shell reports for a command killed by it) and any other failure with exit 2.
//!
//! Notes on standard error go through [`to_stderr`] (the `note!` macro), which never fails: a
//! standard error that cannot be written is where the failure would have been reported.

use std::io::Write as _;

/// Standard output could not take what a command printed.
#[derive(Debug, thiserror::Error)]
#[error("standard output: {0}")]
pub struct StdoutError(pub std::io::Error);

/// Writes `text` to standard output and flushes it.
///
/// # Errors
/// [`StdoutError`] with the system's reason (a closed pipe, a full disk).
pub fn out(text: &str) -> Result<(), StdoutError> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .map_err(StdoutError)
}

/// Writes a line to standard error, ignoring failure; control characters are escaped.
pub fn to_stderr(text: &str) {
    let mut stderr = std::io::stderr().lock();
    let _ = writeln!(stderr, "{}", crate::shown(text));
}

/// Whether `e` is standard output's pipe closed by its reader (what the command printed,
/// or an output of `-`). A FIFO given as an output file that closes early is an error
/// like any other: its file was cut short.
pub fn closed_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        let io = cause
            .downcast_ref::<StdoutError>()
            .map(|s| &s.0)
            .or_else(|| {
                cause
                    .downcast_ref::<atomic_write::WriteError>()
                    .filter(|w| w.path.as_os_str() == "-")
                    .map(|w| &w.cause)
            });
        io.is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Prints a line on standard output, returning [`StdoutError`] from the function it is
/// used in when it cannot.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::print::out(&format!("{}\n", format_args!($($arg)*)))?
    };
}

/// Prints a line on standard error; never fails.
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::print::to_stderr(&format!($($arg)*))
    };
}

pub(crate) use {note, say};
