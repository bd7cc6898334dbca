//! Every tracking law converges on analytic references — a straight line, a circle and a
//! figure eight — from perturbed starts, with the robot's limits applied.
use control::{ControllerConfig, Law, Target};
use model::{Command, Path, PathSample, Pose, Robot, integrate, wrap_angle};

/// A reference driven by `command(t)` from `start`, sampled every 0.1 s for `duration`.
fn reference(start: Pose, duration: f64, command: impl Fn(f64) -> Command) -> Path {
    let dt = 0.1;
    let n = (duration / dt) as usize;
    let mut samples = Vec::with_capacity(n + 1);
    let mut pose = start;
    for k in 0..n {
        let c = command(k as f64 * dt);
        samples.push(PathSample {
            t: k as f64 * dt,
            pose,
            command: c,
        });
        pose = integrate(pose, c, dt);
    }
    samples.push(PathSample {
        t: n as f64 * dt,
        pose,
        command: Command::ZERO,
    });
    Path::new(samples).unwrap()
}

/// Tracks `path` from `start` at 50 Hz; returns the position error over the last 5 s.
fn late_error(controller: &ControllerConfig, path: &Path, start: Pose) -> f64 {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let dt = 0.02;
    let mut pose = start;
    let end = path.duration();
    let mut worst: f64 = 0.0;
    let mut t = 0.0;
    while t < end {
        let tracking = controller.track(pose, path, t);
        let r = tracking.reference;
        let c = robot.saturate(controller.saturation.apply(&robot, tracking.command));
        if t > end - 5.0 {
            worst = worst
                .max(pose.distance(&r.pose))
                .max(wrap_angle(r.pose.theta - pose.theta).abs() * 0.1);
        }
        pose = integrate(pose, c, dt);
        t += dt;
    }
    worst
}

fn controllers() -> Vec<(&'static str, ControllerConfig)> {
    vec![
        ("kanayama", ControllerConfig::KANAYAMA),
        ("io-linearization", ControllerConfig::CORRECTED),
        ("pure-pursuit", ControllerConfig::PURE_PURSUIT),
    ]
}

#[test]
fn straight_line_circle_and_figure_eight() {
    let start = Pose::new(2.0, 2.0, 0.3);
    let cases: Vec<(&str, Path)> = vec![
        ("line", reference(start, 30.0, |_| Command::new(0.15, 0.0))),
        (
            "circle",
            reference(start, 40.0, |_| Command::new(0.12, 0.4)),
        ),
        // Figure eight: left circle, then right circle, of 2π/0.4 s each.
        (
            "eight",
            reference(start, 2.0 * std::f64::consts::TAU / 0.4, |t| {
                Command::new(
                    0.12,
                    if t < std::f64::consts::TAU / 0.4 {
                        0.4
                    } else {
                        -0.4
                    },
                )
            }),
        ),
    ];
    for (name, controller) in controllers() {
        for (shape, path) in &cases {
            for (dx, dy, dth) in [(0.1, -0.1, 0.3), (-0.15, 0.1, -0.5), (0.0, 0.2, 0.0)] {
                let perturbed = Pose::new(start.x + dx, start.y + dy, start.theta + dth);
                let e = late_error(&controller, path, perturbed);
                assert!(
                    e < 5e-3,
                    "{name} on the {shape} from {perturbed:?}: error {e} at the end"
                );
            }
        }
    }
}

#[test]
fn the_reports_controller_does_not_converge_this_far() {
    // The comparison that keeps the test above honest: the report's controller, with b the
    // 1.5 cm sample spacing and a next-sample target, ends centimetres off the same line.
    let start = Pose::new(2.0, 2.0, 0.3);
    let line = reference(start, 30.0, |_| Command::new(0.15, 0.0));
    let e = late_error(&ControllerConfig::REPORT, &line, Pose::new(2.1, 1.9, 0.6));
    assert!(e > 5e-3, "{e}");
}

#[test]
fn the_next_sample_target_is_the_reports() {
    let Law::IoLinearization(io) = ControllerConfig::REPORT.law else {
        panic!("the report's law is the I/O linearization");
    };
    assert_eq!(io.target, Target::NextSample);
    assert_eq!(ControllerConfig::REPORT.name(), "io-linearization-seed");
    assert_eq!(ControllerConfig::KANAYAMA.name(), "kanayama");
}
