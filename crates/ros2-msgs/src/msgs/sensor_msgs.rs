//! `sensor_msgs`: lidar scans, joint states, compressed images.

use super::std_msgs::Header;
use crate::field::message;

message! {
    /// `sensor_msgs/msg/LaserScan`: ranges counter-clockwise from `angle_min`.
    #[derive(Default)]
    LaserScan = "sensor_msgs/msg/LaserScan" {
        header: Header,
        angle_min: f32,
        angle_max: f32,
        angle_increment: f32,
        time_increment: f32,
        scan_time: f32,
        range_min: f32,
        range_max: f32,
        ranges: Vec<f32>,
        intensities: Vec<f32>,
    }

    /// `sensor_msgs/msg/JointState`.
    #[derive(Default)]
    JointState = "sensor_msgs/msg/JointState" {
        header: Header,
        name: Vec<String>,
        position: Vec<f64>,
        velocity: Vec<f64>,
        effort: Vec<f64>,
    }

    /// `sensor_msgs/msg/CompressedImage`.
    #[derive(Default)]
    CompressedImage = "sensor_msgs/msg/CompressedImage" {
        header: Header,
        format: String,
        data: Vec<u8>,
    }
}
