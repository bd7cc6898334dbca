//! How a path drives, beside how far it keeps: the turns on the spot it makes and how much
//! longer it takes than its length at full speed would.
//!
//! ```
//! use planning::shape::shape;
//! use planning::{Path, Robot};
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! // Turn on the spot for a second, then drive 1 m at full speed.
//! let v = robot.v_max;
//! let text = format!("t,x,y,theta,v,omega\n0,0,0,0,0,1\n1,0,0,1,{v},0\n{},{},{},1,0,0\n", 1.0 + 1.0 / v, 1f64.cos(), 1f64.sin());
//! let path = Path::from_csv(&text).unwrap();
//! let s = shape(&path, &robot);
//! assert_eq!((s.turns_in_place, s.turns_on_the_way), (1, 0)); // the start asked for it
//! assert!((s.time_ratio - (1.0 + 1.0 / v) / (1.0 / v)).abs() < 1e-9);
//! ```

use model::{Path, Robot};

/// How a path drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathShape {
    /// Turns on the spot: runs of samples that turn without driving, each counted once.
    pub turns_in_place: usize,
    /// Those of them between the first and the last forward motion: the turns neither
    /// the start's heading nor the goal's asked for.
    pub turns_on_the_way: usize,
    /// The path's duration over its length at `v_max` (∞ for a path that does not move).
    pub time_ratio: f64,
}

/// The shape of `path` for `robot`.
pub fn shape(path: &Path, robot: &Robot) -> PathShape {
    let samples = path.samples();
    let forward = |s: &&model::PathSample| s.command.v != 0.0;
    let first = samples.iter().position(|s| forward(&s));
    let last = samples.iter().rposition(|s| forward(&s));
    let (mut turns, mut on_the_way) = (0, 0);
    let mut turning = false;
    for (k, s) in samples.iter().enumerate() {
        let now = s.command.v == 0.0 && s.command.omega != 0.0;
        if now && !turning {
            turns += 1;
            if first.is_some_and(|f| f < k) && last.is_some_and(|l| k < l) {
                on_the_way += 1;
            }
        }
        turning = now;
    }
    let length = path.length();
    PathShape {
        turns_in_place: turns,
        turns_on_the_way: on_the_way,
        time_ratio: if length > 0.0 {
            path.duration() / (length / robot.v_max)
        } else {
            f64::INFINITY
        },
    }
}
