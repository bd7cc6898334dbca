//! Whole plans, tree to timed path: the report's planner, `rrt` to its first solution,
//! and the lattice, on both seed layouts, unsmoothed.
use criterion::{Criterion, criterion_group, criterion_main};
use geometry::layouts::{seed1, seed2};
use planning::{Algorithm, Config, Pose, Problem, Robot, plan};

fn planners(c: &mut Criterion) {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    for (name, world) in [("seed1", seed1()), ("seed2", seed2())] {
        let problem = Problem::new(
            &world,
            robot,
            Pose::new(1.0, 1.0, 0.0),
            Pose::new(9.0, 9.0, 0.0),
        )
        .unwrap();
        let raw = Config::report(&robot);
        if name == "seed1" {
            let mut seed = 0u64;
            c.bench_function("rrt_seed/plan_seed1", |b| {
                b.iter(|| {
                    seed += 1;
                    plan(&problem, Algorithm::ReportRrt, &raw, seed).ok()
                })
            });
        }
        let mut seed = 0u64;
        c.bench_function(&format!("rrt/first_solution_{name}"), |b| {
            b.iter(|| {
                seed += 1;
                plan(&problem, Algorithm::Rrt, &raw, seed).ok()
            })
        });
        c.bench_function(&format!("lattice/plan_{name}"), |b| {
            b.iter(|| plan(&problem, Algorithm::Lattice, &raw, 1).ok())
        });
    }
}

criterion_group!(benches, planners);
criterion_main!(benches);
