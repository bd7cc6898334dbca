//! diffbot destroys nothing and leaves no half results: devices, FIFOs, symlinks and
//! inputs survive; outputs are checked before any work; an interrupted run leaves none of
//! its files; unbounded requests are refused up front.

use std::time::{Duration, Instant};

use crate::assert_code;
use crate::util::{Dir, diffbot, scenario};

fn seed1() -> String {
    std::fs::read_to_string(scenario("seed-1")).unwrap()
}

#[test]
fn dev_null_stays_a_device_and_dash_is_stdout() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = Dir::new();
    let r = diffbot(&dir, &[&"plan", &scenario("seed-1"), &"-o", &"/dev/null"]);
    assert_code!(r, 0);
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    let r = diffbot(&dir, &[&"plan", &scenario("seed-1"), &"-o", &"-"]);
    assert_code!(r, 0);
    assert!(
        r.stdout.starts_with("t,x,y,theta,v,omega\n"),
        "{}",
        r.stdout
    );
    assert!(
        r.stderr.contains("path of"),
        "the summary line moves to stderr"
    );
    assert!(dir.files().is_empty());
}

#[test]
fn an_output_that_is_an_input_or_another_output_is_refused() {
    let dir = Dir::new();
    let s = dir.write("s.toml", &seed1());
    let r = diffbot(&dir, &[&"plan", &s, &"-o", &s]);
    assert_code!(r, 2);
    assert!(r.stderr.contains("is also an input"), "{}", r.stderr);
    assert_eq!(std::fs::read_to_string(&s).unwrap(), seed1());
    let r = diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv", &"--tree", &"./p.csv"]);
    assert_code!(r, 2);
    assert!(r.stderr.contains("two outputs"), "{}", r.stderr);
    assert_eq!(dir.files(), ["s.toml"]);
    assert_code!(diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv"]), 0);
    let path = std::fs::read_to_string(dir.path("p.csv")).unwrap();
    let r = diffbot(
        &dir,
        &[
            &"track",
            &s,
            &"p.csv",
            &"-o",
            &"p.csv",
            &"--summary",
            &"x.json",
        ],
    );
    assert_code!(r, 2);
    let r = diffbot(
        &dir,
        &[&"track", &s, &"p.csv", &"-o", &"x", &"--summary", &"x"],
    );
    assert_code!(r, 2);
    assert_eq!(std::fs::read_to_string(dir.path("p.csv")).unwrap(), path);
    assert_eq!(dir.files(), ["p.csv", "s.toml"]);
}

#[test]
fn an_unwritable_output_is_found_before_any_file_is_written() {
    let dir = Dir::new();
    let r = diffbot(
        &dir,
        &[
            &"plan",
            &scenario("seed-1"),
            &"-o",
            &"p.csv",
            &"--tree",
            &"missing/t.csv",
        ],
    );
    assert_code!(r, 2);
    assert!(r.stderr.contains("missing/t.csv"), "{}", r.stderr);
    assert!(dir.files().is_empty(), "{:?}", dir.files());
}

#[test]
fn a_symlinked_output_keeps_its_link() {
    let dir = Dir::new();
    let real = dir.write("real.csv", "old\n");
    std::os::unix::fs::symlink(&real, dir.path("link.csv")).unwrap();
    assert_code!(
        diffbot(&dir, &[&"plan", &scenario("seed-1"), &"-o", &"link.csv"]),
        0
    );
    let link = std::fs::symlink_metadata(dir.path("link.csv")).unwrap();
    assert!(link.file_type().is_symlink());
    assert!(std::fs::read_to_string(&real).unwrap().starts_with("t,x,y"));
}

#[test]
fn scenario_names_never_escape_the_output_folder() {
    let dir = Dir::new();
    std::fs::create_dir_all(dir.path("a/b")).unwrap();
    let text = seed1().replace("name = \"seed-1\"", "name = \"x/../../escaped\\nline\"");
    let s = dir.write("s.toml", &text);
    let r = diffbot(
        &dir,
        &[
            &"bench",
            &s,
            &"--planners",
            &"rrt",
            &"--seeds",
            &"1..2",
            &"--out",
            &"a/b",
        ],
    );
    assert_code!(r, 0);
    assert_eq!(dir.files(), ["a", "s.toml"], "nothing beside the folder");
    let inside: Vec<String> = std::fs::read_dir(dir.path("a/b"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        inside.iter().any(|n| n == "bench-x_.._.._escaped_line.log"),
        "{inside:?}"
    );
    assert!(
        !r.stdout.contains("escaped\nline"),
        "names are printed escaped"
    );
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"a/run"]);
    assert!(r.code == 0 || r.code == 1, "{}", r.stderr);
    assert!(dir.path("a/run/x_.._.._escaped_line.path.csv").exists());
    assert!(r.stdout.contains("escaped\\nline"), "{}", r.stdout);
}

#[test]
fn an_interrupted_run_leaves_none_of_its_files() {
    let dir = Dir::new();
    // A slow simulation: the plan is staged within a second, the tracking takes long.
    let text = seed1() + "\n[sim]\nbackend = \"dynamic\"\nphysics_hz = 100000.0\n";
    let s = dir.write("slow.toml", &text);
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_diffbot"))
        .current_dir(dir.0.path())
        .args([
            "run".as_ref(),
            s.as_os_str(),
            "--out".as_ref(),
            "out".as_ref(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run has staged its plan files, then interrupt it.
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(60) {
        let staged = std::fs::read_dir(dir.path("out"))
            .map(|d| d.count())
            .unwrap_or(0);
        if staged >= 3 {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let left: Vec<_> = std::fs::read_dir(dir.path("out"))
        .map(|d| d.map(|e| e.unwrap().file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn unbounded_requests_are_refused_up_front() {
    let dir = Dir::new();
    let s = scenario("seed-1");
    for (flag, value, says) in [
        ("--seeds", "0..18446744073709551615", "more than"),
        ("--seeds", "1..1000000000", "more than"),
        ("--jobs", "20000", "--jobs"),
        ("--budget-ms", "1e300", "--budget-ms"),
        ("--planners", "rrt,rrt", "twice"),
    ] {
        let started = Instant::now();
        let r = diffbot(&dir, &[&"bench", &s, &flag, &value, &"--out", &"b"]);
        assert_code!(r, 2);
        assert!(r.stderr.contains(says), "{flag} {value}: {}", r.stderr);
        assert!(started.elapsed() < Duration::from_secs(10));
        assert!(!r.stderr.contains("panicked"));
    }
    assert!(dir.files().is_empty(), "{:?}", dir.files());
    let started = Instant::now();
    let r = diffbot(&dir, &[&"plan", &"/dev/zero", &"-o", &"p.csv"]);
    assert_code!(r, 2);
    assert!(r.stderr.contains("/dev/zero"), "{}", r.stderr);
    assert!(started.elapsed() < Duration::from_secs(10));
}
