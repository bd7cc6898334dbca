//! `nav_msgs`: odometry, paths, occupancy grids.

use super::builtin_interfaces::Time;
use super::geometry_msgs::{Pose, PoseStamped, PoseWithCovariance, TwistWithCovariance};
use super::std_msgs::Header;
use crate::field::message;

message! {
    /// `nav_msgs/msg/Odometry`: the pose in `header.frame_id`, the twist in
    /// `child_frame_id`.
    #[derive(Default)]
    Odometry = "nav_msgs/msg/Odometry" {
        header: Header,
        child_frame_id: String,
        pose: PoseWithCovariance,
        twist: TwistWithCovariance,
    }

    /// `nav_msgs/msg/Path`.
    #[derive(Default)]
    Path = "nav_msgs/msg/Path" { header: Header, poses: Vec<PoseStamped> }

    /// `nav_msgs/msg/MapMetaData`.
    #[derive(Default)]
    MapMetaData = "nav_msgs/msg/MapMetaData" {
        /// When the map was loaded.
        map_load_time: Time,
        /// Cell size (m).
        resolution: f32,
        /// Cells per row.
        width: u32,
        /// Rows.
        height: u32,
        /// The corner of cell (0, 0) in the map frame.
        origin: Pose,
    }

    /// `nav_msgs/msg/OccupancyGrid`: row-major cells from the origin, each −1 (unknown)
    /// or 0…100 (probability of being occupied, in percent).
    #[derive(Default)]
    OccupancyGrid = "nav_msgs/msg/OccupancyGrid" {
        header: Header,
        info: MapMetaData,
        data: Vec<i8>,
    }
}
