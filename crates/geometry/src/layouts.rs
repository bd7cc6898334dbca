//! The two seed layouts of contract §3 (report §2.2), for tests and benchmarks. The
//! scenario files `scenarios/seed-1.toml` and `scenarios/seed-2.toml` are the source of
//! truth; a test in `scenario` checks that they load to exactly these worlds.

use std::f64::consts::FRAC_PI_4;

use crate::{Obstacle, World};

/// `seed-1`: two cylinders and a box; the goal (9, 9) sits behind the box.
pub fn seed1() -> World {
    World::new(
        10.0,
        10.0,
        vec![
            Obstacle::cylinder([4.0, 4.0], 0.5).expect("valid"),
            Obstacle::cylinder([6.3, 6.6], 0.5).expect("valid"),
            Obstacle::rectangle([8.25, 7.6], [2.5, 1.0], 0.0).expect("valid"),
        ],
    )
    .expect("valid")
}

/// `seed-2`: a box at −45° across the diagonal, flanked by two cylinders.
pub fn seed2() -> World {
    World::new(
        10.0,
        10.0,
        vec![
            Obstacle::rectangle([5.0, 5.0], [2.5, 1.0], -FRAC_PI_4).expect("valid"),
            Obstacle::cylinder([3.0, 7.0], 0.5).expect("valid"),
            Obstacle::cylinder([7.0, 3.0], 0.5).expect("valid"),
        ],
    )
    .expect("valid")
}
