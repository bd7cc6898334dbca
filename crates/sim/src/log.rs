//! Reading a track log back: the rows `Run::to_csv` wrote, by column name. The one reader
//! of the format, so every tool that works from an earlier run's files (`diffbot export`,
//! `plot`, `animate`, `compare`) takes and refuses the same logs.

use control::Phase;
use model::{Command, Pose};

use crate::{Row, TRACK_HEADER};
use onboard::Activity;

/// What is wrong with a track log, and where.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {problem}")]
pub struct TrackLogError {
    /// The line (1 is the header).
    pub line: usize,
    /// The problem.
    pub problem: String,
}

/// The rows of a track log (contract §7 and diffbot's own columns, the monitor's and the
/// localizer's when present), by column name. Values must be finite, the phase and activity known, and
/// time must run from 0 on, forward.
///
/// # Errors
/// [`TrackLogError`] naming the line and the column.
pub fn rows_from_csv(text: &str) -> Result<Vec<Row>, TrackLogError> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let columns = Columns::of(&header)?;
    let mut rows: Vec<Row> = Vec::new();
    for (k, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let line = k + 2;
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        let row = columns.row(&Fields {
            header: &header,
            fields: &fields,
            line,
        })?;
        // A log that goes back, or stands still, is not one a run wrote (and would make
        // a bag whose messages are out of order).
        match rows.last() {
            None if row.t < 0.0 => return Err(error(line, format!("t: {} is before 0", row.t))),
            Some(before) if row.t <= before.t => {
                return Err(error(
                    line,
                    format!(
                        "t: {} does not come after the previous row's {}",
                        row.t, before.t
                    ),
                ));
            }
            _ => {}
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(error(2, "no rows".into()));
    }
    Ok(rows)
}

fn error(line: usize, problem: String) -> TrackLogError {
    TrackLogError { line, problem }
}

/// Where each column is in the header.
struct Columns {
    /// [`TRACK_HEADER`]'s columns, in its order.
    required: Vec<usize>,
    activity: Option<usize>,
    scale: Option<usize>,
    /// The estimate's columns, when all three are there.
    estimate: Option<[usize; 3]>,
}

/// One line's values, for reading by column.
struct Fields<'a> {
    header: &'a [&'a str],
    fields: &'a [&'a str],
    line: usize,
}

impl Fields<'_> {
    fn get(&self, i: usize) -> Result<&str, TrackLogError> {
        self.fields
            .get(i)
            .copied()
            .ok_or_else(|| error(self.line, format!("no value for {:?}", self.header[i])))
    }

    fn number(&self, i: usize) -> Result<f64, TrackLogError> {
        let raw = self.get(i)?;
        raw.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                error(
                    self.line,
                    format!("{}: {raw:?} is not a finite number", self.header[i]),
                )
            })
    }
}

impl Columns {
    fn of(header: &[&str]) -> Result<Self, TrackLogError> {
        let column = |name: &str| header.iter().position(|h| h.trim() == name);
        let required = TRACK_HEADER
            .split(',')
            .map(|name| {
                column(name).ok_or_else(|| error(1, format!("no column {name:?} in the header")))
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            required,
            activity: column("activity"),
            scale: column("monitor_scale"),
            estimate: match (column("x_est"), column("y_est"), column("theta_est")) {
                (Some(x), Some(y), Some(t)) => Some([x, y, t]),
                (None, None, None) => None,
                _ => {
                    return Err(error(
                        1,
                        "x_est, y_est and theta_est come together or not at all".into(),
                    ));
                }
            },
        })
    }

    /// The index of a [`TRACK_HEADER`] column in the file.
    fn at(&self, name: &str) -> usize {
        let k = TRACK_HEADER
            .split(',')
            .position(|c| c == name)
            .expect("a column of the track log");
        self.required[k]
    }

    fn row(&self, f: &Fields<'_>) -> Result<Row, TrackLogError> {
        // Every number must be one, the columns a row is rebuilt from and those derived
        // from them (the errors, point B) alike.
        for (name, &i) in TRACK_HEADER.split(',').zip(&self.required) {
            if name != "phase" {
                f.number(i)?;
            }
        }
        let n = |name: &str| f.number(self.at(name));
        let phase = match f.get(self.at("phase"))? {
            "tracking" => Phase::Tracking,
            "posture" => Phase::Posture,
            other => {
                return Err(error(
                    f.line,
                    format!("phase: {other:?} is neither tracking nor posture"),
                ));
            }
        };
        let activity = match self.activity.map(|i| f.get(i)).transpose()? {
            None | Some("follow") => Activity::Following,
            Some("replan") => Activity::Replanned,
            Some("stopped") => Activity::Stopped,
            Some("recovery") => Activity::Recovering,
            Some(other) => {
                return Err(error(f.line, format!("activity: {other:?} is no activity")));
            }
        };
        Ok(Row {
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
            monitor_scale: self.scale.map(|i| f.number(i)).transpose()?.unwrap_or(1.0),
            estimate: self
                .estimate
                .map(|[x, y, t]| {
                    Ok::<_, TrackLogError>(Pose::new(f.number(x)?, f.number(y)?, f.number(t)?))
                })
                .transpose()?,
        })
    }
}
