//! The posture regulator converges from poses all around goals of every heading, with the
//! robot's limits applied as the simulator applies them.
use control::{GoalTolerance, PostureRegulator};
use model::{Pose, Robot, integrate, wrap_angle};

fn converge(start: Pose, goal: Pose) -> Option<f64> {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let reg = PostureRegulator::REPORT;
    let tol = GoalTolerance::REPORT;
    let dt = 0.02;
    let mut pose = start;
    for k in 0..6000 {
        if tol.reached(pose, goal) {
            return Some(k as f64 * dt);
        }
        pose = integrate(pose, robot.saturate(reg.command(pose, goal)), dt);
    }
    None
}

#[test]
fn converges_from_all_around_for_every_goal_heading() {
    let mut worst: f64 = 0.0;
    for gh in 0..8 {
        let goal = Pose::new(5.0, 5.0, -std::f64::consts::PI + 0.1 + gh as f64 * 0.8);
        for dir in 0..12 {
            for &dist in &[0.1, 0.4, 1.0] {
                for h in 0..6 {
                    let a = dir as f64 * std::f64::consts::PI / 6.0;
                    let start = Pose::new(
                        5.0 + dist * a.cos(),
                        5.0 + dist * a.sin(),
                        h as f64 * 1.05 - 3.0,
                    );
                    let t = converge(start, goal)
                        .unwrap_or_else(|| panic!("no convergence from {start:?} to {goal:?}"));
                    worst = worst.max(t);
                }
            }
        }
    }
    assert!(worst < 120.0, "slowest convergence took {worst} s");
}

#[test]
fn report_goal_heading_zero_matches_the_report_formula() {
    // With the goal at the origin and heading 0 the goal frame is the world frame, so the
    // command must equal eq. 3.6 computed literally from eq. 3.5.
    let reg = PostureRegulator::REPORT;
    let pose = Pose::new(-0.4, 0.25, 0.3);
    let (x, y, th) = (pose.x, pose.y, pose.theta);
    let rho = x.hypot(y);
    let gamma = wrap_angle(y.atan2(x) - th + std::f64::consts::PI);
    let delta = wrap_angle(gamma + th);
    let v = 2.0 * rho * gamma.cos();
    let w = gamma + 2.0 * (gamma.sin() * gamma.cos() / gamma) * (gamma + 3.0 * delta);
    let c = reg.command(pose, Pose::new(0.0, 0.0, 0.0));
    assert!((c.v - v).abs() < 1e-12 && (c.omega - w).abs() < 1e-12);
}
