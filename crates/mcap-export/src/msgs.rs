//! The ROS 2 messages of a run, built from diffbot's types: planar poses and twists
//! (z = 0, rotation about z only), simulation-time stamps, zero covariance (not
//! estimated). `ros2_msgs` encodes them.

use model::Pose;
use ros2_msgs::builtin_interfaces::{Duration, Time};
use ros2_msgs::geometry_msgs::{
    self as geo, Point, PoseWithCovariance, Quaternion, TransformStamped, Twist, Vector3,
};
use ros2_msgs::nav_msgs::Odometry;
use ros2_msgs::sensor_msgs::{CompressedImage, LaserScan};
use ros2_msgs::std_msgs::{ColorRGBA, Header};
use ros2_msgs::visualization_msgs::{self as viz, MeshFile};
use ros2_msgs::{CdrError, Field, Message, Reader, Writer};

/// `builtin_interfaces/Time` of `t` seconds of simulation time (≥ 0).
pub(crate) fn time(t: f64) -> Time {
    Time::from_secs_f64(t)
}

pub(crate) fn header(t: f64, frame: &str) -> Header {
    Header::new(time(t), frame)
}

/// A planar pose: z = 0, the yaw as a quaternion about z.
pub(crate) fn pose(p: Pose) -> geo::Pose {
    geo::Pose {
        position: Point {
            x: p.x,
            y: p.y,
            z: 0.0,
        },
        orientation: Quaternion::from_yaw(p.theta),
    }
}

pub(crate) fn pose_stamped(t: f64, frame: &str, p: Pose) -> geo::PoseStamped {
    geo::PoseStamped {
        header: header(t, frame),
        pose: pose(p),
    }
}

fn vector3([x, y, z]: [f64; 3]) -> Vector3 {
    Vector3 { x, y, z }
}

/// A planar twist: v along x, ω about z.
pub(crate) fn twist(v: f64, omega: f64) -> Twist {
    Twist {
        linear: vector3([v, 0.0, 0.0]),
        angular: vector3([0.0, 0.0, omega]),
    }
}

/// `nav_msgs/Odometry` at `p` in `frames.0`, moving at `vw` in `frames.1`.
pub(crate) fn odometry(t: f64, frames: (&str, &str), p: Pose, vw: (f64, f64)) -> Odometry {
    Odometry {
        header: header(t, frames.0),
        child_frame_id: frames.1.to_string(),
        pose: PoseWithCovariance {
            pose: pose(p),
            ..Default::default()
        },
        twist: geo::TwistWithCovariance {
            twist: twist(vw.0, vw.1),
            ..Default::default()
        },
    }
}

/// `geometry_msgs/TransformStamped` of `child` in `parent` at planar pose `p`.
pub(crate) fn transform(t: f64, parent: &str, child: &str, p: Pose) -> TransformStamped {
    let geo::Pose {
        position,
        orientation,
    } = pose(p);
    TransformStamped {
        header: header(t, parent),
        child_frame_id: child.to_string(),
        transform: geo::Transform {
            translation: vector3([position.x, position.y, position.z]),
            rotation: orientation,
        },
    }
}

fn color([r, g, b, a]: [f32; 4]) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

/// Marker types used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shape {
    Cube = viz::Marker::CUBE as isize,
    Cylinder = viz::Marker::CYLINDER as isize,
    LineStrip = viz::Marker::LINE_STRIP as isize,
    LineList = viz::Marker::LINE_LIST as isize,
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

/// `m` added for ever at `t`: no texture, mesh or text.
pub(crate) fn marker(t: f64, m: &Marker) -> viz::Marker {
    viz::Marker {
        header: header(t, "map"),
        ns: m.ns.to_string(),
        id: m.id,
        r#type: m.shape as i32,
        action: viz::Marker::ADD,
        pose: pose(m.pose),
        scale: vector3(m.scale),
        color: color(m.color),
        lifetime: Duration::default(),
        frame_locked: false,
        points: m
            .points
            .iter()
            .map(|p| Point {
                x: p[0],
                y: p[1],
                z: 0.0,
            })
            .collect(),
        colors: Vec::new(),
        texture_resource: String::new(),
        texture: CompressedImage {
            header: header(t, ""),
            ..Default::default()
        },
        uv_coordinates: Vec::new(),
        text: String::new(),
        mesh_resource: String::new(),
        mesh_file: MeshFile::default(),
        mesh_use_embedded_materials: false,
    }
}

/// `sensor_msgs/LaserScan` of `scan` in `frame`, taken over `scan_time` seconds with
/// `range` = (min, max) metres.
pub(crate) fn laser_scan(
    scan: &lidar::Scan,
    frame: &str,
    range: (f64, f64),
    scan_time: f64,
) -> LaserScan {
    let n = scan.ranges.len();
    let last = scan.angle_min + scan.angle_increment * n.saturating_sub(1) as f64;
    LaserScan {
        header: header(scan.time, frame),
        angle_min: scan.angle_min as f32,
        angle_max: last as f32,
        angle_increment: scan.angle_increment as f32,
        // The beams are cast at one instant.
        time_increment: 0.0,
        scan_time: scan_time as f32,
        range_min: range.0 as f32,
        range_max: range.1 as f32,
        ranges: scan.ranges.clone(),
        intensities: Vec::new(),
    }
}

/// `diffbot_msgs/TrackingError`: how far the robot is from its reference, and the
/// monitor's speed scale, at a step.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrackingError {
    pub header: Header,
    pub position_error: f64,
    pub heading_error: f64,
    pub clearance: f64,
    pub monitor_scale: f64,
}

impl Field for TrackingError {
    const WIRE_MIN: usize = Header::WIRE_MIN + 4 * 8;
    fn encode(&self, w: &mut Writer) {
        self.header.encode(w);
        for x in [
            self.position_error,
            self.heading_error,
            self.clearance,
            self.monitor_scale,
        ] {
            w.f64(x);
        }
    }
    fn decode(r: &mut Reader<'_>) -> Result<Self, CdrError> {
        Ok(Self {
            header: Header::decode(r)?,
            position_error: r.f64()?,
            heading_error: r.f64()?,
            clearance: r.f64()?,
            monitor_scale: r.f64()?,
        })
    }
}

impl Message for TrackingError {
    const NAME: &'static str = "diffbot_msgs/msg/TrackingError";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_split_into_seconds_and_nanoseconds() {
        let s = |t| {
            let Time { sec, nanosec } = time(t);
            (sec, nanosec)
        };
        assert_eq!(s(0.0), (0, 0));
        assert_eq!(s(1.25), (1, 250_000_000));
        assert_eq!(s(59.999_999_999_9), (60, 0));
    }

    #[test]
    fn tracking_errors_round_trip() {
        let e = TrackingError {
            header: header(2.5, "map"),
            position_error: 0.1,
            heading_error: -0.2,
            clearance: 0.3,
            monitor_scale: 0.5,
        };
        assert_eq!(TrackingError::from_cdr(&e.to_cdr().unwrap()).unwrap(), e);
    }
}
