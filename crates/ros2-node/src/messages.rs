//! The node's own messages: the path it follows, its local layer, its localizer's pose,
//! particles and map → odom, and what it was sent read in: the map into a world to plan
//! on, an initial pose with its covariance.

use model::{Path, Pose};
use nalgebra::Matrix3;
use navigation::LocalLayer;
use planning::{GridObstacles, World};
use ros2_msgs::geometry_msgs::{PoseArray, PoseWithCovariance, PoseWithCovarianceStamped};
use ros2_msgs::nav_msgs::{MapMetaData, OccupancyGrid, Path as PathMsg};
use ros2_msgs::tf2_msgs::TFMessage;

use crate::MAX_CLOUD;

/// Where (x, y, θ) sit in ROS's 6×6 covariance over (x, y, z, roll, pitch, yaw).
const PLANAR: [usize; 3] = [0, 1, 5];

/// Most poses a `/plan` carries: a long path is thinned to this many, its ends kept.
const MAX_PLAN_POSES: usize = 5000;

/// `path` as `/plan`, in the map frame.
pub fn path(now: f64, path: &Path) -> PathMsg {
    let samples = path.samples();
    let step = samples.len().div_ceil(MAX_PLAN_POSES).max(1);
    let mut poses: Vec<_> = samples
        .iter()
        .step_by(step)
        .map(|s| ros2_bridge::pose_stamped(now, "map", s.pose))
        .collect();
    if !(samples.len() - 1).is_multiple_of(step)
        && let Some(last) = samples.last()
    {
        poses.push(ros2_bridge::pose_stamped(now, "map", last.pose));
    }
    PathMsg {
        header: ros2_bridge::header(now, "map"),
        poses,
    }
}

/// The local layer as an occupancy grid in the map frame: 100 where something the map
/// lacks was seen, 0 elsewhere.
pub fn layer(now: f64, layer: &LocalLayer) -> OccupancyGrid {
    let (corner, n, resolution, marked) = layer.grid();
    let side = u32::try_from(n).unwrap_or(u32::MAX);
    OccupancyGrid {
        header: ros2_bridge::header(now, "map"),
        info: MapMetaData {
            map_load_time: ros2_msgs::builtin_interfaces::Time::from_secs_f64(now),
            resolution: resolution as f32,
            width: side,
            height: side,
            origin: ros2_bridge::pose_to_ros(model::Pose::new(corner[0], corner[1], 0.0)),
        },
        data: marked.iter().map(|&m| if m { 100 } else { 0 }).collect(),
    }
}

/// A `/map` as the world the planner plans on, with map_server's thresholds; unknown
/// cells free or not.
///
/// # Errors
/// [`ros2_bridge::MapError`] for a map that cannot be read.
pub fn world(msg: &OccupancyGrid, unknown_is_free: bool) -> Result<World, ros2_bridge::MapError> {
    let grid = ros2_bridge::map_from_ros(msg, ros2_bridge::Thresholds::MAP_SERVER)?;
    Ok(World::on_map(
        GridObstacles::new(grid, unknown_is_free),
        vec![],
    ))
}

/// The localizer's estimate as `/amcl_pose`, in the map frame.
pub fn amcl_pose(now: f64, s: &sim::Snapshot) -> PoseWithCovarianceStamped {
    let mut covariance = [0.0; 36];
    for (i, a) in PLANAR.into_iter().enumerate() {
        for (j, b) in PLANAR.into_iter().enumerate() {
            covariance[6 * a + b] = s.covariance[3 * i + j];
        }
    }
    PoseWithCovarianceStamped {
        header: ros2_bridge::header(now, "map"),
        pose: PoseWithCovariance {
            pose: ros2_bridge::pose_to_ros(s.pose),
            covariance,
        },
    }
}

/// The localizer's particles as `/particle_cloud`: at most [`MAX_CLOUD`], every k-th.
pub fn particle_cloud(now: f64, s: &sim::Snapshot) -> PoseArray {
    let stride = s.cloud.len().div_ceil(MAX_CLOUD).max(1);
    PoseArray {
        header: ros2_bridge::header(now, "map"),
        poses: s
            .cloud
            .iter()
            .step_by(stride)
            .map(|&p| ros2_bridge::pose_to_ros(p))
            .collect(),
    }
}

/// map → odom for `/tf`.
pub fn map_to_odom(now: f64, map_to_odom: Pose) -> TFMessage {
    TFMessage {
        transforms: vec![ros2_bridge::transform(now, "map", "odom", map_to_odom)],
    }
}

/// An `/initialpose`: the pose, and the covariance of (x, y, θ) (the 6×6's rows and
/// columns 0, 1 and 5), as sent, to be checked by whoever takes it.
pub fn initial_pose(msg: &PoseWithCovarianceStamped) -> (Pose, Matrix3<f64>) {
    let p = &msg.pose.pose;
    // pose_from_ros reads a broken quaternion as heading 0: a NaN position stays NaN.
    let pose = ros2_bridge::pose_from_ros(p);
    let c = &msg.pose.covariance;
    let covariance = Matrix3::from_fn(|i, j| c[6 * PLANAR[i] + PLANAR[j]]);
    (pose, covariance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::{Command, PathSample};

    #[test]
    fn a_long_plan_is_thinned_but_keeps_both_ends() {
        let samples: Vec<PathSample> = (0..12_345)
            .map(|k| PathSample {
                t: k as f64 * 0.01,
                pose: Pose::new(k as f64 * 0.001, 0.0, 0.0),
                command: Command::new(0.1, 0.0),
            })
            .collect();
        let p = Path::new(samples).unwrap();
        let msg = path(3.0, &p);
        assert!(msg.poses.len() <= MAX_PLAN_POSES + 1, "{}", msg.poses.len());
        assert_eq!(msg.poses[0].pose.position.x, 0.0);
        let last = msg.poses.last().unwrap().pose.position.x;
        assert!((last - 12.344).abs() < 1e-9, "{last}");
        assert_eq!(msg.header.frame_id, "map");
    }

    #[test]
    fn the_covariance_goes_to_rows_and_columns_0_1_and_5_and_back() {
        let s = sim::Snapshot {
            t: 1.0,
            pose: Pose::new(1.0, 2.0, 0.5),
            covariance: [1.0, 2.0, 3.0, 2.0, 4.0, 5.0, 3.0, 5.0, 6.0],
            map_to_odom: Pose::new(0.0, 0.0, 0.0),
            confidence: "localized",
            hypotheses: 1,
            particles: 2,
            cloud: vec![Pose::new(1.0, 2.0, 0.5); 1234],
        };
        let msg = amcl_pose(1.0, &s);
        assert_eq!(msg.pose.covariance[6 * 5 + 1], 5.0);
        assert_eq!(msg.pose.covariance[6 * 2 + 2], 0.0);
        let (pose, c) = initial_pose(&msg);
        assert!(pose.distance(&s.pose) < 1e-9);
        assert_eq!(c[(2, 2)], 6.0);
        assert_eq!(c[(0, 2)], 3.0);
        let cloud = particle_cloud(1.0, &s);
        assert!(cloud.poses.len() <= MAX_CLOUD && cloud.poses.len() > MAX_CLOUD * 4 / 5);
        assert_eq!(cloud.header.frame_id, "map");
    }
}
