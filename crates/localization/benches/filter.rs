//! One AMCL update on Nav2's depot map: 2000 particles weighed on 60 beams of an LDS-01
//! scan, the resampling at growing particle counts (it should grow linearly), and the
//! scan matcher a lost robot's search starts with, over a disk of 5 m and over the whole
//! map.
//! `cargo bench -p localization`.
use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use geometry::{GridObstacles, World};
use lidar::{Lidar, LidarConfig};
use localization::{
    Initial, LOST_RADIUS, LikelihoodField, LocalizationConfig, Localizer, MatchSearch,
    ParticleFilter, Sampling, best_matches, scan_points,
};
use model::Pose;
use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn depot() -> World {
    let map = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../maps/depot.yaml");
    World::on_map(
        GridObstacles::new(ros_map::load(&map).unwrap(), false),
        vec![],
    )
}

/// A localizer with `n` particles spread round the truth, as after a short drive.
fn localizer(world: &World, n: usize) -> Localizer {
    let config = LocalizationConfig {
        sampling: Sampling {
            min_particles: n,
            max_particles: n,
            ..Sampling::DEFAULT
        },
        ..LocalizationConfig::DEFAULT
    };
    let initial = Initial::Pose {
        pose: Pose::new(2.225, 2.575, 1.57),
        std: [0.3, 0.3, 0.2],
    };
    Localizer::new(world, &config, &LidarConfig::LDS_01, initial, 1).unwrap()
}

fn bench(c: &mut Criterion) {
    let world = depot();
    let truth = Pose::new(2.225, 2.575, 1.57);
    // The robot steps a quarter metre ahead and back: the scans from both places, and
    // odometry (its frame's x along the robot's heading) saying the same.
    let mut lidar = Lidar::new(LidarConfig::LDS_01, 1).unwrap();
    let ahead = truth.compose(Pose::new(0.25, 0.0, 0.0));
    let scans = [
        lidar.scan(&world, truth, 0.0),
        lidar.scan(&world, ahead, 0.0),
    ];
    let mut l = localizer(&world, 2000);
    let mut k = 0usize;
    c.bench_function("update/2000x60", |b| {
        b.iter(|| {
            // Predict, weigh, resample, estimate.
            k += 1;
            let odom = Pose::new(0.25 * (k % 2) as f64, 0.0, 0.0);
            l.force_update();
            black_box(l.observe(odom, &scans[k % 2]))
        })
    });
    let mut group = c.benchmark_group("resample");
    let field = l.field().clone();
    for n in [500usize, 2000, 8000, 32000] {
        let sampling = Sampling {
            min_particles: n,
            max_particles: n,
            ..Sampling::DEFAULT
        };
        let mut filter = ParticleFilter::new(sampling, ChaCha8Rng::seed_from_u64(2));
        let spread = Matrix3::from_diagonal(&Vector3::new(0.3, 0.3, 0.2));
        filter.reset_gaussian(truth, &spread);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| filter.resample(&field, &[], 0, n))
        });
    }
    group.finish();
    matcher(c, &field, &scans[0]);
}

fn matcher(c: &mut Criterion, field: &LikelihoodField, scan: &lidar::Scan) {
    let (mut hits, mut misses) = (Vec::new(), Vec::new());
    scan_points(scan, &LidarConfig::LDS_01, 60, &mut hits, &mut misses);
    let search = MatchSearch {
        max_matches: 8,
        margin: 30.0,
        separation: [0.5, 0.5],
    };
    let near = field.free_cells_near([2.225, 2.575], LOST_RADIUS);
    let all: Vec<usize> = (0..field.free_cells()).collect();
    let mut group = c.benchmark_group("match");
    group.sample_size(10);
    for (name, cells) in [("disk-5m", &near), ("whole-depot", &all)] {
        group.bench_function(name, |b| {
            b.iter(|| black_box(best_matches(field, &hits, &misses, cells, &search)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
