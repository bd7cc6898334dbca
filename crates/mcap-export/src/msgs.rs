//! The ROS 2 messages a run is written as: their `ros2msg` schemas (each definition
//! followed by every type it uses, as rosbag2 writes them) and their CDR encoders.
//! Definitions follow ros2/common_interfaces (the fields; comments and constants left
//! out), so `ros2 bag play` hands the bytes to the installed types unchanged.

use model::Pose;

use crate::cdr::Cdr;

/// Every type used, fully qualified, with its fields.
const DEFINITIONS: &[(&str, &str)] = &[
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
    ("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n"),
    (
        "std_msgs/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
    ),
    (
        "std_msgs/ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    ),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
    (
        "geometry_msgs/Quaternion",
        "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    ),
    (
        "geometry_msgs/Pose",
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    ),
    (
        "geometry_msgs/PoseStamped",
        "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
    ),
    (
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
    ),
    (
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
    ),
    (
        "geometry_msgs/TwistStamped",
        "std_msgs/Header header\ngeometry_msgs/Twist twist\n",
    ),
    (
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist twist\nfloat64[36] covariance\n",
    ),
    (
        "geometry_msgs/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    ),
    (
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    ),
    (
        "tf2_msgs/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n",
    ),
    (
        "nav_msgs/Odometry",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
    ),
    (
        "nav_msgs/Path",
        "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
    ),
    (
        "nav_msgs/MapMetaData",
        "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\ngeometry_msgs/Pose origin\n",
    ),
    (
        "nav_msgs/OccupancyGrid",
        "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data\n",
    ),
    (
        "sensor_msgs/LaserScan",
        "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n\
         float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\n\
         float32[] ranges\nfloat32[] intensities\n",
    ),
    (
        "sensor_msgs/CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data\n",
    ),
    ("visualization_msgs/UVCoordinate", "float32 u\nfloat32 v\n"),
    (
        "visualization_msgs/MeshFile",
        "string filename\nuint8[] data\n",
    ),
    (
        "visualization_msgs/Marker",
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n\
         geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n\
         builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n\
         std_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\n\
         visualization_msgs/UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\n\
         visualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials\n",
    ),
    (
        "visualization_msgs/MarkerArray",
        "visualization_msgs/Marker[] markers\n",
    ),
    (
        "diffbot_msgs/TrackingError",
        "std_msgs/Header header\nfloat64 position_error\nfloat64 heading_error\nfloat64 clearance\nfloat64 monitor_scale\n",
    ),
];

fn definition(name: &str) -> &'static str {
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, d)| *d)
        .unwrap_or_else(|| panic!("no definition of {name}"))
}

/// The types a definition's fields use (array suffixes dropped), in order.
fn uses(def: &str) -> impl Iterator<Item = &str> {
    def.lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(|t| t.split('[').next().unwrap_or(t))
        .filter(|t| t.contains('/'))
}

/// The `ros2msg` schema of `name` (as `pkg/msg/Type` or `pkg/Type`): its definition,
/// then each type it uses, directly or not, once, after a line of 80 `=` and `MSG:`.
pub fn schema(name: &str) -> String {
    let short = name.replace("/msg/", "/");
    let mut out = definition(&short).to_string();
    let mut seen = vec![short.clone()];
    let mut todo: Vec<String> = uses(definition(&short)).map(str::to_string).collect();
    todo.reverse();
    while let Some(t) = todo.pop() {
        if seen.contains(&t) {
            continue;
        }
        let def = definition(&t);
        out.push_str(&"=".repeat(80));
        out.push_str(&format!("\nMSG: {t}\n{def}"));
        let mut more: Vec<String> = uses(def).map(str::to_string).collect();
        more.reverse();
        todo.extend(more);
        seen.push(t);
    }
    out
}

/// `builtin_interfaces/Time` of `t` seconds of simulation time.
pub(crate) fn time(c: &mut Cdr, t: f64) {
    let (sec, nanosec) = stamp(t);
    c.i32(sec);
    c.u32(nanosec);
}

/// Whole seconds and nanoseconds of `t` (≥ 0).
pub(crate) fn stamp(t: f64) -> (i32, u32) {
    let ns = (t.max(0.0) * 1e9).round() as u64;
    let sec = i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX);
    (sec, (ns % 1_000_000_000) as u32)
}

pub(crate) fn header(c: &mut Cdr, t: f64, frame: &str) {
    time(c, t);
    c.string(frame);
}

fn point(c: &mut Cdr, x: f64, y: f64) {
    c.f64(x);
    c.f64(y);
    c.f64(0.0);
}

/// A planar pose: z = 0, the yaw as a quaternion about z.
pub(crate) fn pose(c: &mut Cdr, p: Pose) {
    point(c, p.x, p.y);
    let (s, w) = (p.theta / 2.0).sin_cos();
    for q in [0.0, 0.0, s, w] {
        c.f64(q);
    }
}

fn vector3(c: &mut Cdr, v: [f64; 3]) {
    for x in v {
        c.f64(x);
    }
}

/// A planar twist: v along x, ω about z.
pub(crate) fn twist(c: &mut Cdr, v: f64, omega: f64) {
    vector3(c, [v, 0.0, 0.0]);
    vector3(c, [0.0, 0.0, omega]);
}

/// `float64[36]` of zeros: covariance not estimated.
fn no_covariance(c: &mut Cdr) {
    for _ in 0..36 {
        c.f64(0.0);
    }
}

/// `nav_msgs/Odometry`.
pub(crate) fn odometry(c: &mut Cdr, t: f64, frames: (&str, &str), p: Pose, vw: (f64, f64)) {
    header(c, t, frames.0);
    c.string(frames.1);
    pose(c, p);
    no_covariance(c);
    twist(c, vw.0, vw.1);
    no_covariance(c);
}

/// `geometry_msgs/TransformStamped` of `child` in `parent` at planar pose `p`.
pub(crate) fn transform(c: &mut Cdr, t: f64, parent: &str, child: &str, p: Pose) {
    header(c, t, parent);
    c.string(child);
    pose(c, p);
}

fn color(c: &mut Cdr, rgba: [f32; 4]) {
    for x in rgba {
        c.f32(x);
    }
}

/// Marker types used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shape {
    Cube = 1,
    Cylinder = 3,
    LineStrip = 4,
    LineList = 5,
}

/// One `visualization_msgs/Marker`, in the `map` frame.
#[derive(Debug, Clone)]
pub(crate) struct Marker {
    pub ns: &'static str,
    pub id: i32,
    pub shape: Shape,
    pub pose: Pose,
    pub scale: [f64; 3],
    pub color: [f32; 4],
    pub points: Vec<[f64; 2]>,
}

pub(crate) fn marker(c: &mut Cdr, t: f64, m: &Marker) {
    header(c, t, "map");
    c.string(m.ns);
    c.i32(m.id);
    c.i32(m.shape as i32);
    c.i32(0); // ADD
    pose(c, m.pose);
    vector3(c, m.scale);
    color(c, m.color);
    c.i32(0); // lifetime 0: for ever
    c.u32(0);
    c.bool(false);
    c.len(m.points.len());
    for p in &m.points {
        point(c, p[0], p[1]);
    }
    c.len(0); // colors
    c.string(""); // texture_resource
    header(c, t, ""); // texture: no image
    c.string("");
    c.bytes(&[]);
    c.len(0); // uv_coordinates
    c.string(""); // text
    c.string(""); // mesh_resource
    c.string(""); // mesh_file
    c.bytes(&[]);
    c.bool(false);
}

/// `sensor_msgs/LaserScan` of `scan` in `frame`, taken over `scan_time` seconds with
/// `range` = (min, max) metres.
pub(crate) fn laser_scan(
    c: &mut Cdr,
    scan: &lidar::Scan,
    frame: &str,
    range: (f64, f64),
    scan_time: f64,
) {
    header(c, scan.time, frame);
    let n = scan.ranges.len();
    let last = scan.angle_min + scan.angle_increment * n.saturating_sub(1) as f64;
    for x in [scan.angle_min, last, scan.angle_increment] {
        c.f32(x as f32);
    }
    // The beams are cast at one instant.
    c.f32(0.0);
    c.f32(scan_time as f32);
    c.f32(range.0 as f32);
    c.f32(range.1 as f32);
    c.len(n);
    for r in &scan.ranges {
        c.f32(*r);
    }
    c.len(0);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_carry_every_type_they_use_once() {
        let s = schema("nav_msgs/msg/Odometry");
        assert!(s.starts_with("std_msgs/Header header\n"));
        for t in [
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "geometry_msgs/PoseWithCovariance",
            "geometry_msgs/Pose",
            "geometry_msgs/Point",
            "geometry_msgs/Quaternion",
            "geometry_msgs/TwistWithCovariance",
            "geometry_msgs/Twist",
            "geometry_msgs/Vector3",
        ] {
            assert_eq!(s.matches(&format!("MSG: {t}\n")).count(), 1, "{t} in\n{s}");
        }
        assert!(!s.contains("MSG: nav_msgs/Odometry"));
    }

    #[test]
    fn stamps_split_into_seconds_and_nanoseconds() {
        assert_eq!(stamp(0.0), (0, 0));
        assert_eq!(stamp(1.25), (1, 250_000_000));
        assert_eq!(stamp(59.999_999_999_9), (60, 0));
    }
}
