//! Map load on the shared maps: parse (YAML and image into cells), the distance transform,
//! the connectivity labels, and one distance query. `cargo bench -p ros-map`.
use criterion::{Criterion, criterion_group, criterion_main};
use geometry::GridObstacles;
use std::hint::black_box;
use std::path::PathBuf;

fn map(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../maps/{name}.yaml"))
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("map");
    g.sample_size(10);
    for name in ["turtlebot3_world", "depot", "100by100_10"] {
        let file = map(name);
        g.bench_function(format!("{name}/parse"), |b| {
            b.iter(|| ros_map::load(black_box(&file)).unwrap())
        });
        let grid = ros_map::load(&file).unwrap();
        g.bench_function(format!("{name}/distance_transform"), |b| {
            b.iter(|| GridObstacles::new(black_box(grid.clone()), false))
        });
        g.bench_function(format!("{name}/transform_and_components"), |b| {
            b.iter(|| GridObstacles::new(grid.clone(), false).components(0.3))
        });
        let o = GridObstacles::new(grid.clone(), false);
        let [ox, oy] = grid.origin();
        g.bench_function(format!("{name}/distance_query"), |b| {
            b.iter(|| o.distance(black_box(ox + 3.31), black_box(oy + 5.17)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
