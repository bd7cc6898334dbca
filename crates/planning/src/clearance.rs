//! How far a path keeps from everything, and the most any path between two poses could
//! keep: the figures a robot owner judges a path by beside its length.
//!
//! - [`profile`]: a path's least clearance and the share of its length that runs within
//!   [`GRAZING`] of the inflation band, from the exact distance to the map's squares and
//!   every shape, sampled every centimetre of travel.
//! - [`best_least_clearances`]: for pairs of points, the largest least clearance any
//!   path between them can have (the bottleneck, or widest path). Points of a lattice
//!   (the map's cell centres, or 5 cm squares in a room of shapes) are added in order of
//!   falling clearance and joined to their added 8-neighbours (union–find); a pair's
//!   answer is the clearance at which its two ends first fall in one component, so many
//!   pairs cost one sort of the lattice. A lattice path's straight steps may pass up to
//!   half a diagonal nearer than its points, and a continuous path may pass between
//!   points, so the figure is to within about 0.71 of the lattice's spacing.
//!
//! ```
//! use planning::clearance::{best_least_clearances, profile};
//! use planning::{Path, World};
//! // A 1 m wide corridor: a disk of radius 0.2 keeps at most 0.3 m from its walls.
//! let hall = World::new(10.0, 1.0, vec![]).unwrap();
//! let best = best_least_clearances(&hall, 0.2, &[([1.0, 0.5], [9.0, 0.5])]).unwrap();
//! assert!((best[0].unwrap() - 0.3).abs() < 0.04);
//! let straight = Path::from_csv("t,x,y,theta,v,omega\n0,1,0.5,0,0.2,0\n40,9,0.5,0,0,0\n").unwrap();
//! let p = profile(&hall, &straight, 0.2);
//! assert!((p.least - 0.3).abs() < 1e-9 && p.grazing_share == 0.0);
//! ```

use geometry::World;
use model::{Path, integrate};

/// Clearance under which a path grazes the inflation band (m).
pub const GRAZING: f64 = 0.05;

/// Travel between the points [`profile`] samples (m).
const STEP: f64 = 0.01;

/// Lattice spacing for a world without a map (m).
const ROOM_SPACING: f64 = 0.05;

/// Most lattice points [`best_least_clearances`] will build.
pub const MAX_POINTS: usize = 1 << 24;

/// How far a path keeps from everything.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClearanceProfile {
    /// The least clearance of the disk along the path (m; below 0 in contact).
    pub least: f64,
    /// The share of the path's length with the disk's clearance under [`GRAZING`]
    /// (0 for a path that does not move).
    pub grazing_share: f64,
}

/// The clearance profile of a disk of `radius` driving `path` through `world`: the exact
/// distance every centimetre of travel and at every sample (turns in place included).
pub fn profile(world: &World, path: &Path, radius: f64) -> ClearanceProfile {
    let at = |p: model::Pose| world.exact_clearance(p.x, p.y, radius);
    let samples = path.samples();
    let mut least = samples.first().map_or(f64::INFINITY, |s| at(s.pose));
    let (mut grazing, mut total) = (0.0, 0.0);
    for w in samples.windows(2) {
        let (from, dt) = (w[0], w[1].t - w[0].t);
        let travel = from.command.v.abs() * dt;
        let n = (travel / STEP).ceil().max(1.0) as usize;
        let mut before = at(from.pose);
        for k in 1..=n {
            let pose = integrate(from.pose, from.command, dt * k as f64 / n as f64);
            let c = at(pose);
            least = least.min(c);
            // Each piece of travel counts as grazing by its ends' mean.
            if 0.5 * (before + c) < GRAZING {
                grazing += travel / n as f64;
            }
            before = c;
        }
        total += travel;
    }
    ClearanceProfile {
        least,
        grazing_share: if total > 0.0 { grazing / total } else { 0.0 },
    }
}

/// Why [`best_least_clearances`] gave no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClearanceError {
    /// The lattice would hold more points than [`MAX_POINTS`].
    #[error("the lattice would hold {points} points, more than {max}")]
    TooLarge {
        /// How many.
        points: f64,
        /// The most allowed.
        max: usize,
    },
}

/// The lattice: where point (0, 0) sits, the spacing, points across and up.
fn lattice(world: &World) -> Result<([f64; 2], f64, [usize; 2]), ClearanceError> {
    let (origin, spacing, [nx, ny]) = match world.map() {
        Some(m) => {
            let g = m.grid();
            let h = g.resolution();
            let o = g.origin();
            (
                [o[0] + 0.5 * h, o[1] + 0.5 * h],
                h,
                [g.cols() as f64, g.rows() as f64],
            )
        }
        None => {
            let h = ROOM_SPACING;
            let o = world.origin();
            let n = |extent: f64| (extent / h).floor() + 1.0;
            (o, h, [n(world.width()), n(world.height())])
        }
    };
    if nx * ny > MAX_POINTS as f64 {
        return Err(ClearanceError::TooLarge {
            points: nx * ny,
            max: MAX_POINTS,
        });
    }
    Ok((origin, spacing, [nx as usize, ny as usize]))
}

/// For each pair of points, the largest least clearance (m) a disk of `radius` can keep
/// on any path between them through `world`: none where no path keeps it free, or an
/// end is not free. See the module's documentation for how and to what precision.
///
/// # Errors
/// [`ClearanceError::TooLarge`] for a world of more than [`MAX_POINTS`] lattice points.
pub fn best_least_clearances(
    world: &World,
    radius: f64,
    pairs: &[([f64; 2], [f64; 2])],
) -> Result<Vec<Option<f64>>, ClearanceError> {
    let (origin, h, [nx, ny]) = lattice(world)?;
    let value: Vec<f32> = (0..nx * ny)
        .map(|k| {
            let (i, j) = (k % nx, k / nx);
            let c = world.clearance(origin[0] + i as f64 * h, origin[1] + j as f64 * h, radius);
            if c >= 0.0 { c as f32 } else { f32::NAN }
        })
        .collect();
    let nearest = |p: [f64; 2]| -> Option<usize> {
        let i = ((p[0] - origin[0]) / h).round();
        let j = ((p[1] - origin[1]) / h).round();
        let inside = i >= 0.0 && j >= 0.0 && (i as usize) < nx && (j as usize) < ny;
        inside.then(|| j as usize * nx + i as usize)
    };
    let ends: Vec<Option<[usize; 2]>> = pairs
        .iter()
        .map(|&(a, b)| Some([nearest(a)?, nearest(b)?]))
        .collect();
    let levels = bottlenecks(&value, [nx, ny], &ends);
    Ok(pairs
        .iter()
        .zip(levels)
        .map(|(&(a, b), level)| {
            let at = |p: [f64; 2]| world.exact_clearance(p[0], p[1], radius);
            let c = level?.min(at(a)).min(at(b));
            (c >= 0.0).then_some(c)
        })
        .collect())
}

/// The union–find forest over the lattice's points.
struct Components {
    parent: Vec<u32>,
    /// Per root: the pairs with one end in its component and no answer yet (a map: only
    /// the pairs' ends' components have any).
    pending: std::collections::HashMap<usize, Vec<u32>>,
}

impl Components {
    fn find(&mut self, mut k: usize) -> usize {
        while self.parent[k] as usize != k {
            let up = self.parent[self.parent[k] as usize];
            self.parent[k] = up;
            k = up as usize;
        }
        k
    }

    /// Joins the components of `k` and `n` at `level`: the pairs waiting at the smaller
    /// whose ends now share one get `level` as their answer, the rest wait at the larger.
    fn union(
        &mut self,
        k: usize,
        n: usize,
        level: f64,
        ends: &[Option<[usize; 2]>],
        answer: &mut [Option<f64>],
    ) {
        let (ra, rb) = (self.find(k), self.find(n));
        if ra == rb {
            return;
        }
        let waiting = |r: usize| self.pending.get(&r).map_or(0, Vec::len);
        let (small, large) = if waiting(ra) < waiting(rb) {
            (ra, rb)
        } else {
            (rb, ra)
        };
        self.parent[small] = large as u32;
        for p in self.pending.remove(&small).unwrap_or_default() {
            if answer[p as usize].is_some() {
                continue;
            }
            let [a, b] = ends[p as usize].expect("only pairs with ends wait");
            if self.find(a) == self.find(b) {
                answer[p as usize] = Some(level);
            } else {
                self.pending.entry(large).or_default().push(p);
            }
        }
    }
}

/// Each pair's bottleneck level on the lattice `value` (NaN: blocked), its ends given as
/// point indices: the points join in falling order of value, and the pairs waiting at
/// the smaller of two merging components are checked (small into large, so each pair
/// moves O(log n) times).
fn bottlenecks(
    value: &[f32],
    [nx, ny]: [usize; 2],
    ends: &[Option<[usize; 2]>],
) -> Vec<Option<f64>> {
    let mut order: Vec<u32> = (0..value.len() as u32)
        .filter(|&k| !value[k as usize].is_nan())
        .collect();
    order.sort_unstable_by(|&a, &b| value[b as usize].total_cmp(&value[a as usize]));
    let mut c = Components {
        parent: (0..value.len() as u32).collect(),
        pending: std::collections::HashMap::new(),
    };
    let mut answer: Vec<Option<f64>> = vec![None; ends.len()];
    for (p, e) in ends.iter().enumerate() {
        if let Some([a, b]) = *e {
            if a == b {
                answer[p] = Some(f64::from(value[a])).filter(|v| !v.is_nan());
            } else {
                c.pending.entry(a).or_default().push(p as u32);
                c.pending.entry(b).or_default().push(p as u32);
            }
        }
    }
    let added = |k: usize| !value[k].is_nan();
    let mut joined = vec![false; value.len()];
    for &k in &order {
        let k = k as usize;
        joined[k] = true;
        let level = f64::from(value[k]);
        let (i, j) = ((k % nx) as i64, (k / nx) as i64);
        // The king's moves: the first eight of the grid heuristic's.
        for &(di, dj) in &planner_visibility::MOVES[..8] {
            let (u, w) = (i + i64::from(di), j + i64::from(dj));
            if u < 0 || w < 0 || u >= nx as i64 || w >= ny as i64 {
                continue;
            }
            let n = w as usize * nx + u as usize;
            if !(joined[n] && added(n)) {
                continue;
            }
            c.union(k, n, level, ends, &mut answer);
        }
    }
    answer
}

#[cfg(test)]
mod tests;
