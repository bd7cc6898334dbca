//! The world is not the map: obstacles the planner was not told of (`known = false`),
//! and the lidar-driven collision monitor that stops the robot short of them.

use crate::assert_code;
use crate::util::{Dir, diffbot, json};

#[test]
fn an_obstacle_the_planner_was_not_told_of_stops_the_robot_not_hits_it() {
    let dir = Dir::new();
    let base = std::fs::read_to_string(crate::util::scenario("seed-1")).unwrap();
    let hidden =
        "\n[[obstacles]]\nkind = \"cylinder\"\ncenter = [3.7, 5.0]\nradius = 0.3\nknown = false\n";
    for (monitor, code) in [("false", 1), ("true", 1)] {
        let text = format!("{base}{hidden}\n[sim]\nmonitor = {monitor}\n");
        let s = dir.write("h.toml", &text);
        let out = format!("out-{monitor}");
        let r = diffbot(&dir, &[&"run", &s, &"--out", &out]);
        assert_code!(r, code);
        let sum = json(&dir, &format!("{out}/seed-1.summary.json"));
        if monitor == "true" {
            assert_eq!(sum["collided"], false, "{}", r.stderr);
            assert!(sum["monitor"]["stops"].as_u64().unwrap() >= 1);
            assert!(
                r.stderr.contains("collision monitor saw near"),
                "{}",
                r.stderr
            );
        } else {
            // Blind, the robot drives into what it was not told of.
            assert_eq!(sum["collided"], true);
            assert!(sum.get("monitor").is_none());
        }
    }
    // A start inside an unknown obstacle is bad input, as any other.
    let text = format!(
        "{base}\n[[obstacles]]\nkind = \"cylinder\"\ncenter = [1.0, 1.0]\nradius = 0.2\nknown = false\n"
    );
    let s = dir.write("h2.toml", &text);
    let r = diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv"]);
    assert_code!(r, 2);
    assert!(r.stderr.contains("known = false"), "{}", r.stderr);
}

#[test]
fn a_walker_crossing_the_path_is_waited_for_not_run_into() {
    let dir = Dir::new();
    let base = std::fs::read_to_string(crate::util::scenario("seed-1")).unwrap();
    // Across seed-1's path where the robot passes at about 21 s.
    let walker =
        "\n[[walkers]]\nradius = 0.25\nspeed = 0.45\nwaypoints = [[5.38, 3.92], [2.02, 6.08]]\n";
    for monitor in ["false", "true"] {
        let text = format!("{base}{walker}\n[sim]\nmonitor = {monitor}\n");
        let s = dir.write("w.toml", &text);
        let out = format!("out-{monitor}");
        let r = diffbot(&dir, &[&"run", &s, &"--out", &out]);
        let sum = json(&dir, &format!("{out}/seed-1.summary.json"));
        if monitor == "true" {
            assert_code!(r, 0);
            assert_eq!(sum["walkers"]["hit_while_moving"], 0);
            assert_eq!(sum["reached"], true);
        } else {
            assert_code!(r, 1);
            assert_eq!(sum["walkers"]["hit_while_moving"], 1);
            assert_eq!(sum["collided"], true);
        }
    }
}

#[test]
fn a_walker_that_cannot_walk_is_bad_input_named_to_the_field() {
    let dir = Dir::new();
    let base = std::fs::read_to_string(crate::util::scenario("seed-1")).unwrap();
    for (walker, field) in [
        (
            "radius = 0.25\nspeed = 0.5\nwaypoints = []\n",
            "walkers[0].waypoints",
        ),
        (
            "radius = -1.0\nwaypoints = [[1.0, 2.0]]\n",
            "walkers[0].radius",
        ),
        (
            "radius = 0.2\nspeed = 9.0\nwaypoints = [[1.0, 2.0]]\n",
            "walkers[0].speed",
        ),
        (
            "radius = 0.2\nwaypoints = [[1.0, \"x\"]]\n",
            "walkers[0].waypoints[0]",
        ),
        (
            "radius = 0.2\nwaypoints = [[1.0, 2.0]]\nwings = 2\n",
            "walkers[0]",
        ),
    ] {
        let s = dir.write("w.toml", &format!("{base}\n[[walkers]]\n{walker}"));
        let r = diffbot(&dir, &[&"run", &s, &"--out", &"out"]);
        assert_code!(r, 2);
        assert!(r.stderr.contains(field), "{walker}: {}", r.stderr);
        assert!(!dir.path("out").exists());
    }
}

/// seed-1 with a cylinder the map does not show across the planned path.
fn with_hidden_cylinder(dir: &Dir) -> std::path::PathBuf {
    let base = std::fs::read_to_string(crate::util::scenario("seed-1")).unwrap();
    let hidden =
        "\n[[obstacles]]\nkind = \"cylinder\"\ncenter = [3.7, 5.0]\nradius = 0.3\nknown = false\n";
    dir.write("n.toml", &format!("{base}{hidden}"))
}

#[test]
fn navigating_the_robot_replans_around_what_the_map_does_not_show() {
    let dir = Dir::new();
    let s = with_hidden_cylinder(&dir);
    let r = diffbot(
        &dir,
        &[&"run", &s, &"--out", &"a", &"--navigate", &"--scans"],
    );
    assert_code!(r, 0);
    assert!(r.stdout.contains("replans"), "{}", r.stdout);
    let sum = json(&dir, "a/seed-1.summary.json");
    assert_eq!(sum["reached"], true);
    assert_eq!(sum["collided"], false);
    let replans = sum["navigation"]["replans"].as_array().unwrap();
    assert!(!replans.is_empty());
    for p in replans {
        assert!(p["length"].as_f64().unwrap() > 0.0);
        assert_eq!(p["reason"], "path blocked");
    }
    // The robot kept clear of the cylinder it was never told of.
    assert!(
        sum["min_clearance_unknown"].as_f64().unwrap() > 0.05,
        "{sum}"
    );
    let track = std::fs::read_to_string(dir.path("a/seed-1.track.csv")).unwrap();
    let header = track.lines().next().unwrap();
    assert!(
        header.ends_with(",clearance,activity,monitor_scale"),
        "{header}"
    );
    let replanned = track.lines().filter(|l| l.contains(",replan,")).count();
    assert_eq!(replanned, replans.len());
    assert!(dir.path("a/seed-1.4-trajectory.svg").exists());
    check_scans(
        &std::fs::read_to_string(dir.path("a/seed-1.scans.csv")).unwrap(),
        &sum,
    );
    // The same inputs and seed give the same bytes.
    let again = diffbot(
        &dir,
        &[&"run", &s, &"--out", &"b", &"--navigate", &"--scans"],
    );
    assert_code!(again, 0);
    for f in ["track.csv", "summary.json", "scans.csv"] {
        let read = |d: &str| std::fs::read(dir.path(&format!("{d}/seed-1.{f}"))).unwrap();
        assert_eq!(read("a"), read("b"), "{f}");
    }
}

/// The scans file: the LDS-01's 360 ranges 5 times a second over the run, REP 117's
/// values as numpy reads them, and the hidden cylinder among the returns.
fn check_scans(text: &str, summary: &serde_json::Value) {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..6],
        ["t", "x", "y", "theta", "angle_min", "angle_increment"]
    );
    assert_eq!(header.len(), 6 + 360);
    assert_eq!(header[6 + 359], "range_359");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    let duration = summary["duration"].as_f64().unwrap();
    assert!(
        (rows.len() as f64 - duration * 5.0).abs() <= 2.0,
        "{} scans in {duration} s",
        rows.len()
    );
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 6 + 360);
        assert!(
            (r[0] - k as f64 * 0.2).abs() < 0.026,
            "scan {k} at {}",
            r[0]
        );
    }
    // Some beam met the cylinder at (3.7, 5.0), radius 0.3.
    let hit = rows.iter().any(|r| {
        r[6..].iter().enumerate().any(|(k, range)| {
            let a = r[3] + r[4] + k as f64 * r[5];
            let (x, y) = (r[1] + range * a.cos(), r[2] + range * a.sin());
            range.is_finite() && ((x - 3.7).hypot(y - 5.0) - 0.3).abs() < 0.05
        })
    });
    assert!(hit, "no scan saw the hidden cylinder");
}

#[test]
fn scans_need_a_lidar_and_track_navigates_too() {
    let dir = Dir::new();
    let s = with_hidden_cylinder(&dir);
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"o", &"--scans"]);
    assert_code!(r, 2);
    assert!(
        r.stderr.contains("--scans") && r.stderr.contains("no lidar"),
        "{}",
        r.stderr
    );
    assert!(!dir.path("o").exists());
    // Planning does not drive: it takes no --navigate.
    let r = diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv", &"--navigate"]);
    assert_code!(r, 2);
    assert!(!dir.path("p.csv").exists());
    let r = diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv"]);
    assert_code!(r, 0);
    let args: [&dyn AsRef<std::ffi::OsStr>; 10] = [
        &"track",
        &s,
        &"p.csv",
        &"-o",
        &"t.csv",
        &"--summary",
        &"s.json",
        &"--navigate",
        &"--scans",
        &"scans.csv",
    ];
    let r = diffbot(&dir, &args);
    assert_code!(r, 0);
    let sum = json(&dir, "s.json");
    assert!(!sum["navigation"]["replans"].as_array().unwrap().is_empty());
    check_scans(
        &std::fs::read_to_string(dir.path("scans.csv")).unwrap(),
        &sum,
    );
}

#[test]
fn navigating_the_seed_scenarios_with_nothing_unknown_replans_nothing() {
    for name in ["seed-1", "seed-2"] {
        let dir = Dir::new();
        let s = crate::util::scenario(name);
        let r = diffbot(&dir, &[&"run", &s, &"--out", &"o", &"--navigate"]);
        assert_code!(r, 0);
        let sum = json(&dir, &format!("o/{name}.summary.json"));
        assert_eq!(
            sum["navigation"]["replans"].as_array().unwrap().len(),
            0,
            "{name}"
        );
        assert_eq!(sum["navigation"]["marked_cells"], 0, "{name}");
    }
}

#[test]
fn a_goal_walled_in_by_unknown_boxes_is_given_up_with_the_reason() {
    let dir = Dir::new();
    let base = std::fs::read_to_string(crate::util::scenario("seed-1")).unwrap();
    // Four boxes the map does not show round the goal (9, 9), 0.6 m off it.
    let mut text = base;
    for (c, size) in [
        ([9.0, 8.3], [1.6, 0.2]),
        ([9.0, 9.7], [1.6, 0.2]),
        ([8.3, 9.0], [0.2, 1.6]),
        ([9.7, 9.0], [0.2, 1.6]),
    ] {
        text.push_str(&format!(
            "\n[[obstacles]]\nkind = \"box\"\ncenter = [{}, {}]\nsize = [{}, {}]\nknown = false\n",
            c[0], c[1], size[0], size[1]
        ));
    }
    text.push_str("\n[navigation]\nrecovery_after = 1.0\nmax_recoveries = 1\n");
    let s = dir.write("walled.toml", &text);
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"o"]);
    assert_code!(r, 1);
    assert!(
        r.stderr
            .contains("goal blocked by an unmapped obstacle near"),
        "{}",
        r.stderr
    );
    let sum = json(&dir, "o/seed-1.summary.json");
    assert_eq!(sum["collided"], false);
    assert_eq!(sum["reached"], false);
    assert!(
        sum["gave_up"]
            .as_str()
            .unwrap()
            .contains("unmapped obstacle")
    );
    assert_eq!(sum["navigation"]["recoveries"], 1);
}

#[test]
fn a_bad_navigation_setting_is_bad_input_named_to_the_field() {
    let dir = Dir::new();
    let base = std::fs::read_to_string(crate::util::scenario("seed-1")).unwrap();
    for (setting, field) in [
        ("planner = \"dijkstra\"", "navigation.planner"),
        ("lead = -1.0", "navigation.lead"),
        ("window = 50.0\nresolution = 0.01", "navigation.resolution"),
        ("wings = 2", "navigation"),
    ] {
        let s = dir.write("b.toml", &format!("{base}\n[navigation]\n{setting}\n"));
        let r = diffbot(&dir, &[&"run", &s, &"--out", &"out"]);
        assert_code!(r, 2);
        assert!(r.stderr.contains(field), "{setting}: {}", r.stderr);
        assert!(!dir.path("out").exists());
    }
}

#[test]
fn the_episode_benchmark_writes_its_table_and_every_episode() {
    let dir = Dir::new();
    let s = crate::util::scenario("seed-2");
    let r = diffbot(
        &dir,
        &[
            &"episodes",
            &s,
            &"--count",
            &"4",
            &"--out",
            &"ep",
            &"--walkers",
            &"1",
        ],
    );
    assert_code!(r, 0);
    let csv = std::fs::read_to_string(dir.path("ep/episodes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    for line in csv.lines().skip(1) {
        // No episode ends in a collision the robot caused.
        assert_eq!(line.split(',').nth(5), Some("false"), "{line}");
    }
    let md = std::fs::read_to_string(dir.path("ep/episodes.md")).unwrap();
    assert!(md.contains("| seed-2 | kinematic | 4 |"), "{md}");
    let bad = diffbot(&dir, &[&"episodes", &s, &"--count", &"0", &"--out", &"ep2"]);
    assert_code!(bad, 2);
    assert!(!dir.path("ep2").exists());
}
