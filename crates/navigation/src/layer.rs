//! The local obstacle layer: a rolling window of cells around the robot, in the odometry
//! frame, marked where a beam ended on something the map does not hold and cleared along
//! every beam that passed through, as Nav2's obstacle layer does.

use geometry::{Obstacle, World};
use lidar::{LidarConfig, Scan};
use model::Pose;

/// The window's size and cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerConfig {
    /// Side of the square window (m).
    pub size: f64,
    /// Side of a cell (m).
    pub resolution: f64,
}

impl LayerConfig {
    /// 5 m × 5 m at 5 cm: the lidar's 3.5 m reach ahead once the window re-centres.
    pub const DEFAULT: Self = Self {
        size: 5.0,
        resolution: 0.05,
    };
}

/// A rolling window of marked cells.
#[derive(Debug, Clone)]
pub struct LocalLayer {
    config: LayerConfig,
    /// Cells per side.
    n: usize,
    /// Global index of the window's lower-left cell.
    corner: (i64, i64),
    marked: Vec<bool>,
    /// The spread of the pose the last scan was placed from.
    spread: [f64; 2],
    /// map → odom at the last scan: the layer's cells are in the odometry frame.
    to_map: Pose,
}

impl LocalLayer {
    /// An empty window centred on `at`.
    pub fn new(config: LayerConfig, at: Pose) -> Self {
        let n = ((config.size / config.resolution).ceil() as usize).max(1);
        let mut layer = Self {
            config,
            n,
            corner: (0, 0),
            marked: vec![false; n * n],
            spread: [0.0; 2],
            to_map: Pose::new(0.0, 0.0, 0.0),
        };
        layer.corner = layer.corner_for(at);
        layer
    }

    fn corner_for(&self, at: Pose) -> (i64, i64) {
        let half = (self.n / 2) as i64;
        let (i, j) = self.global(at.x, at.y);
        (i - half, j - half)
    }

    fn global(&self, x: f64, y: f64) -> (i64, i64) {
        let s = self.config.resolution;
        ((x / s).floor() as i64, (y / s).floor() as i64)
    }

    fn local(&self, (i, j): (i64, i64)) -> Option<usize> {
        let (c, r) = (i - self.corner.0, j - self.corner.1);
        let n = self.n as i64;
        (0..n).contains(&c).then_some(())?;
        (0..n).contains(&r).then_some(())?;
        Some(r as usize * self.n + c as usize)
    }

    /// Moves the window to keep `at` in its middle half, keeping the cells it still
    /// covers.
    fn follow(&mut self, at: Pose) {
        let (i, j) = self.global(at.x, at.y);
        let quarter = (self.n / 4) as i64;
        let half = (self.n / 2) as i64;
        let (ci, cj) = (self.corner.0 + half, self.corner.1 + half);
        if (i - ci).abs() <= quarter && (j - cj).abs() <= quarter {
            return;
        }
        let old = std::mem::replace(&mut self.marked, vec![false; self.n * self.n]);
        let old_corner = self.corner;
        self.corner = self.corner_for(at);
        for (k, _) in old.iter().enumerate().filter(|(_, m)| **m) {
            let g = (
                old_corner.0 + (k % self.n) as i64,
                old_corner.1 + (k / self.n) as i64,
            );
            if let Some(l) = self.local(g) {
                self.marked[l] = true;
            }
        }
    }

    /// Takes in a scan seen from `odometry`: clears the cells each beam crossed, then
    /// marks where it ended, unless `known` already has an obstacle within the range's
    /// noise (3σ) and a cell of the end, measured exactly: on a coarse map the map's own
    /// distance may be far short, and the slack that covered it let through whatever
    /// stood within most of a cell of a mapped wall.
    pub fn update(&mut self, odometry: Pose, scan: &Scan, lidar: &LidarConfig, known: &World) {
        let identity = Pose::new(0.0, 0.0, 0.0);
        self.update_in(odometry, scan, lidar, known, [0.0; 2], identity);
    }

    /// [`LocalLayer::update`] in the odometry frame, as Nav2's local costmap keeps it:
    /// `odometry` is the raw odometry pose, smooth where a localizer's map pose jumps at
    /// each of its updates (which would smear what is seen), and `to_map` (map → odom)
    /// places the returns on `known` to tell the map's from the rest, allowing twice the
    /// pose's `spread` (standard deviations of position, m, and heading, rad).
    pub fn update_in(
        &mut self,
        odometry: Pose,
        scan: &Scan,
        lidar: &LidarConfig,
        known: &World,
        spread: [f64; 2],
        to_map: Pose,
    ) {
        self.spread = spread;
        self.to_map = to_map;
        self.follow(odometry);
        let origin = [odometry.x, odometry.y];
        let mut ends = Vec::with_capacity(scan.ranges.len());
        for (k, &r) in scan.ranges.iter().enumerate() {
            let a = odometry.theta + scan.bearing(k);
            let dir = [a.cos(), a.sin()];
            let (reach, hit) = match r {
                r if r.is_finite() => (f64::from(r), true),
                r if r == f32::INFINITY => (lidar.range_max, false),
                _ => continue,
            };
            // Stop a cell short of the end: the cell holding it is the obstacle's.
            self.clear_along(origin, dir, reach - self.config.resolution);
            if hit {
                ends.push((
                    [origin[0] + reach * dir[0], origin[1] + reach * dir[1]],
                    reach,
                ));
            }
        }
        for (p, r) in ends {
            let on_map = to_map.compose(Pose::new(p[0], p[1], 0.0));
            let at = [on_map.x, on_map.y];
            if !crate::mapped::holds(known, at, r, lidar, self.config.resolution, self.spread) {
                self.mark(p);
            }
        }
    }

    fn mark(&mut self, p: [f64; 2]) {
        if let Some(l) = self.local(self.global(p[0], p[1])) {
            self.marked[l] = true;
        }
    }

    /// Clears the cells the segment from `origin` along `dir` (a unit vector) for
    /// `length` metres passes through: an exact grid traversal (Amanatides–Woo).
    fn clear_along(&mut self, origin: [f64; 2], dir: [f64; 2], length: f64) {
        if length <= 0.0 {
            return;
        }
        let s = self.config.resolution;
        let (mut i, mut j) = self.global(origin[0], origin[1]);
        let step = |d: f64| if d > 0.0 { 1 } else { -1 };
        let (si, sj) = (step(dir[0]), step(dir[1]));
        let next = |p: f64, cell: i64, d: f64| {
            if d == 0.0 {
                return f64::INFINITY;
            }
            let edge = if d > 0.0 {
                (cell + 1) as f64 * s
            } else {
                cell as f64 * s
            };
            (edge - p) / d
        };
        let mut tx = next(origin[0], i, dir[0]);
        let mut ty = next(origin[1], j, dir[1]);
        let (dx, dy) = (s / dir[0].abs(), s / dir[1].abs());
        loop {
            if let Some(l) = self.local((i, j)) {
                self.marked[l] = false;
            }
            let t = tx.min(ty);
            if t > length {
                break;
            }
            if tx < ty {
                i += si;
                tx += dx;
            } else {
                j += sj;
                ty += dy;
            }
        }
    }

    /// How many cells are marked.
    pub fn marked(&self) -> usize {
        self.marked.iter().filter(|m| **m).count()
    }

    /// The window as a grid: its lower-left corner (m), its cells per side, the side of a
    /// cell (m), and whether each cell is marked, row by row from the bottom (a ROS
    /// occupancy grid's order).
    pub fn grid(&self) -> ([f64; 2], usize, f64, &[bool]) {
        let s = self.config.resolution;
        let corner = [self.corner.0 as f64 * s, self.corner.1 as f64 * s];
        (corner, self.n, s, &self.marked)
    }

    /// The centres of the marked cells, in the map frame.
    pub fn points(&self) -> Vec<[f64; 2]> {
        let s = self.config.resolution;
        (0..self.marked.len())
            .filter(|&k| self.marked[k])
            .map(|k| {
                let i = self.corner.0 + (k % self.n) as i64;
                let j = self.corner.1 + (k / self.n) as i64;
                self.on_map([(i as f64 + 0.5) * s, (j as f64 + 0.5) * s])
            })
            .collect()
    }

    /// A point of the layer's (odometry) frame in the map frame.
    fn on_map(&self, [x, y]: [f64; 2]) -> [f64; 2] {
        let p = self.to_map.compose(Pose::new(x, y, 0.0));
        [p.x, p.y]
    }

    /// The marked cells as rectangles (axis-aligned in the odometry frame), in the map
    /// frame, grown by `grow` on every side (shrunk
    /// when negative, to a millimetre at least): runs
    /// along each row, merged with the same run in the rows above, so a wall seen edge-on
    /// is one shape, not forty.
    pub fn obstacles(&self, grow: f64) -> Vec<Obstacle> {
        let n = self.n;
        // Open rectangles: (first column, last column, first row).
        let mut open: Vec<(usize, usize, usize)> = Vec::new();
        let mut done = Vec::new();
        for r in 0..=n {
            let runs = if r < n { self.runs(r) } else { Vec::new() };
            let (kept, closed): (Vec<_>, Vec<_>) = open
                .into_iter()
                .partition(|o| runs.iter().any(|&(a, b)| a == o.0 && b == o.1));
            done.extend(closed.into_iter().map(|(a, b, r0)| (a, b, r0, r)));
            open = kept;
            for (a, b) in runs {
                if !open.iter().any(|o| o.0 == a && o.1 == b) {
                    open.push((a, b, r));
                }
            }
        }
        let s = self.config.resolution;
        done.into_iter()
            .map(|(a, b, r0, r1)| {
                let x0 = (self.corner.0 + a as i64) as f64 * s - grow;
                let x1 = (self.corner.0 + b as i64 + 1) as f64 * s + grow;
                let y0 = (self.corner.1 + r0 as i64) as f64 * s - grow;
                let y1 = (self.corner.1 + r1 as i64) as f64 * s + grow;
                let centre = self.on_map([0.5 * (x0 + x1), 0.5 * (y0 + y1)]);
                Obstacle::rectangle(centre, [x1 - x0, y1 - y0], self.to_map.theta)
                    .expect("a cell run has a positive size")
            })
            .collect()
    }

    /// The runs of marked cells in row `r`, as (first, last) columns.
    fn runs(&self, r: usize) -> Vec<(usize, usize)> {
        let row = &self.marked[r * self.n..(r + 1) * self.n];
        let mut runs = Vec::new();
        let mut c = 0;
        while c < self.n {
            if row[c] {
                let a = c;
                while c + 1 < self.n && row[c + 1] {
                    c += 1;
                }
                runs.push((a, c));
            }
            c += 1;
        }
        runs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan_of(world: &World, pose: Pose) -> Scan {
        let config = LidarConfig {
            noise_abs: 0.0,
            noise_rel: 0.0,
            dropout: 0.0,
            ..LidarConfig::LDS_01
        };
        lidar::Lidar::new(config, 1).unwrap().scan(world, pose, 0.0)
    }

    /// A room `width` × 6 m with a 0.4 m box at (3, 3) the map does not show, and a
    /// layer that took one noiseless scan of it from (1.5, 3): (map, box, pose, layer).
    fn one_box_seen(width: f64) -> (World, Obstacle, Pose, LocalLayer) {
        let known = World::new(width, 6.0, vec![]).unwrap();
        let boxed = Obstacle::rectangle([3.0, 3.0], [0.4, 0.4], 0.0).unwrap();
        let truth = known.with_obstacles(vec![boxed.clone()]);
        let pose = Pose::new(1.5, 3.0, 0.0);
        let mut layer = LocalLayer::new(LayerConfig::DEFAULT, pose);
        layer.update(pose, &scan_of(&truth, pose), &LidarConfig::LDS_01, &known);
        (known, boxed, pose, layer)
    }

    #[test]
    fn an_unmapped_box_is_marked_and_the_mapped_walls_are_not() {
        let (_, boxed, _, layer) = one_box_seen(6.0);
        let points = layer.points();
        assert!(!points.is_empty());
        for p in &points {
            // Every mark is a cell touching the box's visible face.
            assert!(boxed.signed_distance(p[0], p[1]) < 0.05, "{p:?}");
        }
        // The shapes cover every marked cell.
        let shapes = layer.obstacles(0.0);
        for p in &points {
            assert!(shapes.iter().any(|o| o.signed_distance(p[0], p[1]) <= 0.0));
        }
        assert!(shapes.len() < points.len(), "runs are merged");
    }

    #[test]
    fn a_box_taken_away_is_cleared_by_the_beams_through_it() {
        let (known, _, pose, mut layer) = one_box_seen(6.0);
        assert!(layer.marked() > 0);
        layer.update(pose, &scan_of(&known, pose), &LidarConfig::LDS_01, &known);
        assert_eq!(layer.marked(), 0);
    }

    #[test]
    fn marks_follow_the_window_and_drop_out_behind() {
        let (_, _, _, mut layer) = one_box_seen(20.0);
        let before = layer.points();
        // A metre on: still inside the window, the same marks.
        let on = Pose::new(2.0, 4.0, 0.0);
        layer.follow(on);
        assert_eq!(layer.points(), before);
        // Far away: the box is outside the window.
        layer.follow(Pose::new(15.0, 3.0, 0.0));
        assert_eq!(layer.marked(), 0);
    }

    #[test]
    fn on_a_coarse_map_a_box_near_a_mapped_cell_is_marked_and_the_cell_is_not() {
        use geometry::{Cell, GridObstacles, OccupancyGrid};
        // 1 m cells, [4, 5] × [2, 3] blocked, and a box the map lacks 0.55 m from it.
        let mut cells = vec![Cell::Free; 100];
        cells[2 * 10 + 4] = Cell::Occupied;
        let grid = OccupancyGrid::new(10, 10, 1.0, [0.0, 0.0], cells).unwrap();
        let known = World::on_map(GridObstacles::new(grid, false), vec![]);
        let boxed = Obstacle::rectangle([5.4, 2.5], [0.3, 0.3], 0.0).unwrap();
        let truth = known.with_obstacles(vec![boxed.clone()]);
        let pose = Pose::new(7.5, 2.5, std::f64::consts::PI);
        let mut layer = LocalLayer::new(LayerConfig::DEFAULT, pose);
        layer.update(pose, &scan_of(&truth, pose), &LidarConfig::LDS_01, &known);
        let points = layer.points();
        assert!(points.len() >= 4, "{points:?}");
        for p in &points {
            assert!(boxed.signed_distance(p[0], p[1]) < 0.05, "{p:?}");
        }
        // The cell was seen on either side of the box, and not marked.
        let scan = scan_of(&truth, pose);
        let on_cell = scan
            .points_from(pose)
            .filter(|(_, p)| (p[0] - 5.0).abs() < 1e-6);
        assert!(on_cell.count() >= 4);
    }
}
