//! Maps as `nav_msgs/OccupancyGrid`, both ways: what map_server publishes on `/map` read
//! into the grid the planners use, and a grid served as map_server serves one (100
//! occupied, 0 free, −1 unknown).

use geometry::{Cell, Obstacle, OccupancyGrid, World};
use ros2_msgs::nav_msgs::{MapMetaData, OccupancyGrid as GridMsg};

use crate::{header, pose_to_ros};
use model::Pose;

/// How a cell's occupancy (−1, or 0…100 percent) is read: above `occupied` it blocks,
/// below `free` it is free, anything else (−1 included) is unknown, as map_server's
/// trinary mode reads an image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Percent above which a cell is occupied.
    pub occupied: i8,
    /// Percent below which a cell is free.
    pub free: i8,
}

impl Thresholds {
    /// map_server's defaults (`occupied_thresh` 0.65, `free_thresh` 0.25), in percent.
    pub const MAP_SERVER: Self = Self {
        occupied: 65,
        free: 25,
    };
}

/// An OccupancyGrid diffbot cannot plan on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// Its cells are not `width × height`.
    #[error("OccupancyGrid holds {cells} cells, but info says {width} × {height}")]
    Size {
        /// Cells in `data`.
        cells: usize,
        /// `info.width`.
        width: u32,
        /// `info.height`.
        height: u32,
    },
    /// Its origin is turned: diffbot's grids lie along the map frame's axes.
    #[error(
        "OccupancyGrid origin is turned by {yaw} rad; only maps along the frame's axes are read"
    )]
    Turned {
        /// The origin's heading.
        yaw: f64,
    },
    /// The grid the cells make is refused (resolution, origin, size).
    #[error("OccupancyGrid: {0}")]
    Grid(#[from] geometry::GeometryError),
}

/// A `/map` message as the grid the planners use.
///
/// # Errors
/// [`MapError`] when its cells do not match its size, its origin is turned, or the grid
/// is refused (a resolution that is not positive, more cells than a grid may hold).
pub fn map_from_ros(msg: &GridMsg, thresholds: Thresholds) -> Result<OccupancyGrid, MapError> {
    let info = &msg.info;
    let (width, height) = (info.width, info.height);
    let expected = u64::from(width) * u64::from(height);
    if expected != msg.data.len() as u64 {
        return Err(MapError::Size {
            cells: msg.data.len(),
            width,
            height,
        });
    }
    let origin = crate::pose_from_ros(&info.origin);
    if origin.theta.abs() > 1e-6 {
        return Err(MapError::Turned { yaw: origin.theta });
    }
    let cells = msg
        .data
        .iter()
        .map(|&p| match p {
            p if p > thresholds.occupied => Cell::Occupied,
            p if p >= 0 && p < thresholds.free => Cell::Free,
            _ => Cell::Unknown,
        })
        .collect();
    let grid = OccupancyGrid::new(
        width as usize,
        height as usize,
        as_written(info.resolution),
        [origin.x, origin.y],
        cells,
    )?;
    Ok(grid)
}

/// A cell as map_server publishes it: 100 occupied, 0 free, −1 unknown.
pub fn occupancy(cell: Cell) -> i8 {
    match cell {
        Cell::Free => 0,
        Cell::Occupied => 100,
        Cell::Unknown => -1,
    }
}

/// An `f32` as the decimal it was most likely written as (its shortest round-trip
/// form): a map's 0.05 m resolution is 0.05, not 0.0500000007, which would put the far
/// edge of a 1000-cell map most of a micrometre off.
fn as_written(v: f32) -> f64 {
    v.to_string().parse().unwrap_or(f64::from(v))
}

/// `grid` as map_server publishes a map at `t` (s) in `frame`: 100 occupied, 0 free,
/// −1 unknown, row by row from the bottom.
pub fn map_to_ros(grid: &OccupancyGrid, t: f64, frame: &str) -> GridMsg {
    let [x, y] = grid.origin();
    GridMsg {
        header: header(t, frame),
        info: MapMetaData {
            map_load_time: ros2_msgs::builtin_interfaces::Time::from_secs_f64(t),
            resolution: grid.resolution() as f32,
            width: u32::try_from(grid.cols()).unwrap_or(u32::MAX),
            height: u32::try_from(grid.rows()).unwrap_or(u32::MAX),
            origin: pose_to_ros(model::Pose::new(x, y, 0.0)),
        },
        data: grid.cells().iter().map(|&c| occupancy(c)).collect(),
    }
}

/// Cells of the rasterized map of a world without a map, at most.
const MAX_RASTER_CELLS: f64 = 4e6;

/// `world` as map_server would serve it, in the `map` frame: the map's cells (occupied
/// 100, free 0, unknown −1), the shapes on top of it occupied; without a map, the room at
/// 5 cm (coarser in a room of more than 4 M cells).
pub fn world_to_ros(world: &World) -> GridMsg {
    let (resolution, cols, rows, origin, mut data) = match world.map() {
        Some(m) => {
            let g = m.grid();
            let data = g.cells().iter().map(|&c| occupancy(c)).collect();
            (g.resolution(), g.cols(), g.rows(), g.origin(), data)
        }
        None => {
            let area = world.width() * world.height();
            let res = (area / MAX_RASTER_CELLS).sqrt().max(0.05);
            let cols = (world.width() / res).ceil().max(1.0) as usize;
            let rows = (world.height() / res).ceil().max(1.0) as usize;
            (res, cols, rows, world.origin(), vec![0i8; cols * rows])
        }
    };
    for o in world.obstacles() {
        stamp_obstacle(o, (resolution, cols, rows, origin), &mut data);
    }
    GridMsg {
        header: header(0.0, "map"),
        info: MapMetaData {
            map_load_time: ros2_msgs::builtin_interfaces::Time::from_secs_f64(0.0),
            resolution: resolution as f32,
            width: u32::try_from(cols).unwrap_or(u32::MAX),
            height: u32::try_from(rows).unwrap_or(u32::MAX),
            origin: pose_to_ros(Pose::new(origin[0], origin[1], 0.0)),
        },
        data,
    }
}

/// Marks the cells whose centre `o` covers, looking only near it.
fn stamp_obstacle(
    o: &Obstacle,
    (res, cols, rows, origin): (f64, usize, usize, [f64; 2]),
    data: &mut [i8],
) {
    for (k, [x, y]) in o.cells_near(0.0, res, origin, [cols, rows]) {
        if o.signed_distance(x, y) <= 0.0 {
            data[k] = 100;
        }
    }
}
