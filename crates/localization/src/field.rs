//! AMCL's likelihood field: how well a beam's end point fits the map, looked up in one
//! table. Its values come from the exact distance to the nearest thing the map holds —
//! the grid's occupied squares (the Euclidean transform `geometry` keeps on the grid's
//! corners), the room's walls and any shapes — clamped at `max_dist`, and turned into
//! `pz³` with `pz = z_hit·exp(−d²/2σ²) + z_rand/range_max`, the term nav2_amcl's model
//! sums over the beams.
//!
//! The table sits on the grid's corners rather than its centres: a wall's surface runs
//! along corners, so an end point on it rounds to a corner at distance zero, where a
//! table of centres would put every wall half a cell away.

use geometry::{Cell, World};

use crate::{LocalizationError, SensorModel};

/// Spacing of the table on a world with no grid (m): a map's own resolution otherwise.
pub const SHAPE_RESOLUTION: f64 = 0.05;

/// Most corners a table may have (a 16 k × 16 k map); a bigger map is refused, not
/// allocated.
pub const MAX_CORNERS: usize = 1 << 28;

/// The likelihood field of one world for one sensor model.
#[derive(Debug, Clone)]
pub struct LikelihoodField {
    /// Corner (0, 0) (m).
    origin: [f64; 2],
    resolution: f64,
    inverse: f64,
    /// Corners across and up.
    size: [usize; 2],
    /// The model's score at each corner, row by row from the bottom.
    score: Vec<f32>,
    /// How scores make a likelihood.
    kind: crate::FieldModel,
    /// The model it was built for.
    model: SensorModel,
    /// The score off the table: as far as `max_dist`.
    far: f32,
    /// The score inside an obstacle (and on its surface).
    wall: f32,
    /// Cells a robot may stand in (free on the map, outside every shape), by the index
    /// of their lower-left corner: where global localization scatters particles.
    free: Vec<u32>,
}

impl LikelihoodField {
    /// The field of `world` (its grid, walls and shapes: what the robot's map shows) for
    /// `model`.
    ///
    /// # Errors
    /// [`LocalizationError::Setting`] for a model that cannot work;
    /// [`LocalizationError::TooLarge`] for a world of more than [`MAX_CORNERS`] corners;
    /// [`LocalizationError::NoFreeSpace`] when nothing is free.
    pub fn new(world: &World, model: &SensorModel) -> Result<Self, LocalizationError> {
        model.validate()?;
        let (origin, resolution, size) = lattice(world)?;
        let mut distance = vec![f64::INFINITY; size[0] * size[1]];
        let corner = |i: usize, j: usize| {
            [
                origin[0] + i as f64 * resolution,
                origin[1] + j as f64 * resolution,
            ]
        };
        for j in 0..size[1] {
            for i in 0..size[0] {
                let [x, y] = corner(i, j);
                let map = world
                    .map()
                    .map_or(f64::INFINITY, |m| m.vertex_distance(i, j));
                distance[j * size[0] + i] = map.min(world.wall_distance(x, y));
            }
        }
        // A shape reaches only so far into the table: what lies beyond `max_dist` of it
        // is clamped there anyway.
        let shifted = [origin[0] - 0.5 * resolution, origin[1] - 0.5 * resolution];
        for o in world.obstacles() {
            for (k, [x, y]) in o.cells_near(model.max_dist, resolution, shifted, size) {
                distance[k] = distance[k].min(o.signed_distance(x, y));
            }
        }
        let free = free_cells(world, &distance, size);
        if free.is_empty() {
            return Err(LocalizationError::NoFreeSpace);
        }
        let score = distance.iter().map(|&d| model.score(d)).collect();
        Ok(Self {
            origin,
            resolution,
            inverse: 1.0 / resolution,
            size,
            score,
            kind: model.kind,
            model: *model,
            far: model.score(model.max_dist),
            wall: model.score(0.0),
            free,
        })
    }

    /// The score of an end point at (x, y) ([`crate::SensorModel::score`]): the corner
    /// nearest's; as far as `max_dist` off the table (and for a point that is not finite).
    #[inline]
    pub fn score_at(&self, x: f64, y: f64) -> f32 {
        let u = (x - self.origin[0]) * self.inverse + 0.5;
        let w = (y - self.origin[1]) * self.inverse + 0.5;
        // Negative and NaN fall outside through the saturating cast's 0 and the check
        // for `u < 0`; an `as` cast of a large float saturates too.
        if !(u >= 0.0 && w >= 0.0) {
            return self.far;
        }
        let (i, j) = (u as usize, w as usize);
        if i >= self.size[0] || j >= self.size[1] {
            return self.far;
        }
        self.score[j * self.size[0] + i]
    }

    /// The score under which a corner is farther than `radius` and a cell's diagonal
    /// from everything the map holds (scores fall with distance), if scores still tell
    /// that far apart; see [`Self::clear_around`].
    pub(crate) fn clear_beyond(&self, radius: f64) -> Option<f32> {
        let reach = radius + std::f64::consts::SQRT_2 * self.resolution;
        (reach < self.model.max_dist).then(|| self.model.score(reach))
    }

    /// Whether no point within `radius` of (x, y) lies in anything the map holds, as
    /// [`Self::blocked_at`] judges a point, `below` being [`Self::clear_beyond`]'s score
    /// for `radius`: the corner nearest (x, y), on the table, scores under it. Distance
    /// changes no faster than position, and each point rounds to a corner half a
    /// diagonal away.
    #[inline]
    pub(crate) fn clear_around(&self, x: f64, y: f64, below: f32) -> bool {
        let u = (x - self.origin[0]) * self.inverse + 0.5;
        let w = (y - self.origin[1]) * self.inverse + 0.5;
        let on_table = u >= 0.0 && w >= 0.0 && u < self.size[0] as f64 && w < self.size[1] as f64;
        on_table && self.score_at(x, y) < below
    }

    /// Whether (x, y) lies in (or on) something the map holds, to the table's corner.
    #[inline]
    pub fn blocked_at(&self, x: f64, y: f64) -> bool {
        self.score_at(x, y) >= self.wall
    }

    /// The score of an end point in (or on) something the map holds.
    pub(crate) fn wall_score(&self) -> f32 {
        self.wall
    }

    /// The score of an end point as far as `max_dist` from everything: what a beam the
    /// map cannot explain earns.
    pub fn far_score(&self) -> f32 {
        self.far
    }

    /// The model it was built for.
    pub fn model(&self) -> &SensorModel {
        &self.model
    }

    /// How its scores make a likelihood.
    pub fn kind(&self) -> crate::FieldModel {
        self.kind
    }

    /// How many cells a robot may stand in.
    pub fn free_cells(&self) -> usize {
        self.free.len()
    }

    /// The lower-left corner and the side of free cell `k` (`k < free_cells()`).
    pub fn free_cell(&self, k: usize) -> ([f64; 2], f64) {
        let c = self.free[k] as usize;
        let (i, j) = (c % self.size[0], c / self.size[0]);
        (
            [
                self.origin[0] + i as f64 * self.resolution,
                self.origin[1] + j as f64 * self.resolution,
            ],
            self.resolution,
        )
    }

    /// The free cells (as [`Self::free_cell`]'s `k`) whose centres lie within `radius`
    /// of `centre`: one binary search per row of the disk's bounding box in the sorted
    /// list, so the cost follows the disk, not the map.
    pub fn free_cells_near(&self, centre: [f64; 2], radius: f64) -> Vec<usize> {
        let mut near = Vec::new();
        if !(radius >= 0.0 && centre.iter().all(|c| c.is_finite())) {
            return near;
        }
        let cells = [self.size[0] - 1, self.size[1] - 1];
        let index = |v: f64, axis: usize| {
            ((v - self.origin[axis]) * self.inverse)
                .floor()
                .clamp(0.0, cells[axis] as f64 - 1.0) as usize
        };
        let (i0, i1) = (index(centre[0] - radius, 0), index(centre[0] + radius, 0));
        let (j0, j1) = (index(centre[1] - radius, 1), index(centre[1] + radius, 1));
        let half = 0.5 * self.resolution;
        for j in j0..=j1 {
            let row = j * self.size[0];
            let from = self.free.partition_point(|&c| (c as usize) < row + i0);
            let to = self.free.partition_point(|&c| (c as usize) <= row + i1);
            for k in from..to {
                let ([x, y], _) = self.free_cell(k);
                if (x + half - centre[0]).hypot(y + half - centre[1]) <= radius {
                    near.push(k);
                }
            }
        }
        near
    }

    /// The corners' spacing (m).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Corners across and up.
    pub(crate) fn corners(&self) -> [usize; 2] {
        self.size
    }

    /// Free cell `k`'s lower-left corner, as an index into the corners (row by row).
    pub(crate) fn cell_index(&self, k: usize) -> usize {
        self.free[k] as usize
    }

    /// The score at corner `(i, j)`; the far score off the table.
    pub(crate) fn corner_score(&self, i: i64, j: i64) -> f32 {
        if i < 0 || j < 0 || i >= self.size[0] as i64 || j >= self.size[1] as i64 {
            return self.far;
        }
        self.score[j as usize * self.size[0] + i as usize]
    }

    /// Where corner `(i, j)` lies (m).
    pub(crate) fn corner(&self, [i, j]: [i64; 2]) -> [f64; 2] {
        [
            self.origin[0] + i as f64 * self.resolution,
            self.origin[1] + j as f64 * self.resolution,
        ]
    }
}

/// The corner lattice: a map's own, or one over the room at [`SHAPE_RESOLUTION`].
fn lattice(world: &World) -> Result<([f64; 2], f64, [usize; 2]), LocalizationError> {
    let (origin, resolution, cells) = match world.map() {
        Some(m) => {
            let g = m.grid();
            (g.origin(), g.resolution(), [g.cols(), g.rows()])
        }
        None => {
            let n = |extent: f64| (extent / SHAPE_RESOLUTION).ceil().max(1.0);
            let (cx, cy) = (n(world.width()), n(world.height()));
            if cx * cy > MAX_CORNERS as f64 {
                return Err(LocalizationError::TooLarge {
                    corners: cx * cy,
                    max: MAX_CORNERS,
                });
            }
            (world.origin(), SHAPE_RESOLUTION, [cx as usize, cy as usize])
        }
    };
    let corners = (cells[0] as f64 + 1.0) * (cells[1] as f64 + 1.0);
    if corners > MAX_CORNERS as f64 {
        return Err(LocalizationError::TooLarge {
            corners,
            max: MAX_CORNERS,
        });
    }
    Ok((origin, resolution, [cells[0] + 1, cells[1] + 1]))
}

/// The cells (by lower-left corner) that are free on the map and whose four corners are
/// clear of everything.
fn free_cells(world: &World, distance: &[f64], size: [usize; 2]) -> Vec<u32> {
    let mut free = Vec::new();
    for j in 0..size[1] - 1 {
        for i in 0..size[0] - 1 {
            let on_map = world
                .map()
                .is_none_or(|m| m.grid().cell(i, j) == Cell::Free);
            let k = j * size[0] + i;
            let clear = [k, k + 1, k + size[0], k + size[0] + 1]
                .iter()
                .all(|&c| distance[c] > 0.0);
            if on_map && clear {
                free.push(k as u32);
            }
        }
    }
    free
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::{GridObstacles, Obstacle, OccupancyGrid};

    #[test]
    fn a_wall_surface_is_distance_zero_and_far_space_is_clamped() {
        let world = World::new(4.0, 2.0, vec![]).unwrap();
        let model = SensorModel {
            kind: crate::FieldModel::Nav2,
            ..SensorModel::NAV2
        };
        let f = LikelihoodField::new(&world, &model).unwrap();
        let at_wall = model.score(0.0);
        assert_eq!(f.score_at(0.0, 1.0), at_wall);
        assert_eq!(f.score_at(4.0, 1.0), at_wall);
        // 1 m from the nearest wall (the floor and ceiling are 1 m away too).
        assert_eq!(f.score_at(2.0, 1.0), model.score(1.0));
        assert_eq!(f.score_at(-50.0, 1.0), model.score(model.max_dist));
        assert_eq!(f.score_at(f64::NAN, 1.0), f.far);
        assert_eq!(f.score_at(1e300, 1.0), f.far);
    }

    #[test]
    fn shapes_and_grid_squares_both_count() {
        let mut cells = vec![Cell::Free; 40 * 20];
        cells[10 * 40 + 30] = Cell::Occupied; // the square [1.5, 1.55] × [0.5, 0.55]
        let grid = OccupancyGrid::new(40, 20, 0.05, [0.0, 0.0], cells).unwrap();
        let disk = Obstacle::cylinder([0.5, 0.5], 0.1).unwrap();
        let world = World::on_map(GridObstacles::new(grid, false), vec![disk]);
        let model = SensorModel {
            kind: crate::FieldModel::Nav2,
            ..SensorModel::NAV2
        };
        let f = LikelihoodField::new(&world, &model).unwrap();
        // On the disk's rim, and 0.2 m outside it.
        assert_eq!(f.score_at(0.6, 0.5), model.score(0.0));
        let near = (f.score_at(0.8, 0.5) - model.score(0.2)).abs();
        assert!(near < 1e-6, "{near}");
        // The square's corner, and 0.1 m to its right.
        assert_eq!(f.score_at(1.55, 0.55), model.score(0.0));
        assert!((f.score_at(1.65, 0.5) - model.score(0.1)).abs() < 1e-6);
        // The disk's cells and the occupied one are not free; a cell well clear is.
        assert!(f.free_cells() < 40 * 20 - 4);
        let free: Vec<_> = (0..f.free_cells()).map(|k| f.free_cell(k).0).collect();
        assert!(
            !free
                .iter()
                .any(|c| (c[0] - 1.5).abs() < 1e-9 && (c[1] - 0.5).abs() < 1e-9)
        );
        assert!(
            free.iter()
                .any(|c| (c[0] - 1.0).abs() < 1e-9 && (c[1] - 0.2).abs() < 1e-9)
        );
    }

    #[test]
    fn the_free_cells_near_a_point_are_those_a_scan_of_all_finds() {
        let mut cells = vec![Cell::Free; 60 * 30];
        for k in (0..60 * 30).step_by(37) {
            cells[k] = Cell::Occupied;
        }
        let grid = OccupancyGrid::new(60, 30, 0.1, [-1.0, 2.0], cells).unwrap();
        let disk = Obstacle::cylinder([2.0, 3.0], 0.4).unwrap();
        let world = World::on_map(GridObstacles::new(grid, false), vec![disk]);
        let f = LikelihoodField::new(&world, &SensorModel::NAV2).unwrap();
        for (centre, radius) in [
            ([2.0, 3.5], 1.0),
            ([-1.0, 2.0], 0.7),
            ([4.9, 4.9], 2.5),
            ([-30.0, 3.0], 5.0),
            ([1.0, 3.0], 100.0),
            ([1.0, 3.0], 0.0),
            ([f64::NAN, 3.0], 1.0),
        ] {
            let all: Vec<usize> = (0..f.free_cells())
                .filter(|&k| {
                    let ([x, y], side) = f.free_cell(k);
                    (x + side / 2.0 - centre[0]).hypot(y + side / 2.0 - centre[1]) <= radius
                })
                .collect();
            assert_eq!(
                f.free_cells_near(centre, radius),
                all,
                "{centre:?} {radius}"
            );
        }
        assert_eq!(f.free_cells_near([1.0, 3.0], 100.0).len(), f.free_cells());
        // Not vacuous: a metre round a point holds 314 cells of 1 dm², over half of them
        // clear of the scattered occupied ones.
        let near = f.free_cells_near([0.0, 4.5], 1.0).len();
        assert!((150..314).contains(&near), "{near}");
    }
}
