//! Driving to localize: where turning in place has not told the robot where it is, it
//! drives short straight legs, so that the filter weighs scans from new places. Whether
//! a leg is free is judged from the raw scans alone, never from the estimate; among the
//! free ones it prefers ground it has not seen from, what its lidar sees, and where two
//! rival places on the map would look different. Its track is kept in the odometry
//! frame, which does not jump as the estimate does; the collision monitor guards every
//! leg as it guards any motion.

use std::sync::Arc;

use localization::LikelihoodField;
use model::{Command, Motion, Pose, wrap_angle};

/// How far a robot that turning in place has not localized may drive looking (m): the
/// distance within which a global start is asked to converge.
pub const EXPLORE_LIMIT: f64 = 10.0;

/// How fast it drives a leg (m/s): slow enough that the filter updates every 1.7 s and
/// the monitor has room, a little over half the Waffle's top speed.
pub const EXPLORE_SPEED: f64 = 0.15;

/// The longest leg (m): far enough to see from somewhere new, short enough to choose
/// again from what the new place shows.
const LEG: f64 = 2.0;

/// The shortest leg worth driving (m).
const MIN_LEG: f64 = 0.4;

/// What a leg stays short of the first return in its way (m), past the corridor.
const SHORT_OF: f64 = 0.25;

/// How many directions a leg may take, evenly round.
const DIRECTIONS: usize = 36;

/// How near its heading the robot turns before it drives a leg (rad).
const ON_HEADING: f64 = 0.05;

/// Where the track is marked, along a leg (m).
const MARK: f64 = 0.25;

/// How long the monitor may hold a leg before another is chosen (s).
const HELD_LIMIT: f64 = 2.0;

/// How much a leg's end where two rival places would look different counts, against the
/// metres of new ground (at most [`LEG`]) and the share of returns (weighed 0.5).
const TELL_APART: f64 = 4.0;

/// Two places the localizer cannot yet tell apart, as where each puts the odometry
/// frame on the map (map → odom under each), and the map they are judged on.
#[derive(Debug, Clone)]
pub(crate) struct Rivals {
    pub(crate) field: Arc<LikelihoodField>,
    pub(crate) own: Pose,
    pub(crate) rival: Pose,
}

impl Rivals {
    /// How differently the map lies round `end` (an odometry pose) under the two places:
    /// the mean difference of the field's scores on rings out to the lidar's reach, as a
    /// share of a wall's score over nothing's. What the lidar would see there differs as
    /// much.
    fn disagreement(&self, end: Pose, reach: f64) -> f64 {
        let (a, b) = (self.own.compose(end), self.rival.compose(end));
        let span = f64::from(self.field.model().score(0.0) - self.field.far_score()).max(1e-9);
        let (mut sum, mut n) = (0.0, 0usize);
        for ring in 1..=6 {
            let r = reach * f64::from(ring) / 6.0;
            for k in 0..16 {
                let bearing = f64::from(k) * std::f64::consts::TAU / 16.0;
                let at = |p: Pose| {
                    let heading = p.theta + bearing;
                    self.field
                        .score_at(p.x + r * heading.cos(), p.y + r * heading.sin())
                };
                sum += f64::from((at(a) - at(b)).abs());
                n += 1;
            }
        }
        sum / (n as f64 * span)
    }
}

/// A leg being driven: from where, which way and how far.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Leg {
    from: Pose,
    heading: f64,
    length: f64,
}

/// The explorer's state: the track it drove and the leg it drives.
#[derive(Debug, Clone)]
pub(crate) struct Explorer {
    /// Radius of the corridor a leg must have free (m).
    radius: f64,
    /// How far the lidar sees (m): a beam without a return saw nothing nearer.
    range_max: f64,
    /// Where legs began, in order, and the last leg's end once it ended (odometry).
    corners: Vec<Pose>,
    /// Points along the track, every [`MARK`]: where the robot has seen from.
    marks: Vec<[f64; 2]>,
    leg: Option<Leg>,
    /// Metres driven in legs that ended.
    driven: f64,
    /// Since when the monitor has held the current leg (s).
    held_since: Option<f64>,
    /// The places the localizer last could not tell apart, if any.
    rivals: Option<Rivals>,
}

impl Explorer {
    /// An explorer for a robot whose corridor has `radius`, with a lidar seeing to
    /// `range_max`, standing at `odom`.
    pub(crate) fn new(radius: f64, range_max: f64, odom: Pose) -> Self {
        Self {
            radius,
            range_max,
            corners: vec![odom],
            marks: vec![[odom.x, odom.y]],
            leg: None,
            driven: 0.0,
            held_since: None,
            rivals: None,
        }
    }

    /// The places the localizer now cannot tell apart (none: it can, or it is not sure):
    /// legs go where they would look different.
    pub(crate) fn rivals(&mut self, rivals: Option<Rivals>) {
        self.rivals = rivals;
    }

    /// Metres driven looking, the current leg's included.
    pub(crate) fn driven(&self, odom: Pose) -> f64 {
        self.driven + self.leg.map_or(0.0, |l| progress(&l, odom))
    }

    /// Takes in a scan from `odom` at time `t`, the monitor holding the robot or not:
    /// shortens the leg to what is free ahead, ends it when held too long, and chooses
    /// the next leg when there is none.
    pub(crate) fn observe(&mut self, scan: &lidar::Scan, odom: Pose, held: bool, t: f64) {
        self.held_since = match (held, self.held_since) {
            (true, None) => Some(t),
            (true, since) => since,
            (false, _) => None,
        };
        let points: Vec<[f64; 2]> = scan.points_from(odom).map(|(_, p)| p).collect();
        if let Some(mut leg) = self.leg {
            let done = progress(&leg, odom);
            let ahead = self.free(&points, odom, leg.heading) - SHORT_OF;
            leg.length = leg.length.min(done + ahead.max(0.0));
            let held_long = self.held_since.is_some_and(|s| t - s > HELD_LIMIT);
            self.leg = Some(leg);
            if held_long || done >= leg.length {
                self.end_leg(odom);
            }
        }
        if self.leg.is_none() {
            self.leg = self.choose(scan, &points, odom);
        }
    }

    /// The command at `odom`: turn to the leg's heading, then drive it; with no leg,
    /// turn in place at `turn` rad/s, which shows the filter new bearings.
    pub(crate) fn command(&mut self, odom: Pose, turn: f64) -> Command {
        let Some(leg) = self.leg else {
            return Command::new(0.0, turn);
        };
        let done = progress(&leg, odom);
        if done >= leg.length {
            self.end_leg(odom);
            return Command::ZERO;
        }
        self.mark(odom);
        let error = wrap_angle(leg.heading - odom.theta);
        let steer = (2.0 * error).clamp(-turn, turn);
        if done < 0.01 && error.abs() > ON_HEADING {
            return Command::new(0.0, steer);
        }
        Command::new(EXPLORE_SPEED.min(leg.length - done + 0.02), steer)
    }

    /// The way back to where the robot stood when it began, along its own track: the
    /// motions from `odom` through each leg's start in turn, last turning to `start`'s
    /// heading. `to_map` carries odometry poses onto the map; the track ends at `start`
    /// (on the map), which stands in for where it began.
    pub(crate) fn way_back(&self, odom: Pose, to_map: Pose, start: Pose) -> Vec<Motion> {
        let mut corners: Vec<Pose> = self.corners.iter().map(|c| to_map.compose(*c)).collect();
        if let Some(first) = corners.first_mut() {
            *first = start;
        }
        let mut at = to_map.compose(odom);
        let mut motions = Vec::new();
        for c in corners.iter().rev() {
            let (dx, dy) = (c.x - at.x, c.y - at.y);
            let length = dx.hypot(dy);
            if length > 1e-3 {
                let bearing = dy.atan2(dx);
                motions.extend(turn_to(at.theta, bearing));
                motions.push(Motion::new(Command::new(1.0, 0.0), length));
                at = Pose::new(c.x, c.y, bearing);
            }
        }
        motions.extend(turn_to(at.theta, start.theta));
        motions
    }

    /// Ends the current leg where the robot is.
    fn end_leg(&mut self, odom: Pose) {
        if let Some(leg) = self.leg.take() {
            self.driven += progress(&leg, odom);
            self.corners.push(odom);
            self.mark(odom);
        }
        self.held_since = None;
    }

    fn mark(&mut self, odom: Pose) {
        let last = self.marks.last().copied().unwrap_or([odom.x, odom.y]);
        if (odom.x - last[0]).hypot(odom.y - last[1]) >= MARK {
            self.marks.push([odom.x, odom.y]);
        }
    }

    /// The next leg from `odom`: of the directions whose corridor is free for at least
    /// [`MIN_LEG`], the one whose end is farthest from where the robot has been, where
    /// rival places would look most different ([`TELL_APART`]), with the most returns
    /// around it as the lesser reason and the least turning as the least. None when no
    /// direction is free.
    fn choose(&self, scan: &lidar::Scan, points: &[[f64; 2]], odom: Pose) -> Option<Leg> {
        let mut best: Option<(f64, Leg)> = None;
        for j in 0..DIRECTIONS {
            let turn = wrap_angle(j as f64 * std::f64::consts::TAU / DIRECTIONS as f64);
            let heading = wrap_angle(odom.theta + turn);
            let length = (self.free(points, odom, heading) - SHORT_OF).min(LEG);
            if length < MIN_LEG {
                continue;
            }
            let end = [
                odom.x + length * heading.cos(),
                odom.y + length * heading.sin(),
            ];
            let novelty = self
                .marks
                .iter()
                .map(|m| (m[0] - end[0]).hypot(m[1] - end[1]))
                .fold(f64::INFINITY, f64::min)
                .min(LEG);
            let apart = self.rivals.as_ref().map_or(0.0, |r| {
                r.disagreement(Pose::new(end[0], end[1], heading), self.range_max)
            });
            let score =
                novelty + 0.5 * seen_around(scan, turn) + TELL_APART * apart - 0.05 * turn.abs();
            if best.is_none_or(|(s, _)| score > s) {
                let leg = Leg {
                    from: odom,
                    heading,
                    length,
                };
                best = Some((score, leg));
            }
        }
        best.map(|(_, leg)| leg)
    }

    /// How far the corridor of [`Self::radius`] is free from `odom` along `heading`,
    /// judged by `points` (odometry frame): to the first point in it, or to as far as the
    /// lidar sees of it.
    fn free(&self, points: &[[f64; 2]], odom: Pose, heading: f64) -> f64 {
        let (c, s) = (heading.cos(), heading.sin());
        let r = self.radius;
        let seen = (self.range_max - r).max(0.0);
        points.iter().fold(seen, |free, p| {
            let (dx, dy) = (p[0] - odom.x, p[1] - odom.y);
            let (along, across) = (dx * c + dy * s, dy * c - dx * s);
            if across.abs() >= r {
                return free;
            }
            let at = along - (r * r - across * across).sqrt();
            match at {
                _ if at >= 0.0 => free.min(at),
                // Already within the radius: only driving towards it is barred.
                _ if along > 0.0 => 0.0,
                _ => free,
            }
        })
    }
}

/// How far along its heading the robot has come on `leg` (m).
fn progress(leg: &Leg, odom: Pose) -> f64 {
    let (dx, dy) = (odom.x - leg.from.x, odom.y - leg.from.y);
    (dx * leg.heading.cos() + dy * leg.heading.sin()).max(0.0)
}

/// The share of beams within 45° of `bearing` (from the heading) that returned.
fn seen_around(scan: &lidar::Scan, bearing: f64) -> f64 {
    let (mut returned, mut beams) = (0usize, 0usize);
    for (k, r) in scan.ranges.iter().enumerate() {
        if wrap_angle(scan.bearing(k) - bearing).abs() <= std::f64::consts::FRAC_PI_4 {
            beams += 1;
            returned += usize::from(r.is_finite());
        }
    }
    returned as f64 / beams.max(1) as f64
}

/// A turn in place from heading `from` to `to`, at a unit rate (the timing sets it).
fn turn_to(from: f64, to: f64) -> Option<Motion> {
    let angle = wrap_angle(to - from);
    (angle.abs() > 1e-3).then(|| Motion::new(Command::new(0.0, angle.signum()), angle.abs()))
}

#[cfg(test)]
mod tests;
