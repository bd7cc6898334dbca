//! A robot that does not know where it starts (`global = true`): it turns in place until
//! the localizer is sure, then sets off on the path; where one place does not tell it,
//! it drives to look, guarded by its collision monitor, and once sure comes back along
//! its track to the path's start; it gives up rather than drive the path from a guess.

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
                assert!(when < onboard::EXPLORE_TIME + 1.0, "{when}");
                assert!(!r.reached);
                // It drove to look, within the distance it may.
                let looked = run
                    .rows
                    .windows(2)
                    .map(|w| w[1].pose.distance(&w[0].pose))
                    .sum::<f64>();
                assert!(looked <= onboard::EXPLORE_LIMIT + 0.1, "{looked}");
            }
        }
    }
}

/// What a global start from a random free pose came to.
#[derive(Debug, Clone)]
struct Start {
    /// The estimate's error when the pilot set off on its path (m); none if it gave up.
    error: Option<f64>,
    /// Metres driven before it set off or gave up.
    looked: f64,
    /// The least clearance of the robot's footprint over the whole run (m).
    clearance: f64,
    /// How far from the path's start it ended, once it set off and came back (m).
    home: Option<f64>,
    /// The watchdog stopped it after it set off.
    fault: bool,
    /// Why it gave up, if it did.
    why: Option<String>,
}

/// A random free pose of `world`, clear of it by the robot's inflation (episode `seed`).
fn random_start(world: &geometry::World, seed: u64) -> model::Pose {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let inflation = model::Robot::TURTLEBOT3_WAFFLE.inflation;
    loop {
        let x = world.origin()[0] + rng.random::<f64>() * world.width();
        let y = world.origin()[1] + rng.random::<f64>() * world.height();
        let theta = std::f64::consts::PI * (2.0 * rng.random::<f64>() - 1.0);
        if world.clearance(x, y, inflation) > 0.05 {
            return model::Pose::new(x, y, theta);
        }
    }
}

/// A pilot at `start` localizing from nowhere (drawing from `seed`), with the LDS-01
/// monitor or without one, on a path that only holds there.
fn pilot_from_nowhere(
    world: &geometry::World,
    start: model::Pose,
    seed: u64,
    monitor: bool,
) -> onboard::Pilot<'static> {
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
        monitor: monitor.then_some(onboard::MonitorConfig::LDS_01),
        ..onboard::PilotConfig::DEFAULT
    };
    let robot = model::Robot::TURTLEBOT3_WAFFLE;
    let controller = control::ControllerConfig::KANAYAMA;
    onboard::Pilot::new(robot, controller, path, start, pilot_config, None)
        .unwrap()
        .with_localizer(l)
}

/// With `TRACE` set, every fifth tick after setting off (for finding out why a start
/// ended where it did).
fn trace_tick(k: usize, t: f64, truth: model::Pose, tick: &onboard::Tick) {
    if std::env::var_os("TRACE").is_none() || !k.is_multiple_of(5) {
        return;
    }
    let estimate = tick.estimate.map(|e| (e.x, e.y, e.theta));
    let c = tick.command;
    eprintln!(
        "t {t:.2} truth {:.3} {:.3} {:.3} est {estimate:?} cmd {:.3} {:.3} phase {:?} ref {:?} act {:?}",
        truth.x, truth.y, truth.theta, c.v, c.omega, tick.phase, tick.reference, tick.activity
    );
}

/// From a random free pose of the depot (episode `seed`), the pilot with a global start,
/// on a body that does what it is told, with the collision monitor (so it drives to look
/// when turning does not tell it) or without (so it only turns). The path only holds at
/// the start: after setting off it is a way back to where it started.
fn global_start(world: &geometry::World, seed: u64, monitor: bool) -> Start {
    let start = random_start(world, seed);
    let mut pilot = pilot_from_nowhere(world, start, seed, monitor);
    let footprint = model::Robot::TURTLEBOT3_WAFFLE.footprint_radius;
    let mut scanner = lidar::Lidar::new(lidar::LidarConfig::LDS_01, seed).unwrap();
    let (mut truth, mut twist, dt) = (start, model::Command::ZERO, 0.05);
    let mut lag = std::collections::VecDeque::from([model::Command::ZERO; 2]);
    let mut outcome = Start {
        error: None,
        looked: 0.0,
        clearance: f64::INFINITY,
        home: None,
        fault: false,
        why: None,
    };
    for k in 0..8000 {
        let t = k as f64 * dt;
        if k % 4 == 0 {
            pilot.scan(&scanner.scan(world, truth, t), truth);
        }
        let tick = pilot.tick(onboard::Odometry {
            t,
            pose: truth,
            twist,
        });
        if tick.activity == Activity::Following && outcome.error.is_none() {
            outcome.error = tick.estimate.map(|e| e.distance(&truth));
            if !monitor {
                return outcome;
            }
        }
        if outcome.error.is_some() {
            trace_tick(k, t, truth, &tick);
        }
        if tick.done {
            break;
        }
        // The body acts on each command `reaction` (two periods) after it is sent.
        lag.push_back(tick.command);
        let acted = lag.pop_front().unwrap_or(model::Command::ZERO);
        let next = model::integrate(truth, acted, dt);
        if outcome.error.is_none() {
            outcome.looked += next.distance(&truth);
        }
        (truth, twist) = (next, acted);
        let clear = world.exact_clearance(truth.x, truth.y, footprint);
        outcome.clearance = outcome.clearance.min(clear);
    }
    if std::env::var_os("TRACE_END").is_some()
        && let Some(l) = pilot.localizer()
        && let Some(e) = l.estimate()
    {
        eprintln!(
            "  end: estimate {:.2} m off, {:?}",
            e.pose.distance(&truth),
            l.uniqueness(onboard::TOLD_APART)
        );
    }
    let report = pilot.finish();
    if std::env::var_os("TRACE").is_some() {
        eprintln!("{report:?}");
    }
    outcome.fault = report.fault.is_some();
    outcome.home = outcome
        .error
        .filter(|_| !outcome.fault)
        .map(|_| truth.distance(&start));
    outcome.why = report.gave_up.map(|(why, _)| why);
    outcome
}

/// The episodes `SEEDS=a..b` names, or `default`.
fn seeds(default: std::ops::Range<u64>) -> std::ops::Range<u64> {
    std::env::var("SEEDS")
        .ok()
        .and_then(|v| {
            let (a, b) = v.split_once("..")?;
            Some(a.parse().ok()?..b.parse().ok()?)
        })
        .unwrap_or(default)
}

fn depot() -> geometry::World {
    let yaml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/depot.yaml");
    let map = geometry::GridObstacles::new(ros_map::load(&yaml).unwrap(), false);
    geometry::World::on_map(map, vec![])
}

#[test]
fn from_nowhere_where_a_turn_does_not_tell_it_drives_to_look_and_comes_back() {
    // Start 13 of the sweep below: a whole turn leaves the filter unsure, a few metres
    // of driving tell it.
    let s = global_start(&depot(), 13, true);
    let error = s.error.expect("it set off");
    assert!(error < 0.1, "{s:?}");
    assert!(
        s.looked > 0.5 && s.looked <= onboard::EXPLORE_LIMIT,
        "{s:?}"
    );
    assert!(!s.fault && s.clearance > 0.1, "{s:?}");
    assert!(s.home.is_some_and(|h| h < 0.1), "{s:?}");
}

/// The rule the pilot sets off by, turning in place only (no monitor), on starts its
/// constants were not chosen on (those were episodes 0–99 of the same draw): `SEEDS=a..b`
/// for others.
#[test]
#[ignore = "a hundred global starts: run in release"]
fn from_nowhere_the_pilot_never_sets_off_from_a_wrong_place_on_the_depot() {
    let world = depot();
    let seeds = seeds(100..200);
    let (mut right, mut wrong, n) = (0, 0, seeds.end - seeds.start);
    for seed in seeds {
        let error = global_start(&world, seed, false).error;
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

/// With the collision monitor the pilot drives to look where turning does not tell it:
/// never from a wrong place, never into anything, and back where it started.
#[test]
#[ignore = "a hundred global starts driving to look: run in release"]
fn from_nowhere_the_pilot_drives_to_look_and_comes_back_on_the_depot() {
    let world = depot();
    let seeds = seeds(100..200);
    let n = seeds.end - seeds.start;
    let (mut right, mut wrong, mut within, mut faults) = (0, 0, 0, 0);
    let mut homes = Vec::new();
    let mut least = f64::INFINITY;
    for seed in seeds {
        let s = global_start(&world, seed, true);
        eprintln!(
            "start {seed}: set off {:?} m off after driving {:.1} m, ended {:?} m from the start, least clearance {:.3} m; {}",
            s.error,
            s.looked,
            s.home,
            s.clearance,
            s.why.as_deref().unwrap_or("")
        );
        let good = s.error.is_some_and(|e| e < 0.5);
        right += usize::from(good);
        wrong += usize::from(s.error.is_some_and(|e| e >= 0.5));
        within += usize::from(good && s.looked <= onboard::EXPLORE_LIMIT);
        faults += usize::from(good && s.fault);
        least = least.min(s.clearance);
        // Back where it started, to what its estimate and the goal's tolerance allow.
        if let Some(home) = s.home.filter(|_| good) {
            assert!(home < 0.5, "start {seed} ended {home} m from its start");
            homes.push(home);
        }
    }
    homes.sort_by(f64::total_cmp);
    eprintln!(
        "set off from the right place in {right} of {n} ({within} within {} m of driving), from a wrong one in {wrong}; least clearance {least:.3} m; {faults} stopped by the watchdog after; back at the start {} times, median {:.3} m off, worst {:.3}",
        onboard::EXPLORE_LIMIT,
        homes.len(),
        homes.get(homes.len() / 2).copied().unwrap_or(f64::NAN),
        homes.last().copied().unwrap_or(f64::NAN),
    );
    assert_eq!(wrong, 0);
    assert!(least > 0.0, "{least}");
}
