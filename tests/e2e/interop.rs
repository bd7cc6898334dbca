//! The files meant for other tools, opened by those tools: a `run --mcap` file decoded
//! channel by channel with `mcap` and `mcap-ros2-support`, and a `bench` log turned into
//! a database by OMPL's own `ompl_benchmark_statistics.py`, its `bench-runs.csv` read by
//! pandas. The clients come from the Python named by `DIFFBOT_INTEROP_PYTHON` (`.ci/run`
//! makes a venv with them and sets `DIFFBOT_INTEROP_REQUIRED`, so CI cannot skip them).

use std::path::Path;

use crate::util::{Dir, diffbot, root, scenario};

/// The Python with the clients, if there is one; a panic when CI requires it.
pub(crate) fn python() -> Option<std::ffi::OsString> {
    let found = std::env::var_os("DIFFBOT_INTEROP_PYTHON");
    if found.is_none() && std::env::var_os("DIFFBOT_INTEROP_REQUIRED").is_some() {
        panic!("DIFFBOT_INTEROP_REQUIRED is set but DIFFBOT_INTEROP_PYTHON is not");
    }
    found
}

/// Runs `tests/interop/SCRIPT` with `args`; its JSON report.
pub(crate) fn client(python: &std::ffi::OsStr, script: &str, args: &[&Path]) -> serde_json::Value {
    let out = std::process::Command::new(python)
        .arg(root().join("tests/interop").join(script))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{script}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_run_as_mcap_decodes_channel_by_channel_and_export_rebuilds_it() {
    let dir = Dir::new();
    let s = scenario("seed-1");
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"a", &"--mcap"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("/tf (tf2_msgs/msg/TFMessage)"),
        "{}",
        r.stdout
    );
    check_layout_topics(&r.stdout);
    let bag = dir.path("a/seed-1.mcap");
    let bytes = std::fs::read(&bag).unwrap();
    assert!(bytes.starts_with(b"\x89MCAP0\r\n"));
    // The same bytes again from the run's files, without the run's memory.
    std::fs::rename(&bag, dir.path("a/first.mcap")).unwrap();
    let r = diffbot(&dir, &[&"export", &s, &"a"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(std::fs::read(&bag).unwrap(), bytes);
    let rows = std::fs::read_to_string(dir.path("a/seed-1.track.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    let Some(python) = python() else {
        return;
    };
    let report = client(
        &python,
        "check_mcap.py",
        &[&bag, &dir.path("a/seed-1.track.csv")],
    );
    assert_eq!(report["/tf"]["messages"], rows);
    assert_eq!(report["/map"]["schema"], "nav_msgs/msg/OccupancyGrid");
}

/// A navigating run's scans travel as `sensor_msgs/LaserScan` and its walkers as
/// markers, from the run and, with its scans file, from `export` alike.
#[test]
fn a_navigating_runs_scans_are_laser_scans_in_the_run_file() {
    let dir = Dir::new();
    let walker =
        "\n[[walkers]]\nradius = 0.25\nspeed = 0.3\nwaypoints = [[8.5, 2.0], [8.5, 6.0]]\n";
    let text = std::fs::read_to_string(scenario("seed-2")).unwrap() + walker;
    let s = dir.write("walked.toml", &text);
    let args: [&dyn AsRef<std::ffi::OsStr>; 7] = [
        &"run",
        &s,
        &"--out",
        &"n",
        &"--navigate",
        &"--scans",
        &"--mcap",
    ];
    let r = diffbot(&dir, &args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("/scan (sensor_msgs/msg/LaserScan)"),
        "{}",
        r.stdout
    );
    let bag = dir.path("n/seed-2.mcap");
    let bytes = std::fs::read(&bag).unwrap();
    std::fs::remove_file(&bag).unwrap();
    let r = diffbot(&dir, &[&"export", &s, &"n"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(std::fs::read(&bag).unwrap(), bytes);
    let Some(python) = python() else {
        return;
    };
    let track = dir.path("n/seed-2.track.csv");
    let scans = dir.path("n/seed-2.scans.csv");
    let flag = Path::new("--scans");
    let report = client(&python, "check_mcap.py", &[&bag, &track, flag, &scans]);
    assert!(
        report["/scan"]["messages"].as_u64().unwrap() > 100,
        "{report}"
    );
}

#[test]
fn export_names_what_is_missing_or_broken() {
    let dir = Dir::new();
    let s = scenario("seed-1");
    std::fs::create_dir(dir.path("empty")).unwrap();
    let r = diffbot(&dir, &[&"export", &s, &"empty"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("seed-1.track.csv") && r.stderr.contains("missing"),
        "{}",
        r.stderr
    );
    std::fs::write(dir.path("empty/seed-1.track.csv"), "t,x\n0,1\n").unwrap();
    let r = diffbot(&dir, &[&"export", &s, &"empty"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("line 1") && r.stderr.contains("no column \"y\""),
        "{}",
        r.stderr
    );
    assert!(!dir.path("empty/seed-1.mcap").exists());
}

#[test]
fn ompls_own_script_reads_the_bench_log_and_pandas_the_runs() {
    let dir = Dir::new();
    // A name with a comma and a space: one field in the CSV all the same.
    let text = std::fs::read_to_string(scenario("seed-2"))
        .unwrap()
        .replace("name = \"seed-2\"", "name = \"room A, v2\"");
    assert!(text.contains("room A, v2"));
    let s = dir.write("room.toml", &text);
    let args: [&dyn AsRef<std::ffi::OsStr>; 9] = [
        &"bench",
        &s,
        &"--seeds",
        &"1..4",
        &"--planners",
        &"rrt,rrt-star,lattice",
        &"--out",
        &"b",
        &"--budget-ms=20",
    ];
    let r = diffbot(&dir, &args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let log = dir.path("b/bench-room_A__v2.log");
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.contains("lower_bound REAL = "), "{text}");
    let Some(python) = python() else {
        return;
    };
    let report = client(
        &python,
        "check_ompl.py",
        &[&log, &dir.path("b/bench-runs.csv"), &dir.path("b/bench.db")],
    );
    assert_eq!(report["scenarios"], serde_json::json!(["room A, v2"]));
    for p in ["rrt", "rrt-star", "lattice"] {
        assert_eq!(report["planners"][p]["runs"], 4, "{report}");
    }
    assert!(
        report["planners"]["rrt-star"]["progress samples"]
            .as_u64()
            .unwrap()
            >= 4
    );
}

#[test]
fn animate_writes_a_small_looping_gif_of_the_run() {
    let dir = Dir::new();
    let s = scenario("seed-2");
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"a"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = diffbot(&dir, &[&"animate", &s, &"a", &"--width", &"320"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let gif = std::fs::read(dir.path("a/seed-2.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
    assert_eq!(u16::from_le_bytes([gif[6], gif[7]]), 320);
    assert!(gif.windows(11).any(|w| w == b"NETSCAPE2.0"), "loops");
    // One image descriptor (0x2c after a graphic control block) per frame: the tree's
    // and the drive's.
    let frames = gif.windows(2).filter(|w| w == &[0x00, 0x2c]).count();
    assert!(frames >= 40, "{frames} frames");
    assert!(gif.len() < 1 << 20, "{} bytes", gif.len());
    let r = diffbot(&dir, &[&"animate", &s, &"a", &"--width", &"320"]);
    assert_eq!(r.code, 0);
    assert_eq!(std::fs::read(dir.path("a/seed-2.gif")).unwrap(), gif);
    std::fs::create_dir(dir.path("empty")).unwrap();
    let r = diffbot(&dir, &[&"animate", &s, &"empty"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("to animate"), "{}", r.stderr);
}

#[test]
fn every_command_lists_its_exit_codes_in_its_help() {
    let dir = Dir::new();
    for command in [
        "plan", "track", "run", "bench", "episodes", "plot", "compare", "export", "animate",
    ] {
        let r = diffbot(&dir, &[&command, &"--help"]);
        assert_eq!(r.code, 0, "{command}");
        assert!(
            r.stdout.contains("Exit codes:") && r.stdout.contains("  2    bad input"),
            "{command}: {}",
            r.stdout
        );
    }
    let r = diffbot(&dir, &[&"--version"]);
    assert!(r.stdout.starts_with("diffbot "), "{}", r.stdout);
}

/// The Foxglove layout in the repository names only topics a run file has (the run's
/// report `out`); its plotted fields are resolved on decoded messages by check_mcap.py.
fn check_layout_topics(out: &str) {
    let layout: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("foxglove/diffbot.json")).unwrap(),
    )
    .unwrap();
    let panels = layout["configById"].as_object().unwrap();
    let mut topics: Vec<String> = panels["3D!diffbot"]["topics"]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    for (_, p) in panels.iter().filter(|(id, _)| id.starts_with("Plot!")) {
        for path in p["paths"].as_array().unwrap() {
            let value = path["value"].as_str().unwrap();
            topics.push(value.split('.').next().unwrap().to_string());
        }
    }
    for t in topics {
        assert!(
            out.contains(&format!("\n  {t} (")),
            "{t} is not in the run file:\n{}",
            out
        );
    }
}
