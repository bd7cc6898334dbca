//! Shortening a path without breaking it: greedy shortcuts by exact Dubins curves.
//!
//! The path is sampled into waypoints every `step` metres, and at both ends of every turn
//! in place. From each waypoint the farthest later waypoint that a *cheaper*,
//! collision-free Dubins curve reaches replaces the stretch between them; when none does,
//! the original stretch is kept. A stretch costs its time in metres (its length, plus ρ per
//! radian turned in place, `planner_core::turning::time_cost`), so a curve may replace a
//! stop to turn where it is no slower, and the robot need not stop there. So the result is
//! never costlier, is collision-free (every curve is checked with the exact swept test,
//! every kept stretch was free already), keeps both end poses, and its curvature never
//! exceeds 1/ρ (Dubins arcs have radius ρ) — the two usual failures of smoothers, a
//! shortcut through a corner and a kink the wheels cannot drive, cannot happen.
//!
//! With a clearance cost ([`shortcut_priced`]) a stretch's cost also counts its
//! clearance's price ([`geometry::ClearanceCost`]), so a path the planner kept off the
//! band is not pulled back against a corner, and a path that grazes one is eased off it
//! where a curve between its waypoints allows.
//!
//! Reversing (v < 0), which no planner here makes, cannot be shortcut by a forward curve;
//! it splits the path into stretches that are smoothed one by one.
//!
//! The work grows with the path's length (waypoints times candidates, each a swept check),
//! so the caller's clock is asked before every candidate: a long path cannot hold the
//! planner past its time limit.

use geometry::{ClearanceCost, World};
use model::{Dubins, Motion, Pose, integrate};
use planner_core::turning::time_cost;

/// How far apart waypoints are (m).
const STEP: f64 = 0.1;
/// Passes over the path; each is greedy from the start.
const PASSES: usize = 4;

/// What every shortcut is checked against: the room, the disk, the turning radius, the
/// clearance cost, and the clock (`false`: stop).
struct Shortcuts<'a> {
    world: &'a World,
    radius: f64,
    rho: f64,
    cost: ClearanceCost,
    keep_going: &'a mut dyn FnMut() -> bool,
}

impl Shortcuts<'_> {
    /// The clearance penalty (per metre) at `p`.
    fn penalty(&self, p: Pose) -> f64 {
        self.cost
            .penalty(self.world.clearance(p.x, p.y, self.radius))
    }

    /// The cost of `motions` driven from `start`: their time, plus their clearance's price.
    fn cost_of(&self, start: Pose, motions: &[Motion]) -> f64 {
        time_cost(motions, self.rho) + self.cost.extra(self.world, self.radius, start, motions)
    }
}

/// A stretch's waypoints: each with the cost of the way to it (m of time), its pose, and
/// the piece of the path from the waypoint before (a part of one forward motion, or one
/// turn in place).
struct Waypoints {
    cost: Vec<f64>,
    pose: Vec<Pose>,
    piece: Vec<Motion>,
    /// Per piece, what the previous motion still had to drive before it: the rounding
    /// by which a motion's last waypoint fell short of its end, kept as the earlier
    /// smoother kept it.
    lead: Vec<Option<Motion>>,
}

impl Waypoints {
    /// Piece `k` with what leads into it.
    fn stretch(&self, k: usize) -> impl Iterator<Item = Motion> + '_ {
        self.lead[k]
            .into_iter()
            .chain(std::iter::once(self.piece[k]))
    }
}

/// The waypoints of `motions` (forward motions and turns in place) from `start`.
fn waypoints(ctx: &Shortcuts<'_>, start: Pose, motions: &[Motion]) -> Waypoints {
    let mut w = Waypoints {
        cost: vec![0.0],
        pose: vec![start],
        piece: Vec::new(),
        lead: Vec::new(),
    };
    let mut driving: Option<model::Command> = None;
    let mut p = start;
    let mut s0 = 0.0;
    for seg in motions {
        if seg.command.v == 0.0 {
            s0 += ctx.rho * (seg.command.omega * seg.duration).abs();
            p = integrate(p, seg.command, seg.duration);
            w.cost.push(s0);
            w.pose.push(p);
            w.piece.push(*seg);
            w.lead.push(None);
            driving = None;
            continue;
        }
        let len = seg.command.v * seg.duration;
        let n = (len / STEP).ceil().max(1.0) as usize;
        // The last waypoint may lie a rounding past s0 (a piece starts at the later) or
        // short of it (the previous motion's rest leads into the first piece).
        let prev = w.cost[w.cost.len() - 1];
        let mut lead = driving
            .filter(|_| prev < s0)
            .map(|c| Motion::new(c, (s0 - prev) / c.v));
        let (mut last, end) = (s0.max(prev), s0 + len);
        for k in 1..=n {
            let along = len * k as f64 / n as f64;
            let s = s0 + along;
            w.pose
                .push(integrate(p, seg.command, along / seg.command.v));
            // Each piece ends where the motion does at the latest.
            w.piece.push(Motion::new(
                seg.command,
                (s.min(end) - last) / seg.command.v,
            ));
            w.cost.push(s);
            w.lead.push(lead.take());
            last = s;
        }
        p = integrate(p, seg.command, seg.duration);
        s0 += len;
        driving = Some(seg.command);
    }
    if !ctx.cost.is_off() {
        // The price of the way to each waypoint, by the trapezoid rule over the ground
        // between them (a turn in place covers none).
        let mut priced = 0.0;
        let mut before = ctx.penalty(start);
        for k in 1..w.pose.len() {
            let here = ctx.penalty(w.pose[k]);
            let ground: f64 = w.stretch(k - 1).map(|m| m.length()).sum();
            priced += 0.5 * (before + here) * ground;
            before = here;
            w.cost[k] += priced;
        }
    }
    w
}

/// Shortcuts one stretch of forward motions and turns in place; `None` when the clock
/// stopped it.
fn shortcut_stretch(
    ctx: &mut Shortcuts<'_>,
    start: Pose,
    motions: &[Motion],
) -> Option<Vec<Motion>> {
    let w = waypoints(ctx, start, motions);
    let n = w.pose.len() - 1;
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let mut jumped = false;
        // Candidates from the far end inwards, geometrically closer.
        let mut gap = (n - i) as f64;
        let mut last = usize::MAX;
        while gap >= 1.0 {
            let j = i + gap.ceil() as usize;
            gap *= 0.8;
            if j == last || j > n {
                continue;
            }
            last = j;
            if !(ctx.keep_going)() {
                return None;
            }
            let (pi, pj) = (w.pose[i], w.pose[j]);
            let stretch = w.cost[j] - w.cost[i];
            // No curve is shorter than the straight line: where even that is no cheaper,
            // the Dubins curve need not be found.
            if (pj.x - pi.x).hypot(pj.y - pi.y) >= stretch - 1e-9 {
                continue;
            }
            let Some(d) = Dubins::shortest(pi, pj, ctx.rho) else {
                continue;
            };
            if d.length() >= stretch - 1e-9 {
                continue;
            }
            let segs: Vec<Motion> = d.motions().collect();
            if !ctx.cost.is_off() && ctx.cost_of(pi, &segs) >= stretch - 1e-9 {
                continue;
            }
            // Most candidates run through something; a few sampled poses find most of
            // them before the full swept check would (the same verdict, see there).
            if ctx.world.surely_touches(pi, &segs, ctx.radius) {
                continue;
            }
            if ctx.world.motions_contact(pi, &segs, ctx.radius).is_none() {
                out.extend(segs);
                i = j;
                jumped = true;
                break;
            }
        }
        if !jumped {
            out.extend(w.stretch(i));
            i += 1;
        }
    }
    Some(out)
}

/// Shortens `motions` (driven from `start`) by Dubins shortcuts of radius `rho`, keeping
/// the disk of `radius` clear of everything. See the module documentation for what is
/// guaranteed. `keep_going` is asked before every candidate shortcut; `None` when it said
/// to stop.
pub fn shortcut(
    world: &World,
    radius: f64,
    rho: f64,
    start: Pose,
    motions: &[Motion],
    keep_going: &mut dyn FnMut() -> bool,
) -> Option<Vec<Motion>> {
    shortcut_priced(
        world,
        radius,
        rho,
        ClearanceCost::OFF,
        start,
        motions,
        keep_going,
    )
}

/// [`shortcut`] under a clearance cost: each shortcut must be cheaper by `cost` (its
/// time plus its clearance's price) than the stretch it replaces.
/// `ClearanceCost::OFF` is [`shortcut`].
pub fn shortcut_priced(
    world: &World,
    radius: f64,
    rho: f64,
    cost: ClearanceCost,
    start: Pose,
    motions: &[Motion],
    keep_going: &mut dyn FnMut() -> bool,
) -> Option<Vec<Motion>> {
    let mut ctx = Shortcuts {
        world,
        radius,
        rho,
        cost,
        keep_going,
    };
    let mut current: Vec<Motion> = motions
        .iter()
        .copied()
        .filter(|s| s.duration > 0.0)
        .collect();
    for _ in 0..PASSES {
        let before = ctx.cost_of(start, &current);
        let mut next = Vec::with_capacity(current.len());
        let mut p = start;
        let mut run: Vec<Motion> = Vec::new();
        let mut run_start = p;
        for seg in &current {
            if seg.command.v >= 0.0 {
                if run.is_empty() {
                    run_start = p;
                }
                run.push(*seg);
            } else {
                if !run.is_empty() {
                    next.extend(shortcut_stretch(&mut ctx, run_start, &run)?);
                    run.clear();
                }
                next.push(*seg);
            }
            p = integrate(p, seg.command, seg.duration);
        }
        if !run.is_empty() {
            next.extend(shortcut_stretch(&mut ctx, run_start, &run)?);
        }
        let after = ctx.cost_of(start, &next);
        // Shortcuts are judged on waypoints 10 cm apart, the whole path on 5 cm samples:
        // near the band the two quadratures of the clearance's price differ, so a pass
        // that came out costlier on the path's own measure is dropped.
        if !ctx.cost.is_off() && after > before {
            break;
        }
        debug_assert!(after <= before + 1e-6, "{after} after {before}");
        current = next;
        if after > before - 1e-6 {
            break;
        }
    }
    Some(current)
}
