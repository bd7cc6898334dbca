//! Contact with people is judged at every instant by who moves towards whom, not by how
//! the touch began: a robot that drives on into a person it already touches (or starts
//! inside) has collided, and a run that did so is never a success.
use geometry::Walker;
use onboard::MonitorConfig;
use planning::{Algorithm, Config, Pose, Problem, Robot, World};
use sim::{SimConfig, simulate};

const ROBOT: Robot = Robot::TURTLEBOT3_WAFFLE;

/// A plan east across an empty room, 1 m to 6 m along y = 5.
fn eastward() -> (World, model::Path, Pose) {
    let world = World::new(10.0, 10.0, Vec::new()).unwrap();
    let (start, goal) = (Pose::new(1.0, 5.0, 0.0), Pose::new(6.0, 5.0, 0.0));
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    let config = Config::for_algorithm(&ROBOT, Algorithm::Lattice);
    let plan = planning::plan(&problem, Algorithm::Lattice, &config, 1).unwrap();
    (world, plan.path, goal)
}

fn drive(person: Walker, monitor: bool) -> sim::Run {
    let (world, path, goal) = eastward();
    let truth = world.with_walkers(vec![person]);
    let mut config = SimConfig::KINEMATIC;
    if monitor {
        config.monitor = Some(MonitorConfig::LDS_01);
    }
    let controller = planning::controller_for(Algorithm::Lattice);
    simulate(&truth, &ROBOT, &path, goal, &controller, &config, 1)
}

#[test]
fn driving_on_into_a_person_the_robot_starts_against_is_a_collision() {
    // Standing 0.3 m ahead of the start: the footprints overlap from the first instant.
    let person = Walker::new(0.25, 0.0, vec![[1.3, 5.0]]).unwrap();
    let run = drive(person, false);
    let w = run.summary.walkers.unwrap();
    assert!(run.summary.collided, "drove into the person: {w:?}");
    assert_eq!(w.hit_while_moving, 1);
    assert!(run.summary.first_contact_time.is_some());
}

#[test]
fn a_start_inside_a_person_is_never_a_success() {
    for monitor in [false, true] {
        // A 2 m person over the whole start.
        let person = Walker::new(2.0, 0.0, vec![[1.0, 5.0]]).unwrap();
        let run = drive(person, monitor);
        assert!(
            !run.summary.reached || run.summary.collided,
            "monitor {monitor}: reached without a collision from inside a person"
        );
    }
}

#[test]
fn a_person_who_steps_against_the_standing_robot_is_driven_into_if_it_drives_on() {
    // Walks at the robot's front as it sets off (touching 0.06 s in, the robot still
    // slower than 5 cm/s: the person's doing), then on through it: the robot, speeding up
    // into them, has collided.
    let person = Walker::new(0.25, 0.5, vec![[1.5, 5.0], [0.6, 5.0]]).unwrap();
    let run = drive(person, false);
    let w = run.summary.walkers.unwrap();
    assert!(run.summary.collided, "{w:?}");
    assert!(w.hit_while_stopped >= 1 && w.hit_while_moving == 1, "{w:?}");
}

#[test]
fn a_person_walking_into_the_robots_back_is_not_its_doing() {
    // Comes up behind at 1 m/s, bumps the robot as it pulls away, and walks back.
    let person = Walker::new(0.25, 1.0, vec![[-0.5, 5.0], [0.9, 5.0]]).unwrap();
    let run = drive(person, false);
    let w = run.summary.walkers.unwrap();
    assert!(run.summary.reached && !run.summary.collided, "{w:?}");
    assert_eq!((w.hit_while_stopped, w.hit_while_moving), (1, 0));
}

#[test]
fn touching_at_the_start_is_a_collision_at_once() {
    // Just behind the start, already touching: the run began in contact.
    let person = Walker::new(0.25, 0.0, vec![[0.6, 5.0]]).unwrap();
    let run = drive(person, false);
    assert!(run.summary.collided);
    assert_eq!(run.summary.first_contact_time, Some(0.0));
}
