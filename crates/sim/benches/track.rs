//! A full tracking run of a long winding path: the simulator's speed against real time.
use control::Tracker;
use criterion::{Criterion, criterion_group, criterion_main};
use geometry::World;
use model::{Command, Path, PathSample, Pose, Robot, integrate};
use sim::{SimConfig, simulate};

fn winding_path() -> Path {
    let mut samples = Vec::new();
    let (mut pose, mut t) = (Pose::new(1.0, 5.0, 0.0), 0.0);
    for k in 0..200 {
        let c = Command::new(0.13, if k % 4 < 2 { 0.6 } else { -0.6 });
        samples.push(PathSample {
            t,
            pose,
            command: c,
        });
        pose = integrate(pose, c, 0.25);
        t += 0.25;
    }
    samples.push(PathSample {
        t,
        pose,
        command: Command::ZERO,
    });
    Path::new(samples).unwrap()
}

fn bench(c: &mut Criterion) {
    let world = World::new(20.0, 10.0, vec![]).unwrap();
    let path = winding_path();
    let goal = path.end();
    for (name, config) in [
        ("ideal", SimConfig::IDEAL),
        ("kinematic", SimConfig::KINEMATIC),
    ] {
        c.bench_function(&format!("simulate/{name}/seed_tracker_50s_path"), |b| {
            b.iter(|| {
                simulate(
                    &world,
                    &Robot::TURTLEBOT3_WAFFLE,
                    &path,
                    goal,
                    &Tracker::SEED,
                    &config,
                    1,
                )
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
