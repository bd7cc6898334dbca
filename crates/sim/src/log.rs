//! Reading a track log back: the rows `Run::to_csv` wrote, by column name, for tools
//! that work from an earlier run's files (`diffbot export`).

use control::Phase;
use model::{Command, Pose};

use crate::navigation::Activity;
use crate::{Row, TRACK_HEADER};

/// What is wrong with a track log, and where.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {problem}")]
pub struct TrackLogError {
    /// The line (1 is the header).
    pub line: usize,
    /// The problem.
    pub problem: String,
}

/// The rows of a track log (SPEC §7 and diffbot's own columns, the monitor's when
/// present), by column name; values must be finite.
///
/// # Errors
/// [`TrackLogError`] naming the line and the column.
pub fn rows_from_csv(text: &str) -> Result<Vec<Row>, TrackLogError> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| header.iter().position(|h| h.trim() == name);
    let mut index = Vec::new();
    for name in TRACK_HEADER.split(',') {
        index.push(column(name).ok_or_else(|| TrackLogError {
            line: 1,
            problem: format!("no column {name:?} in the header"),
        })?);
    }
    let (activity, scale) = (column("activity"), column("monitor_scale"));
    let mut rows = Vec::new();
    for (k, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let line = k + 2;
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        let field = |i: usize| {
            fields.get(i).copied().ok_or_else(|| TrackLogError {
                line,
                problem: format!("no value for {:?}", header[i]),
            })
        };
        let number = |i: usize| -> Result<f64, TrackLogError> {
            let raw = field(i)?;
            raw.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| TrackLogError {
                    line,
                    problem: format!("{}: {raw:?} is not a finite number", header[i]),
                })
        };
        let n = |name: &str| number(index[column_of(name)]);
        let phase = match field(index[column_of("phase")])? {
            "tracking" => Phase::Tracking,
            "posture" => Phase::Posture,
            other => {
                return Err(TrackLogError {
                    line,
                    problem: format!("phase: {other:?} is neither tracking nor posture"),
                });
            }
        };
        let activity = match activity.map(field).transpose()? {
            None | Some("follow") => Activity::Following,
            Some("replan") => Activity::Replanned,
            Some("stopped") => Activity::Stopped,
            Some("recovery") => Activity::Recovering,
            Some(other) => {
                return Err(TrackLogError {
                    line,
                    problem: format!("activity: {other:?} is no activity"),
                });
            }
        };
        rows.push(Row {
            t: n("t")?,
            pose: Pose::new(n("x")?, n("y")?, n("theta")?),
            reference: Pose::new(n("x_ref")?, n("y_ref")?, n("theta_ref")?),
            command: Command::new(n("v")?, n("omega")?),
            requested: Command::new(n("v_requested")?, n("omega_requested")?),
            actual: Command::new(n("v_actual")?, n("omega_actual")?),
            phase,
            b: n("b")?,
            odometry: Pose::new(n("odom_x")?, n("odom_y")?, n("odom_theta")?),
            clearance: n("clearance")?,
            activity,
            monitor_scale: scale.map(number).transpose()?.unwrap_or(1.0),
        });
    }
    if rows.is_empty() {
        return Err(TrackLogError {
            line: 2,
            problem: "no rows".into(),
        });
    }
    Ok(rows)
}

/// The position of `name` among [`TRACK_HEADER`]'s columns.
fn column_of(name: &str) -> usize {
    TRACK_HEADER
        .split(',')
        .position(|c| c == name)
        .expect("a column of the track log")
}
