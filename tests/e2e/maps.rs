//! The binary on occupancy-grid maps: a run on each shared map on both backends reaches
//! its goal without contact, its path passes the independent map checker (when
//! `DIFFBOT_CONFORMANCE_PYTHON` is set), every malformed map is exit 2 naming the file and
//! the key with nothing written, a walled-off goal is exit 1, and `bench --pairs` runs.

use std::path::Path;

use crate::assert_code;
use crate::util::{Dir, MAP_YAML, diffbot, json, map_pgm, root};

fn map_scenario(name: &str) -> std::path::PathBuf {
    root().join("scenarios/maps").join(format!("{name}.toml"))
}

/// Runs `validate_map.py` on a path file, when a checker Python is configured.
fn map_checker(yaml: &Path, path: &Path, start: [f64; 3], goal: [f64; 2]) {
    let Some(python) = std::env::var_os("DIFFBOT_CONFORMANCE_PYTHON") else {
        return;
    };
    let out = std::process::Command::new(python)
        .arg(root().join("../shared/conformance/validate_map.py"))
        .arg(yaml)
        .arg(path)
        .arg(format!("--start={},{},{}", start[0], start[1], start[2]))
        .arg(format!("--goal={},{}", goal[0], goal[1]))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn runs_on_the_shared_maps_reach_their_goals_on_both_backends() {
    for (name, yaml, start, goal, backends) in [
        (
            "turtlebot3-world",
            "turtlebot3_world",
            [-2.0, -0.5, 0.0],
            [1.8, 1.0],
            &["kinematic", "dynamic"][..],
        ),
        (
            "depot",
            "depot",
            [2.225, 2.575, 1.57],
            [16.125, 11.825],
            &["kinematic", "dynamic"][..],
        ),
        (
            "nav2-100by100",
            "100by100_10",
            [79.475, 29.575, -0.57],
            [54.475, 62.925],
            &["kinematic"][..],
        ),
    ] {
        for backend in backends {
            let dir = Dir::new();
            let r = diffbot(
                &dir,
                &[
                    &"run",
                    &map_scenario(name),
                    &"--out",
                    &".",
                    &"--sim",
                    backend,
                ],
            );
            assert_code!(r, 0);
            let s = json(&dir, &format!("{name}.summary.json"));
            assert_eq!(s["reached"], true, "{name} {backend}");
            assert_eq!(s["collided"], false, "{name} {backend}");
            assert!(s["min_clearance"].as_f64().unwrap() > 0.0);
            for figure in ["1-scenario", "2-tree", "4-trajectory"] {
                assert!(dir.path(&format!("{name}.{figure}.png")).exists());
            }
            map_checker(
                &root().join(format!("maps/{yaml}.yaml")),
                &dir.path(&format!("{name}.path.csv")),
                start,
                goal,
            );
        }
    }
}

/// A map scenario in `dir` whose YAML text is `yaml` and whose image is `image`.
fn write_map(dir: &Dir, yaml: &str, image: &[u8]) -> std::path::PathBuf {
    std::fs::write(dir.path("m.pgm"), image).unwrap();
    dir.write("m.yaml", yaml);
    dir.write(
        "s.toml",
        "[map]\nyaml = \"m.yaml\"\n[start]\nx = 0.5\ny = 0.5\n[goal]\nx = 4.5\ny = 0.5\n",
    )
}

#[test]
fn malformed_maps_are_bad_input_naming_the_file_and_key() {
    for (yaml, image, file, key) in [
        (
            MAP_YAML.replace("0.1", "-0.1"),
            map_pgm(false),
            "m.yaml",
            "resolution",
        ),
        (
            MAP_YAML.replace("0.65", "0.1"),
            map_pgm(false),
            "m.yaml",
            "free_thresh",
        ),
        (
            MAP_YAML.replace("m.pgm", "gone.pgm"),
            map_pgm(false),
            "m.yaml",
            "image",
        ),
        (
            MAP_YAML.replace("0.0, 0.0, 0.0", "0.0, 0.0, 1.0"),
            map_pgm(false),
            "m.yaml",
            "origin",
        ),
        (
            MAP_YAML.to_string(),
            b"P5 50 10 255\n\x00".to_vec(),
            "m.pgm",
            "pixels",
        ),
        (MAP_YAML.to_string(), b"GIF89a".to_vec(), "m.pgm", "header"),
        ("image: [".to_string(), map_pgm(false), "m.yaml", "(file)"),
    ] {
        let dir = Dir::new();
        let s = write_map(&dir, &yaml, &image);
        let before = dir.files();
        let r = diffbot(&dir, &[&"run", &s, &"--out", &"out"]);
        assert_code!(r, 2);
        assert!(
            r.stderr.contains(file) && r.stderr.contains(&format!(": {key}: ")),
            "{yaml}: {}",
            r.stderr
        );
        assert_eq!(dir.files(), before, "nothing written");
    }
}

#[test]
fn a_walled_off_goal_on_a_map_is_no_path_at_once() {
    let dir = Dir::new();
    let s = write_map(&dir, MAP_YAML, &map_pgm(true));
    for planner in ["rrt-seed", "rrt", "rrt-star", "lattice"] {
        let started = std::time::Instant::now();
        let r = diffbot(
            &dir,
            &[&"plan", &s, &"-o", &"p.csv", &"--planner", &planner],
        );
        assert_code!(r, 1);
        assert!(
            r.stderr.contains("different connected parts"),
            "{}",
            r.stderr
        );
        assert!(started.elapsed().as_secs_f64() < 5.0);
    }
    assert!(!dir.path("p.csv").exists());
}

#[test]
fn room_and_map_together_are_refused() {
    let dir = Dir::new();
    let s = write_map(&dir, MAP_YAML, &map_pgm(false));
    let text = std::fs::read_to_string(&s).unwrap() + "[room]\nwidth = 5.0\nheight = 1.0\n";
    std::fs::write(&s, text).unwrap();
    let r = diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv"]);
    assert_code!(r, 2);
    assert!(r.stderr.contains("room"), "{}", r.stderr);
}

#[test]
fn bench_draws_nav2_pairs_on_a_map() {
    let dir = Dir::new();
    let r = diffbot(
        &dir,
        &[
            &"bench",
            &map_scenario("turtlebot3-world"),
            &"--pairs",
            &"4",
            &"--planners",
            &"rrt,lattice",
            &"--out",
            &"b",
        ],
    );
    assert_code!(r, 0);
    let runs = std::fs::read_to_string(dir.path("b/bench-runs.csv")).unwrap();
    let lines: Vec<&str> = runs.lines().collect();
    assert_eq!(lines.len(), 1 + 2 * 4, "{runs}");
    assert!(
        lines[0].contains(",pair,start_x,start_y,start_theta,goal_x,goal_y,goal_theta,"),
        "{}",
        lines[0]
    );
    for l in &lines[1..] {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f[3], "true", "{l}");
        let gap: f64 = f[8].parse().unwrap();
        assert!(gap >= 1.0, "a path shorter than its lower bound: {l}");
        let (sx, sy, gx, gy): (f64, f64, f64, f64) = (
            f[12].parse().unwrap(),
            f[13].parse().unwrap(),
            f[15].parse().unwrap(),
            f[16].parse().unwrap(),
        );
        assert!((sx - gx).hypot(sy - gy) >= 3.0);
    }
    assert!(r.stdout.contains("map load"), "{}", r.stdout);
    let log = std::fs::read_to_string(dir.path("b/bench-turtlebot3-world.log")).unwrap();
    assert!(log.contains("\n4 runs per planner\n"), "{log}");
}
