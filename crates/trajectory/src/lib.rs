//! From a planned curve to the path file: timing. A planner hands over the geometry it
//! chose as [`Motion`]s; this crate decides how fast the robot drives them and samples the
//! result into a [`model::Path`] a tracker can follow in time. It knows nothing of rooms,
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
            "primitive v = {} m/s, omega = {} rad/s asks a wheel for {:.3} m/s, above v_max (SPEC §2 wheel limit); \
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

/// Spins in place are sampled at least this often (rad), so the reference heading moves
/// in small steps even though the position does not.
const SPIN_STEP: f64 = 0.2;

/// Duration of the path when there is nothing to drive (s).
const HOLD: f64 = 0.1;

/// Times and samples `motions` from `start`: each is slowed, if it must be, to the
/// highest speed at which the wheels can drive its curve (v and ω scaled together, so the
/// geometry is the planner's), then split into steps no longer than `spacing` metres. The
/// samples are produced by integrating the timed commands, so each row's (v, ω) carries
/// it exactly to the next.
pub fn time_path(
    start: Pose,
    motions: &[Motion],
    robot: &Robot,
    spacing: f64,
) -> (Path, Vec<TimingNote>) {
    let mut notes: Vec<TimingNote> = Vec::new();
    let mut samples = Vec::new();
    let (mut pose, mut t) = (start, 0.0);
    // A start already within the goal range has nothing to drive: the path holds still
    // for a moment, so it still has the two samples a path needs.
    let hold = [Motion::new(Command::ZERO, HOLD)];
    let motions = if motions.is_empty() {
        &hold[..]
    } else {
        motions
    };
    for seg in motions {
        // A piece shorter than a nanometre and a nanoradian (Dubins words often carry
        // one) would give two samples the same time; dropping it moves nothing.
        if seg.duration * seg.command.v.abs().max(seg.command.omega.abs()) < 1e-9
            && !samples.is_empty()
        {
            continue;
        }
        let scale = robot.drivable_scale(seg.command);
        let timed = seg.command.scaled(scale);
        // Only a command the planner meant as a speed — within v_max and ω_max, outside
        // the wheel diamond, like the report's turn — is worth a note; unit-speed curves
        // are geometry, and are timed without comment.
        let meant =
            seg.command.v.abs() <= robot.v_max && seg.command.omega.abs() <= robot.omega_max;
        if scale < 1.0 && meant && !notes.iter().any(|n| n.planned == seg.command) {
            notes.push(TimingNote {
                planned: seg.command,
                timed,
                rim_speed: robot.rim_speed(seg.command),
            });
        }
        let duration = seg.duration / scale;
        let length = timed.v.abs() * duration;
        let turn = timed.omega.abs() * duration;
        let steps = if timed.v == 0.0 {
            (turn / SPIN_STEP).ceil()
        } else {
            (length / spacing).ceil()
        };
        let steps = (steps as usize).max(1);
        let dt = duration / steps as f64;
        for _ in 0..steps {
            samples.push(PathSample {
                t,
                pose,
                command: timed,
            });
            pose = integrate(pose, timed, dt);
            t += dt;
        }
    }
    samples.push(PathSample {
        t,
        pose,
        command: Command::ZERO,
    });
    // Times are sums of positive steps from 0 and poses are finite, so this holds.
    let path = Path::new(samples).expect("a timed path is a valid path");
    (path, notes)
}

/// A velocity profile for a planned path: the trajectory a tracker can follow in time.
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
pub fn time_profiled_from(
    start: Pose,
    motions: &[Motion],
    robot: &Robot,
    spacing: f64,
    profile: &Profile,
    entry: f64,
) -> Path {
    let pieces = pieces(motions, spacing);
    let u = boundary_speeds(&pieces, robot, profile, entry.max(0.0));
    sample(start, &pieces, &u, robot, profile)
}

/// A stretch of constant curvature no longer than the sample spacing, or a spin.
struct Piece {
    /// Curvature (1/m), `None` for a turn in place.
    kappa: Option<f64>,
    /// Length (m), or angle for a spin (rad).
    amount: f64,
    /// Direction of travel or of the spin.
    sign: f64,
}

fn pieces(motions: &[Motion], spacing: f64) -> Vec<Piece> {
    let mut pieces = Vec::new();
    for seg in motions {
        if seg.duration <= 0.0 {
            continue;
        }
        if seg.command.v == 0.0 {
            let turn = seg.command.omega * seg.duration;
            if turn.abs() > 1e-12 {
                pieces.push(Piece {
                    kappa: None,
                    amount: turn.abs(),
                    sign: turn.signum(),
                });
            }
            continue;
        }
        let length = seg.command.v.abs() * seg.duration;
        if length < 1e-12 {
            continue;
        }
        let kappa = seg.command.omega / seg.command.v;
        let n = (length / spacing).ceil().max(1.0) as usize;
        for _ in 0..n {
            pieces.push(Piece {
                kappa: Some(kappa),
                amount: length / n as f64,
                sign: seg.command.v.signum(),
            });
        }
    }
    pieces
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
fn sample(start: Pose, pieces: &[Piece], u: &[f64], robot: &Robot, profile: &Profile) -> Path {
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
    Path::new(samples).expect("a profiled path is a valid path")
}
