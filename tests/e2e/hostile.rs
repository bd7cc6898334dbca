//! What a hostile user found (issue 9): settings that asked for unbounded work, inputs
//! that gave wrong answers with exit 0, messages that did not help. Each is now refused
//! with the field named, bounded, or answered right.

use std::time::{Duration, Instant};

use crate::assert_code;
use crate::bad_input::{rejects, seed1_text};
use crate::util::{Dir, diffbot};

#[test]
fn settings_that_asked_for_unbounded_work_are_refused_by_range() {
    let base = seed1_text();
    let started = Instant::now();
    for (table, line, field) in [
        ("sim", "latency_periods = 4294967295", "sim.latency_periods"),
        ("sim", "posture_timeout = 1e7", "sim.posture_timeout"),
        ("sim", "posture_timeout = 1e300", "sim.posture_timeout"),
        ("sim", "rate_hz = 1e-9", "sim.rate_hz"),
        (
            "controller",
            "position_tolerance = 100",
            "controller.position_tolerance",
        ),
        ("robot", "omega_max = 1e9", "robot.omega_max"),
        ("robot", "wheel_separation = 100", "robot.wheel_separation"),
    ] {
        let text = if table == "robot" {
            base.replace("[robot]\n", &format!("[robot]\n{line}\n"))
        } else {
            format!("{base}\n[{table}]\n{line}\n")
        };
        rejects(&text, field, "must lie in");
    }
    for line in ["sample_spacing = 1e-9", "max_iterations = 1000000000000"] {
        let text = base
            .replace("max_iterations = 10000\n", "")
            .replace("[planner]\n", &format!("[planner]\n{line}\n"));
        let field = format!("planner.{}", line.split(' ').next().unwrap());
        rejects(&text, &field, "must lie in");
    }
    let huge = base.replace("width = 10.0", "width = 1e6");
    rejects(&huge, "room.width", "must lie in (0, 1000]");
    let radius = base.replacen("radius = 0.5", "radius = 1e308", 1);
    rejects(&radius, "obstacles[0].radius", "got 1e308");
    assert!(started.elapsed() < Duration::from_secs(60));
}

#[test]
fn headings_are_wrapped_on_input_and_absurd_ones_refused() {
    let text = seed1_text().replacen("theta = 0.0", "theta = 1e16", 1);
    rejects(&text, "start.theta", "must lie in [-1e6, 1e6]");
    // 1000 rad is 159 turns and 0.97 rad: the path starts at that heading and still ends
    // on the goal, inside the room.
    let dir = Dir::new();
    let text = seed1_text().replacen("theta = 0.0", "theta = 1000.0", 1);
    let s = dir.write("s.toml", &text);
    for planner in ["rrt", "lattice"] {
        let r = diffbot(
            &dir,
            &[&"plan", &s, &"-o", &"p.csv", &"--planner", &planner],
        );
        assert_code!(r, 0);
        let path = std::fs::read_to_string(dir.path("p.csv")).unwrap();
        let last: Vec<f64> = path
            .lines()
            .last()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        let miss = (last[1] - 9.0).hypot(last[2] - 9.0);
        assert!(miss < 1e-6, "{planner}: ends {miss} m from the goal");
        let first: Vec<f64> = path
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        assert!(
            (first[3] - model_wrap(1000.0)).abs() < 1e-9,
            "{planner}: {}",
            first[3]
        );
        for row in path.lines().skip(1) {
            let f: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
            assert!(
                (0.0..=10.0).contains(&f[1]) && (0.0..=10.0).contains(&f[2]),
                "{row}"
            );
        }
    }
}

/// 1000 rad wrapped into (−π, π].
fn model_wrap(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + std::f64::consts::TAU
    } else {
        w
    }
}

#[test]
fn a_start_at_a_cylinders_centre_is_inside_it() {
    let text = seed1_text().replacen("x = 1.0\ny = 1.0", "x = 4.0\ny = 4.0", 1);
    rejects(&text, "start", "inside a C-obstacle");
}

/// `diffbot plan` of `scenario` with `planner` and a one-second time limit.
fn plan_for_a_second(dir: &Dir, scenario: &std::path::Path, planner: &str) -> crate::util::Run {
    diffbot(
        dir,
        &[
            &"plan",
            &scenario,
            &"-o",
            &"p.csv",
            &"--planner",
            &planner,
            &"--time-limit",
            &"1",
        ],
    )
}

#[test]
fn the_time_limit_ends_a_search_that_cannot_succeed() {
    // A goal walled in by boxes, a budget of 10^8 iterations: only the clock ends it.
    let dir = Dir::new();
    let text = seed1_text().replace("max_iterations = 10000", "max_iterations = 100000000")
        + "\n[[obstacles]]\nkind = \"box\"\ncenter = [8.0, 6.5]\nsize = [4.0, 0.4]\n\
           \n[[obstacles]]\nkind = \"box\"\ncenter = [6.5, 8.25]\nsize = [0.4, 3.5]\n";
    let s = dir.write("walled.toml", &text);
    for planner in ["rrt-seed", "rrt", "rrt-star", "lattice"] {
        let started = Instant::now();
        let r = plan_for_a_second(&dir, &s, planner);
        assert_code!(r, 1);
        assert!(
            r.stderr.contains("time limit") || r.stderr.contains("no path"),
            "{planner}: {}",
            r.stderr
        );
        assert!(started.elapsed() < Duration::from_secs(20), "{planner}");
    }
    assert_eq!(dir.files(), ["walled.toml"]);
    let r = diffbot(
        &dir,
        &[&"plan", &s, &"-o", &"p.csv", &"--time-limit", &"1e9"],
    );
    assert_code!(r, 2);
}

#[test]
fn the_lattice_takes_its_budget_from_max_iterations() {
    let dir = Dir::new();
    let text = seed1_text().replace("max_iterations = 10000", "max_iterations = 20");
    let s = dir.write("s.toml", &text);
    let r = diffbot(
        &dir,
        &[&"plan", &s, &"-o", &"p.csv", &"--planner", &"lattice"],
    );
    assert_code!(r, 1);
    assert!(r.stderr.contains("no path found in 2"), "{}", r.stderr);
}

#[test]
fn toml_errors_name_the_line_and_the_key() {
    let text = seed1_text().replace("height = 10.0", "height = 10.0\nwidth = 3.0");
    rejects(
        &text,
        "(file)",
        "line 8, column 1, at `width`: duplicate key",
    );
}

#[test]
fn a_track_log_with_inf_is_refused_not_drawn_for_ever() {
    let dir = Dir::new();
    let s = dir.write("s.toml", &seed1_text());
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"o"]);
    assert_code!(r, 0);
    let track = std::fs::read_to_string(dir.path("o/seed-1.track.csv")).unwrap();
    let mut lines: Vec<String> = track.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = lines[5].split(',').map(str::to_string).collect();
    fields[9] = "inf".into();
    lines[5] = fields.join(",");
    std::fs::write(dir.path("o/seed-1.track.csv"), lines.join("\n") + "\n").unwrap();
    let started = Instant::now();
    let r = diffbot(&dir, &[&"plot", &s, &"o"]);
    assert_code!(r, 2);
    assert!(r.stderr.contains("not a finite number"), "{}", r.stderr);
    let r = diffbot(
        &dir,
        &[&"compare", &s, &"a=o/seed-1.track.csv", &"--out", &"c"],
    );
    assert_code!(r, 2);
    assert!(started.elapsed() < Duration::from_secs(20));
}

#[test]
fn a_huge_room_is_bounded_by_the_time_limit() {
    // 1000 m square: the lattice's heuristic grid alone has 16 million cells.
    let dir = Dir::new();
    let s = dir.write(
        "big.toml",
        "[room]\nwidth = 1000\nheight = 1000\n[start]\nx = 2\ny = 2\n[goal]\nx = 990\ny = 990\n\
         [[obstacles]]\nkind = \"cylinder\"\ncenter = [500, 500]\nradius = 20\n",
    );
    for planner in ["lattice", "rrt-seed"] {
        let started = Instant::now();
        let r = plan_for_a_second(&dir, &s, planner);
        assert!(r.code == 0 || r.code == 1, "{planner}: {}", r.stderr);
        assert!(
            started.elapsed() < Duration::from_secs(8),
            "{planner}: {:?}",
            started.elapsed()
        );
    }
}
