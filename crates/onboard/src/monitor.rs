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
//!
//! A point where the previous scan's beams saw free space belongs to something that moved,
//! and so does the run of scan points touching it: a person. Such a point may be anywhere
//! within `moving_speed` × (the scan's age + the time to stop) by the time the robot has
//! stopped, so for it the footprint is grown by that much, and a person stepping in from
//! the side is allowed for, not only one coming head-on.
//!
//! A point a navigator's map holds (a wall the plan was made round, seen again) stands
//! still: the gap to it is not shortened for things coming at the robot. Otherwise a
//! path the planner proved free, say one that backs up to within the inflation of a
//! mapped wall, is one the monitor will not let the robot drive, and only the map's
//! walls hold it. What the map does not hold still counts as coming.

use lidar::{LidarConfig, Scan};
use model::{Command, Pose, Robot, integrate};
use navigation::Navigator;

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
    /// How fast a point seen moving may go, in any direction (m/s): people walking.
    pub moving_speed: f64,
}

impl MonitorConfig {
    /// The TurtleBot3's LDS-01, a 5 cm margin, 2 s ahead, 0.5 m/s² of braking (half of
    /// what the Waffle's wheels give, for slip), points that may come at 0.25 m/s, and
    /// bodies seen moving that may go at 0.5 m/s, a brisk walk.
    /// The 0.25 m/s is a trade (`cargo run --release -p sim --example walker_episodes`,
    /// 200 crossings at up to 0.5 m/s, before moving bodies were told apart): with 0 the
    /// robot drove into 28 walkers; with 0.5 into 3, but it stalled beside static
    /// obstacles its held arc met and reached 148; with 0.25 into 4, and reached 198.
    /// With moving bodies told apart it drives into none and reaches 198.
    pub const LDS_01: Self = Self {
        lidar: LidarConfig::LDS_01,
        stop_margin: 0.05,
        horizon: 2.0,
        deceleration: 0.5,
        obstacle_speed: 0.25,
        moving_speed: 0.5,
    };
}

/// What the monitor did over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct MonitorReport {
    /// Times it stopped a moving robot.
    pub stops: usize,
    /// Of those, the times a body seen moving (a person) was the reason.
    pub stops_for_moving: usize,
    /// Control periods it slowed the robot down.
    pub slowed: usize,
    /// Where the last stop's nearest point was, in the true world.
    pub last_stop_near: Option<[f64; 2]>,
}

/// The collision monitor: fed each scan as it arrives ([`Monitor::observe`]), asked each
/// period what the motors may have ([`Monitor::limit`]).
#[derive(Debug, Clone)]
pub struct Monitor {
    config: MonitorConfig,
    /// The latest scan's points, in the odometry frame.
    points: Vec<[f64; 2]>,
    /// Which of them were seen moving.
    moving: Vec<bool>,
    /// Which of them, not moving, lie on what the navigator's map holds.
    mapped: Vec<bool>,
    /// The odometry pose the latest scan was taken from (the scan keeps the true one and
    /// its time).
    scanned_from: Pose,
    /// The drive's reaction time: latency and lag (s).
    react: f64,
    stopped: bool,
    report: MonitorReport,
    /// The latest scan, as the lidar gave it.
    last_scan: Option<Scan>,
}

/// The footprint is within this of a point: touching (m).
const TOUCH: f64 = 1e-3;

/// Neighbouring scan points closer than this belong to one body (m): a person's outline
/// at 3.5 m is points 6 cm apart.
const BODY_GAP: f64 = 0.15;

/// How much farther than a point the previous scan must have seen for the point to be
/// new, besides three standard deviations of range noise (m): odometry's error between
/// scans, and the beams' spacing on a surface seen aslant. Under what a person coming
/// straight at the lidar closes in one scan (0.5 m/s × 0.2 s = 0.1 m): with 0.08 such a
/// person was taken for a standing body, judged only where the robot's curve meets it,
/// and driven into (`crates/sim/tests/monitor.rs`, found by the property test).
const SEEN_THROUGH: f64 = 0.04;

impl Monitor {
    /// A monitor reading the lidar `config` names, on a drive that takes `react` seconds
    /// (latency and lag) to act on a command.
    ///
    /// # Errors
    /// [`lidar::LidarError`] for a lidar that cannot work.
    pub fn new(config: MonitorConfig, react: f64) -> Result<Self, lidar::LidarError> {
        config.lidar.validate()?;
        Ok(Self {
            config,
            points: Vec::new(),
            moving: Vec::new(),
            mapped: Vec::new(),
            scanned_from: Pose::new(0.0, 0.0, 0.0),
            react,
            stopped: false,
            report: MonitorReport::default(),
            last_scan: None,
        })
    }

    /// Takes in `scan`, taken from `odom` (the pose the robot believes it has), keeping
    /// its points in the odometry frame and asking `navigator` which lie on its map.
    pub fn observe(&mut self, scan: &Scan, odom: Pose, navigator: Option<&dyn Navigator>) {
        // The same bearings from the odometry pose: the base knows no better.
        let mut seen: Vec<(usize, [f64; 2])> = scan.points_from(odom).collect();
        // A return nearer than the lidar's minimum range is something inside the
        // footprint (a person who walked into the robot and covers the lidar): held at the
        // minimum range on its bearing, so the robot may back away from it but never drive
        // on into it.
        let near = self.config.lidar.range_min;
        for (k, _) in scan
            .ranges
            .iter()
            .enumerate()
            .filter(|(_, r)| **r == f32::NEG_INFINITY)
        {
            let a = odom.theta + scan.bearing(k);
            seen.push((k, [odom.x + near * a.cos(), odom.y + near * a.sin()]));
        }
        // In beam order, as the bodies are joined by neighbouring beams.
        seen.sort_by_key(|(k, _)| *k);
        let (beams, points): (Vec<usize>, Vec<[f64; 2]>) = seen.into_iter().unzip();
        self.moving = self.seen_moving(&points, &beams);
        self.mapped = points
            .iter()
            .zip(&self.moving)
            .map(|(p, &moving)| {
                let range = (p[0] - odom.x).hypot(p[1] - odom.y);
                !moving && navigator.is_some_and(|n| n.on_map(*p, range))
            })
            .collect();
        self.points = points;
        self.scanned_from = odom;
        self.last_scan = Some(scan.clone());
    }

    /// Which of the new points stand where the previous scan saw through, together with
    /// the runs of neighbouring points that touch them: the bodies that moved.
    fn seen_moving(&self, points: &[[f64; 2]], beams: &[usize]) -> Vec<bool> {
        let Some(previous) = &self.last_scan else {
            return vec![false; points.len()];
        };
        let mut moving: Vec<bool> = points
            .iter()
            .map(|p| self.seen_through(previous, *p))
            .collect();
        let n = points.len();
        let count = self.config.lidar.beams;
        // Neighbouring beams whose points are this close are one body.
        let touching = |i: usize, j: usize| {
            (beams[i] + 1) % count == beams[j]
                && (points[i][0] - points[j][0]).hypot(points[i][1] - points[j][1]) < BODY_GAP
        };
        // Twice round each way, so a body across the first beam is joined too.
        for step in 0..2 * n {
            let (i, j) = (step % n, (step + 1) % n);
            if moving[i] && touching(i, j) {
                moving[j] = true;
            }
        }
        for step in (0..2 * n).rev() {
            let (i, j) = (step % n, (step + 1) % n);
            if moving[j] && touching(i, j) {
                moving[i] = true;
            }
        }
        moving
    }

    /// Whether the previous scan's beams around `p`'s bearing all reached well beyond it:
    /// the space was empty then. A beam lost or too near says nothing.
    fn seen_through(&self, previous: &Scan, p: [f64; 2]) -> bool {
        let lidar = &self.config.lidar;
        let from = self.scanned_from;
        let r = (p[0] - from.x).hypot(p[1] - from.y);
        let sigma = lidar.noise_abs.max(lidar.noise_rel * r);
        let margin = SEEN_THROUGH + 3.0 * sigma;
        if r + margin >= lidar.range_max {
            return false;
        }
        let bearing = (p[1] - from.y).atan2(p[0] - from.x) - from.theta;
        let Some(beams) = lidar.beams_around(bearing) else {
            return false;
        };
        beams.iter().all(|&j| {
            let Some(range) = previous.ranges.get(j) else {
                return false;
            };
            let range = f64::from(*range);
            // +∞ is no return within range: empty up to the range's end.
            range.is_finite() && range > r + margin || range == f64::INFINITY
        })
    }

    /// The latest scan, if there has been one.
    pub fn last_scan(&self) -> Option<&Scan> {
        self.last_scan.as_ref()
    }

    /// Whether the monitor holds the robot still now.
    pub fn is_stopped(&self) -> bool {
        self.stopped
    }

    /// What it has done so far.
    pub fn report(&self) -> &MonitorReport {
        &self.report
    }

    /// The command the motors may have at `t`.
    pub fn limit(&mut self, robot: &Robot, odom: Pose, command: Command, t: f64) -> Command {
        if command.v == 0.0 {
            return command;
        }
        let radius = robot.footprint_radius + self.config.stop_margin;
        let scanned_at = self.last_scan.as_ref().map_or(0.0, |s| s.time);
        let age = (t - scanned_at).max(0.0);
        let (free, mut near) = self.free_distance(odom, command, radius, &|k| !self.mapped[k]);
        let mut allowed = self.allowed_speed(free, age, self.config.obstacle_speed);
        if self.mapped.contains(&true) {
            // The map's walls stand still: only the stopping distance counts.
            let (free, at) = self.free_distance(odom, command, radius, &|k| self.mapped[k]);
            let still = self.allowed_speed(free, age, 0.0);
            if still < allowed {
                (allowed, near) = (still, at);
            }
        }
        let mut for_moving = false;
        if self.moving.contains(&true) {
            // Stopping from the commanded speed takes longest, so the growth it gives
            // covers every slower speed the monitor may allow.
            let stop_time = age + self.react + command.v.abs() / self.config.deceleration;
            let grown = radius + self.config.moving_speed * stop_time;
            let (free, at) = self.free_distance(odom, command, grown, &|k| self.moving[k]);
            let slower = self.allowed_speed(free, 0.0, 0.0);
            if slower < allowed {
                (allowed, near, for_moving) = (slower, at, true);
            }
        }
        let scale = (allowed / command.v.abs()).min(1.0);
        if scale < 0.02 {
            if !self.stopped {
                self.report.stops += 1;
                self.report.stops_for_moving += usize::from(for_moving);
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
    /// coming at `coming` m/s since the scan `age` seconds ago: `v·t_r + v²/2a + u·(age +
    /// t_r + v/a) ≤ free`, a quadratic in v.
    fn allowed_speed(&self, free: f64, age: f64, coming: f64) -> f64 {
        if free.is_infinite() {
            return f64::INFINITY;
        }
        let (a, u, tr) = (self.config.deceleration, coming, self.react);
        // v²/(2a) + v (t_r + u/a) − (free − u (age + t_r)) ≤ 0.
        let room = free - u * (age + tr);
        if room <= 0.0 {
            return 0.0;
        }
        let b = tr + u / a;
        a * (-b + (b * b + 2.0 * room / a).sqrt())
    }

    /// How far the robot can drive on `command`'s curve before the disk of `radius`
    /// touches a point (only those whose index `counts`; ∞ beyond the horizon), and the
    /// point it would touch.
    fn free_distance(
        &self,
        odom: Pose,
        command: Command,
        radius: f64,
        counts: &dyn Fn(usize) -> bool,
    ) -> (f64, Option<[f64; 2]>) {
        let speed = command.v.abs();
        let reach = speed * self.config.horizon;
        let near: Vec<[f64; 2]> = self
            .points
            .iter()
            .enumerate()
            .filter(|(k, p)| counts(*k) && (p[0] - odom.x).hypot(p[1] - odom.y) <= reach + radius)
            .map(|(_, p)| *p)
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

    /// A point of the odometry frame in the world frame of the latest scan's pose (the
    /// simulator gives it the true pose): the odometry frame sits at scan pose ∘
    /// odometry⁻¹ there.
    fn to_truth(&self, p: [f64; 2]) -> [f64; 2] {
        let (truth, odom) = (
            self.last_scan
                .as_ref()
                .map_or(self.scanned_from, |s| s.pose),
            self.scanned_from,
        );
        let (dx, dy) = (p[0] - odom.x, p[1] - odom.y);
        let (s, c) = (truth.theta - odom.theta).sin_cos();
        [truth.x + c * dx - s * dy, truth.y + s * dx + c * dy]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::{Walker, World};
    use lidar::Lidar;
    use navigation::{Decision, Sensing};

    /// A scan of `world` from `pose` at `t`, fed to the monitor.
    fn sense(
        m: &mut Monitor,
        lidar: &mut Lidar,
        world: &World,
        (pose, t): (Pose, f64),
        navigator: Option<&dyn Navigator>,
    ) {
        let scan = lidar.scan(world, pose, t);
        m.observe(&scan, pose, navigator);
    }

    #[test]
    fn walls_seen_again_stand_still_and_a_person_stepping_in_moves() {
        let world = geometry::layouts::seed1();
        let mut m = Monitor::new(MonitorConfig::LDS_01, 0.1).unwrap();
        let mut lidar = Lidar::new(LidarConfig::LDS_01, 1).unwrap();
        let (a, b) = (Pose::new(1.0, 1.0, 0.3), Pose::new(1.05, 1.02, 0.33));
        sense(&mut m, &mut lidar, &world, (a, 0.0), None);
        sense(&mut m, &mut lidar, &world, (b, 0.2), None);
        assert!(!m.points.is_empty());
        assert!(!m.moving.contains(&true), "a static room seen twice moved");
        let at = [2.0, 1.4];
        assert!(world.clearance(at[0], at[1], 0.3) > 0.0);
        let person = Walker::new(0.25, 0.0, vec![at]).unwrap();
        let with = world.clone().with_walkers(vec![person]);
        sense(&mut m, &mut lidar, &with, (b, 0.4), None);
        let moved: Vec<[f64; 2]> = m
            .points
            .iter()
            .zip(&m.moving)
            .filter(|(_, moving)| **moving)
            .map(|(p, _)| *p)
            .collect();
        assert!(moved.len() >= 5, "only {} points moved", moved.len());
        for p in moved {
            let d = (p[0] - at[0]).hypot(p[1] - at[1]);
            assert!(d < 0.25 + 0.05, "a point {d} m from the person moved");
        }
    }

    /// A navigator whose map holds the points `held` says it does.
    struct MapOf(fn([f64; 2]) -> bool);

    impl Navigator for MapOf {
        fn decide(&mut self, _: &Sensing<'_>) -> Decision {
            Decision::Keep
        }
        fn on_map(&self, point: [f64; 2], _: f64) -> bool {
            (self.0)(point)
        }
    }

    #[test]
    fn a_mapped_wall_is_neared_at_the_speed_that_stops_short_and_an_unmapped_one_is_not() {
        let lidar = LidarConfig {
            noise_abs: 0.0,
            noise_rel: 0.0,
            dropout: 0.0,
            ..LidarConfig::LDS_01
        };
        let config = MonitorConfig {
            lidar,
            ..MonitorConfig::LDS_01
        };
        let (react, robot) = (0.1, Robot::TURTLEBOT3_WAFFLE);
        let world = World::new(4.0, 4.0, vec![]).unwrap();
        // Facing the wall at x = 4, 2 cm short of the stop margin's disk touching it.
        let free = 0.02;
        let pose = Pose::new(
            4.0 - robot.footprint_radius - config.stop_margin - free,
            2.0,
            0.0,
        );
        let ahead = Command::new(0.2, 0.0);
        let limited = |navigator: Option<&dyn Navigator>| {
            let mut m = Monitor::new(config, react).unwrap();
            let mut lidar = Lidar::new(lidar, 1).unwrap();
            sense(&mut m, &mut lidar, &world, (pose, 0.0), navigator);
            m.limit(&robot, pose, ahead, 0.0)
        };
        // Without a map every point may be coming at 0.25 m/s: no room to move.
        assert_eq!(limited(None), Command::ZERO);
        // The far wall unmapped: the same.
        assert_eq!(limited(Some(&MapOf(|p| p[0] < 3.9))), Command::ZERO);
        // Mapped, it stands still: the robot may go as fast as stops within `free`.
        let v = limited(Some(&MapOf(|_| true))).v;
        let stopping = v * react + v * v / (2.0 * config.deceleration);
        assert!(
            v > 0.05 && (stopping - free).abs() < 1e-3,
            "{v} m/s stops in {stopping} m"
        );
    }
}
