//! Global localization and the kidnapped robot on Nav2's depot, the filter fed by a
//! simulated LDS-01 and odometry 1 % long while the robot drives planned paths between
//! seeded random poses. CI runs a few global starts; the sweeps behind the figures in
//! docs/localization.md are ignored:
//! `cargo test --release -p localization --test global -- --ignored --nocapture`
//! (`SEEDS=0..20` for part of one).
use std::sync::Arc;

use geometry::{GridObstacles, World};
use lidar::{Lidar, LidarConfig};
use localization::{
    Confidence, Initial, LikelihoodField, LocalizationConfig, Localizer, SensorModel,
};
use model::{Command, Path, Pose, Robot, integrate};
use planning::{Algorithm, Config, Problem};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The error under which the estimate counts as found (m).
const FOUND: f64 = 0.1;

fn depot() -> World {
    map("depot.yaml")
}

/// The TurtleBot3 arena: nine pillars in a lattice inside a symmetric hexagon.
fn arena() -> World {
    map("turtlebot3_world.yaml")
}

fn map(name: &str) -> World {
    let yaml = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../maps")
        .join(name);
    World::on_map(
        GridObstacles::new(ros_map::load(&yaml).unwrap(), false),
        vec![],
    )
}

fn field(world: &World) -> Arc<LikelihoodField> {
    let model = SensorModel {
        range_max: LidarConfig::LDS_01.range_max,
        ..LocalizationConfig::DEFAULT.sensor
    };
    Arc::new(LikelihoodField::new(world, &model).unwrap())
}

/// A free pose, clear of the map by the inflation radius.
fn free_pose(world: &World, rng: &mut ChaCha8Rng) -> Pose {
    loop {
        let x = world.origin()[0] + rng.random::<f64>() * world.width();
        let y = world.origin()[1] + rng.random::<f64>() * world.height();
        let theta = std::f64::consts::PI * (2.0 * rng.random::<f64>() - 1.0);
        if world.clearance(x, y, Robot::TURTLEBOT3_WAFFLE.inflation) > 0.05 {
            return Pose::new(x, y, theta);
        }
    }
}

/// A planned path of at least `length` metres between random poses of episode `seed`.
fn route(world: &World, seed: u64, length: f64) -> Path {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let config = Config::for_algorithm(&robot, Algorithm::Rrt);
    loop {
        let (a, b) = (free_pose(world, &mut rng), free_pose(world, &mut rng));
        if a.distance(&b) < length {
            continue;
        }
        let Ok(problem) = Problem::new(world, robot, a, b) else {
            continue;
        };
        if let Ok(plan) = planning::plan(&problem, Algorithm::Rrt, &config, seed) {
            return plan.path;
        }
    }
}

/// What happened to the estimate along a drive.
struct Drive {
    /// Metres driven (and seconds) from the start, or from the kidnap, until the error
    /// stayed under [`FOUND`] to the end; none if it did not end there.
    found: Option<(f64, f64)>,
    /// Metres and seconds from the start, or from the kidnap, until the localizer was
    /// sure of a pose within [`FOUND`], never again sure of one more than 0.5 m off: the
    /// search ended, though where the lidar sees nothing the estimate may drift after.
    recovered: Option<(f64, f64)>,
    /// Whether the localizer said it was localized while more than 0.5 m off.
    confidently_wrong: bool,
    /// Seconds of it.
    wrong_for: f64,
    final_error: f64,
    /// Returns per scan in the ten seconds after the kidnap: how much there was to see.
    returns: f64,
    /// Seconds from the kidnap until the localizer first said it was not localized.
    doubted: Option<f64>,
}

/// Drives `path` exactly, the localizer fed every fifth of a second; at `kidnap` (s) the
/// robot is carried 3 m to a free pose while odometry knows nothing of it.
fn drive(world: &World, path: &Path, mut l: Localizer, seed: u64, kidnap: Option<f64>) -> Drive {
    let mut lidar = Lidar::new(LidarConfig::LDS_01, seed).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6b1d);
    let dt: f64 = 0.05;
    let samples = path.samples();
    let (mut truth, mut odom) = (path.start(), path.start());
    let (mut driven, mut since) = (0.0, (0.0, 0.0));
    let (mut found, mut wrong, mut error) = (None, false, f64::INFINITY);
    let mut recovered = None;
    let mut doubted = None;
    let mut wrong_for = 0.0;
    let (mut seen, mut scans) = (0usize, 0usize);
    let mut carried = kidnap.is_none();
    let mut k = 0usize;
    for (i, s) in samples.iter().enumerate() {
        let end = samples.get(i + 1).map_or(s.t, |n| n.t);
        let mut t = s.t;
        while t < end {
            let step = dt.min(end - t);
            if !carried && t >= kidnap.unwrap_or(f64::INFINITY) {
                carried = true;
                truth = carried_off(world, truth, &mut rng);
                (since, found, recovered) = ((driven, t), None, None);
            }
            if k.is_multiple_of(4) {
                let scan = lidar.scan(world, truth, t);
                if carried && t - since.1 < 10.0 && kidnap.is_some() {
                    seen += scan.ranges.iter().filter(|r| r.is_finite()).count();
                    scans += 1;
                }
                let updated = l.observe(odom, &scan);
                error = l.pose(odom).distance(&truth);
                if updated && trace() && carried {
                    let e = l.estimate().unwrap();
                    let h: Vec<String> = e
                        .hypotheses
                        .iter()
                        .map(|h| format!("{:.2}@{:.2}", h.weight, h.pose.distance(&truth)))
                        .collect();
                    if e.particles > 40_000 || std::env::var_os("TRACE_ALL").is_some() {
                        matches(l.field(), &scan, truth, l.pose(odom));
                    }
                    eprintln!(
                        "  t+{:.1} error {error:.2} {:?} particles {} {}",
                        t - since.1,
                        e.confidence,
                        e.particles,
                        h.join(" ")
                    );
                }
                let sure = l
                    .estimate()
                    .is_some_and(|e| e.confidence == Confidence::Localized);
                if !sure && carried && kidnap.is_some() && doubted.is_none() {
                    doubted = Some(t - since.1);
                }
                if sure && error > 0.5 && carried {
                    wrong = true;
                    wrong_for += 4.0 * dt;
                }
                recovered = match (recovered, sure, error) {
                    (_, true, e) if e > 0.5 => None,
                    (None, true, e) if e < FOUND && carried => {
                        Some((driven - since.0, t - since.1))
                    }
                    (r, _, _) => r,
                };
                found = match (found, error < FOUND) {
                    (None, true) => Some((driven - since.0, t - since.1)),
                    (f, true) => f,
                    (_, false) => None,
                };
            }
            let c = s.command;
            let next = integrate(truth, c, step);
            driven += next.distance(&truth);
            truth = next;
            odom = integrate(odom, Command::new(c.v * 1.01, c.omega), step);
            t += step;
            k += 1;
        }
    }
    Drive {
        returns: seen as f64 / scans.max(1) as f64,
        found,
        recovered,
        confidently_wrong: wrong,
        wrong_for,
        final_error: error,
        doubted,
    }
}

/// Prints what the scan matcher finds near `estimate` for `scan`, against `truth`.
fn matches(field: &LikelihoodField, scan: &lidar::Scan, truth: Pose, estimate: Pose) {
    let (mut beams, mut misses) = (Vec::new(), Vec::new());
    let lds = LidarConfig::LDS_01;
    localization::scan_points(scan, &lds, 60, &mut beams, &mut misses);
    let near = field.free_cells_near([estimate.x, estimate.y], localization::LOST_RADIUS);
    let search = localization::MatchSearch {
        max_matches: 8,
        margin: 30.0,
        separation: [0.5, 0.5],
    };
    let found = localization::best_matches(field, &beams, &misses, &near, &search);
    let at: f32 = beams
        .iter()
        .map(|&[bx, by]| {
            let (s, c) = truth.theta.sin_cos();
            field.score_at(truth.x + c * bx - s * by, truth.y + s * bx + c * by)
        })
        .sum();
    let list: Vec<String> = found
        .iter()
        .map(|m| format!("{:.1}@{:.2}", m.score, m.pose.distance(&truth)))
        .collect();
    eprintln!(
        "    matches ({} beams, truth {at:.1}, truth {:.2} from the estimate): {}",
        beams.len(),
        truth.distance(&estimate),
        list.join(" ")
    );
}

/// Whether to print each update after a kidnap (`TRACE=1`).
fn trace() -> bool {
    std::env::var_os("TRACE").is_some()
}

/// A free pose 3 m from `from`, facing anywhere.
fn carried_off(world: &World, from: Pose, rng: &mut ChaCha8Rng) -> Pose {
    loop {
        let a = std::f64::consts::TAU * rng.random::<f64>();
        let p = Pose::new(
            from.x + 3.0 * a.cos(),
            from.y + 3.0 * a.sin(),
            from.theta + 2.0 * a,
        );
        if world.contains(p.x, p.y) && world.clearance(p.x, p.y, 0.3) > 0.05 {
            return p;
        }
    }
}

fn global(world: &World, field: &Arc<LikelihoodField>, seed: u64, length: f64) -> Drive {
    let path = route(world, seed, length);
    let l = Localizer::on_field(
        field.clone(),
        &LocalizationConfig::DEFAULT,
        &LidarConfig::LDS_01,
        Initial::Global,
        seed,
    )
    .unwrap();
    drive(world, &path, l, seed, None)
}

fn kidnapped(world: &World, field: &Arc<LikelihoodField>, seed: u64) -> Drive {
    let path = route(world, seed, 15.0);
    let initial = Initial::Pose {
        pose: path.start(),
        std: [0.05, 0.05, 0.05],
    };
    let l = Localizer::on_field(
        field.clone(),
        &LocalizationConfig::DEFAULT,
        &LidarConfig::LDS_01,
        initial,
        seed,
    )
    .unwrap();
    let at = 0.4 * path.duration();
    drive(world, &path, l, seed, Some(at))
}

fn sweep(
    name: &str,
    seeds: std::ops::Range<u64>,
    run: impl Fn(u64) -> Drive,
    within: impl Fn(&Drive) -> bool,
) -> f64 {
    let mut ok = 0;
    let n = seeds.end - seeds.start;
    for seed in seeds {
        let d = run(seed);
        let good = within(&d);
        ok += usize::from(good);
        eprintln!(
            "{name} seed {seed}: found after {:?}, recovered after {:?} (m, s), final error {:.3} m, confidently wrong {} ({:.1} s) returns {:.0}, doubted after {:?} s{}",
            d.found,
            d.recovered,
            d.final_error,
            d.confidently_wrong,
            d.wrong_for,
            d.returns,
            d.doubted,
            if good { "" } else { "  MISS" }
        );
    }
    let share = ok as f64 / n as f64;
    eprintln!("{name}: {ok}/{n}");
    share
}

/// Seeds 0..100, or `SEEDS=a..b` from the environment for a part of the sweep.
fn hundred() -> std::ops::Range<u64> {
    let part = std::env::var("SEEDS").ok().and_then(|v| {
        let (a, b) = v.split_once("..")?;
        Some(a.parse().ok()?..b.parse().ok()?)
    });
    part.unwrap_or(0..100)
}

#[test]
fn from_nowhere_the_depot_ends_near_the_truth_and_never_with_false_confidence() {
    let world = depot();
    let f = field(&world);
    let share = sweep(
        "global",
        0..3,
        |s| global(&world, &f, s, 15.0),
        |d| d.final_error < 0.2 && !d.confidently_wrong,
    );
    assert_eq!(share, 1.0);
}

#[test]
#[ignore = "a hundred drives: run in release"]
fn from_nowhere_the_depot_is_found_within_ten_metres_in_95_of_100() {
    let world = depot();
    let f = field(&world);
    let share = sweep(
        "global",
        hundred(),
        |s| global(&world, &f, s, 15.0),
        |d| d.found.is_some_and(|(m, _)| m <= 10.0),
    );
    assert!(share >= 0.95, "{share}");
}

/// Ten of the hundred, for CI: before the scan matcher 4 of them were found again within
/// ten seconds, with it 7.
#[test]
fn a_kidnapped_robot_is_mostly_found_again_within_ten_seconds() {
    let world = depot();
    let f = field(&world);
    let share = sweep(
        "kidnap",
        0..10,
        |s| kidnapped(&world, &f, s),
        |d| d.recovered.is_some_and(|(_, s)| s <= 10.0),
    );
    assert!(share >= 0.6, "{share}");
}

#[test]
#[ignore = "a hundred drives: run in release"]
fn a_kidnapped_robot_is_found_again_within_ten_seconds_in_90_of_100() {
    let world = depot();
    let f = field(&world);
    let share = sweep(
        "kidnap",
        hundred(),
        |s| kidnapped(&world, &f, s),
        |d| d.recovered.is_some_and(|(_, s)| s <= 10.0),
    );
    assert!(share >= 0.9, "{share}");
}

#[test]
#[ignore = "fifty drives: run in release"]
fn from_nowhere_the_symmetric_arena_is_never_confidently_wrong() {
    let world = arena();
    let f = field(&world);
    let share = sweep(
        "arena",
        0..50,
        |s| global(&world, &f, s, 2.5),
        |d| !d.confidently_wrong,
    );
    assert_eq!(share, 1.0);
}
