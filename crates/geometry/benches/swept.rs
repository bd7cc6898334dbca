//! Swept-arc collision check: the planner runs it once per candidate extension; and the
//! queries among many shapes, which the index keeps at O(log n).
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use geometry::layouts::seed1;
use geometry::{Obstacle, World};
use model::{Command, Pose};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let world = seed1();
    let open = Pose::new(2.0, 7.0, 0.3);
    let near = Pose::new(4.0, 3.1, 0.0);
    c.bench_function("first_contact/forward_primitive_open_space", |b| {
        b.iter(|| world.first_contact(black_box(open), Command::new(0.26, 0.0), 1.0, 0.3))
    });
    c.bench_function("first_contact/turn_primitive_near_cylinder", |b| {
        b.iter(|| world.first_contact(black_box(near), Command::new(0.26, 1.82), 0.44, 0.3))
    });
    c.bench_function("signed_distance/seed1", |b| {
        b.iter(|| world.signed_distance(black_box(3.3), black_box(5.1)))
    });
}

/// `n` small cylinders and boxes on a jittered lattice over the right half of a
/// 10 m room, the left half open: a query from the open half, one among the shapes.
fn crowded(n: usize) -> World {
    let side = (n as f64).sqrt().ceil() as usize;
    let step = 5.0 / side as f64;
    let obstacles = (0..n)
        .map(|k| {
            let (i, j) = ((k % side) as f64, (k / side) as f64);
            let jitter = 0.25 * step * ((k * 7919 % 13) as f64 / 13.0);
            let centre = [5.0 + (i + 0.5) * step + jitter, (j + 0.5) * step];
            if k % 2 == 0 {
                Obstacle::cylinder(centre, 0.2 * step).expect("valid")
            } else {
                Obstacle::rectangle(centre, [0.3 * step, 0.2 * step], k as f64).expect("valid")
            }
        })
        .collect();
    World::new(10.0, 10.0, obstacles).expect("valid")
}

fn many(c: &mut Criterion) {
    let mut group = c.benchmark_group("many_shapes");
    for n in [10, 1000, 10_000] {
        let world = crowded(n);
        group.bench_with_input(
            BenchmarkId::new("signed_distance/open", n),
            &world,
            |b, w| b.iter(|| w.signed_distance(black_box(2.5), black_box(5.1))),
        );
        group.bench_with_input(
            BenchmarkId::new("signed_distance/among", n),
            &world,
            |b, w| b.iter(|| w.signed_distance(black_box(7.31), black_box(4.17))),
        );
        group.bench_with_input(
            BenchmarkId::new("first_contact/forward", n),
            &world,
            |b, w| {
                b.iter(|| {
                    w.first_contact(
                        black_box(Pose::new(1.0, 5.0, 0.0)),
                        Command::new(0.26, 0.0),
                        20.0,
                        0.3,
                    )
                })
            },
        );
        group.bench_with_input(BenchmarkId::new("ray_cast", n), &world, |b, w| {
            b.iter(|| w.ray_cast(black_box([1.0, 5.0]), black_box(0.1), 12.0))
        });
    }
    group.finish();
}

criterion_group!(benches, bench, many);
criterion_main!(benches);
