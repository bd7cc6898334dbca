//! The pilot on a body that is not `sim`: a hand-written unicycle whose wheels answer a
//! command with a first-order lag, whose odometry drifts by a fixed scale error, and whose
//! lidar scans a world holding a box the map does not show. The pilot, with diffbot's
//! navigator, must reach the goal round the box without touching it.

use geometry::Obstacle;
use lidar::{Lidar, LidarConfig};
use model::{Command, Pose, Robot, integrate};
use navigation::{NavConfig, Replanner};
use onboard::{Activity, Odometry, Pilot, PilotConfig};
use planning::{Algorithm, Config, Problem, World};

/// A differential-drive body: truth, lagging wheels, odometry 1 % short on distance.
struct Body {
    truth: Pose,
    twist: Command,
    odometry: Pose,
}

impl Body {
    /// `dt` seconds on `command`, the wheels closing 60 % of the gap each period.
    fn drive(&mut self, command: Command, dt: f64) {
        self.twist = Command::new(
            self.twist.v + 0.6 * (command.v - self.twist.v),
            self.twist.omega + 0.6 * (command.omega - self.twist.omega),
        );
        self.truth = integrate(self.truth, self.twist, dt);
        let believed = Command::new(0.99 * self.twist.v, self.twist.omega);
        self.odometry = integrate(self.odometry, believed, dt);
    }
}

/// How a drive round a box the map lacks, with the navigator set as `nav`, went.
struct RoundTheBox {
    done: bool,
    replanned: bool,
    /// Least distance of the truth from the box's edge (m).
    closest: f64,
    body: Body,
    reached: bool,
    pilot: onboard::PilotReport,
    navigator: navigation::NavReport,
}

fn drive_round_the_box(nav: NavConfig) -> RoundTheBox {
    let known = World::new(9.0, 5.0, vec![]).unwrap();
    let hidden = Obstacle::rectangle([4.5, 2.5], [0.6, 0.6], 0.0).unwrap();
    let truth = known.with_obstacles(vec![hidden.clone()]);
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let (start, goal) = (Pose::new(1.0, 2.5, 0.0), Pose::new(8.0, 2.5, 0.0));
    let algorithm = Algorithm::Lattice;
    let problem = Problem::new(&known, robot, start, goal).unwrap();
    let config = Config::for_algorithm(&robot, algorithm);
    let plan = planning::plan(&problem, algorithm, &config, 1).unwrap();
    let mut navigator = Replanner::new(&known, robot, goal, nav, plan.path.duration(), 1);
    let (rate, lidar_rate) = (20.0, 5.0);
    let pilot_config = PilotConfig {
        rate_hz: rate,
        reaction: 2.0 / rate,
        ..PilotConfig::DEFAULT
    };
    let controller = planning::controller_for(algorithm);
    let mut pilot = Pilot::new(
        robot,
        controller,
        plan.path.clone(),
        goal,
        pilot_config,
        Some(Box::new(&mut navigator)),
    )
    .unwrap();
    let lidar_config = LidarConfig {
        rate_hz: lidar_rate,
        ..LidarConfig::LDS_01
    };
    let mut lidar = Lidar::new(lidar_config, 7).unwrap();
    let mut body = Body {
        truth: start,
        twist: Command::ZERO,
        odometry: start,
    };
    let dt = 1.0 / rate;
    let (mut replanned, mut closest, mut done) = (false, f64::INFINITY, false);
    for k in 0..20_000 {
        let t = f64::from(k) * dt;
        if k % (rate / lidar_rate) as i32 == 0 {
            let scan = lidar.scan(&truth, body.truth, t);
            pilot.scan(&scan, body.odometry);
        }
        let tick = pilot.tick(Odometry {
            t,
            pose: body.odometry,
            twist: body.twist,
        });
        replanned |= tick.activity == Activity::Replanned;
        closest = closest.min(hidden.signed_distance(body.truth.x, body.truth.y));
        if tick.done {
            done = true;
            break;
        }
        body.drive(tick.command, dt);
    }
    // Odometry 1 % short drifts: the pilot stops where it believes the goal is, so the
    // truth is judged with the drift allowed for.
    let reached = pilot.reached(body.odometry);
    let pilot = pilot.finish();
    RoundTheBox {
        done,
        replanned,
        closest,
        body,
        reached,
        pilot,
        navigator: navigator.report().clone(),
    }
}

#[test]
fn a_hand_written_body_reaches_the_goal_round_a_box_the_map_lacks() {
    let run = drive_round_the_box(NavConfig::default());
    let radius = Robot::TURTLEBOT3_WAFFLE.footprint_radius;
    assert!(run.done, "the mission never ended");
    assert!(
        run.replanned,
        "the box the map lacks was never planned round"
    );
    assert!(
        run.closest > radius,
        "the footprint touched the box: {} m from its edge",
        run.closest
    );
    assert!(
        run.reached,
        "stopped at {:?} by odometry",
        run.body.odometry
    );
    let report = &run.pilot;
    assert!(
        report.fault.is_none() && report.gave_up.is_none(),
        "{report:?}"
    );
    let goal = Pose::new(8.0, 2.5, 0.0);
    assert!(
        run.body.truth.distance(&goal) < 0.15,
        "truth {:?} is far from the goal",
        run.body.truth
    );
    assert!(!run.navigator.replans.is_empty());
}

/// A live loop's bound on a replan's wall time holds for the whole replan: with none
/// left, every replan gives up at once (and the robot stays off the box), where without
/// one the first replan finds the way.
#[test]
fn a_replan_past_its_wall_time_bound_finds_nothing_and_the_robot_stays_clear() {
    let run = drive_round_the_box(NavConfig {
        replan_time_limit: Some(std::time::Duration::ZERO),
        ..NavConfig::default()
    });
    assert!(
        run.navigator.replans.is_empty(),
        "{:?}",
        run.navigator.replans
    );
    assert!(run.navigator.failed_replans > 0);
    assert!(!run.reached);
    assert!(
        run.closest > Robot::TURTLEBOT3_WAFFLE.footprint_radius,
        "{}",
        run.closest
    );
}

/// A navigator that gives a path at its first scan and holds at every one after.
struct FollowThenHold {
    path: model::Path,
    calls: usize,
}

impl navigation::Navigator for FollowThenHold {
    fn decide(&mut self, _: &navigation::Sensing<'_>) -> navigation::Decision {
        self.calls += 1;
        if self.calls == 1 {
            navigation::Decision::Follow(self.path.clone())
        } else {
            navigation::Decision::Hold
        }
    }
}

#[test]
fn a_scan_says_whether_it_took_a_path_and_the_next_tick_reports_it_once() {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(2.0, 1.0, 0.0));
    let path = model::Path::new(vec![
        model::PathSample {
            t: 0.0,
            pose: start,
            command: Command::new(0.2, 0.0),
        },
        model::PathSample {
            t: 5.0,
            pose: goal,
            command: Command::ZERO,
        },
    ])
    .unwrap();
    let mut nav = FollowThenHold {
        path: path.clone(),
        calls: 0,
    };
    let config = PilotConfig {
        reaction: 0.1,
        ..PilotConfig::DEFAULT
    };
    let controller = planning::controller_for(Algorithm::Lattice);
    let mut pilot = Pilot::new(
        robot,
        controller,
        path,
        goal,
        config,
        Some(Box::new(&mut nav)),
    )
    .unwrap();
    let world = World::new(4.0, 2.0, vec![]).unwrap();
    let mut lidar = Lidar::new(LidarConfig::LDS_01, 1).unwrap();
    // Two scans before a tick, as a lidar faster than the control rate gives them.
    assert!(pilot.scan(&lidar.scan(&world, start, 0.0), start));
    assert!(
        !pilot.scan(&lidar.scan(&world, start, 0.01), start),
        "a hold is no new path"
    );
    let odometry = Odometry {
        t: 0.02,
        pose: start,
        twist: Command::ZERO,
    };
    assert_eq!(pilot.tick(odometry).activity, Activity::Replanned);
    let odometry = Odometry {
        t: 0.07,
        pose: start,
        twist: Command::ZERO,
    };
    assert_eq!(pilot.tick(odometry).activity, Activity::Stopped);
}
