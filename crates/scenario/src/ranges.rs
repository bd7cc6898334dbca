//! The accepted range of every number a scenario file can hold: physically sensible for a
//! mobile robot, and small enough that no accepted file asks for unbounded work. The
//! docs/reference.md table lists the same ranges; a test keeps the two in step.

/// One field's range: `lo` to `hi`, `lo` itself allowed only when `closed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Dotted field name; `[]` stands for any index.
    pub field: &'static str,
    /// Smallest value.
    pub lo: f64,
    /// Whether `lo` itself is accepted.
    pub closed: bool,
    /// Largest value (accepted).
    pub hi: f64,
}

const fn open(field: &'static str, lo: f64, hi: f64) -> Range {
    Range {
        field,
        lo,
        closed: false,
        hi,
    }
}

const fn closed(field: &'static str, lo: f64, hi: f64) -> Range {
    Range {
        field,
        lo,
        closed: true,
        hi,
    }
}

/// Largest room side (m), a map's too: Nav2's large planner benchmark maps are 100 m.
pub const MAX_ROOM: f64 = ros_map::MAX_EXTENT;
/// Most obstacles in one scenario.
pub const MAX_OBSTACLES: usize = 10_000;
/// Most vertices of one polygon (and waypoints of one walker).
pub const MAX_VERTICES: usize = 1000;
/// Most walkers in one scenario.
pub const MAX_WALKERS: usize = 100;

/// Every range; see the module documentation.
pub const RANGES: &[Range] = &[
    open("room.width", 0.0, MAX_ROOM),
    open("room.height", 0.0, MAX_ROOM),
    closed("start.x", -1e6, 1e6),
    closed("start.y", -1e6, 1e6),
    closed("start.theta", -1e6, 1e6),
    closed("goal.x", -1e6, 1e6),
    closed("goal.y", -1e6, 1e6),
    closed("goal.theta", -1e6, 1e6),
    open("goal.tolerance", 0.0, 10.0),
    open("robot.inflation", 0.0, 10.0),
    open("robot.footprint_radius", 0.0, 10.0),
    closed("robot.v_max", 0.01, 10.0),
    closed("robot.omega_max", 0.01, 20.0),
    closed("robot.wheel_radius", 0.001, 1.0),
    closed("robot.wheel_separation", 0.01, 5.0),
    closed("obstacles[].center", -1e6, 1e6),
    open("obstacles[].radius", 0.0, MAX_ROOM),
    open("obstacles[].size", 0.0, 2.0 * MAX_ROOM),
    closed("obstacles[].yaw", -1e6, 1e6),
    closed("obstacles[].vertices[]", -1e6, 1e6),
    open("obstacles[].height", 0.0, 1000.0),
    open("walkers[].radius", 0.0, 10.0),
    closed("walkers[].speed", 0.0, 5.0),
    closed("walkers[].waypoints[]", -1e6, 1e6),
    closed("planner.max_iterations", 1.0, 1e8),
    closed("planner.seed", 0.0, u64::MAX as f64),
    closed("planner.sample_spacing", 1e-3, 10.0),
    closed("planner.p_forward", 0.0, 1.0),
    closed("planner.rho", 1e-3, 100.0),
    closed("planner.goal_bias", 0.0, 0.99),
    closed("planner.extend", 0.01, 100.0),
    closed("planner.star_iterations", 1.0, 1e8),
    closed("planner.time_limit", 0.001, 86_400.0),
    closed("planner.clearance_weight", 0.0, 50.0),
    open("planner.speed_factor", 0.0, 1.0),
    open("planner.acceleration", 0.0, 100.0),
    open("planner.angular_acceleration", 0.0, 1000.0),
    open("controller.io_k1", 0.0, 1000.0),
    open("controller.io_k2", 0.0, 1000.0),
    open("controller.kx", 0.0, 1e4),
    open("controller.ky", 0.0, 1e4),
    open("controller.ktheta", 0.0, 1e4),
    open("controller.b", 0.0, 1.0),
    open("controller.b_min", 0.0, 1.0),
    open("controller.posture_k1", 0.0, 1000.0),
    open("controller.posture_k2", 0.0, 1000.0),
    closed("controller.posture_k3", -1000.0, 1000.0),
    open("controller.position_tolerance", 0.0, 1.0),
    open("controller.heading_tolerance", 0.0, std::f64::consts::PI),
    closed("sim.rate_hz", 1.0, 10_000.0),
    closed("sim.physics_hz", 1.0, 100_000.0),
    open("sim.posture_timeout", 0.0, 3600.0),
    closed("sim.motor_time_constant", 0.0, 10.0),
    closed("sim.wheel_acceleration", 0.0, 1e4),
    closed("sim.latency_periods", 0.0, 1000.0),
    closed("sim.encoder_ticks_per_rev", 0.0, 1e7),
    closed("sim.encoder_noise", 0.0, 1000.0),
    closed("sim.slip", 0.0, 0.5),
    open("sim.mass", 0.0, 1000.0),
    open("sim.inertia", 0.0, 1000.0),
    open("sim.wheel_inertia", 0.0, 10.0),
    open("sim.torque_limit", 0.0, 1000.0),
    open("sim.friction", 0.0, 10.0),
    open("sim.longitudinal_stiffness", 0.0, 1e6),
    open("sim.lateral_stiffness", 0.0, 1e6),
    open("sim.drive_load", 0.0, 1.0),
    closed("sim.tyre_radius_error", -0.49, 0.49),
    closed("sim.fault_at", 0.0, 86_400.0),
    open("sim.fault_duration", 0.0, 86_400.0),
    closed("sim.fault_strength", 0.0, 100.0),
    closed("navigation.max_iterations", 1.0, 1e8),
    open("navigation.window", 0.0, 100.0),
    closed("navigation.resolution", 0.01, 1.0),
    closed("navigation.plan_margin", 0.0, 1.0),
    open("navigation.lead", 0.0, 10.0),
    open("navigation.recovery_after", 0.0, 600.0),
    closed("navigation.backup_distance", 0.0, 5.0),
    open("navigation.backup_speed", 0.0, 1.0),
    closed("navigation.max_recoveries", 0.0, 100.0),
    open("navigation.timeout_factor", 0.0, 100.0),
    closed("localization.initial_std[]", 0.0, 1000.0),
    closed("localization.min_particles", 1.0, 1e6),
    closed("localization.max_particles", 1.0, 1e6),
    closed("localization.global_particles", 1.0, 1e6),
    open("localization.pf_err", 0.0, 1.0),
    open("localization.pf_z", 0.5, 0.999_999),
    closed("localization.z_hit", 0.0, 1.0),
    closed("localization.z_rand", 0.0, 1.0),
    open("localization.sigma_hit", 0.0, 10.0),
    open("localization.laser_likelihood_max_dist", 0.0, 100.0),
    closed("localization.max_beams", 1.0, 65_536.0),
    closed("localization.update_min_d", 0.0, 100.0),
    closed("localization.update_min_a", 0.0, std::f64::consts::TAU),
    closed("localization.resample_interval", 1.0, 1000.0),
    closed("localization.alpha1", 0.0, 100.0),
    closed("localization.alpha2", 0.0, 100.0),
    closed("localization.alpha3", 0.0, 100.0),
    closed("localization.alpha4", 0.0, 100.0),
    closed("localization.recovery_alpha_slow", 0.0, 1.0),
    closed("localization.recovery_alpha_fast", 0.0, 1.0),
    open("localization.beam_skip_distance", 0.0, 10.0),
    closed("localization.beam_skip_threshold", 0.0, 1.0),
    closed("localization.beam_skip_error_threshold", 0.0, 1.0),
];

/// Checks `value` against the range of the field at `path`, as a flag or an API that
/// overrides that field must (the message says the range).
///
/// # Panics
/// When `path` names no field with a range: a caller's mistake, not its user's.
pub fn check(path: &str, value: f64) -> Result<(), String> {
    of(path)
        .unwrap_or_else(|| panic!("{path} has no range"))
        .check(value)
}

/// The range of the field at dotted path `path` (indices ignored).
pub fn of(path: &str) -> Option<&'static Range> {
    let mut general = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                general.push_str("[]");
            }
            ']' => in_index = false,
            _ if in_index => {}
            _ => general.push(c),
        }
    }
    RANGES.iter().find(|r| r.field == general)
}

impl Range {
    /// Why `value` is out of range, if it is.
    pub fn check(&self, value: f64) -> Result<(), String> {
        let above = if self.closed {
            value >= self.lo
        } else {
            value > self.lo
        };
        if above && value <= self.hi {
            return Ok(());
        }
        Err(format!(
            "must lie in {}, got {}",
            self.describe(),
            model::readable(value)
        ))
    }

    /// The range as docs/reference.md writes it: `(0, 10]` or `[1, 10]`.
    pub fn describe(&self) -> String {
        let lo = if self.closed { '[' } else { '(' };
        format!("{lo}{}, {}]", number(self.lo), number(self.hi))
    }
}

/// A bound in plain form (no 300-digit floats).
fn number(x: f64) -> String {
    if x == u64::MAX as f64 {
        "2^64 − 1".to_string()
    } else if x.abs() >= 1e5 && x == x.trunc() {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_do_not_matter_and_bounds_are_checked() {
        assert_eq!(
            of("obstacles[12].radius").unwrap().field,
            "obstacles[].radius"
        );
        assert_eq!(
            of("obstacles[0].vertices[7]").unwrap().field,
            "obstacles[].vertices[]"
        );
        let r = of("room.width").unwrap();
        assert!(r.check(0.0).is_err() && r.check(1e-9).is_ok() && r.check(1000.0).is_ok());
        assert!(r.check(1000.1).is_err());
        assert_eq!(r.describe(), "(0, 1000]");
        assert!(of("sim.rate_hz").unwrap().check(1.0).is_ok());
        assert!(of("nowhere").is_none());
    }

    #[test]
    fn the_readme_lists_every_range() {
        let readme = include_str!("../../../docs/reference.md");
        for r in RANGES {
            let row = format!("| `{}` | {} |", r.field, r.describe());
            assert!(
                readme.contains(&row),
                "docs/reference.md lacks the row {row}"
            );
        }
    }
}
