//! A run that localizes: the filter's moments kept for the bag and the figures, and the
//! summary of how far its estimate was from the truth.

use localization::Localizer;
use model::{Pose, wrap_angle};
use serde::Serialize;

use crate::Row;

/// Most particles a [`Snapshot`] keeps (every k-th, in the filter's order).
pub const SNAPSHOT_PARTICLES: usize = 500;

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
