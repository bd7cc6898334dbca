//! The simulated body around the robot's loop: each period the pilot (`onboard`) gets the
//! odometry, and a scan when one is due, and returns the command; the plant moves, the
//! encoders count, the walkers are met, until the pilot says the mission is over.

use onboard::{Odometry, Pilot, PilotConfig};

use super::*;
use crate::walkers::Encounters;

pub(crate) fn run_loop(
    trip: &Trip<'_>,
    config: &SimConfig,
    seed: u64,
    navigator: Option<&mut dyn Navigator>,
) -> Run {
    let &Trip {
        world,
        robot,
        path,
        goal,
        controller,
    } = trip;
    let dt = 1.0 / config.rate_hz;
    let mut pilot = Pilot::new(
        robot,
        controller,
        path.clone(),
        goal,
        pilot_config(config),
        navigator,
    )
    .expect("SimConfig::validate checks the pilot's settings");
    let mut body = Body::new(trip, config, pilot.config().monitor, seed);
    let perfect = config.odometry.is_perfect();
    // Reserve for the expected rows, but never more than a million up front.
    let expected = (path.duration() + config.posture_timeout) / dt;
    let mut rows = Vec::with_capacity((expected as usize).saturating_add(2).min(1 << 20));
    let mut reached = false;
    for k in 0usize.. {
        let t = k as f64 * dt;
        let (row, done) = body.period(world, &mut pilot, t, perfect);
        rows.push(row);
        if done {
            reached = pilot.reached(row.pose);
            break;
        }
        body.advance(world, row.command, t, dt);
    }
    let summary = Conclusion {
        rows: &rows,
        trip,
        reached,
        config,
        seed,
    }
    .summary(&mut body, pilot);
    let scans = body.scans.take().unwrap_or_default();
    Run {
        rows,
        scans,
        summary,
    }
}

/// What a run's summary is made of, once the pilot says the mission is over.
struct Conclusion<'a> {
    rows: &'a [Row],
    trip: &'a Trip<'a>,
    reached: bool,
    config: &'a SimConfig,
    seed: u64,
}

impl Conclusion<'_> {
    /// The summary: the rows' figures, the body's and the pilot's.
    fn summary(self, body: &mut Body, pilot: Pilot<'_>) -> Summary {
        let mut summary = summarize(
            self.rows,
            self.trip.goal,
            self.reached,
            body.first_contact,
            body.travelled,
            self.trip.path.duration(),
            self.config.rate_hz,
        );
        summary.backend = self.config.backend;
        summary.seed = self.seed;
        (summary.peak_slip_speed, summary.peak_skid_speed) = body.plant.peak_slip();
        body.encounters.finish(self.trip.world, &mut summary);
        let report = pilot.finish();
        if let Some((fault, at)) = report.fault {
            summary.fault = Some(fault.to_string());
            summary.fault_time = Some(at);
        }
        summary.monitor = report.monitor;
        if let Some((reason, at)) = report.gave_up {
            summary.gave_up = Some(reason);
            summary.gave_up_time = Some(at);
        }
        summary
    }
}

/// What the pilot needs of the simulator's settings: the rates, the timeout, the watchdog,
/// the monitor, and the drive's reaction time (a period, its latency, its lag).
fn pilot_config(config: &SimConfig) -> PilotConfig {
    let dt = 1.0 / config.rate_hz;
    PilotConfig {
        rate_hz: config.rate_hz,
        posture_timeout: config.posture_timeout,
        watchdog: config.watchdog,
        reaction: dt * (1.0 + f64::from(config.motor.latency_periods)) + config.motor.time_constant,
        monitor: config.monitor,
    }
}

/// Mixed into the run's seed for the lidar's noise, so it draws apart from the encoders.
const LIDAR_SEED: u64 = 0x6c69_6461_7200;

/// The simulated robot between control periods: its plant, encoders, lidar and faults,
/// and what it met.
struct Body {
    plant: Box<dyn Plant>,
    rng: ChaCha8Rng,
    odometry: odometry::Odometry,
    odom_pose: Pose,
    injector: faults::Injector,
    first_contact: Option<f64>,
    travelled: f64,
    /// The lidar the monitor reads, and when its next scan is due (s).
    lidar: Option<(lidar::Lidar, f64)>,
    /// The scans kept, when they are to be.
    scans: Option<Vec<lidar::Scan>>,
    encounters: Encounters,
    /// The footprint's radius (m).
    radius: f64,
}

impl Body {
    fn new(trip: &Trip<'_>, config: &SimConfig, monitor: Option<MonitorConfig>, seed: u64) -> Self {
        let start = trip.path.start();
        let plant = plant(trip.world, &trip.robot, start, config);
        let odometry =
            odometry::Odometry::new(config.odometry, trip.robot, start, plant.wheel_angles());
        let lidar = monitor.map(|m| {
            let lidar = lidar::Lidar::new(m.lidar, seed ^ LIDAR_SEED)
                .expect("SimConfig::validate checks the lidar");
            (lidar, 0.0)
        });
        Self {
            plant,
            rng: ChaCha8Rng::seed_from_u64(seed),
            odometry,
            odom_pose: start,
            injector: faults::Injector::new(config.fault),
            first_contact: None,
            travelled: 0.0,
            lidar,
            scans: (config.record_scans && monitor.is_some()).then(Vec::new),
            encounters: Encounters::new(trip.world, trip.robot.footprint_radius, start),
            radius: trip.robot.footprint_radius,
        }
    }

    /// The control instant `t`: a scan when one is due, the odometry, the pilot's
    /// command; the row the track log keeps, and whether the mission is over.
    fn period(
        &mut self,
        world: &World,
        pilot: &mut Pilot<'_>,
        t: f64,
        perfect: bool,
    ) -> (Row, bool) {
        let pose = self.plant.pose();
        let odom = if perfect { pose } else { self.odom_pose };
        if let Some(scan) = self.scan_due(world, pose, t) {
            pilot.scan(&scan, odom);
        }
        let actual = self.plant.velocity();
        let tick = pilot.tick(Odometry {
            t,
            pose: odom,
            twist: actual,
        });
        // Exact on a map too: the log and `min_clearance` report the truth, not the
        // planners' bound.
        let clearance = world.exact_clearance(pose.x, pose.y, self.radius);
        if clearance < 0.0 && self.first_contact.is_none() {
            self.first_contact = Some(t);
        }
        let row = Row {
            t,
            pose,
            reference: tick.reference,
            command: tick.command,
            requested: tick.requested,
            actual,
            phase: tick.phase,
            b: tick.b,
            odometry: odom,
            clearance,
            activity: tick.activity,
            monitor_scale: tick.monitor_scale,
        };
        (row, tick.done)
    }

    /// A scan from the true pose, when one is due at `t`.
    fn scan_due(&mut self, world: &World, truth: Pose, t: f64) -> Option<lidar::Scan> {
        let (lidar, next) = self.lidar.as_mut()?;
        if t + 1e-9 < *next {
            return None;
        }
        *next = t + 1.0 / lidar.config().rate_hz;
        let scan = lidar.scan(world, truth, t);
        if let Some(kept) = &mut self.scans {
            kept.push(scan.clone());
        }
        Some(scan)
    }

    /// One control period: the injected fault, the plant, the walkers, the odometry.
    fn advance(&mut self, world: &World, command: Command, t: f64, dt: f64) {
        let delivered = self.injector.deliver(t, command);
        self.plant.set_drive_faults(self.injector.drive_faults(t));
        let before = self.plant.pose();
        let outcome = self.plant.step(delivered, dt, world, &mut self.rng);
        if self.first_contact.is_none() {
            self.first_contact = outcome.contact.map(|tc| t + tc);
        }
        let after = self.plant.pose();
        self.travelled += before.distance(&after);
        self.encounters
            .meet(world, self.radius, [before, after], t, dt);
        let angles = self.plant.wheel_angles();
        if self.injector.encoders_count(t) {
            self.odom_pose = self.odometry.update(angles, dt, &mut self.rng);
        }
    }
}
