//! A full seed-1 tracking run on each backend, against real time. The path is a seed-1
//! plan (`diffbot plan scenarios/seed-1.toml --seed 2`), checked in so the benchmark needs
//! no planner.
use control::Tracker;
use criterion::{Criterion, criterion_group, criterion_main};
use geometry::layouts::seed1;
use model::{Path, Pose, Robot};
use sim::{SimConfig, simulate};

fn bench(c: &mut Criterion) {
    let world = seed1();
    let path = Path::from_csv(include_str!("seed-1.path.csv")).expect("the fixture is a path file");
    let goal = Pose::new(9.0, 9.0, 0.0);
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let mut group = c.benchmark_group("simulate_seed1");
    group.sample_size(20);
    for (name, config) in [
        ("ideal", SimConfig::IDEAL),
        ("kinematic", SimConfig::KINEMATIC),
        ("dynamic", SimConfig::DYNAMIC),
    ] {
        let simulated = simulate(&world, &robot, &path, goal, &Tracker::REPORT, &config, 1)
            .summary
            .duration;
        println!("simulate_seed1/{name}: {simulated:.1} s of simulated time per run");
        group.bench_function(name, |b| {
            b.iter(|| simulate(&world, &robot, &path, goal, &Tracker::REPORT, &config, 1))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
