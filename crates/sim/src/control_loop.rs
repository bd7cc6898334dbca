//! The simulated body around the robot's loop: each period the pilot (`onboard`) gets the
//! odometry, and a scan when one is due, and returns the command; the plant moves, the
//! encoders count, the walkers are met, until the pilot says the mission is over.

use localization::Localizer;
use onboard::{Odometry, Pilot, PilotConfig};

use super::*;
use crate::Body;
use crate::localize::Snapshot;

pub(crate) fn run_loop(
    trip: &Trip<'_>,
    config: &SimConfig,
    seed: u64,
    navigator: Option<&mut dyn Navigator>,
    localizer: Option<Localizer>,
) -> Run {
    let &Trip {
        world,
        robot,
        path,
        goal,
        controller,
    } = trip;
    let dt = 1.0 / config.rate_hz;
    let mut settings = pilot_config(config);
    if localizer.is_some() {
        // The localizer reads the lidar: the monitor's.
        settings.monitor = MonitorConfig::running(settings.monitor, true);
    }
    let mut pilot = Pilot::new(
        robot,
        controller,
        path.clone(),
        goal,
        settings,
        navigator.map(|n| Box::new(n) as Box<dyn Navigator + '_>),
    )
    .expect("SimConfig::validate checks the pilot's settings");
    if let Some(l) = localizer {
        pilot = pilot.with_localizer(l);
    }
    let mut snapshots = Vec::new();
    let lidar = pilot.config().monitor.map(|m| m.lidar);
    let mut body = Body::new(world, robot, path.start(), config, lidar, seed)
        .expect("SimConfig::validate checks the lidar");
    // Reserve for the expected rows, but never more than a million up front.
    let expected = (path.duration() + config.posture_timeout) / dt;
    let mut rows = Vec::with_capacity((expected as usize).saturating_add(2).min(1 << 20));
    let mut reached = false;
    for k in 0usize.. {
        let t = k as f64 * dt;
        let updates = pilot.localizer().map_or(0, Localizer::updates);
        let (row, done) = period(&mut body, world, &mut pilot, t);
        rows.push(row);
        if let Some(l) = pilot.localizer().filter(|l| l.updates() > updates) {
            snapshots.extend(Snapshot::of(l, t));
        }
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
    .summary(&body, pilot, snapshots.last());
    let scans = body.scans.take().unwrap_or_default();
    Run {
        rows,
        scans,
        summary,
        localization: snapshots,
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
    fn summary(self, body: &Body, pilot: Pilot<'_>, last: Option<&Snapshot>) -> Summary {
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
        body.report(self.trip.world, &mut summary);
        if let Some(l) = pilot.localizer() {
            summary.localization = crate::localize::summarize(self.rows, last, l.updates());
        }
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

/// The control instant `t`: a scan when one is due, the odometry, the pilot's command; the
/// row the track log keeps, and whether the mission is over.
fn period(body: &mut Body, world: &World, pilot: &mut Pilot<'_>, t: f64) -> (Row, bool) {
    let pose = body.truth();
    let odom = body.odometry();
    if let Some(scan) = body.scan_due(world, t) {
        pilot.scan(&scan, odom);
    }
    let actual = body.velocity();
    let tick = pilot.tick(Odometry {
        t,
        pose: odom,
        twist: actual,
    });
    // Exact on a map too: the log and `min_clearance` report the truth, not the
    // planners' bound.
    let clearance = body.clearance(world, t);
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
        estimate: tick.estimate,
    };
    (row, tick.done)
}
