//! Invariants of every planned path, over many seeds and both seed layouts (contract §3), plus
//! randomly generated rooms.
use geometry::layouts::{seed1, seed2};
use model::{integrate, wrap_angle};
use planning::{Algorithm, Config, Obstacle, Plan, PlanError, Pose, Problem, Robot, World, plan};
use proptest::prelude::*;

const ROBOT: Robot = Robot::TURTLEBOT3_WAFFLE;
const START: Pose = Pose::new(1.0, 1.0, 0.0);
const GOAL: Pose = Pose::new(9.0, 9.0, 0.0);

/// Checks a plan against the contract of contract §4 and §7 with checks independent of the
/// planner's own: dense sampling for clearance, re-integration for consistency.
fn check(world: &World, start: Pose, goal: Pose, out: &Plan, tolerance: f64, smoothed: bool) {
    let samples = out.path.samples();
    assert_eq!(samples[0].pose, start, "the path starts at the start pose");
    assert_eq!(samples[0].t, 0.0);
    assert!(
        out.path.end().distance(&goal) <= tolerance + 1e-9,
        "ends within the goal range"
    );
    for w in samples.windows(2) {
        let (a, b) = (w[0], w[1]);
        let dt = b.t - a.t;
        assert!(dt > 0.0);
        // Row k's command carries sample k to sample k + 1.
        let p = integrate(a.pose, a.command, dt);
        assert!(p.distance(&b.pose) < 1e-9 && wrap_angle(p.theta - b.pose.theta).abs() < 1e-9);
        // Drivable by the base (contract §2 diamond), forward only.
        assert!(ROBOT.is_drivable(a.command, 1e-12), "{:?}", a.command);
        assert!(a.command.v >= 0.0);
        // In C_free along the whole arc: exact check, and 2 mm sampling as a second opinion.
        assert!(
            world
                .first_contact(a.pose, a.command, dt, ROBOT.inflation)
                .is_none()
        );
        let n = ((a.command.v * dt / 0.002).ceil() as usize).max(1);
        for k in 0..=n {
            let q = integrate(a.pose, a.command, dt * k as f64 / n as f64);
            assert!(
                world.clearance(q.x, q.y, ROBOT.inflation) >= 0.0,
                "sample in C-obstacle at {q:?}"
            );
        }
    }
    // The path follows the tree: it visits the extracted nodes in order.
    let planned = &out.planned;
    assert_eq!(planned.path_nodes[0], 0);
    assert_eq!(*planned.path_nodes.last().unwrap(), planned.tree.len() - 1);
    for w in planned.path_nodes.windows(2) {
        assert_eq!(planned.tree[w[1]].parent, Some(w[0]));
    }
    let len_edges = planned.path_length();
    if smoothed {
        assert!(
            out.path.length() <= len_edges + 1e-6,
            "smoothing never lengthens: {} vs {len_edges}",
            out.path.length()
        );
    } else {
        assert!(
            (out.path.length() - len_edges).abs() < 1e-6,
            "{} vs {len_edges}",
            out.path.length()
        );
    }
}

#[test]
fn seed_layouts_over_many_seeds() {
    let config = Config::report(&ROBOT);
    for (name, world) in [("seed-1", seed1()), ("seed-2", seed2())] {
        let problem = Problem::new(&world, ROBOT, START, GOAL).unwrap();
        let mut found = 0;
        for seed in 1..=40u64 {
            match plan(&problem, Algorithm::ReportRrt, &config, seed) {
                Ok(out) => {
                    found += 1;
                    check(
                        &world,
                        START,
                        GOAL,
                        &out,
                        config.report.goal_tolerance,
                        false,
                    );
                }
                Err(PlanError::NoPath { .. }) => {}
                Err(e) => panic!("{name} seed {seed}: {e}"),
            }
        }
        // The report's planner is not complete in 10 000 iterations, but it is not rare.
        assert!(found >= 30, "{name}: only {found} of 40 seeds found a path");
    }
}

#[test]
fn same_seed_same_tree() {
    let world = seed2();
    let problem = Problem::new(&world, ROBOT, START, GOAL).unwrap();
    let config = Config::report(&ROBOT);
    let a = plan(&problem, Algorithm::ReportRrt, &config, 11).unwrap();
    let b = plan(&problem, Algorithm::ReportRrt, &config, 11).unwrap();
    assert_eq!(a.planned.tree, b.planned.tree);
    assert_eq!(a.path.to_csv(), b.path.to_csv());
    let c = plan(&problem, Algorithm::ReportRrt, &config, 12).unwrap();
    assert_ne!(a.planned.tree, c.planned.tree);
}

#[test]
fn the_seed_turn_is_slowed_to_the_wheel_limit() {
    let world = seed1();
    let problem = Problem::new(&world, ROBOT, START, GOAL).unwrap();
    let out = plan(&problem, Algorithm::ReportRrt, &Config::report(&ROBOT), 3).unwrap();
    assert!(
        !out.notes.is_empty(),
        "the report's turn needs ~0.52 m/s at the outer wheel"
    );
    for n in &out.notes {
        assert!((ROBOT.rim_speed(n.timed) - ROBOT.v_max).abs() < 1e-12);
        assert!((n.timed.v / n.timed.omega - n.planned.v / n.planned.omega).abs() < 1e-12);
    }
}

#[test]
fn walled_in_goal_reports_no_path() {
    // A ring of boxes around the goal: reachable by nothing.
    let walls = vec![
        Obstacle::rectangle([8.0, 6.5], [4.0, 0.4], 0.0).unwrap(),
        Obstacle::rectangle([6.5, 8.25], [0.4, 3.5], 0.0).unwrap(),
    ];
    let world = World::new(10.0, 10.0, walls).unwrap();
    let problem = Problem::new(&world, ROBOT, START, GOAL).unwrap();
    let mut config = Config::report(&ROBOT);
    config.set_max_iterations(3000);
    let err = plan(&problem, Algorithm::ReportRrt, &config, 1).unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::NoPath {
                iterations: 3000,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn bad_start_and_goal_are_named() {
    let world = seed1();
    let inside = Problem::new(&world, ROBOT, Pose::new(4.0, 4.6, 0.0), GOAL).unwrap_err();
    assert!(
        matches!(inside, PlanError::InCollision { which: "start", .. }),
        "{inside}"
    );
    assert!(inside.to_string().contains("obstacles[0]"));
    let wall = Problem::new(&world, ROBOT, START, Pose::new(9.9, 9.0, 0.0)).unwrap_err();
    assert!(matches!(wall, PlanError::InCollision { which: "goal", .. }));
    assert!(wall.to_string().contains("a wall"));
    let out = Problem::new(&world, ROBOT, START, Pose::new(11.0, 9.0, 0.0)).unwrap_err();
    assert!(matches!(out, PlanError::OutsideRoom { which: "goal", .. }));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Random rooms: sizes, obstacles, headings. Whatever the planner returns obeys the
    /// same contract.
    #[test]
    fn random_rooms(w in 4.0..14.0f64, h in 4.0..14.0f64, seed in 0u64..1000,
                    start_th in -3.1..3.1f64,
                    obstacles in proptest::collection::vec((0.1..0.9f64, 0.1..0.9f64, 0.1..0.8f64, 0u8..3, -1.5..1.5f64), 0..6)) {
        let obs: Vec<Obstacle> = obstacles.iter().map(|&(fx, fy, s, kind, yaw)| {
            let c = [fx * w, fy * h];
            match kind {
                0 => Obstacle::cylinder(c, s).unwrap(),
                1 => Obstacle::rectangle(c, [2.0 * s, s], yaw).unwrap(),
                _ => Obstacle::polygon(&[[c[0] - s, c[1] - s], [c[0] + s, c[1] - s], [c[0], c[1] + s]]).unwrap(),
            }
        }).collect();
        let world = World::new(w, h, obs).unwrap();
        let start = Pose::new(0.6, 0.6, start_th);
        let goal = Pose::new(w - 0.6, h - 0.6, 0.0);
        let Ok(problem) = Problem::new(&world, ROBOT, start, goal) else { return Ok(()); };
        let mut config = Config::report(&ROBOT);
        config.set_max_iterations(4000);
        if let Ok(out) = plan(&problem, Algorithm::ReportRrt, &config, seed) {
            check(&world, start, goal, &out, config.report.goal_tolerance, false);
        }
    }
}

#[test]
fn start_inside_the_goal_range_gives_a_path_that_holds_still() {
    let world = seed1();
    for goal in [START, Pose::new(1.05, 1.0, 1.0)] {
        let problem = Problem::new(&world, ROBOT, START, goal).unwrap();
        let out = plan(&problem, Algorithm::ReportRrt, &Config::report(&ROBOT), 1).unwrap();
        check(&world, START, goal, &out, 0.1, false);
        assert!(out.path.samples().len() >= 2);
        assert!(out.path.end().distance(&goal) < 1e-9);
    }
}

#[test]
fn steered_planners_always_succeed_and_end_on_the_goal_pose() {
    for algorithm in [Algorithm::Rrt, Algorithm::RrtStar] {
        for smooth in [false, true] {
            let mut config = Config {
                smooth,
                ..Config::report(&ROBOT)
            };
            config.steered.star_iterations = 300;
            for (name, world) in [("seed-1", seed1()), ("seed-2", seed2())] {
                let goal = Pose::new(9.0, 9.0, 2.0);
                let problem = Problem::new(&world, ROBOT, START, goal).unwrap();
                for seed in 1..=15u64 {
                    let out = plan(&problem, algorithm, &config, seed)
                        .unwrap_or_else(|e| panic!("{} {name} seed {seed}: {e}", algorithm.name()));
                    check(&world, START, goal, &out, 1e-9, smooth);
                    let end = out.path.end();
                    assert!(
                        wrap_angle(end.theta - goal.theta).abs() < 1e-9,
                        "goal heading reached exactly"
                    );
                }
            }
        }
    }
}

#[test]
fn smoothing_never_collides_nor_kinks_and_never_lengthens() {
    // Smooth the report's jagged paths: the hardest input, full of primitive corners.
    for (name, world) in [("seed-1", seed1()), ("seed-2", seed2())] {
        let problem = Problem::new(&world, ROBOT, START, GOAL).unwrap();
        for seed in 2..=12u64 {
            let raw = Config::report(&ROBOT);
            let Ok(a) = plan(&problem, Algorithm::ReportRrt, &raw, seed) else {
                continue;
            };
            let smoothed = Config {
                smooth: true,
                ..raw
            };
            let b = plan(&problem, Algorithm::ReportRrt, &smoothed, seed).unwrap();
            check(&world, START, GOAL, &b, raw.report.goal_tolerance, true);
            assert!(b.path.length() <= a.path.length() + 1e-9, "{name} {seed}");
            assert!(
                b.path.length() < 0.95 * a.path.length(),
                "{name} {seed}: {} vs {}",
                b.path.length(),
                a.path.length()
            );
            // Curvature never above 1/ρ: every moving row turns at most ω = v / ρ.
            for s in b.path.samples() {
                if s.command.v > 0.0 {
                    assert!(s.command.omega.abs() <= s.command.v / raw.rho() * (1.0 + 1e-9));
                }
            }
        }
    }
}

#[test]
fn lattice_is_deterministic_and_reaches_the_goal_pose() {
    for smooth in [false, true] {
        let config = Config {
            smooth,
            ..Config::report(&ROBOT)
        };
        for world in [seed1(), seed2()] {
            for goal in [Pose::new(9.0, 9.0, 0.0), Pose::new(8.5, 2.0, -2.5)] {
                let problem = Problem::new(&world, ROBOT, START, goal).unwrap();
                let a = plan(&problem, Algorithm::Lattice, &config, 1).unwrap();
                let b = plan(&problem, Algorithm::Lattice, &config, 99).unwrap();
                assert_eq!(a.path.to_csv(), b.path.to_csv(), "no randomness");
                check(&world, START, goal, &a, 1e-9, smooth);
                assert!(wrap_angle(a.path.end().theta - goal.theta).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn planners_stay_within_the_lower_bound_ratio() {
    // Every path is at least the point-robot lower bound; the optimizing planners are close.
    for world in [seed1(), seed2()] {
        let lb =
            planning::shortest_point_path(&world, ROBOT.inflation, [1.0, 1.0], [9.0, 9.0]).unwrap();
        let problem = Problem::new(&world, ROBOT, START, GOAL).unwrap();
        for algorithm in [Algorithm::Rrt, Algorithm::RrtStar, Algorithm::Lattice] {
            let mut config = Config {
                smooth: true,
                ..Config::report(&ROBOT)
            };
            config.steered.star_iterations = 600;
            let out = plan(&problem, algorithm, &config, 3).unwrap();
            let ratio = out.path.length() / lb;
            assert!(
                ratio >= 1.0 - 1e-9,
                "{}: below the lower bound: {ratio}",
                algorithm.name()
            );
            assert!(ratio < 1.15, "{}: {ratio}", algorithm.name());
        }
    }
}

#[test]
fn profiled_paths_start_and_end_at_rest_within_the_limits() {
    use planning::Profile;
    let world = seed1();
    let problem = Problem::new(&world, ROBOT, START, GOAL).unwrap();
    let profile = Profile::DEFAULT;
    for algorithm in [Algorithm::Rrt, Algorithm::Lattice] {
        let config = Config {
            smooth: true,
            profile: Some(profile),
            ..Config::report(&ROBOT)
        };
        let out = plan(&problem, algorithm, &config, 4).unwrap();
        check(&world, START, GOAL, &out, 1e-9, true);
        let s = out.path.samples();
        // From rest: the first row's speed is what the acceleration allows over its piece.
        let first_len = s[0].command.v * (s[1].t - s[0].t);
        assert!(s[0].command.v <= (2.0 * profile.acceleration * first_len).sqrt() + 1e-9);
        assert_eq!(s.last().unwrap().command, model::Command::ZERO);
        for w in s.windows(2) {
            let (a, b) = (w[0].command, w[1].command);
            // Within the profile's share of the drivable speed, and the wheel diamond.
            assert!(a.v <= profile.speed_factor * ROBOT.v_max + 1e-9);
            assert!(ROBOT.is_drivable(a, 1e-12));
            // Speed changes no faster than the acceleration limit allows over a row.
            if b.v > 0.0 {
                let len = a.v * (w[1].t - w[0].t);
                assert!(
                    b.v * b.v <= a.v * a.v + 2.0 * profile.acceleration * (len + 0.1) + 1e-9,
                    "{a:?} -> {b:?}"
                );
            }
        }
    }
}

#[test]
fn bad_configurations_are_named_not_planned() {
    let world = seed1();
    let problem = Problem::new(&world, ROBOT, START, GOAL).unwrap();
    let mut bad = Config::for_algorithm(&ROBOT, Algorithm::Rrt);
    bad.profile = Some(planning::Profile {
        acceleration: -1.0,
        ..planning::Profile::DEFAULT
    });
    let err = plan(&problem, Algorithm::Rrt, &bad, 1).unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::BadConfig {
                field: "acceleration",
                ..
            }
        ),
        "{err}"
    );
    let mut bad = Config::report(&ROBOT);
    bad.report.p_forward = 1.5;
    let err = plan(&problem, Algorithm::ReportRrt, &bad, 1).unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::BadConfig {
                field: "p_forward",
                ..
            }
        ),
        "{err}"
    );
    // Each planner checks only its own family: the report's p_forward does not stop rrt.
    assert!(plan(&problem, Algorithm::Rrt, &bad, 1).is_ok());
    let mut bad = Config::report(&ROBOT);
    bad.set_rho(0.0);
    for a in [Algorithm::Rrt, Algorithm::RrtStar, Algorithm::Lattice] {
        let err = plan(&problem, a, &bad, 1).unwrap_err();
        assert!(
            matches!(err, PlanError::BadConfig { field: "rho", .. }),
            "{err}"
        );
    }
}

#[test]
fn rrt_star_finds_a_path_wherever_rrt_does() {
    // A 40 m room the planners were not tuned on, with a wall of cylinders to go round:
    // rrt-star's improvement budget starts at its first solution, so it does not give up
    // before it has one.
    let mut obstacles: Vec<Obstacle> = (0..12)
        .map(|k| Obstacle::cylinder([20.0, 2.0 + 2.5 * k as f64], 0.9).unwrap())
        .collect();
    obstacles.push(Obstacle::rectangle([10.0, 30.0], [6.0, 1.0], 0.4).unwrap());
    obstacles.push(Obstacle::rectangle([30.0, 12.0], [1.0, 8.0], -0.3).unwrap());
    let world = World::new(40.0, 40.0, obstacles).unwrap();
    let (start, goal) = (Pose::new(2.0, 2.0, 0.0), Pose::new(38.0, 38.0, 1.0));
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    for seed in 1..=5u64 {
        for a in [Algorithm::Rrt, Algorithm::RrtStar] {
            let mut config = Config::for_algorithm(&ROBOT, a);
            config.smooth = false;
            config.steered.star_iterations = 200;
            let out = plan(&problem, a, &config, seed)
                .unwrap_or_else(|e| panic!("{} seed {seed}: {e}", a.name()));
            check(&world, start, goal, &out, 1e-9, false);
        }
    }
}
