//! The navigator node on the wire: its topics, and the loop that feeds the [`Brain`] what
//! arrives and publishes what it returns, once per control period on the node's clock
//! (the wall's, or `/clock`'s with `use_sim_time`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

mod clock;
mod topics;

use std::collections::VecDeque;

use model::Pose;
use ros2_dds::{Network, Participant};
use ros2_msgs::builtin_interfaces::Time;
use ros2_msgs::geometry_msgs::TwistStamped;
use ros2_msgs::sensor_msgs::LaserScan;
use ros2_msgs::std_msgs::String as StringMsg;

use crate::frames::{StaticFrames, planar};
use crate::timing::Timing;
use crate::{Brain, InitialPose, NodeError, Outcome, Output, messages};
use clock::NodeClock;
use topics::{Commands, Topics};

/// How the node is run.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeOptions {
    /// The ROS 2 domain (`ROS_DOMAIN_ID`).
    pub domain: u16,
    /// Where it talks.
    pub network: Network,
    /// Send `geometry_msgs/TwistStamped` on `/cmd_vel` (Jazzy's TurtleBot3) rather than
    /// `Twist` (Humble's).
    pub twist_stamped: bool,
    /// Follow `/clock` rather than the wall clock.
    pub use_sim_time: bool,
    /// A goal to drive to as soon as the map and odometry are in, before any `/goal_pose`.
    pub goal: Option<Pose>,
    /// End once the first goal ends.
    pub once: bool,
    /// End after this long on the node's clock (s).
    pub max_time: Option<f64>,
    /// Read `/map` (else the brain has its map already).
    pub map_from_wire: bool,
    /// Unknown cells of a `/map` are free (else they are obstacles).
    pub unknown_is_free: bool,
}

impl NodeOptions {
    /// Domain `domain` on every interface, Twist commands, the wall clock, the map from
    /// `/map` with unknown cells as obstacles, running until stopped.
    pub fn new(domain: u16) -> Self {
        Self {
            domain,
            network: Network::All,
            twist_stamped: false,
            use_sim_time: false,
            goal: None,
            once: false,
            max_time: None,
            map_from_wire: true,
            unknown_is_free: false,
        }
    }
}

/// Why the node ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ended {
    /// It was told to stop (SIGINT, SIGTERM).
    Stopped,
    /// The first goal ended (`once`).
    Goal(Outcome),
    /// Its time ran out (`max_time`).
    TimeUp,
}

/// What a node's run came to.
#[derive(Debug, Clone)]
pub struct NodeRun {
    /// Why it ended.
    pub ended: Ended,
    /// How fast it answered.
    pub timing: Timing,
}

/// How often the loop looks for what arrived (s of wall time).
const POLL: Duration = Duration::from_millis(1);

/// Most a period is moved to lock onto the odometry's arrivals (s).
const PHASE_STEP: f64 = 0.002;

/// How often the local layer is published (s, node clock).
const LAYER_PERIOD: f64 = 1.0;

/// Longest the node waits, as it ends, for its last messages to be acknowledged.
const LINGER: Duration = Duration::from_millis(500);

/// Runs the navigator node with `brain` until `stop` is set, the first goal ends (`once`)
/// or its time runs out; `log` is told what a person running it should know.
///
/// # Errors
/// [`NodeError`] when the participant or a topic cannot be made, or a message cannot be
/// sent.
pub fn run_node(
    brain: &mut Brain,
    options: &NodeOptions,
    stop: &AtomicBool,
    log: &mut dyn FnMut(&str),
) -> Result<NodeRun, NodeError> {
    let participant = Participant::new(options.domain, options.network)?;
    let mut topics = Topics::new(&participant, options, brain.localizing())?;
    let mut node = Loop {
        brain,
        options,
        clock: NodeClock::new(options.use_sim_time),
        frames: StaticFrames::default(),
        scan_frame: None,
        pending_goal: options.goal,
        next_tick: None,
        due_since: None,
        next_layer: 0.0,
        timing: Timing::default(),
        said_identity: false,
        said_other_localizer: false,
        sent_tf: VecDeque::new(),
        last_tick_wall: None,
    };
    log(&format!(
        "diffbot node: domain {}, {}; {}; {}",
        options.domain,
        match options.network {
            Network::Loopback => "loopback only",
            Network::All => "all interfaces",
        },
        if options.use_sim_time {
            "following /clock"
        } else {
            "wall clock"
        },
        if node.brain.localizing() {
            "localizing: map → odom, /amcl_pose and /particle_cloud are its own"
        } else {
            "map → odom from /tf or /initialpose"
        }
    ));
    let ended = node.run(&mut topics, stop, log)?;
    // The last command (a zero) reaches the base before the writer goes with the process.
    // rustdds hands a write to its own thread, which may not have queued it when asked
    // for acknowledgments at once: give it a moment first.
    std::thread::sleep(Duration::from_millis(50));
    if !topics.cmd.flush(LINGER) {
        log("the last command may not have reached the robot: no acknowledgment");
    }
    topics.status.flush(LINGER);
    Ok(NodeRun {
        ended,
        timing: node.timing,
    })
}

struct Loop<'a> {
    brain: &'a mut Brain,
    options: &'a NodeOptions,
    clock: NodeClock,
    frames: StaticFrames,
    /// The frame the scans came in, once its mount was looked up.
    scan_frame: Option<String>,
    pending_goal: Option<Pose>,
    next_tick: Option<f64>,
    /// When (on the wall) the period due began waiting for its odometry.
    due_since: Option<Instant>,
    next_layer: f64,
    timing: Timing,
    said_identity: bool,
    /// Someone else's map → odom was seen (and ignored) while localizing.
    said_other_localizer: bool,
    /// The stamps of the map → odom sent lately: what comes back on /tf with one of them
    /// is the node's own.
    sent_tf: VecDeque<Time>,
    last_tick_wall: Option<Instant>,
}

/// How many of its map → odom stamps the node remembers (a second and more of them).
const SENT_TF: usize = 64;

impl Loop<'_> {
    fn run(
        &mut self,
        topics: &mut Topics,
        stop: &AtomicBool,
        log: &mut dyn FnMut(&str),
    ) -> Result<Ended, NodeError> {
        loop {
            if stop.load(Ordering::SeqCst) {
                let out = self.brain.stop("told to stop");
                self.publish(topics, &out, 0.0, log)?;
                return Ok(Ended::Stopped);
            }
            self.take_in(topics, log);
            let Some(now) = self.clock.now() else {
                std::thread::sleep(POLL);
                continue;
            };
            if self.options.max_time.is_some_and(|m| now >= m) {
                let out = self.brain.stop("time is up");
                self.publish(topics, &out, now, log)?;
                return Ok(Ended::TimeUp);
            }
            if let Some(ended) = self.maybe_tick(topics, now, log)? {
                return Ok(ended);
            }
            std::thread::sleep(POLL);
        }
    }

    /// A control period when one is due.
    fn maybe_tick(
        &mut self,
        topics: &mut Topics,
        now: f64,
        log: &mut dyn FnMut(&str),
    ) -> Result<Option<Ended>, NodeError> {
        let period = 1.0 / self.brain.config().pilot.rate_hz;
        let due = *self.next_tick.get_or_insert(now);
        if now + 1e-9 < due {
            return Ok(None);
        }
        // On /clock, a period whose odometry is not in yet waits for it up to half a
        // period of the wall, so that the pilot sees every sample of a base stepping at
        // its rate rather than skip one and hold a command a period too long. (On the
        // wall clock the periods lock onto the odometry instead, below, and keep time.)
        if self.clock.use_sim && self.brain.driving() && !self.brain.fresh_odometry() {
            let since = *self.due_since.get_or_insert_with(Instant::now);
            if since.elapsed().as_secs_f64() < period / 2.0 {
                return Ok(None);
            }
        }
        self.due_since = None;
        // A clock that jumped (or a loop held up) resumes from now, without a burst.
        let mut next = if now - due > period {
            now + period
        } else {
            due + period
        };
        // On the wall clock the periods lock onto the base's odometry: they drift, by at
        // most PHASE_STEP a period, to begin a poll after a sample arrives, so that the
        // sample, and a scan sent with it, are in when the command is computed rather
        // than wait most of a period; the arrivals' jitter does not reach the periods.
        // (On /clock the periods are the base's steps already.)
        if !self.clock.use_sim
            && let Some(at) = self.brain.odometry_arrived()
            && now - at < period
        {
            let target = at + period + 2.0 * POLL.as_secs_f64();
            next += (target - next).clamp(-PHASE_STEP, PHASE_STEP);
        }
        self.next_tick = Some(next);
        if let Some(goal) = self.pending_goal
            && self.brain.has_map()
            && self.brain.pose().is_some()
        {
            self.pending_goal = None;
            self.brain.goal(now, goal);
        }
        let stale_clock = self.clock.use_sim
            && self.clock.sim_moved.elapsed().as_secs_f64() > self.brain.config().stale_after;
        let out = if stale_clock && self.brain.driving() {
            self.brain.stop("/clock stale")
        } else {
            self.brain.tick(now)
        };
        if let Some(wall) = self.last_tick_wall.replace(Instant::now())
            && out.command.is_some()
        {
            self.timing.period(wall.elapsed());
        }
        self.publish(topics, &out, now, log)?;
        if now >= self.next_layer {
            self.next_layer = now + LAYER_PERIOD;
            self.publish_layer(topics, now)?;
        }
        Ok(match out.outcome {
            Some(outcome) if self.options.once => Some(Ended::Goal(outcome)),
            _ => None,
        })
    }

    fn publish(
        &mut self,
        topics: &mut Topics,
        out: &Output,
        now: f64,
        log: &mut dyn FnMut(&str),
    ) -> Result<(), NodeError> {
        if let Some(c) = out.command {
            match &topics.cmd {
                Commands::Twist(p) => p.publish(&ros2_bridge::twist(c))?,
                Commands::Stamped(p) => p.publish(&TwistStamped {
                    header: ros2_bridge::header(now, "base_footprint"),
                    twist: ros2_bridge::twist(c),
                })?,
            }
            self.timing.command_sent();
        } else {
            self.timing.no_command();
        }
        if let Some(path) = &out.path {
            topics.plan.publish(&messages::path(now, path))?;
        }
        for status in &out.statuses {
            log(&format!("status: {status}"));
            topics.status.publish(&StringMsg {
                data: status.to_string(),
            })?;
        }
        self.publish_localization(topics, out, now)
    }

    fn publish_localization(
        &mut self,
        topics: &Topics,
        out: &Output,
        now: f64,
    ) -> Result<(), NodeError> {
        let Some(t) = &topics.localizer else {
            return Ok(());
        };
        if let Some(m) = out.map_to_odom {
            let msg = messages::map_to_odom(now, m);
            if self.sent_tf.len() >= SENT_TF {
                self.sent_tf.pop_front();
            }
            self.sent_tf.push_back(msg.transforms[0].header.stamp);
            t.tf.publish(&msg)?;
        }
        if let Some(s) = &out.localization {
            t.pose.publish(&messages::amcl_pose(now, s))?;
            t.cloud.publish(&messages::particle_cloud(now, s))?;
        }
        Ok(())
    }

    fn publish_layer(&self, topics: &Topics, now: f64) -> Result<(), NodeError> {
        let layer = self
            .brain
            .pilot()
            .and_then(|p| p.navigator())
            .and_then(|n| n.layer());
        if let Some(layer) = layer {
            topics.layer.publish(&messages::layer(now, layer))?;
        }
        Ok(())
    }

    /// Everything that arrived, in the order that lets each input use the others: the
    /// clock, the map and frames, the goals, odometry, then scans.
    fn take_in(&mut self, topics: &mut Topics, log: &mut dyn FnMut(&str)) {
        if let Some(clock) = &mut topics.clock
            && let Some(last) = clock.take().last()
        {
            self.clock.observe(ros2_bridge::seconds(&last.clock));
            self.brain.set_time_scale(self.clock.scale);
        }
        if let Some(map) = &mut topics.map
            && let Some(grid) = map.take().pop()
        {
            match messages::world(&grid, self.options.unknown_is_free) {
                Ok(world) => {
                    log(&format!(
                        "map: {} × {} cells at {} m",
                        grid.info.width, grid.info.height, grid.info.resolution
                    ));
                    self.brain.set_map(world);
                }
                Err(e) => log(&format!("map refused: {e}")),
            }
        }
        self.take_frames(topics, log);
        let Some(now) = self.clock.now() else { return };
        self.take_goals(topics, now, log);
        for o in topics.odom.take() {
            self.timing
                .odometry
                .arrived(ros2_bridge::seconds(&o.header.stamp));
            let (pose, twist) = ros2_bridge::from_odometry(&o);
            self.brain.odometry(now, pose, twist);
        }
        for s in topics.scan.take() {
            self.take_scan(&s, now, log);
        }
    }

    fn take_scan(&mut self, msg: &LaserScan, now: f64, log: &mut dyn FnMut(&str)) {
        let arrived = Instant::now();
        self.timing
            .scans
            .arrived(ros2_bridge::seconds(&msg.header.stamp));
        if self.scan_frame.as_deref() != Some(msg.header.frame_id.as_str()) {
            let mount = self.frames.pose_in("base_footprint", &msg.header.frame_id);
            if mount.is_none() {
                log(&format!(
                    "no static transform from base_footprint to the scan's frame {:?} yet: the lidar is taken to be at the centre",
                    msg.header.frame_id
                ));
            }
            self.brain
                .set_mount(mount.unwrap_or(Pose::new(0.0, 0.0, 0.0)));
            self.scan_frame = Some(msg.header.frame_id.clone());
        }
        match ros2_bridge::scan_from_ros(msg, Pose::new(0.0, 0.0, 0.0)) {
            Ok(scan) => {
                self.brain.scan(now, &scan);
                self.timing.scan_taken(arrived);
            }
            Err(e) => log(&format!("scan refused: {e}")),
        }
    }

    fn take_frames(&mut self, topics: &mut Topics, log: &mut dyn FnMut(&str)) {
        let mut changed = false;
        for m in topics.tf_static.take() {
            for t in &m.transforms {
                self.frames
                    .insert(&t.header.frame_id, &t.child_frame_id, planar(&t.transform));
                changed = true;
            }
        }
        if changed {
            // Look the lidar's mount up again with what came.
            self.scan_frame = None;
        }
        let mut localized = self.brain.localizing();
        for m in topics.tf.take() {
            for t in &m.transforms {
                if t.header.frame_id != "map" || t.child_frame_id != "odom" {
                    continue;
                }
                if !self.brain.localizing() {
                    self.brain.set_map_to_odom(planar(&t.transform));
                    localized = true;
                } else if !self.said_other_localizer && !self.sent_tf.contains(&t.header.stamp) {
                    self.said_other_localizer = true;
                    log(
                        "another node publishes map → odom on /tf: ignored, diffbot localizes itself (--no-localization to take it)",
                    );
                }
            }
        }
        if !localized && !self.said_identity && self.brain.pose().is_some() {
            self.said_identity = true;
            log(
                "no map → odom on /tf yet: taken as the identity until a localizer or /initialpose gives it",
            );
        }
    }

    fn take_goals(&mut self, topics: &mut Topics, now: f64, log: &mut dyn FnMut(&str)) {
        for p in topics.initial.take() {
            if p.header.frame_id == "map" || p.header.frame_id.is_empty() {
                let (pose, covariance) = messages::initial_pose(&p);
                log(match self.brain.set_initial_pose(pose, covariance) {
                    InitialPose::Taken if self.brain.localizing() => {
                        "initial pose set: the localizer starts again round it"
                    }
                    InitialPose::Taken => "initial pose set: map → odom moved to match",
                    InitialPose::CovarianceReplaced => {
                        "initial pose set; its covariance is not one: a diagonal one of 0.25 m and 0.25 rad was used"
                    }
                    InitialPose::Refused => "initial pose refused: not a finite place",
                });
            } else {
                log(&format!(
                    "initial pose in frame {:?} ignored: it must be in map",
                    p.header.frame_id
                ));
            }
        }
        if let Some(g) = topics.goal.take().pop() {
            let goal = ros2_bridge::pose_from_ros(&g.pose);
            match g.header.frame_id.as_str() {
                // A goal that comes before the map or the first odometry (a goal sender
                // started first) waits for them, as --goal does.
                "map" | "" if !self.brain.has_map() || self.brain.pose().is_none() => {
                    log("goal kept until the map and odometry are in");
                    self.pending_goal = Some(goal);
                }
                "map" | "" => self.brain.goal(now, goal),
                other => log(&format!(
                    "goal in frame {other:?} ignored: it must be in map"
                )),
            }
        }
    }
}
