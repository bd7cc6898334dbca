//! The collision monitor makes contact with anything the lidar sees impossible from the
//! robot's own motion: random obstacles the planner was not told of, dropped on its path,
//! on both backends, never touched.
use onboard::MonitorConfig;
use planning::{Algorithm, Config, Obstacle, Pose, Problem, Robot, World};
use proptest::prelude::*;
use sim::{SimConfig, simulate};

const ROBOT: Robot = Robot::TURTLEBOT3_WAFFLE;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn hidden_obstacles_on_the_path_are_never_touched(
        along in 0.2f64..0.8, side in -0.15f64..0.15, radius in 0.1f64..0.5, box_not_cylinder in any::<bool>(),
        dynamic in any::<bool>(), seed in 1u64..50,
    ) {
        let known = geometry::layouts::seed1();
        let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
        let problem = Problem::new(&known, ROBOT, start, goal).unwrap();
        let plan = planning::plan(&problem, Algorithm::Rrt, &Config::for_algorithm(&ROBOT, Algorithm::Rrt), seed).unwrap();
        // Drop the obstacle on the path, a little to one side, well clear of both ends.
        let s = plan.path.samples();
        let p = s[((s.len() - 1) as f64 * along) as usize].pose;
        let c = [p.x - side * p.theta.sin(), p.y + side * p.theta.cos()];
        let hidden = if box_not_cylinder {
            Obstacle::rectangle(c, [2.0 * radius, radius], p.theta + 1.0).unwrap()
        } else {
            Obstacle::cylinder(c, radius).unwrap()
        };
        let mut all = known.obstacles().to_vec();
        all.push(hidden);
        let truth = World::new(10.0, 10.0, all).unwrap();
        prop_assume!(truth.clearance(start.x, start.y, ROBOT.footprint_radius + 0.6) > 0.0);
        prop_assume!(truth.clearance(goal.x, goal.y, ROBOT.footprint_radius + 0.6) > 0.0);
        let mut config = if dynamic { SimConfig::DYNAMIC } else { SimConfig::KINEMATIC };
        config.monitor = Some(MonitorConfig::LDS_01);
        let controller = planning::controller_for(Algorithm::Rrt);
        let run = simulate(&truth, &ROBOT, &plan.path, goal, &controller, &config, seed);
        prop_assert!(!run.summary.collided, "touched at {:?}", run.summary.first_contact_time);
        prop_assert!(run.summary.min_clearance > 0.0);
        let report = run.summary.monitor.unwrap();
        prop_assert!(report.stops + report.slowed > 0, "the monitor never acted");
    }
}

#[test]
fn with_nothing_hidden_the_monitor_lets_the_run_be() {
    let world = geometry::layouts::seed2();
    let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    let plan = planning::plan(
        &problem,
        Algorithm::Rrt,
        &Config::for_algorithm(&ROBOT, Algorithm::Rrt),
        1,
    )
    .unwrap();
    let controller = planning::controller_for(Algorithm::Rrt);
    let plain = simulate(
        &world,
        &ROBOT,
        &plan.path,
        goal,
        &controller,
        &SimConfig::KINEMATIC,
        1,
    );
    let mut config = SimConfig::KINEMATIC;
    config.monitor = Some(MonitorConfig::LDS_01);
    let watched = simulate(&world, &ROBOT, &plan.path, goal, &controller, &config, 1);
    assert!(watched.summary.reached);
    assert_eq!(watched.summary.monitor.unwrap().stops, 0);
    assert_eq!(watched.rows.len(), plain.rows.len());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    /// People standing on or beside the path, wherever it goes: with the monitor the robot
    /// never touches one.
    #[test]
    fn the_robot_never_drives_into_a_standing_person(
        along in 0.15f64..0.85, side in -0.3f64..0.3, dynamic in any::<bool>(), seed in 1u64..50,
    ) {
        let known = geometry::layouts::seed2();
        let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
        let problem = Problem::new(&known, ROBOT, start, goal).unwrap();
        let plan = planning::plan(&problem, Algorithm::Rrt, &Config::for_algorithm(&ROBOT, Algorithm::Rrt), seed).unwrap();
        let s = plan.path.samples();
        let p = s[((s.len() - 1) as f64 * along) as usize].pose;
        let at = [p.x - side * p.theta.sin(), p.y + side * p.theta.cos()];
        prop_assume!((at[0] - goal.x).hypot(at[1] - goal.y) > 1.0);
        let person = geometry::Walker::new(0.25, 0.0, vec![at]).unwrap();
        let run = watched(&known, person, &plan.path, goal, dynamic, seed);
        let w = run.summary.walkers.unwrap();
        prop_assert_eq!(w.hit_while_moving + w.hit_while_stopped, 0, "touched; min gap {}", w.min_clearance);
        prop_assert!(w.min_clearance > 0.0);
        prop_assert!(!run.summary.collided);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// A person crossing the path at up to 0.5 m/s, at any place and angle: the robot
    /// never drives into them. They may walk into a robot that has stopped for them,
    /// which is theirs to avoid.
    #[test]
    fn the_robot_never_drives_into_a_walking_person(
        along in 0.2f64..0.8, angle in -0.6f64..0.6, reach in 1.0f64..3.0, speed in 0.1f64..0.5,
        seed1 in any::<bool>(), dynamic in any::<bool>(), seed in 1u64..50,
    ) {
        let known = if seed1 { geometry::layouts::seed1() } else { geometry::layouts::seed2() };
        let run = crossed(&known, [along, angle, reach, speed], dynamic, seed);
        let w = run.summary.walkers.unwrap();
        prop_assert_eq!(w.hit_while_moving, 0, "drove into the walker; min gap {}", w.min_clearance);
        prop_assert!(!run.summary.collided);
    }
}

/// rrt's path of `seed` from (1, 1) to (9, 9) in `known`, driven under the monitor while
/// a person of radius 0.25 walks across it: through the point `along` (0 to 1) of the
/// path, `angle` off square, out to `reach` metres each way at `speed`.
fn crossed(
    known: &World,
    [along, angle, reach, speed]: [f64; 4],
    dynamic: bool,
    seed: u64,
) -> sim::Run {
    let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
    let problem = Problem::new(known, ROBOT, start, goal).unwrap();
    let config = Config::for_algorithm(&ROBOT, Algorithm::Rrt);
    let plan = planning::plan(&problem, Algorithm::Rrt, &config, seed).unwrap();
    let s = plan.path.samples();
    let p = s[((s.len() - 1) as f64 * along) as usize].pose;
    let across = p.theta + std::f64::consts::FRAC_PI_2 + angle;
    let person = geometry::Walker::across([p.x, p.y], across, reach, 0.25, speed).unwrap();
    watched(known, person, &plan.path, goal, dynamic, seed)
}

/// `path` driven under the LDS-01 monitor in `known` with `person` walking in it.
fn watched(
    known: &World,
    person: geometry::Walker,
    path: &model::Path,
    goal: Pose,
    dynamic: bool,
    seed: u64,
) -> sim::Run {
    let truth = known.clone().with_walkers(vec![person]);
    let mut config = if dynamic {
        SimConfig::DYNAMIC
    } else {
        SimConfig::KINEMATIC
    };
    config.monitor = Some(MonitorConfig::LDS_01);
    let controller = planning::controller_for(Algorithm::Rrt);
    simulate(&truth, &ROBOT, path, goal, &controller, &config, seed)
}

/// The case the property test above found on 2026-12-21: a person at 0.49 m/s crossing
/// seed-2's rrt path 0.19 rad off square comes at the robot almost along the lidar's
/// rays, 0.1 m nearer each scan. The monitor took them for a standing body and the robot
/// ended 28 cm inside them, until a point 0.04 m (not 0.08) nearer than the previous
/// scan saw counted as new.
#[test]
fn a_fast_walker_coming_along_the_rays_is_not_driven_into() {
    let (along, angle, reach, speed, seed) = (
        0.5435761512807652,
        -0.1922205833563746,
        1.3613091050783284,
        0.4879370972494213,
        8,
    );
    let run = crossed(
        &geometry::layouts::seed2(),
        [along, angle, reach, speed],
        false,
        seed,
    );
    let w = run.summary.walkers.unwrap();
    assert_eq!(w.hit_while_moving, 0, "min gap {}", w.min_clearance);
}
