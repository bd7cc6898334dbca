//! A pilot whose localizer starts from nowhere, on a body that does what it is told, in
//! two small walled rooms: one that looks the same turned half round onto itself, where
//! it must turn in place and give up, and one with nothing like it, where it must set off
//! from where the robot is.

use geometry::{Cell, GridObstacles, OccupancyGrid, World};
use lidar::{Lidar, LidarConfig};
use localization::{Initial, LocalizationConfig, Localizer};
use model::{Command, Path, PathSample, Pose, Robot, integrate};
use onboard::{Activity, LOCALIZE_LIMIT, Odometry, Pilot, PilotConfig};

/// A 4 m × 3 m walled room of 5 cm cells with the boxes `[i, j, width, height]` (cells).
fn room(boxes: &[[usize; 4]]) -> World {
    let (n, m) = (80, 60);
    let wall = |i: usize, j: usize| i == 0 || j == 0 || i == n - 1 || j == m - 1;
    let inside = |i: usize, j: usize| {
        boxes
            .iter()
            .any(|&[a, b, w, h]| (a..a + w).contains(&i) && (b..b + h).contains(&j))
    };
    let cells = (0..n * m)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            if wall(i, j) || inside(i, j) {
                Cell::Occupied
            } else {
                Cell::Free
            }
        })
        .collect();
    let grid = OccupancyGrid::new(n, m, 0.05, [0.0, 0.0], cells).unwrap();
    World::on_map(GridObstacles::new(grid, false), vec![])
}

/// What the pilot did from `start` with a global start: each tick's activity, command
/// and estimate error, and the report.
struct Turned {
    ticks: Vec<(f64, Activity, Command, Option<f64>)>,
    report: onboard::PilotReport,
    truth: Pose,
}

fn turn_from_nowhere(world: &World, start: Pose) -> Turned {
    // A path that only holds: what matters is whether, and from where, it sets off.
    let hold = |t| PathSample {
        t,
        pose: start,
        command: Command::ZERO,
    };
    let path = Path::new(vec![hold(0.0), hold(1.0)]).unwrap();
    let lds = LidarConfig::LDS_01;
    let config = LocalizationConfig {
        global_particles: 10_000,
        ..LocalizationConfig::DEFAULT
    };
    let l = Localizer::new(world, &config, &lds, Initial::Global, 5).unwrap();
    let pilot_config = PilotConfig {
        reaction: 0.1,
        ..PilotConfig::DEFAULT
    };
    let controller = control::ControllerConfig::KANAYAMA;
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let mut pilot = Pilot::new(robot, controller, path, start, pilot_config, None)
        .unwrap()
        .with_localizer(l);
    let mut scanner = Lidar::new(lds, 5).unwrap();
    let (mut truth, mut twist, dt) = (start, Command::ZERO, 0.05);
    let mut ticks = Vec::new();
    for k in 0..1000 {
        let t = f64::from(k) * dt;
        if k % 4 == 0 {
            pilot.scan(&scanner.scan(world, truth, t), truth);
        }
        let tick = pilot.tick(Odometry {
            t,
            pose: truth,
            twist,
        });
        let error = tick.estimate.map(|e| e.distance(&truth));
        ticks.push((t, tick.activity, tick.command, error));
        if tick.done || tick.activity == Activity::Following {
            break;
        }
        (truth, twist) = (integrate(truth, tick.command, dt), tick.command);
    }
    Turned {
        ticks,
        report: pilot.finish(),
        truth,
    }
}

#[test]
fn in_a_room_that_looks_the_same_turned_round_it_turns_in_place_and_gives_up() {
    // Two boxes placed point-symmetrically about the room's centre.
    let world = room(&[[10, 10, 8, 4], [62, 46, 8, 4]]);
    let start = Pose::new(1.025, 2.025, 0.3);
    let run = turn_from_nowhere(&world, start);
    let (why, when) = run.report.gave_up.clone().expect("it gave up");
    // Until it gave up it only turned; then it held.
    let before: Vec<_> = run.ticks.iter().filter(|&&(t, ..)| t < when).collect();
    let turning = |&&(_, a, c, _): &&(f64, Activity, Command, Option<f64>)| {
        a == Activity::Recovering && c.v == 0.0
    };
    assert!(before.iter().all(turning), "it only turned");
    assert!(before.iter().any(|&&(_, _, c, _)| c.omega > 0.3));
    assert!(why.contains("not localized"), "{why}");
    assert!(
        when > LOCALIZE_LIMIT && when < LOCALIZE_LIMIT + 1.0,
        "{when}"
    );
    assert!(run.truth.distance(&start) < 1e-9);
}

#[test]
fn in_a_room_with_nothing_like_it_it_sets_off_from_where_it_is() {
    let world = room(&[[10, 10, 8, 4], [40, 30, 4, 20], [60, 8, 12, 3]]);
    let start = Pose::new(1.025, 2.025, 0.3);
    let run = turn_from_nowhere(&world, start);
    assert!(run.report.gave_up.is_none(), "{:?}", run.report);
    let &(t, activity, _, error) = run.ticks.last().unwrap();
    assert_eq!(activity, Activity::Following, "at {t} s");
    assert!(error.is_some_and(|e| e < 0.1), "{error:?}");
    // It turned to the path's heading first.
    assert!(model::wrap_angle(run.truth.theta - start.theta).abs() < 0.06);
}
