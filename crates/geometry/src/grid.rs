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

    /// The cell holding (x, y) as (column, row), if the point is on the grid.
    pub fn locate(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        locate(self.origin, self.resolution, [self.cols, self.rows], x, y)
    }
}

/// The cell (column, row) of a `size` grid of `resolution` cells from `origin` holding
/// (x, y); `None` off the grid. NaN fails the comparisons; for u ≥ 0 truncation is the
/// floor (and spares the libm call `floor` is without SSE4.1).
fn locate(
    origin: [f64; 2],
    resolution: f64,
    size: [usize; 2],
    x: f64,
    y: f64,
) -> Option<(usize, usize)> {
    let u = (x - origin[0]) / resolution;
    let w = (y - origin[1]) / resolution;
    (u >= 0.0 && w >= 0.0 && u < size[0] as f64 && w < size[1] as f64)
        .then_some((u as usize, w as usize))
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
}

impl GridObstacles {
    /// Blocks the occupied cells, and the unknown ones unless `unknown_free`, and computes
    /// the distance transform.
    pub fn new(grid: OccupancyGrid, unknown_free: bool) -> Self {
        let (nx, ny) = (2 * grid.cols + 1, 2 * grid.rows + 1);
        let d2 = crate::transform::vertex_transform(seed_lattice(&grid, unknown_free), nx, ny);
        Self {
            grid,
            unknown_free,
            d2,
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
    pub(crate) fn vertex(&self, i: usize, j: usize) -> f64 {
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
        // A float-to-integer cast truncates and saturates at 0: for u ≥ 0 it is the floor,
        // and it spares the libm call `floor` is without SSE4.1.
        let i = (u as usize).min(g.cols - 1);
        let j = (w as usize).min(g.rows - 1);
        // Every blocking square lies outside a free cell: the distance to the cell's own
        // edges bounds it too, and is the better bound deep in a narrow gap.
        let mut best = if self.blocks(i, j) {
            f64::NEG_INFINITY
        } else {
            let (fu, fw) = (u - i as f64, w - j as f64);
            fu.min(1.0 - fu).min(fw).min(1.0 - fw) * g.resolution
        };
        // The quarter of the cell holding the point, on the half-cell lattice.
        let fi = ((2.0 * u) as usize).min(2 * g.cols - 1);
        let fj = ((2.0 * w) as usize).min(2 * g.rows - 1);
        let half = 0.5 * g.resolution;
        for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let d = self.vertex(fi + di, fj + dj);
            let vx = g.origin[0] + (fi + di) as f64 * half;
            let vy = g.origin[1] + (fj + dj) as f64 * half;
            // hypot's care with overflow is not needed at map scale, and costs.
            let (ex, ey) = (x - vx, y - vy);
            best = best.max(d - (ex * ex + ey * ey).sqrt());
        }
        best
    }

    /// A cheaper, looser lower bound than [`GridObstacles::distance`], for skipping ahead
    /// in free space: the nearest half-cell lattice point's distance, less how far away it
    /// is. Points off the grid get the nearest lattice point on it, still a lower bound.
    pub fn rough_distance(&self, x: f64, y: f64) -> f64 {
        let g = &self.grid;
        let u = 2.0 * (x - g.origin[0]) / g.resolution + 0.5;
        let w = 2.0 * (y - g.origin[1]) / g.resolution + 0.5;
        if u.is_nan() || w.is_nan() {
            return f64::NAN;
        }
        let i = (u as usize).min(2 * g.cols);
        let j = (w as usize).min(2 * g.rows);
        let half = 0.5 * g.resolution;
        let (ex, ey) = (
            x - g.origin[0] - i as f64 * half,
            y - g.origin[1] - j as f64 * half,
        );
        self.vertex(i, j) - (ex * ex + ey * ey).sqrt()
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

    /// The connected components of the cells a disk of `radius` may occupy, the map's
    /// cells alone (a [`crate::World`] also carves out its shapes: use
    /// [`crate::World::components`]).
    pub fn components(&self, radius: f64) -> Components {
        Components::label(self, open_cells(self, radius))
    }
}

fn blocks(cell: Cell, unknown_free: bool) -> bool {
    match cell {
        Cell::Free => false,
        Cell::Occupied => true,
        Cell::Unknown => !unknown_free,
    }
}

/// The half-cell lattice, `(2 cols + 1) × (2 rows + 1)` row by row, marking the vertices
/// that touch a blocking square: the seeds of the distance transform.
fn seed_lattice(grid: &OccupancyGrid, unknown_free: bool) -> Vec<bool> {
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
    seed
}

/// Per cell, whether some point of it may be a free disk centre: its upper bound on the
/// distance to the squares, and to the map's edge, reaches `radius`.
pub(crate) fn open_cells(obstacles: &GridObstacles, radius: f64) -> Vec<bool> {
    let g = obstacles.grid();
    let (cols, rows, s) = (g.cols, g.rows, g.resolution);
    let (width, height) = (cols as f64 * s, rows as f64 * s);
    let half = s * std::f64::consts::FRAC_1_SQRT_2;
    // In squared half-cells, so that no square root is taken per vertex: the cell's
    // farthest of its nine lattice points, plus a quarter diagonal, must reach `radius`.
    let need = ((radius - s * std::f64::consts::SQRT_2 / 4.0) / (0.5 * s)).max(0.0);
    let need2 = (need * need).ceil().min(f64::from(u32::MAX)) as u32;
    let nx = 2 * cols + 1;
    let wall_x: Vec<f64> = (0..cols)
        .map(|c| {
            let cx = (c as f64 + 0.5) * s;
            cx.min(width - cx) + half
        })
        .collect();
    let mut open = vec![false; cols * rows];
    let mut column_max = vec![0u32; nx];
    for (r, out) in open.chunks_exact_mut(cols).enumerate() {
        let cy = (r as f64 + 0.5) * s;
        let wall_y = cy.min(height - cy) + half;
        let lattice = |dj: usize| &obstacles.d2[(2 * r + dj) * nx..(2 * r + dj + 1) * nx];
        for (((m, a), b), c) in column_max
            .iter_mut()
            .zip(lattice(0))
            .zip(lattice(1))
            .zip(lattice(2))
        {
            *m = (*a).max(*b).max(*c);
        }
        for (c, o) in out.iter_mut().enumerate() {
            let far = column_max[2 * c]
                .max(column_max[2 * c + 1])
                .max(column_max[2 * c + 2]);
            *o = far >= need2 && wall_x[c].min(wall_y) >= radius;
        }
    }
    open
}

/// Connected components of the cells a disk may occupy, 8-connected.
#[derive(Debug)]
pub struct Components {
    cols: usize,
    rows: usize,
    resolution: f64,
    origin: [f64; 2],
    labels: Vec<u32>,
    /// Per label, the cells it spans: `[col_min, row_min, col_max, row_max]`.
    boxes: Vec<[usize; 4]>,
}

/// Label of a cell no disk centre can occupy.
const NONE: u32 = u32::MAX;

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        // Path halving keeps the trees flat.
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    // The smaller root wins: labels then follow the scan order, whatever the merges.
    if ra != rb {
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi as usize] = lo;
    }
}

impl Components {
    /// Labels by runs: each row's maximal runs of open cells, joined to the runs of the
    /// row below that they touch (corners included) with a union–find; a few passes over
    /// memory in order instead of a flood fill's random walk.
    pub(crate) fn label(obstacles: &GridObstacles, open: Vec<bool>) -> Self {
        let g = obstacles.grid();
        let (cols, rows) = (g.cols, g.rows);
        // (row, first col, last col) per run; runs of a row are consecutive.
        let mut runs: Vec<(usize, usize, usize)> = Vec::new();
        let mut row_start = Vec::with_capacity(rows + 1);
        for (r, line) in open.chunks_exact(cols).enumerate() {
            row_start.push(runs.len());
            let mut c = 0;
            while c < cols {
                if line[c] {
                    let c0 = c;
                    while c < cols && line[c] {
                        c += 1;
                    }
                    runs.push((r, c0, c - 1));
                } else {
                    c += 1;
                }
            }
        }
        row_start.push(runs.len());
        let mut parent: Vec<u32> = (0..runs.len() as u32).collect();
        for r in 1..rows {
            let (below, here) = (
                row_start[r - 1]..row_start[r],
                row_start[r]..row_start[r + 1],
            );
            let mut k = below.start;
            for h in here {
                let (_, a0, a1) = runs[h];
                // Skip runs below that end before this one (with its corner) begins.
                while k < below.end && runs[k].2 + 1 < a0 {
                    k += 1;
                }
                let mut m = k;
                while m < below.end && runs[m].1 <= a1 + 1 {
                    union(&mut parent, h as u32, m as u32);
                    m += 1;
                }
            }
        }
        let mut labels = vec![NONE; cols * rows];
        let mut label_of_root = vec![NONE; runs.len()];
        let mut boxes: Vec<[usize; 4]> = Vec::new();
        for (k, &(r, c0, c1)) in runs.iter().enumerate() {
            let root = find(&mut parent, k as u32) as usize;
            if label_of_root[root] == NONE {
                label_of_root[root] = boxes.len() as u32;
                boxes.push([c0, r, c1, r]);
            }
            let l = label_of_root[root];
            let b = &mut boxes[l as usize];
            *b = [b[0].min(c0), b[1].min(r), b[2].max(c1), b[3].max(r)];
            labels[r * cols + c0..=r * cols + c1].fill(l);
        }
        Self {
            cols,
            rows,
            resolution: g.resolution,
            origin: g.origin,
            labels,
            boxes,
        }
    }

    /// The component of the cell holding (x, y); `None` off the grid or where no disk
    /// centre fits.
    pub fn at(&self, x: f64, y: f64) -> Option<u32> {
        let (c, r) = locate(self.origin, self.resolution, [self.cols, self.rows], x, y)?;
        self.of(c, r)
    }

    /// The rectangle `([x0, y0], [x1, y1])` (m) holding every cell of component `label`.
    pub fn extent(&self, label: u32) -> ([f64; 2], [f64; 2]) {
        let [c0, r0, c1, r1] = self.boxes[label as usize];
        let (o, s) = (self.origin, self.resolution);
        (
            [o[0] + c0 as f64 * s, o[1] + r0 as f64 * s],
            [o[0] + (c1 + 1) as f64 * s, o[1] + (r1 + 1) as f64 * s],
        )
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
        assert_eq!(
            GridObstacles::new(g, true).distance(0.55, 0.55),
            f64::INFINITY
        );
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
        (2usize..20, 2usize..20, 0.0f64..0.4)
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

        /// The run-based labels split the open cells exactly as a flood fill over their
        /// eight neighbours does.
        #[test]
        fn components_match_a_flood_fill((g, _, _) in random_grid(), r in 0.0f64..0.12) {
            let o = GridObstacles::new(g, false);
            let c = o.components(r);
            let (cols, rows) = (o.grid().cols(), o.grid().rows());
            let open = open_cells(&o, r);
            let mut flood = vec![usize::MAX; cols * rows];
            for seed in 0..cols * rows {
                if !open[seed] || flood[seed] != usize::MAX {
                    continue;
                }
                let mut stack = vec![seed];
                flood[seed] = seed;
                while let Some(k) = stack.pop() {
                    let (x, y) = ((k % cols) as i64, (k / cols) as i64);
                    for (dx, dy) in (-1..=1).flat_map(|a| (-1..=1).map(move |b| (a, b))) {
                        let (nx, ny) = (x + dx, y + dy);
                        if nx < 0 || ny < 0 || nx >= cols as i64 || ny >= rows as i64 {
                            continue;
                        }
                        let n = ny as usize * cols + nx as usize;
                        if open[n] && flood[n] == usize::MAX {
                            flood[n] = seed;
                            stack.push(n);
                        }
                    }
                }
            }
            for a in 0..cols * rows {
                prop_assert_eq!(c.of(a % cols, a / cols).is_some(), open[a]);
                for b in (a + 1..cols * rows).step_by(7) {
                    if open[a] && open[b] {
                        prop_assert_eq!(
                            c.of(a % cols, a / cols) == c.of(b % cols, b / cols),
                            flood[a] == flood[b]
                        );
                    }
                }
            }
        }

        /// The swept check on a map misses nothing: a motion it calls free keeps the disk
        /// off every square at 2000 points along it, and where it reports contact the disk
        /// is within the bound's error (under a cell) of one.
        #[test]
        fn swept_checks_on_a_map_are_exact_to_the_bound((g, x, y) in random_grid(),
                theta in -3.2f64..3.2, v in 0.01f64..0.3, w in -2.0f64..2.0,
                dt in 0.0f64..3.0, r in 0.0f64..0.1) {
            use model::{Command, Pose, integrate};
            let o = GridObstacles::new(g, false);
            let world = crate::World::on_map(
                GridObstacles::new(o.grid().clone(), false),
                vec![],
            );
            let (pose, command) = (Pose::new(x, y, theta), Command::new(v, w));
            let truth = |p: Pose| brute(&o, p.x, p.y).min(world.wall_distance(p.x, p.y));
            match world.first_contact(pose, command, dt, r) {
                None => {
                    for k in 0..=2000 {
                        let p = integrate(pose, command, dt * f64::from(k) / 2000.0);
                        prop_assert!(truth(p) >= r, "missed contact at {p:?}");
                    }
                }
                Some(t) => {
                    let p = integrate(pose, command, t);
                    prop_assert!(truth(p) < r + 0.05 * std::f64::consts::FRAC_1_SQRT_2 + 1e-9,
                        "contact reported {} m from everything", truth(p) - r);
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

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(60))]
        /// The connectivity check never separates points a disk can drive between: free
        /// points a quarter cell apart, joined when the disk fits at both and between,
        /// always share a component.
        #[test]
        fn components_never_split_what_a_disk_can_join((g, _, _) in random_grid(), r in 0.0f64..0.1) {
            let o = GridObstacles::new(g, false);
            let c = o.components(r);
            let gr = o.grid();
            let h = gr.resolution() / 4.0;
            let (nx, ny) = (4 * gr.cols(), 4 * gr.rows());
            let world = crate::World::on_map(GridObstacles::new(gr.clone(), false), vec![]);
            let point = |i: usize, j: usize| {
                (gr.origin()[0] + (i as f64 + 0.5) * h, gr.origin()[1] + (j as f64 + 0.5) * h)
            };
            let free = |x: f64, y: f64| brute(&o, x, y).min(world.wall_distance(x, y)) >= r;
            for j in 0..ny {
                for i in 0..nx {
                    let (x, y) = point(i, j);
                    if !free(x, y) {
                        continue;
                    }
                    prop_assert!(c.at(x, y).is_some(), "free point ({x}, {y}) in no component");
                    for (di, dj) in [(1, 0), (0, 1), (1, 1)] {
                        if i + di >= nx || j + dj >= ny {
                            continue;
                        }
                        let (u, v) = point(i + di, j + dj);
                        if free(u, v) && free((x + u) / 2.0, (y + v) / 2.0) {
                            prop_assert_eq!(c.at(x, y), c.at(u, v));
                        }
                    }
                }
            }
        }
    }
}
