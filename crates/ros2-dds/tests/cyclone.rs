//! diffbot's wire against Cyclone DDS, a DDS that is not ours (Python `cyclonedds`, with
//! the ROS 2 types declared from their definitions in `tests/interop/dds_peer.py`):
//! diffbot sends `geometry_msgs/Twist` on `/cmd_vel`, the peer answers each with a
//! `nav_msgs/Odometry` on `/odom`, and diffbot reads them back field for field.
//!
//! The network stays on this machine: the test runs itself again inside a new network
//! namespace that holds nothing but `lo` (`unshare -n`, as root), and both sides are
//! confined to loopback besides (diffbot's `Network::Loopback`; Cyclone's interface `lo`,
//! multicast off, peer 127.0.0.1). It needs `DIFFBOT_DDS_PYTHON`, a Python with
//! `cyclonedds`; without it the test says so and passes, unless
//! `DIFFBOT_INTEROP_REQUIRED` is set.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use ros2_dds::{Network, Participant, Qos};
use ros2_msgs::geometry_msgs::{Twist, Vector3};
use ros2_msgs::nav_msgs::Odometry;

/// This test's own domain id, apart from every other test's.
const DOMAIN: u16 = 57;

const NAME: &str = "diffbot_and_cyclone_dds_exchange_ros2_messages_on_loopback";

const CYCLONE_LOOPBACK: &str = r#"<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer Address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>"#;

fn peer_script() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/interop/dds_peer.py")
}

#[test]
fn diffbot_and_cyclone_dds_exchange_ros2_messages_on_loopback() {
    let Some(python) = std::env::var_os("DIFFBOT_DDS_PYTHON") else {
        assert!(
            std::env::var_os("DIFFBOT_INTEROP_REQUIRED").is_none(),
            "DIFFBOT_DDS_PYTHON is not set: no Cyclone DDS to test against"
        );
        eprintln!("skipped: set DIFFBOT_DDS_PYTHON to a Python with cyclonedds");
        return;
    };
    if std::env::var_os("DIFFBOT_IN_NETNS").is_none() {
        // Again, inside a namespace where no packet can leave the machine.
        let exe = std::env::current_exe().unwrap();
        let status = Command::new("unshare")
            .args([
                "-n",
                "sh",
                "-c",
                "ip link set lo up && exec \"$0\" --exact \"$1\" --nocapture",
            ])
            .arg(exe)
            .arg(NAME)
            .env("DIFFBOT_IN_NETNS", "1")
            .status()
            .expect("unshare (util-linux) runs");
        assert!(
            status.success(),
            "the test inside the network namespace failed: {status}"
        );
        return;
    }
    exchange(&python);
}

fn exchange(python: &std::ffi::OsStr) {
    let dir = std::env::temp_dir().join(format!("diffbot-dds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("cyclone.xml");
    std::fs::write(&config, CYCLONE_LOOPBACK).unwrap();
    let mut peer = Command::new(python)
        .arg(peer_script())
        .args(["100", "25"])
        .env("CYCLONEDDS_URI", format!("file://{}", config.display()))
        .env("DOMAIN", DOMAIN.to_string())
        .stdout(Stdio::piped())
        .spawn()
        .expect("the Cyclone DDS peer starts");
    let participant = Participant::new(DOMAIN, Network::Loopback).unwrap();
    let cmd_vel = participant
        .publisher::<Twist>("/cmd_vel", Qos::DEFAULT)
        .unwrap();
    let mut odom = participant
        .subscription::<Odometry>("/odom", Qos::DEFAULT)
        .unwrap();
    let mut got = Vec::new();
    let started = Instant::now();
    let mut k = 0u32;
    // Bounded: 20 s at most, whatever the peer does.
    while got.len() < 5 && started.elapsed() < Duration::from_secs(20) {
        let twist = Twist {
            linear: Vector3 {
                x: 0.1 + f64::from(k % 10) * 0.01,
                y: 0.0,
                z: 0.0,
            },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: -0.25,
            },
        };
        cmd_vel.publish(&twist).unwrap();
        k += 1;
        std::thread::sleep(Duration::from_millis(100));
        got.extend(odom.take());
    }
    let _ = peer.kill();
    let _ = peer.wait();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        got.len() >= 5,
        "only {} answers from Cyclone DDS in 20 s",
        got.len()
    );
    assert_eq!(odom.broken(), 0);
    for o in &got {
        assert_eq!(o.header.frame_id, "odom");
        assert_eq!(o.child_frame_id, "base_footprint");
        let v = o.twist.twist.linear.x;
        assert!((0.1..0.2).contains(&v), "{v}");
        assert_eq!(o.twist.twist.angular.z, -0.25);
        assert_eq!(o.pose.pose.position.x, 2.0 * v);
        assert_eq!(o.pose.pose.orientation.w, 1.0);
        assert_eq!(o.pose.covariance.len(), 36);
    }
}
