//! Navigating a world that is not the map: at each lidar scan the [`Replanner`] keeps
//! what it saw in a rolling [`LocalLayer`], checks the path ahead against the map and the
//! layer with the exact swept check, replans when it is blocked, joining the new path on
//! the move, and when no way opens backs up and tries again, then gives up with the
//! reason. It is a [`Navigator`]: `onboard`'s pilot asks it at every scan, and its
//! collision monitor keeps every motion safe whatever this layer decides.
//!
//! ```
//! use model::Command;
//! use navigation::{Decision, NavConfig, Navigator, Replanner, Sensing};
//! use planning::{Algorithm, Config, Obstacle, Pose, Problem, Robot, World};
//! let known = World::new(8.0, 4.0, vec![]).unwrap();
//! // A box the map does not show, on the straight way.
//! let truth = known.with_obstacles(vec![Obstacle::rectangle([4.0, 2.0], [0.5, 0.5], 0.0).unwrap()]);
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! let (start, goal) = (Pose::new(2.0, 2.0, 0.0), Pose::new(7.0, 2.0, 0.0));
//! let config = Config::for_algorithm(&robot, Algorithm::Lattice);
//! let plan = planning::plan(&Problem::new(&known, robot, start, goal).unwrap(), Algorithm::Lattice, &config, 1).unwrap();
//! let mut nav = Replanner::new(&known, robot, goal, NavConfig::default(), plan.path.duration(), 1);
//! // The robot at the start sees the box 1.75 m ahead, within its 5 m window.
//! let mut lidar = lidar::Lidar::new(lidar::LidarConfig::LDS_01, 1).unwrap();
//! let scan = lidar.scan(&truth, start, 0.0);
//! let sensing = Sensing {
//!     t: 0.0, odometry: start, scan: &scan, path: &plan.path, path_time: 0.0,
//!     command: Command::ZERO, monitor_stopped: false, spread: [0.0; 2],
//!     odom: start, map_to_odom: Pose::new(0.0, 0.0, 0.0),
//! };
//! let Decision::Follow(detour) = nav.decide(&sensing) else { panic!("kept a blocked path") };
//! assert!(detour.duration() > plan.path.duration());
//! assert_eq!(nav.report().replans[0].reason, "path blocked");
//! ```
#![warn(missing_docs)]

mod contact;
mod layer;
mod mapped;
mod navigator;
mod replan;

use std::time::Instant;

use geometry::Shapes;
pub use layer::{LayerConfig, LocalLayer};
use lidar::LidarConfig;
use model::{Command, Motion, Path, Pose, Robot};
pub use navigator::{Decision, Navigator, Sensing};
use planning::{Algorithm, Config, Problem, World};
use serde::Serialize;

/// The navigator's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavConfig {
    /// Planner for replans.
    pub planner: Algorithm,
    /// Planner tried when the first finds nothing.
    pub fallback: Option<Algorithm>,
    /// Iteration (or expansion) budget of each replan: a bound that keeps replans
    /// deterministic, unlike a wall-clock limit.
    pub max_iterations: usize,
    /// The rolling window.
    pub layer: LayerConfig,
    /// What was seen is grown by this for planning (not for checking), so that the next
    /// scan's noise on it does not block a path planned along it; dropped when no way
    /// fits (m).
    pub plan_margin: f64,
    /// The lidar's numbers (for its noise, to tell the map's walls from new things).
    pub lidar: LidarConfig,
    /// A new path may start this close to something (m beyond the footprint), planned
    /// with the inflation shrunk to fit, rather than not at all. It must exceed the
    /// collision monitor's stop margin, or the monitor holds the robot on such a path.
    pub tight: f64,
    /// How far ahead on the old path a new one is joined while driving (s).
    pub lead: f64,
    /// How long the robot may be blocked (no way, or held by the monitor) before a
    /// recovery (s).
    pub recovery_after: f64,
    /// How far a recovery backs up (m).
    pub backup_distance: f64,
    /// At what speed (m/s).
    pub backup_speed: f64,
    /// Recoveries before giving up.
    pub max_recoveries: usize,
    /// Longest a navigation may take, as a multiple of the planned path's duration, plus
    /// a minute.
    pub timeout_factor: f64,
    /// A wall-clock bound on each planner of a replan, for a live loop, where a command
    /// late by a long replan costs more than a replan that found nothing this time. None
    /// (the default) keeps a run's files independent of how busy the machine was.
    pub replan_time_limit: Option<std::time::Duration>,
    /// What clearance is worth to replans; `None` (the default) is the known world's
    /// default (`planning::default_clearance`: priced on maps). A scenario sets its own.
    pub clearance: Option<planning::ClearanceCost>,
}

impl Default for NavConfig {
    /// Replans with the lattice (deterministic, near-optimal), falling back to `rrt`; a
    /// 5 m window at 5 cm; joins 1 s ahead; a recovery after 3 s blocked, backing up
    /// 0.25 m at 0.1 m/s, three times at most; a timeout of 3× the plan plus a minute.
    fn default() -> Self {
        Self {
            planner: Algorithm::Lattice,
            fallback: Some(Algorithm::Rrt),
            max_iterations: 20_000,
            layer: LayerConfig::DEFAULT,
            plan_margin: 0.1,
            tight: 0.06,
            lidar: LidarConfig::LDS_01,
            lead: 1.0,
            recovery_after: 3.0,
            backup_distance: 0.25,
            backup_speed: 0.1,
            max_recoveries: 3,
            timeout_factor: 3.0,
            replan_time_limit: None,
            clearance: None,
        }
    }
}

/// One replan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replan {
    /// When (s).
    pub t: f64,
    /// Why: `path blocked`, `held by the monitor`, or `resuming` (the way opened while
    /// holding or after a recovery).
    pub reason: &'static str,
    /// The planner that found the path.
    pub planner: &'static str,
    /// Where the new path starts (odometry frame): the robot, or the join ahead.
    pub from: [f64; 3],
    /// Joined ahead on the old path while driving (else planned from the robot).
    pub joined: bool,
    /// Rejoins the old path past what blocked it (else it goes to the goal).
    pub rejoined: bool,
    /// The new path's length (m).
    pub length: f64,
    /// The inflation it was planned with (m): smaller than the robot's when it started
    /// inside the inflation of something just seen.
    pub inflation: f64,
    /// Planner iterations (or expansions) it took.
    pub iterations: usize,
    /// Wall time of the replan (ms), every planner and world it tried; machine-dependent,
    /// so not in the summary file.
    #[serde(skip)]
    pub planning_ms: f64,
}

/// What the navigator did over a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct NavReport {
    /// Every replan, in order.
    pub replans: Vec<Replan>,
    /// Replans that found nothing.
    pub failed_replans: usize,
    /// Recoveries driven.
    pub recoveries: usize,
    /// Cells marked in the layer at the end.
    pub marked_cells: usize,
    /// Every place an obstacle was seen that the map does not hold (odometry frame,
    /// thinned to one per 10 cm square): for figures.
    #[serde(skip)]
    pub discovered: Vec<[f64; 2]>,
    /// Wall time of every replan, failed ones too, each with all the planners and worlds
    /// it tried (ms); not in the summary file.
    #[serde(skip)]
    pub planning_ms: Vec<f64>,
    /// Each replan's new path (odometry frame), for figures.
    #[serde(skip)]
    pub paths: Vec<Path>,
}

/// What the navigator is doing between scans.
#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    /// Following the path, or holding for a way since the time given.
    Going { blocked_since: Option<f64> },
    /// Backing up until the time given.
    Recovering { until: f64 },
}

/// A [`Navigator`] that replans with diffbot's planners.
#[derive(Debug)]
pub struct Replanner {
    known: World,
    robot: Robot,
    goal: Pose,
    config: NavConfig,
    /// The planners tried in turn, with their settings.
    planning: Vec<(Algorithm, Config)>,
    seed: u64,
    layer: Option<LocalLayer>,
    /// The 10 cm squares `report.discovered` has a point in.
    seen: std::collections::HashSet<(i64, i64)>,
    /// The pose's spread at the latest scan ([`Sensing::spread`]).
    spread: [f64; 2],
    state: State,
    /// The inflation the current path was planned with.
    path_inflation: f64,
    deadline: f64,
    /// Where the way was last found blocked.
    blocked_near: Option<[f64; 2]>,
    /// Since when the monitor has held the robot on a free path.
    held_since: Option<f64>,
    /// Whether a replan was tried since.
    held_replanned: bool,
    /// When a replan was last tried (s).
    last_attempt: f64,
    report: NavReport,
}

/// Below this speed (m/s) a robot counts as standing: plan from where it is.
const STANDING: f64 = 0.05;

/// How long to wait before trying again a replan that found nothing (s).
const RETRY: f64 = 1.0;

/// The robot is this close to the reference (m): on the path, so a new path may be joined
/// ahead on it.
const ON_PATH: f64 = 0.1;

/// A start within the inflation is planned with it shrunk to a multiple of this (m).
const INFLATION_STEP: f64 = 0.01;

/// Replans detour back to the old path only when the goal is farther than this (m).
const DETOUR_BEYOND: f64 = 8.0;

/// A detour rejoins the old path this far past the end of what blocks it (m).
const REJOIN_PAST: f64 = 1.0;

/// A robot turning in place faster than this is spinning (rad/s).
const SPINNING: f64 = 0.2;

/// Braking along the current arc is planned this much longer than the profile needs (m).
const BRAKE_EXTRA: f64 = 0.02;

/// The braking arc turns no faster than this (rad/s): a robot caught mid-spin brakes
/// straighter.
const MAX_HEAD_TURN: f64 = 1.0;

impl Replanner {
    /// A navigator to `goal` on the `known` world; `planned_duration` is the first path's
    /// duration (for the timeout), `seed` the replans' seed. Replans use each planner's
    /// defaults for `robot` ([`Config::for_algorithm`]: smoothed, timed as a profile).
    pub fn new(
        known: &World,
        robot: Robot,
        goal: Pose,
        config: NavConfig,
        planned_duration: f64,
        seed: u64,
    ) -> Self {
        let planning = [Some(config.planner), config.fallback]
            .into_iter()
            .flatten()
            .map(|a| {
                let mut c = Config::for_algorithm(&robot, a);
                c.set_clearance(
                    config
                        .clearance
                        .unwrap_or_else(|| planning::default_clearance(known)),
                );
                c.set_max_iterations(config.max_iterations);
                // The iteration budget alone bounds a replan unless a live loop asks for
                // more: a wall-clock limit makes a run depend on how busy the machine was.
                c.set_time_limit(config.replan_time_limit);
                (a, c)
            })
            .collect();
        Self {
            known: known.clone(),
            robot,
            goal,
            config,
            planning,
            seed,
            layer: None,
            seen: std::collections::HashSet::new(),
            spread: [0.0; 2],
            state: State::Going {
                blocked_since: None,
            },
            path_inflation: robot.inflation,
            deadline: config.timeout_factor * planned_duration + 60.0,
            blocked_near: None,
            held_since: None,
            held_replanned: false,
            last_attempt: f64::NEG_INFINITY,
            report: NavReport::default(),
        }
    }

    /// What it did so far.
    pub fn report(&self) -> &NavReport {
        &self.report
    }

    /// The report, with the layer's final count.
    pub fn into_report(mut self) -> NavReport {
        self.report.marked_cells = self.layer.as_ref().map_or(0, LocalLayer::marked);
        self.report
    }

    /// The known world with what the layer holds, grown by `margin`.
    fn combined(&self, margin: f64) -> World {
        match &self.layer {
            Some(l) => self.known.with_more_obstacles(l.obstacles(margin)),
            None => self.known.clone(),
        }
    }

    /// What the layer holds as paths are checked against it: a mark lies somewhere in its
    /// cell, so checks take the cell's middle half, within a quarter cell (1.8 cm at 5 cm
    /// cells) of the truth, rather than fatten every obstacle seen by a whole cell and
    /// close gaps the robot fits through.
    fn seen(&self) -> Vec<geometry::Obstacle> {
        self.layer.as_ref().map_or_else(Vec::new, |l| {
            l.obstacles(-self.config.layer.resolution / 4.0)
        })
    }

    fn take_in(&mut self, s: &Sensing<'_>) {
        let layer = self
            .layer
            .get_or_insert_with(|| LocalLayer::new(self.config.layer, s.odom));
        self.spread = s.spread;
        let lidar = &self.config.lidar;
        layer.update_in(s.odom, s.scan, lidar, &self.known, s.spread, s.map_to_odom);
        // One point per 10 cm square: a set lookup, not a scan of every point so far.
        for p in layer.points() {
            let key = ((p[0] / 0.1).floor() as i64, (p[1] / 0.1).floor() as i64);
            if self.seen.insert(key) {
                self.report.discovered.push(p);
            }
        }
    }

    /// The marked point nearest to `p`.
    fn nearest_seen(&self, p: Pose) -> Option<[f64; 2]> {
        self.layer.as_ref()?.points().into_iter().min_by(|a, b| {
            let da = (a[0] - p.x).hypot(a[1] - p.y);
            let db = (b[0] - p.x).hypot(b[1] - p.y);
            da.total_cmp(&db)
        })
    }

    /// No way now: hold, and after `recovery_after` back up, or give up.
    fn blocked(&mut self, t: f64, since: f64) -> Decision {
        if t - since < self.config.recovery_after {
            self.state = State::Going {
                blocked_since: Some(since),
            };
            return Decision::Hold;
        }
        if self.report.recoveries >= self.config.max_recoveries {
            return self.give_up();
        }
        self.report.recoveries += 1;
        let until = t + self.config.backup_distance / self.config.backup_speed;
        self.state = State::Recovering { until };
        Decision::Drive(Command::new(-self.config.backup_speed, 0.0))
    }

    fn give_up(&mut self) -> Decision {
        let reason = match self.blocked_near {
            Some(p) => format!(
                "goal blocked by an unmapped obstacle near ({:.2}, {:.2})",
                p[0], p[1]
            ),
            None => "no way to the goal opened in time".to_string(),
        };
        Decision::GiveUp(reason)
    }
}

impl Navigator for Replanner {
    /// What the local layer would not mark ([`LocalLayer::update`]).
    fn on_map(&self, point: [f64; 2], range: f64) -> bool {
        let (lidar, cell) = (&self.config.lidar, self.config.layer.resolution);
        mapped::holds(&self.known, point, range, lidar, cell, self.spread)
    }

    fn report(&self) -> Option<&NavReport> {
        Some(&self.report)
    }

    fn layer(&self) -> Option<&LocalLayer> {
        self.layer.as_ref()
    }

    fn decide(&mut self, s: &Sensing<'_>) -> Decision {
        self.take_in(s);
        if s.t > self.deadline {
            return self.give_up();
        }
        let blocked_since = match self.state {
            State::Recovering { until } if s.t < until => return Decision::Keep,
            State::Recovering { .. } => Some(s.t - self.config.recovery_after / 2.0),
            State::Going { blocked_since } => blocked_since,
        };
        // The path was planned clear of the map: only what the map lacks blocks it.
        let seen = Shapes::new(self.seen());
        let block = contact::path_contact(&seen, s.path, s.path_time, self.path_inflation);
        let seen = seen.into_obstacles();
        let world = self.known.with_more_obstacles(seen);
        if let Some(block) = block {
            self.blocked_near = self.nearest_seen(block.pose).or(self.blocked_near);
        }
        // Held by the monitor on a free path (something too near for the path's check):
        // give it time to pass, then plan anew, then back up.
        let held = if s.monitor_stopped {
            let since = *self.held_since.get_or_insert(s.t);
            if s.t - since >= self.config.recovery_after {
                self.held_since = None;
                return self.blocked(s.t, since);
            }
            s.t - since >= self.config.recovery_after / 2.0 && !self.held_replanned
        } else {
            self.held_since = None;
            self.held_replanned = false;
            false
        };
        let reason = match (block, blocked_since, held) {
            (Some(_), _, _) => "path blocked",
            (None, Some(_), _) => "resuming",
            (None, None, true) => "held by the monitor",
            (None, None, false) => return Decision::Keep,
        };
        // A turn in place sweeps nothing, and a plan started under a spinning robot
        // would begin at rest: the replan waits for the turn to end.
        if blocked_since.is_none()
            && s.command.v.abs() <= STANDING
            && s.command.omega.abs() > SPINNING
        {
            return Decision::Keep;
        }
        self.held_replanned |= held;
        // Holding for a way: a replan that found nothing is tried again after a while,
        // not at every scan.
        if let Some(since) = blocked_since
            && s.t - self.last_attempt < RETRY
            && self.last_attempt >= since
        {
            return self.blocked(s.t, since);
        }
        match self.replan(&world, s, reason) {
            Some(path) => {
                self.state = State::Going {
                    blocked_since: None,
                };
                Decision::Follow(path)
            }
            None => self.blocked(s.t, blocked_since.unwrap_or(s.t)),
        }
    }
}
