//! Timing within a budget: a path with more rows than allowed is refused before any row is
//! made, and the clock is asked while the rows are made, not only at the start.
use model::{Command, Motion, Pose, Robot};
use trajectory::{
    Budget, MAX_SAMPLES, Profile, TimingError, try_time_path, try_time_profiled_from,
};

const ROBOT: Robot = Robot::TURTLEBOT3_WAFFLE;

/// `metres` straight on at a drivable 0.25 m/s (every length here is exact in binary).
fn straight(metres: f64) -> Vec<Motion> {
    vec![Motion::new(Command::new(0.25, 0.0), 4.0 * metres)]
}

fn both(
    motions: &[Motion],
    spacing: f64,
    budget: &mut Budget<'_>,
) -> [Result<usize, TimingError>; 2] {
    let start = Pose::new(0.0, 0.0, 0.0);
    let flat =
        try_time_path(start, motions, &ROBOT, spacing, budget).map(|(p, _)| p.samples().len());
    let profiled = try_time_profiled_from(
        start,
        motions,
        &ROBOT,
        spacing,
        &Profile::DEFAULT,
        0.0,
        budget,
    )
    .map(|p| p.samples().len());
    [flat, profiled]
}

#[test]
fn a_path_with_more_rows_than_allowed_is_refused_before_it_is_sampled() {
    // 1 m at 1/16 m: 16 steps and the final row.
    let calls = std::cell::Cell::new(0);
    let mut clock = || {
        calls.set(calls.get() + 1);
        true
    };
    let mut budget = Budget {
        max_samples: 17,
        keep_going: Some(&mut clock),
    };
    assert_eq!(
        both(&straight(1.0), 0.0625, &mut budget).map(Result::unwrap),
        [17, 17]
    );
    budget.max_samples = 16;
    for r in both(&straight(1.0), 0.0625, &mut budget) {
        assert_eq!(
            r,
            Err(TimingError::TooManySamples {
                needed: 17,
                max: 16
            })
        );
    }
    // A kilometre at a micrometre: a billion rows, refused without allocating them.
    let mut budget = Budget::new(&mut clock);
    for r in both(&straight(1000.0), 1e-6, &mut budget) {
        assert!(
            matches!(r, Err(TimingError::TooManySamples { max: MAX_SAMPLES, needed }) if needed > 999_000_000),
            "{r:?}"
        );
    }
}

#[test]
fn the_clock_is_asked_while_the_rows_are_made() {
    let start = Pose::new(0.0, 0.0, 0.0);
    let path = straight(1000.0);
    // 128 001 rows; the clock runs out on its fourth look: three looks after the start.
    for flat in [true, false] {
        let calls = std::cell::Cell::new(0);
        let mut clock = || {
            calls.set(calls.get() + 1);
            calls.get() < 4
        };
        let mut budget = Budget::new(&mut clock);
        let r = if flat {
            try_time_path(start, &path, &ROBOT, 0.0078125, &mut budget).map(|_| ())
        } else {
            try_time_profiled_from(
                start,
                &path,
                &ROBOT,
                0.0078125,
                &Profile::DEFAULT,
                0.0,
                &mut budget,
            )
            .map(|_| ())
        };
        assert_eq!(r, Err(TimingError::Stopped));
        assert_eq!(calls.get(), 4);
    }
    // Unlimited, the same path is timed in full.
    let mut budget = Budget::unlimited();
    assert_eq!(
        both(&path, 0.0078125, &mut budget).map(Result::unwrap),
        [128_001, 128_001]
    );
}
