//! Shortening a path without breaking it: greedy shortcuts by exact Dubins curves.
//!
//! The path is sampled into waypoints every `step` metres. From each waypoint the
//! farthest later waypoint that a *shorter*, collision-free Dubins curve reaches replaces
//! the stretch between them; when none does, the original stretch is kept. So the result
//! is never longer, is collision-free (every curve is checked with the exact swept test,
//! every kept stretch was free already), keeps both end poses, and its curvature never
//! exceeds 1/ρ (Dubins arcs have radius ρ) — the two usual failures of smoothers, a
//! shortcut through a corner and a kink the wheels cannot drive, cannot happen.
//!
//! With a clearance cost ([`shortcut_priced`]) a shortcut must be *cheaper* instead:
//! its length plus its clearance's price ([`geometry::ClearanceCost`]) below the
//! stretch's, so a path the planner kept off the band is not pulled back against a
//! corner, and a path that grazes one is eased off it where a curve between its
//! waypoints allows. The result is then never costlier, rather than never longer.
//!
//! Turns in place (v = 0) cannot be shortcut by a forward curve; they split the path into
//! forward stretches that are smoothed one by one.
//!
//! The work grows with the path's length (waypoints times candidates, each a swept check),
//! so the caller's clock is asked before every candidate: a long path cannot hold the
//! planner past its time limit.

use geometry::{ClearanceCost, World};
use model::{Dubins, Motion, Pose, integrate, length};

/// How far apart waypoints are (m).
const STEP: f64 = 0.1;
/// Passes over the path; each is greedy from the start.
const PASSES: usize = 4;

/// The stretch of `motions` between arc lengths `a` and `b` (forward segments only).
fn slice(motions: &[Motion], a: f64, b: f64) -> Vec<Motion> {
    let mut out = Vec::new();
    let mut s0 = 0.0;
    for seg in motions {
        let len = seg.command.v * seg.duration;
        let s1 = s0 + len;
        let (lo, hi) = (a.max(s0), b.min(s1));
        if hi > lo {
            out.push(Motion::new(seg.command, (hi - lo) / seg.command.v));
        }
        s0 = s1;
    }
    out
}

/// What every shortcut is checked against: the room, the disk, the turning radius, and
/// the clock (`false`: stop).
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

    /// The priced cost of `motions` driven from `start`.
    fn cost_of(&self, start: Pose, motions: &[Motion]) -> f64 {
        length(motions) + self.cost.extra(self.world, self.radius, start, motions)
    }
}

/// Shortcuts one forward stretch; `None` when the clock stopped it.
fn shortcut_forward(
    ctx: &mut Shortcuts<'_>,
    start: Pose,
    motions: &[Motion],
) -> Option<Vec<Motion>> {
    // Waypoints: (arc length, pose), every STEP metres and at the end.
    let total = length(motions);
    let mut points = vec![(0.0, start)];
    let mut p = start;
    let mut s0 = 0.0;
    for seg in motions {
        let len = seg.command.v * seg.duration;
        let n = (len / STEP).ceil().max(1.0) as usize;
        for k in 1..=n {
            let s = len * k as f64 / n as f64;
            points.push((s0 + s, integrate(p, seg.command, s / seg.command.v)));
        }
        p = integrate(p, seg.command, seg.duration);
        s0 += len;
    }
    let n = points.len() - 1;
    // The stretch between waypoints i and j costs its length plus priced[j] − priced[i].
    let mut priced = vec![0.0; points.len()];
    if !ctx.cost.is_off() {
        let mut last = ctx.penalty(points[0].1);
        for k in 1..points.len() {
            let here = ctx.penalty(points[k].1);
            priced[k] = priced[k - 1] + 0.5 * (last + here) * (points[k].0 - points[k - 1].0);
            last = here;
        }
    }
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
            let (si, pi) = points[i];
            let (sj, pj) = points[j];
            let Some(d) = Dubins::shortest(pi, pj, ctx.rho) else {
                continue;
            };
            let stretch = sj - si + (priced[j] - priced[i]);
            if d.length() >= stretch - 1e-9 {
                continue;
            }
            let segs: Vec<Motion> = d.motions().collect();
            if !ctx.cost.is_off() && ctx.cost_of(pi, &segs) >= stretch - 1e-9 {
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
            out.extend(slice(motions, points[i].0, points[i + 1].0));
            i += 1;
        }
    }
    debug_assert!(!ctx.cost.is_off() || length(&out) <= total + 1e-6);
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
/// length plus its clearance's price) than the stretch it replaces.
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
            if seg.command.v > 0.0 {
                if run.is_empty() {
                    run_start = p;
                }
                run.push(*seg);
            } else {
                if !run.is_empty() {
                    next.extend(shortcut_forward(&mut ctx, run_start, &run)?);
                    run.clear();
                }
                next.push(*seg);
            }
            p = integrate(p, seg.command, seg.duration);
        }
        if !run.is_empty() {
            next.extend(shortcut_forward(&mut ctx, run_start, &run)?);
        }
        let after = ctx.cost_of(start, &next);
        current = next;
        if after > before - 1e-6 {
            break;
        }
    }
    Some(current)
}
