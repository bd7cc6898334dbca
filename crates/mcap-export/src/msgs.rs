//! The ROS 2 messages of a run that only a recording has: the obstacles, walkers and
//! tree as markers, and the tracking error. Poses, twists, odometry, transforms and scans
//! come from `ros2-bridge`, as the ROS 2 node's do; `ros2_msgs` encodes them all.

use model::Pose;
use ros2_msgs::builtin_interfaces::Duration;
use ros2_msgs::geometry_msgs::{Point, Vector3};
use ros2_msgs::sensor_msgs::CompressedImage;
use ros2_msgs::std_msgs::{ColorRGBA, Header};
use ros2_msgs::visualization_msgs::{self as viz, MeshFile};
use ros2_msgs::{CdrError, Field, Message, Reader, Writer};

pub(crate) use ros2_bridge::{header, pose_to_ros as pose};

fn vector3([x, y, z]: [f64; 3]) -> Vector3 {
    Vector3 { x, y, z }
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
    use ros2_msgs::builtin_interfaces::Time;

    #[test]
    fn stamps_split_into_seconds_and_nanoseconds() {
        let s = |t| {
            let Time { sec, nanosec } = Time::from_secs_f64(t);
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
