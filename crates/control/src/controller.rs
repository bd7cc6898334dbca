//! The closed loop's decisions: track the path while it lasts, then regulate to the goal
//! posture, then stop — either when the stop rule holds or when the posture phase has run
//! out of time.

use model::{Command, Path, Pose, Robot};

use crate::{ControllerConfig, GoalTolerance};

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
        let (phase, reference, b, requested) = if t < self.path.duration() {
            let tracking = self.controller.track(odometry, self.path, t);
            (
                Phase::Tracking,
                tracking.reference.pose,
                tracking.b,
                tracking.command,
            )
        } else {
            let c = self.controller.regulate(odometry, self.goal);
            (Phase::Posture, self.goal, 0.0, c)
        };
        let done = phase == Phase::Posture
            && (self.controller.tolerance.reached(odometry, self.goal) || t >= self.deadline);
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

    #[test]
    fn tracks_while_the_path_lasts_then_regulates_then_times_out() {
        let path = line();
        let goal = path.end();
        let c = Controller::new(
            ControllerConfig::KANAYAMA,
            Robot::TURTLEBOT3_WAFFLE,
            &path,
            goal,
            2.0,
        );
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
    fn saturation_keeps_the_curve() {
        let path = line();
        let robot = Robot::TURTLEBOT3_WAFFLE;
        let c = Controller::new(ControllerConfig::KANAYAMA, robot, &path, path.end(), 2.0);
        // Far off the path the law asks for more than the wheels give; Scale keeps v/ω.
        let s = c.step(Pose::new(0.0, -0.5, 0.0), 1.0);
        assert!(robot.is_drivable(s.command, 1e-12), "{s:?}");
        let k = |c: Command| c.omega / c.v;
        assert!((k(s.command) - k(s.requested)).abs() < 1e-9, "{s:?}");
    }
}
