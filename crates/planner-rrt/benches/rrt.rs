//! The RRT family's hot paths: the nearest-node query, and growing the report's tree.
use criterion::{Criterion, criterion_group, criterion_main};
use geometry::layouts::seed1;
use model::{Pose, Robot};
use planner_rrt::{KdTree, Problem, ReportConfig, report};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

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
    let config = ReportConfig::for_robot(&robot);
    let mut seed = 0u64;
    c.bench_function("rrt_seed/grow_seed1", |b| {
        b.iter(|| {
            seed += 1;
            report(&problem, &config, &mut ChaCha8Rng::seed_from_u64(seed)).ok()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
