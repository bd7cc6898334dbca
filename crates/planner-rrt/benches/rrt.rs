//! The planner's hot paths: nearest-node query, one full seed plan.
use criterion::{Criterion, black_box, criterion_group, criterion_main};
use geometry::layouts::seed1;
use model::{Pose, Robot};
use planner_rrt::{Algorithm, Config, KdTree, Problem, plan, plan_with};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut tree = KdTree::new();
    for i in 0..3000 {
        tree.insert([rng.random::<f64>() * 10.0, rng.random::<f64>() * 10.0], i);
    }
    c.bench_function("kdtree/nearest_3000", |b| {
        b.iter(|| {
            tree.nearest(black_box([
                rng.random::<f64>() * 10.0,
                rng.random::<f64>() * 10.0,
            ]))
        })
    });

    let world = seed1();
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let problem = Problem::new(
        &world,
        robot,
        Pose::new(1.0, 1.0, 0.0),
        Pose::new(9.0, 9.0, 0.0),
    )
    .unwrap();
    let config = Config::seed(&robot);
    let mut seed = 0u64;
    c.bench_function("rrt_seed/plan_seed1", |b| {
        b.iter(|| {
            seed += 1;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            plan(&problem, &config, &mut rng).ok()
        })
    });
}

fn planners(c: &mut Criterion) {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    for (name, world) in [("seed1", seed1()), ("seed2", geometry::layouts::seed2())] {
        let problem = Problem::new(
            &world,
            robot,
            Pose::new(1.0, 1.0, 0.0),
            Pose::new(9.0, 9.0, 0.0),
        )
        .unwrap();
        // Time to the first solution: no smoothing.
        let raw = Config {
            smooth: false,
            ..Config::seed(&robot)
        };
        let mut seed = 0u64;
        c.bench_function(&format!("rrt/first_solution_{name}"), |b| {
            b.iter(|| {
                seed += 1;
                plan_with(
                    Algorithm::Rrt,
                    &problem,
                    &raw,
                    &mut ChaCha8Rng::seed_from_u64(seed),
                )
                .ok()
            })
        });
        c.bench_function(&format!("lattice/plan_{name}"), |b| {
            b.iter(|| {
                plan_with(
                    Algorithm::Lattice,
                    &problem,
                    &raw,
                    &mut ChaCha8Rng::seed_from_u64(1),
                )
                .ok()
            })
        });
    }
}

criterion_group!(benches, bench, planners);
criterion_main!(benches);
