//! What a set of figures is drawn from (the scene, the axes' limits, the run's data) and
//! which figures there are.

use geometry::World;
use model::{Path, Pose};

use crate::{Track, Tree};

/// What every map figure shows: the room, its obstacles, start and goal.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    /// Scenario name, for titles.
    pub name: &'a str,
    /// The room.
    pub world: &'a World,
    /// Planner's inflation radius (m): the C-obstacles.
    pub inflation: f64,
    /// Robot footprint radius (m).
    pub footprint: f64,
    /// Start pose.
    pub start: Pose,
    /// Goal pose.
    pub goal: Pose,
    /// Goal range (m).
    pub goal_tolerance: f64,
    /// Obstacles the planner was not told of (drawn outlined, with no C-obstacle).
    pub hidden: &'a [geometry::Obstacle],
}

/// The robot's limits, drawn on the velocity plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest driving velocity (m/s).
    pub v_max: f64,
    /// Largest steering velocity (rad/s).
    pub omega_max: f64,
}

/// The data of one run; each figure is drawn when its data is present.
#[derive(Debug, Clone, Copy)]
pub struct Figures<'a> {
    /// Room and poses.
    pub scene: Scene<'a>,
    /// Velocity limits.
    pub limits: Limits,
    /// The RRT (figures 2, 3).
    pub tree: Option<&'a Tree>,
    /// The planned path (figures 3, 4).
    pub path: Option<&'a Path>,
    /// The track log (figures 4–8).
    pub track: Option<&'a Track>,
    /// Paths of several planners to draw together (figure 9, `N.9-planners`).
    pub comparison: &'a [(String, Path)],
    /// Track logs of several controllers whose position errors are drawn together
    /// (figure 10, `N.10-controllers`).
    pub controllers: &'a [(String, Track)],
    /// What a navigating run saw and replanned (figure 4).
    pub navigation: Option<&'a Navigation>,
    /// The particle clouds of a run that localized (figure 4 and the replay).
    pub localization: Option<&'a Localization>,
}

/// What a localizing run adds to figure 4 (a few of its clouds) and the replay (each).
#[derive(Debug, Clone, Default)]
pub struct Localization {
    /// The particles after each of the localizer's updates: the time, the positions.
    pub clouds: Vec<(f64, Vec<[f64; 2]>)>,
}

/// What a navigating run adds to figure 4.
#[derive(Debug, Clone, Default)]
pub struct Navigation {
    /// Each replanned path.
    pub replans: Vec<Path>,
    /// Where obstacles the map lacks were seen.
    pub discovered: Vec<[f64; 2]>,
    /// The scan's points at the closest approach.
    pub scan: Vec<[f64; 2]>,
}

/// One of the figures, by number: what [`Figures::write_only`] is asked to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// 1, the scenario with C-obstacles.
    Scenario,
    /// 2, the tree.
    Tree,
    /// 3, the path over the tree.
    Path,
    /// 4, the driven trajectory over the path.
    Trajectory,
    /// 5, position error against time.
    PositionError,
    /// 6, heading error against time.
    HeadingError,
    /// 7, driving velocity against time.
    DrivingVelocity,
    /// 8, steering velocity against time.
    SteeringVelocity,
    /// 9, several planners' paths.
    Comparison,
    /// 10, several controllers' position errors.
    Controllers,
}

impl Kind {
    /// Every figure, in order.
    pub const ALL: [Kind; 10] = [
        Kind::Scenario,
        Kind::Tree,
        Kind::Path,
        Kind::Trajectory,
        Kind::PositionError,
        Kind::HeadingError,
        Kind::DrivingVelocity,
        Kind::SteeringVelocity,
        Kind::Comparison,
        Kind::Controllers,
    ];

    /// The file name's part after the stem (`1-scenario` …).
    pub fn file(self) -> &'static str {
        match self {
            Kind::Scenario => "1-scenario",
            Kind::Tree => "2-tree",
            Kind::Path => "3-path",
            Kind::Trajectory => "4-trajectory",
            Kind::PositionError => "5-position-error",
            Kind::HeadingError => "6-heading-error",
            Kind::DrivingVelocity => "7-driving-velocity",
            Kind::SteeringVelocity => "8-steering-velocity",
            Kind::Comparison => "9-planners",
            Kind::Controllers => "10-controllers",
        }
    }
}
