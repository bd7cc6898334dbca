//! `rosgraph_msgs`: simulation time on `/clock`.

use super::builtin_interfaces::Time;
use crate::field::message;

message! {
    /// `rosgraph_msgs/msg/Clock`.
    #[derive(Default, Copy)]
    Clock = "rosgraph_msgs/msg/Clock" { clock: Time }
}
