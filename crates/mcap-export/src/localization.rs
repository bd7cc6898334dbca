//! AMCL's topics in a run's bag: the estimate with its covariance, and the particles, as
//! nav2_amcl publishes them.

use crate::{Bag, ExportError};

/// AMCL's topics, one message per update: the estimate with its covariance, and the
/// particles.
pub(crate) fn write(bag: &mut Bag, snapshots: &[sim::Snapshot]) -> Result<(), ExportError> {
    if snapshots.is_empty() {
        return Ok(());
    }
    let pose = bag.open(
        "/amcl_pose",
        "geometry_msgs/msg/PoseWithCovarianceStamped",
        false,
    )?;
    let cloud = bag.open("/particle_cloud", "geometry_msgs/msg/PoseArray", false)?;
    for s in snapshots {
        // (x, y, θ) into ROS's 6×6 over (x, y, z, roll, pitch, yaw).
        let mut covariance = [0.0; 36];
        for (i, a) in [0usize, 1, 5].into_iter().enumerate() {
            for (j, b) in [0usize, 1, 5].into_iter().enumerate() {
                covariance[6 * a + b] = s.covariance[3 * i + j];
            }
        }
        let m = ros2_msgs::geometry_msgs::PoseWithCovarianceStamped {
            header: ros2_bridge::header(s.t, "map"),
            pose: ros2_msgs::geometry_msgs::PoseWithCovariance {
                pose: ros2_bridge::pose_to_ros(s.pose),
                covariance,
            },
        };
        bag.put(pose, s.t, &m)?;
        let m = ros2_msgs::geometry_msgs::PoseArray {
            header: ros2_bridge::header(s.t, "map"),
            poses: s
                .cloud
                .iter()
                .map(|&p| ros2_bridge::pose_to_ros(p))
                .collect(),
        };
        bag.put(cloud, s.t, &m)?;
    }
    Ok(())
}
