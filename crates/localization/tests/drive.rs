//! The localizer against a simulated lidar on real maps, the odometry exact or drifting:
//! it must follow the truth, find it from nowhere where the map allows, and say when it
//! cannot.
use geometry::{GridObstacles, World};
use lidar::{Lidar, LidarConfig};
use localization::{Initial, LocalizationConfig, Localizer};
use model::{Command, Pose, integrate};

fn map(name: &str) -> World {
    let yaml = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../maps/{name}.yaml"));
    World::on_map(
        GridObstacles::new(ros_map::load(&yaml).unwrap(), false),
        vec![],
    )
}

/// Drives `commands` (each held 0.05 s) from `start`, odometry scaled by `scale` in
/// distance; returns the position errors of the estimate at each scan.
fn drive(
    world: &World,
    start: Pose,
    commands: &[Command],
    scale: f64,
    l: &mut Localizer,
) -> Vec<f64> {
    let mut lidar = Lidar::new(LidarConfig::LDS_01, 3).unwrap();
    let (mut truth, mut odom) = (start, start);
    let mut errors = Vec::new();
    for (k, &c) in commands.iter().enumerate() {
        if k.is_multiple_of(4) {
            let scan = lidar.scan(world, truth, k as f64 * 0.05);
            l.observe(odom, &scan);
            errors.push(l.pose(odom).distance(&truth));
        }
        truth = integrate(truth, c, 0.05);
        odom = integrate(odom, Command::new(c.v * scale, c.omega), 0.05);
    }
    errors
}

#[test]
fn it_follows_a_drive_round_the_turtlebot3_arena_with_drifting_odometry() {
    let world = map("turtlebot3_world");
    let start = Pose::new(-2.0, -0.5, 0.0);
    let initial = Initial::Pose {
        pose: start,
        std: [0.05, 0.05, 0.05],
    };
    let mut l = Localizer::new(
        &world,
        &LocalizationConfig::DEFAULT,
        &LidarConfig::LDS_01,
        initial,
        1,
    )
    .unwrap();
    // Forward 1.5 m, a slow left arc, forward again.
    let mut commands = vec![Command::new(0.2, 0.0); 150];
    commands.extend(vec![Command::new(0.15, 0.3); 100]);
    commands.extend(vec![Command::new(0.2, 0.0); 60]);
    let errors = drive(&world, start, &commands, 1.02, &mut l);
    let mut sorted = errors.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    eprintln!("errors {errors:.3?}");
    assert!(median < 0.05, "median {median}");
    assert!(*errors.last().unwrap() < 0.08, "{errors:?}");
}
