//! Occupancy grids as obstacles: cells that block are squares, and the distance to the
//! nearest square comes from an exact Euclidean distance transform computed once.
//!
//! The transform runs on the grid's *corners* (the lattice of cell vertices), not its
//! centres. The point of a square nearest to a lattice vertex is itself a lattice vertex
//! (clamping integer coordinates to an integer interval stays integral), so the squared
//! distance from every vertex to the nearest blocked square is an exact integer, found in
//! linear time by Felzenszwalb and Huttenlocher's lower-envelope transform, one axis after
//! the other.
//!
//! A point between the vertices gets a lower bound from its cell's four corners: distance
//! is 1-Lipschitz, so `D(v) − |p − v|` bounds it from below at every corner v, and the
//! largest of the four is the answer. It never calls a disk free that overlaps a square,
//! and it is under a cell below the truth (both are property tests against brute force).

use std::sync::{Arc, Mutex};

use crate::GeometryError;

/// What a map says of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// Known to be empty.
    Free,
    /// Known to hold an obstacle.
    Occupied,
    /// Never seen (or, in `scale` mode, seen with a partial cost).
    Unknown,
}

/// Cells a grid may hold: 2³² vertices keep every index in a `u32`.
pub const MAX_CELLS: usize = 1 << 31;

/// An occupancy grid: `cols × rows` square cells of side `resolution`, cell (0, 0) at
/// the lower-left corner `origin` (the map frame's x right, y up; row 0 is the bottom).
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    cols: usize,
    rows: usize,
    resolution: f64,
    origin: [f64; 2],
    cells: Vec<Cell>,
}

impl OccupancyGrid {
    /// A grid from its cells, row by row from the bottom.
    ///
    /// # Errors
    /// When the sizes disagree, the grid is empty or over [`MAX_CELLS`], the resolution is
    /// not positive or the origin not finite.
    pub fn new(
        cols: usize,
        rows: usize,
        resolution: f64,
        origin: [f64; 2],
        cells: Vec<Cell>,
    ) -> Result<Self, GeometryError> {
        crate::positive("resolution", resolution)?;
        crate::finite("origin", origin[0])?;
        crate::finite("origin", origin[1])?;
        if cols == 0 || rows == 0 || cols.checked_mul(rows) != Some(cells.len()) {
            return Err(GeometryError::BadGrid(format!(
                "{cols} × {rows} cells, but {} given",
                cells.len()
            )));
        }
        if cells.len() > MAX_CELLS {
            return Err(GeometryError::BadGrid(format!(
                "{} cells is more than the {MAX_CELLS} a grid may hold",
                cells.len()
            )));
        }
        crate::positive("width", cols as f64 * resolution)?;
        crate::positive("height", rows as f64 * resolution)?;
        Ok(Self {
            cols,
            rows,
            resolution,
            origin,
            cells,
        })
    }

    /// Columns (cells along x).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Rows (cells along y).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Cell side (m).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The lower-left corner of cell (0, 0) (m).
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// The cell in column `col`, row `row` (row 0 at the bottom).
    pub fn cell(&self, col: usize, row: usize) -> Cell {
        self.cells[row * self.cols + col]
    }

    /// Every cell, row by row from the bottom.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// The cell holding (x, y), if the point is on the grid.
    pub fn locate(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let u = ((x - self.origin[0]) / self.resolution).floor();
        let w = ((y - self.origin[1]) / self.resolution).floor();
        // NaN fails both comparisons.
        if u >= 0.0 && w >= 0.0 && u < self.cols as f64 && w < self.rows as f64 {
            Some((u as usize, w as usize))
        } else {
            None
        }
    }
}

/// A grid made into obstacles: which cells block, and the distance to them.
#[derive(Debug)]
pub struct GridObstacles {
    grid: OccupancyGrid,
    unknown_free: bool,
    /// Squared distance (in half-cells²) from each vertex of the half-cell lattice to the
    /// nearest blocking square, `(2 cols + 1) × (2 rows + 1)` row by row; `u32::MAX`
    /// when nothing blocks.
    d2: Vec<u32>,
    /// Connectivity labels per inflation radius, computed on first use.
    components: Mutex<Vec<(u64, Arc<Components>)>>,
}

impl GridObstacles {
    /// Blocks the occupied cells, and the unknown ones unless `unknown_free`, and computes
    /// the distance transform.
    pub fn new(grid: OccupancyGrid, unknown_free: bool) -> Self {
        let d2 = vertex_transform(&grid, unknown_free);
        Self {
            grid,
            unknown_free,
            d2,
            components: Mutex::new(Vec::new()),
        }
    }

    /// The grid.
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// True when unknown cells are traversable.
    pub fn unknown_free(&self) -> bool {
        self.unknown_free
    }

    /// True when the cell blocks.
    pub fn blocks(&self, col: usize, row: usize) -> bool {
        blocks(self.grid.cell(col, row), self.unknown_free)
    }

    /// Distance (m) from fine vertex (i, j), half a cell apart, to the nearest square.
    fn vertex(&self, i: usize, j: usize) -> f64 {
        match self.d2[j * (2 * self.grid.cols + 1) + i] {
            u32::MAX => f64::INFINITY,
            d => f64::from(d).sqrt() * self.grid.resolution * 0.5,
        }
    }

    /// The exact distance (m) from the cell corner (i, j) to the nearest blocking square.
    pub fn vertex_distance(&self, i: usize, j: usize) -> f64 {
        self.vertex(2 * i, 2 * j)
    }

    /// A lower bound on the distance from (x, y) to the nearest blocking square, less
    /// than a cell below the truth (negative inside a square, not its depth). Points off
    /// the grid are bounded through the nearest cell, which is still a lower bound.
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        let g = &self.grid;
        let u = (x - g.origin[0]) / g.resolution;
        let w = (y - g.origin[1]) / g.resolution;
        if u.is_nan() || w.is_nan() {
            return f64::NAN;
        }
        let i = (u.floor().max(0.0) as usize).min(g.cols - 1);
        let j = (w.floor().max(0.0) as usize).min(g.rows - 1);
        // Every blocking square lies outside a free cell: the distance to the cell's own
        // edges bounds it too, and is the better bound deep in a narrow gap.
        let mut best = if self.blocks(i, j) {
            f64::NEG_INFINITY
        } else {
            let (fu, fw) = (u - i as f64, w - j as f64);
            fu.min(1.0 - fu).min(fw).min(1.0 - fw) * g.resolution
        };
        // The quarter of the cell holding the point, on the half-cell lattice.
        let fi = ((2.0 * u).floor().max(0.0) as usize).min(2 * g.cols - 1);
        let fj = ((2.0 * w).floor().max(0.0) as usize).min(2 * g.rows - 1);
        let half = 0.5 * g.resolution;
        for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let d = self.vertex(fi + di, fj + dj);
            let vx = g.origin[0] + (fi + di) as f64 * half;
            let vy = g.origin[1] + (fj + dj) as f64 * half;
            best = best.max(d - (x - vx).hypot(y - vy));
        }
        best
    }

    /// An upper bound (m) on the distance from any point of cell (col, row) to the nearest
    /// blocking square: no point of the cell is farther from every square.
    pub fn cell_upper(&self, col: usize, row: usize) -> f64 {
        let mut far = f64::NEG_INFINITY;
        for dj in 0..=2 {
            for di in 0..=2 {
                far = far.max(self.vertex(2 * col + di, 2 * row + dj));
            }
        }
        // Every point of the cell lies within a quarter diagonal of one of those nine.
        far + self.grid.resolution * std::f64::consts::SQRT_2 / 4.0
    }

    /// The connected components of the cells a disk of `radius` may occupy (cached per
    /// radius): a superset of C_free, so different labels prove that no path exists.
    pub fn components(&self, radius: f64) -> Arc<Components> {
        let key = radius.to_bits();
        let mut cache = self.components.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, c)) = cache.iter().find(|(k, _)| *k == key) {
            return Arc::clone(c);
        }
        let c = Arc::new(Components::label(self, radius));
        cache.push((key, Arc::clone(&c)));
        c
    }
}

fn blocks(cell: Cell, unknown_free: bool) -> bool {
    match cell {
        Cell::Free => false,
        Cell::Occupied => true,
        Cell::Unknown => !unknown_free,
    }
}

/// Exact squared distances (in half-cells²) from every vertex of the half-cell lattice
/// to the nearest blocking square; `u32::MAX` when nothing blocks.
fn vertex_transform(grid: &OccupancyGrid, unknown_free: bool) -> Vec<u32> {
    let (nx, ny) = (2 * grid.cols + 1, 2 * grid.rows + 1);
    let mut seed = vec![false; nx * ny];
    for row in 0..grid.rows {
        for col in 0..grid.cols {
            if blocks(grid.cell(col, row), unknown_free) {
                for dj in 0..=2 {
                    let base = (2 * row + dj) * nx + 2 * col;
                    seed[base..base + 3].fill(true);
                }
            }
        }
    }
    // Along x: the distance to the nearest seed in the row, by two sweeps.
    let mut d2 = vec![u32::MAX; nx * ny];
    for j in 0..ny {
        let (seeds, out) = (&seed[j * nx..(j + 1) * nx], &mut d2[j * nx..(j + 1) * nx]);
        let mut last: Option<usize> = None;
        for q in 0..nx {
            if seeds[q] {
                last = Some(q);
            }
            if let Some(p) = last {
                out[q] = ((q - p) * (q - p)) as u32;
            }
        }
        last = None;
        for q in (0..nx).rev() {
            if seeds[q] {
                last = Some(q);
            }
            if let Some(p) = last {
                out[q] = out[q].min(((p - q) * (p - q)) as u32);
            }
        }
    }
    drop(seed);
    // Along y: the lower envelope of parabolas through each column.
    let mut line = Vec::with_capacity(ny);
    let mut out = vec![0.0; ny];
    let mut scratch = Envelope::default();
    for i in 0..nx {
        line.clear();
        line.extend((0..ny).map(|j| match d2[j * nx + i] {
            u32::MAX => INF,
            d => f64::from(d),
        }));
        scratch.transform(&line, &mut out);
        for (j, d) in out.iter().enumerate() {
            d2[j * nx + i] = if *d >= INF { u32::MAX } else { *d as u32 };
        }
    }
    d2
}

/// No seed in a line: larger than any squared distance on a grid of [`MAX_CELLS`].
const INF: f64 = 1e30;

/// Scratch space of the one-dimensional transform: the lower envelope of the parabolas
/// `(q − p)² + f(p)`.
#[derive(Debug, Default)]
struct Envelope {
    apex: Vec<usize>,
    bound: Vec<f64>,
}

impl Envelope {
    fn transform(&mut self, f: &[f64], out: &mut [f64]) {
        let n = f.len();
        let finite: Vec<usize> = (0..n).filter(|&q| f[q] < INF).collect();
        if finite.is_empty() {
            out.copy_from_slice(f);
            return;
        }
        self.apex.clear();
        self.bound.clear();
        self.apex.push(finite[0]);
        self.bound.push(f64::NEG_INFINITY);
        for &q in &finite[1..] {
            loop {
                let p = *self.apex.last().expect("never emptied below one");
                let s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
                if s <= *self.bound.last().expect("as apex") && self.apex.len() > 1 {
                    self.apex.pop();
                    self.bound.pop();
                } else {
                    self.apex.push(q);
                    self.bound.push(s);
                    break;
                }
            }
        }
        let mut k = 0;
        for (q, o) in out.iter_mut().enumerate() {
            while k + 1 < self.apex.len() && self.bound[k + 1] < q as f64 {
                k += 1;
            }
            let p = self.apex[k];
            let d = q as f64 - p as f64;
            *o = d * d + f[p];
        }
    }
}

/// Connected components of the cells a disk may occupy, 8-connected.
#[derive(Debug)]
pub struct Components {
    cols: usize,
    labels: Vec<u32>,
}

/// Label of a cell no disk centre can occupy.
const NONE: u32 = u32::MAX;

impl Components {
    fn label(obstacles: &GridObstacles, radius: f64) -> Self {
        let g = obstacles.grid();
        let (cols, rows) = (g.cols, g.rows);
        let width = cols as f64 * g.resolution;
        let height = rows as f64 * g.resolution;
        let half = g.resolution * std::f64::consts::FRAC_1_SQRT_2;
        let open = |c: usize, r: usize| {
            // The walls at the map's edge bound the cell's best point too.
            let cx = (c as f64 + 0.5) * g.resolution;
            let cy = (r as f64 + 0.5) * g.resolution;
            let wall = cx.min(width - cx).min(cy).min(height - cy) + half;
            obstacles.cell_upper(c, r) >= radius && wall >= radius
        };
        let mut labels = vec![NONE; cols * rows];
        let mut stack = Vec::new();
        let mut next = 0;
        for start in 0..cols * rows {
            if labels[start] != NONE || !open(start % cols, start / cols) {
                continue;
            }
            labels[start] = next;
            stack.push(start);
            while let Some(k) = stack.pop() {
                let (c, r) = (k % cols, k / cols);
                for dr in -1i64..=1 {
                    for dc in -1i64..=1 {
                        let (nc, nr) = (c as i64 + dc, r as i64 + dr);
                        if nc < 0 || nr < 0 || nc >= cols as i64 || nr >= rows as i64 {
                            continue;
                        }
                        let n = nr as usize * cols + nc as usize;
                        if labels[n] == NONE && open(nc as usize, nr as usize) {
                            labels[n] = next;
                            stack.push(n);
                        }
                    }
                }
            }
            next += 1;
        }
        Self { cols, labels }
    }

    /// The component of cell (col, row); `None` when no disk centre fits in it.
    pub fn of(&self, col: usize, row: usize) -> Option<u32> {
        match self.labels[row * self.cols + col] {
            NONE => None,
            l => Some(l),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn grid(cols: usize, rows: usize, occupied: &[(usize, usize)]) -> OccupancyGrid {
        let mut cells = vec![Cell::Free; cols * rows];
        for &(c, r) in occupied {
            cells[r * cols + c] = Cell::Occupied;
        }
        OccupancyGrid::new(cols, rows, 0.05, [-1.0, 2.0], cells).unwrap()
    }

    /// Exact distance from (x, y) to the nearest blocking square, by trying every one.
    fn brute(o: &GridObstacles, x: f64, y: f64) -> f64 {
        let g = o.grid();
        let mut best = f64::INFINITY;
        for r in 0..g.rows() {
            for c in 0..g.cols() {
                if !o.blocks(c, r) {
                    continue;
                }
                let x0 = g.origin()[0] + c as f64 * g.resolution();
                let y0 = g.origin()[1] + r as f64 * g.resolution();
                let dx = (x0 - x).max(x - (x0 + g.resolution())).max(0.0);
                let dy = (y0 - y).max(y - (y0 + g.resolution())).max(0.0);
                best = best.min(dx.hypot(dy));
            }
        }
        best
    }

    #[test]
    fn one_square_is_measured_from_its_edges() {
        let o = GridObstacles::new(grid(20, 20, &[(10, 10)]), false);
        // The square spans x ∈ [-0.5, -0.45], y ∈ [2.5, 2.55].
        assert!((o.vertex_distance(10, 5) - 0.25).abs() < 1e-12);
        let d = o.distance(-0.475, 2.8);
        assert!(d <= 0.25 + 1e-12 && d > 0.25 - 0.05, "{d}");
        assert!(o.distance(-0.47, 2.52) < 0.0);
    }

    #[test]
    fn an_empty_grid_is_infinitely_far_from_everything() {
        let o = GridObstacles::new(grid(4, 3, &[]), false);
        assert_eq!(o.distance(0.0, 2.0), f64::INFINITY);
    }

    #[test]
    fn unknown_cells_block_unless_free() {
        let mut cells = vec![Cell::Free; 100];
        cells[55] = Cell::Unknown;
        let g = OccupancyGrid::new(10, 10, 0.1, [0.0, 0.0], cells).unwrap();
        assert!(GridObstacles::new(g.clone(), false).distance(0.52, 0.53) < 0.0);
        assert_eq!(GridObstacles::new(g, true).distance(0.55, 0.55), f64::INFINITY);
    }

    #[test]
    fn components_split_at_a_wall() {
        let wall: Vec<_> = (0..30).map(|r| (15, r)).collect();
        let o = GridObstacles::new(grid(30, 30, &wall), false);
        let c = o.components(0.1);
        assert!(c.of(5, 5).is_some());
        assert_ne!(c.of(5, 5), c.of(25, 5));
        assert_eq!(c.of(5, 5), c.of(5, 25));
        assert_eq!(c.of(15, 3), None);
    }

    fn random_grid() -> impl Strategy<Value = (OccupancyGrid, f64, f64)> {
        (2usize..24, 2usize..24, 0.0f64..0.4)
            .prop_flat_map(|(cols, rows, density)| {
                (
                    Just((cols, rows)),
                    proptest::collection::vec(proptest::bool::weighted(density), cols * rows),
                    0.0f64..1.0,
                    0.0f64..1.0,
                )
            })
            .prop_map(|((cols, rows), occupied, fx, fy)| {
                let cells = occupied
                    .into_iter()
                    .map(|o| if o { Cell::Occupied } else { Cell::Free })
                    .collect();
                let g = OccupancyGrid::new(cols, rows, 0.05, [-1.0, 2.0], cells).unwrap();
                // Points up to half a metre off the grid too.
                let x = -1.5 + fx * (cols as f64 * 0.05 + 1.0);
                let y = 1.5 + fy * (rows as f64 * 0.05 + 1.0);
                (g, x, y)
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(5000))]
        /// The bound at any point is at or below the truth, and on the grid by less than a
        /// cell.
        #[test]
        fn distance_is_conservative_and_within_a_cell((g, x, y) in random_grid()) {
            let o = GridObstacles::new(g, false);
            let truth = brute(&o, x, y);
            let bound = o.distance(x, y);
            if truth.is_infinite() {
                prop_assert!(bound.is_infinite());
            } else {
                prop_assert!(bound <= truth + 1e-12, "bound {bound} above truth {truth}");
                // Off the grid only conservativeness matters: the walls are nearer.
                let on_grid = o.grid().locate(x, y).is_some();
                if on_grid && truth > 0.0 {
                    prop_assert!(truth - bound < 0.05, "bound {bound}, truth {truth}");
                } else if truth == 0.0 {
                    prop_assert!(bound <= 1e-12);
                }
            }
        }

        /// A disk the bound calls free overlaps no blocking square.
        #[test]
        fn a_free_disk_touches_no_square((g, x, y) in random_grid(), r in 0.0f64..0.3) {
            let o = GridObstacles::new(g, false);
            if o.distance(x, y) >= r {
                prop_assert!(brute(&o, x, y) >= r);
            }
        }
    }
}
