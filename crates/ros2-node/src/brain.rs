//! The node's brain, free of DDS: fed the map, the frames, odometry, scans and goals as
//! they arrive, with the time on the node's clock, it plans, hands the mission to
//! `onboard`'s pilot (controller, watchdog, collision monitor, the navigator's replans
//! and recoveries, exactly as in simulation) and returns, each control period, the
//! command and what changed. It stops the robot when an input goes stale.
//!
//! When its settings localize, it owns the localizer (AMCL on the map and the scans):
//! each scan corrects map → odom before the pilot sees it, and a new goal waits until
//! the filter is sure where the robot is (`waiting: localizing`), so that the robot does
//! not set off on a wrong pose. A goal being driven is not stopped when the filter grows
//! unsure: its pilot's watchdog and monitor still guard it.

use lidar::Scan;
use localization::Localizer;
use model::{Command, Path, Pose};
use nalgebra::Matrix3;
use navigation::{NavConfig, Replanner};
use onboard::{Activity, Odometry, Pilot};
use planning::{Problem, World};

use crate::frames::{is_identity, recentre};
use crate::localize::{Localization, NotReady};
use crate::{InitialPose, NodeConfig, Status};

/// How a goal ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Reached (by the robot's own estimate of where it is).
    Reached,
    /// Given up, refused or unreachable, for this reason.
    GaveUp(String),
}

/// What the node publishes after a control period.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Output {
    /// The command for `/cmd_vel`, when one is to be sent (none while idle, so that a
    /// node without a goal does not fight a joystick).
    pub command: Option<Command>,
    /// Each status said since the last output, in order (a goal accepted and followed in
    /// one period says both).
    pub statuses: Vec<Status>,
    /// A new path to follow (map frame), for `/plan`.
    pub path: Option<Path>,
    /// How the goal ended, when it ended in this period.
    pub outcome: Option<Outcome>,
    /// map → odom, while the brain localizes: for `/tf`, every period.
    pub map_to_odom: Option<Pose>,
    /// The localizer's state after an update since the last output: for `/amcl_pose`
    /// and `/particle_cloud`.
    pub localization: Option<sim::Snapshot>,
}

/// The latest odometry: when it arrived (node clock, s), the pose in the odometry frame,
/// the twist.
#[derive(Debug, Clone, Copy)]
struct Fix {
    /// Which sample it is, counted from the first.
    sample: u64,
    at: f64,
    pose: Pose,
    twist: Command,
}

/// A goal being driven to.
struct Drive {
    pilot: Pilot<'static>,
    /// When it began (node clock, s): the pilot's clock starts at zero there.
    started: f64,
    /// Replans reported so far.
    replans: usize,
    /// Which odometry sample the pilot last saw, and the command it gave.
    last: Option<(u64, Command)>,
}

/// The navigator node's state between its inputs and its commands.
pub struct Brain {
    config: NodeConfig,
    world: Option<World>,
    map_to_odom: Pose,
    mount: Pose,
    odom: Option<Fix>,
    scan_at: Option<f64>,
    drive: Option<Drive>,
    status: Status,
    /// Statuses said and not yet published.
    said: Vec<Status>,
    /// A path to publish.
    new_path: Option<Path>,
    /// An outcome to report.
    outcome: Option<Outcome>,
    /// The robot was stopped for a stale input (and told so once).
    stale: bool,
    /// Robot seconds per wall second.
    time_scale: f64,
    /// The localizer, when the settings localize.
    localization: Option<Localization>,
    /// A goal waiting for the localizer to be sure.
    waiting_goal: Option<Pose>,
}

impl std::fmt::Debug for Brain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Brain")
            .field("status", &self.status)
            .field("map_to_odom", &self.map_to_odom)
            .field("driving", &self.drive.is_some())
            .finish_non_exhaustive()
    }
}

impl Brain {
    /// A brain with `config`, waiting for a map, odometry and a goal.
    pub fn new(config: NodeConfig) -> Self {
        Self {
            localization: Localization::new(&config),
            waiting_goal: None,
            config,
            world: None,
            map_to_odom: Pose::new(0.0, 0.0, 0.0),
            mount: Pose::new(0.0, 0.0, 0.0),
            odom: None,
            scan_at: None,
            drive: None,
            status: Status::Waiting("no map".into()),
            said: vec![Status::Waiting("no map".into())],
            new_path: None,
            outcome: None,
            stale: false,
            time_scale: 1.0,
        }
    }

    /// Its settings.
    pub fn config(&self) -> &NodeConfig {
        &self.config
    }

    /// The status now.
    pub fn status(&self) -> &Status {
        &self.status
    }

    /// The robot's clock runs `scale` times as fast as the wall (a simulator at R× on
    /// `/clock`): the next goal's replans get that much less wall time.
    pub fn set_time_scale(&mut self, scale: f64) {
        if scale.is_finite() && scale > 0.0 {
            self.time_scale = scale;
        }
    }

    /// Whether a goal is being driven to.
    pub fn driving(&self) -> bool {
        self.drive.is_some()
    }

    /// When (node clock) the latest odometry arrived.
    pub fn odometry_arrived(&self) -> Option<f64> {
        self.odom.map(|f| f.at)
    }

    /// Whether odometry came that the pilot has not seen: a period ticked without it
    /// only repeats the last command.
    pub fn fresh_odometry(&self) -> bool {
        let seen = self.drive.as_ref().and_then(|d| d.last).map(|(s, _)| s);
        self.odom.is_some_and(|f| seen != Some(f.sample))
    }

    /// The pilot driving the goal, if any: its path, its navigator's layer.
    pub fn pilot(&self) -> Option<&Pilot<'static>> {
        self.drive.as_ref().map(|d| &d.pilot)
    }

    /// Whether it has a map to plan on.
    pub fn has_map(&self) -> bool {
        self.world.is_some()
    }

    /// The map to plan the next goals on (the goal being driven keeps the one it began
    /// with).
    pub fn set_map(&mut self, world: World) {
        if let Some(l) = &mut self.localization {
            l.set_map(&world, self.odom.map(|f| f.pose));
            if let Some(m) = l.localizer().map(Localizer::map_to_odom) {
                self.map_to_odom = m;
            }
        }
        self.world = Some(world);
        if matches!(self.status, Status::Waiting(_)) {
            self.say(Status::Waiting("no goal".into()));
        }
    }

    /// Where the odometry frame lies in the map (another localizer's map → odom).
    /// Ignored while the brain localizes: map → odom is its own then.
    pub fn set_map_to_odom(&mut self, map_to_odom: Pose) {
        if self.localization.is_none() {
            self.map_to_odom = map_to_odom;
        }
    }

    /// Where the odometry frame lies in the map now.
    pub fn map_to_odom(&self) -> Pose {
        self.map_to_odom
    }

    /// Whether it localizes itself (and so publishes map → odom).
    pub fn localizing(&self) -> bool {
        self.localization.is_some()
    }

    /// Its localizer, once the map is in (when it localizes).
    pub fn localizer(&self) -> Option<&Localizer> {
        self.localization.as_ref().and_then(Localization::localizer)
    }

    /// Where the lidar is on the robot (base_footprint → the scan's frame).
    pub fn set_mount(&mut self, mount: Pose) {
        self.mount = mount;
    }

    /// The robot is at `pose` in the map, give or take `covariance` of (x, y, θ) (RViz's
    /// "2D Pose Estimate"). Localizing, the filter starts again round it (with a small
    /// diagonal covariance if that one is not one; before the map, once it comes);
    /// otherwise map → odom is set so that the current odometry lands there (ignored
    /// before any odometry). A pose that is not a finite place is refused.
    pub fn set_initial_pose(&mut self, pose: Pose, covariance: Matrix3<f64>) -> InitialPose {
        let odom = self.odom.map(|f| f.pose);
        if let Some(l) = &mut self.localization {
            let (taken, map_to_odom) = l.reset(pose, covariance, odom);
            if let Some(m) = map_to_odom {
                self.map_to_odom = m;
            }
            return taken;
        }
        if !pose.is_finite() {
            return InitialPose::Refused;
        }
        if let Some(odom) = odom {
            self.map_to_odom = pose.compose(odom.inverse());
        }
        InitialPose::Taken
    }

    /// Where the robot believes it is in the map: map → odom ∘ odometry.
    pub fn pose(&self) -> Option<Pose> {
        self.odom.map(|f| self.map_to_odom.compose(f.pose))
    }

    /// Odometry arrived at `now`: the pose in the odometry frame, the body twist.
    pub fn odometry(&mut self, now: f64, pose: Pose, twist: Command) {
        if pose.is_finite() && twist.v.is_finite() && twist.omega.is_finite() {
            let sample = self.odom.map_or(0, |f| f.sample + 1);
            self.odom = Some(Fix {
                sample,
                at: now,
                pose,
                twist,
            });
        }
    }

    /// A scan arrived at `now`, in the lidar's frame: the localizer weighs it (and moves
    /// map → odom), then the pilot's monitor keeps its points and the navigator decides
    /// on it.
    pub fn scan(&mut self, now: f64, scan: &Scan) {
        self.scan_at = Some(now);
        if self.drive.is_none() && self.localization.is_none() {
            return;
        }
        let Some(fix) = self.odom else { return };
        let mut scan = if is_identity(self.mount) {
            scan.clone()
        } else {
            recentre(scan, self.mount)
        };
        if let Some(l) = &mut self.localization
            && let Some(m) = l.observe(now, fix.pose, &scan)
        {
            self.map_to_odom = m;
        }
        let pose = self.map_to_odom.compose(fix.pose);
        let Some(drive) = &mut self.drive else { return };
        // The pilot's clock: the drive's, which the ticks share.
        scan.time = now - drive.started;
        if drive.pilot.scan(&scan, pose) {
            self.new_path = Some(drive.pilot.path().clone());
        }
    }

    /// A new goal in the map frame: planned from where the robot is, driven from the next
    /// period on. It pre-empts the goal being driven.
    pub fn goal(&mut self, now: f64, goal: Pose) {
        self.drive = None;
        self.waiting_goal = None;
        match self.localization.as_ref().and_then(Localization::not_ready) {
            Some(NotReady::Localizing) => {
                self.waiting_goal = Some(goal);
                self.say(Status::Waiting("localizing".into()));
                return;
            }
            Some(NotReady::Failed(why)) => return self.end(Outcome::GaveUp(why)),
            None => {}
        }
        match self.plan(now, goal) {
            Ok(drive) => {
                self.new_path = Some(drive.pilot.path().clone());
                self.drive = Some(drive);
                self.say(Status::Accepted(goal));
            }
            Err(reason) => self.end(Outcome::GaveUp(reason)),
        }
    }

    fn plan(&self, now: f64, goal: Pose) -> Result<Drive, String> {
        let world = self.world.as_ref().ok_or("no map yet")?;
        let start = self.pose().ok_or("no odometry yet")?;
        let c = &self.config;
        let problem =
            Problem::new(world, c.robot, start, goal).map_err(|e| format!("cannot plan: {e}"))?;
        // What clearance is worth: the configuration's, else the map's default, for the
        // first plan and the replans alike.
        let clearance = c
            .navigation
            .clearance
            .unwrap_or_else(|| planning::default_clearance(world));
        let mut planning = c.planning;
        planning.set_clearance(clearance);
        let plan = planning::plan(&problem, c.planner, &planning, c.seed)
            .map_err(|e| format!("no path: {e}"))?;
        let mut navigator: NavConfig = c.navigation;
        navigator.clearance = Some(clearance);
        // A replan's wall-clock bound is in the robot's time: a robot run faster than
        // real time (a simulator at R×) has R times less wall for it.
        navigator.replan_time_limit = navigator
            .replan_time_limit
            .map(|l| l.div_f64(self.time_scale.max(1.0)));
        let replanner = Replanner::new(
            world,
            c.robot,
            goal,
            navigator,
            plan.path.duration(),
            c.seed,
        );
        let pilot = Pilot::new(
            c.robot,
            c.controller,
            plan.path,
            goal,
            c.pilot,
            Some(Box::new(replanner)),
        )
        .map_err(|e| format!("cannot drive: {e}"))?;
        Ok(Drive {
            pilot,
            started: now,
            replans: 0,
            last: None,
        })
    }

    /// Stops the robot for good and says why (a signal, the node shutting down).
    pub fn stop(&mut self, reason: &str) -> Output {
        self.drive = None;
        self.waiting_goal = None;
        self.say(Status::Stopped(reason.to_string()));
        let mut out = self.take_output();
        out.command = Some(Command::ZERO);
        out
    }

    /// The control period starting at `now`: the command and what changed.
    pub fn tick(&mut self, now: f64) -> Output {
        self.start_waiting_goal(now);
        let Some(fix) = self.odom.filter(|_| self.drive.is_some()) else {
            return self.take_output();
        };
        if let Some(why) = self.stale_input(now, fix) {
            if !self.stale {
                self.stale = true;
                self.say(Status::Stopped(why));
            }
            let mut out = self.take_output();
            out.command = Some(Command::ZERO);
            return out;
        }
        self.stale = false;
        let pose = self.map_to_odom.compose(fix.pose);
        // No odometry since the last period: the base keeps the last command, and the
        // pilot is not shown a robot that seems not to move.
        if !self.fresh_odometry()
            && let Some((_, command)) = self.drive.as_ref().and_then(|d| d.last)
        {
            let mut out = self.take_output();
            out.command = Some(command);
            return out;
        }
        let drive = self.drive.as_mut().expect("checked above");
        let t = now - drive.started;
        let tick = drive.pilot.tick(Odometry {
            t,
            pose,
            twist: fix.twist,
        });
        drive.last = Some((fix.sample, tick.command));
        let status = self.activity_status(tick.activity);
        let mut command = tick.command;
        if tick.done {
            command = Command::ZERO;
            let outcome = self.finish(pose);
            self.end(outcome);
        } else if let Some(s) = status {
            self.say(s);
        }
        let mut out = self.take_output();
        out.command = Some(command);
        out
    }

    /// The goal that waited for the localizer, once it is sure where the robot is.
    fn start_waiting_goal(&mut self, now: f64) {
        let ready = self
            .localization
            .as_ref()
            .is_none_or(|l| l.not_ready() != Some(NotReady::Localizing));
        if ready && let Some(goal) = self.waiting_goal.take() {
            self.goal(now, goal);
        }
    }

    /// Why the robot may not move on what it has: odometry or scans too old.
    fn stale_input(&self, now: f64, fix: Fix) -> Option<String> {
        let limit = self.config.stale_after;
        let odom_age = now - fix.at;
        if odom_age > limit {
            return Some(format!("odometry stale ({odom_age:.2} s)"));
        }
        let drive = self.drive.as_ref()?;
        // Scans are needed once the drive has had time to get its first.
        let since = self.scan_at.unwrap_or(drive.started).max(drive.started);
        let scan_age = now - since;
        (drive.pilot.config().monitor.is_some() && scan_age > limit)
            .then(|| format!("scans stale ({scan_age:.2} s)"))
    }

    /// The status the pilot's activity calls for, when it differs from the one said.
    fn activity_status(&mut self, activity: Activity) -> Option<Status> {
        let drive = self.drive.as_mut()?;
        let report = drive.pilot.navigator().and_then(|n| n.report());
        let replans = report.map_or(0, |r| r.replans.len());
        let status = if replans > drive.replans {
            drive.replans = replans;
            let reason = report
                .and_then(|r| r.replans.last())
                .map_or("", |r| r.reason);
            Status::Replanning(reason.to_string())
        } else {
            match activity {
                Activity::Following | Activity::Replanned => Status::Following,
                Activity::Stopped => Status::Blocked("held by the collision monitor".into()),
                Activity::Recovering => Status::Blocked("recovering: backing up".into()),
            }
        };
        // Replanning is said once; then following again.
        let same = std::mem::discriminant(&status) == std::mem::discriminant(&self.status);
        (!same || matches!(status, Status::Replanning(_))).then_some(status)
    }

    /// The goal's end, judged by the pilot on where the robot believes it is.
    fn finish(&mut self, pose: Pose) -> Outcome {
        let drive = self.drive.take().expect("a drive ended");
        if drive.pilot.reached(pose) {
            return Outcome::Reached;
        }
        let report = drive.pilot.finish();
        let reason = match (report.gave_up, report.fault) {
            (Some((reason, _)), _) => reason,
            (None, Some((fault, _))) => format!("stopped by the watchdog: {fault}"),
            (None, None) => "did not reach the goal in time".to_string(),
        };
        Outcome::GaveUp(reason)
    }

    fn end(&mut self, outcome: Outcome) {
        self.say(match &outcome {
            Outcome::Reached => Status::Reached,
            Outcome::GaveUp(reason) => Status::GaveUp(reason.clone()),
        });
        self.outcome = Some(outcome);
    }

    fn say(&mut self, status: Status) {
        // A bounded backlog: a caller that never takes the output keeps the latest.
        if status != self.status {
            if self.said.len() >= 64 {
                self.said.remove(0);
            }
            self.said.push(status.clone());
            self.status = status;
        }
    }

    fn take_output(&mut self) -> Output {
        Output {
            command: None,
            statuses: std::mem::take(&mut self.said),
            path: self.new_path.take(),
            outcome: self.outcome.take(),
            map_to_odom: self.localization.is_some().then_some(self.map_to_odom),
            localization: self
                .localization
                .as_mut()
                .and_then(Localization::take_update),
        }
    }
}
