//! Replanning: where a new path may start (ahead on the old one, or at the robot), where
//! a detour rejoins the old path, and the plan from there with each planner in turn.

use super::*;

impl Replanner {
    /// A new path to the goal, keeping `plan_margin` off what was seen if it can, else
    /// on `checked` itself (what the path is checked against).
    pub(crate) fn replan(
        &mut self,
        checked: &World,
        s: &Sensing<'_>,
        reason: &'static str,
    ) -> Option<Path> {
        let started = Instant::now();
        // A live loop's bound is on the whole replan, not only each planner's search: the
        // worlds, starts and targets tried would add up.
        let deadline = self.config.replan_time_limit.map(|l| started + l);
        let roomy = self.combined(self.config.plan_margin);
        let found = [&roomy, checked]
            .into_iter()
            .find_map(|world| self.replan_in(world, checked, s, reason, deadline));
        let ms = started.elapsed().as_secs_f64() * 1e3;
        self.report.planning_ms.push(ms);
        self.last_attempt = s.t;
        let Some((path, replan)) = found else {
            self.report.failed_replans += 1;
            return None;
        };
        self.path_inflation = replan.inflation;
        self.report.replans.push(Replan {
            planning_ms: ms,
            ..replan
        });
        self.report.paths.push(path.clone());
        Some(path)
    }

    /// A new path in `world`: from the best start that works ([`Replanner::starts`]),
    /// to where the old path is free again past what blocks it if the goal is far and a
    /// plan gets there (a detour: a short search, not one across the whole map), else to
    /// the goal.
    fn replan_in(
        &self,
        world: &World,
        checked: &World,
        s: &Sensing<'_>,
        reason: &'static str,
        deadline: Option<Instant>,
    ) -> Option<(Path, Replan)> {
        if deadline.is_some_and(|d| Instant::now() >= d) {
            return None;
        }
        // Near the goal a whole plan is as cheap, and free to find the best way round.
        let far = s.odometry.distance(&self.goal) > DETOUR_BEYOND;
        let rejoin = far
            .then(|| self.rejoin(world, s.path, s.path_time))
            .flatten();
        let in_time = || deadline.is_none_or(|d| Instant::now() < d);
        self.starts(checked, s).iter().find_map(|start| {
            rejoin
                .as_ref()
                .filter(|_| in_time())
                .and_then(|r| self.plan_from(world, start, Some(r), s.t, reason))
                .or_else(|| {
                    in_time()
                        .then(|| self.plan_from(world, start, None, s.t, reason))
                        .flatten()
                })
        })
    }

    /// Where a new path may start, best first. Driving along the path: `lead` ahead on
    /// it, keeping the stretch to there, when nothing seen blocks that stretch. Still
    /// driving: where the robot stops braking along the arc it is on (a trajectory that
    /// started at rest under a coasting robot would leave it ahead of its reference).
    /// Last, the robot itself, at rest.
    fn starts(&self, checked: &World, s: &Sensing<'_>) -> Vec<Start> {
        let mut starts = Vec::new();
        // Driving on along the path, near its reference (not backing off from it).
        let now = s.path.reference_at(s.path_time);
        let on_path = now.pose.distance(&s.odometry) < ON_PATH;
        let moving = s.command.v > STANDING && !s.monitor_stopped && on_path;
        let join = s.path_time + self.config.lead;
        if moving && join < s.path.duration() {
            let free_to_join = contact::path_contact(
                &Shapes::new(self.seen()),
                s.path,
                s.path_time,
                self.path_inflation,
            )
            .is_none_or(|block| block.t > join + 0.5);
            if free_to_join {
                starts.push(Start {
                    from: now.pose,
                    entry: now.command.v.abs(),
                    head: motions_between(s.path, s.path_time, join),
                });
            }
        }
        let speed = if s.monitor_stopped {
            0.0
        } else {
            s.command.v.max(0.0)
        };
        if speed > STANDING
            && let Some(profile) = self.primary_profile()
        {
            let stopping = speed * speed / (2.0 * profile.acceleration) + BRAKE_EXTRA;
            let head = Motion::new(
                Command::new(speed, s.command.omega.clamp(-MAX_HEAD_TURN, MAX_HEAD_TURN)),
                stopping / speed,
            );
            let radius = self.path_inflation.min(self.robot.inflation);
            if checked
                .motions_contact(s.odometry, &[head], radius)
                .is_none()
            {
                starts.push(Start {
                    from: s.odometry,
                    entry: speed,
                    head: vec![head],
                });
            }
        }
        starts.push(Start {
            from: s.odometry,
            entry: 0.0,
            head: Vec::new(),
        });
        starts
    }

    /// Where the old path, followed from its time `from`, is free in `world` again for
    /// good: [`REJOIN_PAST`] beyond the end of its last blocked segment, with the rest
    /// of it. `None` when nothing on it is blocked, or that point is too near its end.
    fn rejoin(&self, world: &World, path: &Path, from: f64) -> Option<Rejoin> {
        let samples = path.samples();
        let first = path.reference_at(from).segment;
        let radius = self.robot.inflation;
        let last_blocked = (first..samples.len().saturating_sub(1)).rev().find(|&k| {
            let (a, b) = (&samples[k], &samples[k + 1]);
            world
                .first_contact(a.pose, a.command, b.t - a.t, radius)
                .is_some()
        })?;
        let mut along = 0.0;
        for k in last_blocked + 1..samples.len().saturating_sub(1) {
            if along >= REJOIN_PAST {
                // Each sample's command drives it to the next.
                let rest = samples[k..]
                    .windows(2)
                    .map(|w| Motion::new(w[0].command, w[1].t - w[0].t))
                    .collect();
                return Some(Rejoin {
                    pose: samples[k].pose,
                    rest,
                });
            }
            along += samples[k].pose.distance(&samples[k + 1].pose);
        }
        None
    }

    /// The primary planner's time profile, if its paths are profiled.
    fn primary_profile(&self) -> Option<trajectory::Profile> {
        self.planning.first().and_then(|(_, c)| c.profile)
    }

    /// Plans from where `start`'s head ends to `rejoin`'s point (then its rest of the old
    /// path) or to the goal, and times head, plan and rest as one trajectory, so that the
    /// speed is continuous where they meet; with the primary planner and then the
    /// fallback; the inflation shrinks to fit a start that lies within it. The record's
    /// planning time is left for the caller, who times the whole replan.
    fn plan_from(
        &self,
        world: &World,
        start: &Start,
        rejoin: Option<&Rejoin>,
        t: f64,
        reason: &'static str,
    ) -> Option<(Path, Replan)> {
        let head = &start.head;
        let begin = head.iter().fold(start.from, |p, m| m.end(p));
        // The distance is a lower bound already, as the first plan's start had it.
        let fits = world.signed_distance(begin.x, begin.y) - 1e-3;
        let least = self.robot.footprint_radius + self.config.tight;
        if fits.min(self.robot.inflation) < least {
            return None;
        }
        // Shrunk to whole centimetres (or the least allowed): each radius costs a
        // labelling of the map's connectivity, kept for the next replan at it.
        let step = (fits / INFLATION_STEP).floor() * INFLATION_STEP;
        let inflation = self.robot.inflation.min(step.max(least));
        let robot = Robot {
            inflation,
            ..self.robot
        };
        let target = rejoin.map_or(self.goal, |r| r.pose);
        let rest = rejoin.map_or(&[][..], |r| &r.rest[..]);
        let problem = Problem::new(world, robot, begin, target).ok()?;
        let seed = self.seed ^ (self.report.replans.len() as u64 + 1).wrapping_mul(0x9e37_79b9);
        self.planning.iter().find_map(|&(algorithm, config)| {
            let plan = planning::plan(&problem, algorithm, &config, seed).ok()?;
            let path = match &config.profile {
                Some(profile) => {
                    let motions = [&head[..], &plan.motions, rest].concat();
                    timed(start, &motions, &robot, config.sample_spacing, profile)?
                }
                // An unprofiled path cannot carry a head or a rest.
                None if !head.is_empty() || !rest.is_empty() => return None,
                None => plan.path,
            };
            let replan = Replan {
                t,
                reason,
                planner: algorithm.name(),
                from: [begin.x, begin.y, begin.theta],
                joined: start.entry > 0.0,
                rejoined: rejoin.is_some(),
                length: path.length(),
                inflation,
                iterations: plan.planned.iterations.max(plan.planned.astar_expanded),
                planning_ms: f64::NAN,
            };
            Some((path, replan))
        })
    }
}

/// `motions` driven from `start` as one trajectory under `profile`, entered at the start's
/// speed. A replan that cannot be timed (too many rows) found nothing: never a path that
/// holds the robot where it is.
fn timed(
    start: &Start,
    motions: &[Motion],
    robot: &Robot,
    spacing: f64,
    profile: &trajectory::Profile,
) -> Option<Path> {
    let mut budget = trajectory::Budget::unlimited();
    trajectory::try_time_profiled_from(
        start.from,
        motions,
        robot,
        spacing,
        profile,
        start.entry,
        &mut budget,
    )
    .ok()
}

/// Where a new path may start: `from`, entered at `entry` m/s, then `head` driven.
struct Start {
    from: Pose,
    entry: f64,
    head: Vec<Motion>,
}

/// A point on the old path to plan to, and the rest of the old path from there.
struct Rejoin {
    pose: Pose,
    rest: Vec<Motion>,
}

/// The old path's motions between its times `from` and `to`: the stretch a replan
/// keeps before joining its new plan.
fn motions_between(path: &Path, from: f64, to: f64) -> Vec<Motion> {
    let first = path.reference_at(from);
    let mut cuts = vec![(from, first.command)];
    cuts.extend(
        path.samples()
            .iter()
            .filter(|s| s.t > from + 1e-9 && s.t < to - 1e-9)
            .map(|s| (s.t, s.command)),
    );
    cuts.push((to, Command::ZERO));
    cuts.windows(2)
        .map(|w| Motion::new(w[0].1, w[1].0 - w[0].0))
        .collect()
}
