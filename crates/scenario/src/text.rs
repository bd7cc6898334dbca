//! Text in and out: a file read up to a size cap (so `/dev/zero` or a runaway file is
//! refused, not read until memory runs out), and text from a file made safe to print.
//! The scenario reader needs both; the cli reads its path files and track logs, and
//! prints every name, with these same two. And a scenario's name made a file name.

use std::io::Read as _;
use std::path::Path as FsPath;

/// Why a file's text could not be read; the message says what is wrong, without the file's
/// name (the caller puts it first).
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Opening or reading failed.
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    /// The path names a folder.
    #[error("cannot read: is a folder")]
    Folder,
    /// The file holds more than the cap.
    #[error("larger than {} MiB, more than diffbot reads", .cap >> 20)]
    TooLarge {
        /// The cap (bytes).
        cap: u64,
    },
    /// The bytes are not UTF-8.
    #[error("not text (invalid UTF-8 at byte {valid_up_to})")]
    NotText {
        /// Length of the valid prefix (bytes).
        valid_up_to: usize,
    },
}

/// The text of `file`, refused when longer than `cap` bytes. At most `cap + 1` bytes are
/// read, whatever the file claims its size is (a device or FIFO claims none).
///
/// # Errors
/// [`ReadError`]: the file cannot be read, is a folder, is larger than `cap`, or is not
/// UTF-8.
pub fn read_capped(file: &FsPath, cap: u64) -> Result<String, ReadError> {
    let handle = std::fs::File::open(file)?;
    if handle.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(ReadError::Folder);
    }
    let mut bytes = Vec::new();
    handle.take(cap.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(ReadError::TooLarge { cap });
    }
    String::from_utf8(bytes).map_err(|e| ReadError::NotText {
        valid_up_to: e.utf8_error().valid_up_to(),
    })
}

/// Text from a file or the command line as it is safe to print: control characters (NUL,
/// newlines, escapes) shown escaped, everything else as it is.
pub fn shown(text: &str) -> String {
    if !text.chars().any(char::is_control) {
        return text.to_string();
    }
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// A file name made from a scenario name: letters, digits, `.`, `-` and `_` kept, every
/// other character `_`, so a name never reaches outside the folder it is written in.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_over_the_cap_is_refused_and_one_at_it_is_read() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f.txt");
        std::fs::write(&f, "x".repeat(3 << 20)).unwrap();
        assert_eq!(read_capped(&f, 3 << 20).unwrap().len(), 3 << 20);
        let e = read_capped(&f, (3 << 20) - 1).unwrap_err();
        assert_eq!(e.to_string(), "larger than 2 MiB, more than diffbot reads");
    }

    #[test]
    fn the_largest_cap_reads_the_whole_file() {
        // A library caller may ask for no cap at all; the one byte past it must not wrap.
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f.txt");
        std::fs::write(&f, "abc").unwrap();
        assert_eq!(read_capped(&f, u64::MAX).unwrap(), "abc");
    }

    #[test]
    fn folders_missing_files_and_binary_say_what_is_wrong() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(
            read_capped(dir.path(), 10).unwrap_err().to_string(),
            "cannot read: is a folder"
        );
        let missing = read_capped(&dir.path().join("none"), 10).unwrap_err();
        assert!(
            missing.to_string().starts_with("cannot read: "),
            "{missing}"
        );
        let f = dir.path().join("b");
        std::fs::write(&f, b"ok\xff").unwrap();
        assert_eq!(
            read_capped(&f, 10).unwrap_err().to_string(),
            "not text (invalid UTF-8 at byte 2)"
        );
    }

    #[test]
    fn control_characters_are_escaped_and_the_rest_kept() {
        assert_eq!(shown("plain ü name"), "plain ü name");
        assert_eq!(shown("a\nb\0c\u{1b}[31m"), "a\\nb\\0c\\u{1b}[31m");
    }

    #[test]
    fn a_file_stem_is_one_plain_component() {
        assert_eq!(file_stem("seed-1"), "seed-1");
        assert_eq!(file_stem("x/../../escaped\nline"), "x_.._.._escaped_line");
        assert_eq!(file_stem("room A, v2 ü"), "room_A__v2__");
    }

    proptest::proptest! {
        #[test]
        fn shown_text_has_no_control_characters(text in ".*") {
            let s = shown(&text);
            proptest::prop_assert!(!s.chars().any(char::is_control));
            if !text.chars().any(char::is_control) {
                proptest::prop_assert_eq!(s, text);
            }
        }
    }
}
