//! diffbot's own simulator, in place of the report's Gazebo run: a fixed-rate closed loop
//! in which the controller reads *odometry*, its command goes through the base (velocity
//! limits and wheel clipping, [`model::Robot::saturate`]), then through the motors
//! (latency, lag, acceleration limit, [`MotorConfig`]), and a backend moves the robot:
//!
//! - `kinematic` ([`Backend::Kinematic`]): the exact unicycle, sub-stepped at `physics_hz`
//!   while the wheel speeds change, with seeded ground slip. With [`SimConfig::IDEAL`]
//!   (instant motors, no latency, perfect odometry) it is issue 2's exact loop: one exact
//!   arc per period.
//!
//! - `dynamic` ([`Backend::Dynamic`]): a rigid body on rapier2d with the Waffle's mass and
//!   inertia, moved by two tyres with a motor torque limit and a friction circle, so the
//!   wheels can slip; walls and obstacles are static colliders ([`DynamicConfig`]).
//!
//! Odometry integrates encoder ticks ([`OdometryConfig`]); the metrics use ground truth.
//! Every period checks the true footprint (a disk of `footprint_radius`) against the real
//! obstacles and walls along the whole motion ([`geometry::World::first_contact`]), so a
//! collision between two control instants is not missed. The result is a [`Run`]: one
//! [`Row`] per control instant (the contract §7 track log) and a [`Summary`]. All randomness
//! comes from the seed passed in.
//!
//! The controller's phase logic (track, regulate, stop) is `control`'s
//! [`control::Controller`]; this crate only moves plants and reads sensors.
//!
//! ```
//! use planning::{Algorithm, Config, Pose, Problem, Robot, World};
//! let world = World::new(6.0, 4.0, vec![]).unwrap();
//! let robot = Robot::TURTLEBOT3_WAFFLE;
//! let goal = Pose::new(5.0, 3.0, 1.5);
//! let problem = Problem::new(&world, robot, Pose::new(1.0, 1.0, 0.0), goal).unwrap();
//! let plan = planning::plan(&problem, Algorithm::Lattice, &Config::for_algorithm(&robot, Algorithm::Lattice), 1).unwrap();
//! let controller = planning::controller_for(Algorithm::Lattice);
//! let run = sim::simulate(&world, &robot, &plan.path, goal, &controller, &sim::SimConfig::DYNAMIC, 7);
//! assert!(run.summary.reached && !run.summary.collided);
//! println!("peak error {:.3} m, odometry drift {:.4} m", run.summary.peak_position_error, run.summary.final_odometry_drift);
//! ```
#![warn(missing_docs)]

mod actuator;
mod body;
mod control_loop;
mod dynamic;
mod faults;
mod kinematic;
mod localize;
mod log;
mod odometry;
mod output;
mod walkers;

use std::fmt::Write as _;

use control_loop::run_loop;
use output::summarize;

pub use actuator::MotorConfig;
pub use body::Body;
use control::ControllerConfig;
pub use control::Phase;
pub use dynamic::DynamicConfig;
pub use faults::{BASE_TIMEOUT, FaultInjection, FaultKind, Wheel, carried_off};
use geometry::World;
pub use localize::{
    CONFIDENCES, CONVERGED_ERROR, LOCALIZATION_HEADER, LocalizationSummary, SNAPSHOT_PARTICLES,
    Snapshot, snapshots_csv, snapshots_from_csv,
};
pub use log::{TrackLogError, rows_from_csv};
use model::{Command, Path, Pose, Robot, wrap_angle};
pub use odometry::OdometryConfig;
use onboard::{Activity, MonitorConfig, MonitorReport, Navigator};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
pub use walkers::WalkerReport;

/// Which model moves the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The exact unicycle behind the motor model.
    Kinematic,
    /// A rigid body on rapier2d pushed by two slipping tyres.
    Dynamic,
}

impl Backend {
    /// The backend a scenario file (or a flag) spells `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        [Backend::Kinematic, Backend::Dynamic]
            .into_iter()
            .find(|b| b.as_str() == name)
    }

    /// The scenario file's spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Backend::Kinematic => "kinematic",
            Backend::Dynamic => "dynamic",
        }
    }
}

/// What a backend reports of one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepOutcome {
    /// Time into the period of the footprint's first contact, if any.
    pub contact: Option<f64>,
}

/// A model of the robot's body: takes a command per control period, moves.
pub(crate) trait Plant {
    /// True pose.
    fn pose(&self) -> Pose;
    /// True cumulative wheel rotation (right, left), rad.
    fn wheel_angles(&self) -> (f64, f64);
    /// The body velocity the wheels produce now.
    fn velocity(&self) -> Command;
    /// Largest longitudinal slip and sideways skid speeds of the tyres so far (m/s).
    fn peak_slip(&self) -> (f64, f64);
    /// The drive's injected faults from now on.
    fn set_drive_faults(&mut self, faults: actuator::DriveFaults);
    /// Puts the robot down at `pose`, at rest, its wheels' angles as they were: carried
    /// off, which its encoders cannot tell.
    fn carry(&mut self, pose: Pose);
    /// Sends `command` to the motors and advances `dt`.
    fn step(
        &mut self,
        command: Command,
        dt: f64,
        world: &World,
        rng: &mut ChaCha8Rng,
    ) -> StepOutcome;
}

/// Simulator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// The model that moves the robot.
    pub backend: Backend,
    /// Control rate (Hz): the controller runs, and the command is held, once per period.
    pub rate_hz: f64,
    /// Sub-step rate of the backend while wheel speeds change (Hz).
    pub physics_hz: f64,
    /// How long the posture regulator may take after the path ends before the run is
    /// declared not to have reached the goal (s).
    pub posture_timeout: f64,
    /// Latency, lag and acceleration limit of the drive.
    pub motor: MotorConfig,
    /// Encoders, their noise, and ground slip.
    pub odometry: OdometryConfig,
    /// Body, drive and tyres of the dynamic backend.
    pub dynamic: DynamicConfig,
    /// Stop the robot when it does not do what it is told ([`control::Watchdog`]).
    pub watchdog: bool,
    /// A fault to inject, if any.
    pub fault: Option<FaultInjection>,
    /// A lidar-driven collision monitor between the controller and the motors, if any.
    pub monitor: Option<MonitorConfig>,
    /// Keep every scan the monitor's lidar takes in [`Run::scans`].
    pub record_scans: bool,
}

impl SimConfig {
    /// Issue 2's exact loop: 20 Hz, instant motors, perfect odometry.
    pub const IDEAL: Self = Self {
        backend: Backend::Kinematic,
        rate_hz: 20.0,
        physics_hz: 1000.0,
        posture_timeout: 60.0,
        motor: MotorConfig::IDEAL,
        odometry: OdometryConfig::PERFECT,
        dynamic: DynamicConfig::WAFFLE,
        watchdog: true,
        fault: None,
        monitor: None,
        record_scans: false,
    };

    /// The default: the kinematic backend with the Waffle's motors and encoders.
    pub const KINEMATIC: Self = Self {
        backend: Backend::Kinematic,
        rate_hz: 20.0,
        physics_hz: 1000.0,
        posture_timeout: 60.0,
        motor: MotorConfig::WAFFLE,
        odometry: OdometryConfig::WAFFLE,
        dynamic: DynamicConfig::WAFFLE,
        watchdog: true,
        fault: None,
        monitor: None,
        record_scans: false,
    };

    /// The dynamic backend with the Waffle's body, motors, tyres and noisy encoders; 500 Hz
    /// physics.
    pub const DYNAMIC: Self = Self {
        backend: Backend::Dynamic,
        rate_hz: 20.0,
        physics_hz: 500.0,
        posture_timeout: 60.0,
        motor: MotorConfig::WAFFLE,
        odometry: OdometryConfig::WAFFLE_NOISY,
        dynamic: DynamicConfig::WAFFLE,
        watchdog: true,
        fault: None,
        monitor: None,
        record_scans: false,
    };

    /// Highest control rate accepted (Hz): far above any real base's, low enough that a
    /// long run's log still fits in memory.
    pub const MAX_RATE_HZ: f64 = 10_000.0;

    /// Highest sub-step rate accepted (Hz).
    pub const MAX_PHYSICS_HZ: f64 = 100_000.0;

    /// Checks every setting.
    ///
    /// # Errors
    /// [`SimError`] naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        model::positive("rate_hz", self.rate_hz)?;
        model::positive("physics_hz", self.physics_hz)?;
        model::positive("posture_timeout", self.posture_timeout)?;
        if self.rate_hz > Self::MAX_RATE_HZ {
            return Err(SimError::TooHigh {
                field: "rate_hz",
                value: self.rate_hz,
                max: Self::MAX_RATE_HZ,
            });
        }
        if self.physics_hz > Self::MAX_PHYSICS_HZ {
            return Err(SimError::TooHigh {
                field: "physics_hz",
                value: self.physics_hz,
                max: Self::MAX_PHYSICS_HZ,
            });
        }
        model::at_least_zero("motor_time_constant", self.motor.time_constant)?;
        model::at_least_zero("encoder_noise", self.odometry.encoder_noise)?;
        model::at_least_zero("slip", self.odometry.slip)?;
        // Infinite acceleration is the ideal drive's: instant wheels.
        let a = self.motor.wheel_acceleration;
        if a.is_nan() || a <= 0.0 {
            let e = model::SettingError::NotPositive {
                field: "wheel_acceleration",
                value: a,
            };
            return Err(e.into());
        }
        if let Some(m) = &self.monitor {
            m.validate().map_err(SimError::Monitor)?;
        }
        Ok(())
    }

    /// Sub-steps per control period.
    fn substeps(&self) -> usize {
        (self.physics_hz / self.rate_hz).ceil().max(1.0) as usize
    }
}

/// A simulator setting that cannot work.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A number outside what works.
    #[error(transparent)]
    Setting(#[from] model::SettingError),
    /// A rate above what diffbot simulates.
    #[error("{field} must be at most {max} Hz, got {value}")]
    TooHigh {
        /// Field name, as in the scenario file.
        field: &'static str,
        /// The rate asked for.
        value: f64,
        /// The largest accepted.
        max: f64,
    },
    /// A collision monitor setting that cannot work.
    #[error(transparent)]
    Monitor(onboard::PilotError),
    /// A lidar setting that cannot work.
    #[error(transparent)]
    Lidar(lidar::LidarError),
}

/// One control instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Time (s).
    pub t: f64,
    /// True pose.
    pub pose: Pose,
    /// Reference pose (the goal during the posture phase).
    pub reference: Pose,
    /// Command applied from `t` to the next row (after saturation).
    pub command: Command,
    /// Command the controller asked for.
    pub requested: Command,
    /// Body velocity the wheels produced at `t`.
    pub actual: Command,
    /// Which controller ran.
    pub phase: Phase,
    /// Distance of point B ahead of the axle (0 during posture).
    pub b: f64,
    /// Pose the controller was given (odometry).
    pub odometry: Pose,
    /// Clearance of the footprint to the nearest obstacle or wall (m).
    pub clearance: f64,
    /// What the robot was doing (following, replanned, stopped, recovering).
    pub activity: Activity,
    /// The collision monitor's scaling of the command (1: untouched, 0: stopped).
    pub monitor_scale: f64,
    /// Where the localizer put the robot on the map, when the run localized.
    pub estimate: Option<Pose>,
}

impl Row {
    /// |(x, y) − (x_ref, y_ref)| (contract §7).
    pub fn position_error(&self) -> f64 {
        self.pose.distance(&self.reference)
    }

    /// wrap(θ_ref − θ) (contract §7).
    pub fn heading_error(&self) -> f64 {
        wrap_angle(self.reference.theta - self.pose.theta)
    }
}

/// The figures of a run (contract §7 summary, plus context).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The posture regulator's stop rule held at the end.
    pub reached: bool,
    /// The footprint touched an obstacle or wall at some point.
    pub collided: bool,
    /// Distance from the final position to the goal (m).
    pub final_position_error: f64,
    /// wrap(θ_goal − θ_final) (rad).
    pub final_heading_error: f64,
    /// Mean of the logged position error over all rows (m).
    pub mean_position_error: f64,
    /// Largest logged position error (m).
    pub peak_position_error: f64,
    /// Root mean square of the logged position error (m).
    pub rms_position_error: f64,
    /// Smallest footprint clearance at the logged instants (m).
    pub min_clearance: f64,
    /// Time of the last row (s).
    pub duration: f64,
    /// Time the posture phase began (s); the path's duration.
    pub tracking_duration: f64,
    /// Time of the first contact, if any (s).
    pub first_contact_time: Option<f64>,
    /// Length driven (m).
    pub distance_travelled: f64,
    /// Number of rows in the log.
    pub rows: usize,
    /// Control rate (Hz).
    pub rate_hz: f64,
    /// Backend that moved the robot.
    pub backend: Backend,
    /// Seed of the simulator's noise.
    pub seed: u64,
    /// Distance between odometry and ground truth at the end (m).
    pub final_odometry_drift: f64,
    /// Largest distance between odometry and ground truth (m).
    pub peak_odometry_drift: f64,
    /// Largest speed at which a tyre slipped along its rolling direction (m/s).
    pub peak_slip_speed: f64,
    /// Largest speed at which a tyre skidded sideways (m/s).
    pub peak_skid_speed: f64,
    /// Oscillation: total variation of the commanded ω, Σ |ω_{k+1} − ω_k|, per metre
    /// driven (rad/m).
    pub omega_variation_per_metre: f64,
    /// Why the watchdog stopped the robot, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault: Option<String>,
    /// When it did (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fault_time: Option<f64>,
    /// Where a kidnap fault put the robot down (x, y, θ), and when (s); none without one,
    /// or when no free pose lay that far off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kidnapped: Option<[f64; 4]>,
    /// What the collision monitor did, when there was one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monitor: Option<MonitorReport>,
    /// Encounters with the people walking by, when there were any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub walkers: Option<WalkerReport>,
    /// Why the navigator gave up, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gave_up: Option<String>,
    /// When it did (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gave_up_time: Option<f64>,
    /// How well the robot knew where it was, when it localized.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub localization: Option<LocalizationSummary>,
}

/// A finished simulation.
#[derive(Debug, Clone)]
pub struct Run {
    /// One row per control instant.
    pub rows: Vec<Row>,
    /// The lidar's scans, when [`SimConfig::record_scans`] asked for them.
    pub scans: Vec<lidar::Scan>,
    /// Figures of the run.
    pub summary: Summary,
    /// The localizer after each of its updates, when the run localized.
    pub localization: Vec<Snapshot>,
}

/// The track log's leading columns (contract §7); diffbot's own follow.
pub const TRACK_HEADER: &str = "t,x,y,theta,x_ref,y_ref,theta_ref,v,omega,position_error,heading_error,phase,\
v_requested,omega_requested,v_actual,omega_actual,b,point_b_x,point_b_y,odom_x,odom_y,odom_theta,clearance";

/// The columns the track log gains under a collision monitor.
pub const MONITOR_COLUMNS: &str = "activity,monitor_scale";

/// The columns the track log gains when the robot localizes: the estimate of its pose.
pub const LOCALIZATION_COLUMNS: &str = "x_est,y_est,theta_est";

/// The backend's model of the robot, at rest at `start`.
fn plant(world: &World, robot: &Robot, start: Pose, config: &SimConfig) -> Box<dyn Plant> {
    match config.backend {
        Backend::Dynamic => Box::new(dynamic::Dynamic::new(
            *robot,
            start,
            config.motor,
            config.dynamic,
            world,
            config.substeps(),
        )),
        Backend::Kinematic => Box::new(kinematic::Kinematic::new(
            *robot,
            start,
            config.motor,
            config.odometry.slip,
            config.substeps(),
        )),
    }
}

/// What the simulator drives: the robot, its path to the goal and the controller, in a
/// world (the true one: obstacles the map lacks, people walking by).
#[derive(Debug, Clone, Copy)]
pub struct Trip<'a> {
    /// The world as it is.
    pub world: &'a World,
    /// The robot.
    pub robot: Robot,
    /// The path to follow.
    pub path: &'a Path,
    /// The goal.
    pub goal: Pose,
    /// The controller.
    pub controller: ControllerConfig,
}

/// Simulates `controller` following `path` and then regulating to `goal`; `seed` drives the
/// simulator's noise (encoders, slip, the lidar).
///
/// Time advances in whole control periods (t = k / rate, not a running sum, so a long run
/// does not drift). The run ends when the stop rule holds on odometry during the posture
/// phase, or `posture_timeout` after the path ends; `reached` is then judged on the true
/// pose, by the controller's stop rule relaxed to contract §4's where it is finer.
pub fn simulate(
    world: &World,
    robot: &Robot,
    path: &Path,
    goal: Pose,
    controller: &ControllerConfig,
    config: &SimConfig,
    seed: u64,
) -> Run {
    let trip = Trip {
        world,
        robot: *robot,
        path,
        goal,
        controller: *controller,
    };
    run_loop(&trip, config, seed, None, None)
}

/// [`simulate`], with `navigator` deciding at every scan whether to keep the path, take a
/// new one, drive a recovery or give up. It needs a lidar: without a monitor in `config`
/// the LDS-01 monitor ([`MonitorConfig::LDS_01`]) is used.
pub fn navigate(
    trip: &Trip<'_>,
    config: &SimConfig,
    seed: u64,
    navigator: &mut dyn Navigator,
) -> Run {
    run_loop(trip, config, seed, Some(navigator), None)
}

/// The general drive: [`simulate`] with a `navigator` if there is one, and a `localizer`
/// if the robot localizes (its controller, navigator and monitor then work on the map
/// pose it gives; the track log and summary gain its estimate against the truth). Either
/// needs a lidar: without a monitor in `config` the LDS-01 monitor is used.
pub fn drive(
    trip: &Trip<'_>,
    config: &SimConfig,
    seed: u64,
    navigator: Option<&mut dyn Navigator>,
    localizer: Option<localization::Localizer>,
) -> Run {
    run_loop(trip, config, seed, navigator, localizer)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::PathSample;

    /// The report's gains with the exact reference pose as target.
    fn report_law_on_the_reference(b: control::PointB) -> ControllerConfig {
        ControllerConfig {
            law: control::Law::IoLinearization(control::IoLinearization {
                b,
                target: control::Target::ReferencePose,
                ..control::IoLinearization::REPORT
            }),
            ..ControllerConfig::REPORT
        }
    }

    fn straight(len: f64) -> Path {
        let v = 0.2;
        let a = PathSample {
            t: 0.0,
            pose: Pose::new(1.0, 1.0, 0.0),
            command: Command::new(v, 0.0),
        };
        let b = PathSample {
            t: len / v,
            pose: Pose::new(1.0 + len, 1.0, 0.0),
            command: Command::ZERO,
        };
        Path::new(vec![a, b]).unwrap()
    }

    #[test]
    fn the_track_log_reads_back_row_for_row() {
        let world = World::new(10.0, 4.0, vec![]).unwrap();
        let path = straight(3.0);
        for monitor in [None, Some(MonitorConfig::LDS_01)] {
            let config = SimConfig {
                monitor,
                ..SimConfig::KINEMATIC
            };
            let controller = ControllerConfig::KANAYAMA;
            let robot = Robot::TURTLEBOT3_WAFFLE;
            let run = simulate(&world, &robot, &path, path.end(), &controller, &config, 3);
            let back = rows_from_csv(&run.to_csv()).unwrap();
            // Shortest round-trip numbers read back exactly.
            assert_eq!(back, run.rows);
        }
        let bad = "t,x\n0,0\n";
        assert_eq!(rows_from_csv(bad).unwrap_err().line, 1);
        let log = run_log_with(&world, &path).replace(",tracking,", ",sideways,");
        let e = rows_from_csv(&log).unwrap_err();
        assert!(e.line == 2 && e.problem.contains("phase"), "{e}");
    }

    fn run_log_with(world: &World, path: &Path) -> String {
        let controller = ControllerConfig::KANAYAMA;
        let robot = Robot::TURTLEBOT3_WAFFLE;
        simulate(
            world,
            &robot,
            path,
            path.end(),
            &controller,
            &SimConfig::KINEMATIC,
            1,
        )
        .to_csv()
    }

    #[test]
    fn a_clean_straight_run_reaches_the_goal() {
        let world = World::new(10.0, 10.0, vec![]).unwrap();
        let path = straight(3.0);
        let controller = report_law_on_the_reference(control::PointB::Fixed(0.1));
        let run = simulate(
            &world,
            &Robot::TURTLEBOT3_WAFFLE,
            &path,
            path.end(),
            &controller,
            &SimConfig::IDEAL,
            1,
        );
        let s = &run.summary;
        assert!(s.reached && !s.collided, "{s:?}");
        // Starting on the reference, exact feed-forward keeps the error at rounding level.
        assert!(s.peak_position_error < 1e-9, "{s:?}");
        assert!((s.min_clearance - (1.0 - 0.22)).abs() < 1e-12);
        let csv = run.to_csv();
        assert!(csv.starts_with(
            "t,x,y,theta,x_ref,y_ref,theta_ref,v,omega,position_error,heading_error,phase,"
        ));
        assert_eq!(csv.lines().count(), run.rows.len() + 1);
    }

    #[test]
    fn the_seed_target_leads_by_at_most_a_sample() {
        // The report's next-sample target on a path sampled every 4 cm: the robot runs
        // ahead of the time-exact reference by a fraction of the spacing, never more.
        let spacing = 0.04;
        let v = 0.2;
        let samples: Vec<PathSample> = (0..=75)
            .map(|k| PathSample {
                t: k as f64 * spacing / v,
                pose: Pose::new(1.0 + k as f64 * spacing, 1.0, 0.0),
                command: if k < 75 {
                    Command::new(v, 0.0)
                } else {
                    Command::ZERO
                },
            })
            .collect();
        let path = Path::new(samples).unwrap();
        let world = World::new(10.0, 10.0, vec![]).unwrap();
        let run = simulate(
            &world,
            &Robot::TURTLEBOT3_WAFFLE,
            &path,
            path.end(),
            &ControllerConfig::REPORT,
            &SimConfig::IDEAL,
            1,
        );
        let s = &run.summary;
        assert!(s.reached && !s.collided, "{s:?}");
        assert!(s.peak_position_error <= spacing, "{s:?}");
        assert!(
            s.peak_position_error > 0.1 * spacing,
            "the lead is real: {s:?}"
        );
    }

    #[test]
    fn driving_into_a_wall_is_a_collision() {
        let world = World::new(2.0, 10.0, vec![]).unwrap();
        let path = straight(3.0); // runs from x = 1 to x = 4, through the wall at x = 2
        let run = simulate(
            &world,
            &Robot::TURTLEBOT3_WAFFLE,
            &path,
            path.end(),
            &report_law_on_the_reference(control::PointB::REPORT),
            &SimConfig::IDEAL,
            1,
        );
        // The kinematic simulator has no contact forces: the robot drives on through the
        // wall, and the run is judged by `collided`, not by `reached`.
        assert!(run.summary.collided);
        assert!(run.summary.min_clearance < 0.0);
        // Contact when the rim (0.22 m ahead of the centre) meets the wall at x = 2.
        let tc = run.summary.first_contact_time.unwrap();
        assert!((1.0 + 0.2 * tc - 1.78).abs() < 1e-6, "{tc}");
    }

    fn winding() -> Path {
        let mut samples = Vec::new();
        let (mut pose, mut t) = (Pose::new(2.0, 5.0, 0.0), 0.0);
        for k in 0..40 {
            let c = Command::new(0.13, if k % 8 < 4 { 0.5 } else { -0.5 });
            samples.push(PathSample {
                t,
                pose,
                command: c,
            });
            pose = model::integrate(pose, c, 0.5);
            t += 0.5;
        }
        samples.push(PathSample {
            t,
            pose,
            command: Command::ZERO,
        });
        Path::new(samples).unwrap()
    }

    #[test]
    fn the_actuator_model_costs_accuracy_and_slip_makes_odometry_drift() {
        let world = World::new(20.0, 10.0, vec![]).unwrap();
        let path = winding();
        let controller = report_law_on_the_reference(control::PointB::Fixed(0.1));
        let robot = Robot::TURTLEBOT3_WAFFLE;
        let run = |config: SimConfig, seed| {
            simulate(
                &world,
                &robot,
                &path,
                path.end(),
                &controller,
                &config,
                seed,
            )
        };
        let ideal = run(SimConfig::IDEAL, 1).summary;
        let real = run(SimConfig::KINEMATIC, 1).summary;
        assert!(ideal.peak_position_error < 1e-9, "{ideal:?}");
        assert!(
            real.peak_position_error > 1e-3,
            "lag and latency show: {real:?}"
        );
        assert_eq!(ideal.peak_odometry_drift, 0.0);
        assert!(
            real.peak_odometry_drift < 5e-3,
            "4096-tick quantization only: {real:?}"
        );
        let slippery = SimConfig {
            odometry: OdometryConfig {
                slip: 0.02,
                ..OdometryConfig::WAFFLE
            },
            ..SimConfig::KINEMATIC
        };
        let a = run(slippery, 7);
        let b = run(slippery, 7);
        let c = run(slippery, 8);
        assert_eq!(a.to_csv(), b.to_csv(), "same seed, same bytes");
        assert_ne!(a.to_csv(), c.to_csv());
        assert!(
            a.summary.peak_odometry_drift > 10.0 * real.peak_odometry_drift,
            "{:?}",
            a.summary
        );
    }

    #[test]
    fn dynamic_robot_stops_at_a_wall_and_reports_the_contact() {
        // Straight at the wall x = 2: the footprint's rim meets it at x = 1.78; a rigid
        // body cannot pass, so the robot ends near there, not at the goal beyond.
        let world = World::new(2.0, 10.0, vec![]).unwrap();
        let path = straight(3.0);
        let controller = report_law_on_the_reference(control::PointB::REPORT);
        let run = simulate(
            &world,
            &Robot::TURTLEBOT3_WAFFLE,
            &path,
            path.end(),
            &controller,
            &SimConfig::DYNAMIC,
            1,
        );
        assert!(run.summary.collided, "{:?}", run.summary);
        assert!(!run.summary.reached);
        let last = run.rows.last().unwrap().pose;
        assert!(last.x < 1.79 && last.x > 1.7, "{last:?}");
        let tc = run.summary.first_contact_time.unwrap();
        assert!(
            (1.0 + 0.2 * tc - 1.78).abs() < 0.03,
            "contact near where the kinematics say: {tc}"
        );
    }

    #[test]
    fn dynamic_backend_tracks_like_the_kinematic_one_but_slips() {
        let world = World::new(20.0, 10.0, vec![]).unwrap();
        let path = winding();
        let controller = report_law_on_the_reference(control::PointB::Fixed(0.1));
        let robot = Robot::TURTLEBOT3_WAFFLE;
        let kin = simulate(
            &world,
            &robot,
            &path,
            path.end(),
            &controller,
            &SimConfig::KINEMATIC,
            1,
        )
        .summary;
        let dynamic = simulate(
            &world,
            &robot,
            &path,
            path.end(),
            &controller,
            &SimConfig::DYNAMIC,
            1,
        );
        let d = &dynamic.summary;
        assert!(d.reached && !d.collided, "{d:?}");
        assert!(d.peak_position_error < 0.05, "{d:?}");
        // Odometry counts wheel rotation; tyres that slip and roll on other radii move the
        // body elsewhere: the drift is far above the kinematic backend's quantization.
        assert!(
            d.final_odometry_drift > kin.final_odometry_drift,
            "{d:?} vs {kin:?}"
        );
        assert!(
            d.peak_slip_speed > 1e-3 && d.peak_skid_speed > 1e-4,
            "{d:?}"
        );
        assert_eq!((kin.peak_slip_speed, kin.peak_skid_speed), (0.0, 0.0));
        // A 0.3 % / −0.2 % tyre radius error, typical of worn tyres, drifts by centimetres
        // within a few metres, and the robot stops where odometry, not the truth, says.
        let worn = SimConfig {
            dynamic: DynamicConfig {
                tyre_radius_error: (0.003, -0.002),
                ..DynamicConfig::WAFFLE
            },
            ..SimConfig::DYNAMIC
        };
        let w = simulate(&world, &robot, &path, path.end(), &controller, &worn, 1).summary;
        assert!(
            w.final_odometry_drift > 0.02 && w.final_odometry_drift > 10.0 * d.final_odometry_drift,
            "{w:?}"
        );
        // Same seed, same bytes.
        let again = simulate(
            &world,
            &robot,
            &path,
            path.end(),
            &controller,
            &SimConfig::DYNAMIC,
            1,
        );
        assert_eq!(dynamic.to_csv(), again.to_csv());
    }
}
