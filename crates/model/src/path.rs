use std::fmt::Write as _;

use crate::{Command, Pose, integrate, wrap_angle};

/// The header line of a path file (contract §7).
pub const PATH_HEADER: &str = "t,x,y,theta,v,omega";

/// One row of a path file: at time `t` the reference is at `pose`, and `command` carries
/// it to the next sample under the unicycle model. The last sample's command is zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSample {
    /// Time from the start of the path (s).
    pub t: f64,
    /// Reference pose at `t`.
    pub pose: Pose,
    /// Command held from this sample to the next.
    pub command: Command,
}

/// The reference at one instant, as a controller sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Reference pose.
    pub pose: Pose,
    /// Reference (feed-forward) command.
    pub command: Command,
    /// Index of the sample the current segment starts at.
    pub segment: usize,
}

/// A timed reference path: at least two samples, times finite, starting at 0 and strictly
/// increasing. Constructed only through [`Path::new`] or [`Path::from_csv`], so every
/// `Path` holds these invariants.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    samples: Vec<PathSample>,
}

/// Why a sequence of samples, or a path file, is not a path. Line numbers count the header
/// as line 1.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    /// The file has no lines at all.
    #[error("the file is empty")]
    Empty,
    /// The first line is not [`PATH_HEADER`].
    #[error("header is {found:?}, expected {PATH_HEADER:?}")]
    Header {
        /// What the first line held.
        found: String,
    },
    /// A row does not have six fields.
    #[error("line {line}: {found} fields, expected 6 (truncated file?)")]
    FieldCount {
        /// Line number.
        line: usize,
        /// Number of fields on it.
        found: usize,
    },
    /// A field is not a finite number.
    #[error("line {line}: column {column}: {problem}")]
    Field {
        /// Line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// Fewer than two samples.
    #[error("{found} sample(s); a path needs at least 2")]
    TooShort {
        /// Number of samples.
        found: usize,
    },
    /// The first sample is not at t = 0.
    #[error("line {line}: t starts at {t}, expected 0")]
    StartTime {
        /// Line number.
        line: usize,
        /// The first time.
        t: f64,
    },
    /// Time does not increase strictly.
    #[error("line {line}: t = {t} does not come after the previous t = {previous}")]
    NotIncreasing {
        /// Line number.
        line: usize,
        /// Time on this line.
        t: f64,
        /// Time on the line before.
        previous: f64,
    },
    /// The file does not end with a newline: it was cut while being written.
    #[error("line {line}: the last line has no line ending (truncated file?)")]
    Truncated {
        /// Line number of the unterminated line.
        line: usize,
    },
}

const COLUMNS: [&str; 6] = ["t", "x", "y", "theta", "v", "omega"];

impl Path {
    /// A path from its samples.
    ///
    /// # Errors
    /// [`PathError`] when there are fewer than two samples, a value is not finite, or time
    /// does not start at 0 and increase strictly. Line numbers in the error are those the
    /// samples would have in a file (sample i on line i + 2).
    pub fn new(samples: Vec<PathSample>) -> Result<Self, PathError> {
        if samples.len() < 2 {
            return Err(PathError::TooShort {
                found: samples.len(),
            });
        }
        for (i, s) in samples.iter().enumerate() {
            let line = i + 2;
            let values = [
                s.t,
                s.pose.x,
                s.pose.y,
                s.pose.theta,
                s.command.v,
                s.command.omega,
            ];
            for (column, value) in COLUMNS.iter().zip(values) {
                if !value.is_finite() {
                    return Err(PathError::Field {
                        line,
                        column,
                        problem: format!("{value} is not a finite number"),
                    });
                }
            }
            if i == 0 && s.t != 0.0 {
                return Err(PathError::StartTime { line, t: s.t });
            }
            if i > 0 && s.t <= samples[i - 1].t {
                return Err(PathError::NotIncreasing {
                    line,
                    t: s.t,
                    previous: samples[i - 1].t,
                });
            }
        }
        Ok(Self { samples })
    }

    /// Parses a path file (contract §7). Blank lines at the end are allowed; a last line
    /// without its line ending is treated as a truncated write.
    ///
    /// # Errors
    /// [`PathError`] naming the line and column that is wrong.
    pub fn from_csv(text: &str) -> Result<Self, PathError> {
        let mut lines = text.lines().enumerate();
        let (_, header) = lines.next().ok_or(PathError::Empty)?;
        if header.trim_end() != PATH_HEADER {
            return Err(PathError::Header {
                found: header.to_string(),
            });
        }
        let mut samples = Vec::new();
        let mut last_line = 1;
        for (index, raw) in lines {
            let line = index + 1;
            if raw.trim().is_empty() {
                continue;
            }
            last_line = line;
            let fields: Vec<&str> = raw.trim_end_matches('\r').split(',').collect();
            if fields.len() != COLUMNS.len() {
                return Err(PathError::FieldCount {
                    line,
                    found: fields.len(),
                });
            }
            let mut values = [0.0; 6];
            for ((value, field), column) in values.iter_mut().zip(&fields).zip(COLUMNS) {
                *value = field.trim().parse::<f64>().map_err(|_| PathError::Field {
                    line,
                    column,
                    problem: format!("{:?} is not a number", field.trim()),
                })?;
            }
            let [t, x, y, theta, v, omega] = values;
            samples.push(PathSample {
                t,
                pose: Pose::new(x, y, theta),
                command: Command::new(v, omega),
            });
        }
        if !text.ends_with('\n') && !samples.is_empty() {
            return Err(PathError::Truncated { line: last_line });
        }
        Self::new(samples)
    }

    /// The path file text: [`PATH_HEADER`], then one row per sample. Numbers are written
    /// in Rust's shortest round-trip form, so reading the file back gives the same bits.
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(32 * (self.samples.len() + 1));
        out.push_str(PATH_HEADER);
        out.push('\n');
        for s in &self.samples {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{}",
                s.t, s.pose.x, s.pose.y, s.pose.theta, s.command.v, s.command.omega
            );
        }
        out
    }

    /// The samples, in time order.
    pub fn samples(&self) -> &[PathSample] {
        &self.samples
    }

    /// First sample's pose.
    pub fn start(&self) -> Pose {
        self.samples[0].pose
    }

    /// Last sample's pose.
    pub fn end(&self) -> Pose {
        self.samples[self.samples.len() - 1].pose
    }

    /// Time of the last sample (s).
    pub fn duration(&self) -> f64 {
        self.samples[self.samples.len() - 1].t
    }

    /// Length of the driven curve: Σ |v_k| (t_{k+1} − t_k) (m).
    pub fn length(&self) -> f64 {
        self.samples
            .windows(2)
            .map(|w| w[0].command.v.abs() * (w[1].t - w[0].t))
            .sum()
    }

    /// The exact reference at time `t`: the unicycle integrated from the sample that opens
    /// the segment holding `t`. Before 0 it is the first sample; after the end, the last
    /// pose at rest.
    pub fn reference_at(&self, t: f64) -> Reference {
        let last = self.samples.len() - 1;
        if t >= self.samples[last].t {
            return Reference {
                pose: self.samples[last].pose,
                command: Command::ZERO,
                segment: last,
            };
        }
        // Index of the last sample with s.t <= t (0 when t is before the start).
        let k = self.samples.partition_point(|s| s.t <= t).saturating_sub(1);
        let s = self.samples[k];
        Reference {
            pose: integrate(s.pose, s.command, (t - s.t).max(0.0)),
            command: s.command,
            segment: k,
        }
    }

    /// For each row but the last: how far its command, held until the next row's time,
    /// lands from the next row, as (position gap in m, heading gap in rad, line of the row
    /// in the file).
    pub fn kinematic_gaps(&self) -> impl Iterator<Item = (f64, f64, usize)> + '_ {
        self.samples.windows(2).enumerate().map(|(k, w)| {
            let p = integrate(w[0].pose, w[0].command, w[1].t - w[0].t);
            (
                p.distance(&w[1].pose),
                wrap_angle(p.theta - w[1].pose.theta).abs(),
                k + 2,
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_path() -> Path {
        let mut samples = Vec::new();
        let mut pose = Pose::new(1.0, 1.0, 0.0);
        let mut t = 0.0;
        for (c, dt) in [
            (Command::new(0.2, 0.0), 1.0),
            (Command::new(0.0, 1.5), std::f64::consts::FRAC_PI_2 / 1.5),
            (Command::new(0.1, 0.5), 0.7),
        ] {
            samples.push(PathSample {
                t,
                pose,
                command: c,
            });
            pose = integrate(pose, c, dt);
            t += dt;
        }
        samples.push(PathSample {
            t,
            pose,
            command: Command::ZERO,
        });
        Path::new(samples).unwrap()
    }

    #[test]
    fn csv_round_trip_is_exact() {
        let p = square_path();
        let text = p.to_csv();
        assert!(text.starts_with("t,x,y,theta,v,omega\n0,1,1,0,0.2,0\n"));
        assert_eq!(Path::from_csv(&text).unwrap(), p);
        assert!(
            p.kinematic_gaps()
                .all(|(dp, dh, _)| dp < 1e-12 && dh < 1e-12)
        );
        assert!((p.length() - 0.27).abs() < 1e-12);
    }

    #[test]
    fn reference_interpolates_exactly() {
        let p = square_path();
        let r = p.reference_at(0.5);
        assert_eq!(r.segment, 0);
        assert!((r.pose.x - 1.1).abs() < 1e-15 && r.pose.y == 1.0);
        let end = p.reference_at(100.0);
        assert_eq!(end.command, Command::ZERO);
        assert_eq!(end.pose, p.end());
        assert_eq!(p.reference_at(-1.0).pose, p.start());
        // At a sample time the reference is that sample.
        let s = p.samples()[2];
        assert_eq!(p.reference_at(s.t).pose, s.pose);
    }

    #[test]
    fn broken_files_name_the_line() {
        let good = square_path().to_csv();
        assert_eq!(Path::from_csv(""), Err(PathError::Empty));
        assert!(matches!(
            Path::from_csv("a,b\n1,2\n"),
            Err(PathError::Header { .. })
        ));
        let cut = &good[..good.len() - 9];
        assert!(matches!(
            Path::from_csv(cut),
            Err(PathError::FieldCount { line: 5, .. }) | Err(PathError::Truncated { line: 5 })
        ));
        let no_newline = good.trim_end();
        assert_eq!(
            Path::from_csv(no_newline),
            Err(PathError::Truncated { line: 5 })
        );
        let swapped = good
            .replacen("\n1,", "\n0.5,", 1)
            .replacen("\n0.5,", "\n0,", 1);
        assert!(matches!(
            Path::from_csv(&swapped),
            Err(PathError::NotIncreasing { line: 3, .. })
        ));
        let nan = good.replacen("0.2,0", "nan,0", 1);
        assert!(matches!(
            Path::from_csv(&nan),
            Err(PathError::Field {
                line: 2,
                column: "v",
                ..
            })
        ));
        let word = good.replacen("0.2,0", "fast,0", 1);
        assert!(matches!(
            Path::from_csv(&word),
            Err(PathError::Field {
                line: 2,
                column: "v",
                ..
            })
        ));
        let late = good.replacen("\n0,", "\n0.1,", 1);
        assert!(matches!(
            Path::from_csv(&late),
            Err(PathError::StartTime { line: 2, .. })
        ));
        let one = "t,x,y,theta,v,omega\n0,1,1,0,0,0\n";
        assert_eq!(Path::from_csv(one), Err(PathError::TooShort { found: 1 }));
    }

    #[test]
    fn kinematic_gap_is_found() {
        let mut samples = square_path().samples().to_vec();
        samples[2].pose.x += 0.05;
        let p = Path::new(samples).unwrap();
        let gaps: Vec<_> = p.kinematic_gaps().filter(|g| g.0 > 1e-9).collect();
        // Row 3 now starts 5 cm off, so row 3 misses row 4 and row 2 misses row 3.
        assert_eq!(gaps.iter().map(|g| g.2).collect::<Vec<_>>(), [3, 4]);
        assert!(gaps.iter().all(|g| (g.0 - 0.05).abs() < 0.02), "{gaps:?}");
    }
}
