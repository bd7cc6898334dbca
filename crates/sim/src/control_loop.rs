//! The control loop: each period the controller's command, the monitor's limit, the
//! navigator's decision, the plant's step, odometry and the walkers met, until the goal is
//! reached, the run stalls or the navigator gives up.

use super::*;

#[allow(clippy::too_many_arguments)]
pub(crate) fn run_loop(
    world: &World,
    robot: &Robot,
    path: &Path,
    goal: Pose,
    tracker: &Tracker,
    config: &SimConfig,
    seed: u64,
    mut navigator: Option<&mut dyn Navigator>,
) -> Run {
    let dt = 1.0 / config.rate_hz;
    let mut state = Loop::new(world, robot, path, tracker, config, seed);
    // The path followed: the planned one, then each the navigator gives.
    let mut current = path.clone();
    let perfect = config.odometry.is_perfect();
    // Reserve for the expected rows, but never more than a million up front.
    let expected = (path.duration() + config.posture_timeout) / dt;
    let mut rows = Vec::with_capacity((expected as usize).saturating_add(2).min(1 << 20));
    let mut reached = false;
    for k in 0usize.. {
        let t = k as f64 * dt;
        let pose = state.plant.pose();
        let odom = if perfect { pose } else { state.odom_pose };
        let replanned = state.sense(
            world,
            (pose, odom, t),
            &mut current,
            navigator.as_deref_mut(),
        );
        let controller = Controller::new(*tracker, *robot, &current, goal, config.posture_timeout);
        let step = state.decide(&controller, robot, odom, t);
        let command = step.command;
        // Held back by the monitor for too long: the run ends where the robot stands.
        let deadline = state.path_started + current.duration() + config.posture_timeout;
        let stalled = state.monitor.is_some() && t > deadline + STALL_LIMIT;
        // Exact on a map too: the log and `min_clearance` report the truth, not the
        // planners' bound.
        let clearance = world.exact_clearance(pose.x, pose.y, robot.footprint_radius);
        if clearance < 0.0 && state.first_contact.is_none() {
            state.first_contact = Some(t);
        }
        rows.push(Row {
            t,
            pose,
            reference: step.reference,
            command,
            requested: step.requested,
            actual: state.plant.velocity(),
            phase: step.phase,
            b: step.b,
            odometry: odom,
            clearance,
            activity: state.activity(replanned),
            monitor_scale: state.scale,
        });
        if step.done || stalled {
            reached = state.fault.is_none() && state.gave_up.is_none() && controller.reached(pose);
            break;
        }
        state.last_command = command;
        state.advance(world, robot.footprint_radius, command, t, dt);
    }
    let mut summary = summarize(
        &rows,
        goal,
        reached,
        state.first_contact,
        state.travelled,
        path.duration(),
        config.rate_hz,
    );
    let scans = state.scans.take().unwrap_or_default();
    state.finish(world, &mut summary, config, seed);
    Run {
        rows,
        scans,
        summary,
    }
}

/// How long past its deadline a run held back by the collision monitor may go on (s).
const STALL_LIMIT: f64 = 60.0;

/// How long the robot may take to come to rest after a fault (s).
const FAULT_STOP: f64 = 5.0;

/// The simulator's state between control periods.
struct Loop {
    plant: Box<dyn Plant>,
    rng: ChaCha8Rng,
    odometry: odometry::Odometry,
    odom_pose: Pose,
    injector: faults::Injector,
    watchdog: Option<Watchdog>,
    /// The watchdog's fault and when it was raised.
    fault: Option<(control::Fault, f64)>,
    first_contact: Option<f64>,
    travelled: f64,
    monitor: Option<monitor::Monitor>,
    walkers: WalkerReport,
    /// Where along the path's clock the controller is (s), under a monitor.
    path_time: f64,
    /// The control period (s).
    period: f64,
    /// When the robot, moving, first touched a walker.
    walker_contact: Option<f64>,
    /// Whether each walker touches the robot now (an encounter counts once).
    touching: Vec<bool>,
    /// Whether the robot drove into each walker it touches now.
    drove_in: Vec<bool>,
    /// When the current path began (s).
    path_started: f64,
    /// What the navigator asked for.
    mode: navigation::Mode,
    /// Why the navigator gave up, and when; the robot holds from then on.
    gave_up: Option<(String, f64)>,
    /// The command the base was last given.
    last_command: Command,
    /// The monitor's scaling of the last command (1: untouched).
    scale: f64,
    /// The scans kept, when they are to be.
    scans: Option<Vec<lidar::Scan>>,
}

/// Above this speed towards a walker (m/s), a touch is the robot driving into it: a fifth
/// of the Waffle's top speed, more than the creep of a robot braking to a stop.
const DRIVING_AT: f64 = 0.05;

/// Mixed into the run's seed for the lidar's noise, so it draws apart from the encoders.
const MONITOR_SEED: u64 = 0x6c69_6461_7200;

impl Loop {
    fn new(
        world: &World,
        robot: &Robot,
        path: &Path,
        tracker: &Tracker,
        config: &SimConfig,
        seed: u64,
    ) -> Self {
        let start = path.start();
        let plant = plant(world, robot, start, config);
        let odometry =
            odometry::Odometry::new(config.odometry, *robot, start, plant.wheel_angles());
        // What the drive takes to act on a command: a period, its latency, its lag. Odometry
        // at t shows the commands sent that long ago.
        let dt = 1.0 / config.rate_hz;
        let lag = dt * (1.0 + f64::from(config.motor.latency_periods)) + config.motor.time_constant;
        // A robot that starts inside a person is in contact from the first instant: never
        // a success, whoever then moves.
        let inside: Vec<bool> = world
            .walkers()
            .iter()
            .map(|w| {
                let c = w.at(0.0);
                (c[0] - start.x).hypot(c[1] - start.y) < w.radius() + robot.footprint_radius
            })
            .collect();
        let mut walkers = WalkerReport {
            min_clearance: f64::INFINITY,
            ..WalkerReport::default()
        };
        walkers.hit_while_moving = inside.iter().filter(|&&i| i).count();
        Self {
            plant,
            rng: ChaCha8Rng::seed_from_u64(seed),
            odometry,
            odom_pose: start,
            injector: faults::Injector::new(config.fault),
            watchdog: config
                .watchdog
                .then(|| Watchdog::new(WatchdogConfig::for_tracker(tracker, robot).with_lag(lag))),
            fault: None,
            first_contact: None,
            travelled: 0.0,
            monitor: config
                .monitor
                .map(|m| monitor::Monitor::new(m, lag, seed ^ MONITOR_SEED))
                .transpose()
                .expect("SimConfig::validate checks the lidar"),
            walkers,
            walker_contact: inside.contains(&true).then_some(0.0),
            touching: inside.clone(),
            drove_in: inside,
            path_time: 0.0,
            period: dt,
            path_started: 0.0,
            mode: navigation::Mode::Follow,
            gave_up: None,
            last_command: Command::ZERO,
            scale: 1.0,
            scans: config.record_scans.then(Vec::new),
        }
    }

    /// Scans when a scan is due, and lets the navigator decide on it; says whether it
    /// took a new path.
    fn sense<'n>(
        &mut self,
        world: &World,
        (truth, odom, t): (Pose, Pose, f64),
        path: &mut Path,
        navigator: Option<&mut (dyn Navigator + 'n)>,
    ) -> bool {
        let Some(m) = &mut self.monitor else {
            return false;
        };
        let scanned = m.sense(world, (truth, odom, t), navigator.as_deref());
        if scanned && let (Some(kept), Some(scan)) = (&mut self.scans, m.last_scan()) {
            kept.push(scan.clone());
        }
        let (Some(nav), Some(scan), true) = (navigator, m.last_scan(), scanned) else {
            return false;
        };
        if self.gave_up.is_some() {
            return false;
        }
        let decision = nav.decide(&Sensing {
            t,
            odometry: odom,
            scan,
            path,
            path_time: self.path_time,
            command: self.last_command,
            monitor_stopped: m.is_stopped(),
        });
        match decision {
            Decision::Keep => false,
            Decision::Follow(new) => {
                *path = new;
                self.path_time = 0.0;
                self.path_started = t;
                self.mode = navigation::Mode::Follow;
                true
            }
            Decision::Drive(c) => {
                self.mode = navigation::Mode::Drive(c);
                false
            }
            Decision::Hold => {
                self.mode = navigation::Mode::Hold;
                false
            }
            Decision::GiveUp(reason) => {
                self.gave_up = Some((reason, t));
                self.mode = navigation::Mode::Hold;
                false
            }
        }
    }

    /// Whether the wheels have all but stopped.
    fn at_rest(&self) -> bool {
        let v = self.plant.velocity();
        v.v.abs() < 1e-3 && v.omega.abs() < 1e-2
    }

    /// What the track log says the robot did at this instant.
    fn activity(&self, replanned: bool) -> Activity {
        let held = self
            .monitor
            .as_ref()
            .is_some_and(monitor::Monitor::is_stopped);
        match &self.mode {
            _ if replanned => Activity::Replanned,
            navigation::Mode::Drive(_) if !held => Activity::Recovering,
            navigation::Mode::Follow if !held => Activity::Following,
            _ => Activity::Stopped,
        }
    }

    /// The summary's parts the loop's state holds.
    fn finish(self, world: &World, summary: &mut Summary, config: &SimConfig, seed: u64) {
        summary.backend = config.backend;
        summary.seed = seed;
        (summary.peak_slip_speed, summary.peak_skid_speed) = self.plant.peak_slip();
        if let Some((fault, at)) = self.fault {
            summary.fault = Some(fault.to_string());
            summary.fault_time = Some(at);
        }
        summary.monitor = self.monitor.map(|m| m.report);
        if !world.walkers().is_empty() {
            summary.walkers = Some(self.walkers);
            // A walker the robot drove into is a collision like any other.
            if let Some(t) = self.walker_contact {
                summary.collided = true;
                summary.first_contact_time =
                    Some(summary.first_contact_time.map_or(t, |c| c.min(t)));
            }
        }
        if let Some((reason, at)) = self.gave_up {
            summary.gave_up = Some(reason);
            summary.gave_up_time = Some(at);
        }
    }

    /// The controller's decision at `t`, overruled by the watchdog: once it has raised a
    /// fault, the command is zero until the robot is at rest.
    ///
    /// The command returned is what the base gets: clipped to the wheels (SPEC §2), then
    /// limited by the collision monitor, if there is one, to what the robot can stop from.
    fn decide(&mut self, controller: &Controller<'_>, robot: &Robot, odom: Pose, t: f64) -> Step {
        // The path's clock: the run's, or, under a monitor, slowed as the monitor slows
        // the robot, so that the reference waits for a robot held back.
        let tau = if self.monitor.is_some() {
            self.path_time
        } else {
            t
        };
        let mut step = controller.step(odom, tau);
        match self.mode {
            navigation::Mode::Follow => {}
            navigation::Mode::Drive(c) => {
                step.requested = c;
                step.command = c;
                step.done = false;
            }
            navigation::Mode::Hold => {
                step.requested = Command::ZERO;
                step.command = Command::ZERO;
                // Given up: over once the robot is at rest.
                step.done = self.gave_up.is_some() && self.at_rest();
            }
        }
        let asked = robot.saturate(step.command);
        step.command = match &mut self.monitor {
            Some(m) => {
                let limited = m.limit(robot, odom, asked, t);
                let scale = if asked.v == 0.0 {
                    1.0
                } else {
                    limited.v / asked.v
                };
                self.scale = scale;
                // The path's clock runs only while the path is being followed.
                if self.mode == navigation::Mode::Follow {
                    self.path_time += self.period * scale;
                }
                limited
            }
            None => asked,
        };
        if self.fault.is_none()
            && let Some(w) = &mut self.watchdog
        {
            // While the monitor overrules the controller, the reference runs on without
            // the robot: the watchdog waits for it to let go.
            if step.command != asked || self.mode != navigation::Mode::Follow {
                w.suspend();
            } else if let Some(f) = w.check(t, odom, step.reference, step.phase, step.command) {
                self.fault = Some((f, t));
            }
        }
        let Some((_, at)) = self.fault else {
            return step;
        };
        let at_rest = self.at_rest();
        Step {
            phase: control::Phase::Fault,
            reference: step.reference,
            b: 0.0,
            requested: Command::ZERO,
            command: Command::ZERO,
            done: at_rest || t >= at + FAULT_STOP,
        }
    }

    /// The walkers against the footprint over the period just driven, at four instants
    /// (the robot's position between them taken on the chord: a walker is a disk, and
    /// 5 cm of travel is the most a period sees).
    fn meet_walkers(&mut self, world: &World, radius: f64, before: Pose, t: f64, dt: f64) {
        if world.walkers().is_empty() {
            return;
        }
        let after = self.plant.pose();
        let velocity = [(after.x - before.x) / dt, (after.y - before.y) / dt];
        for k in 1..=4 {
            let f = f64::from(k) / 4.0;
            let (x, y) = (
                before.x + f * (after.x - before.x),
                before.y + f * (after.y - before.y),
            );
            let tau = t + f * dt;
            for (i, w) in world.walkers().iter().enumerate() {
                let c = w.at(tau);
                let (dx, dy) = (c[0] - x, c[1] - y);
                let d = dx.hypot(dy).max(1e-12);
                // How fast the robot closes the gap.
                let mine = (velocity[0] * dx + velocity[1] * dy) / d;
                let gap = d - radius - w.radius();
                self.walkers.min_clearance = self.walkers.min_clearance.min(gap);
                self.meet(i, gap < 0.0, mine, tau);
            }
        }
    }

    /// Walker `i` at one instant: touching or not, the robot closing on it at `mine` m/s.
    fn meet(&mut self, i: usize, touching: bool, mine: f64, tau: f64) {
        if touching && !self.touching[i] {
            self.drove_in[i] = false;
            // A walker stepping into the side of a robot that stands, backs off or passes
            // is not the robot's doing.
            if mine <= DRIVING_AT {
                self.walkers.hit_while_stopped += 1;
            }
        }
        // Judged at every instant, not by how the touch began: a robot that drives on into
        // a body it already touches (or starts inside) collides with it.
        if touching && mine > DRIVING_AT && !self.drove_in[i] {
            self.drove_in[i] = true;
            self.walkers.hit_while_moving += 1;
            self.walker_contact.get_or_insert(tau);
        }
        self.touching[i] = touching;
    }

    /// One control period: the injected fault, the plant, the odometry.
    fn advance(&mut self, world: &World, robot_radius: f64, command: Command, t: f64, dt: f64) {
        let delivered = self.injector.deliver(t, command);
        self.plant.set_drive_faults(self.injector.drive_faults(t));
        let before = self.plant.pose();
        let outcome = self.plant.step(delivered, dt, world, &mut self.rng);
        if self.first_contact.is_none() {
            self.first_contact = outcome.contact.map(|tc| t + tc);
        }
        self.travelled += before.distance(&self.plant.pose());
        self.meet_walkers(world, robot_radius, before, t, dt);
        let angles = self.plant.wheel_angles();
        if self.injector.encoders_count(t) {
            self.odom_pose = self.odometry.update(angles, dt, &mut self.rng);
        }
    }
}
