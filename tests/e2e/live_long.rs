//! diffbot live over ROS 2, the long runs behind issue 20's targets (ignored: run them
//! with `cargo test --release --test e2e live_long -- --ignored --nocapture`): 50 live
//! episodes with obstacles the map lacks at 4× real time, and ten minutes in real time
//! counting every message lost and the node's CPU time. Each re-runs itself in a network
//! namespace holding only `lo`, as `live`'s tests do.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::live::{in_netns, robot_and_node, spawn, text, wait};
use crate::util::{Dir, root, scenario};

/// The scenario file `source` with `hidden` added as obstacles the map lacks, as a file
/// in `dir` (its map found where `source` says).
fn with_hidden(dir: &Dir, source: &Path, hidden: &[geometry::Obstacle], name: &str) -> PathBuf {
    use geometry::ObstacleKind;
    use std::fmt::Write;
    let base = source.parent().unwrap();
    let mut text = String::new();
    for line in std::fs::read_to_string(source).unwrap().lines() {
        match line
            .strip_prefix("yaml = \"")
            .and_then(|l| l.strip_suffix('"'))
        {
            Some(rel) => {
                writeln!(text, "yaml = {:?}", base.join(rel).display().to_string()).unwrap()
            }
            None if line.starts_with("name = ") => writeln!(text, "name = {name:?}").unwrap(),
            None => writeln!(text, "{line}").unwrap(),
        }
    }
    // An array-of-tables header starts at the root, whatever table came last.
    text.push('\n');
    for o in hidden {
        text.push_str("[[obstacles]]\nknown = false\n");
        let _ = match o.kind() {
            ObstacleKind::Cylinder { center, radius } => {
                writeln!(
                    text,
                    "kind = \"cylinder\"\ncenter = {center:?}\nradius = {radius}"
                )
            }
            ObstacleKind::Box { center, size, yaw } => {
                writeln!(
                    text,
                    "kind = \"box\"\ncenter = {center:?}\nsize = {size:?}\nyaw = {yaw}"
                )
            }
            ObstacleKind::Polygon { vertices } => {
                writeln!(text, "kind = \"polygon\"\nvertices = {vertices:?}")
            }
        };
    }
    dir.write(&format!("{name}.toml"), &text)
}

/// `issue 20`'s target, over DDS on loopback at 4× real time: episodes with obstacles the
/// map lacks drawn as `diffbot episodes` draws them, each `diffbot robot` + `diffbot node`
/// as two processes; 0 contacts and ≥ 98 % reached. `DIFFBOT_LIVE_EPISODES` episodes per
/// scenario (25, on seed-1 and the TurtleBot3 world: 50 in all). About 10 minutes, in a
/// release build (`cargo test --release`: at 4×, a debug build's replans take periods).
#[test]
#[ignore = "long: 50 live episodes over DDS (cargo test --release --test e2e live_long::fifty -- --ignored)"]
fn fifty_live_episodes_with_hidden_obstacles() {
    if in_netns("live_long::fifty_live_episodes_with_hidden_obstacles") {
        return;
    }
    let per: u64 = std::env::var("DIFFBOT_LIVE_EPISODES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(25);
    let sources = [
        scenario("seed-1"),
        root().join("scenarios/maps/turtlebot3-world.toml"),
    ];
    let (mut reached, mut collided, mut total) = (0, 0, 0);
    for (k, source) in sources.iter().enumerate() {
        let s = scenario::Scenario::load(source).unwrap();
        let setup = benchmark::episodes::Setup::from_scenario(&s, 0).unwrap();
        let goal = format!("{},{},{}", s.goal.x, s.goal.y, s.goal.theta);
        for index in 0..per {
            let dir = Dir::new();
            let (hidden, _) = benchmark::episodes::draw(&setup, index);
            let file = with_hidden(&dir, source, &hidden, &format!("episode-{k}-{index}"));
            let domain = 100 + u16::try_from(index % 100).unwrap();
            let started = Instant::now();
            let (n, r, summary) = robot_and_node(&dir, &file, &goal, domain, "4");
            total += 1;
            reached += usize::from(summary["reached"] == true && (n, r) == (0, 0));
            collided += usize::from(summary["collided"] == true);
            eprintln!(
                "{} episode {index}: {} obstacles, node {n}, robot {r}, reached {}, collided {}, {:.1} s simulated in {:.1} s",
                s.name,
                hidden.len(),
                summary["reached"],
                summary["collided"],
                summary["duration"].as_f64().unwrap_or(0.0),
                started.elapsed().as_secs_f64()
            );
            if summary["reached"] != true || summary["collided"] == true {
                // Kept for a look: the scenario, both logs, the live files.
                let kept = std::env::temp_dir().join(format!("diffbot-live-failed-{k}-{index}"));
                let _ = std::fs::remove_dir_all(&kept);
                let _ = Command::new("cp")
                    .arg("-r")
                    .arg(dir.0.path())
                    .arg(&kept)
                    .status();
                eprintln!("  kept in {}", kept.display());
                eprintln!(
                    "  node: {}",
                    text(&dir, "node.err")
                        .lines()
                        .filter(|l| l.contains("status"))
                        .collect::<Vec<_>>()
                        .join(" | ")
                );
            }
        }
    }
    eprintln!("live episodes: {reached}/{total} reached, {collided} collided");
    assert_eq!(collided, 0);
    assert!(
        reached as f64 >= 0.98 * total as f64,
        "{reached}/{total} reached"
    );
}

/// `issue 20`'s loss and load targets: ten minutes in real time on the TurtleBot3 world,
/// the node sent to one end of the arena and back by a goal sender of ours (a ros2-dds
/// participant, as RViz's "2D Goal Pose" would); no odometry, scan or command lost, and
/// the node's CPU time. Ten minutes (DIFFBOT_LIVE_SECONDS to change).
#[test]
#[ignore = "long: ten minutes of live DDS (cargo test --release --test e2e live_long::ten -- --ignored)"]
fn ten_minutes_live_without_a_lost_message() {
    use ros2_msgs::geometry_msgs::PoseStamped;
    use ros2_msgs::std_msgs::String as StringMsg;
    if in_netns("live_long::ten_minutes_live_without_a_lost_message") {
        return;
    }
    let seconds: f64 = std::env::var("DIFFBOT_LIVE_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(600.0);
    let dir = Dir::new();
    let file = root().join("scenarios/maps/turtlebot3-world.toml");
    let s = file.to_str().unwrap();
    // The robot outlives the node, so that every command the node sends (the last zero
    // on SIGINT too) has a robot to arrive at.
    let duration = format!("{}", seconds + 10.0);
    let mut robot = spawn(
        &dir,
        "robot",
        &[
            "robot",
            s,
            "--loopback",
            "--domain",
            "68",
            "--duration",
            &duration,
            "--out",
            "out",
        ],
    );
    let mut node = spawn(
        &dir,
        "node",
        &[
            "node",
            "--scenario",
            s,
            "--loopback",
            "--domain",
            "68",
            "--timing",
        ],
    );
    let p = ros2_dds::Participant::new(68, ros2_dds::Network::Loopback).unwrap();
    let goals = p
        .publisher::<PoseStamped>("/goal_pose", ros2_dds::Qos::DEFAULT)
        .unwrap();
    let mut status = p
        .subscription::<StringMsg>("/diffbot/status", ros2_dds::Qos::LATCHED)
        .unwrap();
    let ends = [
        model::Pose::new(1.8, 1.0, 1.57),
        model::Pose::new(-2.0, -0.5, 0.0),
    ];
    let started = Instant::now();
    let (mut legs, mut sent_at) = (0usize, None::<Instant>);
    while started.elapsed().as_secs_f64() < seconds {
        let said = status.take();
        let idle = said
            .iter()
            .any(|m| m.data.starts_with("reached") || m.data.starts_with("gave_up"));
        // The first goal once the node listens; the next each time it ends a leg.
        if idle || (sent_at.is_none() && started.elapsed() > Duration::from_secs(3)) {
            let goal = ends[legs % 2];
            goals
                .publish(&ros2_bridge::pose_stamped(0.0, "map", goal))
                .unwrap();
            legs += 1;
            sent_at = Some(Instant::now());
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let cpu = cpu_seconds(node.id());
    let wall = started.elapsed().as_secs_f64();
    let _ = Command::new("kill")
        .args(["-INT", &node.id().to_string()])
        .status();
    let node_code = wait(&mut node, Duration::from_secs(10), "diffbot node");
    let robot_code = wait(&mut robot, Duration::from_secs(60), "diffbot robot");
    assert_eq!(
        (node_code, robot_code),
        (0, 0),
        "{}\n{}",
        text(&dir, "node.err"),
        text(&dir, "robot.err")
    );
    let timing: serde_json::Value = serde_json::from_str(text(&dir, "node.out").trim()).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&text(&dir, "out/turtlebot3-world.live.json")).unwrap();
    let lost = |topic: &str, hz: f64| {
        let r = &timing["received"][topic];
        let span = r["last_stamp"].as_f64().unwrap() - r["first_stamp"].as_f64().unwrap();
        (span * hz).round() as i64 + 1 - r["count"].as_i64().unwrap()
    };
    let (odom_lost, scans_lost) = (lost("odometry", 20.0), lost("scans", 5.0));
    let commands_lost =
        timing["commands_sent"].as_i64().unwrap() - summary["commands"].as_i64().unwrap();
    eprintln!(
        "{legs} legs in {wall:.0} s; lost: odometry {odom_lost} of {}, scans {scans_lost} of {}, commands {commands_lost} of {}; node CPU {cpu:.1} s = {:.1} % of a core; timing {timing}",
        timing["received"]["odometry"]["count"],
        timing["received"]["scans"]["count"],
        timing["commands_sent"],
        100.0 * cpu / wall
    );
    assert_eq!(summary["collided"], false, "{summary:#}");
    assert!(legs >= 4, "only {legs} legs");
    assert_eq!((odom_lost, scans_lost, commands_lost), (0, 0, 0));
    assert!(
        cpu / wall <= 0.10,
        "node used {:.1} % of a core",
        100.0 * cpu / wall
    );
}

/// CPU seconds (user + system) process `pid` has used, from /proc (100 ticks a second,
/// Linux's USER_HZ).
fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    let after = &stat[stat.rfind(')').unwrap() + 2..];
    let fields: Vec<&str> = after.split(' ').collect();
    // utime and stime are fields 14 and 15 of stat; 12 and 13 after the name.
    (fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap()) / 100.0
}
