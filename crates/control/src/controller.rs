//! The closed loop's decisions: track the path while it lasts, then regulate to the goal
//! posture, then stop — either when the stop rule holds or when the posture phase has run
//! out of time.

use model::{Command, Path, Pose, Robot, wrap_angle};

use crate::{ControllerConfig, GoalTolerance};

/// How near the goal an estimate must come for the robot to park (m): the estimate's own
/// error spends part of contract §4's 5 cm, so not much more than its jumps.
pub const PARK_ENTRY: f64 = 0.01;

/// How far the believed pose of a parked robot may move from the goal before it drives
/// again (m): contract §4's tolerance, within which the goal counts as reached.
pub const PARK_RELEASE: f64 = GoalTolerance::REPORT.position;

/// Which controller produced a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Following the path.
    Tracking,
    /// Regulating to the goal pose.
    Posture,
    /// Stopped by the watchdog.
    Fault,
}

impl Phase {
    /// The track log's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Phase::Tracking => "tracking",
            Phase::Posture => "posture",
            Phase::Fault => "fault",
        }
    }
}

/// What the controller decided at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Which controller ran.
    pub phase: Phase,
    /// The reference pose (the goal during the posture phase).
    pub reference: Pose,
    /// Distance of point B ahead of the axle (0 when the law has none, and in posture).
    pub b: f64,
    /// The command the law asked for (zero once stopped).
    pub requested: Command,
    /// The command to send to the base: `requested` after the controller's saturation.
    pub command: Command,
    /// The run is over: the stop rule holds, or the posture phase ran out of time.
    pub done: bool,
}

/// A [`ControllerConfig`] following one path to one goal: call [`Controller::step`] once per
/// control period with the pose the robot believes it has (odometry) and the time.
///
/// ```
/// use control::{Controller, ControllerConfig};
/// use model::{Command, Path, PathSample, Pose, Robot, integrate};
/// // One metre straight on at 0.2 m/s.
/// let (a, b) = (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 0.0, 0.0));
/// let path = Path::new(vec![
///     PathSample { t: 0.0, pose: a, command: Command::new(0.2, 0.0) },
///     PathSample { t: 5.0, pose: b, command: Command::ZERO },
/// ]).unwrap();
/// let robot = Robot::TURTLEBOT3_WAFFLE;
/// let controller = Controller::new(ControllerConfig::KANAYAMA, robot, &path, b, 30.0);
/// let (mut pose, dt) = (a, 0.05);
/// for k in 0.. {
///     let step = controller.step(pose, k as f64 * dt);
///     if step.done { break; }
///     pose = integrate(pose, robot.saturate(step.command), dt);
/// }
/// assert!(controller.reached(pose));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Controller<'p> {
    controller: ControllerConfig,
    robot: Robot,
    path: &'p Path,
    goal: Pose,
    deadline: f64,
}

impl<'p> Controller<'p> {
    /// `controller` along `path` to `goal`; the posture phase may last `posture_timeout`
    /// seconds after the path ends.
    pub fn new(
        controller: ControllerConfig,
        robot: Robot,
        path: &'p Path,
        goal: Pose,
        posture_timeout: f64,
    ) -> Self {
        Self {
            controller,
            robot,
            path,
            goal,
            deadline: path.duration() + posture_timeout,
        }
    }

    /// The controller.
    pub fn config(&self) -> &ControllerConfig {
        &self.controller
    }

    /// The decision at time `t` for the believed pose `odometry`.
    pub fn step(&self, odometry: Pose, t: f64) -> Step {
        self.decide(odometry, t, false)
    }

    /// [`Self::step`] for a robot that has parked ([`Self::parked`]): only the heading is
    /// left to regulate, turning in place, and the stop rule asks only for the heading.
    pub fn step_parked(&self, odometry: Pose, t: f64) -> Step {
        self.decide(odometry, t, true)
    }

    /// Whether a robot at `odometry` at `t` is parked at the goal, given whether it `was`
    /// and whether the believed pose is a localizer's `estimated` one. An estimate moves
    /// by a centimetre or two at each correction, more than the fine tolerance's 5 mm:
    /// aiming that fine, the polar law, singular at the goal, takes each correction for a
    /// goal to drive to and spins the robot on the spot until the posture phase times
    /// out. So on an estimate a controller that aligns in place parks once within
    /// [`PARK_ENTRY`] (or its position tolerance, if wider) in the posture phase, and stays
    /// parked until the estimate is [`PARK_RELEASE`] from the goal, as Nav2's stateful
    /// goal checker does. On odometry, smooth, the polar law converges and it never parks.
    pub fn parked(&self, was: bool, odometry: Pose, t: f64, estimated: bool) -> bool {
        if !(estimated && self.controller.align_in_place) || t < self.path.duration() {
            return false;
        }
        let enter = self.controller.tolerance.position.max(PARK_ENTRY);
        let within = if was { enter.max(PARK_RELEASE) } else { enter };
        odometry.distance(&self.goal) <= within
    }

    fn decide(&self, odometry: Pose, t: f64, parked: bool) -> Step {
        let (phase, reference, b, requested) = if t < self.path.duration() {
            let tracking = self.controller.track(odometry, self.path, t);
            (
                Phase::Tracking,
                tracking.reference.pose,
                tracking.b,
                tracking.command,
            )
        } else if parked {
            let turn = wrap_angle(self.goal.theta - odometry.theta);
            let c = Command::new(0.0, self.controller.posture.k2 * turn);
            (Phase::Posture, self.goal, 0.0, c)
        } else {
            let c = self.controller.regulate(odometry, self.goal);
            (Phase::Posture, self.goal, 0.0, c)
        };
        let reached = if parked {
            wrap_angle(self.goal.theta - odometry.theta).abs() <= self.controller.tolerance.heading
        } else {
            self.controller.tolerance.reached(odometry, self.goal)
        };
        let done = phase == Phase::Posture && (reached || t >= self.deadline);
        let (requested, command) = if done {
            (Command::ZERO, Command::ZERO)
        } else {
            let sent = self.controller.saturation.apply(&self.robot, requested);
            (requested, sent)
        };
        Step {
            phase,
            reference,
            b,
            requested,
            command,
            done,
        }
    }

    /// Whether the true pose `truth` counts as having reached the goal: within contract §4's
    /// tolerance (0.05 m, 0.15 rad), whatever the controller's stop rule. A controller aiming
    /// finer is not failed by odometry noise below that; one stopping coarser is not
    /// credited with a goal it did not reach.
    pub fn reached(&self, truth: Pose) -> bool {
        GoalTolerance::REPORT.reached(truth, self.goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::PathSample;

    fn line() -> Path {
        let (a, b) = (Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 0.0, 0.0));
        Path::new(vec![
            PathSample {
                t: 0.0,
                pose: a,
                command: Command::new(0.2, 0.0),
            },
            PathSample {
                t: 5.0,
                pose: b,
                command: Command::ZERO,
            },
        ])
        .unwrap()
    }

    /// Kanayama's controller along `path` to its end, the posture phase `timeout` long.
    fn kanayama(path: &Path, timeout: f64) -> Controller<'_> {
        let robot = Robot::TURTLEBOT3_WAFFLE;
        Controller::new(ControllerConfig::KANAYAMA, robot, path, path.end(), timeout)
    }

    #[test]
    fn tracks_while_the_path_lasts_then_regulates_then_times_out() {
        let path = line();
        let goal = path.end();
        let c = kanayama(&path, 2.0);
        let far = Pose::new(0.5, 0.3, 1.0);
        let s = c.step(far, 4.99);
        assert_eq!(s.phase, Phase::Tracking);
        assert!(!s.done);
        let s = c.step(far, 5.0);
        assert_eq!((s.phase, s.reference, s.b), (Phase::Posture, goal, 0.0));
        assert!(!s.done && s.command != Command::ZERO);
        // Past the posture timeout the run ends, wherever the robot is, with a zero command.
        let s = c.step(far, 7.0);
        assert!(s.done);
        assert_eq!((s.requested, s.command), (Command::ZERO, Command::ZERO));
        // On the goal the stop rule ends it at once.
        assert!(c.step(goal, 5.0).done);
        assert!(c.reached(goal) && !c.reached(far));
    }

    #[test]
    fn an_estimate_parks_within_a_centimetre_and_stays_parked_to_the_release() {
        let path = line();
        let goal = path.end();
        let c = kanayama(&path, 30.0);
        let at = |d: f64| Pose::new(goal.x + d, goal.y, goal.theta + 1.0);
        let t = path.duration();
        // Odometry never parks; nor does a robot still tracking.
        assert!(!c.parked(false, at(0.0), t, false));
        assert!(!c.parked(false, at(0.0), t - 0.1, true));
        // An estimate parks within 1 cm, wider than the fine 5 mm ...
        assert!(c.parked(false, at(0.008), t, true));
        assert!(!c.parked(false, at(0.012), t, true));
        // ... and stays parked until it is 5 cm off the goal.
        assert!(c.parked(true, at(0.045), t, true));
        assert!(!c.parked(true, at(0.055), t, true));
        // The report's controller runs its polar law to the end.
        let report = Controller::new(
            ControllerConfig::REPORT,
            Robot::TURTLEBOT3_WAFFLE,
            &path,
            goal,
            30.0,
        );
        assert!(!report.parked(true, at(0.0), t, true));
        // Parked, it turns in place and stops on the heading alone, 2 cm off.
        let s = c.step_parked(at(0.02), t);
        assert_eq!(s.command.v, 0.0);
        assert!(s.command.omega < 0.0 && !s.done, "{s:?}");
        let facing = Pose::new(goal.x + 0.02, goal.y, goal.theta + 0.01);
        assert!(c.step_parked(facing, t).done && !c.step(facing, t).done);
    }

    /// An estimate that jumps by up to 1.8 cm round the goal at every update (5 Hz), the robot
    /// turned a radian from the goal heading: parked, it faces the goal in 4 s (k2 = 1);
    /// on the polar law alone it spins until the posture phase runs out.
    #[test]
    fn a_jittering_estimate_at_the_goal_turns_to_the_heading_instead_of_spinning() {
        let path = line();
        let goal = path.end();
        let c = kanayama(&path, 30.0);
        let finish = |latch: bool| {
            let mut truth = Pose::new(goal.x, goal.y, goal.theta - 1.0);
            let mut parked = false;
            let dt = 0.05;
            for k in 0..600 {
                let t = path.duration() + f64::from(k) * dt;
                let jump = [0.015, -0.004, 0.010, -0.015, 0.006][(k / 4 % 5) as usize];
                let seen = Pose::new(truth.x + jump, truth.y - 0.7 * jump, truth.theta);
                parked = c.parked(parked, seen, t, latch);
                let s = if parked {
                    c.step_parked(seen, t)
                } else {
                    c.step(seen, t)
                };
                if s.done {
                    return t - path.duration();
                }
                truth = model::integrate(truth, s.command, dt);
            }
            f64::INFINITY
        };
        let latched = finish(true);
        assert!(latched < 5.0, "{latched}");
        assert!(finish(false) > 25.0);
    }

    #[test]
    fn saturation_keeps_the_curve() {
        let path = line();
        let robot = Robot::TURTLEBOT3_WAFFLE;
        let c = kanayama(&path, 2.0);
        // Far off the path the law asks for more than the wheels give; Scale keeps v/ω.
        let s = c.step(Pose::new(0.0, -0.5, 0.0), 1.0);
        assert!(robot.is_drivable(s.command, 1e-12), "{s:?}");
        let k = |c: Command| c.omega / c.v;
        assert!((k(s.command) - k(s.requested)).abs() < 1e-9, "{s:?}");
    }
}
