//! The smoother across turns in place: a stop to turn on the way becomes a curve where
//! one is free and no slower; a turn the start's heading needs is kept where no curve
//! fits; the result is never costlier and ends where the path did.
use planner_core::turning::time_cost;
use planning::smooth::shortcut;
use planning::{Command, Motion, Obstacle, Pose, World};

const RADIUS: f64 = 0.3;
const RHO: f64 = 0.142_857;

fn turns(motions: &[Motion]) -> usize {
    motions.iter().filter(|m| m.command.v == 0.0).count()
}

#[test]
fn a_stop_to_turn_on_the_way_becomes_a_curve() {
    let room = World::new(10.0, 10.0, vec![]).unwrap();
    let start = Pose::new(1.0, 1.0, 0.0);
    // East 4 m, turn a quarter on the spot, north 4 m.
    let path = [
        Motion::new(Command::new(1.0, 0.0), 4.0),
        Motion::new(Command::new(0.0, 1.0), std::f64::consts::FRAC_PI_2),
        Motion::new(Command::new(1.0, 0.0), 4.0),
    ];
    let out = shortcut(&room, RADIUS, RHO, start, &path, &mut || true).unwrap();
    assert_eq!(turns(&out), 0, "{out:?}");
    assert!(time_cost(&out, RHO) < time_cost(&path, RHO));
    assert!(model::drive(start, &out).distance(&model::drive(start, &path)) < 1e-6);
    assert!(room.motions_contact(start, &out, RADIUS).is_none());
}

#[test]
fn a_turn_the_start_needs_stays_where_no_curve_fits() {
    // A corridor 0.7 m wide: a disk of 0.3 m cannot swing round, only turn on the spot.
    let walls = vec![
        Obstacle::rectangle([5.0, 0.325], [10.0, 0.65], 0.0).unwrap(),
        Obstacle::rectangle([5.0, 1.675], [10.0, 0.65], 0.0).unwrap(),
    ];
    let hall = World::new(10.0, 2.0, walls).unwrap();
    let start = Pose::new(2.0, 1.0, std::f64::consts::PI);
    let path = [
        Motion::new(Command::new(0.0, 1.0), std::f64::consts::PI),
        Motion::new(Command::new(1.0, 0.0), 5.0),
    ];
    let out = shortcut(&hall, RADIUS, RHO, start, &path, &mut || true).unwrap();
    assert_eq!(turns(&out), 1, "{out:?}");
    assert!(time_cost(&out, RHO) <= time_cost(&path, RHO) + 1e-9);
    assert!(model::drive(start, &out).distance(&model::drive(start, &path)) < 1e-6);
    assert!(hall.motions_contact(start, &out, RADIUS).is_none());
}
