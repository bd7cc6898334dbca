//! diffbot's types to and from ROS 2 messages, as the ROS 2 node (the pilot on a real
//! robot) and the simulator as a ROS 2 body exchange them: a planar [`model::Pose`] is a
//! `geometry_msgs/Pose` with its heading as a rotation about z, a [`model::Command`] a
//! `geometry_msgs/Twist`, odometry a `nav_msgs/Odometry`, and a [`lidar::Scan`] a
//! `sensor_msgs/LaserScan` with REP 117's ranges, and a map a `nav_msgs/OccupancyGrid`.
//!
//! ```
//! use model::{Command, Pose};
//! let pose = Pose::new(1.0, 2.0, 0.5);
//! let back = ros2_bridge::pose_from_ros(&ros2_bridge::pose_to_ros(pose));
//! assert!((back.theta - 0.5).abs() < 1e-12 && back.x == 1.0);
//! let twist = ros2_bridge::twist(Command::new(0.2, -0.4));
//! assert_eq!(ros2_bridge::command(&twist), Command::new(0.2, -0.4));
//! ```
#![warn(missing_docs)]

mod map;
mod scan;

use model::{Command, Pose};
use ros2_msgs::builtin_interfaces::Time;
use ros2_msgs::geometry_msgs as geo;
use ros2_msgs::nav_msgs::Odometry;
use ros2_msgs::std_msgs::Header;

pub use map::{MapError, Thresholds, map_from_ros, map_to_ros, occupancy, world_to_ros};
pub use scan::{ScanError, scan_from_ros, scan_to_ros};

/// A planar pose as a ROS pose: z = 0, the heading a rotation about z.
pub fn pose_to_ros(p: Pose) -> geo::Pose {
    geo::Pose {
        position: geo::Point {
            x: p.x,
            y: p.y,
            z: 0.0,
        },
        orientation: geo::Quaternion::from_yaw(p.theta),
    }
}

/// A ROS pose seen from above: its position, and the heading of its x axis (the yaw of
/// any quaternion, normalized or not; one that is all zeros or not a number is heading 0).
pub fn pose_from_ros(p: &geo::Pose) -> Pose {
    let yaw = p.orientation.yaw();
    Pose::new(
        p.position.x,
        p.position.y,
        if yaw.is_finite() { yaw } else { 0.0 },
    )
}

/// A stamped planar pose at `t` (s) in `frame`.
pub fn pose_stamped(t: f64, frame: &str, p: Pose) -> geo::PoseStamped {
    geo::PoseStamped {
        header: header(t, frame),
        pose: pose_to_ros(p),
    }
}

/// A command as a twist: v along x, ω about z.
pub fn twist(c: Command) -> geo::Twist {
    geo::Twist {
        linear: geo::Vector3 {
            x: c.v,
            y: 0.0,
            z: 0.0,
        },
        angular: geo::Vector3 {
            x: 0.0,
            y: 0.0,
            z: c.omega,
        },
    }
}

/// The command a twist asks of a differential drive: its x speed and z turn rate (the
/// rest a unicycle cannot do).
pub fn command(t: &geo::Twist) -> Command {
    Command::new(t.linear.x, t.angular.z)
}

/// `child` at planar pose `p` in `parent`, at `t` (s): a `/tf` entry.
pub fn transform(t: f64, parent: &str, child: &str, p: Pose) -> geo::TransformStamped {
    let geo::Pose {
        position,
        orientation,
    } = pose_to_ros(p);
    geo::TransformStamped {
        header: header(t, parent),
        child_frame_id: child.to_string(),
        transform: geo::Transform {
            translation: geo::Vector3 {
                x: position.x,
                y: position.y,
                z: position.z,
            },
            rotation: orientation,
        },
    }
}

/// The frames an odometry message names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frames<'a> {
    /// The fixed frame the pose is in (`odom`).
    pub parent: &'a str,
    /// The robot's frame the twist is in (`base_footprint`).
    pub child: &'a str,
}

impl Frames<'static> {
    /// A TurtleBot3's: `odom` → `base_footprint`.
    pub const TURTLEBOT3: Self = Self {
        parent: "odom",
        child: "base_footprint",
    };
}

/// Odometry at `t` (s): `pose` in `frames.parent`, moving at `moving` in `frames.child`,
/// with zero covariances (not estimated).
pub fn odometry(t: f64, frames: Frames<'_>, pose: Pose, moving: Command) -> Odometry {
    Odometry {
        header: header(t, frames.parent),
        child_frame_id: frames.child.to_string(),
        pose: geo::PoseWithCovariance {
            pose: pose_to_ros(pose),
            ..Default::default()
        },
        twist: geo::TwistWithCovariance {
            twist: twist(moving),
            ..Default::default()
        },
    }
}

/// What odometry tells the pilot: the pose and the body's twist.
pub fn from_odometry(o: &Odometry) -> (Pose, Command) {
    (pose_from_ros(&o.pose.pose), command(&o.twist.twist))
}

/// A header at `t` (s) in `frame`.
pub fn header(t: f64, frame: &str) -> Header {
    Header::new(Time::from_secs_f64(t), frame)
}

/// A stamp in seconds.
pub fn seconds(stamp: &Time) -> f64 {
    f64::from(stamp.sec) + f64::from(stamp.nanosec) * 1e-9
}
