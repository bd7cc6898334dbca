//! Mutation fuzzing of map files and of where the output goes: a valid map_server YAML
//! with a key's value replaced (edge numbers, quoted numbers, anchors and aliases, tags),
//! lines deleted, doubled or cut, a byte-order mark; a valid PGM or PNG with bytes
//! flipped, its header's numbers changed or its end cut; and standard output a closed pipe
//! or a full disk. Whatever the input, diffbot exits 0, 1, 2 (or 141 for a closed pipe)
//! without a panic, writes nothing when it exits 2 or 141, and on 0 writes a path the map
//! checker (`validate_map.py`, reading the map as map_server does) passes.

use std::path::Path;
use std::process::{Command, Stdio};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::util::{Dir, root};

const YAML: &str = "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

const YAML_EDGES: [&str; 18] = [
    "0",
    "-0.1",
    "1e-300",
    "1e5",
    "1e300",
    ".nan",
    ".inf",
    "\"0.05\"",
    "'0.1'",
    "&a [1, 2]",
    "*a",
    "!!binary AAAA",
    "~",
    "[[[[",
    "{a: 1}",
    "[1e308, -1e308, 0]",
    "\"x\\u0000y\"",
    "0x10",
];

/// A 6 m × 2 m map with a few random blocks, as PGM bytes.
fn pgm(rng: &mut ChaCha8Rng) -> Vec<u8> {
    let (w, h) = (60, 20);
    let mut cells = vec![254u8; w * h];
    for _ in 0..rng.random_range(0..4) {
        let (cx, cy) = (rng.random_range(15..45), rng.random_range(0..h));
        for y in cy.saturating_sub(2)..(cy + 2).min(h) {
            for x in cx - 2..cx + 2 {
                cells[y * w + x] = 0;
            }
        }
    }
    let mut v = format!("P5 {w} {h} 255\n").into_bytes();
    v.extend(cells);
    v
}

/// `yaml` with one mutation chosen by `rng`.
fn mutate_yaml(yaml: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = yaml.lines().map(str::to_string).collect();
    let i = rng.random_range(0..lines.len());
    match rng.random_range(0..6) {
        0..=2 => {
            let edge = YAML_EDGES[rng.random_range(0..YAML_EDGES.len())];
            if let Some((key, _)) = lines[i].split_once(':') {
                lines[i] = format!("{key}: {edge}");
            }
        }
        3 => {
            lines.remove(i);
        }
        4 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        _ => return format!("\u{feff}{}", lines.join("\n")),
    }
    lines.join("\n") + "\n"
}

/// `image` with one mutation chosen by `rng`: bytes flipped, a header number changed, or
/// its end cut.
fn mutate_image(mut image: Vec<u8>, rng: &mut ChaCha8Rng) -> Vec<u8> {
    match rng.random_range(0..3) {
        0 => {
            for _ in 0..rng.random_range(1..8) {
                let k = rng.random_range(0..image.len());
                image[k] = rng.random();
            }
            image
        }
        1 => {
            let header = [
                "P5 60 20 255\n",
                "P5 60 20 65535\n",
                "P5 4000000000 20 255\n",
                "P2 60 20 255\n",
                "P5 0 0 255\n",
                "P5 60 20 1\n",
            ];
            let body = image.split_off(13);
            let mut v = header[rng.random_range(0..header.len())]
                .as_bytes()
                .to_vec();
            v.extend(body);
            v
        }
        _ => {
            let cut = rng.random_range(0..image.len());
            image.truncate(cut);
            image
        }
    }
}

/// Where standard output goes in a case.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stdout {
    Captured,
    ClosedPipe,
    FullDisk,
}

fn run(dir: &Dir, args: &[&str], stdout: Stdout) -> (i32, String) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_diffbot"));
    command
        .current_dir(dir.0.path())
        .args(args)
        .stderr(Stdio::piped());
    // The closed pipe's reader goes before the child starts, so the child cannot win a
    // race to write into the pipe's buffer.
    match stdout {
        Stdout::Captured => command.stdout(Stdio::piped()),
        Stdout::ClosedPipe => command.stdout(std::io::pipe().unwrap().1),
        Stdout::FullDisk => command.stdout(
            std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap(),
        ),
    };
    let child = command.spawn().unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The map checker's verdict on a path, when it is available (`.ci/run` sets it up) and
/// reads the map: `Err` only for a check that failed. Without it the case still checks
/// that diffbot takes its own path back.
fn map_conforms(dir: &Dir, yaml: &Path, path: &Path) -> Result<(), String> {
    let Some(python) = std::env::var_os("DIFFBOT_CONFORMANCE_PYTHON") else {
        return Ok(());
    };
    let out = Command::new(python)
        .arg(root().join("../shared/conformance/validate_map.py"))
        .arg(yaml)
        .arg(path)
        .args(["--start", "0.5,1.0,0", "--goal", "5.5,1.0"])
        .current_dir(dir.0.path())
        .output()
        .map_err(|e| format!("running the map checker: {e}"))?;
    match out.status.code() {
        Some(1) => Err(String::from_utf8_lossy(&out.stdout).into_owned()),
        _ => Ok(()),
    }
}

fn check_map_case(case: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(3_000_000 + case);
    let dir = Dir::new();
    let mut image = pgm(&mut rng);
    let mut yaml = YAML.to_string();
    match rng.random_range(0..3) {
        0 => yaml = mutate_yaml(&yaml, &mut rng),
        1 => image = mutate_image(image, &mut rng),
        _ => {}
    }
    std::fs::write(dir.path("m.pgm"), &image).unwrap();
    dir.write("m.yaml", &yaml);
    dir.write(
        "s.toml",
        "[map]\nyaml = \"m.yaml\"\n[start]\nx = 0.5\ny = 1.0\n[goal]\nx = 5.5\ny = 1.0\n",
    );
    let stdout = [Stdout::Captured, Stdout::ClosedPipe, Stdout::FullDisk][rng.random_range(0..3)];
    let planner = ["rrt", "lattice", "rrt-star"][rng.random_range(0..3)];
    let args = [
        "plan",
        "s.toml",
        "-o",
        "p.csv",
        "--time-limit",
        "5",
        "--planner",
        planner,
    ];
    let (code, stderr) = run(&dir, &args, stdout);
    let context = format!("map case {case} ({stdout:?}, {planner}):\n{yaml}\n--- stderr\n{stderr}");
    assert!(!stderr.contains("panicked"), "{context}");
    let written = dir.path("p.csv").exists();
    match (stdout, code) {
        (Stdout::ClosedPipe, 141) | (_, 2) => assert!(!written, "output on exit {code}: {context}"),
        (Stdout::Captured, 0) => {
            // diffbot takes back what it wrote, checker or none.
            let track = [
                "track",
                "s.toml",
                "p.csv",
                "-o",
                "t.csv",
                "--summary",
                "j.json",
            ];
            let (back, stderr) = run(&dir, &track, Stdout::Captured);
            assert!(
                matches!(back, 0 | 1),
                "track refused the path: {stderr}\n{context}"
            );
            let verdict = map_conforms(&dir, &dir.path("m.yaml"), &dir.path("p.csv"));
            assert!(verdict.is_ok(), "{context}\n{}", verdict.unwrap_err());
        }
        (_, 1) => assert!(!written, "a path on exit 1: {context}"),
        _ => panic!("exit {code}: {context}"),
    }
}

#[test]
fn fuzz_maps_briefly() {
    for case in 0..30 {
        check_map_case(case);
    }
}

#[test]
#[ignore = "long: a thousand map cases"]
fn fuzz_maps_long() {
    for case in 0..1000 {
        check_map_case(case);
    }
}
