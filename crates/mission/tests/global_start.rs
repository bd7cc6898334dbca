//! A robot that does not know where it starts (`global = true`): it turns in place until
//! the localizer is sure, then sets off on the path; where one place does not tell it,
//! it gives up where it stands rather than drive the path from a guess.

use std::path::Path;

use onboard::Activity;
use scenario::Scenario;

/// A scenario file on the map `yaml` (in `maps/`) from `start` to `goal`, localizing
/// from nowhere.
fn scenario(dir: &Path, yaml: &str, start: [f64; 3], goal: [f64; 3]) -> Scenario {
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps");
    let text = format!(
        r#"
name = "global-start"
[map]
yaml = "{maps}/{yaml}"
[robot]
preset = "turtlebot3-waffle"
inflation = 0.3
[start]
x = {}
y = {}
theta = {}
[goal]
x = {}
y = {}
theta = {}
[sim]
monitor = true
[localization]
global = true
"#,
        start[0],
        start[1],
        start[2],
        goal[0],
        goal[1],
        goal[2],
        maps = maps.display(),
    );
    let file = dir.join(format!("{yaml}.toml"));
    std::fs::write(&file, text).unwrap();
    Scenario::load(&file).unwrap()
}

/// The time of the first row at which the robot follows the path, if it ever does.
fn set_off(rows: &[sim::Row]) -> Option<f64> {
    rows.iter()
        .find(|r| r.activity == Activity::Following)
        .map(|r| r.t)
}

/// How far the truth strayed from `from` over `rows` (m).
fn strayed(rows: &[sim::Row], from: model::Pose) -> f64 {
    rows.iter()
        .map(|r| r.pose.distance(&from))
        .fold(0.0, f64::max)
}

#[test]
fn from_nowhere_in_the_depot_it_turns_until_sure_then_drives_the_path() {
    let dir = tempfile::tempdir().unwrap();
    // The east end of the depot, where one scan tells the place from every other (the
    // loading bay does not: a look-alike fits its scan within e¹ and the pilot gives up).
    let (start, goal) = ([28.33, 3.69, -1.52], [27.58, 2.32, 2.6]);
    let s = scenario(dir.path(), "depot.yaml", start, goal);
    let m = mission::run(&s, 1).unwrap();
    let run = &m.driven.run;
    let r = &run.summary;
    let l = r.localization.as_ref().expect("a map and a lidar");
    eprintln!(
        "reached {}, gave up {:?}, estimate final {:.3} m ({})",
        r.reached, r.gave_up, l.error_final, l.confidence
    );
    assert!(
        r.reached && r.gave_up.is_none() && r.fault.is_none(),
        "{r:?}"
    );
    assert!(!r.collided && r.min_clearance > 0.0, "{r:?}");
    let when = set_off(&run.rows).expect("it set off");
    eprintln!("set off at {when:.1} s");
    let (before, after): (Vec<_>, Vec<_>) = run.rows.iter().partition(|r| r.t < when);
    let first = run.rows[0].pose;
    // In place until then: turning only (the wheels' lag moves the centre by nothing).
    let before: Vec<_> = before.into_iter().cloned().collect();
    assert!(
        strayed(&before, first) < 0.01,
        "{}",
        strayed(&before, first)
    );
    let turned = before
        .iter()
        .map(|r| r.actual.omega.abs())
        .fold(0.0, f64::max);
    assert!(turned > 0.3, "it turned to localize: {turned}");
    // And it set off facing the path, from where the estimate says it is.
    let at = after[0];
    let estimate = at.estimate.expect("it localizes");
    assert!(
        estimate.distance(&at.pose) < 0.1,
        "{estimate:?} {:?}",
        at.pose
    );
    assert!(model::wrap_angle(at.pose.theta - start[2]).abs() < 0.15);
    assert!(l.error_final < 0.1, "{l:?}");
}

#[test]
fn from_nowhere_in_the_symmetric_arena_it_never_drives_the_path_from_a_wrong_guess() {
    let dir = tempfile::tempdir().unwrap();
    let (start, goal) = ([-2.0, -0.5, 0.0], [1.8, 1.0, 1.57]);
    let s = scenario(dir.path(), "turtlebot3_world.yaml", start, goal);
    for seed in 1..=2 {
        let m = mission::run(&s, seed).unwrap();
        let run = &m.driven.run;
        let r = &run.summary;
        eprintln!(
            "seed {seed}: reached {}, gave up {:?}",
            r.reached, r.gave_up
        );
        assert!(!r.collided && r.min_clearance > 0.0, "{r:?}");
        match set_off(&run.rows) {
            // It found itself: then from the truth.
            Some(when) => {
                let at = run.rows.iter().find(|r| r.t >= when).unwrap();
                let estimate = at.estimate.expect("it localizes");
                assert!(estimate.distance(&at.pose) < 0.1, "seed {seed}");
            }
            // It did not: it gave up where it stood, saying why.
            None => {
                let why = r.gave_up.as_deref().expect("it gave up");
                assert!(why.contains("not localized"), "{why}");
                let when = r.gave_up_time.unwrap();
                let limit = onboard::LOCALIZE_LIMIT;
                assert!(when > limit && when < limit + 1.0, "{when}");
                assert!(!r.reached);
                assert!(strayed(&run.rows, run.rows[0].pose) < 0.01);
            }
        }
    }
}

/// From a random free pose of the depot (episode `seed`), the pilot turning in place with
/// a global start, on a body that does what it is told: the estimate's error when it sets
/// off (none if it gave up).
fn set_off_error(world: &geometry::World, seed: u64) -> Option<f64> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let robot = model::Robot::TURTLEBOT3_WAFFLE;
    let start = loop {
        let x = world.origin()[0] + rng.random::<f64>() * world.width();
        let y = world.origin()[1] + rng.random::<f64>() * world.height();
        let theta = std::f64::consts::PI * (2.0 * rng.random::<f64>() - 1.0);
        if world.clearance(x, y, robot.inflation) > 0.05 {
            break model::Pose::new(x, y, theta);
        }
    };
    // A path that only holds: what matters is the moment the pilot sets off on it.
    let hold = |t| model::PathSample {
        t,
        pose: start,
        command: model::Command::ZERO,
    };
    let path = model::Path::new(vec![hold(0.0), hold(1.0)]).unwrap();
    let lds = lidar::LidarConfig::LDS_01;
    let config = localization::LocalizationConfig::DEFAULT;
    let global = localization::Initial::Global;
    let l = localization::Localizer::new(world, &config, &lds, global, seed).unwrap();
    let pilot_config = onboard::PilotConfig {
        reaction: 0.1,
        ..onboard::PilotConfig::DEFAULT
    };
    let controller = control::ControllerConfig::KANAYAMA;
    let mut pilot = onboard::Pilot::new(robot, controller, path, start, pilot_config, None)
        .unwrap()
        .with_localizer(l);
    let mut scanner = lidar::Lidar::new(lds, seed).unwrap();
    let (mut truth, mut twist, dt) = (start, model::Command::ZERO, 0.05);
    for k in 0..800 {
        let t = f64::from(k) * dt;
        if k % 4 == 0 {
            pilot.scan(&scanner.scan(world, truth, t), truth);
        }
        let tick = pilot.tick(onboard::Odometry {
            t,
            pose: truth,
            twist,
        });
        if tick.activity == Activity::Following {
            return tick.estimate.map(|e| e.distance(&truth));
        }
        if tick.done {
            return None;
        }
        (truth, twist) = (model::integrate(truth, tick.command, dt), tick.command);
    }
    None
}

/// The rule the pilot sets off by, on starts its constants were not chosen on (those were
/// episodes 0–99 of the same draw): `SEEDS=a..b` for others.
#[test]
#[ignore = "a hundred global starts: run in release"]
fn from_nowhere_the_pilot_never_sets_off_from_a_wrong_place_on_the_depot() {
    let yaml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/depot.yaml");
    let map = geometry::GridObstacles::new(ros_map::load(&yaml).unwrap(), false);
    let world = geometry::World::on_map(map, vec![]);
    let seeds = std::env::var("SEEDS")
        .ok()
        .and_then(|v| {
            let (a, b) = v.split_once("..")?;
            Some(a.parse().ok()?..b.parse().ok()?)
        })
        .unwrap_or(100..200);
    let (mut right, mut wrong, n) = (0, 0, seeds.end - seeds.start);
    for seed in seeds {
        let error = set_off_error(&world, seed);
        eprintln!("start {seed}: set off with the estimate {error:?} m off");
        right += usize::from(error.is_some_and(|e| e < 0.5));
        wrong += usize::from(error.is_some_and(|e| e >= 0.5));
    }
    eprintln!("set off from the right place in {right} of {n}, from a wrong one in {wrong}");
    assert_eq!(wrong, 0);
    // And it does set off where one place tells it (38 and 42 of the hundreds measured):
    // a pilot that never did would never be wrong.
    assert!(right * 10 >= 3 * n as usize, "{right}");
}
