//! The simulated robot as a body: what a real base gives its brain (odometry, the wheels'
//! angles and speeds, lidar scans when they are due) and what it takes (a velocity command
//! each period), with the truth kept beside it to judge the run (contacts, clearance, the
//! people walking by). [`crate::simulate`] drives it with `onboard`'s pilot; a ROS 2 bridge
//! drives it with whatever arrives on `/cmd_vel`.

use geometry::World;
use lidar::{LidarConfig, Scan};
use model::{Command, Pose, Robot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::WalkerReport;
use crate::walkers::Encounters;
use crate::{Plant, SimConfig, SimError, Summary, faults, odometry, plant};

/// Mixed into the run's seed for the lidar's noise, so it draws apart from the encoders.
const LIDAR_SEED: u64 = 0x6c69_6461_7200;

/// The stream a kidnap's destination is drawn from.
const KIDNAP_STREAM: u64 = 0x6b69_646e_6170;

/// The simulated robot between control periods: its plant, encoders, lidar and faults,
/// and what it met.
///
/// ```
/// use model::{Command, Pose, Robot};
/// use planning::World;
/// let world = World::new(6.0, 4.0, vec![]).unwrap();
/// let config = sim::SimConfig::KINEMATIC;
/// let lidar = Some(lidar::LidarConfig::LDS_01);
/// let mut body = sim::Body::new(&world, Robot::TURTLEBOT3_WAFFLE, Pose::new(1.0, 2.0, 0.0), &config, lidar, 1).unwrap();
/// let dt = 1.0 / config.rate_hz;
/// for k in 0..40 {
///     let t = k as f64 * dt;
///     if let Some(scan) = body.scan_due(&world, t) {
///         assert_eq!(scan.ranges.len(), 360);
///     }
///     body.advance(&world, Command::new(0.2, 0.0), t, dt);
/// }
/// // Two seconds at 0.2 m/s, less what the motors take to get going.
/// let x = body.truth().x;
/// assert!(x > 1.3 && x < 1.4, "{x}");
/// assert!(body.first_contact().is_none());
/// ```
pub struct Body {
    pub(crate) plant: Box<dyn Plant>,
    rng: ChaCha8Rng,
    odometry: odometry::Odometry,
    odom_pose: Pose,
    perfect: bool,
    injector: faults::Injector,
    pub(crate) first_contact: Option<f64>,
    pub(crate) travelled: f64,
    /// The lidar, and when its next scan is due (s).
    lidar: Option<(lidar::Lidar, f64)>,
    /// The scans kept, when they are to be.
    pub(crate) scans: Option<Vec<Scan>>,
    pub(crate) encounters: Encounters,
    /// The footprint's radius (m).
    radius: f64,
    /// Where and when a kidnap put it down.
    kidnapped: Option<[f64; 4]>,
}

impl std::fmt::Debug for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Body")
            .field("truth", &self.plant.pose())
            .field("odometry", &self.odom_pose)
            .field("first_contact", &self.first_contact)
            .finish_non_exhaustive()
    }
}

impl Body {
    /// `robot` standing at `start` in `world` (the true one), moved as `config` says, with
    /// `lidar` if it has one; `seed` drives the encoders', the ground's and the lidar's
    /// noise. Its scans are kept when `config.record_scans` asks for it.
    ///
    /// # Errors
    /// [`SimError`] for a setting of `config` or `lidar` that cannot work.
    pub fn new(
        world: &World,
        robot: Robot,
        start: Pose,
        config: &SimConfig,
        lidar: Option<LidarConfig>,
        seed: u64,
    ) -> Result<Self, SimError> {
        config.validate()?;
        let plant = plant(world, &robot, start, config);
        let odometry = odometry::Odometry::new(config.odometry, robot, start, plant.wheel_angles());
        let lidar = match lidar {
            Some(l) => Some((
                lidar::Lidar::new(l, seed ^ LIDAR_SEED).map_err(SimError::Lidar)?,
                0.0,
            )),
            None => None,
        };
        Ok(Self {
            plant,
            rng: ChaCha8Rng::seed_from_u64(seed),
            odometry,
            odom_pose: start,
            perfect: config.odometry.is_perfect(),
            injector: faults::Injector::new(config.fault),
            first_contact: None,
            travelled: 0.0,
            scans: (config.record_scans && lidar.is_some()).then(Vec::new),
            lidar,
            encounters: Encounters::new(world, robot.footprint_radius, start),
            radius: robot.footprint_radius,
            kidnapped: None,
        })
    }

    /// Where the robot truly is.
    pub fn truth(&self) -> Pose {
        self.plant.pose()
    }

    /// Where its odometry says it is (the truth, for perfect odometry).
    pub fn odometry(&self) -> Pose {
        if self.perfect {
            self.plant.pose()
        } else {
            self.odom_pose
        }
    }

    /// The body velocity it moves with.
    pub fn velocity(&self) -> Command {
        self.plant.velocity()
    }

    /// The wheels' angles (left, right; rad).
    pub fn wheel_angles(&self) -> (f64, f64) {
        self.plant.wheel_angles()
    }

    /// The lidar's settings, if it has one.
    pub fn lidar(&self) -> Option<&LidarConfig> {
        self.lidar.as_ref().map(|(l, _)| l.config())
    }

    /// When the footprint first touched something (s).
    pub fn first_contact(&self) -> Option<f64> {
        self.first_contact
    }

    /// How far it has driven (m).
    pub fn travelled(&self) -> f64 {
        self.travelled
    }

    /// The footprint's clearance to everything in `world` now (m; below 0 in contact):
    /// exact, on a map too.
    pub fn clearance(&mut self, world: &World, t: f64) -> f64 {
        let pose = self.plant.pose();
        let clearance = world.exact_clearance(pose.x, pose.y, self.radius);
        if clearance < 0.0 && self.first_contact.is_none() {
            self.first_contact = Some(t);
        }
        clearance
    }

    /// A scan from the true pose, when one is due at `t`.
    pub fn scan_due(&mut self, world: &World, t: f64) -> Option<Scan> {
        let (lidar, next) = self.lidar.as_mut()?;
        if t + 1e-9 < *next {
            return None;
        }
        *next = t + 1.0 / lidar.config().rate_hz;
        let scan = lidar.scan(world, self.plant.pose(), t);
        if let Some(kept) = &mut self.scans {
            kept.push(scan.clone());
        }
        Some(scan)
    }

    /// One control period from `t` with `command` held: the injected fault, the plant, the
    /// walkers, the encoders.
    pub fn advance(&mut self, world: &World, command: Command, t: f64, dt: f64) {
        if let Some(distance) = self.injector.carry(t) {
            // Its own stream: a kidnap draws nothing from the encoders' noise.
            let mut rng = self.rng.clone();
            rng.set_stream(KIDNAP_STREAM);
            let from = self.plant.pose();
            if let Some(to) = faults::carried_off(world, from, distance, self.radius, &mut rng) {
                self.plant.carry(to);
                self.kidnapped = Some([to.x, to.y, to.theta, t]);
            }
        }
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

    /// What happened between the robot and the people walking by, and when it first drove
    /// into one (s); none in a world without walkers.
    pub fn walkers(&self) -> Option<(WalkerReport, Option<f64>)> {
        self.encounters.report()
    }

    /// Adds what the body met (the people walking by, the wheels' slip) to `summary`.
    pub fn report(&self, world: &World, summary: &mut Summary) {
        (summary.peak_slip_speed, summary.peak_skid_speed) = self.plant.peak_slip();
        summary.kidnapped = self.kidnapped;
        self.encounters.finish(world, summary);
    }
}
