//! What a differential drive can do and a car cannot: turn in place. The planners join
//! poses by turning to face the target, driving straight and turning to its heading, and
//! price a turn by its time: at ω_max = v_max / ρ, turning φ rad takes as long as driving
//! ρφ metres, so a path's cost is its length plus ρ per radian turned in place.
//!
//! Motions here are in the unit-speed form of Dubins curves: a straight of d metres lasts
//! d s at 1 m/s, a turn of φ rad lasts φ s at 1 rad/s; timing gives them real speeds.

use model::{Command, Motion, Pose, wrap_angle};

/// The cost of `motions` in metres of driving time: their length, plus ρ for every
/// radian turned in place.
pub fn time_cost(motions: &[Motion], rho: f64) -> f64 {
    motions
        .iter()
        .map(|m| {
            if m.command.v == 0.0 {
                rho * (m.command.omega * m.duration).abs()
            } else {
                (m.command.v * m.duration).abs()
            }
        })
        .sum()
}

/// A turn in place by `angle` (wrapped), or nothing for no turn.
fn turn(angle: f64, out: &mut Vec<Motion>) {
    let a = wrap_angle(angle);
    if a != 0.0 {
        out.push(Motion::new(Command::new(0.0, 1.0f64.copysign(a)), a.abs()));
    }
}

/// Turn in place to face `to`, then drive straight towards it for at most `reach` metres.
pub fn turn_and_drive(from: Pose, to: [f64; 2], reach: f64) -> Vec<Motion> {
    let (dx, dy) = (to[0] - from.x, to[1] - from.y);
    let mut out = Vec::with_capacity(2);
    let d = dx.hypot(dy).min(reach);
    if d > 0.0 {
        turn(dy.atan2(dx) - from.theta, &mut out);
        out.push(Motion::new(Command::new(1.0, 0.0), d));
    }
    out
}

/// Turn to face `to`, drive straight to it and turn to its heading.
pub fn turn_drive_turn(from: Pose, to: Pose) -> Vec<Motion> {
    let mut out = turn_and_drive(from, [to.x, to.y], f64::INFINITY);
    let facing = model::drive(from, &out).theta;
    turn(to.theta - facing, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turning_round_costs_half_a_circle_of_radius_rho() {
        let from = Pose::new(0.0, 0.0, 0.0);
        let to = Pose::new(-1.0, 0.0, std::f64::consts::PI);
        let m = turn_drive_turn(from, to);
        let end = model::drive(from, &m);
        assert!(end.distance(&to) < 1e-12 && wrap_angle(end.theta - to.theta).abs() < 1e-12);
        assert_eq!(m.len(), 2);
        assert!((time_cost(&m, 0.143) - (1.0 + 0.143 * std::f64::consts::PI)).abs() < 1e-12);
    }
}
