//! The frames a ROS 2 robot names (`map`, `odom`, `base_footprint`, `base_scan`) and what
//! diffbot needs of them: poses composed in the plane, the lidar's mount found along the
//! static transforms, and a scan taken off the centre brought to the centre, where the
//! collision monitor and the local layer measure from.

use std::collections::HashMap;

use lidar::Scan;
use model::Pose;

/// A transform seen from above: its translation in the plane and its yaw.
pub fn planar(t: &ros2_msgs::geometry_msgs::Transform) -> Pose {
    ros2_bridge::pose_from_ros(&ros2_msgs::geometry_msgs::Pose {
        position: ros2_msgs::geometry_msgs::Point {
            x: t.translation.x,
            y: t.translation.y,
            z: t.translation.z,
        },
        orientation: t.rotation,
    })
}

/// Whether `p` is the identity, to a micrometre and a microradian.
pub fn is_identity(p: Pose) -> bool {
    p.x.abs() < 1e-6 && p.y.abs() < 1e-6 && model::wrap_angle(p.theta).abs() < 1e-6
}

/// The static transforms seen (`/tf_static`): each child frame's parent and pose in it.
#[derive(Debug, Clone, Default)]
pub struct StaticFrames {
    parents: HashMap<String, (String, Pose)>,
}

/// Longest chain of frames followed (a loop in what was sent ends there).
const MAX_CHAIN: usize = 16;

/// At most this many static frames are kept (what a robot description holds, many times).
const MAX_FRAMES: usize = 1024;

impl StaticFrames {
    /// Takes in `child`'s pose in `parent`.
    pub fn insert(&mut self, parent: &str, child: &str, pose: Pose) {
        if self.parents.len() < MAX_FRAMES || self.parents.contains_key(child) {
            self.parents
                .insert(child.to_string(), (parent.to_string(), pose));
        }
    }

    /// `frame`'s pose in `base`, along the parents; none when the chain does not reach it.
    pub fn pose_in(&self, base: &str, frame: &str) -> Option<Pose> {
        let mut pose = Pose::new(0.0, 0.0, 0.0);
        let mut at = frame;
        for _ in 0..MAX_CHAIN {
            if at == base {
                return Some(pose);
            }
            let (parent, in_parent) = self.parents.get(at)?;
            pose = in_parent.compose(pose);
            at = parent;
        }
        None
    }
}

/// `scan`, taken by a lidar at `mount` on the robot, as the same returns seen from the
/// robot's centre: each return is moved to the centre's bearing and range, into the beam
/// nearest that bearing (the nearest return wins); a beam left without one keeps what the
/// lidar said when it saw nothing (+∞, −∞) and is dropped (NaN) otherwise.
pub fn recentre(scan: &Scan, mount: Pose) -> Scan {
    let n = scan.ranges.len();
    let mut ranges: Vec<f32> = scan
        .ranges
        .iter()
        .map(|r| if r.is_finite() { f32::NAN } else { *r })
        .collect();
    let full = scan.angle_increment.abs() * n as f64 >= std::f64::consts::TAU - 1e-6;
    for (k, &r) in scan.ranges.iter().enumerate() {
        if !r.is_finite() {
            continue;
        }
        let b = scan.bearing(k) + mount.theta;
        let r = f64::from(r);
        let p = [mount.x + r * b.cos(), mount.y + r * b.sin()];
        let bearing = p[1].atan2(p[0]);
        let Some(j) = beam_of(scan, n, full, bearing) else {
            continue;
        };
        let range = p[0].hypot(p[1]) as f32;
        // NaN (no return placed yet) or farther: the nearer return wins.
        if ranges[j].is_nan() || range < ranges[j] {
            ranges[j] = range;
        }
    }
    Scan {
        ranges,
        ..scan.clone()
    }
}

/// The beam nearest `bearing`, if the scan covers it.
fn beam_of(scan: &Scan, n: usize, full: bool, bearing: f64) -> Option<usize> {
    let mut offset = model::wrap_angle(bearing - scan.angle_min);
    if scan.angle_increment > 0.0 && offset < -scan.angle_increment / 2.0 {
        offset += std::f64::consts::TAU;
    }
    let k = (offset / scan.angle_increment).round();
    if full {
        return Some((k.rem_euclid(n as f64) as usize).min(n - 1));
    }
    (k >= 0.0 && k < n as f64).then_some(k as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mount_is_found_along_the_chain_and_a_loop_ends() {
        let mut f = StaticFrames::default();
        f.insert("base_footprint", "base_link", Pose::new(0.0, 0.0, 0.0));
        f.insert("base_link", "base_scan", Pose::new(-0.064, 0.0, 0.0));
        let m = f.pose_in("base_footprint", "base_scan").unwrap();
        assert!((m.x + 0.064).abs() < 1e-12);
        assert!(f.pose_in("base_footprint", "camera").is_none());
        f.insert("a", "b", Pose::new(0.0, 0.0, 0.0));
        f.insert("b", "a", Pose::new(0.0, 0.0, 0.0));
        assert!(f.pose_in("base_footprint", "a").is_none());
    }

    /// A scan of a wall 2 m ahead of the centre from a lidar mounted 0.1 m behind it reads,
    /// once brought to the centre, what a centred lidar reads.
    #[test]
    fn a_recentred_scan_matches_one_taken_at_the_centre() {
        let n = 360;
        let inc = std::f64::consts::TAU / n as f64;
        let wall = 2.0;
        let cast = |from: f64, k: usize| {
            let a = k as f64 * inc;
            // The wall x = wall, seen from (from, 0).
            if a.cos() > 0.3 {
                ((wall - from) / a.cos()) as f32
            } else {
                f32::INFINITY
            }
        };
        let off = Scan {
            time: 0.0,
            pose: Pose::new(0.0, 0.0, 0.0),
            angle_min: 0.0,
            angle_increment: inc,
            ranges: (0..n).map(|k| cast(-0.1, k)).collect(),
        };
        let centred = recentre(&off, Pose::new(-0.1, 0.0, 0.0));
        let mut compared = 0;
        for (k, r) in centred.ranges.iter().enumerate() {
            if r.is_finite() {
                // Every return is on the wall, in the beam of its bearing to half a beam.
                let a = k as f64 * inc;
                let x = f64::from(*r) * a.cos();
                assert!((x - wall).abs() < f64::from(*r) * inc, "beam {k}: {r}");
                compared += 1;
            }
        }
        assert!(compared > 100, "{compared}");
        assert_eq!(centred.ranges[180], f32::INFINITY);
        // Nothing moves without an offset.
        let same = recentre(&off, Pose::new(0.0, 0.0, 0.0));
        for (a, b) in same.ranges.iter().zip(&off.ranges) {
            assert!(a == b || (a - b).abs() < 1e-5, "{a} {b}");
        }
    }
}
