//! The message types, one module per ROS 2 package, fields named and ordered as in
//! ros2/common_interfaces, ros2/rcl_interfaces and ros2/geometry2.

pub mod builtin_interfaces;
pub mod geometry_msgs;
pub mod nav_msgs;
pub mod rosgraph_msgs;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod visualization_msgs;
