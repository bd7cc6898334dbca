//! A simulated 2-D lidar: beams cast exactly against the true world from the robot's true
//! pose ([`geometry::World::ray_cast`]: closed form for walls, parry2d for shapes, an exact
//! grid traversal for maps), then seeded range noise and dropouts.
//!
//! Ranges follow ROS's REP 117 as `sensor_msgs/LaserScan` carries them: a return nearer
//! than `range_min` is −∞, no return within `range_max` is +∞, a dropped reading is NaN.
//! The preset is the TurtleBot3 Waffle's LDS-01: 360 beams over 360°, 0.12–3.5 m, 5 Hz,
//! ±15 mm below 0.5 m and ±5 % beyond (taken as three standard deviations).
//!
//! ```
//! use geometry::{Obstacle, World};
//! use lidar::{Lidar, LidarConfig};
//! use model::Pose;
//! let world = World::new(10.0, 10.0, vec![Obstacle::cylinder([3.0, 1.0], 0.5).unwrap()]).unwrap();
//! let mut lidar = Lidar::new(LidarConfig { noise_abs: 0.0, noise_rel: 0.0, dropout: 0.0, ..LidarConfig::LDS_01 }, 7).unwrap();
//! let scan = lidar.scan(&world, Pose::new(1.0, 1.0, 0.0), 0.0);
//! assert_eq!(scan.ranges.len(), 360);
//! assert!((scan.ranges[0] - 1.5).abs() < 1e-6); // ahead: the cylinder's face
//! assert!((scan.ranges[180] - 1.0).abs() < 1e-6); // behind: the wall
//! assert_eq!(scan.ranges[90], f32::INFINITY); // to the left: 9 m, beyond its 3.5 m
//! ```
#![warn(missing_docs)]

use geometry::World;
use model::Pose;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A lidar's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarConfig {
    /// Beams per scan.
    pub beams: usize,
    /// Bearing of the first beam from the robot's heading (rad).
    pub angle_min: f64,
    /// Angle between beams (rad).
    pub angle_increment: f64,
    /// Nearest range measured (m).
    pub range_min: f64,
    /// Farthest range measured (m).
    pub range_max: f64,
    /// Scans per second.
    pub rate_hz: f64,
    /// Range noise, standard deviation: at least this (m)…
    pub noise_abs: f64,
    /// …and at least this share of the range.
    pub noise_rel: f64,
    /// Probability that a beam returns nothing (NaN).
    pub dropout: f64,
}

impl LidarConfig {
    /// ROBOTIS' LDS-01 on the TurtleBot3: 360 beams, 1° apart from straight ahead,
    /// 0.12–3.5 m, 5 Hz, σ = 5 mm or 1.67 % of the range (its ±15 mm / ±5 % as 3σ), and
    /// one beam in 200 lost.
    pub const LDS_01: Self = Self {
        beams: 360,
        angle_min: 0.0,
        angle_increment: std::f64::consts::TAU / 360.0,
        range_min: 0.12,
        range_max: 3.5,
        rate_hz: 5.0,
        noise_abs: 0.005,
        noise_rel: 0.05 / 3.0,
        dropout: 0.005,
    };

    /// The beam nearest `bearing` (from the heading, rad) and its neighbours either
    /// side, wrapped round a full circle; `None` when one of them is beyond either end
    /// of a partial fan.
    pub fn beams_around(&self, bearing: f64) -> Option<[usize; 3]> {
        let n = self.beams as i64;
        let full = self.beams as f64 * self.angle_increment.abs() >= std::f64::consts::TAU - 1e-9;
        let mut k = ((bearing - self.angle_min) / self.angle_increment).round();
        if full {
            k = k.rem_euclid(self.beams as f64);
        }
        let k = k as i64;
        let beam = |j: i64| {
            let j = if full { j.rem_euclid(n) } else { j };
            usize::try_from(j).ok().filter(|&j| j < self.beams)
        };
        Some([beam(k - 1)?, beam(k)?, beam(k + 1)?])
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`LidarError`] naming the field.
    pub fn validate(&self) -> Result<(), LidarError> {
        let bad = |field: &'static str, problem: String| Err(LidarError { field, problem });
        if !(1..=MAX_BEAMS).contains(&self.beams) {
            return bad(
                "beams",
                format!("must lie in 1..={MAX_BEAMS}, got {}", self.beams),
            );
        }
        for (field, v) in [
            ("angle_min", self.angle_min),
            ("angle_increment", self.angle_increment),
        ] {
            if !v.is_finite() {
                return bad(field, format!("must be finite, got {v}"));
            }
        }
        if !(self.range_min >= 0.0 && self.range_max > self.range_min && self.range_max <= 1e4) {
            return bad(
                "range_max",
                format!(
                    "need 0 ≤ range_min < range_max ≤ 10 km, got {} and {}",
                    self.range_min, self.range_max
                ),
            );
        }
        if !(self.rate_hz > 0.0 && self.rate_hz <= 1000.0) {
            return bad(
                "rate_hz",
                format!("must lie in (0, 1000], got {}", self.rate_hz),
            );
        }
        for (field, v) in [("noise_abs", self.noise_abs), ("noise_rel", self.noise_rel)] {
            if !(0.0..=1.0).contains(&v) {
                return bad(field, format!("must lie in [0, 1], got {v}"));
            }
        }
        if !(0.0..=1.0).contains(&self.dropout) {
            return bad(
                "dropout",
                format!("must lie in [0, 1], got {}", self.dropout),
            );
        }
        Ok(())
    }
}

/// Most beams a scan may have.
pub const MAX_BEAMS: usize = 100_000;

/// A lidar setting that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("lidar: {field} {problem}")]
pub struct LidarError {
    /// The field.
    pub field: &'static str,
    /// What is wrong.
    pub problem: String,
}

/// One scan, as `sensor_msgs/LaserScan` has it.
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// Simulation time (s).
    pub time: f64,
    /// The true pose it was taken from.
    pub pose: Pose,
    /// Bearing of the first beam from the heading (rad).
    pub angle_min: f64,
    /// Angle between beams (rad).
    pub angle_increment: f64,
    /// Ranges (m), REP 117: −∞ too near, +∞ no return, NaN dropped.
    pub ranges: Vec<f32>,
}

impl Scan {
    /// Beam `k`'s bearing from the heading (rad).
    pub fn bearing(&self, k: usize) -> f64 {
        self.angle_min + k as f64 * self.angle_increment
    }

    /// The valid returns as seen from `pose` (the truth's, or odometry's, which knows no
    /// better), each with its beam.
    pub fn points_from(&self, pose: Pose) -> impl Iterator<Item = (usize, [f64; 2])> + '_ {
        self.ranges
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_finite())
            .map(move |(k, &r)| {
                let a = pose.theta + self.bearing(k);
                let r = f64::from(r);
                (k, [pose.x + r * a.cos(), pose.y + r * a.sin()])
            })
    }

    /// The points of the valid returns in the world frame.
    pub fn points(&self) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.points_from(self.pose).map(|(_, p)| p)
    }
}

/// Scans as CSV, one row per scan: `t,x,y,theta,angle_min,angle_increment` (s, m, m,
/// rad, rad, rad; the true pose the scan was taken from) then `range_0…range_{n−1}` (m),
/// with REP 117's `-inf` (too near), `inf` (no return) and `NaN` (dropped) as pandas and
/// numpy read them. Every scan must have `beams` ranges; the header names that many.
pub fn to_csv(scans: &[Scan], beams: usize) -> String {
    use std::fmt::Write;
    let mut out = String::from("t,x,y,theta,angle_min,angle_increment");
    for k in 0..beams {
        let _ = write!(out, ",range_{k}");
    }
    out.push('\n');
    for s in scans {
        let _ = write!(
            out,
            "{},{},{},{},{},{}",
            s.time, s.pose.x, s.pose.y, s.pose.theta, s.angle_min, s.angle_increment
        );
        for r in &s.ranges {
            // Rust writes -inf, inf and NaN, as numpy parses them.
            let _ = write!(out, ",{r}");
        }
        out.push('\n');
    }
    out
}

/// What is wrong with a scans file, and where.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {problem}")]
pub struct ScansCsvError {
    /// The line (1 is the header).
    pub line: usize,
    /// The problem.
    pub problem: String,
}

/// Most beams a scans file may give a scan.
const MAX_CSV_BEAMS: usize = 1 << 16;

/// The leading columns of a scans file.
const SCAN_COLUMNS: [&str; 6] = ["t", "x", "y", "theta", "angle_min", "angle_increment"];

/// Reads what [`to_csv`] wrote: the pose and angles must be finite, the ranges numbers
/// (±∞ and NaN as REP 117 has them), as many on every row as the header names.
///
/// # Errors
/// [`ScansCsvError`] naming the line.
pub fn from_csv(text: &str) -> Result<Vec<Scan>, ScansCsvError> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let bad = |line: usize, problem: String| ScansCsvError { line, problem };
    let named = header.len() >= 6
        && header[..6] == SCAN_COLUMNS
        && header.len() - 6 <= MAX_CSV_BEAMS
        && header[6..]
            .iter()
            .enumerate()
            .all(|(k, h)| *h == format!("range_{k}"));
    if !named {
        return Err(bad(
            1,
            format!(
                "the header must be t,x,y,theta,angle_min,angle_increment then range_0… (at most {MAX_CSV_BEAMS})"
            ),
        ));
    }
    let mut scans = Vec::new();
    for (k, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let line = k + 2;
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        if fields.len() != header.len() {
            let n = (fields.len(), header.len());
            return Err(bad(
                line,
                format!("{} fields, the header names {}", n.0, n.1),
            ));
        }
        let mut head = [0.0; 6];
        for (i, v) in head.iter_mut().enumerate() {
            let parsed = fields[i].parse::<f64>().ok().filter(|v| v.is_finite());
            *v = parsed.ok_or_else(|| {
                bad(
                    line,
                    format!("{}: {:?} is not a finite number", header[i], fields[i]),
                )
            })?;
        }
        let ranges = fields[6..]
            .iter()
            .enumerate()
            .map(|(i, f)| {
                f.parse::<f32>()
                    .map_err(|_| bad(line, format!("range_{i}: {f:?} is not a range")))
            })
            .collect::<Result<Vec<f32>, _>>()?;
        scans.push(Scan {
            time: head[0],
            pose: Pose::new(head[1], head[2], head[3]),
            angle_min: head[4],
            angle_increment: head[5],
            ranges,
        });
    }
    Ok(scans)
}

/// A lidar with its own seeded noise.
#[derive(Debug, Clone)]
pub struct Lidar {
    config: LidarConfig,
    rng: ChaCha8Rng,
    /// Each beam's direction in the sensor's frame, (cos, sin).
    beams: Vec<[f64; 2]>,
}

impl Lidar {
    /// A lidar whose noise comes from `seed`.
    ///
    /// # Errors
    /// When the configuration is unusable.
    pub fn new(config: LidarConfig, seed: u64) -> Result<Self, LidarError> {
        config.validate()?;
        let beams = (0..config.beams)
            .map(|k| {
                let a = config.angle_min + k as f64 * config.angle_increment;
                [a.cos(), a.sin()]
            })
            .collect();
        Ok(Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            beams,
        })
    }

    /// Its configuration.
    pub fn config(&self) -> &LidarConfig {
        &self.config
    }

    /// A scan of `world` from `pose` at `time`.
    pub fn scan(&mut self, world: &World, pose: Pose, time: f64) -> Scan {
        let c = self.config;
        let (sin, cos) = pose.theta.sin_cos();
        let beams = std::mem::take(&mut self.beams);
        let ranges = beams
            .iter()
            .map(|&[bx, by]| {
                // The beam turned by the heading: one rotation, no trigonometry per beam.
                let dir = [cos * bx - sin * by, sin * bx + cos * by];
                let truth = world.ray_cast_at([pose.x, pose.y], dir, c.range_max, time);
                // Every beam draws the same numbers, hit or not: the stream stays aligned.
                let (lost, z) = (self.rng.random_bool(c.dropout), self.gaussian());
                match truth {
                    _ if lost => f32::NAN,
                    None => f32::INFINITY,
                    Some(r) => {
                        let noisy = r + z * (c.noise_abs).max(c.noise_rel * r);
                        if noisy < c.range_min {
                            f32::NEG_INFINITY
                        } else if noisy > c.range_max {
                            f32::INFINITY
                        } else {
                            noisy as f32
                        }
                    }
                }
            })
            .collect();
        self.beams = beams;
        Scan {
            time,
            pose,
            angle_min: c.angle_min,
            angle_increment: c.angle_increment,
            ranges,
        }
    }

    /// A standard normal number (Box–Muller, from two uniform draws).
    fn gaussian(&mut self) -> f64 {
        let u1: f64 = 1.0 - self.rng.random::<f64>();
        let u2: f64 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::Obstacle;

    fn exact() -> LidarConfig {
        LidarConfig {
            noise_abs: 0.0,
            noise_rel: 0.0,
            dropout: 0.0,
            ..LidarConfig::LDS_01
        }
    }

    #[test]
    fn scans_round_trip_through_csv_with_rep_117_values() {
        let world = World::new(
            20.0,
            2.0,
            vec![Obstacle::cylinder([1.1, 1.0], 0.05).unwrap()],
        )
        .unwrap();
        let mut l = Lidar::new(
            LidarConfig {
                dropout: 0.3,
                ..LidarConfig::LDS_01
            },
            5,
        )
        .unwrap();
        let scans = vec![
            l.scan(&world, Pose::new(1.0, 1.0, 0.0), 0.0),
            l.scan(&world, Pose::new(1.5, 1.0, 0.1), 0.2),
        ];
        let csv = to_csv(&scans, 360);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0].split(',').count(), 6 + 360);
        for (line, scan) in lines[1..].iter().zip(&scans) {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields[0].parse::<f64>().unwrap(), scan.time);
            assert_eq!(fields[3].parse::<f64>().unwrap(), scan.pose.theta);
            for (text, r) in fields[6..].iter().zip(&scan.ranges) {
                let back: f32 = text.parse().unwrap();
                assert!(back == *r || back.is_nan() && r.is_nan(), "{text} for {r}");
            }
        }
        let back = from_csv(&csv).unwrap();
        assert_eq!(back.len(), 2);
        for (b, s) in back.iter().zip(&scans) {
            assert_eq!((b.time, b.pose, b.angle_min), (s.time, s.pose, s.angle_min));
            assert_eq!(b.angle_increment, s.angle_increment);
            let same = |(x, y): (&f32, &f32)| x == y || x.is_nan() && y.is_nan();
            assert!(b.ranges.iter().zip(&s.ranges).all(same));
        }
        assert_eq!(from_csv("t,x\n").unwrap_err().line, 1);
        let two: Vec<&str> = csv.lines().take(2).collect();
        let short = format!("{}\n{}", two[0], two[1].rsplit_once(',').unwrap().0);
        assert_eq!(from_csv(&short).unwrap_err().line, 2);
        let kinds = |f: fn(&f32) -> bool| {
            scans
                .iter()
                .flat_map(|s| &s.ranges)
                .filter(|r| f(r))
                .count()
        };
        assert!(kinds(|r| r.is_nan()) > 0 && kinds(|r| *r == f32::INFINITY) > 0);
        assert!(kinds(|r| *r == f32::NEG_INFINITY) > 0);
    }

    #[test]
    fn the_beams_around_a_bearing_wrap_round_a_full_circle_only() {
        let full = LidarConfig::LDS_01;
        assert_eq!(full.beams_around(0.0), Some([359, 0, 1]));
        assert_eq!(
            full.beams_around(-(90f64).to_radians()),
            Some([269, 270, 271])
        );
        assert_eq!(
            full.beams_around((359.6f64).to_radians()),
            Some([359, 0, 1])
        );
        let fan = LidarConfig {
            beams: 181,
            angle_min: -std::f64::consts::FRAC_PI_2,
            angle_increment: std::f64::consts::PI / 180.0,
            ..LidarConfig::LDS_01
        };
        assert_eq!(fan.beams_around(0.0), Some([89, 90, 91]));
        assert_eq!(fan.beams_around(-std::f64::consts::FRAC_PI_2), None);
        assert_eq!(fan.beams_around(std::f64::consts::PI), None);
    }

    #[test]
    fn exact_ranges_in_a_box_room() {
        let world = World::new(4.0, 2.0, vec![]).unwrap();
        let mut l = Lidar::new(exact(), 1).unwrap();
        let s = l.scan(&world, Pose::new(1.0, 1.0, 0.0), 0.0);
        assert!((s.ranges[0] - 3.0).abs() < 1e-6);
        assert!((s.ranges[90] - 1.0).abs() < 1e-6);
        assert!((s.ranges[180] - 1.0).abs() < 1e-6);
        // At 45° the top wall, 1 m up, is √2 m along the beam.
        assert!((s.ranges[45] - 2f32.sqrt()).abs() < 1e-5);
        // Every valid return is a point on a wall.
        for p in s.points() {
            assert!(world.wall_distance(p[0], p[1]).abs() < 1e-6, "{p:?}");
        }
    }

    #[test]
    fn too_near_and_too_far_follow_rep_117() {
        let world = World::new(
            20.0,
            20.0,
            vec![Obstacle::cylinder([1.1, 1.0], 0.05).unwrap()],
        )
        .unwrap();
        let mut l = Lidar::new(exact(), 1).unwrap();
        let s = l.scan(&world, Pose::new(1.0, 1.0, 0.0), 0.0);
        assert_eq!(s.ranges[0], f32::NEG_INFINITY); // 5 cm away, under range_min
        let s = l.scan(&world, Pose::new(10.0, 10.0, 0.0), 0.0);
        assert!(s.ranges.iter().all(|r| *r == f32::INFINITY)); // 10 m to every wall
    }

    #[test]
    fn noise_is_seeded_and_of_the_size_asked() {
        let world = World::new(4.0, 4.0, vec![]).unwrap();
        let cfg = LidarConfig {
            dropout: 0.0,
            ..LidarConfig::LDS_01
        };
        let a = Lidar::new(cfg, 3)
            .unwrap()
            .scan(&world, Pose::new(2.0, 2.0, 0.0), 0.0);
        let b = Lidar::new(cfg, 3)
            .unwrap()
            .scan(&world, Pose::new(2.0, 2.0, 0.0), 0.0);
        assert_eq!(a, b);
        let exact = Lidar::new(exact(), 3)
            .unwrap()
            .scan(&world, Pose::new(2.0, 2.0, 0.0), 0.0);
        let errs: Vec<f64> = a
            .ranges
            .iter()
            .zip(&exact.ranges)
            .map(|(n, e)| f64::from(n - e) / (0.05 / 3.0 * f64::from(*e)))
            .collect();
        let var = errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64;
        assert!((0.7..1.3).contains(&var), "normalised variance {var}");
    }

    #[test]
    fn dropouts_come_at_the_rate_asked() {
        let world = World::new(4.0, 4.0, vec![]).unwrap();
        let cfg = LidarConfig {
            dropout: 0.2,
            beams: 10_000,
            angle_increment: 1e-3,
            ..exact()
        };
        let s = Lidar::new(cfg, 9)
            .unwrap()
            .scan(&world, Pose::new(2.0, 2.0, 0.0), 0.0);
        let lost = s.ranges.iter().filter(|r| r.is_nan()).count();
        assert!((1700..2300).contains(&lost), "{lost}");
    }

    #[test]
    fn bad_settings_are_named() {
        for (cfg, field) in [
            (
                LidarConfig {
                    beams: 0,
                    ..LidarConfig::LDS_01
                },
                "beams",
            ),
            (
                LidarConfig {
                    range_max: 0.1,
                    ..LidarConfig::LDS_01
                },
                "range_max",
            ),
            (
                LidarConfig {
                    dropout: 2.0,
                    ..LidarConfig::LDS_01
                },
                "dropout",
            ),
            (
                LidarConfig {
                    angle_increment: f64::NAN,
                    ..LidarConfig::LDS_01
                },
                "angle_increment",
            ),
            (
                LidarConfig {
                    rate_hz: 0.0,
                    ..LidarConfig::LDS_01
                },
                "rate_hz",
            ),
        ] {
            assert_eq!(Lidar::new(cfg, 1).unwrap_err().field, field);
        }
    }
}
