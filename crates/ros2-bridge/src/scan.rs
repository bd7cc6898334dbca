//! Lidar scans as `sensor_msgs/LaserScan`, both ways. diffbot's ranges follow REP 117
//! (−∞ too near, +∞ no return, NaN dropped); a real driver's may not (the LDS-01's sends 0
//! for no return), so a scan read off the wire is brought to REP 117 first.

use lidar::Scan;
use model::Pose;
use ros2_msgs::sensor_msgs::LaserScan;

use crate::{header, seconds};

/// A LaserScan diffbot cannot use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScanError {
    /// A field that must be a finite number (and a positive one for the increment).
    #[error("LaserScan {field} must be a finite number{}, got {value}", if *.field == "angle_increment" { " other than 0" } else { "" })]
    Bad {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

/// `scan` as a LaserScan in `frame`, taken over `scan_time` seconds with ranges limited to
/// `range` = (min, max) metres.
pub fn scan_to_ros(scan: &Scan, frame: &str, range: (f64, f64), scan_time: f64) -> LaserScan {
    let n = scan.ranges.len();
    let last = scan.angle_min + scan.angle_increment * n.saturating_sub(1) as f64;
    LaserScan {
        header: header(scan.time, frame),
        angle_min: scan.angle_min as f32,
        angle_max: last as f32,
        angle_increment: scan.angle_increment as f32,
        // The beams are cast at one instant.
        time_increment: 0.0,
        scan_time: scan_time as f32,
        range_min: range.0 as f32,
        range_max: range.1 as f32,
        ranges: scan.ranges.clone(),
        intensities: Vec::new(),
    }
}

/// A LaserScan read off the wire as a [`Scan`] taken from `pose` (where the body says
/// the robot was), its ranges brought to REP 117: a finite range below `range_min` (a
/// driver's 0 for no return, or noise) is dropped (NaN), one above `range_max` is no
/// return (+∞); ±∞ and NaN stay as they are.
///
/// # Errors
/// [`ScanError`] for an angle or a range limit that is not a finite number, or a zero
/// angle increment.
pub fn scan_from_ros(msg: &LaserScan, pose: Pose) -> Result<Scan, ScanError> {
    let finite = |field: &'static str, v: f32| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ScanError::Bad {
                field,
                value: f64::from(v),
            })
        }
    };
    let angle_min = finite("angle_min", msg.angle_min)?;
    let increment = finite("angle_increment", msg.angle_increment)?;
    if increment == 0.0 {
        return Err(ScanError::Bad {
            field: "angle_increment",
            value: 0.0,
        });
    }
    let (lo, hi) = (
        finite("range_min", msg.range_min)?,
        finite("range_max", msg.range_max)?,
    );
    let ranges = msg
        .ranges
        .iter()
        .map(|&r| match r {
            r if !r.is_finite() => r,
            r if r < lo => f32::NAN,
            r if r > hi => f32::INFINITY,
            r => r,
        })
        .collect();
    Ok(Scan {
        time: seconds(&msg.header.stamp),
        pose,
        angle_min: f64::from(angle_min),
        angle_increment: f64::from(increment),
        ranges,
    })
}
