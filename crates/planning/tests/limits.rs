//! The time limit and the row cap bound the whole pipeline, not only the search: a
//! planner that finds its path at once still stops in the smoothing or the timing when
//! the clock has run out, and a path with more rows than a path file may hold is refused.
use std::time::{Duration, Instant};

use planning::{
    Algorithm, Config, MAX_SAMPLES, PlanError, Pose, Problem, Profile, Robot, World, plan, smooth,
};

const ROBOT: Robot = Robot::TURTLEBOT3_WAFFLE;

/// The largest room there is, empty: `rrt` joins start and goal with one Dubins curve of
/// about 1.4 km before its search loop ever looks at the clock.
fn across_the_largest_room() -> World {
    World::new(1000.0, 1000.0, vec![]).unwrap()
}

fn ends() -> (Pose, Pose) {
    (Pose::new(2.0, 2.0, 0.0), Pose::new(998.0, 998.0, 1.0))
}

#[test]
fn smoothing_and_timing_stop_at_a_time_limit_the_search_did_not_reach() {
    let world = across_the_largest_room();
    let (start, goal) = ends();
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    for smooth in [true, false] {
        let mut config = Config::for_algorithm(&ROBOT, Algorithm::Rrt);
        config.smooth = smooth;
        config.set_time_limit(Some(Duration::from_nanos(1)));
        let started = Instant::now();
        let e = plan(&problem, Algorithm::Rrt, &config, 1).unwrap_err();
        assert!(
            matches!(e, PlanError::TimedOut { .. }),
            "smooth {smooth}: {e}"
        );
        assert!(e.to_string().contains("time limit"), "{e}");
        assert!(e.is_no_path());
        assert!(started.elapsed() < Duration::from_secs(10));
        // With time to spare, the same problem is planned.
        config.set_time_limit(Some(Duration::from_secs(600)));
        assert!(plan(&problem, Algorithm::Rrt, &config, 1).is_ok());
    }
}

#[test]
fn the_smoother_asks_the_clock_before_every_candidate() {
    let world = across_the_largest_room();
    let (start, goal) = ends();
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    let config = Config::for_algorithm(&ROBOT, Algorithm::Rrt);
    let motions = plan(&problem, Algorithm::Rrt, &config, 1).unwrap().motions;
    let mut calls = 0;
    let mut clock = || {
        calls += 1;
        calls < 100
    };
    let out = smooth::shortcut(
        &world,
        ROBOT.inflation,
        config.rho(),
        start,
        &motions,
        &mut clock,
    );
    assert!(out.is_none());
    assert_eq!(calls, 100);
    let mut never = || true;
    assert!(
        smooth::shortcut(
            &world,
            ROBOT.inflation,
            config.rho(),
            start,
            &motions,
            &mut never
        )
        .is_some()
    );
}

#[test]
fn a_path_with_more_rows_than_a_path_file_may_hold_is_refused() {
    let world = across_the_largest_room();
    let (start, goal) = ends();
    let problem = Problem::new(&world, ROBOT, start, goal).unwrap();
    for profile in [Some(Profile::DEFAULT), None] {
        let mut config = Config::for_algorithm(&ROBOT, Algorithm::Rrt);
        config.profile = profile;
        // A millimetre apart over 1.4 km: 1.4 million rows.
        config.sample_spacing = 1e-3;
        let e = plan(&problem, Algorithm::Rrt, &config, 1).unwrap_err();
        assert!(e.is_no_path(), "{e}");
        let PlanError::TooManySamples { samples, max, .. } = e else {
            panic!("{e}");
        };
        assert_eq!(max, MAX_SAMPLES);
        assert!(samples > 1_300_000, "{samples}");
    }
}
