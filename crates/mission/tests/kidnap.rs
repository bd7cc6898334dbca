//! The kidnapped robot in the loop: carried off mid-route while its encoders count
//! nothing, it must touch nothing. The collision monitor judges every raw scan, whatever
//! the estimate says; the estimate jumps when the localizer finds itself lost and
//! searches, and the watchdog, which sees the tracking error jump with it, brings the
//! robot to rest — or it finds itself and goes on.

use std::path::Path;

use scenario::Scenario;

/// A scenario file written beside the map it names.
fn scenario(dir: &Path, body: &str) -> Scenario {
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps");
    let text = body.replace("MAPS", &maps.display().to_string());
    let file = dir.join("kidnap.toml");
    std::fs::write(&file, text).unwrap();
    Scenario::load(&file).unwrap()
}

#[test]
fn a_robot_carried_off_mid_route_touches_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for (backend, at) in [("kinematic", 8.0), ("dynamic", 12.0)] {
        let s = scenario(
            dir.path(),
            &format!(
                r#"
name = "kidnap"
[map]
yaml = "MAPS/turtlebot3_world.yaml"
[robot]
preset = "turtlebot3-waffle"
inflation = 0.3
[start]
x = -2.0
y = -0.5
[goal]
x = 1.8
y = 1.0
theta = 1.57
[sim]
backend = "{backend}"
monitor = true
fault = "kidnap"
fault_at = {at}
fault_strength = 1.0
"#
            ),
        );
        for seed in 1..=3 {
            let m = mission::run(&s, seed).unwrap();
            let r = &m.driven.run.summary;
            let l = r
                .localization
                .as_ref()
                .expect("a map and a lidar: it localizes");
            eprintln!(
                "{backend} seed {seed}: reached {}, fault {:?}, min clearance {:.3} m, estimate final {:.3} m ({})",
                r.reached, r.fault, r.min_clearance, l.error_final, l.confidence
            );
            assert!(!r.collided && r.first_contact_time.is_none(), "{r:?}");
            assert!(r.min_clearance > 0.0, "{r:?}");
            let [x, y, _, when] = r.kidnapped.expect("a free pose a metre off");
            assert!((when - at).abs() < 0.1, "{when}");
            // It was carried: the truth jumped a metre while odometry did not.
            let rows = &m.driven.run.rows;
            let jump = rows
                .windows(2)
                .map(|w| w[0].pose.distance(&w[1].pose))
                .fold(0.0, f64::max);
            assert!(jump > 0.9, "{jump}");
            let landed = rows.iter().find(|row| row.t > when).unwrap().pose;
            assert!(landed.distance(&model::Pose::new(x, y, landed.theta)) < 0.05);
        }
    }
}
