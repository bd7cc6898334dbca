//! `geometry_msgs`: points, poses, twists, transforms.

use super::std_msgs::Header;
use crate::field::message;

message! {
    /// `geometry_msgs/msg/Vector3`.
    #[derive(Default, Copy)]
    Vector3 = "geometry_msgs/msg/Vector3" { x: f64, y: f64, z: f64 }

    /// `geometry_msgs/msg/Point`.
    #[derive(Default, Copy)]
    Point = "geometry_msgs/msg/Point" { x: f64, y: f64, z: f64 }

    /// `geometry_msgs/msg/Quaternion` (its `.msg` defaults `w` to 1; [`Default`] does too).
    #[derive(Copy)]
    Quaternion = "geometry_msgs/msg/Quaternion" { x: f64, y: f64, z: f64, w: f64 }

    /// `geometry_msgs/msg/Pose`.
    #[derive(Default, Copy)]
    Pose = "geometry_msgs/msg/Pose" {
        /// Where.
        position: Point,
        /// Which way.
        orientation: Quaternion,
    }

    /// `geometry_msgs/msg/PoseStamped`.
    #[derive(Default)]
    PoseStamped = "geometry_msgs/msg/PoseStamped" { header: Header, pose: Pose }

    /// `geometry_msgs/msg/PoseArray`, as AMCL's `/particle_cloud` carries it.
    #[derive(Default)]
    PoseArray = "geometry_msgs/msg/PoseArray" { header: Header, poses: Vec<Pose> }

    /// `geometry_msgs/msg/PoseWithCovariance`.
    #[derive(Copy)]
    PoseWithCovariance = "geometry_msgs/msg/PoseWithCovariance" {
        /// The pose.
        pose: Pose,
        /// Row-major 6×6 covariance of (x, y, z, rotation about x, y, z).
        covariance: [f64; 36],
    }

    /// `geometry_msgs/msg/PoseWithCovarianceStamped`, as `/initialpose` carries it.
    #[derive(Default)]
    PoseWithCovarianceStamped = "geometry_msgs/msg/PoseWithCovarianceStamped" {
        header: Header,
        pose: PoseWithCovariance,
    }

    /// `geometry_msgs/msg/Twist`.
    #[derive(Default, Copy)]
    Twist = "geometry_msgs/msg/Twist" {
        /// Linear velocity (m/s).
        linear: Vector3,
        /// Angular velocity (rad/s).
        angular: Vector3,
    }

    /// `geometry_msgs/msg/TwistStamped`.
    #[derive(Default)]
    TwistStamped = "geometry_msgs/msg/TwistStamped" { header: Header, twist: Twist }

    /// `geometry_msgs/msg/TwistWithCovariance`.
    #[derive(Copy)]
    TwistWithCovariance = "geometry_msgs/msg/TwistWithCovariance" {
        /// The twist.
        twist: Twist,
        /// Row-major 6×6 covariance of (x, y, z, rotation about x, y, z).
        covariance: [f64; 36],
    }

    /// `geometry_msgs/msg/Transform`.
    #[derive(Default, Copy)]
    Transform = "geometry_msgs/msg/Transform" {
        translation: Vector3,
        rotation: Quaternion,
    }

    /// `geometry_msgs/msg/TransformStamped`: `child_frame_id` in `header.frame_id`.
    #[derive(Default)]
    TransformStamped = "geometry_msgs/msg/TransformStamped" {
        header: Header,
        child_frame_id: String,
        transform: Transform,
    }
}

impl Default for Quaternion {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Self = Self {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// A rotation of `yaw` about z.
    pub fn from_yaw(yaw: f64) -> Self {
        let (s, w) = (yaw / 2.0).sin_cos();
        Self {
            x: 0.0,
            y: 0.0,
            z: s,
            w,
        }
    }

    /// The rotation about z, for a quaternion that turns about z only (any norm).
    pub fn yaw(&self) -> f64 {
        let siny = 2.0 * (self.w * self.z + self.x * self.y);
        let cosy = self.w * self.w + self.x * self.x - self.y * self.y - self.z * self.z;
        siny.atan2(cosy)
    }
}

impl Default for PoseWithCovariance {
    fn default() -> Self {
        Self {
            pose: Pose::default(),
            covariance: [0.0; 36],
        }
    }
}

impl Default for TwistWithCovariance {
    fn default() -> Self {
        Self {
            twist: Twist::default(),
            covariance: [0.0; 36],
        }
    }
}
