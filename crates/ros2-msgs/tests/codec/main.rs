//! The codec against messages built here: round trips of every type, byte layouts
//! worked out by hand, big-endian input, and hostile bytes.

mod hostile;
mod layout;
mod samples;

use std::fmt::Debug;

use proptest::prelude::*;
use ros2_msgs::Message;
use ros2_msgs::geometry_msgs::{Twist, Vector3};
use ros2_msgs::nav_msgs::OccupancyGrid;
use ros2_msgs::sensor_msgs::LaserScan;
use ros2_msgs::std_msgs::Header;

use samples::every_sample;

fn round_trip<M: Message + PartialEq + Debug>(m: M) {
    let bytes = m.to_cdr().unwrap();
    assert_eq!(&bytes[..4], &[0, 1, 0, 0], "{}", M::NAME);
    assert_eq!(M::from_cdr(&bytes).unwrap(), m, "{}", M::NAME);
    // DDS pads payloads; what follows the message is not part of it.
    let mut padded = bytes.clone();
    padded.extend([0, 0, 0]);
    assert_eq!(M::from_cdr(&padded).unwrap(), m, "{} padded", M::NAME);
}

#[test]
fn every_type_round_trips() {
    every_sample!(round_trip);
}

#[test]
fn names_are_ros_2_names() {
    assert_eq!(ros2_msgs::nav_msgs::Odometry::NAME, "nav_msgs/msg/Odometry");
    assert_eq!(
        ros2_msgs::nav_msgs::Odometry::dds_type_name(),
        "nav_msgs::msg::dds_::Odometry_"
    );
    assert_eq!(
        ros2_msgs::rosgraph_msgs::Clock::dds_type_name(),
        "rosgraph_msgs::msg::dds_::Clock_"
    );
}

fn finite() -> impl Strategy<Value = f64> {
    -1e6..1e6f64
}

proptest! {
    #[test]
    fn twists_round_trip(v in proptest::array::uniform6(finite())) {
        let t = Twist {
            linear: Vector3 { x: v[0], y: v[1], z: v[2] },
            angular: Vector3 { x: v[3], y: v[4], z: v[5] },
        };
        prop_assert_eq!(Twist::from_cdr(&t.to_cdr().unwrap()).unwrap(), t);
    }

    #[test]
    fn headers_of_any_frame_round_trip(sec in any::<i32>(), nanosec in any::<u32>(), frame in "\\PC{0,40}") {
        let h = Header { stamp: ros2_msgs::builtin_interfaces::Time { sec, nanosec }, frame_id: frame };
        prop_assert_eq!(Header::from_cdr(&h.to_cdr().unwrap()).unwrap(), h);
    }

    #[test]
    fn scans_round_trip(frame in "[a-z_]{0,12}", ranges in proptest::collection::vec(any::<f32>().prop_filter("NaN != NaN", |r| !r.is_nan()), 0..50), n in 0usize..5) {
        let s = LaserScan {
            header: Header { frame_id: frame, ..Header::default() },
            angle_increment: 0.01,
            intensities: ranges.iter().copied().take(n).collect(),
            ranges,
            ..LaserScan::default()
        };
        prop_assert_eq!(LaserScan::from_cdr(&s.to_cdr().unwrap()).unwrap(), s);
    }

    #[test]
    fn grids_round_trip(frame in "[a-z]{0,9}", data in proptest::collection::vec(any::<i8>(), 0..300)) {
        let g = OccupancyGrid {
            header: Header { frame_id: frame, ..Header::default() },
            data,
            ..OccupancyGrid::default()
        };
        prop_assert_eq!(OccupancyGrid::from_cdr(&g.to_cdr().unwrap()).unwrap(), g);
    }
}
