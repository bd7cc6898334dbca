//! What clearance is worth: the cost over the distance to obstacles that makes a planner
//! keep off the inflation band where room allows (Nav2's Smac planners price the
//! inflation layer's gradient the same way).
//!
//! A path's cost is its length plus, for every metre driven, `weight × half / (half + c)`
//! metres, where c ≥ 0 is the clearance of the (inflated) disk there. So a metre driven
//! against the band costs `1 + weight`, one `half` metres off it `1 + weight / 2`, and
//! the price keeps falling, as `1 / c`, however far the path keeps: steep near the band,
//! where a few centimetres decide whether a drift or a person turns into a stop, and
//! still felt a metre off, so a wide aisle is driven down its middle. `weight = 0` is the
//! shortest path, today's planners exactly.
//!
//! Why this shape: on the shared maps (`diffbot bench --pairs 50`, docs/maps.md) a penalty
//! that fades to nothing at a fixed reach either left the narrow TurtleBot3 arena's
//! paths grazing (a gentle slope near the band) or Nav2's 100 m map's paths hugging its
//! aisles' sides (a short reach); this one met the clearance targets on both at once.
//!
//! ```
//! use geometry::{ClearanceCost, World};
//! use model::{Command, Motion, Pose};
//! let hall = World::new(10.0, 1.0, vec![]).unwrap();
//! let cost = ClearanceCost::DEFAULT;
//! let along = |y: f64| cost.extra(&hall, 0.2, Pose::new(1.0, y, 0.0), &[Motion::new(Command::new(1.0, 0.0), 8.0)]);
//! // The middle (0.3 m from both walls) is cheaper than hugging one (0.05 m).
//! assert!(along(0.5) < along(0.25));
//! assert_eq!(ClearanceCost::OFF.extra(&hall, 0.2, Pose::new(1.0, 0.25, 0.0), &[]), 0.0);
//! ```

use model::{Motion, Pose, integrate};

use crate::World;

/// How much clearance is worth to a planner; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClearanceCost {
    /// Extra metres of cost per metre driven against the inflation band (≥ 0; 0 is off).
    pub weight: f64,
    /// Clearance (m, > 0) at which the extra cost is half the weight.
    pub half: f64,
}

/// Travel between the clearance samples of [`ClearanceCost::extra`] (m).
pub const COST_SPACING: f64 = 0.05;

impl Default for ClearanceCost {
    /// [`ClearanceCost::OFF`].
    fn default() -> Self {
        Self::OFF
    }
}

impl ClearanceCost {
    /// The shortest path: no clearance cost at all.
    pub const OFF: Self = Self {
        weight: 0.0,
        half: Self::DEFAULT.half,
    };

    /// The cost on maps unless a scenario says otherwise: a metre against the band costs
    /// 7, one 10 cm off it 4, one a metre off 1.55. Chosen on `diffbot bench --pairs 50`
    /// of the TurtleBot3 world, the depot and Nav2's 100 m map (docs/maps.md).
    pub const DEFAULT: Self = Self {
        weight: 6.0,
        half: 0.1,
    };

    /// Whether the cost is the length alone.
    pub fn is_off(&self) -> bool {
        self.weight == 0.0
    }

    /// Extra cost per metre driven at clearance `c` (m; below 0 counts as 0).
    pub fn penalty(&self, c: f64) -> f64 {
        if self.is_off() {
            return 0.0;
        }
        self.weight * self.half / (self.half + c.max(0.0))
    }

    /// Cost per metre driven at clearance `c`: 1 plus the penalty.
    pub fn rate(&self, c: f64) -> f64 {
        1.0 + self.penalty(c)
    }

    /// The extra cost (m) of driving `motions` from `start` with a disk of `radius`: the
    /// penalty integrated over their length by the trapezoid rule, a sample every
    /// [`COST_SPACING`] metres at most. Turns in place cover no ground and cost nothing
    /// here (their price is their time).
    pub fn extra(&self, world: &World, radius: f64, start: Pose, motions: &[Motion]) -> f64 {
        if self.is_off() {
            return 0.0;
        }
        let at = |p: Pose| self.penalty(world.clearance(p.x, p.y, radius));
        let mut pose = start;
        let mut total = 0.0;
        for m in motions {
            let len = (m.command.v * m.duration).abs();
            if len > 0.0 {
                let n = (len / COST_SPACING).ceil().clamp(1.0, 1e6) as usize;
                let step = len / n as f64;
                let mut last = at(pose);
                for k in 1..=n {
                    let here = at(integrate(pose, m.command, m.duration * k as f64 / n as f64));
                    total += 0.5 * (last + here) * step;
                    last = here;
                }
            }
            pose = integrate(pose, m.command, m.duration);
        }
        total
    }

    /// Checks both fields.
    ///
    /// # Errors
    /// `(field, problem)` for a weight that is negative or not finite, or a half-distance
    /// that is not a positive finite number.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if !(self.weight.is_finite() && self.weight >= 0.0) {
            return Err((
                "clearance_weight",
                format!("must be a finite number of at least 0, got {}", self.weight),
            ));
        }
        if !(self.half.is_finite() && self.half > 0.0) {
            return Err((
                "clearance_half",
                format!("must be a positive finite number, got {}", self.half),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::Command;

    #[test]
    fn the_penalty_is_the_weight_at_the_band_and_halves_at_half() {
        let c = ClearanceCost {
            weight: 3.0,
            half: 0.5,
        };
        assert_eq!(c.penalty(-0.1), 3.0);
        assert_eq!(c.penalty(0.0), 3.0);
        assert!((c.penalty(0.5) - 1.5).abs() < 1e-12);
        assert!((c.penalty(1.5) - 0.75).abs() < 1e-12);
        assert!(c.penalty(10.0) < c.penalty(5.0));
        assert_eq!(ClearanceCost::OFF.penalty(-1.0), 0.0);
        assert_eq!(ClearanceCost::OFF.rate(0.0), 1.0);
    }

    #[test]
    fn a_straight_at_constant_clearance_costs_its_length_times_the_penalty() {
        // 1 m wide hall, disk 0.2: along y = 0.3 the clearance is 0.1 everywhere.
        let hall = World::new(10.0, 1.0, vec![]).unwrap();
        let c = ClearanceCost::DEFAULT;
        let start = Pose::new(2.0, 0.3, 0.0);
        let drive = [Motion::new(Command::new(0.5, 0.0), 8.0)];
        let expected = 4.0 * c.penalty(0.1);
        assert!((c.extra(&hall, 0.2, start, &drive) - expected).abs() < 1e-9);
        // Turning in place adds nothing, before or after.
        let turn = Motion::new(Command::new(0.0, 1.0), 3.0);
        assert_eq!(c.extra(&hall, 0.2, start, &[turn]), 0.0);
        let both = c.extra(&hall, 0.2, start, &[turn, turn]);
        assert_eq!(both, 0.0);
    }

    #[test]
    fn the_middle_of_a_hall_is_the_cheapest_line() {
        let hall = World::new(10.0, 2.0, vec![]).unwrap();
        let c = ClearanceCost::DEFAULT;
        let drive = [Motion::new(Command::new(1.0, 0.0), 6.0)];
        let at = |y: f64| c.extra(&hall, 0.3, Pose::new(2.0, y, 0.0), &drive);
        let middle = at(1.0);
        for k in 1..20 {
            let y = 0.3 + 1.4 * k as f64 / 20.0;
            assert!(at(y) >= middle - 1e-12, "y = {y}");
        }
    }

    #[test]
    fn validation_names_the_field() {
        let bad = ClearanceCost {
            weight: -1.0,
            half: 1.0,
        };
        assert_eq!(bad.validate().unwrap_err().0, "clearance_weight");
        let bad = ClearanceCost {
            weight: f64::NAN,
            half: 1.0,
        };
        assert_eq!(bad.validate().unwrap_err().0, "clearance_weight");
        let bad = ClearanceCost {
            weight: 1.0,
            half: 0.0,
        };
        assert_eq!(bad.validate().unwrap_err().0, "clearance_half");
        assert!(ClearanceCost::DEFAULT.validate().is_ok());
        assert!(ClearanceCost::OFF.validate().is_ok());
    }
}
