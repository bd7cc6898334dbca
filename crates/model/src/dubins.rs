//! Dubins curves: the shortest paths between two poses for a car that only drives forward
//! with turning radius at least ρ (Dubins 1957). Each is one of six words of three
//! segments — L (left arc), R (right arc), S (straight) — LSL, RSR, LSR, RSL, RLR, LRL.
//!
//! Formulas from the normalized form of Shkel & Lumelsky (2001): distances are divided by
//! ρ, the frame is turned so the goal lies on the x axis, and each word has a closed
//! form for its three segment lengths. Every word's result is checked in the tests by
//! driving its segments with [`crate::integrate`] and landing on the goal pose.

use std::f64::consts::TAU;

use crate::{Command, Motion, Pose, integrate};

/// The six Dubins words.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Word {
    /// Left, straight, left.
    Lsl,
    /// Right, straight, right.
    Rsr,
    /// Left, straight, right.
    Lsr,
    /// Right, straight, left.
    Rsl,
    /// Right, left, right.
    Rlr,
    /// Left, right, left.
    Lrl,
}

impl Word {
    /// All six.
    pub const ALL: [Word; 6] = [
        Word::Lsl,
        Word::Rsr,
        Word::Lsr,
        Word::Rsl,
        Word::Rlr,
        Word::Lrl,
    ];

    /// Turn direction of each segment: +1 left, −1 right, 0 straight.
    pub fn turns(self) -> [f64; 3] {
        match self {
            Word::Lsl => [1.0, 0.0, 1.0],
            Word::Rsr => [-1.0, 0.0, -1.0],
            Word::Lsr => [1.0, 0.0, -1.0],
            Word::Rsl => [-1.0, 0.0, 1.0],
            Word::Rlr => [-1.0, 1.0, -1.0],
            Word::Lrl => [1.0, -1.0, 1.0],
        }
    }
}

/// One Dubins curve: from `start`, three segments of the given lengths (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dubins {
    /// Start pose.
    pub start: Pose,
    /// Turning radius (m).
    pub rho: f64,
    /// The word.
    pub word: Word,
    /// Segment lengths (m).
    pub lengths: [f64; 3],
}

fn m2pi(a: f64) -> f64 {
    a.rem_euclid(TAU)
}

/// Normalized segment lengths (t, p, q) of `word`, or `None` when the word cannot join
/// the poses.
fn word_lengths(word: Word, alpha: f64, beta: f64, d: f64) -> Option<[f64; 3]> {
    let (sa, ca, sb, cb) = (alpha.sin(), alpha.cos(), beta.sin(), beta.cos());
    let cab = (alpha - beta).cos();
    match word {
        Word::Lsl => {
            let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);
            if p2 < 0.0 {
                return None;
            }
            let tmp = (cb - ca).atan2(d + sa - sb);
            Some([m2pi(tmp - alpha), p2.sqrt(), m2pi(beta - tmp)])
        }
        Word::Rsr => {
            let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);
            if p2 < 0.0 {
                return None;
            }
            let tmp = (ca - cb).atan2(d - sa + sb);
            Some([m2pi(alpha - tmp), p2.sqrt(), m2pi(tmp - beta)])
        }
        Word::Lsr => {
            let p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb);
            if p2 < 0.0 {
                return None;
            }
            let p = p2.sqrt();
            let tmp = (-ca - cb).atan2(d + sa + sb) - (-2.0f64).atan2(p);
            Some([m2pi(tmp - alpha), p, m2pi(tmp - beta)])
        }
        Word::Rsl => {
            let p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb);
            if p2 < 0.0 {
                return None;
            }
            let p = p2.sqrt();
            let tmp = (ca + cb).atan2(d - sa - sb) - 2.0f64.atan2(p);
            Some([m2pi(alpha - tmp), p, m2pi(beta - tmp)])
        }
        Word::Rlr => {
            let tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0;
            if tmp.abs() > 1.0 {
                return None;
            }
            let p = m2pi(TAU - tmp.acos());
            let t = m2pi(alpha - (ca - cb).atan2(d - sa + sb) + p / 2.0);
            Some([t, p, m2pi(alpha - beta - t + p)])
        }
        Word::Lrl => {
            let tmp = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0;
            if tmp.abs() > 1.0 {
                return None;
            }
            let p = m2pi(TAU - tmp.acos());
            let t = m2pi(-alpha - (ca - cb).atan2(d + sa - sb) + p / 2.0);
            Some([t, p, m2pi(beta - alpha - t + p)])
        }
    }
}

impl Dubins {
    /// Every word that joins `start` to `goal` with turning radius `rho`.
    pub fn all(start: Pose, goal: Pose, rho: f64) -> impl Iterator<Item = Dubins> {
        let (dx, dy) = (goal.x - start.x, goal.y - start.y);
        let d = dx.hypot(dy) / rho;
        let theta = if d > 0.0 { dy.atan2(dx) } else { 0.0 };
        let alpha = m2pi(start.theta - theta);
        let beta = m2pi(goal.theta - theta);
        Word::ALL.into_iter().filter_map(move |word| {
            word_lengths(word, alpha, beta, d).map(|l| Dubins {
                start,
                rho,
                word,
                lengths: [l[0] * rho, l[1] * rho, l[2] * rho],
            })
        })
    }

    /// The shortest Dubins curve from `start` to `goal` (ties go to the earlier word of
    /// [`Word::ALL`]). `rho` must be positive.
    pub fn shortest(start: Pose, goal: Pose, rho: f64) -> Option<Dubins> {
        Self::all(start, goal, rho).reduce(|a, b| if b.length() < a.length() { b } else { a })
    }

    /// Total length (m).
    pub fn length(&self) -> f64 {
        self.lengths.iter().sum()
    }

    /// The segments as motions at 1 m/s (so each duration in s is its length in m);
    /// zero-length segments are left out.
    pub fn motions(&self) -> impl Iterator<Item = Motion> + '_ {
        self.word
            .turns()
            .into_iter()
            .zip(self.lengths)
            .filter(|&(_, l)| l > 0.0)
            .map(|(turn, l)| Motion::new(Command::new(1.0, turn / self.rho), l))
    }

    /// The pose after `s` metres along the curve (clamped to its ends).
    pub fn pose_at(&self, s: f64) -> Pose {
        let mut left = s.clamp(0.0, self.length());
        let mut pose = self.start;
        for Motion {
            command: c,
            duration: l,
        } in self.motions()
        {
            let step = left.min(l);
            pose = integrate(pose, c, step);
            left -= step;
            if left <= 0.0 {
                break;
            }
        }
        pose
    }

    /// The first `s` metres of the curve, as motions at 1 m/s.
    pub fn truncated(&self, s: f64) -> Vec<Motion> {
        let mut left = s.max(0.0);
        let mut out = Vec::with_capacity(3);
        for m in self.motions() {
            if left <= 0.0 {
                break;
            }
            out.push(Motion::new(m.command, m.duration.min(left)));
            left -= m.duration;
        }
        out
    }

    /// The end pose, computed by driving the segments.
    pub fn end(&self) -> Pose {
        self.pose_at(self.length())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wrap_angle;
    use proptest::prelude::*;

    fn lands(d: &Dubins, goal: Pose) -> bool {
        let e = d.end();
        e.distance(&goal) < 1e-9 && wrap_angle(e.theta - goal.theta).abs() < 1e-9
    }

    #[test]
    fn straight_ahead_is_a_line() {
        let d = Dubins::shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(3.0, 0.0, 0.0), 0.5).unwrap();
        assert!((d.length() - 3.0).abs() < 1e-12, "{d:?}");
    }

    #[test]
    fn u_turn_is_a_half_circle() {
        // Facing back, one diameter to the left: a left half circle, π ρ long.
        let rho = 0.4;
        let d = Dubins::shortest(
            Pose::new(0.0, 0.0, 0.0),
            Pose::new(0.0, 2.0 * rho, std::f64::consts::PI),
            rho,
        )
        .unwrap();
        assert!(
            (d.length() - std::f64::consts::PI * rho).abs() < 1e-9,
            "{d:?}"
        );
        assert!(lands(&d, Pose::new(0.0, 2.0 * rho, std::f64::consts::PI)));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn every_word_lands_on_the_goal(x in -3.0..3.0f64, y in -3.0..3.0f64, a in -4.0..4.0f64,
                                        b in -4.0..4.0f64, rho in 0.1..1.0f64) {
            let start = Pose::new(0.3, -0.2, a);
            let goal = Pose::new(x, y, b);
            let mut any = false;
            for d in Dubins::all(start, goal, rho) {
                any = true;
                prop_assert!(lands(&d, goal), "{:?} ends at {:?}, not {:?}", d.word, d.end(), goal);
                prop_assert!(d.lengths.iter().all(|&l| l >= 0.0));
            }
            prop_assert!(any, "some word always exists");
            let best = Dubins::shortest(start, goal, rho).unwrap();
            // Never shorter than the straight-line distance.
            prop_assert!(best.length() >= start.distance(&goal) - 1e-9);
            // Far apart, at most the distance plus two full turns.
            prop_assert!(best.length() <= start.distance(&goal) + 2.0 * TAU * rho + 1e-9);
        }

        #[test]
        fn truncation_is_a_prefix(s in 0.0..5.0f64, b in -3.0..3.0f64) {
            let d = Dubins::shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(2.0, 1.0, b), 0.3).unwrap();
            let mut p = d.start;
            let mut total = 0.0;
            for m in d.truncated(s) {
                p = m.end(p);
                total += m.duration;
            }
            prop_assert!((total - s.min(d.length())).abs() < 1e-12);
            prop_assert!(p.distance(&d.pose_at(s)) < 1e-9);
        }
    }
}
