//! The collision monitor: the last layer between the controller and the motors, as Nav2's
//! collision_monitor is. It sees only raw lidar points — no map, no plan — and limits the
//! commanded twist so that the robot can always stop short of every point it has seen.
//!
//! Each period it follows the commanded twist ahead (conservative advancement over the
//! points near the robot, exact to a millimetre) to the first place where the footprint
//! grown by `stop_margin` would touch a point: `free` metres away. A robot at speed v needs
//! `v·t_react + v²/(2a)` to stop (reaction: the drive's latency and lag; a: the braking the
//! motors can give), so the monitor scales v and ω together (the curve is kept) to the
//! largest speed that stops within `free`, and stops the robot when that is almost none.
//! Turning in place sweeps nothing new and is always let through.
//!
//! Points are kept in the odometry frame: between scans the robot's own motion, as its
//! odometry tells it, moves them, as a real base's TF does.

use geometry::World;
use lidar::{Lidar, LidarConfig};
use model::{Command, Pose, Robot, integrate};

/// The monitor's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorConfig {
    /// The lidar it reads.
    pub lidar: LidarConfig,
    /// Clearance kept between the footprint and every point when stopped (m).
    pub stop_margin: f64,
    /// How far ahead in time the commanded twist is followed (s).
    pub horizon: f64,
    /// Braking the stopping distance counts on (m/s²).
    pub deceleration: f64,
    /// How fast a seen point may come towards the robot (m/s): people walking. The gap
    /// to each point is shortened by this speed over the scan's age and the time to stop.
    pub obstacle_speed: f64,
}

impl MonitorConfig {
    /// The TurtleBot3's LDS-01, a 5 cm margin, 2 s ahead, 0.5 m/s² of braking (half of
    /// what the Waffle's wheels give, for slip), and points that may come at 0.25 m/s.
    /// That allowance is a trade (`cargo run --release -p sim --example walker_episodes`,
    /// 200 crossings at up to 0.5 m/s): with 0 the robot drove into 28 walkers and
    /// reached every goal; with 0.5 into 3, but it stalled beside static obstacles its
    /// held arc met and reached 148; with 0.25 into 4, and reached 198.
    pub const LDS_01: Self = Self {
        lidar: LidarConfig::LDS_01,
        stop_margin: 0.05,
        horizon: 2.0,
        deceleration: 0.5,
        obstacle_speed: 0.25,
    };
}

/// What the monitor did over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct MonitorReport {
    /// Times it stopped a moving robot.
    pub stops: usize,
    /// Control periods it slowed the robot down.
    pub slowed: usize,
    /// Where the last stop's nearest point was, in the true world.
    pub last_stop_near: Option<[f64; 2]>,
}

/// The collision monitor's state.
#[derive(Debug, Clone)]
pub(crate) struct Monitor {
    config: MonitorConfig,
    lidar: Lidar,
    /// The latest scan's points, in the odometry frame.
    points: Vec<[f64; 2]>,
    next_scan: f64,
    /// The drive's reaction time: latency and lag (s).
    react: f64,
    stopped: bool,
    /// When the points were measured (s).
    scanned_at: f64,
    pub report: MonitorReport,
    /// Where the odometry frame sits in the true world at the latest scan: truth ∘ odom⁻¹.
    truth_of_odom: (Pose, Pose),
    /// The latest scan, as the lidar gave it.
    last_scan: Option<lidar::Scan>,
}

/// The footprint is within this of a point: touching (m).
const TOUCH: f64 = 1e-3;

impl Monitor {
    pub(crate) fn new(
        config: MonitorConfig,
        react: f64,
        seed: u64,
    ) -> Result<Self, lidar::LidarError> {
        Ok(Self {
            lidar: Lidar::new(config.lidar, seed)?,
            config,
            points: Vec::new(),
            next_scan: 0.0,
            react,
            stopped: false,
            scanned_at: 0.0,
            report: MonitorReport::default(),
            truth_of_odom: (Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.0, 0.0)),
            last_scan: None,
        })
    }

    /// Scans when one is due, from the true pose, keeping the points in the odometry frame;
    /// says whether it did.
    pub(crate) fn sense(&mut self, world: &World, truth: Pose, odom: Pose, t: f64) -> bool {
        if t + 1e-9 < self.next_scan {
            return false;
        }
        self.next_scan = t + 1.0 / self.config.lidar.rate_hz;
        let scan = self.lidar.scan(world, truth, t);
        self.points.clear();
        let c = scan.angle_increment;
        for (k, r) in scan.ranges.iter().enumerate() {
            if r.is_finite() {
                // The same bearing from the odometry pose: the base knows no better.
                let a = odom.theta + scan.angle_min + k as f64 * c;
                let r = f64::from(*r);
                self.points
                    .push([odom.x + r * a.cos(), odom.y + r * a.sin()]);
            }
        }
        self.truth_of_odom = (truth, odom);
        self.scanned_at = t;
        self.last_scan = Some(scan);
        true
    }

    /// The latest scan, if there has been one.
    pub(crate) fn last_scan(&self) -> Option<&lidar::Scan> {
        self.last_scan.as_ref()
    }

    /// Whether the monitor holds the robot still now.
    pub(crate) fn is_stopped(&self) -> bool {
        self.stopped
    }

    /// The command the motors may have at `t`.
    pub(crate) fn limit(&mut self, robot: &Robot, odom: Pose, command: Command, t: f64) -> Command {
        if command.v == 0.0 {
            return command;
        }
        let radius = robot.footprint_radius + self.config.stop_margin;
        let (free, near) = self.free_distance(odom, command, radius);
        let scale = (self.allowed_speed(free, t) / command.v.abs()).min(1.0);
        if scale < 0.02 {
            if !self.stopped {
                self.report.stops += 1;
                self.report.last_stop_near = near.map(|p| self.to_truth(p));
            }
            self.stopped = true;
            return Command::ZERO;
        }
        self.stopped = false;
        if scale < 1.0 {
            self.report.slowed += 1;
        }
        Command::new(command.v * scale, command.omega * scale)
    }

    /// The largest speed from which the robot stops within `free` metres, a point meanwhile
    /// coming at `obstacle_speed` since the scan: `v·t_r + v²/2a + u·(age + t_r + v/a) ≤
    /// free`, a quadratic in v.
    fn allowed_speed(&self, free: f64, t: f64) -> f64 {
        if free.is_infinite() {
            return f64::INFINITY;
        }
        let (a, u, tr) = (
            self.config.deceleration,
            self.config.obstacle_speed,
            self.react,
        );
        let age = (t - self.scanned_at).max(0.0);
        // v²/(2a) + v (t_r + u/a) − (free − u (age + t_r)) ≤ 0.
        let room = free - u * (age + tr);
        if room <= 0.0 {
            return 0.0;
        }
        let b = tr + u / a;
        a * (-b + (b * b + 2.0 * room / a).sqrt())
    }

    /// How far the robot can drive on `command`'s curve before the disk of `radius`
    /// touches a point (∞ beyond the horizon), and the point it would touch.
    fn free_distance(&self, odom: Pose, command: Command, radius: f64) -> (f64, Option<[f64; 2]>) {
        let speed = command.v.abs();
        let reach = speed * self.config.horizon;
        let near: Vec<[f64; 2]> = self
            .points
            .iter()
            .copied()
            .filter(|p| (p[0] - odom.x).hypot(p[1] - odom.y) <= reach + radius)
            .collect();
        let ahead = command.v.signum();
        // A point the disk already touches but is moving away from (a wall behind a
        // robot driving off) cannot be hit by this motion; every other point counts.
        let gap = |q: Pose| {
            let (h0, h1) = (ahead * q.theta.cos(), ahead * q.theta.sin());
            near.iter()
                .map(|p| ((p[0] - q.x).hypot(p[1] - q.y) - radius, *p))
                .filter(|(g, p)| *g >= TOUCH || h0 * (p[0] - q.x) + h1 * (p[1] - q.y) > 0.0)
                .min_by(|a, b| a.0.total_cmp(&b.0))
        };
        let mut s = 0.0;
        // Conservative advancement: the nearest point is at least `g` away, so the disk
        // can go `g` further along the curve (arc length ≥ chord) before touching any.
        while s < reach {
            let q = integrate(odom, command, s / speed);
            let Some((g, p)) = gap(q) else {
                return (f64::INFINITY, None);
            };
            if g < TOUCH {
                return (s, Some(p));
            }
            s += g;
        }
        (f64::INFINITY, None)
    }

    /// A point of the odometry frame in the true world, as of the latest scan.
    fn to_truth(&self, p: [f64; 2]) -> [f64; 2] {
        let (truth, odom) = self.truth_of_odom;
        let (dx, dy) = (p[0] - odom.x, p[1] - odom.y);
        let (s, c) = (truth.theta - odom.theta).sin_cos();
        [truth.x + c * dx - s * dy, truth.y + s * dx + c * dy]
    }
}
