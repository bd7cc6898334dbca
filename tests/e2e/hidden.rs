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
