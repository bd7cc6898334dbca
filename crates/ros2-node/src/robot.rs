//! diffbot's simulator as a ROS 2 robot: `sim`'s body in a scenario's true world
//! (hidden obstacles, people walking by), publishing what Gazebo's TurtleBot3 publishes and
//! following `/cmd_vel` with a base controller's command timeout, at a chosen multiple of
//! real time on `/clock`. It keeps the truth, so a live run is judged as a simulated one.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use model::{Command, Pose};
use ros2_dds::{Network, Participant, Publisher, Qos, Subscription};
use ros2_msgs::geometry_msgs::{Twist, TwistStamped};
use ros2_msgs::nav_msgs::{OccupancyGrid, Odometry};
use ros2_msgs::rosgraph_msgs::Clock;
use ros2_msgs::sensor_msgs::{JointState, LaserScan};
use ros2_msgs::tf2_msgs::TFMessage;
use scenario::Scenario;
use serde::Serialize;

use crate::NodeError;

/// How the robot is run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotOptions {
    /// The ROS 2 domain.
    pub domain: u16,
    /// Where it talks.
    pub network: Network,
    /// Simulated seconds per wall second.
    pub rate: f64,
    /// The simulator's seed.
    pub seed: u64,
    /// End after this long (simulated s).
    pub duration: Option<f64>,
    /// End once the scenario's goal is reached and the robot has stood a second.
    pub until_goal: bool,
    /// A command older than this is dropped to zero (simulated s), as a base controller
    /// does.
    pub cmd_timeout: f64,
    /// Take `geometry_msgs/TwistStamped` on `/cmd_vel` rather than `Twist`.
    pub twist_stamped: bool,
    /// Publish the scenario's map (as the planner knows it) on `/map`, latched.
    pub serve_map: bool,
    /// Keep the scans published (for a bag of the run), at most 100 000 (`MAX_SCANS`).
    pub record_scans: bool,
}

impl RobotOptions {
    /// Domain `domain` on every interface, real time, seed 1, until stopped, ROS 2
    /// diff_drive_controller's 0.5 s command timeout, Twist, no map served.
    pub fn new(domain: u16) -> Self {
        Self {
            domain,
            network: Network::All,
            rate: 1.0,
            seed: 1,
            duration: None,
            until_goal: false,
            cmd_timeout: CMD_TIMEOUT,
            twist_stamped: false,
            serve_map: false,
            record_scans: false,
        }
    }
}

/// ros2_control's diff_drive_controller's `cmd_vel_timeout` (s).
pub const CMD_TIMEOUT: f64 = 0.5;

/// The TurtleBot3 Waffle's frames above the footprint: base_link 1 cm up; the lidar,
/// base_scan, 12.2 cm above base_link, at the centre where diffbot's simulated lidar is.
const BASE_LINK_Z: f64 = 0.010;
const BASE_SCAN_Z: f64 = 0.122;

/// `child` `z` metres straight above `parent`.
fn above(t: f64, parent: &str, child: &str, z: f64) -> ros2_msgs::geometry_msgs::TransformStamped {
    let mut tf = ros2_bridge::transform(t, parent, child, Pose::new(0.0, 0.0, 0.0));
    tf.transform.translation.z = z;
    tf
}

/// One control period of a live run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveRow {
    /// Simulated time (s).
    pub t: f64,
    /// The true pose.
    pub pose: Pose,
    /// What odometry said.
    pub odometry: Pose,
    /// The command followed in this period (zero after a timeout).
    pub command: Command,
    /// The velocity the body moved with.
    pub actual: Command,
    /// The footprint's clearance to everything (m).
    pub clearance: f64,
}

/// What a live run came to, judged on the truth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveSummary {
    /// The scenario's name.
    pub scenario: String,
    /// The simulator's backend.
    pub backend: &'static str,
    /// Its seed.
    pub seed: u64,
    /// Simulated seconds per wall second.
    pub rate: f64,
    /// How long it ran (simulated s).
    pub duration: f64,
    /// At the end, within contract §4's tolerance of the goal (0.05 m, 0.15 rad).
    pub reached: bool,
    /// When it first stood within the tolerance (s).
    pub reached_time: Option<f64>,
    /// Distance from the goal at the end (m).
    pub final_position_error: f64,
    /// Heading error at the end (rad).
    pub final_heading_error: f64,
    /// Whether the footprint touched anything (a walker driven into included).
    pub collided: bool,
    /// When it first did (s).
    pub first_contact_time: Option<f64>,
    /// Least clearance of the footprint to everything (m).
    pub min_clearance: f64,
    /// Least clearance to the obstacles the map lacks (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance_unknown: Option<f64>,
    /// How far it drove (m).
    pub travelled: f64,
    /// Commands received on `/cmd_vel`.
    pub commands: usize,
    /// Times the command timed out to zero.
    pub command_timeouts: usize,
    /// Odometry messages published (one a period).
    pub odometry_published: usize,
    /// Scans published.
    pub scans_published: usize,
    /// The people walking by, when there were any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub walkers: Option<sim::WalkerReport>,
}

impl LiveSummary {
    /// The summary file.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("plain figures serialize");
        text.push('\n');
        text
    }
}

/// A live run: every period, and the summary.
#[derive(Debug, Clone)]
pub struct LiveRun {
    /// One row per control period.
    pub rows: Vec<LiveRow>,
    /// The scans published, when [`RobotOptions::record_scans`] asked for them.
    pub scans: Vec<lidar::Scan>,
    /// Its figures.
    pub summary: LiveSummary,
}

impl LiveRun {
    /// The rows as a simulated run's track rows, for a bag: the reference, which lived
    /// in the node, is the pose itself, and the pilot's activity is not known here.
    pub fn track_rows(&self) -> Vec<sim::Row> {
        self.rows
            .iter()
            .map(|r| sim::Row {
                t: r.t,
                pose: r.pose,
                reference: r.pose,
                command: r.command,
                requested: r.command,
                actual: r.actual,
                phase: control::Phase::Tracking,
                b: 0.0,
                odometry: r.odometry,
                clearance: r.clearance,
                activity: onboard::Activity::Following,
                monitor_scale: 1.0,
                estimate: None,
            })
            .collect()
    }

    /// The rows as CSV: `t,x,y,theta,x_odom,y_odom,theta_odom,v_cmd,omega_cmd,v,omega,clearance`.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let mut out = String::from(
            "t,x,y,theta,x_odom,y_odom,theta_odom,v_cmd,omega_cmd,v,omega,clearance\n",
        );
        for r in &self.rows {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                r.t,
                r.pose.x,
                r.pose.y,
                r.pose.theta,
                r.odometry.x,
                r.odometry.y,
                r.odometry.theta,
                r.command.v,
                r.command.omega,
                r.actual.v,
                r.actual.omega,
                r.clearance
            );
        }
        out
    }
}

/// Most rows a live run keeps: a day at 20 Hz.
const MAX_ROWS: usize = 2_000_000;

/// Most scans a live run keeps for its bag: 5.5 hours of an LDS-01 (about 300 MB).
pub const MAX_SCANS: usize = 100_000;

struct Topics {
    clock: Publisher<Clock>,
    odom: Publisher<Odometry>,
    tf: Publisher<TFMessage>,
    joints: Publisher<JointState>,
    scan: Publisher<LaserScan>,
    cmd: Commands,
    // Kept alive: latched samples are served to late joiners while the writers live.
    _tf_static: Publisher<TFMessage>,
    _map: Option<Publisher<OccupancyGrid>>,
}

enum Commands {
    Twist(Subscription<Twist>),
    Stamped(Subscription<TwistStamped>),
}

impl Commands {
    /// The latest command that arrived, if any.
    fn latest(&mut self) -> (usize, Option<Command>) {
        match self {
            Commands::Twist(s) => {
                let all = s.take();
                (all.len(), all.last().map(ros2_bridge::command))
            }
            Commands::Stamped(s) => {
                let all = s.take();
                (
                    all.len(),
                    all.last().map(|m| ros2_bridge::command(&m.twist)),
                )
            }
        }
    }
}

impl Topics {
    fn new(p: &Participant, s: &Scenario, o: &RobotOptions) -> Result<Self, NodeError> {
        let tf_static: Publisher<TFMessage> = p.publisher(
            "/tf_static",
            Qos {
                depth: 1,
                ..Qos::LATCHED
            },
        )?;
        tf_static.publish(&TFMessage {
            transforms: vec![
                above(0.0, "base_footprint", "base_link", BASE_LINK_Z),
                above(0.0, "base_link", "base_scan", BASE_SCAN_Z),
            ],
        })?;
        let map = if o.serve_map {
            let m: Publisher<OccupancyGrid> = p.publisher("/map", Qos::LATCHED)?;
            m.publish(&ros2_bridge::world_to_ros(&s.world))?;
            Some(m)
        } else {
            None
        };
        let cmd = if o.twist_stamped {
            Commands::Stamped(p.subscription("/cmd_vel", Qos::DEFAULT)?)
        } else {
            Commands::Twist(p.subscription("/cmd_vel", Qos::DEFAULT)?)
        };
        Ok(Self {
            clock: p.publisher("/clock", Qos::DEFAULT)?,
            odom: p.publisher("/odom", Qos::DEFAULT)?,
            tf: p.publisher("/tf", Qos::DEFAULT)?,
            joints: p.publisher("/joint_states", Qos::DEFAULT)?,
            scan: p.publisher("/scan", Qos::SENSOR_DATA)?,
            cmd,
            _tf_static: tf_static,
            _map: map,
        })
    }
}

/// Runs the scenario `s`'s robot on the wire until `stop` is set, its time runs out or
/// (`until_goal`) it stands at the goal; `log` is told what a person running it should
/// know.
///
/// # Errors
/// [`NodeError`] when the participant, a topic or a write fails, or the simulator's
/// settings cannot work.
pub fn run_robot(
    s: &Scenario,
    options: &RobotOptions,
    stop: &AtomicBool,
    log: &mut dyn FnMut(&str),
) -> Result<LiveRun, NodeError> {
    let participant = Participant::new(options.domain, options.network)?;
    let topics = Topics::new(&participant, s, options)?;
    let lidar = s.monitor().map_or(lidar::LidarConfig::LDS_01, |m| m.lidar);
    let body = sim::Body::new(
        &s.truth,
        s.robot,
        s.start,
        &s.sim,
        Some(lidar),
        options.seed,
    )?;
    log(&format!(
        "diffbot robot {}: domain {}, {} at {}× real time",
        scenario::shown(&s.name),
        options.domain,
        match options.network {
            Network::Loopback => "loopback only",
            Network::All => "all interfaces",
        },
        options.rate
    ));
    let mut live = Live {
        s,
        options,
        body,
        topics,
        rows: Vec::new(),
        scans: Vec::new(),
        scans_published: 0,
        command: Command::ZERO,
        commanded_at: f64::NEG_INFINITY,
        commands: 0,
        timeouts: 0,
        timed_out: true,
        at_goal_since: None,
        reached_time: None,
        last_wheels: None,
    };
    let t_end = live.run(stop)?;
    Ok(live.finish(t_end))
}

struct Live<'a> {
    s: &'a Scenario,
    options: &'a RobotOptions,
    body: sim::Body,
    topics: Topics,
    rows: Vec<LiveRow>,
    scans: Vec<lidar::Scan>,
    scans_published: usize,
    command: Command,
    commanded_at: f64,
    commands: usize,
    timeouts: usize,
    timed_out: bool,
    at_goal_since: Option<f64>,
    reached_time: Option<f64>,
    last_wheels: Option<(f64, f64)>,
}

/// How long the robot must stand at the goal for `until_goal` (simulated s).
const STAND: f64 = 1.0;

impl Live<'_> {
    /// The periods until the run ends; the simulated time it ended at.
    fn run(&mut self, stop: &AtomicBool) -> Result<f64, NodeError> {
        let dt = 1.0 / self.s.sim.rate_hz;
        let wall_dt = dt / self.options.rate;
        let started = Instant::now();
        for k in 0usize.. {
            let t = k as f64 * dt;
            let done = stop.load(Ordering::SeqCst)
                || self.options.duration.is_some_and(|d| t >= d)
                || (self.options.until_goal && self.stood_at_goal(t));
            if done || self.rows.len() >= MAX_ROWS {
                return Ok(t);
            }
            self.period(t, dt)?;
            // Paced on the wall from the start, so that a late period does not slow the
            // clock for good.
            let due = started + Duration::from_secs_f64((k + 1) as f64 * wall_dt);
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
        unreachable!("the loop returns")
    }

    fn period(&mut self, t: f64, dt: f64) -> Result<(), NodeError> {
        self.topics.clock.publish(&Clock {
            clock: ros2_msgs::builtin_interfaces::Time::from_secs_f64(t),
        })?;
        self.follow_commands(t);
        self.publish_state(t, dt)?;
        let pose = self.body.truth();
        let clearance = self.body.clearance(&self.s.truth, t);
        let at_goal = control::GoalTolerance::REPORT.reached(pose, self.s.goal);
        let standing =
            self.body.velocity().v.abs() < 1e-3 && self.body.velocity().omega.abs() < 1e-2;
        if at_goal && standing {
            self.at_goal_since.get_or_insert(t);
            self.reached_time.get_or_insert(t);
        } else {
            self.at_goal_since = None;
        }
        self.rows.push(LiveRow {
            t,
            pose,
            odometry: self.body.odometry(),
            command: self.command,
            actual: self.body.velocity(),
            clearance,
        });
        self.body.advance(&self.s.truth, self.command, t, dt);
        Ok(())
    }

    fn stood_at_goal(&self, t: f64) -> bool {
        self.at_goal_since.is_some_and(|since| t - since >= STAND)
    }

    /// The latest command, or zero once it is older than the timeout.
    fn follow_commands(&mut self, t: f64) {
        let (n, latest) = self.topics.cmd.latest();
        self.commands += n;
        if let Some(c) = latest.filter(|c| c.v.is_finite() && c.omega.is_finite()) {
            self.command = c;
            self.commanded_at = t;
            self.timed_out = false;
        }
        if !self.timed_out && t - self.commanded_at > self.options.cmd_timeout {
            self.command = Command::ZERO;
            self.timed_out = true;
            self.timeouts += 1;
        }
    }

    fn publish_state(&mut self, t: f64, dt: f64) -> Result<(), NodeError> {
        let odom = self.body.odometry();
        let twist = self.body.velocity();
        let frames = ros2_bridge::Frames::TURTLEBOT3;
        self.topics
            .odom
            .publish(&ros2_bridge::odometry(t, frames, odom, twist))?;
        self.topics.tf.publish(&TFMessage {
            transforms: vec![ros2_bridge::transform(t, "odom", "base_footprint", odom)],
        })?;
        let wheels = self.body.wheel_angles();
        let speeds = self
            .last_wheels
            .replace(wheels)
            .map_or((0.0, 0.0), |(l, r)| {
                ((wheels.0 - l) / dt, (wheels.1 - r) / dt)
            });
        self.topics.joints.publish(&JointState {
            header: ros2_bridge::header(t, ""),
            name: vec!["wheel_left_joint".into(), "wheel_right_joint".into()],
            position: vec![wheels.0, wheels.1],
            velocity: vec![speeds.0, speeds.1],
            effort: vec![],
        })?;
        if let Some(scan) = self.body.scan_due(&self.s.truth, t) {
            let l = self
                .body
                .lidar()
                .copied()
                .unwrap_or(lidar::LidarConfig::LDS_01);
            let msg = ros2_bridge::scan_to_ros(
                &scan,
                "base_scan",
                (l.range_min, l.range_max),
                1.0 / l.rate_hz,
            );
            self.topics.scan.publish(&msg)?;
            self.scans_published += 1;
            if self.options.record_scans && self.scans.len() < MAX_SCANS {
                self.scans.push(scan);
            }
        }
        Ok(())
    }

    fn finish(self, t_end: f64) -> LiveRun {
        let last = self.rows.last().map_or(self.s.start, |r| r.pose);
        let min_clearance = self
            .rows
            .iter()
            .map(|r| r.clearance)
            .fold(f64::INFINITY, f64::min);
        let walkers = self.body.walkers();
        let walker_contact = walkers.and_then(|w| w.1);
        let first_contact_time = match (self.body.first_contact(), walker_contact) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let radius = self.s.robot.footprint_radius;
        let min_clearance_unknown = (!self.s.hidden.is_empty()).then(|| {
            self.rows
                .iter()
                .flat_map(|r| {
                    self.s
                        .hidden
                        .iter()
                        .map(move |o| o.signed_distance(r.pose.x, r.pose.y))
                })
                .fold(f64::INFINITY, f64::min)
                - radius
        });
        let summary = LiveSummary {
            scenario: self.s.name.clone(),
            backend: self.s.sim.backend.as_str(),
            seed: self.options.seed,
            rate: self.options.rate,
            duration: t_end,
            reached: control::GoalTolerance::REPORT.reached(last, self.s.goal),
            reached_time: self.reached_time,
            final_position_error: last.distance(&self.s.goal),
            final_heading_error: model::wrap_angle(self.s.goal.theta - last.theta).abs(),
            collided: first_contact_time.is_some(),
            first_contact_time,
            min_clearance,
            min_clearance_unknown,
            travelled: self.body.travelled(),
            commands: self.commands,
            command_timeouts: self.timeouts,
            odometry_published: self.rows.len(),
            scans_published: self.scans_published,
            walkers: walkers.map(|w| w.0),
        };
        LiveRun {
            rows: self.rows,
            scans: self.scans,
            summary,
        }
    }
}
