//! The lattice on an unseen 40 m room of 60 shapes (`scenarios/room-40m-60.toml`): the
//! search alone, and the whole plan as `diffbot plan` makes it (smoothed and timed).
//! `cargo bench -p scenario --bench room`.
use criterion::{Criterion, criterion_group, criterion_main};
use planning::{Algorithm, plan};
use scenario::Scenario;
use std::path::PathBuf;

fn room(c: &mut Criterion) {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/room-40m-60.toml");
    let s = Scenario::load(&file).unwrap();
    let problem = s.problem();
    let mut raw = s.planner;
    raw.smooth = false;
    let mut g = c.benchmark_group("room-40m-60");
    g.sample_size(20);
    g.bench_function("lattice/search", |b| {
        b.iter(|| plan(&problem, Algorithm::Lattice, &raw, 1).unwrap())
    });
    g.bench_function("lattice/plan", |b| {
        b.iter(|| plan(&problem, Algorithm::Lattice, &s.planner, 1).unwrap())
    });
    g.finish();
}

criterion_group!(benches, room);
criterion_main!(benches);
