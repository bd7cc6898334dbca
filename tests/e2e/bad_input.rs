use crate::assert_code;
use crate::util::{Dir, diffbot, root, scenario};

pub fn seed1_text() -> String {
    std::fs::read_to_string(scenario("seed-1")).unwrap()
}

/// Plans and runs with a broken scenario: exit 2, a message naming the file and the field,
/// and nothing written.
pub fn rejects(text: &str, field: &str, words: &str) {
    let dir = Dir::new();
    let file = dir.write("broken.toml", text);
    for args in [
        vec!["plan", "broken.toml", "-o", "out.path.csv"],
        vec!["run", "broken.toml", "--out", "outdir"],
    ] {
        let argv: Vec<&dyn AsRef<std::ffi::OsStr>> = args
            .iter()
            .map(|a| a as &dyn AsRef<std::ffi::OsStr>)
            .collect();
        let r = diffbot(&dir, &argv);
        assert_code!(r, 2);
        assert!(
            r.stderr.contains("broken.toml"),
            "names the file: {}",
            r.stderr
        );
        assert!(
            r.stderr.contains(field),
            "names the field {field}: {}",
            r.stderr
        );
        assert!(r.stderr.contains(words), "says {words:?}: {}", r.stderr);
        assert!(!r.stderr.contains("panicked"));
        assert_eq!(dir.files(), ["broken.toml"], "no output left behind");
    }
    drop(file);
}

#[test]
fn missing_field() {
    rejects(
        &seed1_text().replace("width = 10.0\n", ""),
        "room.width",
        "missing",
    );
    rejects(
        &seed1_text().replace("[goal]\nx = 9.0\n", "[goal]\n"),
        "goal.x",
        "missing",
    );
}

#[test]
fn negative_radius() {
    rejects(
        &seed1_text().replacen("radius = 0.5", "radius = -0.5", 1),
        "obstacles[0].radius",
        "must lie in (0, ",
    );
}

#[test]
fn nan_and_wrong_types() {
    rejects(
        &seed1_text().replacen("center = [6.3, 6.6]", "center = [nan, 6.6]", 1),
        "obstacles[1].center",
        "finite",
    );
    rejects(
        &seed1_text().replace("height = 10.0", "height = \"ten\""),
        "room.height",
        "expected a number",
    );
    rejects(
        &seed1_text().replace("size = [2.5, 1.0]", "size = [2.5, -1.0]"),
        "obstacles[2].size",
        "must lie in (0, ",
    );
    rejects(
        &seed1_text().replace("kind = \"box\"", "kind = \"pyramid\""),
        "obstacles[2].kind",
        "unknown obstacle kind",
    );
}

#[test]
fn unknown_field_and_bad_toml() {
    rejects(
        &seed1_text().replace("[start]\n", "[start]\nz = 3.0\n"),
        "start.z",
        "unknown field",
    );
    rejects(
        &seed1_text().replace("[room]", "[room"),
        "(file)",
        "not valid TOML",
    );
    rejects(
        &seed1_text().replace("seed = 1", "seed = -4"),
        "planner.seed",
        "at least 0",
    );
}

#[test]
fn start_inside_an_obstacle_or_outside_the_room() {
    let inside = seed1_text().replacen("x = 1.0\ny = 1.0", "x = 4.0\ny = 4.6", 1);
    rejects(&inside, "start", "inside a C-obstacle");
    let outside = seed1_text().replacen("x = 9.0\ny = 9.0", "x = 12.0\ny = 9.0", 1);
    rejects(&outside, "goal", "outside");
    let at_wall = seed1_text().replacen("x = 9.0\ny = 9.0", "x = 9.9\ny = 9.0", 1);
    rejects(&at_wall, "goal", "a wall");
}

#[test]
fn non_convex_polygon() {
    let text = format!(
        "{}\n[[obstacles]]\nkind = \"polygon\"\nvertices = [[2.0, 6.0], [4.0, 7.0], [2.0, 8.0], [3.0, 7.0]]\n",
        seed1_text().replace("[planner]\nmax_iterations = 10000\nseed = 1\n", "")
    );
    rejects(&text, "obstacles[3].vertices", "not convex");
}

#[test]
fn unreachable_goal_is_exit_1_without_a_path_file() {
    // The goal boxed in by two walls: RRT exhausts its budget.
    let text = format!(
        "{}\n[[obstacles]]\nkind = \"box\"\ncenter = [8.0, 6.0]\nsize = [4.0, 0.4]\n\n[[obstacles]]\nkind = \"box\"\ncenter = [6.2, 8.0]\nsize = [0.4, 4.0]\n\n[planner]\nmax_iterations = 2000\n",
        seed1_text().replace("[planner]\nmax_iterations = 10000\nseed = 1\n", "")
    );
    let dir = Dir::new();
    dir.write("walled.toml", &text);
    let r = diffbot(&dir, &[&"plan", &"walled.toml", &"-o", &"p.csv"]);
    assert_code!(r, 1);
    assert!(
        r.stderr.contains("no path found in 2000 iterations"),
        "{}",
        r.stderr
    );
    let r = diffbot(&dir, &[&"run", &"walled.toml", &"--out", &"o"]);
    assert_code!(r, 1);
    assert_eq!(dir.files(), ["walled.toml"]);
}

fn planned(dir: &Dir) -> String {
    let r = diffbot(
        dir,
        &[&"plan", &scenario("seed-2"), &"-o", &"good.path.csv"],
    );
    assert_code!(r, 0);
    std::fs::read_to_string(dir.path("good.path.csv")).unwrap()
}

/// Tracks a broken path file: exit 2, message naming it and the problem, nothing written.
fn rejects_path(dir: &Dir, text: &str, words: &str) {
    dir.write("bad.path.csv", text);
    let r = diffbot(
        dir,
        &[
            &"track",
            &scenario("seed-2"),
            &"bad.path.csv",
            &"-o",
            &"t.csv",
            &"--summary",
            &"s.json",
        ],
    );
    assert_code!(r, 2);
    assert!(r.stderr.contains("bad.path.csv"), "{}", r.stderr);
    assert!(r.stderr.contains(words), "says {words:?}: {}", r.stderr);
    assert!(!dir.path("t.csv").exists() && !dir.path("s.json").exists());
}

#[test]
fn broken_path_files() {
    let dir = Dir::new();
    let good = planned(&dir);
    let cut = &good[..good.len() / 2];
    let cut = &cut[..cut.rfind(',').unwrap()];
    rejects_path(&dir, cut, "truncated");
    let lines: Vec<&str> = good.lines().collect();
    let mut swapped = lines.clone();
    swapped.swap(5, 6);
    rejects_path(&dir, &(swapped.join("\n") + "\n"), "does not come after");
    rejects_path(&dir, &good.replacen("t,x,y", "time,x,y", 1), "header");
    rejects_path(&dir, "", "empty");
    // A path from the other scenario does not start... it does (same start); shift it instead.
    let shifted: String = good
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return format!("{l}\n");
            }
            let f: Vec<&str> = l.split(',').collect();
            let x: f64 = f[1].parse::<f64>().unwrap() + 0.5;
            format!("{},{},{}\n", f[0], x, f[2..].join(","))
        })
        .collect();
    rejects_path(&dir, &shifted, "scenario's start");
    // Rows whose (v, ω) do not carry them to the next row.
    // Halve one row's speed: it no longer reaches the next row.
    let fast: String = good
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i != 10 {
                return format!("{l}\n");
            }
            let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
            f[4] = (f[4].parse::<f64>().unwrap() / 2.0).to_string();
            format!("{}\n", f.join(","))
        })
        .collect();
    assert_ne!(fast, good);
    rejects_path(&dir, &fast, "not a unicycle path");
}

#[test]
fn missing_files_and_bad_arguments() {
    let dir = Dir::new();
    let r = diffbot(&dir, &[&"plan", &"nope.toml", &"-o", &"p.csv"]);
    assert_code!(r, 2);
    assert!(
        r.stderr.contains("nope.toml") && r.stderr.contains("cannot read"),
        "{}",
        r.stderr
    );
    let r = diffbot(&dir, &[&"plan"]);
    assert_code!(r, 2);
    let r = diffbot(
        &dir,
        &[
            &"track",
            &scenario("seed-1"),
            &root().join("missing.csv"),
            &"-o",
            &"t.csv",
            &"--summary",
            &"s.json",
        ],
    );
    assert_code!(r, 2);
    assert_eq!(dir.files(), Vec::<String>::new());
}

#[test]
fn bad_controller_and_simulator_settings() {
    let base = seed1_text();
    rejects(
        &format!("{base}\n[controller]\nio_k1 = 0.0\n"),
        "controller.io_k1",
        "must lie in (0, ",
    );
    rejects(
        &format!("{base}\n[controller]\nb = 0.1\nb_min = 0.02\n"),
        "controller.b",
        "not both",
    );
    rejects(
        &format!("{base}\n[sim]\nrate_hz = 1e9\n"),
        "sim.rate_hz",
        "must lie in [1, 10000]",
    );
    rejects(
        &format!("{base}\n[sim]\nwarp = 9\n"),
        "sim.warp",
        "unknown field",
    );
    rejects(
        &base.replace("inflation = 0.3", "inflation = 0.1"),
        "robot.inflation",
        "smaller than the footprint",
    );
    rejects(
        &base.replace("preset = \"turtlebot3-waffle\"", "preset = \"roomba\""),
        "robot.preset",
        "unknown preset",
    );
}
