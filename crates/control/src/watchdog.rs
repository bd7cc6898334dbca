//! A tracking-fault watchdog: the loop's last line of defence when the robot does not do
//! what it is told. It watches what the controller can see — odometry, the reference and
//! the commands sent — and reports a [`Fault`] when
//!
//! - the tracking error exceeds a bound (by default the inflation margin: beyond it the
//!   footprint may leave the corridor the planner kept clear), or
//! - odometry does not follow the commands: over a window, the speed and turn rate
//!   odometry measured differ from the commands sent (shifted by the drive's lag) by more
//!   than a slack. A frozen encoder, a stuck or weak wheel and lost commands all show so.
//!
//! Both hold while the robot tracks its path; posture regulation at the goal is slow and
//! bounded by its timeout. It never sees obstacles; stopping the robot is the caller's job.

use std::collections::VecDeque;

use model::{Command, Pose, Robot, wrap_angle};

use crate::{Phase, Tracker};

/// The watchdog's bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WatchdogConfig {
    /// Largest distance between odometry and the reference while tracking (m).
    pub max_tracking_error: f64,
    /// Length of the window over which measured and commanded motion are compared (s).
    pub window: f64,
    /// How far the commands are shifted back before comparing: the control period, the
    /// drive's latency and its lag (s); see [`WatchdogConfig::with_lag`].
    pub lag: f64,
    /// Speed difference always allowed (m/s).
    pub speed_slack: f64,
    /// Turn-rate difference always allowed (rad/s).
    pub turn_slack: f64,
    /// Difference allowed in proportion to the command.
    pub relative_slack: f64,
}

impl WatchdogConfig {
    /// The same bounds for a drive whose odometry trails the commands by `lag` seconds.
    pub fn with_lag(self, lag: f64) -> Self {
        Self { lag, ..self }
    }

    /// The bounds for `tracker` on `robot`: the tracking bound is the inflation margin for
    /// the accurate trackers, and 0.5 m for the report's controller, whose ordinary errors
    /// reach 0.33 m (report §4).
    pub fn for_tracker(tracker: &Tracker, robot: &Robot) -> Self {
        let margin = (robot.inflation - robot.footprint_radius).max(0.01);
        // The report's timing switches primitives flat out, so its wheels lag its commands
        // by more than a profiled trajectory's do.
        let report = *tracker == Tracker::REPORT;
        Self {
            max_tracking_error: if report { margin.max(0.5) } else { margin },
            window: 0.5,
            lag: 0.15,
            speed_slack: if report { 0.1 } else { 0.05 },
            turn_slack: if report { 0.6 } else { 0.3 },
            relative_slack: 0.3,
        }
    }
}

/// What went wrong.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// Odometry is farther from the reference than the bound.
    TrackingError {
        /// The error (m).
        error: f64,
        /// The bound (m).
        bound: f64,
    },
    /// Odometry's motion does not match the commands sent.
    NotFollowing {
        /// Mean command over the window (shifted by the lag).
        commanded: Command,
        /// Mean motion odometry measured over the window.
        measured: Command,
    },
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Fault::TrackingError { error, bound } => write!(
                f,
                "tracking error {error:.3} m exceeds the watchdog's bound of {bound:.3} m"
            ),
            Fault::NotFollowing {
                commanded,
                measured,
            } => write!(
                f,
                "odometry does not follow the commands: commanded v = {:.3} m/s, omega = {:.3} rad/s; measured v = {:.3} m/s, omega = {:.3} rad/s",
                commanded.v, commanded.omega, measured.v, measured.omega
            ),
        }
    }
}

/// The watchdog of one run; call [`Watchdog::check`] once per control period.
#[derive(Debug, Clone)]
pub struct Watchdog {
    config: WatchdogConfig,
    /// (t, odometry, command sent at t), oldest first, covering window + lag.
    history: VecDeque<(f64, Pose, Command)>,
}

impl Watchdog {
    /// A watchdog with `config`.
    pub fn new(config: WatchdogConfig) -> Self {
        Self {
            config,
            history: VecDeque::new(),
        }
    }

    /// Forgets what it has seen: a layer below the controller (a collision monitor) has
    /// overruled the command, so commands and motion no longer belong together.
    pub fn suspend(&mut self) {
        self.history.clear();
    }

    /// Checks the period at `t`: `odometry` is the pose the controller saw, `reference`
    /// and `phase` what it aimed at, `sent` the command the base was given.
    pub fn check(
        &mut self,
        t: f64,
        odometry: Pose,
        reference: Pose,
        phase: Phase,
        sent: Command,
    ) -> Option<Fault> {
        let c = self.config;
        // Posture regulation is slow and, with the report's regulator, chatters faster
        // than the wheels can follow: the checks hold while the robot is on its path.
        if phase != Phase::Tracking {
            self.history.clear();
            return None;
        }
        let error = odometry.distance(&reference);
        if error > c.max_tracking_error {
            return Some(Fault::TrackingError {
                error,
                bound: c.max_tracking_error,
            });
        }
        self.history.push_back((t, odometry, sent));
        while self
            .history
            .front()
            .is_some_and(|&(t0, _, _)| t - t0 > c.window + c.lag + 1e-9)
        {
            self.history.pop_front();
        }
        let (t0, _, _) = *self.history.front()?;
        if t - t0 < c.window + c.lag - 1e-9 {
            return None;
        }
        let measured = self.measured(t - c.window, t);
        let commanded = self.commanded(t - c.window - c.lag, t - c.lag);
        let speed_ok = (measured.v - commanded.v).abs()
            <= c.speed_slack + c.relative_slack * commanded.v.abs();
        let turn_ok = (measured.omega - commanded.omega).abs()
            <= c.turn_slack + c.relative_slack * commanded.omega.abs();
        (!(speed_ok && turn_ok)).then_some(Fault::NotFollowing {
            commanded,
            measured,
        })
    }

    /// Mean signed speed and turn rate odometry shows between `from` and `to`.
    fn measured(&self, from: f64, to: f64) -> Command {
        let (mut along, mut turned) = (0.0, 0.0);
        let mut span = (f64::INFINITY, f64::NEG_INFINITY);
        let inside: Vec<&(f64, Pose, Command)> = self
            .history
            .iter()
            .filter(|(t, _, _)| *t >= from - 1e-9 && *t <= to + 1e-9)
            .collect();
        for w in inside.windows(2) {
            let (a, b) = (w[0].1, w[1].1);
            let (s, c) = a.theta.sin_cos();
            along += (b.x - a.x) * c + (b.y - a.y) * s;
            turned += wrap_angle(b.theta - a.theta);
            span = (span.0.min(w[0].0), span.1.max(w[1].0));
        }
        let duration = span.1 - span.0;
        if duration.is_finite() && duration > 0.0 {
            Command::new(along / duration, turned / duration)
        } else {
            Command::ZERO
        }
    }

    /// Mean command sent between `from` and `to`.
    fn commanded(&self, from: f64, to: f64) -> Command {
        let sent: Vec<Command> = self
            .history
            .iter()
            .filter(|(t, _, _)| *t >= from - 1e-9 && *t < to - 1e-9)
            .map(|&(_, _, c)| c)
            .collect();
        let n = sent.len().max(1) as f64;
        Command::new(
            sent.iter().map(|c| c.v).sum::<f64>() / n,
            sent.iter().map(|c| c.omega).sum::<f64>() / n,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::integrate;

    fn config() -> WatchdogConfig {
        WatchdogConfig::for_tracker(&Tracker::KANAYAMA, &Robot::TURTLEBOT3_WAFFLE)
    }

    #[test]
    fn a_robot_that_does_what_it_is_told_raises_nothing() {
        let mut w = Watchdog::new(config());
        let c = Command::new(0.2, 0.5);
        let mut pose = Pose::new(0.0, 0.0, 0.0);
        for k in 0..200 {
            let t = k as f64 * 0.05;
            assert_eq!(w.check(t, pose, pose, Phase::Tracking, c), None, "t = {t}");
            pose = integrate(pose, c, 0.05);
        }
    }

    #[test]
    fn frozen_odometry_is_a_fault_within_the_window() {
        let mut w = Watchdog::new(config());
        let c = Command::new(0.2, 0.0);
        let pose = Pose::new(1.0, 1.0, 0.0);
        let fault = (0..100).find_map(|k| {
            let t = k as f64 * 0.05;
            w.check(t, pose, pose, Phase::Tracking, c).map(|f| (t, f))
        });
        let (t, f) = fault.expect("a fault");
        assert!(t <= 0.7, "{t}");
        assert!(matches!(f, Fault::NotFollowing { .. }), "{f}");
    }

    #[test]
    fn turning_when_told_to_go_straight_is_a_fault() {
        let mut w = Watchdog::new(config());
        let told = Command::new(0.2, 0.0);
        let did = Command::new(0.1, 0.7);
        let mut pose = Pose::new(0.0, 0.0, 0.0);
        let mut found = None;
        for k in 0..100 {
            let t = k as f64 * 0.05;
            if let Some(f) = w.check(t, pose, pose, Phase::Tracking, told) {
                found = Some(f);
                break;
            }
            pose = integrate(pose, did, 0.05);
        }
        assert!(
            matches!(found, Some(Fault::NotFollowing { .. })),
            "{found:?}"
        );
    }

    #[test]
    fn a_tracking_error_beyond_the_margin_is_a_fault() {
        let mut w = Watchdog::new(config());
        let (odom, reference) = (Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.09, 0.0));
        let f = w.check(0.0, odom, reference, Phase::Tracking, Command::ZERO);
        assert!(
            matches!(f, Some(Fault::TrackingError { bound, .. }) if (bound - 0.08).abs() < 1e-12),
            "{f:?}"
        );
        // At the goal the reference is the goal: posture regulation is not tracking.
        assert_eq!(
            w.check(0.05, odom, reference, Phase::Posture, Command::ZERO),
            None
        );
    }
}
