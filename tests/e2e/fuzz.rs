//! Mutation fuzzing of every input diffbot reads, on stable Rust: valid scenarios, path
//! files and track logs with a field replaced by a number at the edge of f64, a string,
//! random bytes, a huge count; lines deleted, doubled or cut. Whatever the input, diffbot
//! exits 0, 1 or 2 without a panic, writes nothing when it exits 2, and on 0 writes files
//! the conformance checker passes (when `DIFFBOT_CONFORMANCE_PYTHON` names a Python with
//! its packages, as `.ci/run` sets up).
//!
//! A short run is part of the tests; `cargo test -p cli --test e2e -- --ignored fuzz` runs
//! a long one. Each case is seeded, so a failure names the input that caused it.

use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::util::{Dir, diffbot, root, scenario};

const EDGES: [&str; 22] = [
    "0",
    "-0.0",
    "1e-300",
    "-1e-300",
    "5e-324",
    "1e300",
    "-1.7976931348623157e308",
    "1.7976931348623157e308",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "\"\"",
    "\"x\\u0000y\\nz\"",
    "[]",
    "[1e308, -1e308]",
    "{}",
    "true",
    "3",
    "-1",
];

/// `text` with one mutation chosen by `rng`.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let i = rng.random_range(0..lines.len());
    match rng.random_range(0..7) {
        // A value replaced by an edge case.
        0..=2 => {
            let edge = EDGES[rng.random_range(0..EDGES.len())];
            if let Some((key, _)) = lines[i].split_once('=') {
                lines[i] = format!("{key}= {edge}");
            } else if let Some(pos) = lines[i].find(',') {
                lines[i].replace_range(..pos, edge.trim_matches('"'));
            }
        }
        3 => {
            lines.remove(i);
        }
        4 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        5 => {
            let bytes: String = (0..rng.random_range(1..40))
                .map(|_| char::from(rng.random_range(1u8..128)))
                .collect();
            lines.insert(i, bytes);
        }
        _ => {
            let all = lines.join("\n");
            let mut cut = rng.random_range(0..all.len());
            while !all.is_char_boundary(cut) {
                cut -= 1;
            }
            return all[..cut].to_string();
        }
    }
    lines.join("\n") + "\n"
}

/// Files left in `dir` other than `keep`.
fn outputs(dir: &Dir, keep: &[&str]) -> Vec<String> {
    dir.files()
        .into_iter()
        .filter(|f| !keep.contains(&f.as_str()))
        .collect()
}

/// Runs the conformance checker on a run's files when it is available.
fn conforms(scenario: &Path, path: &Path, track: Option<(&Path, &Path)>) -> Result<(), String> {
    let Some(python) = std::env::var_os("DIFFBOT_CONFORMANCE_PYTHON") else {
        return Ok(());
    };
    let checker = root().join("../shared/conformance/validate.py");
    let mut cmd = std::process::Command::new(python);
    cmd.arg(&checker).arg(scenario).arg("--path").arg(path);
    if let Some((t, s)) = track {
        cmd.arg("--track").arg(t).arg("--summary").arg(s);
    }
    let out = cmd
        .output()
        .map_err(|e| format!("running the checker: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&out.stdout).into_owned())
    }
}

fn check_scenario_case(case: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(case);
    let base = ["seed-1", "seed-2"][rng.random_range(0..2)];
    let text = mutate(&std::fs::read_to_string(scenario(base)).unwrap(), &mut rng);
    let dir = Dir::new();
    let s = dir.write("s.toml", &text);
    let run = rng.random_bool(0.25);
    let r = if run {
        diffbot(&dir, &[&"run", &s, &"--out", &"o", &"--time-limit", &"5"])
    } else {
        diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv", &"--time-limit", &"5"])
    };
    let context = format!(
        "case {case}, {}:\n{text}\n--- stderr\n{}",
        if run { "run" } else { "plan" },
        r.stderr
    );
    assert!(matches!(r.code, 0..=2), "exit {}: {context}", r.code);
    assert!(!r.stderr.contains("panicked"), "{context}");
    match r.code {
        2 => assert!(
            outputs(&dir, &["s.toml"]).is_empty(),
            "output on exit 2: {context}"
        ),
        0 if run => {
            let stem = written_stem(&dir.path("o"));
            let at = |ext: &str| dir.path(&format!("o/{stem}.{ext}"));
            let result = conforms(
                &s,
                &at("path.csv"),
                Some((&at("track.csv"), &at("summary.json"))),
            );
            assert!(result.is_ok(), "{context}\n{}", result.unwrap_err());
        }
        0 => {
            let result = conforms(&s, &dir.path("p.csv"), None);
            assert!(result.is_ok(), "{context}\n{}", result.unwrap_err());
        }
        _ => {}
    }
}

/// The stem of the files `run` wrote in `dir` (the scenario name, cleaned).
fn written_stem(dir: &Path) -> String {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .find_map(|n| n.strip_suffix(".path.csv").map(str::to_string))
        .expect("run wrote a path file")
}

fn check_path_case(case: u64, valid: &str) {
    let mut rng = ChaCha8Rng::seed_from_u64(1_000_000 + case);
    let text = mutate(valid, &mut rng);
    let dir = Dir::new();
    dir.write("p.csv", &text);
    let r = diffbot(
        &dir,
        &[
            &"track",
            &scenario("seed-1"),
            &"p.csv",
            &"-o",
            &"t.csv",
            &"--summary",
            &"s.json",
        ],
    );
    let context = format!("path case {case}: {}", r.stderr);
    assert!(matches!(r.code, 0..=2), "exit {}: {context}", r.code);
    assert!(!r.stderr.contains("panicked"), "{context}");
    if r.code == 2 {
        assert!(
            outputs(&dir, &["p.csv"]).is_empty(),
            "output on exit 2: {context}"
        );
    }
}

fn check_track_case(case: u64, valid: &str) {
    let mut rng = ChaCha8Rng::seed_from_u64(2_000_000 + case);
    let text = mutate(valid, &mut rng);
    let dir = Dir::new();
    std::fs::create_dir_all(dir.path("o")).unwrap();
    std::fs::write(dir.path("o/seed-1.track.csv"), &text).unwrap();
    let r = diffbot(&dir, &[&"plot", &scenario("seed-1"), &"o"]);
    let context = format!("track case {case}: {}", r.stderr);
    assert!(matches!(r.code, 0 | 2), "exit {}: {context}", r.code);
    assert!(!r.stderr.contains("panicked"), "{context}");
    if r.code == 2 {
        let left = std::fs::read_dir(dir.path("o")).unwrap().count();
        assert_eq!(left, 1, "output on exit 2: {context}");
    }
}

/// A valid path file and track log of seed-1.
fn valid_files() -> (String, String) {
    let dir = Dir::new();
    let r = diffbot(&dir, &[&"run", &scenario("seed-1"), &"--out", &"o"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    (
        std::fs::read_to_string(dir.path("o/seed-1.path.csv")).unwrap(),
        std::fs::read_to_string(dir.path("o/seed-1.track.csv")).unwrap(),
    )
}

fn fuzz(scenarios: u64, paths: u64, tracks: u64) {
    for case in 0..scenarios {
        check_scenario_case(case);
    }
    let (path, track) = valid_files();
    for case in 0..paths {
        check_path_case(case, &path);
    }
    for case in 0..tracks {
        check_track_case(case, &track);
    }
}

#[test]
fn fuzz_briefly() {
    fuzz(40, 16, 8);
}

#[test]
#[ignore = "long: a few thousand cases"]
fn fuzz_long() {
    fuzz(2000, 400, 200);
}
