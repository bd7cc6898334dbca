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

use crate::{ControllerConfig, Phase};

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
    /// How fast the controller must make good the tracking error a corrected estimate
    /// opens (m/s); see [`Watchdog::relocated`].
    pub settle_speed: f64,
}

impl WatchdogConfig {
    /// The same bounds for a drive whose odometry trails the commands by `lag` seconds.
    pub fn with_lag(self, lag: f64) -> Self {
        Self { lag, ..self }
    }

    /// The bounds for `controller` on `robot`: the tracking bound is the inflation margin for
    /// the accurate controllers, and 0.5 m for the report's controller, whose ordinary errors
    /// reach 0.33 m (report §4).
    pub fn for_controller(controller: &ControllerConfig, robot: &Robot) -> Self {
        let margin = (robot.inflation - robot.footprint_radius).max(0.01);
        // The report's timing switches primitives flat out, so its wheels lag its commands
        // by more than a profiled trajectory's do.
        let report = *controller == ControllerConfig::REPORT;
        Self {
            max_tracking_error: if report { margin.max(0.5) } else { margin },
            window: 0.5,
            lag: 0.15,
            speed_slack: if report { 0.1 } else { 0.05 },
            turn_slack: if report { 0.6 } else { 0.3 },
            relative_slack: 0.3,
            settle_speed: 0.05,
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

/// The watchdog of one run; call [`Watchdog::check`] once per control period, at times
/// that increase from call to call.
///
/// Each check compares means over windows of fixed duration, so at a high control rate a
/// window holds many periods. The sums behind the means slide with the windows (an entry
/// is added once on entering and taken off once on leaving), so a check costs the same
/// at any rate instead of growing with the number of periods in a window.
#[derive(Debug, Clone)]
pub struct Watchdog {
    config: WatchdogConfig,
    /// (t, odometry, command sent at t), oldest first, covering window + lag.
    history: VecDeque<(f64, Pose, Command)>,
    /// Which entries each comparison covers, and their sums.
    windows: Windows,
    /// Tracking error allowed beyond the bound for a corrected estimate (m), as of when.
    grace: (f64, f64),
}

/// Below this many entries in the history the sums are recomputed from scratch at every
/// check: a bounded cost, and exactly the sums, rounding and all, of adding the window
/// up in order.
const EXACT_UP_TO: usize = 64;

/// The two windows over the history, as positions counted from the first entry pushed
/// since the history was last cleared (popping the front moves none of them).
#[derive(Debug, Clone, Copy, Default)]
struct Windows {
    /// Position of the history's front.
    front: usize,
    /// The commands compared: positions `[cmd_from, cmd_to)`.
    cmd_from: usize,
    cmd_to: usize,
    /// Σ v and Σ ω over them.
    cmd_sum: (f64, f64),
    /// The odometry compared: positions `meas_from` to the back.
    meas_from: usize,
    /// Σ distance along the heading and Σ turn over its successive pairs.
    meas_sum: (f64, f64),
    /// Additions and removals since the sums were last computed from scratch: refreshing
    /// them once per history length keeps rounding from accumulating over a long run.
    slid: usize,
}

impl Watchdog {
    /// A watchdog with `config`.
    pub fn new(config: WatchdogConfig) -> Self {
        Self {
            config,
            history: VecDeque::new(),
            windows: Windows::default(),
            grace: (0.0, f64::NEG_INFINITY),
        }
    }

    /// The poses it is given moved at `t` without the robot moving: a localizer corrected
    /// its estimate, `shift` carrying the old map frame into the new (the new map → odom
    /// ∘ the old's inverse), and `at` is the robot's pose before it. The poses it keeps
    /// are carried too, so that the jump is not read as motion. A jump of the robot's pose
    /// up to `expected` (what the estimate's uncertainty allowed) is news about where the
    /// robot was, not a robot that fails its controller: the tracking bound widens by it
    /// (on top of what is left of earlier widenings, to at most `expected` in all), and
    /// narrows again at [`WatchdogConfig::settle_speed`] while the controller closes the
    /// gap. A larger jump (a robot found far from where it was thought to be) adds
    /// nothing: the bound, with what is left of earlier widenings, judges it.
    pub fn relocated(&mut self, t: f64, shift: Pose, at: Pose, expected: f64) {
        if !shift.is_finite() {
            // Nothing to carry the poses by: start afresh rather than judge NaN.
            self.suspend();
            return;
        }
        for entry in &mut self.history {
            entry.1 = shift.compose(entry.1);
        }
        let jump = at.distance(&shift.compose(at));
        if jump.is_finite() && jump <= expected {
            // Corrections in a row add up, but to no more than one the estimate allowed:
            // a cloud a few centimetres wide does not excuse a metre in small steps.
            let left = self.grace_at(t);
            self.grace = ((left + jump).min(expected.max(left)), t);
        }
    }

    /// The grace left at `t`.
    fn grace_at(&self, t: f64) -> f64 {
        let (amount, since) = self.grace;
        (amount - self.config.settle_speed * (t - since).max(0.0)).max(0.0)
    }

    /// Forgets what it has seen: a layer below the controller (a collision monitor) has
    /// overruled the command, so commands and motion no longer belong together.
    pub fn suspend(&mut self) {
        self.history.clear();
        self.windows = Windows::default();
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
            self.suspend();
            return None;
        }
        let error = odometry.distance(&reference);
        let bound = c.max_tracking_error + self.grace_at(t);
        if error > bound {
            return Some(Fault::TrackingError { error, bound });
        }
        // A clock that does not run forward starts the windows afresh.
        if self
            .history
            .back()
            .is_some_and(|&(tb, _, _)| t.partial_cmp(&tb) != Some(std::cmp::Ordering::Greater))
        {
            self.suspend();
        }
        self.push((t, odometry, sent));
        self.slide(t);
        while self
            .history
            .front()
            .is_some_and(|&(t0, _, _)| t - t0 > c.window + c.lag + 1e-9)
        {
            self.pop();
        }
        let (t0, _, _) = *self.history.front()?;
        if t - t0 < c.window + c.lag - 1e-9 {
            return None;
        }
        let len = self.history.len();
        if len <= EXACT_UP_TO || self.windows.slid >= len {
            self.refresh();
        }
        let measured = self.measured();
        let commanded = self.commanded();
        let speed_ok = (measured.v - commanded.v).abs()
            <= c.speed_slack + c.relative_slack * commanded.v.abs();
        let turn_ok = (measured.omega - commanded.omega).abs()
            <= c.turn_slack + c.relative_slack * commanded.omega.abs();
        (!(speed_ok && turn_ok)).then_some(Fault::NotFollowing {
            commanded,
            measured,
        })
    }

    /// The entry at position `i` (one of the history's).
    fn at(&self, i: usize) -> (f64, Pose, Command) {
        self.history[i - self.windows.front]
    }

    /// One past the back's position.
    fn end(&self) -> usize {
        self.windows.front + self.history.len()
    }

    /// Odometry's motion from the entry at `i` to the next: along the heading, and turned.
    fn pair(&self, i: usize) -> (f64, f64) {
        let (a, b) = (self.at(i).1, self.at(i + 1).1);
        let (s, c) = a.theta.sin_cos();
        (
            (b.x - a.x) * c + (b.y - a.y) * s,
            wrap_angle(b.theta - a.theta),
        )
    }

    fn push(&mut self, entry: (f64, Pose, Command)) {
        self.history.push_back(entry);
        let end = self.end();
        // The new pair (back before, new back), when the old back is in the window.
        if end >= 2 + self.windows.front && self.windows.meas_from + 2 <= end {
            let (along, turned) = self.pair(end - 2);
            let w = &mut self.windows;
            w.meas_sum = (w.meas_sum.0 + along, w.meas_sum.1 + turned);
            w.slid += 1;
        }
    }

    fn pop(&mut self) {
        let front = self.windows.front;
        if self.windows.cmd_from == front {
            self.leave_commands();
        }
        if self.windows.meas_from == front {
            self.leave_measured();
        }
        self.history.pop_front();
        self.windows.front += 1;
    }

    /// Moves both windows to where they are at `t`: the commands sent in
    /// `[t − window − lag, t − lag)`, the odometry from `t − window` on (give or take the
    /// nanosecond that absorbs rounding of the times).
    fn slide(&mut self, t: f64) {
        let c = self.config;
        let end = self.end();
        let (to, from) = (t - c.lag, t - c.window - c.lag);
        while self.windows.cmd_to < end && self.at(self.windows.cmd_to).0 < to - 1e-9 {
            let sent = self.at(self.windows.cmd_to).2;
            let w = &mut self.windows;
            w.cmd_sum = (w.cmd_sum.0 + sent.v, w.cmd_sum.1 + sent.omega);
            w.cmd_to += 1;
            w.slid += 1;
        }
        while self.windows.cmd_from < end && self.at(self.windows.cmd_from).0 < from - 1e-9 {
            self.leave_commands();
        }
        let from = t - c.window;
        while self.windows.meas_from < end && self.at(self.windows.meas_from).0 < from - 1e-9 {
            self.leave_measured();
        }
    }

    /// The oldest command compared leaves the window.
    fn leave_commands(&mut self) {
        let i = self.windows.cmd_from;
        if i < self.windows.cmd_to {
            let sent = self.at(i).2;
            let w = &mut self.windows;
            w.cmd_sum = (w.cmd_sum.0 - sent.v, w.cmd_sum.1 - sent.omega);
            w.slid += 1;
        } else {
            self.windows.cmd_to = i + 1;
        }
        self.windows.cmd_from = i + 1;
    }

    /// The oldest odometry compared leaves the window, and its pair with it.
    fn leave_measured(&mut self) {
        let i = self.windows.meas_from;
        if i + 1 < self.end() {
            let (along, turned) = self.pair(i);
            let w = &mut self.windows;
            w.meas_sum = (w.meas_sum.0 - along, w.meas_sum.1 - turned);
            w.slid += 1;
        }
        self.windows.meas_from = i + 1;
    }

    /// Both sums added up afresh, in order.
    fn refresh(&mut self) {
        let w = self.windows;
        let sent = (w.cmd_from..w.cmd_to).map(|i| self.at(i).2);
        let cmd_sum = (
            sent.clone().map(|c| c.v).sum::<f64>(),
            sent.map(|c| c.omega).sum::<f64>(),
        );
        let (mut along, mut turned) = (0.0, 0.0);
        for i in w.meas_from..self.end().saturating_sub(1) {
            let (a, t) = self.pair(i);
            along += a;
            turned += t;
        }
        self.windows = Windows {
            cmd_sum,
            meas_sum: (along, turned),
            slid: 0,
            ..w
        };
    }

    /// Mean signed speed and turn rate odometry shows over its window.
    fn measured(&self) -> Command {
        let (from, end) = (self.windows.meas_from, self.end());
        if end < from + 2 {
            return Command::ZERO;
        }
        let duration = self.at(end - 1).0 - self.at(from).0;
        let (along, turned) = self.windows.meas_sum;
        if duration.is_finite() && duration > 0.0 {
            Command::new(along / duration, turned / duration)
        } else {
            Command::ZERO
        }
    }

    /// Mean command sent over its window.
    fn commanded(&self) -> Command {
        let w = &self.windows;
        let n = (w.cmd_to - w.cmd_from).max(1) as f64;
        Command::new(w.cmd_sum.0 / n, w.cmd_sum.1 / n)
    }
}

#[cfg(test)]
mod tests;
