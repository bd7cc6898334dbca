//! diffbot live over ROS 2: `diffbot robot` and `diffbot node` as two processes talking
//! DDS, and each of them against a Cyclone DDS participant that is not ours (Python
//! `cyclonedds`, `tests/interop/ros2_*.py`): as the robot the node must drive, and as a
//! listener checking the types, frames, stamps and rates of what both publish.
//!
//! The network stays on this machine: each test runs itself again inside a new network
//! namespace holding nothing but `lo` (`unshare -n`, as root), every participant is
//! confined to loopback besides, and each test has a domain id of its own. Without
//! `unshare` (or `DIFFBOT_DDS_PYTHON` for the Cyclone tests) a test says so and passes,
//! unless `DIFFBOT_INTEROP_REQUIRED` is set.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::{Dir, root, scenario};

const CYCLONE_LOOPBACK: &str = r#"<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer Address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>"#;

/// Runs the test `name` (of this module, or `module::test`) again in a network namespace
/// holding only `lo`.
/// True in the outer run, which has checked the inner one passed and should return.
pub(crate) fn in_netns(name: &str) -> bool {
    if std::env::var_os("DIFFBOT_IN_NETNS").is_some() {
        return false;
    }
    let exe = std::env::current_exe().unwrap();
    let status = Command::new("unshare")
        .args([
            "-n",
            "sh",
            "-c",
            "ip link set lo up && exec \"$0\" --exact \"$1\" --include-ignored --nocapture --test-threads 1",
        ])
        .arg(exe)
        .arg(if name.contains("::") {
            name.to_string()
        } else {
            format!("live::{name}")
        })
        .env("DIFFBOT_IN_NETNS", "1")
        .status();
    match status {
        Ok(s) if s.success() => true,
        Ok(s) => panic!("{name} failed inside its network namespace: {s}"),
        Err(e) => {
            assert!(
                std::env::var_os("DIFFBOT_INTEROP_REQUIRED").is_none(),
                "unshare (util-linux) cannot run: {e}"
            );
            eprintln!("skipped: no unshare to confine DDS to loopback ({e})");
            true
        }
    }
}

/// The Python with `cyclonedds`, when there is one.
fn cyclone() -> Option<std::ffi::OsString> {
    let found = std::env::var_os("DIFFBOT_DDS_PYTHON");
    if found.is_none() {
        assert!(
            std::env::var_os("DIFFBOT_INTEROP_REQUIRED").is_none(),
            "DIFFBOT_DDS_PYTHON is not set: no Cyclone DDS to test against"
        );
        eprintln!("skipped: set DIFFBOT_DDS_PYTHON to a Python with cyclonedds");
    }
    found
}

fn interop_script(name: &str) -> PathBuf {
    root().join("tests/interop").join(name)
}

/// `diffbot` with `args`, its output to files in `dir` named after `label`.
pub(crate) fn spawn(dir: &Dir, label: &str, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_diffbot"))
        .current_dir(dir.0.path())
        .args(args)
        .stdout(std::fs::File::create(dir.path(&format!("{label}.out"))).unwrap())
        .stderr(std::fs::File::create(dir.path(&format!("{label}.err"))).unwrap())
        .spawn()
        .unwrap()
}

/// Waits for `child` at most `limit`, killing it past that; its exit code.
pub(crate) fn wait(child: &mut Child, limit: Duration, what: &str) -> i32 {
    let end = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code().unwrap_or(-1);
        }
        if Instant::now() > end {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} ran past {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

pub(crate) fn text(dir: &Dir, name: &str) -> String {
    std::fs::read_to_string(dir.path(name)).unwrap_or_default()
}

/// Simulated seconds per wall second in the tests: twice real time, since a debug build's
/// replans, four times slower than a release build's, would take periods at 4×.
const RATE: &str = "2";

/// Runs `diffbot robot` on `scenario_file` and `diffbot node` on the same scenario to
/// `goal`, at `rate` × real time; both exit codes and the robot's live summary.
pub(crate) fn robot_and_node(
    dir: &Dir,
    scenario_file: &Path,
    goal: &str,
    domain: u16,
    rate: &str,
) -> (i32, i32, serde_json::Value) {
    let s = scenario_file.to_str().unwrap();
    let d = domain.to_string();
    let mut robot = spawn(
        dir,
        "robot",
        &[
            "robot",
            s,
            "--loopback",
            "--domain",
            &d,
            "--rate",
            rate,
            "--until-goal",
            "--duration",
            "240",
            "--out",
            "out",
        ],
    );
    let mut node = spawn(
        dir,
        "node",
        &[
            "node",
            "--scenario",
            s,
            "--loopback",
            "--domain",
            &d,
            "--use-sim-time",
            "--goal",
            goal,
            "--once",
            "--max-time",
            "240",
        ],
    );
    let node_code = wait(&mut node, Duration::from_secs(240), "diffbot node");
    let robot_code = wait(&mut robot, Duration::from_secs(240), "diffbot robot");
    let name = Path::new(s)
        .file_stem()
        .unwrap()
        .to_str()
        .unwrap()
        .to_string();
    let summary = std::fs::read_to_string(dir.path(&format!("out/{name}.live.json")))
        .unwrap_or_else(|e| {
            panic!(
                "no live summary ({e}); robot said: {}",
                text(dir, "robot.err")
            )
        });
    (
        node_code,
        robot_code,
        serde_json::from_str(&summary).unwrap(),
    )
}

fn assert_reached(dir: &Dir, codes: (i32, i32), summary: &serde_json::Value) {
    let said = format!(
        "node: {}\nrobot: {}\nsummary: {summary:#}",
        text(dir, "node.err"),
        text(dir, "robot.err")
    );
    assert_eq!(codes, (0, 0), "{said}");
    assert_eq!(summary["reached"], true, "{said}");
    assert_eq!(summary["collided"], false, "{said}");
    assert!(summary["commands"].as_u64().unwrap() > 100, "{said}");
    assert!(text(dir, "node.err").contains("status: reached"), "{said}");
}

#[test]
fn robot_and_node_reach_the_goal_on_seed_1() {
    if in_netns("robot_and_node_reach_the_goal_on_seed_1") {
        return;
    }
    let dir = Dir::new();
    let (n, r, summary) = robot_and_node(&dir, &scenario("seed-1"), "9,9,0", 62, RATE);
    assert_reached(&dir, (n, r), &summary);
}

#[test]
fn robot_and_node_pass_a_box_the_map_lacks_on_the_turtlebot3_map() {
    if in_netns("robot_and_node_pass_a_box_the_map_lacks_on_the_turtlebot3_map") {
        return;
    }
    let dir = Dir::new();
    let file = root().join("scenarios/maps/turtlebot3-world-hidden.toml");
    let (n, r, summary) = robot_and_node(&dir, &file, "1.8,1.0,1.57", 63, RATE);
    assert_reached(&dir, (n, r), &summary);
    assert!(
        summary["min_clearance_unknown"].as_f64().unwrap() > 0.0,
        "{summary:#}"
    );
    assert!(
        text(&dir, "node.err").contains("status: replanning"),
        "{}",
        text(&dir, "node.err")
    );
}

#[test]
fn robot_and_node_let_a_walker_cross() {
    if in_netns("robot_and_node_let_a_walker_cross") {
        return;
    }
    let dir = Dir::new();
    // A person pacing across the room between start and goal, who does not look where
    // they go: walking into the robot standing aside is theirs, not the robot's.
    let file = dir.write(
        "crossing.toml",
        "[room]\nwidth = 8.0\nheight = 6.0\n[robot]\npreset = \"turtlebot3-waffle\"\n\
         [start]\nx = 1.0\ny = 3.0\ntheta = 0.0\n[goal]\nx = 7.0\ny = 3.0\ntheta = 0.0\n\
         [planner]\nalgorithm = \"lattice\"\n\
         [[walkers]]\nradius = 0.25\nspeed = 0.5\nwaypoints = [[4.0, 0.5], [4.0, 5.5]]\n",
    );
    let (n, r, summary) = robot_and_node(&dir, &file, "7,3,0", 64, RATE);
    assert_reached(&dir, (n, r), &summary);
    assert_eq!(summary["walkers"]["hit_while_moving"], 0, "{summary:#}");
}

#[test]
fn node_drives_a_cyclone_dds_robot_round_a_box_its_map_lacks() {
    let Some(python) = cyclone() else { return };
    if in_netns("node_drives_a_cyclone_dds_robot_round_a_box_its_map_lacks") {
        return;
    }
    let dir = Dir::new();
    let config = dir.write("cyclone.xml", CYCLONE_LOOPBACK);
    // The map comes on /map from the Python side, the goal on /goal_pose. The Python
    // robot's odometry is its map pose: map → odom is the identity, no localizer.
    let mut node = spawn(
        &dir,
        "node",
        &[
            "node",
            "--no-localization",
            "--loopback",
            "--domain",
            "65",
            "--once",
            "--max-time",
            "150",
        ],
    );
    let robot = Command::new(&python)
        .arg(interop_script("ros2_robot.py"))
        .args([
            "--domain",
            "65",
            "--deadline",
            "120",
            "--world",
            "room",
            "--json",
        ])
        .arg(dir.path("robot.json"))
        .env("CYCLONEDDS_URI", format!("file://{}", config.display()))
        .output()
        .unwrap();
    let node_code = wait(&mut node, Duration::from_secs(30), "diffbot node");
    let report = text(&dir, "robot.json");
    let said = format!(
        "robot: {}{}\nnode: {}",
        String::from_utf8_lossy(&robot.stdout),
        String::from_utf8_lossy(&robot.stderr),
        text(&dir, "node.err")
    );
    assert!(robot.status.success(), "{said}\n{report}");
    assert_eq!(node_code, 0, "{said}");
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert_eq!(report["reached"], true, "{report:#}");
    assert_eq!(report["collided"], false, "{report:#}");
    let statuses: Vec<&str> = report["statuses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert!(
        statuses.iter().any(|s| s.starts_with("replanning")),
        "{statuses:?}"
    );
}

/// What the listener is to see: topic, type, frame, least rate (Hz), child frame.
const EXPECTED: &[&str] = &[
    "/clock:rosgraph_msgs/msg/Clock:-:15",
    "/odom:nav_msgs/msg/Odometry:odom:15:base_footprint",
    "/tf:tf2_msgs/msg/TFMessage:-:15",
    "/tf_static:tf2_msgs/msg/TFMessage:-:0",
    "/joint_states:sensor_msgs/msg/JointState:-:15",
    "/scan:sensor_msgs/msg/LaserScan:base_scan:4",
    "/map:nav_msgs/msg/OccupancyGrid:map:0",
    "/cmd_vel:geometry_msgs/msg/Twist:-:15",
    "/plan:nav_msgs/msg/Path:map:0",
    "/diffbot/status:std_msgs/msg/String:-:0",
    "/diffbot/local_layer:nav_msgs/msg/OccupancyGrid:map:0",
    // The node's localizer, as nav2_amcl's.
    "/amcl_pose:geometry_msgs/msg/PoseWithCovarianceStamped:map:0",
    "/particle_cloud:geometry_msgs/msg/PoseArray:map:0",
];

#[test]
fn a_cyclone_dds_listener_finds_every_topic_as_ros_2_publishes_it() {
    let Some(python) = cyclone() else { return };
    if in_netns("a_cyclone_dds_listener_finds_every_topic_as_ros_2_publishes_it") {
        return;
    }
    let dir = Dir::new();
    let config = dir.write("cyclone.xml", CYCLONE_LOOPBACK);
    let s = root().join("scenarios/maps/turtlebot3-world-hidden.toml");
    let s = s.to_str().unwrap();
    // Real time, so that the rates are the wall's. The node localizes from the
    // scenario's start (its /map-from-the-wire is the Cyclone robot's test's).
    let mut robot = spawn(
        &dir,
        "robot",
        &[
            "robot",
            s,
            "--loopback",
            "--domain",
            "66",
            "--serve-map",
            "--duration",
            "40",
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
            "66",
            "--goal",
            "1.8,1.0,1.57",
        ],
    );
    let mut listener = Command::new(&python);
    listener
        .arg(interop_script("ros2_listener.py"))
        .args(["--domain", "66", "--duration", "12", "--json"])
        .arg(dir.path("listener.json"))
        .env("CYCLONEDDS_URI", format!("file://{}", config.display()));
    for e in EXPECTED {
        listener.args(["--expect", e]);
    }
    for tf in [
        "map:odom",
        "odom:base_footprint",
        "base_footprint:base_link",
        "base_link:base_scan",
    ] {
        listener.args(["--tf", tf]);
    }
    let heard = listener
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    // SIGINT ends the node cleanly: a zero command, `stopped`, exit 0.
    let _ = Command::new("kill")
        .args(["-INT", &node.id().to_string()])
        .status();
    let node_code = wait(&mut node, Duration::from_secs(10), "diffbot node");
    let _ = Command::new("kill")
        .args(["-INT", &robot.id().to_string()])
        .status();
    let robot_code = wait(&mut robot, Duration::from_secs(10), "diffbot robot");
    let report = text(&dir, "listener.json");
    assert!(
        heard.status.success(),
        "{}{}\n{report}",
        String::from_utf8_lossy(&heard.stdout),
        String::from_utf8_lossy(&heard.stderr)
    );
    assert_eq!(node_code, 0, "{}", text(&dir, "node.err"));
    assert!(
        text(&dir, "node.err").contains("status: stopped"),
        "{}",
        text(&dir, "node.err")
    );
    // Stopped before the goal, by a signal: not at the goal, no contact.
    assert_eq!(robot_code, 0, "{}", text(&dir, "robot.err"));
}

#[test]
fn the_robot_stops_within_its_command_timeout_when_the_node_is_killed() {
    if in_netns("the_robot_stops_within_its_command_timeout_when_the_node_is_killed") {
        return;
    }
    let dir = Dir::new();
    let s = scenario("seed-1");
    let s = s.to_str().unwrap();
    let mut robot = spawn(
        &dir,
        "robot",
        &[
            "robot",
            s,
            "--loopback",
            "--domain",
            "67",
            "--duration",
            "30",
            "--out",
            "out",
            "--mcap",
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
            "67",
            "--use-sim-time",
            "--goal",
            "9,9,0",
        ],
    );
    // Let it drive a while (the path's first seconds), then SIGKILL: no zero command sent.
    std::thread::sleep(Duration::from_secs(12));
    node.kill().unwrap();
    let _ = node.wait();
    let code = wait(&mut robot, Duration::from_secs(60), "diffbot robot");
    assert_eq!(code, 0, "{}", text(&dir, "robot.err"));
    let csv = text(&dir, "out/seed-1.live.csv");
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // The last period whose command changed is the last command that came; the base must
    // be at zero no later than the timeout (0.5 s) and a period after it.
    let moving: Vec<usize> = (1..rows.len())
        .filter(|&k| rows[k][7] != rows[k - 1][7] || rows[k][8] != rows[k - 1][8])
        .collect();
    let last_change = *moving.last().expect("the node drove the robot");
    let zero = (last_change..rows.len())
        .find(|&k| rows[k][7] == 0.0 && rows[k][8] == 0.0)
        .expect("the command fell to zero");
    let waited = rows[zero][0] - rows[last_change - 1][0];
    assert!(
        waited <= 0.5 + 0.05 + 1e-9,
        "stopped {waited} s after the last command"
    );
    assert!(
        rows[last_change - 1][7] > 0.0 || rows[last_change - 1][8] != 0.0,
        "was moving: {:?}",
        rows[last_change - 1]
    );
    let summary: serde_json::Value =
        serde_json::from_str(&text(&dir, "out/seed-1.live.json")).unwrap();
    assert!(
        summary["command_timeouts"].as_u64().unwrap() >= 1,
        "{summary:#}"
    );
    // The run as a bag, read by the real MCAP clients against the rows.
    let Some(python) = cyclone() else { return };
    let checked = Command::new(python)
        .arg(interop_script("check_live_mcap.py"))
        .args([dir.path("out/seed-1.mcap"), dir.path("out/seed-1.live.csv")])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&checked.stdout).to_string()
        + &String::from_utf8_lossy(&checked.stderr);
    assert!(checked.status.success(), "{said}");
    let topics: serde_json::Value = serde_json::from_str(&said).unwrap();
    assert_eq!(
        topics["/ground_truth"]["messages"].as_u64(),
        Some(rows.len() as u64),
        "{topics}"
    );
    assert!(
        topics["/scan"]["messages"].as_u64().unwrap() > 100,
        "{topics}"
    );
}
