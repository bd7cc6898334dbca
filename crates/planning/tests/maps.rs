//! Every planner on random occupancy-grid maps, checked against brute force: each path's
//! inflated disk, driven exactly, keeps off every blocked cell *square*; every path is at
//! least the lower bound; a goal walled off is refused by the connectivity check at once.
use model::integrate;
use planning::{
    Algorithm, Cell, Config, GridObstacles, OccupancyGrid, PlanError, Pose, Problem, Robot, World,
    lower_bound, pairs, plan,
};
use proptest::prelude::*;

const ROBOT: Robot = Robot::TURTLEBOT3_WAFFLE;
const RES: f64 = 0.1;

/// A 7 m × 6 m map at 10 cm with `boxes` blocks of occupied cells and one of unknown
/// cells, from `seed`'s numbers.
fn map(boxes: &[(usize, usize, usize, usize)], unknown: (usize, usize)) -> OccupancyGrid {
    let (cols, rows) = (70, 60);
    let mut cells = vec![Cell::Free; cols * rows];
    for &(c, r, w, h) in boxes {
        for rr in r..(r + h).min(rows) {
            for cc in c..(c + w).min(cols) {
                cells[rr * cols + cc] = Cell::Occupied;
            }
        }
    }
    for rr in unknown.1..(unknown.1 + 5).min(rows) {
        for cc in unknown.0..(unknown.0 + 5).min(cols) {
            cells[rr * cols + cc] = Cell::Unknown;
        }
    }
    OccupancyGrid::new(cols, rows, RES, [-2.0, 1.0], cells).unwrap()
}

/// Exact distance from (x, y) to the nearest blocked square or the map's edge.
fn truth(world: &World, x: f64, y: f64) -> f64 {
    let m = world.map().unwrap();
    let g = m.grid();
    let mut best = world.wall_distance(x, y);
    let reach = 6;
    let (c0, r0) = (
        ((x - g.origin()[0]) / RES).floor() as i64,
        ((y - g.origin()[1]) / RES).floor() as i64,
    );
    for r in (r0 - reach).max(0)..(r0 + reach + 1).min(g.rows() as i64) {
        for c in (c0 - reach).max(0)..(c0 + reach + 1).min(g.cols() as i64) {
            if m.blocks(c as usize, r as usize) {
                let x0 = g.origin()[0] + c as f64 * RES;
                let y0 = g.origin()[1] + r as f64 * RES;
                let dx = (x0 - x).max(x - (x0 + RES)).max(0.0);
                let dy = (y0 - y).max(y - (y0 + RES)).max(0.0);
                best = best.min(dx.hypot(dy));
            }
        }
    }
    best
}

fn boxes() -> impl Strategy<Value = Vec<(usize, usize, usize, usize)>> {
    proptest::collection::vec((0usize..70, 0usize..60, 1usize..12, 1usize..12), 0..9)
}

/// Whether `out`'s path keeps every square off the inflated disk, driven exactly, and is
/// at least the lower bound.
fn check_path(
    world: &World,
    out: &planning::Plan,
    bound: Option<f64>,
    what: &str,
) -> Result<(), TestCaseError> {
    let length = out.path.length();
    if let Some(b) = bound {
        prop_assert!(length >= b - 1e-9, "{what}: {length} below the bound {b}");
    } else {
        prop_assert!(false, "{what} found a path where the bound says none");
    }
    for w in out.path.samples().windows(2) {
        let dt = w[1].t - w[0].t;
        let n = ((w[0].command.v.abs() * dt / 0.005).ceil() as usize).max(1);
        for k in 0..=n {
            let p = integrate(w[0].pose, w[0].command, dt * k as f64 / n as f64);
            let d = truth(world, p.x, p.y);
            prop_assert!(
                d >= ROBOT.inflation - 1e-9,
                "{what}: the disk at ({}, {}) overlaps a square by {}",
                p.x,
                p.y,
                ROBOT.inflation - d
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn paths_on_maps_keep_off_every_square(boxes in boxes(), unknown in (0usize..65, 0usize..55), seed in 0u64..1000) {
        let world = World::on_map(GridObstacles::new(map(&boxes, unknown), false), vec![]);
        let Ok(drawn) = pairs::draw(&world, ROBOT.inflation, 1, seed) else {
            return Ok(());
        };
        let pairs::Pair { start, goal } = drawn[0];
        let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
        let bound = lower_bound(&problem);
        let mut solved = Vec::new();
        for algorithm in [Algorithm::Rrt, Algorithm::RrtStar, Algorithm::Lattice, Algorithm::ReportRrt] {
            // Shortest paths, and what the map's clearance cost makes of them.
            let shortest = Config::for_algorithm(&ROBOT, algorithm);
            for (config, priced) in [(shortest, false), (shortest.for_world(&world), true)] {
                match plan(&problem, algorithm, &config, seed) {
                    Ok(out) => {
                        if !priced {
                            solved.push(algorithm);
                        }
                        check_path(&world, &out, bound, &format!("{algorithm:?} (priced: {priced})"))?;
                    }
                    Err(PlanError::NoPath { .. } | PlanError::Unreachable { .. }) => {}
                    Err(e) => prop_assert!(false, "{algorithm:?}: {e}"),
                }
            }
        }
        // Turning in place: what the lattice solves, the steered planners solve too.
        if solved.contains(&Algorithm::Lattice) {
            prop_assert!(solved.contains(&Algorithm::Rrt) && solved.contains(&Algorithm::RrtStar), "{solved:?}");
        }
    }
}

/// Every planner refuses at once, with `Unreachable`, to cross from x = −1 to x = 4 in
/// `world`.
fn refused_at_once(world: &World) {
    let problem = Problem::new(
        world,
        ROBOT,
        Pose::new(-1.0, 4.0, 0.0),
        Pose::new(4.0, 4.0, 0.0),
    )
    .unwrap();
    assert_eq!(lower_bound(&problem), None);
    for algorithm in Algorithm::ALL {
        let config = Config::for_algorithm(&ROBOT, algorithm);
        let started = std::time::Instant::now();
        let e = plan(&problem, algorithm, &config, 1).unwrap_err();
        assert!(
            matches!(e, PlanError::Unreachable { .. }),
            "{algorithm:?}: {e}"
        );
        assert!(started.elapsed().as_secs_f64() < 1.0);
    }
}

#[test]
fn a_walled_off_goal_is_refused_before_any_search() {
    // A wall of occupied cells across the map at x = 1.5 m.
    let wall: Vec<_> = (0..60).map(|r| (35, r, 1, 1)).collect();
    refused_at_once(&World::on_map(
        GridObstacles::new(map(&wall, (0, 0)), true),
        vec![],
    ));
}

#[test]
fn a_goal_walled_off_by_shapes_on_a_map_is_refused_too() {
    // A free map; a box across it at x = 1.5 m closes the goal off.
    let wall = planning::Obstacle::rectangle([1.5, 4.0], [0.2, 8.0], 0.0).unwrap();
    refused_at_once(&World::on_map(
        GridObstacles::new(map(&[], (0, 0)), true),
        vec![wall],
    ));
}

#[test]
fn a_start_facing_a_wall_turns_away_from_it() {
    // The case: 0.6 m from a wall (0.3 m inside C_free's edge), heading at it.
    let wall: Vec<_> = (0..60).map(|r| (40, r, 30, 1)).collect();
    let world = World::on_map(GridObstacles::new(map(&wall, (0, 0)), true), vec![]);
    let start = Pose::new(1.4, 3.0, 0.0);
    assert!((truth(&world, start.x, start.y) - 0.6).abs() < 1e-9);
    let problem = Problem::new(
        &world,
        ROBOT,
        start,
        Pose::new(-1.0, 2.0, std::f64::consts::PI),
    )
    .unwrap();
    for algorithm in [Algorithm::Rrt, Algorithm::RrtStar, Algorithm::Lattice] {
        let config = Config::for_algorithm(&ROBOT, algorithm);
        for seed in 1..=5 {
            assert!(
                plan(&problem, algorithm, &config, seed).is_ok(),
                "{algorithm:?} seed {seed}"
            );
        }
    }
}
