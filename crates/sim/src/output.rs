//! What a run leaves: its summary from the rows, and the track log and scans as CSV.

use super::*;

pub(crate) fn summarize(
    rows: &[Row],
    goal: Pose,
    reached: bool,
    first_contact: Option<f64>,
    travelled: f64,
    tracking_duration: f64,
    rate_hz: f64,
) -> Summary {
    let last = rows.last().expect("a run logs at least one row");
    let n = rows.len() as f64;
    let errors = rows.iter().map(Row::position_error);
    let drift = rows.iter().map(|r| r.pose.distance(&r.odometry));
    Summary {
        reached,
        collided: first_contact.is_some(),
        final_position_error: last.pose.distance(&goal),
        final_heading_error: wrap_angle(goal.theta - last.pose.theta),
        mean_position_error: errors.clone().sum::<f64>() / n,
        peak_position_error: errors.clone().fold(0.0, f64::max),
        rms_position_error: (errors.map(|e| e * e).sum::<f64>() / n).sqrt(),
        min_clearance: rows
            .iter()
            .map(|r| r.clearance)
            .fold(f64::INFINITY, f64::min),
        duration: last.t,
        tracking_duration,
        first_contact_time: first_contact,
        distance_travelled: travelled,
        rows: rows.len(),
        rate_hz,
        backend: Backend::Kinematic,
        seed: 0,
        final_odometry_drift: last.pose.distance(&last.odometry),
        peak_odometry_drift: drift.fold(0.0, f64::max),
        peak_slip_speed: 0.0,
        peak_skid_speed: 0.0,
        omega_variation_per_metre: rows
            .windows(2)
            .map(|w| (w[1].command.omega - w[0].command.omega).abs())
            .sum::<f64>()
            / travelled.max(1e-9),
        fault: None,
        fault_time: None,
        kidnapped: None,
        monitor: None,
        walkers: None,
        gave_up: None,
        gave_up_time: None,
        localization: None,
    }
}

impl Run {
    /// The recorded scans as CSV ([`lidar::to_csv`]), one row per scan.
    pub fn scans_csv(&self) -> String {
        let beams = self.scans.first().map_or(0, |s| s.ranges.len());
        lidar::to_csv(&self.scans, beams)
    }

    /// The track log (contract §7): [`TRACK_HEADER`], then one line per row, numbers in
    /// shortest round-trip form. Under a collision monitor, [`MONITOR_COLUMNS`] follow:
    /// what the robot was doing and how the monitor scaled the command; when it
    /// localized, [`LOCALIZATION_COLUMNS`]: the estimate.
    pub fn to_csv(&self) -> String {
        let monitored = self.summary.monitor.is_some();
        let localized = self.summary.localization.is_some();
        let mut out = String::with_capacity(220 * (self.rows.len() + 1));
        out.push_str(TRACK_HEADER);
        for (on, columns) in [
            (monitored, MONITOR_COLUMNS),
            (localized, LOCALIZATION_COLUMNS),
        ] {
            if on {
                out.push(',');
                out.push_str(columns);
            }
        }
        out.push('\n');
        for r in &self.rows {
            // Point B is where the controller put it: ahead of the pose it was given.
            let given = r.estimate.unwrap_or(r.odometry);
            let (bx, by) = if r.phase == Phase::Tracking {
                given.point_ahead(r.b)
            } else {
                (r.pose.x, r.pose.y)
            };
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.t,
                r.pose.x,
                r.pose.y,
                r.pose.theta,
                r.reference.x,
                r.reference.y,
                r.reference.theta,
                r.command.v,
                r.command.omega,
                r.position_error(),
                r.heading_error(),
                // contract §7 knows two phases; after a fault the robot is brought to rest,
                // the last phase of a run (the summary names the fault).
                if r.phase == Phase::Fault {
                    Phase::Posture.as_str()
                } else {
                    r.phase.as_str()
                },
                r.requested.v,
                r.requested.omega,
                r.actual.v,
                r.actual.omega,
                r.b,
                bx,
                by,
                r.odometry.x,
                r.odometry.y,
                r.odometry.theta,
                r.clearance
            );
            if monitored {
                out.pop();
                let _ = writeln!(out, ",{},{}", r.activity.as_str(), r.monitor_scale);
            }
            if localized {
                out.pop();
                let e = r.estimate.unwrap_or(r.odometry);
                let _ = writeln!(out, ",{},{},{}", e.x, e.y, e.theta);
            }
        }
        out
    }
}
