//! The pilot: what the robot runs every control period. Fed the scans as they arrive and
//! the odometry each period, it returns the command for the base: the controller's, unless
//! the navigator has chosen otherwise, limited by the collision monitor, overruled by the
//! watchdog.

use control::{Controller, ControllerConfig, Fault, Phase, Watchdog, WatchdogConfig};
use lidar::Scan;
use localization::Localizer;
use model::{Command, Path, Pose, Robot};
use navigation::{Decision, Navigator, Sensing};

use crate::explore::{Explorer, Rivals};
use crate::{Activity, Monitor, MonitorConfig, MonitorReport, PilotError};

mod localize;

pub use localize::{
    EXPLORE_TIME, FIRST_TURN, LOCALIZE_LIMIT, LOCALIZE_TURN, RIVAL_WINS, TOLD_APART, TOLD_RUNS,
};
use localize::{is_sure, judge_place};

/// The pilot's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PilotConfig {
    /// Control rate (Hz): [`Pilot::tick`] is called once per period.
    pub rate_hz: f64,
    /// How long the posture regulator may take after the path ends (s).
    pub posture_timeout: f64,
    /// Stop the robot when it does not do what it is told ([`control::Watchdog`]).
    pub watchdog: bool,
    /// How long the drive takes to act on a command (s): a period, the drive's latency and
    /// its lag. Odometry at t shows the commands sent that long ago.
    pub reaction: f64,
    /// The lidar-driven collision monitor between the controller and the motors, if any.
    pub monitor: Option<MonitorConfig>,
}

/// What the body reports each control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Odometry {
    /// Time (s).
    pub t: f64,
    /// The pose the robot believes it has.
    pub pose: Pose,
    /// The body velocity the wheels report.
    pub twist: Command,
}

/// The pilot's decision for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// The command for the base, held until the next tick.
    pub command: Command,
    /// What the controller (or the navigator's recovery) asked for.
    pub requested: Command,
    /// The reference pose (the goal during the posture phase).
    pub reference: Pose,
    /// Which controller ran.
    pub phase: Phase,
    /// Distance of point B ahead of the axle (0 during posture).
    pub b: f64,
    /// What the robot is doing.
    pub activity: Activity,
    /// The monitor's scaling of the command (1: untouched, 0: stopped).
    pub monitor_scale: f64,
    /// Where the localizer puts the robot on the map (map → odom ∘ odometry), when the
    /// pilot localizes.
    pub estimate: Option<Pose>,
    /// The mission is over: the goal's stop rule held, time ran out, the watchdog stopped
    /// the robot, the navigator gave up, or the monitor held it far past its deadline.
    pub done: bool,
}

/// What the pilot did over a mission.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PilotReport {
    /// The watchdog's fault and when it was raised (s).
    pub fault: Option<(Fault, f64)>,
    /// Why the navigator gave up, and when (s).
    pub gave_up: Option<(String, f64)>,
    /// What the collision monitor did, when there was one.
    pub monitor: Option<MonitorReport>,
}

/// How the pilot is driven between the navigator's decisions.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Follow,
    Drive(Command),
    Hold,
    /// Turning in place until the localizer is sure where the robot is, then to the
    /// path's first heading: since when (s), once the first tick has come, and for how
    /// many updates running the scan has told the estimate's place from every other.
    Localize {
        since: Option<f64>,
        told: usize,
    },
}

/// How long past its deadline a mission held back by the collision monitor may go on (s).
const STALL_LIMIT: f64 = 60.0;

/// How long the robot may take to come to rest after a fault (s).
const FAULT_STOP: f64 = 5.0;

/// A correction of the estimate within this many of its standard deviations (along its
/// widest axis) is a refinement the watchdog excuses; a larger one means the robot was
/// not where it was thought to be, and the tracking bound judges it.
pub const JUMP_SIGMAS: f64 = 3.0;

/// The robot's loop: controller, watchdog, collision monitor and navigator, between the
/// body's sensors and its motors. It knows nothing of how the body moves.
pub struct Pilot<'n> {
    robot: Robot,
    controller: ControllerConfig,
    goal: Pose,
    config: PilotConfig,
    /// The path followed: the planned one, then each the navigator gives.
    path: Path,
    navigator: Option<Box<dyn Navigator + 'n>>,
    monitor: Option<Monitor>,
    watchdog: Option<Watchdog>,
    fault: Option<(Fault, f64)>,
    /// Where along the path's clock the controller is (s), under a monitor.
    path_time: f64,
    /// When the current path began (s).
    path_started: f64,
    mode: Mode,
    gave_up: Option<(String, f64)>,
    /// The command the base was last given.
    last_command: Command,
    /// The monitor's scaling of the last command.
    scale: f64,
    /// The control period (s).
    period: f64,
    /// The navigator took a new path at the latest scan, not yet reported by a tick.
    replanned: bool,
    /// Parked at the goal: only the heading is left ([`Controller::parked`]).
    parked: bool,
    /// Where the robot is on the map, from its lidar and odometry, if it localizes.
    localizer: Option<Localizer>,
    /// Driving to look, once a global start's first turn has not localized it.
    explorer: Option<Explorer>,
    /// The command while localizing, worked out at the tick.
    localize_command: Command,
}

impl std::fmt::Debug for Pilot<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pilot")
            .field("goal", &self.goal)
            .field("mode", &self.mode)
            .field("path_time", &self.path_time)
            .field("fault", &self.fault)
            .field("gave_up", &self.gave_up)
            .finish_non_exhaustive()
    }
}

impl<'n> Pilot<'n> {
    /// A pilot for `robot` driving `path` to `goal` with `controller`; with a `navigator`
    /// (its own, or one lent as `Box::new(&mut navigator)`), which needs the monitor's
    /// lidar: without a monitor in `config` the LDS-01 one ([`MonitorConfig::LDS_01`]) is
    /// used.
    ///
    /// # Errors
    /// [`PilotError`] for a rate, timeout or monitor setting that cannot work.
    pub fn new(
        robot: Robot,
        controller: ControllerConfig,
        path: Path,
        goal: Pose,
        mut config: PilotConfig,
        navigator: Option<Box<dyn Navigator + 'n>>,
    ) -> Result<Self, PilotError> {
        config.monitor = MonitorConfig::running(config.monitor, navigator.is_some());
        config.validate()?;
        let monitor = match config.monitor {
            Some(m) => Some(Monitor::new(m, config.reaction).map_err(PilotError::Lidar)?),
            None => None,
        };
        let watchdog = config.watchdog.then(|| {
            Watchdog::new(
                WatchdogConfig::for_controller(&controller, &robot).with_lag(config.reaction),
            )
        });
        Ok(Self {
            robot,
            controller,
            goal,
            config,
            path,
            navigator,
            monitor,
            watchdog,
            fault: None,
            path_time: 0.0,
            path_started: 0.0,
            mode: Mode::Follow,
            gave_up: None,
            last_command: Command::ZERO,
            scale: 1.0,
            period: 1.0 / config.rate_hz,
            replanned: false,
            parked: false,
            localizer: None,
            explorer: None,
            localize_command: Command::ZERO,
        })
    }

    /// The pilot, localizing with `localizer`: from then on the controller, the navigator
    /// and the monitor work on the map pose it gives (map → odom ∘ odometry) instead of
    /// odometry alone. The monitor still judges every raw return of the lidar; it and
    /// the pilot see them in the same frame, so what it keeps clear of does not depend
    /// on the localizer being right.
    ///
    /// A localizer not yet sure where the robot is (a global start) holds the path back:
    /// the robot turns in place until the filter is sure and the scans fit its place
    /// better than any other on the map ([`Localizer::uniqueness`], on [`TOLD_RUNS`]
    /// updates running), then turns to the path's first heading and sets off, the path's
    /// clock starting then. With a monitor, after a whole turn ([`FIRST_TURN`]) it drives
    /// to look, up to [`crate::EXPLORE_LIMIT`], and once localized drives back along its
    /// track to the path's start; a sure estimate another place beats by [`RIVAL_WINS`]
    /// starts the filter again there. It gives up where it stands after
    /// [`LOCALIZE_LIMIT`] of turning without a monitor, or past the distance or
    /// [`EXPLORE_TIME`] with one: a robot that set off on a guess would drive the path
    /// from the wrong place.
    pub fn with_localizer(mut self, localizer: Localizer) -> Self {
        if !is_sure(&localizer) {
            self.mode = Mode::Localize {
                since: None,
                told: 0,
            };
        }
        self.localizer = Some(localizer);
        self
    }

    /// The localizer, if it localizes.
    pub fn localizer(&self) -> Option<&Localizer> {
        self.localizer.as_ref()
    }

    /// The localizer, to give it an initial pose.
    pub fn localizer_mut(&mut self) -> Option<&mut Localizer> {
        self.localizer.as_mut()
    }

    /// The map pose for the odometry pose `odom`: corrected by the localizer, or `odom`.
    fn on_map(&self, odom: Pose) -> Pose {
        self.localizer.as_ref().map_or(odom, |l| l.pose(odom))
    }

    /// The settings it runs with (the LDS-01 monitor added for a navigator).
    pub fn config(&self) -> &PilotConfig {
        &self.config
    }

    /// The path being followed.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The navigator, if it has one: what it did and saw so far.
    pub fn navigator(&self) -> Option<&dyn Navigator> {
        self.navigator.as_deref().map(|n| n as &dyn Navigator)
    }

    /// The goal driven to.
    pub fn goal(&self) -> Pose {
        self.goal
    }

    /// Takes in a scan, taken from `odom` (the odometry pose at the scan's time): the
    /// localizer weighs it, the monitor keeps its points and the navigator decides on it.
    /// Says whether the navigator took a new path. Without a monitor or a localizer,
    /// scans are ignored.
    pub fn scan(&mut self, scan: &Scan, odom: Pose) -> bool {
        if let Some(l) = &mut self.localizer {
            // Only a sure estimate's correction, on the path, is news the watchdog excuses:
            // a searching cloud's spread is metres, and the watchdog is not watching
            // while the robot localizes, recovers or holds.
            let excused = self.mode == Mode::Follow && is_sure(l);
            let expected = if excused {
                JUMP_SIGMAS * l.spread()[0]
            } else {
                0.0
            };
            let before = l.map_to_odom();
            let updated = l.observe(odom, scan);
            if updated && let Some(w) = &mut self.watchdog {
                let shift = l.map_to_odom().compose(before.inverse());
                w.relocated(scan.time, shift, before.compose(odom), expected);
            }
            if updated && let Mode::Localize { told, .. } = &mut self.mode {
                let looking = self.explorer.is_some();
                let (told_apart, rival) = judge_place(l, odom, looking);
                *told = if told_apart { *told + 1 } else { 0 };
                if let Some(e) = &mut self.explorer {
                    e.rivals(rival.map(|place| Rivals {
                        field: l.field().clone(),
                        own: l.map_to_odom(),
                        rival: place.compose(odom.inverse()),
                    }));
                }
            }
            if let Some(e) = &mut self.explorer {
                let held = self.monitor.as_ref().is_some_and(Monitor::is_stopped);
                e.observe(scan, odom, held, scan.time);
            }
        }
        let raw = odom;
        let odom = self.on_map(odom);
        let spread = self.localizer.as_ref().map_or([0.0; 2], Localizer::spread);
        let map_to_odom = self
            .localizer
            .as_ref()
            .map_or(Pose::new(0.0, 0.0, 0.0), Localizer::map_to_odom);
        let Some(monitor) = &mut self.monitor else {
            return false;
        };
        monitor.observe(
            scan,
            odom,
            self.navigator.as_deref().map(|n| n as &dyn Navigator),
        );
        let Some(navigator) = self.navigator.as_deref_mut() else {
            return false;
        };
        // Not localized yet: the navigator would judge the path from a guess.
        if self.gave_up.is_some() || matches!(self.mode, Mode::Localize { .. }) {
            return false;
        }
        let t = scan.time;
        let decision = navigator.decide(&Sensing {
            t,
            odometry: odom,
            scan,
            path: &self.path,
            path_time: self.path_time,
            command: self.last_command,
            monitor_stopped: monitor.is_stopped(),
            spread,
            odom: raw,
            map_to_odom,
        });
        let took_path = matches!(decision, Decision::Follow(_));
        self.mode = match decision {
            Decision::Keep => return false,
            Decision::Follow(new) => {
                self.path = new;
                self.path_time = 0.0;
                self.path_started = t;
                // Reported by the next tick, however many scans come before it.
                self.replanned = true;
                Mode::Follow
            }
            Decision::Drive(c) => Mode::Drive(c),
            Decision::Hold => Mode::Hold,
            Decision::GiveUp(reason) => {
                self.gave_up = Some((reason, t));
                Mode::Hold
            }
        };
        took_path
    }

    /// The command for the control period that starts at `odometry.t`.
    pub fn tick(&mut self, odometry: Odometry) -> Tick {
        let Odometry { t, pose, twist } = odometry;
        let raw = pose;
        let pose = self.on_map(raw);
        self.localize(pose, raw, t);
        let estimated = self.localizer.is_some();
        let parked = self
            .controller()
            .parked(self.parked, pose, self.clock(t), estimated);
        self.parked = parked && self.mode == Mode::Follow;
        let controller = self.controller();
        let mut step = self.decide(&controller, pose, t);
        let at_rest = twist.v.abs() < 1e-3 && twist.omega.abs() < 1e-2;
        match self.mode {
            Mode::Hold => step.done = self.gave_up.is_some() && at_rest,
            Mode::Drive(_) | Mode::Localize { .. } => step.done = false,
            Mode::Follow => {}
        }
        let asked = step.command;
        step.command = self.limit(asked, pose, t);
        self.watch(&mut step, asked, pose, t, at_rest);
        // Held back by the monitor for too long: the mission ends where the robot stands.
        // Looking for where it is has limits of its own, and the path has not begun.
        let deadline = self.path_started + self.path.duration() + self.config.posture_timeout;
        let looking = matches!(self.mode, Mode::Localize { .. });
        let stalled = self.monitor.is_some() && !looking && t > deadline + STALL_LIMIT;
        let replanned = std::mem::take(&mut self.replanned);
        self.last_command = step.command;
        Tick {
            command: step.command,
            requested: step.requested,
            reference: step.reference,
            phase: step.phase,
            b: step.b,
            activity: self.activity(replanned),
            monitor_scale: self.scale,
            estimate: self.localizer.is_some().then_some(pose),
            done: step.done || stalled,
        }
    }

    /// Whether the mission counts as having reached the goal with the robot at `truth`:
    /// no fault, not given up, and within the goal's tolerance.
    pub fn reached(&self, truth: Pose) -> bool {
        self.fault.is_none() && self.gave_up.is_none() && self.controller().reached(truth)
    }

    /// What it did.
    pub fn finish(self) -> PilotReport {
        PilotReport {
            fault: self.fault,
            gave_up: self.gave_up,
            monitor: self.monitor.map(|m| *m.report()),
        }
    }

    fn controller(&self) -> Controller<'_> {
        Controller::new(
            self.controller,
            self.robot,
            &self.path,
            self.goal,
            self.config.posture_timeout,
        )
    }

    /// The path's clock at mission time `t`: the mission's since the path was taken, or,
    /// under a monitor, slowed as the monitor slows the robot, so that the reference waits
    /// for a robot held back.
    fn clock(&self, t: f64) -> f64 {
        if self.monitor.is_some() {
            self.path_time
        } else {
            t - self.path_started
        }
    }

    /// The controller's step, or the navigator's recovery or hold, clipped to the wheels.
    fn decide(&self, controller: &Controller<'_>, odom: Pose, t: f64) -> control::Step {
        let tau = self.clock(t);
        let mut step = if self.parked {
            controller.step_parked(odom, tau)
        } else {
            controller.step(odom, tau)
        };
        match self.mode {
            Mode::Follow => {}
            Mode::Drive(c) => (step.requested, step.command) = (c, c),
            Mode::Localize { .. } => {
                let c = self.localize_command;
                (step.requested, step.command) = (c, c);
            }
            Mode::Hold => (step.requested, step.command) = (Command::ZERO, Command::ZERO),
        }
        step.command = self.robot.saturate(step.command);
        step
    }

    /// `asked` limited by the collision monitor, if there is one, to what the robot can
    /// stop from; the path's clock advances by the share let through.
    fn limit(&mut self, asked: Command, odom: Pose, t: f64) -> Command {
        let Some(m) = &mut self.monitor else {
            return asked;
        };
        let limited = m.limit(&self.robot, odom, asked, t);
        self.scale = if asked.v == 0.0 {
            1.0
        } else {
            limited.v / asked.v
        };
        // The path's clock runs only while the path is being followed.
        if self.mode == Mode::Follow {
            self.path_time += self.period * self.scale;
        }
        limited
    }

    /// The watchdog's verdict: once it has raised a fault, the command is zero until the
    /// robot is at rest.
    fn watch(
        &mut self,
        step: &mut control::Step,
        asked: Command,
        odom: Pose,
        t: f64,
        at_rest: bool,
    ) {
        if self.fault.is_none()
            && let Some(w) = &mut self.watchdog
        {
            // While the monitor overrules the controller, the reference runs on without
            // the robot: the watchdog waits for it to let go.
            if step.command != asked || self.mode != Mode::Follow {
                w.suspend();
            } else if let Some(f) = w.check(t, odom, step.reference, step.phase, step.command) {
                self.fault = Some((f, t));
            }
        }
        if let Some((_, at)) = self.fault {
            *step = control::Step {
                phase: Phase::Fault,
                reference: step.reference,
                b: 0.0,
                requested: Command::ZERO,
                command: Command::ZERO,
                done: at_rest || t >= at + FAULT_STOP,
            };
        }
    }

    /// What the track log says the robot did in this period.
    fn activity(&self, replanned: bool) -> Activity {
        let held = self.monitor.as_ref().is_some_and(Monitor::is_stopped);
        match self.mode {
            _ if replanned => Activity::Replanned,
            Mode::Drive(_) | Mode::Localize { .. } if !held => Activity::Recovering,
            Mode::Follow if !held => Activity::Following,
            _ => Activity::Stopped,
        }
    }
}
