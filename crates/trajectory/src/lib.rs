//! From a planned curve to the path file: timing. A planner hands over the geometry it
//! chose as [`Motion`]s; this crate decides how fast the robot drives them and samples the
//! result into a [`model::Path`] a controller can follow in time. It knows nothing of rooms,
//! obstacles or planners.
//!
//! - [`time_path`]: the report's timing: every motion driven as fast as the wheels allow
//!   on its own curve (v and ω scaled together), with a [`TimingNote`] where a planned
//!   speed had to drop;
//! - [`time_profiled`]: a trajectory from rest to rest within speed, wheel and
//!   acceleration limits ([`Profile`]).
//!
//! Both produce their samples by integrating the timed commands, so every row's (v, ω)
//! carries it exactly to the next.
//!
//! ```
//! use model::{Command, Motion, Pose, Robot};
//! use trajectory::{Profile, time_profiled};
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! // Two metres straight on, then a quarter turn of radius 0.5 m to the left.
//! let curve = [
//!     Motion::new(Command::new(1.0, 0.0), 2.0),
//!     Motion::new(Command::new(1.0, 2.0), std::f64::consts::FRAC_PI_4),
//! ];
//! let path = time_profiled(Pose::new(0.0, 0.0, 0.0), &curve, &robot, 0.05, &Profile::DEFAULT);
//! assert_eq!(path.samples()[0].t, 0.0);
//! assert!((path.end().x - 2.5).abs() < 1e-9 && (path.end().y - 0.5).abs() < 1e-9);
//! assert_eq!(path.samples().last().unwrap().command, Command::ZERO);
//! ```
#![warn(missing_docs)]

use model::{Command, Motion, Path, PathSample, Pose, Robot, integrate};

/// A primitive the wheels cannot drive at the planned speed, and the speed it got.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingNote {
    /// As planned.
    pub planned: Command,
    /// As timed: the same curve, at the highest drivable speed.
    pub timed: Command,
    /// Rim speed of the outer wheel the planned command would need (m/s).
    pub rim_speed: f64,
}

impl std::fmt::Display for TimingNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "primitive v = {} m/s, omega = {} rad/s asks a wheel for {:.3} m/s, above v_max (the wheel limit, docs/contract.md §2); \
             its arc (radius {:.4} m) is driven at v = {:.4} m/s, omega = {:.4} rad/s",
            self.planned.v,
            self.planned.omega,
            self.rim_speed,
            (self.planned.v / self.planned.omega).abs(),
            self.timed.v,
            self.timed.omega
        )
    }
}

/// The most rows a timed path may have. A row of six numbers in the path file takes at
/// most about 150 bytes for the coordinates a map or room may have, so a million rows stay
/// well inside what diffbot reads back (1 GiB); at the default 5 cm spacing it is a 50 km
/// path, fifty times across the largest room.
pub const MAX_SAMPLES: usize = 1_000_000;

/// Why a path could not be timed within its [`Budget`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimingError {
    /// The path would have more rows than allowed.
    #[error("the path needs {needed} samples, more than the {max} a path may have")]
    TooManySamples {
        /// Rows the path would have.
        needed: usize,
        /// Rows allowed.
        max: usize,
    },
    /// The budget's clock said to stop.
    #[error("timing stopped by the clock")]
    Stopped,
    /// The samples do not make a path (times not increasing: a path far too long).
    #[error("the timed samples are not a path: {0}")]
    Invalid(String),
}

/// What timing may spend: rows, and time as a clock asked every few thousand rows.
pub struct Budget<'a> {
    /// The most rows the path may have.
    pub max_samples: usize,
    /// Asked as the rows are made; `false` stops the timing. `None`: never stops.
    pub keep_going: Option<&'a mut dyn FnMut() -> bool>,
}

impl std::fmt::Debug for Budget<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Budget")
            .field("max_samples", &self.max_samples)
            .field("clock", &self.keep_going.is_some())
            .finish()
    }
}

/// Rows made between two looks at the clock.
const CLOCK_EVERY: usize = 4096;

impl<'a> Budget<'a> {
    /// No cap and no clock.
    pub fn unlimited() -> Self {
        Self {
            max_samples: usize::MAX,
            keep_going: None,
        }
    }

    /// At most [`MAX_SAMPLES`] rows, stopped when `keep_going` says so.
    pub fn new(keep_going: &'a mut dyn FnMut() -> bool) -> Self {
        Self {
            max_samples: MAX_SAMPLES,
            keep_going: Some(keep_going),
        }
    }

    fn go_on(&mut self) -> Result<(), TimingError> {
        match self.keep_going.as_mut() {
            Some(f) => {
                if f() {
                    Ok(())
                } else {
                    Err(TimingError::Stopped)
                }
            }
            None => Ok(()),
        }
    }

    fn admit(&mut self, rows: usize) -> Result<(), TimingError> {
        if rows > self.max_samples {
            return Err(TimingError::TooManySamples {
                needed: rows,
                max: self.max_samples,
            });
        }
        self.go_on()
    }

    fn tick(&mut self, made: usize) -> Result<(), TimingError> {
        if made > 0 && made.is_multiple_of(CLOCK_EVERY) {
            self.go_on()?;
        }
        Ok(())
    }
}

/// Spins in place are sampled at least this often (rad), so the reference heading moves
/// in small steps even though the position does not.
const SPIN_STEP: f64 = 0.2;

/// Duration of the path when there is nothing to drive (s).
const HOLD: f64 = 0.1;

/// Times and samples `motions` from `start`: each is slowed, if it must be, to the
/// highest speed at which the wheels can drive its curve (v and ω scaled together, so the
/// geometry is the planner's), then split into steps no longer than `spacing` metres. The
/// samples are produced by integrating the timed commands, so each row's (v, ω) carries
/// it exactly to the next. Unbounded: [`try_time_path`] caps the rows and takes a clock.
pub fn time_path(
    start: Pose,
    motions: &[Motion],
    robot: &Robot,
    spacing: f64,
) -> (Path, Vec<TimingNote>) {
    match try_time_path(start, motions, robot, spacing, &mut Budget::unlimited()) {
        Ok(timed) => timed,
        // Without a cap or a clock nothing stops it; a hold is a path nonetheless.
        Err(_) => (hold_path(start), Vec::new()),
    }
}

/// [`time_path`] within `budget`: refused before anything is sampled when the path would
/// have more rows than the budget allows, and stopped when its clock says so.
///
/// # Errors
/// [`TimingError`].
pub fn try_time_path(
    start: Pose,
    motions: &[Motion],
    robot: &Robot,
    spacing: f64,
    budget: &mut Budget<'_>,
) -> Result<(Path, Vec<TimingNote>), TimingError> {
    // A start already within the goal range has nothing to drive: the path holds still
    // for a moment, so it still has the two samples a path needs.
    let hold = [Motion::new(Command::ZERO, HOLD)];
    let motions = if motions.is_empty() {
        &hold[..]
    } else {
        motions
    };
    let timed: Vec<Option<(Command, f64, usize)>> = motions
        .iter()
        .enumerate()
        .map(|(k, seg)| flat_out(seg, robot, spacing, k == 0))
        .collect();
    let rows = timed
        .iter()
        .flatten()
        .fold(1usize, |n, &(_, _, steps)| n.saturating_add(steps));
    budget.admit(rows)?;
    let mut notes: Vec<TimingNote> = Vec::new();
    let mut samples = Vec::with_capacity(rows);
    let (mut pose, mut t) = (start, 0.0);
    for (seg, timed) in motions.iter().zip(&timed) {
        let Some((command, duration, steps)) = *timed else {
            continue;
        };
        if let Some(note) = note(seg.command, command, robot)
            && !notes.iter().any(|n| n.planned == seg.command)
        {
            notes.push(note);
        }
        let dt = duration / steps as f64;
        for _ in 0..steps {
            budget.tick(samples.len())?;
            samples.push(PathSample { t, pose, command });
            pose = integrate(pose, command, dt);
            t += dt;
        }
    }
    samples.push(PathSample {
        t,
        pose,
        command: Command::ZERO,
    });
    let path = Path::new(samples).map_err(|e| TimingError::Invalid(e.to_string()))?;
    Ok((path, notes))
}

/// One motion driven flat out: its command, duration and number of steps; `None` for a
/// piece too small to drive (unless it is the first, which the path must start with).
fn flat_out(
    seg: &Motion,
    robot: &Robot,
    spacing: f64,
    first: bool,
) -> Option<(Command, f64, usize)> {
    // A piece shorter than a nanometre and a nanoradian (Dubins words often carry one)
    // would give two samples the same time; dropping it moves nothing.
    if seg.duration * seg.command.v.abs().max(seg.command.omega.abs()) < 1e-9 && !first {
        return None;
    }
    let scale = robot.drivable_scale(seg.command);
    let timed = seg.command.scaled(scale);
    let duration = seg.duration / scale;
    let length = timed.v.abs() * duration;
    let turn = timed.omega.abs() * duration;
    let steps = if timed.v == 0.0 {
        (turn / SPIN_STEP).ceil()
    } else {
        (length / spacing).ceil()
    };
    // `as` saturates: an absurd count is refused by the budget, not wrapped.
    Some((timed, duration, (steps as usize).max(1)))
}

/// The note a planned command slowed to `timed` deserves, if any. Only a command the
/// planner meant as a speed — within v_max and ω_max, outside the wheel diamond, like the
/// report's turn — is worth one; unit-speed curves are geometry, and are timed without
/// comment.
fn note(planned: Command, timed: Command, robot: &Robot) -> Option<TimingNote> {
    let meant = planned.v.abs() <= robot.v_max && planned.omega.abs() <= robot.omega_max;
    (timed != planned && meant).then(|| TimingNote {
        planned,
        timed,
        rim_speed: robot.rim_speed(planned),
    })
}

/// A path that holds still at `pose` for a moment.
fn hold_path(pose: Pose) -> Path {
    let at = |t| PathSample {
        t,
        pose,
        command: Command::ZERO,
    };
    Path::new(vec![at(0.0), at(HOLD)]).expect("two samples at rest, 0.1 s apart, are a path")
}

/// A velocity profile for a planned path: the trajectory a controller can follow in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile {
    /// Share of the drivable speed to plan for (≤ 1), leaving the controller room to
    /// catch up (a reference at the limit cannot be caught once the robot lags).
    pub speed_factor: f64,
    /// Largest linear acceleration (m/s²).
    pub acceleration: f64,
    /// Largest angular acceleration (rad/s²).
    pub angular_acceleration: f64,
}

impl Profile {
    /// 85 % of the drivable speed, 0.5 m/s² and 3 rad/s²: well inside the Waffle's
    /// motors (about 1 m/s²) so that lag and latency cost little.
    pub const DEFAULT: Self = Self {
        speed_factor: 0.85,
        acceleration: 0.5,
        angular_acceleration: 3.0,
    };
}

/// Times `motions` as a trajectory that starts and ends at rest: every piece no longer
/// than `spacing` gets a constant speed no higher than `speed_factor` times the drivable
/// speed of its curvature (v ≤ v_max / (1 + |κ| d/2), |κ| v ≤ ω_max), speeds change by at
/// most the acceleration limit between pieces (forward and backward passes), and where
/// the curvature jumps the speed is low enough for ω to change within the angular
/// acceleration limit over one piece. Each row still carries the exact (v, ω) to the
/// next. Turns in place (v = 0) are timed at `speed_factor` of the fastest spin.
pub fn time_profiled(
    start: Pose,
    motions: &[Motion],
    robot: &Robot,
    spacing: f64,
    profile: &Profile,
) -> Path {
    time_profiled_from(start, motions, robot, spacing, profile, 0.0)
}

/// [`time_profiled`] for a robot already driving at `entry` m/s: the trajectory starts at
/// that speed where the first piece's curvature and the stop at the end allow it, so that
/// a path joined on the move does not ask for a jump in speed.
///
/// Unbounded: [`try_time_profiled_from`] caps the rows and takes a clock.
pub fn time_profiled_from(
    start: Pose,
    motions: &[Motion],
    robot: &Robot,
    spacing: f64,
    profile: &Profile,
    entry: f64,
) -> Path {
    let mut budget = Budget::unlimited();
    try_time_profiled_from(start, motions, robot, spacing, profile, entry, &mut budget)
        // Without a cap or a clock nothing stops it; a hold is a path nonetheless.
        .unwrap_or_else(|_| hold_path(start))
}

/// [`time_profiled_from`] within `budget`: refused before anything is sampled when the
/// path would have more rows than the budget allows, and stopped when its clock says so.
///
/// # Errors
/// [`TimingError`].
pub fn try_time_profiled_from(
    start: Pose,
    motions: &[Motion],
    robot: &Robot,
    spacing: f64,
    profile: &Profile,
    entry: f64,
    budget: &mut Budget<'_>,
) -> Result<Path, TimingError> {
    let splits: Vec<(Piece, usize)> = motions.iter().filter_map(|m| split(m, spacing)).collect();
    let n = splits.iter().fold(0usize, |n, (_, k)| n.saturating_add(*k));
    budget.admit(n.saturating_add(1).max(2))?;
    let pieces: Vec<Piece> = splits
        .iter()
        .flat_map(|&(p, k)| std::iter::repeat_n(p, k))
        .collect();
    let u = boundary_speeds(&pieces, robot, profile, entry.max(0.0));
    sample(start, &pieces, &u, robot, profile, budget)
}

/// A stretch of constant curvature no longer than the sample spacing, or a spin.
#[derive(Debug, Clone, Copy)]
struct Piece {
    /// Curvature (1/m), `None` for a turn in place.
    kappa: Option<f64>,
    /// Length (m), or angle for a spin (rad).
    amount: f64,
    /// Direction of travel or of the spin.
    sign: f64,
}

/// `seg` cut into pieces no longer than `spacing`: one of them and how many; `None` when
/// it moves nothing.
fn split(seg: &Motion, spacing: f64) -> Option<(Piece, usize)> {
    if seg.duration <= 0.0 {
        return None;
    }
    if seg.command.v == 0.0 {
        let turn = seg.command.omega * seg.duration;
        let spin = Piece {
            kappa: None,
            amount: turn.abs(),
            sign: turn.signum(),
        };
        return (turn.abs() > 1e-12).then_some((spin, 1));
    }
    let length = seg.command.v.abs() * seg.duration;
    if length < 1e-12 {
        return None;
    }
    // `as` saturates: an absurd count is refused by the budget, not wrapped.
    let n = (length / spacing).ceil().max(1.0) as usize;
    let piece = Piece {
        kappa: Some(seg.command.omega / seg.command.v),
        amount: length / n as f64,
        sign: seg.command.v.signum(),
    };
    Some((piece, n))
}

/// Speeds at the pieces' boundaries, u[0..=n]: at rest at both ends and around every
/// spin, within the curvature's speed cap, low enough where the curvature jumps, then
/// limited by the acceleration forwards and backwards.
fn boundary_speeds(pieces: &[Piece], robot: &Robot, profile: &Profile, entry: f64) -> Vec<f64> {
    let cap = |k: f64| speed_cap(k, robot, profile);
    let n = pieces.len();
    let mut u = vec![f64::INFINITY; n + 1];
    u[0] = entry;
    u[n] = 0.0;
    for k in 0..n {
        match pieces[k].kappa {
            None => {
                u[k] = 0.0;
                u[k + 1] = 0.0;
            }
            Some(kappa) => {
                let c = cap(kappa);
                u[k] = u[k].min(c);
                u[k + 1] = u[k + 1].min(c);
                if k > 0
                    && let Some(prev) = pieces[k - 1].kappa
                {
                    let jump = (kappa - prev).abs();
                    if jump > 1e-9 {
                        let shorter = pieces[k].amount.min(pieces[k - 1].amount);
                        u[k] = u[k].min((profile.angular_acceleration * shorter / jump).sqrt());
                    }
                }
            }
        }
    }
    let a = profile.acceleration;
    for k in 0..n {
        if pieces[k].kappa.is_some() {
            u[k + 1] = u[k + 1].min((u[k] * u[k] + 2.0 * a * pieces[k].amount).sqrt());
        }
    }
    for k in (0..n).rev() {
        if pieces[k].kappa.is_some() {
            u[k] = u[k].min((u[k + 1] * u[k + 1] + 2.0 * a * pieces[k].amount).sqrt());
        }
    }
    u
}

/// The highest speed planned on curvature `k`: the profile's share of what the wheels
/// allow (v ≤ v_max / (1 + |k| d/2) and |k| v ≤ ω_max).
fn speed_cap(k: f64, robot: &Robot, profile: &Profile) -> f64 {
    let v = robot.v_max / (1.0 + k.abs() * robot.wheel_separation / 2.0);
    let v = if k != 0.0 {
        v.min(robot.omega_max / k.abs())
    } else {
        v
    };
    profile.speed_factor * v
}

/// The path: one row per piece at the mean of its boundary speeds, integrated exactly.
fn sample(
    start: Pose,
    pieces: &[Piece],
    u: &[f64],
    robot: &Robot,
    profile: &Profile,
    budget: &mut Budget<'_>,
) -> Result<Path, TimingError> {
    let spin = profile.speed_factor * robot.omega_limit();
    let mut samples = Vec::with_capacity(pieces.len() + 1);
    let (mut pose, mut t) = (start, 0.0);
    for (k, p) in pieces.iter().enumerate() {
        let command = match p.kappa {
            None => Command::new(0.0, p.sign * spin),
            Some(kappa) => {
                // The mean of the boundary speeds; never zero inside a run of pieces, and
                // the floor never above what the curvature allows.
                let floor = speed_cap(kappa, robot, profile).min(1e-3);
                let v = (0.5 * (u[k] + u[k + 1])).max(floor);
                Command::new(p.sign * v, p.sign * v * kappa)
            }
        };
        let duration = match p.kappa {
            None => p.amount / spin,
            Some(_) => p.amount / command.v.abs(),
        };
        budget.tick(k)?;
        samples.push(PathSample { t, pose, command });
        pose = integrate(pose, command, duration);
        t += duration;
    }
    samples.push(PathSample {
        t,
        pose,
        command: Command::ZERO,
    });
    if samples.len() < 2 {
        samples.push(PathSample {
            t: 0.1,
            pose,
            command: Command::ZERO,
        });
    }
    Path::new(samples).map_err(|e| TimingError::Invalid(e.to_string()))
}
