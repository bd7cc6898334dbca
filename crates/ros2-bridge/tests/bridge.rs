//! diffbot's types through ROS 2 messages and back, and a real driver's scan brought to
//! REP 117.

use model::{Command, Pose, wrap_angle};
use proptest::prelude::*;
use ros2_bridge::{
    Frames, ScanError, command, from_odometry, odometry, pose_from_ros, pose_to_ros,
};
use ros2_bridge::{scan_from_ros, scan_to_ros, seconds, twist};
use ros2_msgs::Message;
use ros2_msgs::geometry_msgs::Quaternion;
use ros2_msgs::nav_msgs::Odometry;

proptest! {
    #[test]
    fn poses_and_twists_survive_the_wire(
        x in -1e6f64..1e6, y in -1e6f64..1e6, theta in -10.0f64..10.0,
        v in -1.0f64..1.0, omega in -3.0f64..3.0, t in 0.0f64..1e6,
    ) {
        let pose = Pose::new(x, y, theta);
        let msg = odometry(t, Frames::TURTLEBOT3, pose, Command::new(v, omega));
        // Through CDR, as a node would get it.
        let msg = Odometry::from_cdr(&msg.to_cdr().unwrap()).unwrap();
        let (back, moving) = from_odometry(&msg);
        prop_assert_eq!((back.x, back.y), (x, y));
        prop_assert!(wrap_angle(back.theta - theta).abs() < 1e-9);
        prop_assert_eq!(moving, Command::new(v, omega));
        prop_assert!((seconds(&msg.header.stamp) - t).abs() < 1e-9 * t.max(1.0));
        prop_assert_eq!(msg.header.frame_id.as_str(), "odom");
        prop_assert_eq!(msg.child_frame_id.as_str(), "base_footprint");
    }

    #[test]
    fn any_quaternion_gives_its_heading_normalized_or_not(yaw in -3.1f64..3.1, scale in 0.01f64..100.0) {
        let mut p = pose_to_ros(Pose::new(0.0, 0.0, yaw));
        let q = p.orientation;
        p.orientation = Quaternion { x: q.x * scale, y: q.y * scale, z: q.z * scale, w: q.w * scale };
        prop_assert!((pose_from_ros(&p).theta - yaw).abs() < 1e-9);
    }
}

#[test]
fn a_zero_or_broken_quaternion_is_heading_zero_not_nan() {
    let mut p = pose_to_ros(Pose::new(1.0, 2.0, 0.0));
    p.orientation = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 0.0,
    };
    assert_eq!(pose_from_ros(&p).theta, 0.0);
    p.orientation.z = f64::NAN;
    assert_eq!(pose_from_ros(&p).theta, 0.0);
}

#[test]
fn a_twist_keeps_only_what_a_unicycle_does() {
    let mut t = twist(Command::new(0.2, -0.5));
    t.linear.y = 3.0;
    t.angular.x = 1.0;
    assert_eq!(command(&t), Command::new(0.2, -0.5));
}

#[test]
fn a_drivers_scan_is_brought_to_rep_117() {
    let scan = lidar::Scan {
        time: 12.5,
        pose: Pose::new(0.0, 0.0, 0.0),
        angle_min: 0.0,
        angle_increment: std::f64::consts::TAU / 360.0,
        ranges: vec![1.0; 4],
    };
    let mut msg = scan_to_ros(&scan, "base_scan", (0.12, 3.5), 0.2);
    assert_eq!(msg.header.frame_id, "base_scan");
    assert_eq!((msg.range_min, msg.range_max), (0.12, 3.5));
    // The LDS-01 driver's 0 for no return, a range past the maximum, REP 117's own
    // values, and a good one.
    msg.ranges = vec![0.0, 9.0, f32::NEG_INFINITY, 2.0];
    let back = scan_from_ros(&msg, Pose::new(1.0, 1.0, 0.5)).unwrap();
    assert!(back.ranges[0].is_nan());
    assert_eq!(back.ranges[1], f32::INFINITY);
    assert_eq!(back.ranges[2], f32::NEG_INFINITY);
    assert_eq!(back.ranges[3], 2.0);
    assert_eq!(back.time, 12.5);
    assert_eq!(back.pose, Pose::new(1.0, 1.0, 0.5));
    assert!((back.angle_increment - scan.angle_increment).abs() < 1e-7);
    // A scan whose angles are not numbers is refused, naming the field.
    msg.angle_increment = 0.0;
    let e = scan_from_ros(&msg, Pose::new(0.0, 0.0, 0.0)).unwrap_err();
    assert_eq!(
        e,
        ScanError::Bad {
            field: "angle_increment",
            value: 0.0
        }
    );
    msg.angle_increment = 0.01;
    msg.range_max = f32::NAN;
    assert!(e.to_string().contains("angle_increment"));
    assert!(scan_from_ros(&msg, Pose::new(0.0, 0.0, 0.0)).is_err());
}

#[test]
fn a_map_served_and_read_back_is_the_same_grid() {
    use geometry::{Cell, OccupancyGrid};
    use ros2_bridge::{MapError, Thresholds, map_from_ros, map_to_ros};
    let cells: Vec<Cell> = (0..12)
        .map(|k| match k % 3 {
            0 => Cell::Free,
            1 => Cell::Occupied,
            _ => Cell::Unknown,
        })
        .collect();
    let grid = OccupancyGrid::new(4, 3, 0.05, [-1.5, 2.25], cells).unwrap();
    let msg = map_to_ros(&grid, 0.0, "map");
    assert_eq!(&msg.data[..3], &[0, 100, -1]);
    // Through CDR, latched on /map as map_server sends it.
    let msg = ros2_msgs::nav_msgs::OccupancyGrid::from_cdr(&msg.to_cdr().unwrap()).unwrap();
    assert_eq!(map_from_ros(&msg, Thresholds::MAP_SERVER).unwrap(), grid);
    // Scale-mode values: above 65 % blocks, below 25 % is free, between is unknown.
    let mut scaled = msg.clone();
    scaled.data = vec![66, 65, 24, 25, 50, -1, 0, 100, 30, 10, 90, -5];
    let read = map_from_ros(&scaled, Thresholds::MAP_SERVER).unwrap();
    let want = [
        Cell::Occupied,
        Cell::Unknown,
        Cell::Free,
        Cell::Unknown,
        Cell::Unknown,
        Cell::Unknown,
        Cell::Free,
        Cell::Occupied,
        Cell::Unknown,
        Cell::Free,
        Cell::Occupied,
        Cell::Unknown,
    ];
    assert_eq!(read.cells(), &want);
    // Hostile: a size that does not match the cells (no allocation for the claim), a
    // turned origin, a resolution of zero.
    let mut huge = msg.clone();
    huge.info.width = u32::MAX;
    huge.info.height = u32::MAX;
    assert!(matches!(
        map_from_ros(&huge, Thresholds::MAP_SERVER),
        Err(MapError::Size { .. })
    ));
    let mut turned = msg.clone();
    turned.info.origin = pose_to_ros(Pose::new(-1.5, 2.25, 0.3));
    assert!(matches!(
        map_from_ros(&turned, Thresholds::MAP_SERVER),
        Err(MapError::Turned { .. })
    ));
    let mut flat = msg;
    flat.info.resolution = 0.0;
    let e = map_from_ros(&flat, Thresholds::MAP_SERVER).unwrap_err();
    assert!(e.to_string().contains("resolution"), "{e}");
}
