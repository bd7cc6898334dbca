//! A control period costs the same at any control rate: nothing in the loop walks a
//! history whose length grows with the rate (the watchdog once added up its whole window,
//! 6500 periods at 10 kHz, every period: 140 µs a period against 8 µs at 20 Hz). Timing,
//! so not run by default: `cargo test -p sim --release --test rate -- --ignored`.
use std::time::Instant;

use geometry::layouts::seed1;
use model::{Pose, Robot};
use planning::{Algorithm, Config, Problem};
use sim::{SimConfig, simulate};

#[test]
#[ignore = "timing"]
fn a_period_costs_the_same_at_20_hz_and_at_10_khz() {
    let world = seed1();
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let goal = Pose::new(9.0, 9.0, 0.0);
    let problem = Problem::new(&world, robot, Pose::new(1.0, 1.0, 0.0), goal).unwrap();
    let config = Config::for_algorithm(&robot, Algorithm::Lattice);
    let plan = planning::plan(&problem, Algorithm::Lattice, &config, 1).unwrap();
    let controller = planning::controller_for(Algorithm::Lattice);
    // The best of a few runs: the least disturbed by whatever else the machine runs.
    let per_period = |rate_hz: f64, runs: usize| {
        let config = SimConfig {
            rate_hz,
            ..SimConfig::KINEMATIC
        };
        (0..runs)
            .map(|_| {
                let start = Instant::now();
                let run = simulate(&world, &robot, &plan.path, goal, &controller, &config, 1);
                assert!(
                    run.summary.reached && run.summary.fault.is_none(),
                    "{rate_hz} Hz: {:?}",
                    run.summary
                );
                start.elapsed().as_secs_f64() / run.rows.len() as f64
            })
            .fold(f64::INFINITY, f64::min)
    };
    let slow = per_period(20.0, 20);
    let fast = per_period(10_000.0, 2);
    println!(
        "{:.2} µs a period at 10 kHz, {:.2} µs at 20 Hz",
        fast * 1e6,
        slow * 1e6
    );
    assert!(
        fast < 3.0 * slow,
        "{:.2} µs a period at 10 kHz, {:.2} µs at 20 Hz",
        fast * 1e6,
        slow * 1e6
    );
}
