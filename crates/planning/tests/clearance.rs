//! Clearance-aware planning: with a clearance cost the planners that price it keep down the
//! middle of a hall they would otherwise hug, and the smoother never makes a path
//! costlier; without one, the planners are the shortest-path planners they were.
use planning::{
    Algorithm, ClearanceCost, Config, Obstacle, Pose, Problem, Robot, World, plan, smooth,
};

const ROBOT: Robot = Robot::TURTLEBOT3_WAFFLE;

/// A 12 m × 2.4 m hall, and a path along its lower side: start and goal 0.5 m from the
/// bottom wall, facing along it.
fn hall() -> (World, Pose, Pose) {
    let world = World::new(12.0, 2.4, vec![]).unwrap();
    (world, Pose::new(1.0, 0.5, 0.0), Pose::new(11.0, 0.5, 0.0))
}

/// The path's least and greatest y between x = 4 and x = 8.
fn middle_band(path: &planning::Path) -> (f64, f64) {
    path.samples()
        .iter()
        .filter(|s| (4.0..=8.0).contains(&s.pose.x))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.pose.y), hi.max(s.pose.y))
        })
}

#[test]
fn priced_planners_drive_down_the_middle_of_a_hall() {
    let (world, start, goal) = hall();
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    for algorithm in [Algorithm::Lattice, Algorithm::RrtStar] {
        let shortest = Config::for_algorithm(&ROBOT, algorithm);
        let mut priced = shortest;
        priced.set_clearance(ClearanceCost::DEFAULT);
        let off = plan(&problem, algorithm, &shortest, 1).unwrap();
        let on = plan(&problem, algorithm, &priced, 1).unwrap();
        let (lo, hi) = middle_band(&on.path);
        // The middle is y = 1.2; the disk of 0.3 m keeps 0.9 m there.
        assert!(lo > 0.85 && hi < 1.55, "{algorithm:?}: y in [{lo}, {hi}]");
        let (_, off_hi) = middle_band(&off.path);
        assert!(
            off_hi < 0.75,
            "{algorithm:?} without the cost: up to y = {off_hi}"
        );
        // Down the middle and back costs a little length, not a detour.
        assert!(on.path.length() < 1.1 * off.path.length());
    }
}

#[test]
fn more_weight_keeps_nearer_the_middle() {
    let (world, start, goal) = hall();
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    let mut last = f64::INFINITY;
    for weight in [0.0, 0.5, 2.0, 6.0] {
        let mut c = Config::for_algorithm(&ROBOT, Algorithm::Lattice);
        c.set_clearance(ClearanceCost {
            weight,
            ..ClearanceCost::DEFAULT
        });
        let out = plan(&problem, Algorithm::Lattice, &c, 1).unwrap();
        let (lo, hi) = middle_band(&out.path);
        let off = (lo - 1.2).abs().max((hi - 1.2).abs());
        // To within half of the lattice's 25 cm cells.
        assert!(
            off <= last + 0.125,
            "weight {weight}: {off} m off the middle after {last}"
        );
        last = off;
    }
    assert!(
        last < 0.15,
        "the default weight leaves the path {last} m off the middle"
    );
}

/// A room of pillars for the smoother's property.
fn pillars() -> World {
    let obstacles = (0..4)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| {
            Obstacle::cylinder([1.8 + 1.6 * i as f64, 1.5 + 1.5 * j as f64], 0.35).unwrap()
        })
        .collect();
    World::new(8.0, 6.5, obstacles).unwrap()
}

#[test]
fn the_priced_smoother_never_makes_a_path_costlier_and_keeps_it_free() {
    let world = pillars();
    let (start, goal) = (Pose::new(0.6, 0.6, 0.0), Pose::new(7.4, 5.9, 1.0));
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    let cost = ClearanceCost::DEFAULT;
    let r = ROBOT.inflation;
    let rho = Config::for_algorithm(&ROBOT, Algorithm::Rrt).rho();
    let priced = |m: &[planning::Motion]| {
        planner_core::turning::time_cost(m, rho) + cost.extra(&world, r, start, m)
    };
    for seed in 1..=12 {
        let mut raw = Config::for_algorithm(&ROBOT, Algorithm::Rrt);
        raw.smooth = false;
        let out = plan(&problem, Algorithm::Rrt, &raw, seed).unwrap();
        let before = out.motions;
        let after =
            smooth::shortcut_priced(&world, r, raw.rho(), cost, start, &before, &mut || true)
                .unwrap();
        assert!(priced(&after) <= priced(&before) + 1e-9, "seed {seed}");
        assert!(
            world.motions_contact(start, &after, r).is_none(),
            "seed {seed}"
        );
        let end = model::drive(start, &after);
        assert!(end.distance(&goal) < 1e-6, "seed {seed}: ends at {end:?}");
    }
}

#[test]
fn a_bad_weight_is_refused_naming_its_field() {
    let (world, start, goal) = hall();
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    let mut c = Config::for_algorithm(&ROBOT, Algorithm::Lattice);
    c.set_clearance(ClearanceCost {
        weight: -1.0,
        ..ClearanceCost::DEFAULT
    });
    let err = plan(&problem, Algorithm::Lattice, &c, 1).unwrap_err();
    assert!(err.to_string().contains("clearance_weight"), "{err}");
}

#[test]
fn maps_price_clearance_by_default_and_rooms_do_not() {
    let (room, ..) = hall();
    assert_eq!(planning::default_clearance(&room), ClearanceCost::OFF);
    let grid =
        planning::OccupancyGrid::new(20, 20, 0.1, [0.0, 0.0], vec![planning::Cell::Free; 400])
            .unwrap();
    let map = World::on_map(planning::GridObstacles::new(grid, false), vec![]);
    assert_eq!(planning::default_clearance(&map), ClearanceCost::DEFAULT);
}
