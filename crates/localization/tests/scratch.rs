use geometry::{GridObstacles, World};
use lidar::LidarConfig;
use localization::{Initial, LocalizationConfig, Localizer};
use model::Pose;
#[test]
fn replay() {
    let name = std::env::var("R").unwrap();
    let yaml = std::env::var("M").unwrap();
    let world = World::on_map(
        GridObstacles::new(ros_map::load(std::path::Path::new(&yaml)).unwrap(), false),
        vec![],
    );
    let scans =
        lidar::from_csv(&std::fs::read_to_string(format!("{name}.scans.csv")).unwrap()).unwrap();
    let track = std::fs::read_to_string(format!("{name}.track.csv")).unwrap();
    let mut rows = vec![];
    for l in track.lines().skip(1) {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap_or(0.0)).collect();
        rows.push((
            f[0],
            Pose::new(f[1], f[2], f[3]),
            Pose::new(f[19], f[20], f[21]),
        ));
    }
    let start = rows[0].1;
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
    for s in scans.iter().take(300) {
        let r = rows.iter().find(|r| (r.0 - s.time).abs() < 1e-6).unwrap();
        let valid = s.ranges.iter().step_by(6).filter(|r| r.is_finite()).count();
        if l.observe(r.2, s) {
            let e = l.pose(r.2);
            let est = l.estimate().unwrap();
            eprintln!(
                "t {:.1} err {:.3} dth {:.3} beams {valid} odomerr {:.3} n {} conf {:?} sd {:.3}",
                s.time,
                e.distance(&r.1),
                model::wrap_angle(e.theta - r.1.theta),
                r.2.distance(&r.1),
                est.particles,
                est.confidence,
                est.covariance[(0, 0)].sqrt()
            );
        }
    }
}
