//! One message of every type, every field set to something other than its default, so
//! that a field dropped or swapped shows in a round trip.

use ros2_msgs::builtin_interfaces::{Duration, Time};
use ros2_msgs::geometry_msgs::*;
use ros2_msgs::nav_msgs::*;
use ros2_msgs::rosgraph_msgs::Clock;
use ros2_msgs::sensor_msgs::*;
use ros2_msgs::std_msgs::{ColorRGBA, Header};
use ros2_msgs::tf2_msgs::TFMessage;
use ros2_msgs::visualization_msgs::*;

/// Calls `$f` on a sample of every message type.
macro_rules! every_sample {
    ($f:ident) => {{
        use crate::samples as s;
        $f(s::time());
        $f(s::duration());
        $f(s::header("odom"));
        $f(s::color());
        $f(ros2_msgs::std_msgs::String {
            data: "héllo".into(),
        });
        $f(s::vector3(1.0));
        $f(s::point(2.0));
        $f(s::quaternion());
        $f(s::pose(3.0));
        $f(s::pose_stamped(4.0));
        $f(s::pose_with_covariance());
        $f(s::pose_with_covariance_stamped());
        $f(s::twist());
        $f(s::twist_stamped());
        $f(s::twist_with_covariance());
        $f(s::transform());
        $f(s::transform_stamped("odom", "base_footprint"));
        $f(s::tf_message());
        $f(s::odometry());
        $f(s::path());
        $f(s::map_meta_data());
        $f(s::occupancy_grid());
        $f(s::laser_scan());
        $f(s::joint_state());
        $f(s::compressed_image());
        $f(s::clock());
        $f(s::uv());
        $f(s::mesh_file());
        $f(s::marker(7));
        $f(s::marker_array());
    }};
}
pub(crate) use every_sample;

pub fn time() -> Time {
    Time {
        sec: 1_700_000_000,
        nanosec: 123_456_789,
    }
}

pub fn duration() -> Duration {
    Duration {
        sec: -3,
        nanosec: 500,
    }
}

pub fn header(frame: &str) -> Header {
    Header::new(time(), frame)
}

pub fn color() -> ColorRGBA {
    ColorRGBA {
        r: 0.1,
        g: 0.2,
        b: 0.3,
        a: 0.4,
    }
}

pub fn vector3(k: f64) -> Vector3 {
    Vector3 {
        x: k,
        y: -k,
        z: k / 3.0,
    }
}

pub fn point(k: f64) -> Point {
    Point {
        x: k,
        y: 2.0 * k,
        z: -k,
    }
}

pub fn quaternion() -> Quaternion {
    Quaternion::from_yaw(0.7)
}

pub fn pose(k: f64) -> Pose {
    Pose {
        position: point(k),
        orientation: quaternion(),
    }
}

pub fn pose_stamped(k: f64) -> PoseStamped {
    PoseStamped {
        header: header("map"),
        pose: pose(k),
    }
}

fn covariance() -> [f64; 36] {
    std::array::from_fn(|k| k as f64 * 0.25)
}

pub fn pose_with_covariance() -> PoseWithCovariance {
    PoseWithCovariance {
        pose: pose(5.0),
        covariance: covariance(),
    }
}

pub fn pose_with_covariance_stamped() -> PoseWithCovarianceStamped {
    PoseWithCovarianceStamped {
        header: header("map"),
        pose: pose_with_covariance(),
    }
}

pub fn twist() -> Twist {
    Twist {
        linear: vector3(0.2),
        angular: vector3(-0.5),
    }
}

pub fn twist_stamped() -> TwistStamped {
    TwistStamped {
        header: header("base_footprint"),
        twist: twist(),
    }
}

pub fn twist_with_covariance() -> TwistWithCovariance {
    TwistWithCovariance {
        twist: twist(),
        covariance: covariance(),
    }
}

pub fn transform() -> Transform {
    Transform {
        translation: vector3(1.5),
        rotation: quaternion(),
    }
}

pub fn transform_stamped(parent: &str, child: &str) -> TransformStamped {
    TransformStamped {
        header: header(parent),
        child_frame_id: child.into(),
        transform: transform(),
    }
}

pub fn tf_message() -> TFMessage {
    TFMessage {
        transforms: vec![
            transform_stamped("map", "odom"),
            transform_stamped("odom", "base_footprint"),
        ],
    }
}

pub fn odometry() -> Odometry {
    Odometry {
        header: header("odom"),
        child_frame_id: "base_footprint".into(),
        pose: pose_with_covariance(),
        twist: twist_with_covariance(),
    }
}

pub fn path() -> Path {
    Path {
        header: header("map"),
        poses: (0..3).map(|k| pose_stamped(f64::from(k))).collect(),
    }
}

pub fn map_meta_data() -> MapMetaData {
    MapMetaData {
        map_load_time: time(),
        resolution: 0.05,
        width: 3,
        height: 2,
        origin: pose(-1.0),
    }
}

pub fn occupancy_grid() -> OccupancyGrid {
    OccupancyGrid {
        header: header("map"),
        info: map_meta_data(),
        data: vec![-1, 0, 100, 50, 0, -1],
    }
}

pub fn laser_scan() -> LaserScan {
    LaserScan {
        header: header("base_scan"),
        angle_min: 0.0,
        angle_max: 6.2657,
        angle_increment: 0.0174533,
        time_increment: 0.000559,
        scan_time: 0.2,
        range_min: 0.12,
        range_max: 3.5,
        ranges: vec![1.0, f32::INFINITY, 0.5],
        intensities: vec![10.0, 0.0, 3.0],
    }
}

pub fn joint_state() -> JointState {
    JointState {
        header: header(""),
        name: vec!["wheel_left_joint".into(), "wheel_right_joint".into()],
        position: vec![1.0, 2.0],
        velocity: vec![0.5, -0.5],
        effort: vec![],
    }
}

pub fn compressed_image() -> CompressedImage {
    CompressedImage {
        header: header("camera"),
        format: "png".into(),
        data: vec![0x89, b'P', b'N', b'G'],
    }
}

pub fn clock() -> Clock {
    Clock { clock: time() }
}

pub fn uv() -> UVCoordinate {
    UVCoordinate { u: 0.25, v: 0.75 }
}

pub fn mesh_file() -> MeshFile {
    MeshFile {
        filename: "robot.stl".into(),
        data: vec![1, 2, 3],
    }
}

pub fn marker(id: i32) -> Marker {
    Marker {
        header: header("map"),
        ns: "obstacles".into(),
        id,
        r#type: Marker::LINE_STRIP,
        action: Marker::DELETE,
        pose: pose(1.0),
        scale: vector3(0.1),
        color: color(),
        lifetime: duration(),
        frame_locked: true,
        points: vec![point(1.0), point(2.0)],
        colors: vec![color()],
        texture_resource: "tex".into(),
        texture: compressed_image(),
        uv_coordinates: vec![uv()],
        text: "label".into(),
        mesh_resource: "package://x".into(),
        mesh_file: mesh_file(),
        mesh_use_embedded_materials: true,
    }
}

pub fn marker_array() -> MarkerArray {
    MarkerArray {
        markers: vec![marker(0), marker(1)],
    }
}
