use super::*;
use model::integrate;

fn config() -> WatchdogConfig {
    WatchdogConfig::for_controller(&ControllerConfig::KANAYAMA, &Robot::TURTLEBOT3_WAFFLE)
}

#[test]
fn a_robot_that_does_what_it_is_told_raises_nothing() {
    let mut w = Watchdog::new(config());
    let c = Command::new(0.2, 0.5);
    let mut pose = Pose::new(0.0, 0.0, 0.0);
    for k in 0..200 {
        let t = k as f64 * 0.05;
        assert_eq!(w.check(t, pose, pose, Phase::Tracking, c), None, "t = {t}");
        pose = integrate(pose, c, 0.05);
    }
}

#[test]
fn frozen_odometry_is_a_fault_within_the_window() {
    let mut w = Watchdog::new(config());
    let c = Command::new(0.2, 0.0);
    let pose = Pose::new(1.0, 1.0, 0.0);
    let fault = (0..100).find_map(|k| {
        let t = k as f64 * 0.05;
        w.check(t, pose, pose, Phase::Tracking, c).map(|f| (t, f))
    });
    let (t, f) = fault.expect("a fault");
    assert!(t <= 0.7, "{t}");
    assert!(matches!(f, Fault::NotFollowing { .. }), "{f}");
}

#[test]
fn turning_when_told_to_go_straight_is_a_fault() {
    let mut w = Watchdog::new(config());
    let told = Command::new(0.2, 0.0);
    let did = Command::new(0.1, 0.7);
    let mut pose = Pose::new(0.0, 0.0, 0.0);
    let mut found = None;
    for k in 0..100 {
        let t = k as f64 * 0.05;
        if let Some(f) = w.check(t, pose, pose, Phase::Tracking, told) {
            found = Some(f);
            break;
        }
        pose = integrate(pose, did, 0.05);
    }
    assert!(
        matches!(found, Some(Fault::NotFollowing { .. })),
        "{found:?}"
    );
}

#[test]
fn a_tracking_error_beyond_the_margin_is_a_fault() {
    let mut w = Watchdog::new(config());
    let (odom, reference) = (Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.09, 0.0));
    let f = w.check(0.0, odom, reference, Phase::Tracking, Command::ZERO);
    assert!(
        matches!(f, Some(Fault::TrackingError { bound, .. }) if (bound - 0.08).abs() < 1e-12),
        "{f:?}"
    );
    // At the goal the reference is the goal: posture regulation is not tracking.
    assert_eq!(
        w.check(0.05, odom, reference, Phase::Posture, Command::ZERO),
        None
    );
}

/// Drives straight along the x axis at 0.2 m/s, odometry on the reference, until 1 s,
/// when the localizer moves the pose it sees by `jump` (`expected` being what its
/// uncertainty allowed); the robot then closes the gap at `closing` (m/s). The first
/// fault, and when.
fn relocated_run(jump: [f64; 2], expected: f64, closing: f64) -> Option<(f64, Fault)> {
    run_with_jump(jump, Some(expected), closing)
}

/// [`relocated_run`], the watchdog told of the jump only with `expected`.
fn run_with_jump(jump: [f64; 2], expected: Option<f64>, closing: f64) -> Option<(f64, Fault)> {
    let mut w = Watchdog::new(config());
    let c = Command::new(0.2, 0.0);
    let dt = 0.05;
    let mut offset = [0.0_f64, 0.0];
    (0..100).find_map(|k| {
        let t = k as f64 * dt;
        let reference = Pose::new(0.2 * t, 0.0, 0.0);
        let gap = offset[0].hypot(offset[1]);
        if k == 20 {
            let before = Pose::new(reference.x + offset[0], offset[1], 0.0);
            if let Some(expected) = expected {
                w.relocated(t, Pose::new(jump[0], jump[1], 0.0), before, expected);
            }
            offset = [offset[0] + jump[0], offset[1] + jump[1]];
        } else if k > 20 && gap > 0.0 {
            let scale = (gap - closing * dt).max(0.0) / gap;
            offset = offset.map(|o| o * scale);
        }
        let seen = Pose::new(reference.x + offset[0], offset[1], 0.0);
        w.check(t, seen, reference, Phase::Tracking, c)
            .map(|f| (t, f))
    })
}

#[test]
fn a_corrected_estimate_the_controller_makes_good_is_no_fault() {
    // 0.12 m across, past the 0.08 m bound, closed at 0.1 m/s: the grace shrinks at 0.05.
    assert_eq!(relocated_run([0.0, 0.12], 0.15, 0.1), None);
    // 0.07 m ahead, within the bound and left open: read as motion, it would be 0.14 m/s
    // more than commanded over the window.
    assert_eq!(relocated_run([0.07, 0.0], 0.15, 0.0), None);
    let untold = run_with_jump([0.07, 0.0], None, 0.0);
    assert!(
        matches!(untold, Some((_, Fault::NotFollowing { .. }))),
        "{untold:?}"
    );
}

#[test]
fn a_gap_the_controller_does_not_close_is_a_fault_once_the_grace_runs_out() {
    let (t, f) = relocated_run([0.0, 0.12], 0.15, 0.0).expect("a fault");
    // The grace of 0.12 m falls to the 0.04 m the error exceeds the bound by in 1.6 s.
    assert!((t - 2.6).abs() < 0.051, "{t}");
    assert!(matches!(f, Fault::TrackingError { .. }), "{f}");
}

#[test]
fn a_jump_past_what_the_estimate_allowed_is_judged_by_the_bound() {
    let (t, f) = relocated_run([0.0, 0.12], 0.05, 0.1).expect("a fault");
    assert_eq!(t, 1.0);
    assert!(
        matches!(f, Fault::TrackingError { error, bound } if (error - 0.12).abs() < 1e-9 && (bound - 0.08).abs() < 1e-12),
        "{f}"
    );
}

/// The watchdog before its sums slid: every check adds its windows up afresh from
/// the whole history. The reference the sliding sums must agree with: its means,
/// (commanded, measured), once the history covers window and lag.
struct Scan {
    config: WatchdogConfig,
    history: VecDeque<(f64, Pose, Command)>,
}

impl Scan {
    fn check(&mut self, t: f64, odometry: Pose, sent: Command) -> Option<(Command, Command)> {
        let c = self.config;
        self.history.push_back((t, odometry, sent));
        while self
            .history
            .front()
            .is_some_and(|&(t0, _, _)| t - t0 > c.window + c.lag + 1e-9)
        {
            self.history.pop_front();
        }
        let (t0, _, _) = *self.history.front()?;
        if t - t0 < c.window + c.lag - 1e-9 {
            return None;
        }
        let inside: Vec<_> = self
            .history
            .iter()
            .filter(|(s, _, _)| *s >= t - c.window - 1e-9 && *s <= t + 1e-9)
            .collect();
        let (mut along, mut turned) = (0.0, 0.0);
        for w in inside.windows(2) {
            let (a, b) = (w[0].1, w[1].1);
            let (s, co) = a.theta.sin_cos();
            along += (b.x - a.x) * co + (b.y - a.y) * s;
            turned += wrap_angle(b.theta - a.theta);
        }
        let duration = inside.last().map_or(0.0, |l| l.0) - inside.first().map_or(0.0, |f| f.0);
        let measured = if inside.len() >= 2 && duration > 0.0 {
            Command::new(along / duration, turned / duration)
        } else {
            Command::ZERO
        };
        let (from, to) = (t - c.window - c.lag, t - c.lag);
        let sent: Vec<Command> = self
            .history
            .iter()
            .filter(|(s, _, _)| *s >= from - 1e-9 && *s < to - 1e-9)
            .map(|&(_, _, c)| c)
            .collect();
        let n = sent.len().max(1) as f64;
        let commanded = Command::new(
            sent.iter().map(|c| c.v).sum::<f64>() / n,
            sent.iter().map(|c| c.omega).sum::<f64>() / n,
        );
        Some((commanded, measured))
    }
}

/// How far inside its slack each comparison is (negative: a fault).
fn margins(c: &WatchdogConfig, commanded: Command, measured: Command) -> (f64, f64) {
    (
        c.speed_slack + c.relative_slack * commanded.v.abs() - (measured.v - commanded.v).abs(),
        c.turn_slack + c.relative_slack * commanded.omega.abs()
            - (measured.omega - commanded.omega).abs(),
    )
}

use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// At any rate, the sliding sums give the means that adding the windows up afresh
    /// gives (bit for bit while the history is short, as at 20 Hz; to rounding at
    /// high rates), and so the same decisions.
    #[test]
    fn sliding_sums_are_the_scans(
        rate in prop_oneof![Just(20.0), Just(400.0), Just(2000.0), 1.0f64..300.0],
        steps in proptest::collection::vec((-0.3f64..0.3, -2.0f64..2.0, 0.0f64..1.5, 0u8..10), 1..8),
    ) {
        let config = WatchdogConfig { max_tracking_error: f64::INFINITY, ..config() };
        let mut w = Watchdog::new(config);
        let mut scan = Scan { config, history: VecDeque::new() };
        let dt = 1.0 / rate;
        let (mut pose, mut k) = (Pose::new(1.0, 1.0, 0.0), 0u64);
        let exact = (config.window + config.lag) * rate + 2.0 <= EXACT_UP_TO as f64;
        // Each drawn step holds a command, of which odometry shows a share, for up to
        // 0.6 s; now and then the monitor suspends the watchdog.
        for (v, omega, share, suspend) in steps {
            let told = Command::new(v, omega);
            let did = Command::new(v * share, omega * share);
            if suspend == 0 {
                w.suspend();
                scan.history.clear();
            }
            for _ in 0..((0.6 * rate) as usize).clamp(1, 6000) {
                let t = k as f64 * dt;
                let got = w.check(t, pose, pose, Phase::Tracking, told);
                let want = scan.check(t, pose, told);
                pose = integrate(pose, did, dt);
                k += 1;
                let Some((commanded, measured)) = want else {
                    prop_assert_eq!(got, None, "t = {}", t);
                    continue;
                };
                let (c, m) = (w.commanded(), w.measured());
                if exact {
                    prop_assert_eq!((c, m), (commanded, measured), "t = {}", t);
                } else {
                    for (a, b) in [(c.v, commanded.v), (c.omega, commanded.omega), (m.v, measured.v), (m.omega, measured.omega)] {
                        prop_assert!((a - b).abs() < 1e-9, "t = {}: {} vs {}", t, a, b);
                    }
                }
                let (speed, turn) = margins(&config, commanded, measured);
                if speed.abs().min(turn.abs()) > 1e-9 || exact {
                    prop_assert_eq!(got.is_some(), speed < 0.0 || turn < 0.0, "t = {}", t);
                }
            }
        }
    }
}

/// The cost of a check does not grow with the control rate: at 10 kHz a window holds
/// 6500 periods, and summing them afresh each period made a check ~100 times dearer
/// than at 20 Hz. Timing, so not run by default:
/// `cargo test -p control --release -- --ignored check_costs_the_same`.
#[test]
#[ignore = "timing"]
fn check_costs_the_same_at_any_rate() {
    let per_check = |rate: f64| {
        let mut w = Watchdog::new(config());
        let c = Command::new(0.2, 0.3);
        let mut pose = Pose::new(1.0, 1.0, 0.0);
        let n = 200_000;
        let start = std::time::Instant::now();
        for k in 0..n {
            let t = k as f64 / rate;
            std::hint::black_box(w.check(t, pose, pose, Phase::Tracking, c));
            pose = integrate(pose, c, 1.0 / rate);
        }
        start.elapsed().as_secs_f64() / f64::from(n)
    };
    let (slow, fast) = (per_check(20.0), per_check(10_000.0));
    assert!(
        fast < 4.0 * slow,
        "{:.2} µs per check at 10 kHz, {:.2} µs at 20 Hz",
        fast * 1e6,
        slow * 1e6
    );
}
