//! Correlative scan matching: the poses among a set of free cells, at every heading,
//! where one scan fits the likelihood field best, found exactly by branch and bound (the
//! search Cartographer's global matcher runs, over a table of maxima per block of cells).
//!
//! A particle filter searching for a lost robot has particles that are sparse in the
//! pose's three dimensions: 50 000 over a disk of 5 m put one in fifty 5 cm × 5 cm × 5°
//! bins. The matcher looks at every one, so the search starts with the true pose among
//! its hypotheses wherever the scan singles it out, and with every look-alike place too
//! (up to `max_matches` of them), for the filter to tell apart as the robot moves.

use model::Pose;

use crate::{LikelihoodField, MISS_SAMPLES};

/// A pose where the scan fits, and how well: the beams' summed scores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Match {
    /// The robot's pose (map frame): a free cell's centre and a heading of the search's.
    pub pose: Pose,
    /// The summed scores of the beams' end points from it (as the filter weighs them).
    pub score: f32,
}

/// What the matcher looks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchSearch {
    /// At most this many matches, the best, each at least `separation` from the others.
    pub max_matches: usize,
    /// Matches scoring more than this under the best are left out.
    pub margin: f32,
    /// Two poses closer than this in position (m) and heading (rad) are one place.
    pub separation: [f64; 2],
}

/// The most cells a search's table may have; a larger search (a whole large map) finds
/// nothing rather than allocating without bound.
pub const MAX_WINDOW: usize = 1 << 24;

/// Cells the farthest beam's end moves from one of the search's headings to the next:
/// two, which halves the search against one, and leaves the best heading at most a
/// cell's width at that beam from a heading searched (the particles seeded round a match
/// spread wider than that).
const HEADING_CELLS: f64 = 2.0;

/// Levels of block maxima: blocks of up to 2⁷ = 128 cells a side.
const LEVELS: usize = 8;

/// The best poses for `beams` (end points in the robot's frame) and `misses` (points
/// along beams that returned nothing), scored as [`crate::ParticleFilter::correct`]
/// scores them, among the free cells `cells` (indices as
/// [`LikelihoodField::free_cell`]'s), at headings [`HEADING_CELLS`] cells' widths apart
/// at the farthest beam's end. The first is the best pose an exhaustive search
/// finds; the others, no two within the separation, are the best leaves the search
/// reached, greedily thinned (a leaf beaten by a kept neighbour is dropped).
pub fn best_matches(
    field: &LikelihoodField,
    beams: &[[f64; 2]],
    misses: &[[[f64; 2]; MISS_SAMPLES]],
    cells: &[usize],
    search: &MatchSearch,
) -> Vec<Match> {
    if beams.is_empty() && misses.is_empty() || cells.is_empty() || search.max_matches == 0 {
        return Vec::new();
    }
    let Some(tables) = Tables::new(field, beams, misses, cells) else {
        return Vec::new();
    };
    let mut kept = Kept::new(*search, field.resolution(), &tables);
    tables.search(&mut kept);
    kept.into_matches(&tables, field)
}

/// One branch of the search: the candidate cells `[i, i + 2^level)` × `[j, j + 2^level)`
/// of the box at one heading, and the most its beams can score there.
#[derive(Debug, Clone, Copy)]
struct Node {
    heading: u32,
    i: i32,
    j: i32,
    level: u8,
    bound: f32,
}

/// The tables a search reads: per heading the beams' offsets in cells, per level the
/// scores' maxima over blocks, and which blocks hold a candidate cell.
struct Tables {
    /// The candidates' box: its lower-left cell and its size.
    low: [i64; 2],
    size: [usize; 2],
    /// The scores' window: its lower-left corner and its size.
    window_low: [i64; 2],
    window: [usize; 2],
    /// `maxima[l][b * window[0] + a]`: the best score over corners `[a, a + 2^l)` ×
    /// `[b, b + 2^l)` of the window.
    maxima: Vec<Vec<f32>>,
    /// `blocked[l][b * window[0] + a]`: whether every corner of the block is in (or on)
    /// something the map holds.
    blocked: Vec<Vec<bool>>,
    /// `any[l][j * size[0] + i]`: whether a candidate lies in the block at `(i, j)`.
    any: Vec<Vec<bool>>,
    /// Per heading, each beam's offset from a cell to the corner its end point rounds
    /// to, as an index step in the window.
    offsets: Vec<Vec<isize>>,
    /// Per heading, the same for each point along each beam that returned nothing.
    miss_offsets: Vec<Vec<[isize; MISS_SAMPLES]>>,
    /// What a miss the map blocks costs: the far score.
    far: f32,
    headings: usize,
    step: f64,
    top: usize,
}

impl Tables {
    fn new(
        field: &LikelihoodField,
        beams: &[[f64; 2]],
        misses: &[[[f64; 2]; MISS_SAMPLES]],
        cells: &[usize],
    ) -> Option<Self> {
        let (columns, res) = (field.corners()[0], field.resolution());
        let cell = |k: usize| {
            let c = field.cell_index(k);
            [(c % columns) as i64, (c / columns) as i64]
        };
        let (mut low, mut high) = ([i64::MAX; 2], [i64::MIN; 2]);
        for &k in cells {
            let c = cell(k);
            for a in 0..2 {
                low[a] = low[a].min(c[a]);
                high[a] = high[a].max(c[a]);
            }
        }
        let size = [
            (high[0] - low[0] + 1) as usize,
            (high[1] - low[1] + 1) as usize,
        ];
        let top = (0..LEVELS)
            .find(|&l| 1usize << l >= size[0].max(size[1]))
            .unwrap_or(LEVELS - 1);
        let reach = beams
            .iter()
            .chain(misses.iter().flatten())
            .map(|b| b[0].hypot(b[1]))
            .fold(0.0, f64::max);
        let step = (HEADING_CELLS * res / reach.max(res)).min(0.2);
        let headings = (std::f64::consts::TAU / step).ceil() as usize;
        let step = std::f64::consts::TAU / headings as f64;
        let r = (reach / res).ceil() as i64 + 2;
        let window_low = [low[0] - r, low[1] - r];
        let span = |a: usize| size[a] as i64 + 2 * r + (1i64 << top);
        let window = [span(0) as usize, span(1) as usize];
        if window[0].saturating_mul(window[1]).saturating_mul(top + 1) > MAX_WINDOW {
            return None;
        }
        let mut tables = Self {
            low,
            size,
            window_low,
            window,
            maxima: Vec::new(),
            blocked: Vec::new(),
            any: Vec::new(),
            offsets: Vec::new(),
            miss_offsets: Vec::new(),
            far: field.far_score(),
            headings,
            step,
            top,
        };
        tables.fill_maxima(field);
        tables.fill_any(cells.iter().map(|&k| cell(k)));
        tables.fill_offsets(beams, misses, res);
        Some(tables)
    }

    /// Level 0 is the field's scores over the window (the far score off the table);
    /// each level above takes the best of four blocks of the one below.
    fn fill_maxima(&mut self, field: &LikelihoodField) {
        let [w, h] = self.window;
        let mut base = Vec::with_capacity(w * h);
        for b in 0..h as i64 {
            for a in 0..w as i64 {
                base.push(field.corner_score(self.window_low[0] + a, self.window_low[1] + b));
            }
        }
        let wall = field.wall_score();
        self.blocked.push(base.iter().map(|&v| v >= wall).collect());
        self.maxima.push(base);
        for l in 1..=self.top {
            let below = &self.maxima[l - 1];
            let half = 1usize << (l - 1);
            let at = |a: usize, b: usize| {
                if a < w && b < h {
                    below[b * w + a]
                } else {
                    f32::NEG_INFINITY
                }
            };
            let mut level = Vec::with_capacity(w * h);
            for b in 0..h {
                for a in 0..w {
                    let m = at(a, b)
                        .max(at(a + half, b))
                        .max(at(a, b + half))
                        .max(at(a + half, b + half));
                    level.push(m);
                }
            }
            self.maxima.push(level);
            let below = &self.blocked[l - 1];
            // Off the window counts as blocked: no leaf's point lies there.
            let at = |a: usize, b: usize| a >= w || b >= h || below[b * w + a];
            let level = (0..w * h)
                .map(|k| {
                    let (a, b) = (k % w, k / w);
                    at(a, b) && at(a + half, b) && at(a, b + half) && at(a + half, b + half)
                })
                .collect();
            self.blocked.push(level);
        }
    }

    fn fill_any(&mut self, cells: impl Iterator<Item = [i64; 2]>) {
        let [w, h] = self.size;
        let mut base = vec![false; w * h];
        for c in cells {
            base[(c[1] - self.low[1]) as usize * w + (c[0] - self.low[0]) as usize] = true;
        }
        self.any.push(base);
        for l in 1..=self.top {
            let below = &self.any[l - 1];
            let half = 1usize << (l - 1);
            let at = |a: usize, b: usize| a < w && b < h && below[b * w + a];
            let level = (0..w * h)
                .map(|k| {
                    let (a, b) = (k % w, k / w);
                    at(a, b) || at(a + half, b) || at(a, b + half) || at(a + half, b + half)
                })
                .collect();
            self.any.push(level);
        }
    }

    /// A cell's centre is half a cell past its lower-left corner; the field rounds an end
    /// point to its nearest corner, so the beam's offset in corners is ⌊½ + ½ + d/res⌋.
    fn fill_offsets(&mut self, beams: &[[f64; 2]], misses: &[[[f64; 2]; MISS_SAMPLES]], res: f64) {
        let w = self.window[0] as isize;
        let origin = (self.low[1] - self.window_low[1]) as isize * w
            + (self.low[0] - self.window_low[0]) as isize;
        for k in 0..self.headings {
            let (s, c) = self.heading(k).sin_cos();
            let offset = |[bx, by]: [f64; 2]| {
                let du = ((c * bx - s * by) / res + 1.0).floor() as isize;
                let dv = ((s * bx + c * by) / res + 1.0).floor() as isize;
                origin + dv * w + du
            };
            self.offsets
                .push(beams.iter().map(|&b| offset(b)).collect());
            let rays = misses.iter().map(|ray| ray.map(offset)).collect();
            self.miss_offsets.push(rays);
        }
    }

    fn heading(&self, k: usize) -> f64 {
        -std::f64::consts::PI + k as f64 * self.step
    }

    /// The most the beams at heading `k` can score from the block of `level` at the
    /// box's cell `(i, j)`; none when the block holds no candidate.
    fn bound(&self, k: usize, i: i32, j: i32, level: usize) -> Option<f32> {
        let [w, h] = self.size;
        let (i, j) = (i as usize, j as usize);
        if i >= w || j >= h || !self.any[level][j * w + i] {
            return None;
        }
        let at = (j * self.window[0] + i) as isize;
        let table = &self.maxima[level];
        let hits: f32 = self.offsets[k]
            .iter()
            .map(|&o| table[(at + o) as usize])
            .sum();
        // A miss costs a leaf the far score when the map blocks any point along it; a
        // whole block only when one point is blocked from every leaf in it.
        let blocked = &self.blocked[level];
        let seen = self.miss_offsets[k]
            .iter()
            .filter(|ray| ray.iter().any(|&o| blocked[(at + o) as usize]))
            .count();
        Some(hits + seen as f32 * self.far)
    }

    /// Depth first from the best root, the better child first, each branch cut when it
    /// cannot beat what is kept.
    fn search(&self, kept: &mut Kept) {
        let block = 1i32 << self.top;
        let mut roots = Vec::new();
        for k in 0..self.headings {
            for j in (0..self.size[1] as i32).step_by(block as usize) {
                for i in (0..self.size[0] as i32).step_by(block as usize) {
                    if let Some(bound) = self.bound(k, i, j, self.top) {
                        let (heading, level) = (k as u32, self.top as u8);
                        roots.push(Node {
                            heading,
                            i,
                            j,
                            level,
                            bound,
                        });
                    }
                }
            }
        }
        roots.sort_by(|a, b| b.bound.total_cmp(&a.bound));
        let mut stack = Vec::new();
        let mut children = Vec::with_capacity(4);
        for root in roots {
            stack.push(root);
            while let Some(n) = stack.pop() {
                if n.bound <= kept.threshold() {
                    continue;
                }
                if n.level == 0 {
                    kept.offer(n);
                    continue;
                }
                let (l, half) = (n.level as usize - 1, 1i32 << (n.level - 1));
                children.clear();
                for (di, dj) in [(0, 0), (half, 0), (0, half), (half, half)] {
                    let (i, j) = (n.i + di, n.j + dj);
                    if let Some(bound) = self.bound(n.heading as usize, i, j, l) {
                        let level = l as u8;
                        children.push(Node {
                            heading: n.heading,
                            i,
                            j,
                            level,
                            bound,
                        });
                    }
                }
                // The best child is pushed last, so popped first.
                children.sort_by(|a, b| a.bound.total_cmp(&b.bound));
                stack.extend_from_slice(&children);
            }
        }
    }

    fn pose(&self, n: &Node, field: &LikelihoodField) -> Pose {
        let [x, y] = field.corner([self.low[0] + i64::from(n.i), self.low[1] + i64::from(n.j)]);
        let half = 0.5 * field.resolution();
        Pose::new(x + half, y + half, self.heading(n.heading as usize))
    }
}

/// The matches kept so far, best first, no two within the separation.
struct Kept {
    search: MatchSearch,
    nodes: Vec<Node>,
    /// Positions (cells) and heading steps within which two leaves are one place.
    cells: f64,
    headings: f64,
    turn: f64,
}

impl Kept {
    fn new(search: MatchSearch, resolution: f64, tables: &Tables) -> Self {
        Self {
            search,
            nodes: Vec::new(),
            cells: search.separation[0] / resolution,
            headings: search.separation[1] / tables.step,
            turn: tables.headings as f64,
        }
    }

    /// What a leaf must beat: the last kept when the list is full, and never less than
    /// the margin under the best.
    fn threshold(&self) -> f32 {
        let Some(best) = self.nodes.first() else {
            return f32::NEG_INFINITY;
        };
        let floor = best.bound - self.search.margin;
        if self.nodes.len() >= self.search.max_matches {
            floor.max(self.nodes[self.nodes.len() - 1].bound)
        } else {
            floor
        }
    }

    fn near(&self, a: &Node, b: &Node) -> bool {
        let (di, dj) = (f64::from(a.i - b.i), f64::from(a.j - b.j));
        let dk = (f64::from(a.heading) - f64::from(b.heading)).abs();
        let dk = dk.min(self.turn - dk);
        di.hypot(dj) < self.cells && dk < self.headings
    }

    /// Keeps leaf `n` unless a kept one near it is at least as good; drops the kept ones
    /// near it that it beats.
    fn offer(&mut self, n: Node) {
        if self
            .nodes
            .iter()
            .any(|m| self.near(m, &n) && m.bound >= n.bound)
        {
            return;
        }
        let nodes = std::mem::take(&mut self.nodes);
        self.nodes = nodes.into_iter().filter(|m| !self.near(m, &n)).collect();
        let at = self.nodes.partition_point(|m| m.bound >= n.bound);
        self.nodes.insert(at, n);
        let floor = self.nodes[0].bound - self.search.margin;
        self.nodes.retain(|m| m.bound >= floor);
        self.nodes.truncate(self.search.max_matches);
    }

    fn into_matches(self, tables: &Tables, field: &LikelihoodField) -> Vec<Match> {
        self.nodes
            .iter()
            .map(|n| Match {
                pose: tables.pose(n, field),
                score: n.bound,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::{Cell, GridObstacles, OccupancyGrid, World};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    type Misses = Vec<[[f64; 2]; MISS_SAMPLES]>;

    /// A room of random boxes on a grid (its origin and the march's step off the cells'
    /// multiples, so that no end point lies exactly between two corners, where the
    /// filter's rounding and the matcher's may differ), its field, and a scan from
    /// `truth`: the end
    /// points of beams marched to the first occupied cell within [`REACH`], and points
    /// along the beams that found none.
    fn scene(seed: u64) -> (World, LikelihoodField, Vec<[f64; 2]>, Misses, Pose) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (w, h, res) = (48, 36, 0.05);
        let mut cells = vec![Cell::Free; w * h];
        for j in 0..h {
            for i in 0..w {
                if i == 0 || j == 0 || i == w - 1 || j == h - 1 {
                    cells[j * w + i] = Cell::Occupied;
                }
            }
        }
        for _ in 0..6 {
            let (i, j) = (rng.random_range(2..w - 6), rng.random_range(2..h - 6));
            let (a, b) = (rng.random_range(1..5), rng.random_range(1..5));
            for jj in j..j + b {
                for ii in i..i + a {
                    cells[jj * w + ii] = Cell::Occupied;
                }
            }
        }
        let grid = OccupancyGrid::new(w, h, res, [-0.3013, 0.2007], cells.clone()).unwrap();
        let world = World::on_map(GridObstacles::new(grid, false), vec![]);
        let model = crate::SensorModel {
            range_max: 3.5,
            ..crate::LocalizationConfig::DEFAULT.sensor
        };
        let field = LikelihoodField::new(&world, &model).unwrap();
        let k = rng.random_range(0..field.free_cells());
        let ([x, y], side) = field.free_cell(k);
        let truth = Pose::new(
            x + side * 0.3,
            y + side * 0.6,
            rng.random::<f64>() * 6.0 - 3.0,
        );
        let (mut beams, mut misses) = (Vec::new(), Vec::new());
        for b in 0..40 {
            let a = truth.theta + b as f64 * std::f64::consts::TAU / 40.0;
            let rel = a - truth.theta;
            let mut r = 0.0;
            let mut hit = false;
            while r < REACH {
                r += 0.0097;
                let (px, py) = (truth.x + r * a.cos(), truth.y + r * a.sin());
                let (i, j) = (((px + 0.3013) / res).floor(), ((py - 0.2007) / res).floor());
                if i < 0.0 || j < 0.0 || i >= w as f64 || j >= h as f64 {
                    break;
                }
                if cells[j as usize * w + i as usize] == Cell::Occupied {
                    beams.push([r * rel.cos(), r * rel.sin()]);
                    hit = true;
                    break;
                }
            }
            if !hit {
                misses.push(std::array::from_fn(|k| {
                    let d = REACH * (k + 1) as f64 / MISS_SAMPLES as f64;
                    [d * rel.cos(), d * rel.sin()]
                }));
            }
        }
        (world, field, beams, misses, truth)
    }

    /// How far the scenes' scans see (m): less than the room, so some beams miss.
    const REACH: f64 = 1.2;

    /// Every candidate cell at every heading, scored as the search scores a leaf.
    fn exhaustive(
        field: &LikelihoodField,
        beams: &[[f64; 2]],
        misses: &[[[f64; 2]; MISS_SAMPLES]],
        cells: &[usize],
    ) -> Vec<Match> {
        let tables = Tables::new(field, beams, misses, cells).unwrap();
        let mut all = Vec::new();
        for &c in cells {
            let index = field.cell_index(c);
            let cols = field.corners()[0];
            let (ci, cj) = ((index % cols) as i64, (index / cols) as i64);
            for k in 0..tables.headings {
                let (s, co) = tables.heading(k).sin_cos();
                let corner = |[bx, by]: [f64; 2]| {
                    let du = ((co * bx - s * by) / field.resolution() + 1.0).floor() as i64;
                    let dv = ((s * bx + co * by) / field.resolution() + 1.0).floor() as i64;
                    field.corner_score(ci + du, cj + dv)
                };
                let hits: f32 = beams.iter().map(|&b| corner(b)).sum();
                let wall = field.wall_score();
                let seen = misses
                    .iter()
                    .filter(|ray| ray.iter().any(|&p| corner(p) >= wall))
                    .count();
                let score = hits + seen as f32 * field.far_score();
                let i = (ci - tables.low[0]) as i32;
                let j = (cj - tables.low[1]) as i32;
                let n = Node {
                    heading: k as u32,
                    i,
                    j,
                    level: 0,
                    bound: score,
                };
                all.push(Match {
                    pose: tables.pose(&n, field),
                    score,
                });
            }
        }
        all.sort_by(|a, b| b.score.total_cmp(&a.score));
        all
    }

    const SEARCH: MatchSearch = MatchSearch {
        max_matches: 6,
        margin: 40.0,
        separation: [0.3, 0.3],
    };

    #[test]
    fn the_best_match_is_the_best_of_every_pose_and_scores_as_the_filter_does() {
        let mut missed = 0;
        for seed in 0..8 {
            let (_, field, beams, misses, truth) = scene(seed);
            missed += misses.len();
            let cells: Vec<usize> = (0..field.free_cells()).collect();
            let found = best_matches(&field, &beams, &misses, &cells, &SEARCH);
            let all = exhaustive(&field, &beams, &misses, &cells);
            assert_eq!(found[0].score, all[0].score, "seed {seed}");
            for m in &found {
                // The filter's own weighing of the pose agrees (to rounding of a sum).
                let fit = crate::filter::fit(&field, m.pose, &beams)
                    + crate::filter::seen_through(&field, m.pose, &misses);
                assert!(
                    (fit - m.score).abs() < 1e-3 * fit.abs().max(1.0),
                    "{fit} {m:?}"
                );
                assert!(m.score >= found[0].score - SEARCH.margin);
                // No two are one place.
                let twins = found.iter().filter(|o| {
                    o.pose.distance(&m.pose) < SEARCH.separation[0]
                        && model::wrap_angle(o.pose.theta - m.pose.theta).abs()
                            < SEARCH.separation[1]
                });
                assert_eq!(twins.count(), 1, "seed {seed}: {m:?}");
            }
            for (a, b) in found.iter().zip(found.iter().skip(1)) {
                assert!(a.score >= b.score);
            }
            // Not vacuous: the scan singles out the truth.
            let e = found[0].pose.distance(&truth);
            let turn = model::wrap_angle(found[0].pose.theta - truth.theta).abs();
            assert!(
                e < 0.1 && turn < 0.1,
                "seed {seed}: {:?} against {truth:?}",
                found[0]
            );
        }
        assert!(missed > 20, "{missed}");
    }

    #[test]
    fn a_subset_of_cells_is_searched_alone() {
        let (_, field, beams, misses, truth) = scene(3);
        let far: Vec<usize> = (0..field.free_cells())
            .filter(|&k| {
                let ([x, y], _) = field.free_cell(k);
                (x - truth.x).hypot(y - truth.y) > 0.6
            })
            .collect();
        let found = best_matches(&field, &beams, &misses, &far, &SEARCH);
        assert!(!found.is_empty());
        let all = exhaustive(&field, &beams, &misses, &far);
        assert_eq!(found[0].score, all[0].score);
        assert!(found.iter().all(|m| m.pose.distance(&truth) > 0.55));
        assert!(best_matches(&field, &[], &[], &far, &SEARCH).is_empty());
        assert!(best_matches(&field, &beams, &misses, &[], &SEARCH).is_empty());
        // Misses alone still place the robot somewhere.
        assert!(!best_matches(&field, &[], &misses, &far, &SEARCH).is_empty());
    }
}
