//! A run that localizes: the filter's moments kept for the bag and the figures, and the
//! summary of how far its estimate was from the truth.

use localization::Localizer;
use model::{Pose, wrap_angle};
use serde::Serialize;

use crate::{Row, TrackLogError};

/// Most particles a [`Snapshot`] keeps (every k-th, in the filter's order).
pub const SNAPSHOT_PARTICLES: usize = 200;

/// The localization file's header (`NAME.localization.csv`): one row per update, the
/// covariance's upper triangle, map → odom, and the cloud as `x:y:theta` joined by `;`.
pub const LOCALIZATION_HEADER: &str = "t,x,y,theta,cov_xx,cov_xy,cov_xtheta,cov_yy,cov_ytheta,cov_thetatheta,\
map_odom_x,map_odom_y,map_odom_theta,confidence,hypotheses,particles,cloud";

/// The confidences a file (or a summary) may name.
pub const CONFIDENCES: [&str; 3] = ["localized", "ambiguous", "searching"];

/// The position error under which the estimate counts as converged (m).
pub const CONVERGED_ERROR: f64 = 0.1;

/// The filter just after one of its updates.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// When (s).
    pub t: f64,
    /// The estimate (map frame).
    pub pose: Pose,
    /// Its covariance of (x, y, θ), row by row.
    pub covariance: [f64; 9],
    /// map → odom after the update.
    pub map_to_odom: Pose,
    /// How far to trust it ([`localization::Confidence::as_str`]).
    pub confidence: &'static str,
    /// The hypotheses it holds.
    pub hypotheses: usize,
    /// How many particles it had.
    pub particles: usize,
    /// Up to [`SNAPSHOT_PARTICLES`] of them.
    pub cloud: Vec<Pose>,
}

impl Snapshot {
    /// The localizer's state at `t`; none before it has an estimate.
    pub fn of(localizer: &Localizer, t: f64) -> Option<Self> {
        let e = localizer.estimate()?;
        let particles = localizer.particles();
        let stride = particles.len().div_ceil(SNAPSHOT_PARTICLES).max(1);
        let mut covariance = [0.0; 9];
        for (k, v) in covariance.iter_mut().enumerate() {
            *v = e.covariance[(k / 3, k % 3)];
        }
        Some(Self {
            t,
            pose: e.pose,
            covariance,
            map_to_odom: localizer.map_to_odom(),
            confidence: e.confidence.as_str(),
            hypotheses: e.hypotheses.len(),
            particles: particles.len(),
            cloud: particles.iter().step_by(stride).map(|p| p.pose).collect(),
        })
    }
}

/// The localization file of `snapshots` ([`LOCALIZATION_HEADER`]), numbers in shortest
/// round-trip form.
pub fn snapshots_csv(snapshots: &[Snapshot]) -> String {
    use std::fmt::Write as _;
    let mut out = String::from(LOCALIZATION_HEADER);
    out.push('\n');
    for s in snapshots {
        let c = &s.covariance;
        let m = s.map_to_odom;
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},",
            s.t,
            s.pose.x,
            s.pose.y,
            s.pose.theta,
            c[0],
            c[1],
            c[2],
            c[4],
            c[5],
            c[8],
            m.x,
            m.y,
            m.theta,
            s.confidence,
            s.hypotheses,
            s.particles
        );
        for (k, p) in s.cloud.iter().enumerate() {
            let sep = if k == 0 { "" } else { ";" };
            let _ = write!(out, "{sep}{}:{}:{}", p.x, p.y, p.theta);
        }
        out.push('\n');
    }
    out
}

/// Reads what [`snapshots_csv`] wrote: finite numbers, a known confidence, at most
/// [`SNAPSHOT_PARTICLES`] particles a row, time going forward.
///
/// # Errors
/// [`TrackLogError`] naming the line.
pub fn snapshots_from_csv(text: &str) -> Result<Vec<Snapshot>, TrackLogError> {
    let bad = |line: usize, problem: String| TrackLogError { line, problem };
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some(LOCALIZATION_HEADER) {
        return Err(bad(1, format!("the header is not {LOCALIZATION_HEADER:?}")));
    }
    let mut out: Vec<Snapshot> = Vec::new();
    for (k, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let line = k + 2;
        let s = snapshot_row(l).map_err(|p| bad(line, p))?;
        if out.last().is_some_and(|p| s.t <= p.t) {
            return Err(bad(
                line,
                format!("t: {} does not come after the row before", s.t),
            ));
        }
        out.push(s);
    }
    Ok(out)
}

/// One row of the localization file.
fn snapshot_row(line: &str) -> Result<Snapshot, String> {
    let f: Vec<&str> = line.split(',').map(str::trim).collect();
    if f.len() != 17 {
        return Err(format!("{} fields, not 17", f.len()));
    }
    let num = |i: usize| -> Result<f64, String> {
        f[i].parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("field {}: {:?} is not a finite number", i + 1, f[i]))
    };
    let n: Vec<f64> = (0..13).map(num).collect::<Result<_, _>>()?;
    let confidence = CONFIDENCES
        .into_iter()
        .find(|c| *c == f[13])
        .ok_or_else(|| format!("confidence: {:?} is none of {CONFIDENCES:?}", f[13]))?;
    let count = |i: usize| {
        f[i].parse::<usize>()
            .map_err(|_| format!("field {}: {:?} is not a count", i + 1, f[i]))
    };
    let cloud = cloud(f[16])?;
    let covariance = [n[4], n[5], n[6], n[5], n[7], n[8], n[6], n[8], n[9]];
    Ok(Snapshot {
        t: n[0],
        pose: Pose::new(n[1], n[2], n[3]),
        covariance,
        map_to_odom: Pose::new(n[10], n[11], n[12]),
        confidence,
        hypotheses: count(14)?,
        particles: count(15)?,
        cloud,
    })
}

/// A cloud's `x:y:theta;…`.
fn cloud(text: &str) -> Result<Vec<Pose>, String> {
    if text.is_empty() {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for item in text.split(';') {
        if out.len() == SNAPSHOT_PARTICLES {
            return Err(format!("cloud: more than {SNAPSHOT_PARTICLES} particles"));
        }
        let v: Vec<f64> = item
            .split(':')
            .map(|x| x.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(|| format!("cloud: {item:?} is not x:y:theta"))?;
        match v[..] {
            [x, y, theta] => out.push(Pose::new(x, y, theta)),
            _ => return Err(format!("cloud: {item:?} is not x:y:theta")),
        }
    }
    Ok(out)
}

/// How well the robot knew where it was: the estimate against the truth, row by row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalizationSummary {
    /// Filter updates.
    pub updates: usize,
    /// Median distance between estimate and truth (m).
    pub error_median: f64,
    /// Its 95th percentile (m).
    pub error_p95: f64,
    /// Its largest (m).
    pub error_max: f64,
    /// At the end (m).
    pub error_final: f64,
    /// Median heading error (rad, absolute).
    pub heading_error_median: f64,
    /// Its 95th percentile (rad).
    pub heading_error_p95: f64,
    /// At the end (rad).
    pub heading_error_final: f64,
    /// From when the position error stayed under [`CONVERGED_ERROR`] to the end (s); none
    /// if it did not end there.
    pub converged_time: Option<f64>,
    /// How far the robot had driven by then (m).
    pub converged_distance: Option<f64>,
    /// The confidence at the end.
    pub confidence: &'static str,
    /// The hypotheses at the end.
    pub hypotheses: usize,
    /// The particles at the end.
    pub particles: usize,
}

/// The summary of the rows' estimates (rows without one are skipped); none when no row
/// has one.
pub(crate) fn summarize(
    rows: &[Row],
    last: Option<&Snapshot>,
    updates: usize,
) -> Option<LocalizationSummary> {
    let pairs: Vec<(&Row, Pose)> = rows.iter().filter_map(|r| Some((r, r.estimate?))).collect();
    let (final_row, final_estimate) = *pairs.last()?;
    let mut position: Vec<f64> = pairs.iter().map(|(r, e)| r.pose.distance(e)).collect();
    let mut heading: Vec<f64> = pairs
        .iter()
        .map(|(r, e)| wrap_angle(r.pose.theta - e.theta).abs())
        .collect();
    // Converged from the row after the last one over the bound, if the run ends under it.
    let converged = match position.iter().rposition(|&d| d >= CONVERGED_ERROR) {
        None => Some(0),
        Some(k) if k + 1 < pairs.len() => Some(k + 1),
        Some(_) => None,
    };
    let travelled = |upto: usize| {
        pairs[..=upto]
            .windows(2)
            .map(|w| w[0].0.pose.distance(&w[1].0.pose))
            .fold(0.0, |a, b| a + b)
    };
    let summary = LocalizationSummary {
        updates,
        error_final: final_row.pose.distance(&final_estimate),
        heading_error_final: wrap_angle(final_row.pose.theta - final_estimate.theta).abs(),
        error_median: quantile(&mut position, 0.5),
        error_p95: quantile(&mut position, 0.95),
        error_max: position.iter().copied().fold(0.0, f64::max),
        heading_error_median: quantile(&mut heading, 0.5),
        heading_error_p95: quantile(&mut heading, 0.95),
        converged_time: converged.map(|k| pairs[k].0.t),
        converged_distance: converged.map(travelled),
        confidence: last.map_or("searching", |s| s.confidence),
        hypotheses: last.map_or(0, |s| s.hypotheses),
        particles: last.map_or(0, |s| s.particles),
    };
    Some(summary)
}

/// The `q` quantile (nearest rank) of `values`, which it sorts.
fn quantile(values: &mut [f64], q: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    let rank = ((q * values.len() as f64).ceil() as usize).clamp(1, values.len());
    values[rank - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_localization_file_reads_back_as_written() {
        let s = Snapshot {
            t: 0.2,
            pose: Pose::new(1.0, 2.0, -0.5),
            covariance: [1e-3, 2e-4, 0.0, 2e-4, 4e-3, 1e-5, 0.0, 1e-5, 3e-4],
            map_to_odom: Pose::new(0.01, -0.02, 0.003),
            confidence: "ambiguous",
            hypotheses: 2,
            particles: 1234,
            cloud: vec![Pose::new(1.0, 2.0, 0.1), Pose::new(1.1, 2.2, -3.0)],
        };
        let later = Snapshot {
            t: 0.4,
            cloud: vec![],
            ..s.clone()
        };
        let text = snapshots_csv(&[s.clone(), later.clone()]);
        assert_eq!(snapshots_from_csv(&text).unwrap(), vec![s, later]);
        for (from, to, line) in [
            ("ambiguous", "sure", 2),
            ("1.1:2.2:-3", "1.1:2.2", 2),
            ("0.4,", "0.1,", 3),
            ("1234", "-1", 2),
        ] {
            let broken = text.replacen(from, to, 1);
            let e = snapshots_from_csv(&broken).unwrap_err();
            assert_eq!(e.line, line, "{from}: {e}");
        }
        assert_eq!(snapshots_from_csv("t,x\n").unwrap_err().line, 1);
        let many = format!(
            "{LOCALIZATION_HEADER}\n0,0,0,0,0,0,0,0,0,0,0,0,0,localized,1,1,{}\n",
            vec!["0:0:0"; 201].join(";")
        );
        assert!(
            snapshots_from_csv(&many)
                .unwrap_err()
                .problem
                .contains("more than")
        );
    }
}
