//! A full seed-1 tracking run on each backend, against real time; and the cost of one
//! control period at 20 Hz and at 10 kHz, which should be the same. The path is a seed-1
//! plan (`diffbot plan scenarios/seed-1.toml --seed 2`), checked in so the benchmark needs
//! no planner.
use control::ControllerConfig;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use geometry::layouts::seed1;
use model::{Path, Pose, Robot};
use planning::{Algorithm, Config, Problem};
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
        let run = || {
            let controller = ControllerConfig::REPORT;
            simulate(&world, &robot, &path, goal, &controller, &config, 1)
        };
        let simulated = run().summary.duration;
        println!("simulate_seed1/{name}: {simulated:.1} s of simulated time per run");
        group.bench_function(name, |b| b.iter(run));
    }
    group.finish();
}

/// A whole seed-1 run on the kinematic backend, on a lattice plan (rest to rest, so it
/// reaches the goal at either rate): per control period (criterion's "elements"), 20 Hz
/// against 10 kHz. Equal costs mean nothing in the loop grows with the rate.
fn period(c: &mut Criterion) {
    let world = seed1();
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let goal = Pose::new(9.0, 9.0, 0.0);
    let problem =
        Problem::new(&world, robot, Pose::new(1.0, 1.0, 0.0), goal).expect("seed-1 is solvable");
    let config = Config::for_algorithm(&robot, Algorithm::Lattice);
    let path = planning::plan(&problem, Algorithm::Lattice, &config, 1)
        .expect("a plan")
        .path;
    let controller = planning::controller_for(Algorithm::Lattice);
    let mut group = c.benchmark_group("control_period");
    group.sample_size(10);
    for rate_hz in [20.0, 10_000.0] {
        let config = SimConfig {
            rate_hz,
            ..SimConfig::KINEMATIC
        };
        let run = simulate(&world, &robot, &path, goal, &controller, &config, 1);
        assert!(run.summary.reached, "{rate_hz} Hz: {:?}", run.summary);
        group.throughput(Throughput::Elements(run.rows.len() as u64));
        group.bench_with_input(
            BenchmarkId::new("kinematic", rate_hz),
            &config,
            |b, config| b.iter(|| simulate(&world, &robot, &path, goal, &controller, config, 1)),
        );
    }
    group.finish();
}

criterion_group!(benches, bench, period);
criterion_main!(benches);
