//! Far from the goal a blocked path is mended with a detour: a plan back to the old path
//! past what blocks it, the rest of the old path kept. The mended path is one trajectory
//! the unicycle drives, it ends where the old one did, and the robot gets there.

use navigation::NavConfig;
use planning::{Algorithm, Config, Obstacle, Pose, Problem, Robot, World};

#[test]
fn a_box_in_a_long_hall_is_passed_by_a_detour_that_rejoins_the_path() {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let known = World::new(30.0, 4.0, vec![]).unwrap();
    let (start, goal) = (Pose::new(1.0, 2.0, 0.0), Pose::new(29.0, 2.0, 0.0));
    let algorithm = Algorithm::Lattice;
    let problem = Problem::new(&known, robot, start, goal).unwrap();
    let config = Config::for_algorithm(&robot, algorithm);
    let plan = planning::plan(&problem, algorithm, &config, 1).unwrap();
    let hidden = Obstacle::rectangle([8.0, 2.0], [0.4, 1.2], 0.0).unwrap();
    let truth = known.with_more_obstacles([hidden.clone()]);
    let trip = sim::Trip {
        world: &truth,
        robot,
        path: &plan.path,
        goal,
        controller: planning::controller_for(algorithm),
    };
    let (run, report) = mission::navigate(
        &trip,
        &known,
        &sim::SimConfig::KINEMATIC,
        NavConfig::default(),
        1,
    );
    assert!(run.summary.reached, "{:?}", run.summary);
    assert!(!run.summary.collided);
    let detours: Vec<_> = report.replans.iter().filter(|r| r.rejoined).collect();
    assert!(!detours.is_empty(), "{:?}", report.replans);
    for (replan, path) in report.replans.iter().zip(&report.paths) {
        // The unicycle carries every sample to the next.
        for w in path.samples().windows(2) {
            let end = model::integrate(w[0].pose, w[0].command, w[1].t - w[0].t);
            assert!(end.distance(&w[1].pose) < 1e-6, "{replan:?}");
        }
        let last = path.samples().last().unwrap().pose;
        assert!(last.distance(&goal) < 1e-6, "{replan:?} ends at {last:?}");
    }
    // Earlier paths were planned round the part of the box seen so far; the last one,
    // driven to the end, keeps off all of it.
    let last = report.paths.last().unwrap();
    assert!(
        truth
            .path_contact(last, 0.0, robot.footprint_radius)
            .is_none()
    );
    assert!(mission::clearance_to(&[hidden], &run.rows, robot.footprint_radius) > 0.05);
}
