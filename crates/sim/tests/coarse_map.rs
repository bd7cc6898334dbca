//! On a coarse map the simulator judges contact by the exact distance to the blocked
//! squares, not by the planners' lower bound, which between lattice points runs up to
//! 0.7 of a cell short: a robot driving a tenth of a metre clear of a wall has not
//! touched it.
use geometry::{Cell, GridObstacles, OccupancyGrid, World};
use model::{Command, Path, PathSample, Pose, Robot};
use sim::{SimConfig, simulate};

const ROBOT: Robot = Robot::TURTLEBOT3_WAFFLE;

/// A 12 m × 6 m map of `s` m cells whose bottom metre is a wall.
fn walled(s: f64) -> World {
    let (cols, rows) = ((12.0 / s).round() as usize, (6.0 / s).round() as usize);
    let wall_rows = (1.0 / s).round() as usize;
    let mut cells = vec![Cell::Free; cols * rows];
    cells[..cols * wall_rows].fill(Cell::Occupied);
    let grid = OccupancyGrid::new(cols, rows, s, [0.0, 0.0], cells).unwrap();
    World::on_map(GridObstacles::new(grid, false), Vec::new())
}

/// East along y, from x = 1 m to 9 m at 0.2 m/s.
fn eastward(y: f64) -> Path {
    let v = 0.2;
    let sample = |t: f64, x: f64, v: f64| PathSample {
        t,
        pose: Pose::new(x, y, 0.0),
        command: Command::new(v, 0.0),
    };
    Path::new(vec![sample(0.0, 1.0, v), sample(8.0 / v, 9.0, 0.0)]).unwrap()
}

#[test]
fn a_drive_nine_centimetres_from_a_coarse_wall_touches_nothing() {
    let world = walled(1.0);
    let clear = 0.09;
    let y = 1.0 + ROBOT.footprint_radius + clear;
    let path = eastward(y);
    // Between lattice points the bound puts the rim inside the wall.
    let bound = (0..=800)
        .map(|k| world.clearance(1.0 + 0.01 * f64::from(k), y, ROBOT.footprint_radius))
        .fold(f64::INFINITY, f64::min);
    assert!(bound < 0.0, "{bound}");
    let controller = planning::controller_for(planning::Algorithm::Lattice);
    for (name, config) in [
        ("ideal", SimConfig::IDEAL),
        ("kinematic", SimConfig::KINEMATIC),
        ("dynamic", SimConfig::DYNAMIC),
    ] {
        let run = simulate(&world, &ROBOT, &path, path.end(), &controller, &config, 1);
        let s = &run.summary;
        assert!(
            !s.collided && s.first_contact_time.is_none(),
            "{name}: {s:?}"
        );
        assert!(s.reached, "{name}: {s:?}");
        println!("{name}: min_clearance {}", s.min_clearance);
        // The logged clearance is the true one: the rim runs 9 cm above the wall.
        assert!((s.min_clearance - clear).abs() < 0.01, "{name}: {s:?}");
    }
    // The ideal loop rides the line exactly.
    let ideal = simulate(
        &world,
        &ROBOT,
        &path,
        path.end(),
        &controller,
        &SimConfig::IDEAL,
        1,
    );
    assert!(
        (ideal.summary.min_clearance - clear).abs() < 1e-9,
        "{:?}",
        ideal.summary
    );
}
