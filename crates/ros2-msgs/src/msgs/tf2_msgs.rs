//! `tf2_msgs`: what `/tf` and `/tf_static` carry.

use super::geometry_msgs::TransformStamped;
use crate::field::message;

message! {
    /// `tf2_msgs/msg/TFMessage`.
    #[derive(Default)]
    TFMessage = "tf2_msgs/msg/TFMessage" { transforms: Vec<TransformStamped> }
}
