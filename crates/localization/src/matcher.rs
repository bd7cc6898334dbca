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
    /// The spacing of the headings searched (rad): the true heading may lie half of it
    /// from this one's.
    pub heading_step: f64,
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
pub const HEADING_CELLS: f64 = 2.0;

/// The farthest point a search takes, in cells: past it the offsets' arithmetic would
/// lose its meaning long before the search its point.
const MAX_REACH: f64 = 1e6;

/// Nodes a search visits at most: it returns what it has kept by then.
pub const MAX_NODES: usize = 1 << 23;

/// Levels of block maxima: blocks of up to 2⁷ = 128 cells a side.
const LEVELS: usize = 8;

/// The best poses for `beams` (end points in the robot's frame) and `misses` (points
/// along beams that returned nothing), scored as [`crate::ParticleFilter::correct`]
/// scores them, among the free cells `cells` (indices as
/// [`LikelihoodField::free_cell`]'s), at headings [`HEADING_CELLS`] cells' widths apart
/// at the farthest beam's end. The first is the best pose an exhaustive search
/// finds (for a field whose far score is at most zero, as the product model's; a search
/// cut short after [`MAX_NODES`] nodes returns the best it reached); the others, no two
/// within the separation, are the best leaves the search reached, greedily thinned (a
/// leaf beaten by a kept neighbour is dropped). A leaf scores as the filter weighs its
/// pose, to the rounding of a point exactly between two corners. Nothing is found for a
/// point that is not finite, or a search whose tables would pass [`MAX_WINDOW`].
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
    // A miss costs only under a model whose scores are logarithms (the far score is the
    // lowest, and negative); nav2_amcl's sum of cubes has no cost for it and ignores it.
    let misses = if field.far_score() <= 0.0 {
        misses
    } else {
        &[]
    };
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
    /// Corners across and up on the field's table.
    corners: [i64; 2],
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
        let points = || beams.iter().chain(misses.iter().flatten());
        if !points().flatten().all(|v| v.is_finite()) {
            return None;
        }
        let reach = points().map(|b| b[0].hypot(b[1])).fold(0.0, f64::max);
        if reach / res > MAX_REACH {
            return None;
        }
        let step = (HEADING_CELLS * res / reach.max(res)).min(0.2);
        let headings = (std::f64::consts::TAU / step).ceil() as usize;
        let step = std::f64::consts::TAU / headings as f64;
        if headings * (beams.len() + MISS_SAMPLES * misses.len()) > MAX_WINDOW {
            return None;
        }
        // Corners off the table all score the far score and block nothing, so an offset
        // that takes every block off the table is as good as the least that does
        // ([`Tables::clamp`]), and the window need reach no further than that.
        let (r, block) = ((reach / res).ceil() as i64 + 2, 1i64 << top);
        let corners = field.corners().map(|c| c as i64);
        let span = |a: usize| size[a] as i64 + 2 * block;
        let window_low = [0, 1].map(|a| (low[a] - r).max(-span(a)));
        let window_high = [0, 1].map(|a| (high[a] + 1 + r + block).min(corners[a] + span(a)));
        let window = [0, 1].map(|a| (window_high[a] - window_low[a]) as usize);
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
            corners,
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
        let blocked = base.iter().map(|&v| v >= wall).collect();
        // Off the window is off the table, or where no leaf's point lies: unblocked
        // (which can only raise a bound).
        self.blocked = pyramid(blocked, self.window, self.top, false, |x, y| x && y);
        self.maxima = pyramid(base, self.window, self.top, f32::NEG_INFINITY, f32::max);
    }

    fn fill_any(&mut self, cells: impl Iterator<Item = [i64; 2]>) {
        let [w, h] = self.size;
        let mut base = vec![false; w * h];
        for c in cells {
            base[(c[1] - self.low[1]) as usize * w + (c[0] - self.low[0]) as usize] = true;
        }
        self.any = pyramid(base, self.size, self.top, false, |x, y| x || y);
    }

    /// A cell's centre is half a cell past its lower-left corner; the field rounds an end
    /// point to its nearest corner, so the beam's offset in corners is ⌊½ + ½ + d/res⌋.
    fn fill_offsets(&mut self, beams: &[[f64; 2]], misses: &[[[f64; 2]; MISS_SAMPLES]], res: f64) {
        let w = self.window[0] as isize;
        let origin = (self.low[1] - self.window_low[1]) as isize * w
            + (self.low[0] - self.window_low[0]) as isize;
        let range = [0, 1].map(|a| self.offset_range(a));
        for k in 0..self.headings {
            let (s, c) = self.heading(k).sin_cos();
            let offset = |[bx, by]: [f64; 2]| {
                let du =
                    (((c * bx - s * by) / res + 1.0).floor() as i64).clamp(range[0].0, range[0].1);
                let dv =
                    (((s * bx + c * by) / res + 1.0).floor() as i64).clamp(range[1].0, range[1].1);
                origin + dv as isize * w + du as isize
            };
            self.offsets
                .push(beams.iter().map(|&b| offset(b)).collect());
            let rays = misses.iter().map(|ray| ray.map(offset)).collect();
            self.miss_offsets.push(rays);
        }
    }

    /// The offsets along `axis` that can matter: the search's blocks, offset by `d`,
    /// cover corners `low + d` to `low + d + size + block − 2`, so from
    /// `−(low + size + 2·block − 1)` down, or from `corners − low` up, every one lies
    /// wholly off the table, where each maxes at the far score and blocks nothing:
    /// any offset past those ends is as good as the end.
    fn offset_range(&self, axis: usize) -> (i64, i64) {
        let (low, size, block) = (self.low[axis], self.size[axis] as i64, 1i64 << self.top);
        (-(low + size + 2 * block - 1), self.corners[axis] - low)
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
        let here = (j * self.window[0] + i) as isize;
        let at = |o: isize| (here + o) as usize;
        let table = &self.maxima[level];
        let hits: f32 = self.offsets[k].iter().map(|&o| table[at(o)]).sum();
        if self.miss_offsets[k].is_empty() {
            return Some(hits);
        }
        // A miss costs a leaf the far score when the map blocks any point along it; a
        // whole block only when one point is blocked from every leaf in it.
        let blocked = &self.blocked[level];
        let seen = self.miss_offsets[k]
            .iter()
            .filter(|ray| ray.iter().any(|&o| blocked[at(o)]))
            .count();
        // (Counted only when there is one: a far score of −∞ times none is no number.)
        Some(if seen == 0 {
            hits
        } else {
            hits + seen as f32 * self.far
        })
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
        let mut visited = 0usize;
        for root in roots {
            stack.push(root);
            while let Some(n) = stack.pop() {
                visited += 1;
                if visited > MAX_NODES {
                    return;
                }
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

/// Levels 0 to `top` over a grid of `w × h`, `base` its level 0 row by row: level l's
/// entry at (a, b) joins the entries of level l − 1 at (a, b) and half its block's side
/// (2^(l−1)) across, up and both, so it covers the block `[a, a + 2^l)` × `[b, b + 2^l)`;
/// `outside` stands for an entry past the grid.
fn pyramid<T: Copy>(
    base: Vec<T>,
    [w, h]: [usize; 2],
    top: usize,
    outside: T,
    join: impl Fn(T, T) -> T,
) -> Vec<Vec<T>> {
    let mut levels = vec![base];
    for l in 1..=top {
        let below = &levels[l - 1];
        let half = 1usize << (l - 1);
        let at = |a: usize, b: usize| {
            if a < w && b < h {
                below[b * w + a]
            } else {
                outside
            }
        };
        let mut level = Vec::with_capacity(w * h);
        for b in 0..h {
            for a in 0..w {
                let x = join(at(a, b), at(a + half, b));
                level.push(join(join(x, at(a, b + half)), at(a + half, b + half)));
            }
        }
        levels.push(level);
    }
    levels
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
                heading_step: tables.step,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests;
