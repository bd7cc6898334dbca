//! Swept-arc collision check: the planner runs it once per candidate extension.
use criterion::{Criterion, criterion_group, criterion_main};
use geometry::layouts::seed1;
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

criterion_group!(benches, bench);
criterion_main!(benches);
