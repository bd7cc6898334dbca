//! Nothing is destroyed: devices, FIFOs and symlinks survive, inputs are never outputs,
//! and staged files vanish when the command is abandoned or dropped.
use std::path::Path;

use atomic_write::{Outputs, write_atomic};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn dev_null_stays_a_device() {
    use std::os::unix::fs::FileTypeExt as _;
    write_atomic(Path::new("/dev/null"), b"anything\n").unwrap();
    let m = std::fs::metadata("/dev/null").unwrap();
    assert!(m.file_type().is_char_device());
}

#[test]
fn a_fifo_is_written_not_replaced() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("no mkfifo here; skipped");
        return;
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    write_atomic(&fifo, b"through the pipe\n").unwrap();
    assert_eq!(reader.join().unwrap(), b"through the pipe\n");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_symlink_keeps_pointing_at_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.csv");
    let link = dir.path().join("link.csv");
    std::fs::write(&real, b"old\n").unwrap();
    std::os::unix::fs::symlink(&real, &link).unwrap();
    write_atomic(&link, b"new\n").unwrap();
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read(&real).unwrap(), b"new\n");
    assert_eq!(names(dir.path()), ["link.csv", "real.csv"]);
}

#[test]
fn an_input_or_a_second_output_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("s.toml");
    std::fs::write(&input, b"keep me").unwrap();
    let mut out = Outputs::new();
    out.inputs(&[&input]).unwrap();
    let e = out.declare(&input).unwrap_err();
    assert!(e.to_string().contains("is also an input"), "{e}");
    // The same file by another spelling, and through a hard link.
    let spelled = dir.path().join(".").join("s.toml");
    assert!(out.declare(&spelled).is_err());
    let hard = dir.path().join("hard.toml");
    std::fs::hard_link(&input, &hard).unwrap();
    assert!(out.declare(&hard).is_err());
    let a = dir.path().join("a.csv");
    out.declare(&a).unwrap();
    let e = out.declare(&dir.path().join("./a.csv")).unwrap_err();
    assert!(e.to_string().contains("two outputs"), "{e}");
    assert_eq!(std::fs::read(&input).unwrap(), b"keep me");
}

#[test]
fn a_missing_or_read_only_folder_is_found_at_declaration() {
    let dir = tempfile::tempdir().unwrap();
    let mut out = Outputs::new();
    let e = out
        .declare(&dir.path().join("no/such/folder/a.csv"))
        .unwrap_err();
    assert!(e.to_string().contains("cannot create a file"), "{e}");
    assert!(out.declare(dir.path()).is_err(), "a folder is not a file");
    assert_eq!(names(dir.path()), Vec::<String>::new(), "no probe is left");
}

#[test]
fn uncommitted_outputs_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.csv");
    {
        let mut out = Outputs::new();
        out.declare(&a).unwrap();
        out.put(&a, b"x").unwrap();
        assert_eq!(names(dir.path()).len(), 1, "one staged file");
    }
    assert_eq!(names(dir.path()), Vec::<String>::new());
}

/// Outputs get a new file's usual mode (0666 less the umask), the one `File::create`
/// gives, not a temporary file's 0600.
#[cfg(unix)]
#[test]
fn outputs_get_the_usual_mode() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let usual = dir.path().join("usual");
    std::fs::File::create(&usual).unwrap();
    let out = dir.path().join("out.csv");
    let mut outputs = Outputs::new();
    outputs.declare(&out).unwrap();
    outputs.put(&out, b"a\n").unwrap();
    outputs.commit().unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&out), mode(&usual));
}
