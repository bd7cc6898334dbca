//! `std_msgs`: the header every stamped message opens with, colours, strings.

use super::builtin_interfaces::Time;
use crate::field::message;

message! {
    /// `std_msgs/msg/Header`: when and in which frame.
    #[derive(Default)]
    Header = "std_msgs/msg/Header" {
        /// When the data was taken.
        stamp: Time,
        /// The frame it is in.
        frame_id: std::string::String,
    }

    /// `std_msgs/msg/ColorRGBA`: a colour, each channel in 0…1.
    #[derive(Default, Copy)]
    ColorRGBA = "std_msgs/msg/ColorRGBA" {
        /// Red.
        r: f32,
        /// Green.
        g: f32,
        /// Blue.
        b: f32,
        /// Opacity.
        a: f32,
    }

    /// `std_msgs/msg/String`.
    #[derive(Default)]
    String = "std_msgs/msg/String" {
        /// The text.
        data: std::string::String,
    }
}

impl Header {
    /// A header at `stamp` in `frame_id`.
    pub fn new(stamp: Time, frame_id: impl Into<std::string::String>) -> Self {
        Self {
            stamp,
            frame_id: frame_id.into(),
        }
    }
}
