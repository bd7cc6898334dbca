//! The pilot localizing from nowhere: turning in place, then, guarded by the monitor,
//! driving to look ([`Explorer`]) until the localizer is sure and its scans tell the
//! place from every other; then back along its own track to where the path starts.

use localization::{Localizer, Uniqueness};
use model::{Command, Path, PathSample, Pose};

use super::{Mode, Pilot};
use crate::explore::{EXPLORE_LIMIT, Explorer};

/// How fast the robot turns in place to localize from nowhere (rad/s): a scan every
/// 0.1 rad at the LDS-01's 5 Hz, so the filter (every `update_min_a`) misses none of it.
pub const LOCALIZE_TURN: f64 = 0.5;

/// How long a robot without a collision monitor may turn in place to localize before it
/// gives up (s): two and a half turns at [`LOCALIZE_TURN`]. What the lidar does not tell
/// it from one place in that time, more turning there will not; without a monitor it
/// does not drive to look.
pub const LOCALIZE_LIMIT: f64 = 32.0;

/// How long a robot with a monitor turns in place before it drives to look (s): one
/// whole turn at [`LOCALIZE_TURN`] (the LDS-01 sees all round, so more turning shows
/// only other bearings of the same place).
pub const FIRST_TURN: f64 = std::f64::consts::TAU / LOCALIZE_TURN;

/// How long a robot with a monitor may look, turning and driving, before it gives up
/// (s): the first turn, [`EXPLORE_LIMIT`] at [`crate::EXPLORE_SPEED`] (67 s) and the
/// turns between legs, with room for the monitor's holds.
pub const EXPLORE_TIME: f64 = 150.0;

/// What a leg driven to look keeps from every return, past the inflation (m): the way
/// back retraces the leg on the estimate, a few centimetres off the way out, and the
/// monitor holds a robot whose footprint nears a return within its margin.
const LOOK_MARGIN: f64 = 0.1;

/// How near the path's first heading it turns before it sets off, once localized (rad).
const SET_OFF_HEADING: f64 = 0.05;

/// Sample spacing of the way back (m), as the planners sample their paths.
const WAY_BACK_SPACING: f64 = 0.05;

/// How much better (a log-likelihood) the scan must fit the estimate's place than any
/// other on the map before a robot that has only turned in place sets off: its scans,
/// all from one place, are one piece of evidence, and the filter can be sure of a
/// look-alike: on 100 global starts on the depot turning in place, it was sure of a
/// place 9–23 m off in 6. With this gap and [`TOLD_RUNS`] the pilot set off from a wrong
/// place in none of those 100 nor of the next 100 (docs/localization.md).
pub const TOLD_APART: f32 = 1.0;

/// On how many updates running the scan must tell the place apart.
pub const TOLD_RUNS: usize = 3;

/// By how much (a log-likelihood) another place must fit the scans better than a sure
/// estimate for the pilot to take the estimate for wrong and start the filter again
/// round that place. On 100 depot starts driving to look, wrong sure estimates (10–30 m
/// off) were beaten by 12 to 200, right ones never (the matcher judges both on its cells).
pub const RIVAL_WINS: f32 = 5.0;

/// How widely (m, m, rad) the filter starts again round a rival that won: the matcher's
/// cells and headings, with room.
const RIVAL_STD: [f64; 3] = [0.1, 0.1, 0.05];

impl Pilot<'_> {
    /// While localizing, at map pose `pose` and odometry pose `raw`: sets off once the
    /// localizer is sure (turning to the path's first heading, or driving back along the
    /// track to its start), or gives up past the limits; otherwise the command to look.
    pub(super) fn localize(&mut self, pose: Pose, raw: Pose, t: f64) {
        let Mode::Localize { since, told } = self.mode else {
            return;
        };
        let since = since.unwrap_or(t);
        self.mode = Mode::Localize {
            since: Some(since),
            told,
        };
        if self.explorer.is_none()
            && t - since >= FIRST_TURN
            && let Some(m) = &self.config.monitor
        {
            let radius = self.robot.inflation.max(self.robot.footprint_radius) + LOOK_MARGIN;
            self.explorer = Some(Explorer::new(radius, m.lidar.range_max, raw));
        }
        let driven = self.explorer.as_ref().map_or(0.0, |e| e.driven(raw));
        if self.localized() {
            if driven > 0.0
                && let Some(path) = self.way_back(raw)
            {
                self.path = path;
            } else if self.start_heading_error(pose).abs() > SET_OFF_HEADING {
                self.localize_command = self.turn_to_start(pose);
                return;
            }
            self.explorer = None;
            self.mode = Mode::Follow;
            (self.path_started, self.path_time) = (t, 0.0);
            return;
        }
        if let Some(reason) = self.looked_long_enough(t - since, driven) {
            self.gave_up = Some((reason, t));
            self.mode = Mode::Hold;
            return;
        }
        self.localize_command = match &mut self.explorer {
            Some(e) => e.command(raw, LOCALIZE_TURN),
            None => Command::new(0.0, LOCALIZE_TURN),
        };
    }

    /// Why a robot not yet localized, looking for `time` s and having driven `driven` m,
    /// gives up; none while it may look on.
    fn looked_long_enough(&self, time: f64, driven: f64) -> Option<String> {
        let state = match self.localizer.as_ref() {
            Some(l) if is_sure(l) => "sure of a place its scans do not tell from another",
            l => l
                .and_then(Localizer::estimate)
                .map_or("searching", |e| e.confidence.as_str()),
        };
        if self.config.monitor.is_none() {
            return (time > LOCALIZE_LIMIT).then(|| {
                format!(
                    "not localized after turning in place for {LOCALIZE_LIMIT} s (the filter is {state}): set the initial pose"
                )
            });
        }
        (driven >= EXPLORE_LIMIT || time > EXPLORE_TIME).then(|| {
            format!(
                "not localized after turning in place and driving {driven:.1} m in {time:.0} s to look (the filter is {state}): set the initial pose"
            )
        })
    }

    /// The turn in place to the path's first heading, once localized, slowing as it
    /// nears it.
    fn turn_to_start(&self, pose: Pose) -> Command {
        let error = self.start_heading_error(pose);
        Command::new(0.0, (2.0 * error).clamp(-LOCALIZE_TURN, LOCALIZE_TURN))
    }

    /// The way back along the track the robot drove looking, from odometry pose `raw` to
    /// the path's start, followed by the path: none if it cannot be timed.
    fn way_back(&self, raw: Pose) -> Option<Path> {
        let (explorer, localizer) = (self.explorer.as_ref()?, self.localizer.as_ref()?);
        let to_map = localizer.map_to_odom();
        let motions = explorer.way_back(raw, to_map, self.path.start());
        let from = to_map.compose(raw);
        let profile = trajectory::Profile::DEFAULT;
        let back =
            trajectory::time_profiled(from, &motions, &self.robot, WAY_BACK_SPACING, &profile);
        let offset = back.duration();
        let mut samples: Vec<PathSample> = back.samples().to_vec();
        samples.pop();
        samples.extend(self.path.samples().iter().map(|s| PathSample {
            t: s.t + offset,
            ..*s
        }));
        Path::new(samples).ok()
    }

    /// Whether, while localizing, the localizer is sure and its scans have told the
    /// place apart on [`TOLD_RUNS`] updates running.
    pub(super) fn localized(&self) -> bool {
        let told = matches!(self.mode, Mode::Localize { told, .. } if told >= TOLD_RUNS);
        told && self.localizer.as_ref().is_some_and(is_sure)
    }

    /// The path's first heading less the robot's.
    fn start_heading_error(&self, pose: Pose) -> f64 {
        model::wrap_angle(self.path.start().theta - pose.theta)
    }
}

/// Whether `localizer` is sure where the robot is, and its scans fit that place by
/// [`TOLD_APART`] better than any other on the map (or the map is one the matcher cannot
/// search: then the filter's word stands). A sure estimate that another place beats by
/// [`RIVAL_WINS`] is wrong: the localizer starts again round that place, the robot at
/// odometry pose `odom` (the last update's). So is an `ambiguous` one's heaviest
/// hypothesis, judged once the robot drives to look (`looking`: its views are from
/// places apart; before, the check would cost a whole-map search per update of the
/// first turn). Also the rival's place (the robot's pose there) while one fits nearly
/// as well as a sure estimate: where to look next.
pub(super) fn judge_place(
    localizer: &mut Localizer,
    odom: Pose,
    looking: bool,
) -> (bool, Option<Pose>) {
    let sure = is_sure(localizer);
    let ambiguous = localizer
        .estimate()
        .is_some_and(|e| matches!(e.confidence, localization::Confidence::Ambiguous { .. }));
    if !(sure || looking && ambiguous) {
        return (false, None);
    }
    match localizer.uniqueness(TOLD_APART) {
        Uniqueness::Unique | Uniqueness::Unchecked => (sure, None),
        Uniqueness::Rivalled { place, margin } if margin > RIVAL_WINS => {
            // A matcher's place is finite: there is nothing to refuse.
            let _ = localizer.start_again_at(place.pose, RIVAL_STD, odom);
            (false, None)
        }
        Uniqueness::Rivalled { place, .. } => (false, sure.then_some(place.pose)),
    }
}

/// Whether `localizer` is sure where the robot is.
pub(super) fn is_sure(localizer: &Localizer) -> bool {
    localizer
        .estimate()
        .is_some_and(|e| e.confidence == localization::Confidence::Localized)
}
