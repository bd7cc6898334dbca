//! Random episodes on the seed layouts, both backends, with and without a person
//! crossing: the robot never causes a collision, and an episode it does not finish ends
//! with a reason.

use benchmark::episodes::{self, Setup};
use navigation::NavConfig;
use planning::{Algorithm, Config, Pose, Problem, Robot, World};

fn setup(known: World, backend: sim::SimConfig, walkers: usize) -> Setup {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
    let config = Config::for_algorithm(&robot, Algorithm::Rrt);
    let problem = Problem::new(&known, robot, start, goal).unwrap();
    let plan = planning::plan(&problem, Algorithm::Rrt, &config, 1).unwrap();
    Setup {
        known,
        robot,
        start,
        goal,
        path: plan.path,
        controller: planning::controller_for(Algorithm::Rrt),
        sim: backend,
        nav: NavConfig::default(),
        walkers,
        localization: None,
    }
}

#[test]
fn the_robot_never_causes_a_collision_and_says_why_it_stops_short() {
    let cases = [
        (geometry::layouts::seed1(), sim::SimConfig::KINEMATIC, 0),
        (geometry::layouts::seed2(), sim::SimConfig::DYNAMIC, 0),
        (geometry::layouts::seed1(), sim::SimConfig::KINEMATIC, 1),
    ];
    let mut reached = 0;
    for (known, backend, walkers) in cases {
        let setup = setup(known, backend, walkers);
        for i in 0..6 {
            let e = episodes::run(&setup, i);
            assert!(!e.collided, "episode {i}: {e:?}");
            assert!(e.obstacles >= 1, "episode {i}: {e:?}");
            assert!(e.min_clearance_unknown > 0.0, "episode {i}: {e:?}");
            if e.reached {
                reached += 1;
            } else {
                assert!(!e.reason.is_empty(), "episode {i}: {e:?}");
            }
        }
    }
    assert!(reached >= 16, "{reached} of 18 reached");
}

#[test]
fn episodes_are_reproducible() {
    let setup = setup(geometry::layouts::seed2(), sim::SimConfig::KINEMATIC, 1);
    let strip = |mut e: episodes::Episode| {
        e.planning_ms.clear();
        e
    };
    assert_eq!(
        strip(episodes::run(&setup, 3)),
        strip(episodes::run(&setup, 3))
    );
}
