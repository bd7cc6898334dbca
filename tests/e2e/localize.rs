//! Localization against the map: on by default on a map with a lidar, in the track log,
//! the summary and the bag (decoded by the real clients), off with `--no-localization`,
//! and bad settings refused by name.

use crate::assert_code;
use crate::util::{Dir, diffbot, json, root};

fn hidden_box() -> std::path::PathBuf {
    root().join("scenarios/maps/turtlebot3-world-hidden.toml")
}

#[test]
fn a_robot_on_a_map_with_a_lidar_knows_where_it_is_and_says_how_well() {
    let dir = Dir::new();
    let s = hidden_box();
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"a", &"--mcap", &"--scans"]);
    assert_code!(r, 0);
    let sum = json(&dir, "a/turtlebot3-world-hidden.summary.json");
    let l = &sum["localization"];
    assert_eq!(sum["reached"], true, "{}", r.stderr);
    assert_eq!(sum["collided"], false);
    assert!(l["error_median"].as_f64().unwrap() < 0.05, "{l}");
    assert!(l["error_final"].as_f64().unwrap() < 0.08, "{l}");
    assert!(l["heading_error_median"].as_f64().unwrap() < 0.03, "{l}");
    assert_eq!(l["confidence"], "localized");
    let updates = l["updates"].as_u64().unwrap();
    assert!(updates >= 10, "{l}");
    // The track log's estimate is the controller's pose, near the truth on every row.
    let track = std::fs::read_to_string(dir.path("a/turtlebot3-world-hidden.track.csv")).unwrap();
    let mut lines = track.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[header.len() - 3..], ["x_est", "y_est", "theta_est"]);
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (x, y, xe, ye) = (at("x"), at("y"), at("x_est"), at("y_est"));
    for line in lines {
        let f: Vec<f64> = line
            .split(',')
            .map(|v| v.parse().unwrap_or(f64::NAN))
            .collect();
        assert!((f[x] - f[xe]).hypot(f[y] - f[ye]) < 0.25, "{line}");
    }
    for topic in [
        "/amcl_pose (geometry_msgs/msg/PoseWithCovarianceStamped)",
        "/particle_cloud (geometry_msgs/msg/PoseArray)",
    ] {
        assert!(r.stdout.contains(topic), "{}", r.stdout);
    }
    // The bag again from the run's files: the localization file keeps the particles.
    let bag = dir.path("a/turtlebot3-world-hidden.mcap");
    let bytes = std::fs::read(&bag).unwrap();
    std::fs::rename(&bag, dir.path("a/first.mcap")).unwrap();
    let r = diffbot(&dir, &[&"export", &s, &"a"]);
    assert_code!(r, 0);
    assert_eq!(
        std::fs::read(&bag).unwrap(),
        bytes,
        "export rebuilds the run's bag"
    );
    let cloud =
        std::fs::read_to_string(dir.path("a/turtlebot3-world-hidden.localization.csv")).unwrap();
    assert_eq!(cloud.lines().count() as u64, updates + 1);
    if let Some(python) = crate::interop::python() {
        let report = crate::interop::client(
            &python,
            "check_mcap.py",
            &[
                &dir.path("a/turtlebot3-world-hidden.mcap"),
                &dir.path("a/turtlebot3-world-hidden.track.csv"),
            ],
        );
        assert_eq!(report["/amcl_pose"]["messages"], updates);
    }
    // Off: odometry alone, and nothing of the localizer in the files.
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"b", &"--no-localization"]);
    let sum = json(&dir, "b/turtlebot3-world-hidden.summary.json");
    assert!(sum.get("localization").is_none(), "{sum}");
    let track = std::fs::read_to_string(dir.path("b/turtlebot3-world-hidden.track.csv")).unwrap();
    assert!(
        !track.lines().next().unwrap().contains("x_est"),
        "{}",
        r.stderr
    );
}

#[test]
fn localization_settings_that_cannot_work_are_refused_by_name() {
    let dir = Dir::new();
    let base = std::fs::read_to_string(hidden_box())
        .unwrap()
        .replace("../../maps/", &format!("{}/maps/", root().display()));
    for (table, field) in [
        ("pf_z = 1.5", "localization.pf_z"),
        ("min_particles = 3000", "localization"),
        (
            "laser_model_type = \"beam\"",
            "localization.laser_model_type",
        ),
        ("initial_std = [0.1, 0.1]", "localization.initial_std"),
        ("alpha1 = -1", "localization.alpha1"),
        ("particles = 10", "localization.particles"),
        ("enabled = \"yes\"", "localization.enabled"),
    ] {
        let s = dir.write("l.toml", &format!("{base}\n[localization]\n{table}\n"));
        let r = diffbot(&dir, &[&"run", &s, &"--out", &"o"]);
        assert_code!(r, 2);
        assert!(r.stderr.contains(field), "{table}: {}", r.stderr);
        assert!(!dir.path("o").exists(), "{table}: no output on bad input");
    }
}
