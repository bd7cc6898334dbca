use crate::Command;

/// The physical numbers of a differential-drive robot.
///
/// The footprint radius is the truth a simulated run is judged by (did it touch?); the
/// inflation radius is the larger radius the planner grows obstacles by (report §2.2), so
/// the controller has `inflation − footprint_radius` of room for error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robot {
    /// Wheel radius r (m).
    pub wheel_radius: f64,
    /// Distance between the wheel centres d (m).
    pub wheel_separation: f64,
    /// Largest driving velocity, and largest rim speed of either wheel (m/s).
    pub v_max: f64,
    /// Largest steering velocity (rad/s).
    pub omega_max: f64,
    /// Radius of the disk that contains the robot (m).
    pub footprint_radius: f64,
    /// Radius the planner inflates obstacles by (m).
    pub inflation: f64,
}

/// A robot description that cannot describe a robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// A quantity that must be a positive finite number is not.
    #[error("{field} must be a positive finite number, got {value}")]
    NotPositive {
        /// Field name, as in the scenario file.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The planner would plan closer to obstacles than the robot is wide.
    #[error("inflation ({inflation} m) is smaller than the footprint radius ({footprint} m)")]
    InflationBelowFootprint {
        /// Inflation radius (m).
        inflation: f64,
        /// Footprint radius (m).
        footprint: f64,
    },
}

impl Robot {
    /// ROBOTIS TurtleBot3 Waffle: r = 0.033 m and d = 0.287 m from its e-manual; v_max and
    /// ω_max from report table 1.1; the 0.22 m footprint radius from report §1.2 and the
    /// 0.30 m inflation from report §2.2.
    pub const TURTLEBOT3_WAFFLE: Robot = Robot {
        wheel_radius: 0.033,
        wheel_separation: 0.287,
        v_max: 0.26,
        omega_max: 1.82,
        footprint_radius: 0.22,
        inflation: 0.30,
    };

    /// Checks that every quantity is positive and finite and that the inflation covers the
    /// footprint.
    ///
    /// # Errors
    /// [`RobotError`] naming the first quantity that is wrong.
    pub fn validate(&self) -> Result<(), RobotError> {
        for (field, value) in [
            ("wheel_radius", self.wheel_radius),
            ("wheel_separation", self.wheel_separation),
            ("v_max", self.v_max),
            ("omega_max", self.omega_max),
            ("footprint_radius", self.footprint_radius),
            ("inflation", self.inflation),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(RobotError::NotPositive { field, value });
            }
        }
        if self.inflation < self.footprint_radius {
            return Err(RobotError::InflationBelowFootprint {
                inflation: self.inflation,
                footprint: self.footprint_radius,
            });
        }
        Ok(())
    }

    /// Wheel angular speeds (ω_r, ω_l) in rad/s that produce `command` (report §1.1.1,
    /// inverted).
    pub fn wheel_speeds(&self, command: Command) -> (f64, f64) {
        let half = 0.5 * self.wheel_separation;
        (
            (command.v + command.omega * half) / self.wheel_radius,
            (command.v - command.omega * half) / self.wheel_radius,
        )
    }

    /// The command produced by wheel angular speeds (ω_r, ω_l): v = r(ω_r + ω_l)/2,
    /// ω = r(ω_r − ω_l)/d (report §1.1.1).
    pub fn command_from_wheels(&self, right: f64, left: f64) -> Command {
        Command::new(
            self.wheel_radius * (right + left) / 2.0,
            self.wheel_radius * (right - left) / self.wheel_separation,
        )
    }

    /// Rim speed of the faster wheel, |v| + |ω| d/2 (m/s).
    pub fn rim_speed(&self, command: Command) -> f64 {
        command.v.abs() + command.omega.abs() * 0.5 * self.wheel_separation
    }

    /// Largest steering velocity the wheels allow: spinning in place, 2 v_max / d, or
    /// ω_max when that is smaller.
    pub fn omega_limit(&self) -> f64 {
        self.omega_max.min(2.0 * self.v_max / self.wheel_separation)
    }

    /// True when the base can execute `command`: |v| ≤ v_max, |ω| ≤ ω_max and both rims
    /// within v_max (the diamond of contract §2). `slack` absorbs rounding (m/s).
    pub fn is_drivable(&self, command: Command, slack: f64) -> bool {
        command.v.abs() <= self.v_max + slack
            && command.omega.abs() <= self.omega_max + slack
            && self.rim_speed(command) <= self.v_max + slack
    }

    /// The largest factor s ≤ 1 such that `command.scaled(s)` is drivable: the same curve
    /// (v/ω kept), driven as fast as the wheels allow.
    pub fn drivable_scale(&self, command: Command) -> f64 {
        let mut s: f64 = 1.0;
        if command.v.abs() > self.v_max {
            s = s.min(self.v_max / command.v.abs());
        }
        if command.omega.abs() > self.omega_max {
            s = s.min(self.omega_max / command.omega.abs());
        }
        let rim = self.rim_speed(command);
        if rim > self.v_max {
            s = s.min(self.v_max / rim);
        }
        s
    }

    /// What the base does with a command: v clipped to ±v_max and ω to ±ω_max (the
    /// report's velocity limits, each clipped on its own as its ROS node did), then each
    /// wheel clipped to the rim-speed limit v_max / r as the motor controllers do.
    /// Clipping the wheels separately can change the curvature; that is the real base's
    /// behaviour, which the report's controller has to live with.
    pub fn saturate(&self, command: Command) -> Command {
        let v = command.v.clamp(-self.v_max, self.v_max);
        let omega = command.omega.clamp(-self.omega_max, self.omega_max);
        let limit = self.v_max / self.wheel_radius;
        let (right, left) = self.wheel_speeds(Command::new(v, omega));
        self.command_from_wheels(right.clamp(-limit, limit), left.clamp(-limit, limit))
    }
}

impl Default for Robot {
    fn default() -> Self {
        Self::TURTLEBOT3_WAFFLE
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const W: Robot = Robot::TURTLEBOT3_WAFFLE;

    #[test]
    fn waffle_is_valid() {
        assert_eq!(W.validate(), Ok(()));
        let bad = Robot {
            inflation: 0.1,
            ..W
        };
        assert!(matches!(
            bad.validate(),
            Err(RobotError::InflationBelowFootprint { .. })
        ));
        let nan = Robot {
            wheel_radius: f64::NAN,
            ..W
        };
        assert!(matches!(
            nan.validate(),
            Err(RobotError::NotPositive {
                field: "wheel_radius",
                ..
            })
        ));
    }

    #[test]
    fn report_turning_primitive_overdrives_the_outer_wheel() {
        // contract §2: v = 0.26 with ω = 1.82 asks the outer rim for about 0.52 m/s.
        let c = Command::new(0.26, 1.82);
        assert!((W.rim_speed(c) - (0.26 + 1.82 * 0.1435)).abs() < 1e-15);
        assert!(!W.is_drivable(c, 1e-9));
        let s = W.drivable_scale(c);
        let scaled = c.scaled(s);
        assert!((W.rim_speed(scaled) - 0.26).abs() < 1e-15);
        assert!((scaled.v / scaled.omega - 0.26 / 1.82).abs() < 1e-15);
        // The same arc at about half the speed.
        assert!((scaled.v - 0.1297).abs() < 1e-3);
    }

    #[test]
    fn straight_full_speed_is_drivable() {
        assert!(W.is_drivable(Command::new(0.26, 0.0), 0.0));
        assert_eq!(W.drivable_scale(Command::new(0.26, 0.0)), 1.0);
        assert!((W.omega_limit() - 2.0 * 0.26 / 0.287).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn wheel_mapping_round_trips(v in -1.0..1.0f64, w in -5.0..5.0f64) {
            let (r, l) = W.wheel_speeds(Command::new(v, w));
            let back = W.command_from_wheels(r, l);
            prop_assert!((back.v - v).abs() < 1e-12 && (back.omega - w).abs() < 1e-12);
        }

        #[test]
        fn saturated_commands_are_drivable(v in -2.0..2.0f64, w in -8.0..8.0f64) {
            let s = W.saturate(Command::new(v, w));
            prop_assert!(W.is_drivable(s, 1e-12), "{s:?}");
            let scaled = Command::new(v, w).scaled(W.drivable_scale(Command::new(v, w)));
            prop_assert!(W.is_drivable(scaled, 1e-12));
        }

        #[test]
        fn drivable_commands_pass_saturation_unchanged(v in -0.13..0.13f64, w in -0.9..0.9f64) {
            let c = Command::new(v, w);
            prop_assume!(W.is_drivable(c, 0.0));
            let s = W.saturate(c);
            prop_assert!((s.v - v).abs() < 1e-12 && (s.omega - w).abs() < 1e-12);
        }
    }
}
