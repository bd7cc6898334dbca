//! One 360-beam LDS-01 scan: on the seed room and on Nav2's 4 M-cell benchmark map.
//! `cargo bench -p lidar`.
use criterion::{Criterion, criterion_group, criterion_main};
use geometry::{GridObstacles, World};
use lidar::{Lidar, LidarConfig};
use model::Pose;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let map =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../maps/100by100_10.yaml");
    let grid = ros_map::load(&map).unwrap();
    let on_map = World::on_map(GridObstacles::new(grid, false), vec![]);
    let seed1 = geometry::layouts::seed1();
    let mut lidar = Lidar::new(LidarConfig::LDS_01, 1).unwrap();
    c.bench_function("scan/seed-1", |b| {
        b.iter(|| lidar.scan(&seed1, black_box(Pose::new(5.0, 5.2, 0.3)), 0.0))
    });
    c.bench_function("scan/100by100_10", |b| {
        b.iter(|| lidar.scan(&on_map, black_box(Pose::new(79.475, 29.575, -0.57)), 0.0))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
