//! The node's own messages: the path it follows, its local layer, and the map it was sent
//! read into a world to plan on.

use model::Path;
use navigation::LocalLayer;
use planning::{GridObstacles, World};
use ros2_msgs::nav_msgs::{MapMetaData, OccupancyGrid, Path as PathMsg};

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

#[cfg(test)]
mod tests {
    use super::*;
    use model::{Command, PathSample, Pose};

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
}
