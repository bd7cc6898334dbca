//! The report's figures (figs. 2.4–2.5, 2.9–2.10, 2.13–2.14, 4.5–4.8, 4.12–4.15), drawn
//! from diffbot's own files so that `diffbot plot` can redraw any earlier run:
//!
//! 1. the scenario, real obstacles over their C-obstacles;
//! 2. the RRT over them;
//! 3. the A* path over the tree, start and goal poses as arrows;
//! 4. the driven trajectory (ground truth and odometry) over the planned path, with the
//!    footprint where clearance was smallest;
//! 5. position error against time, with its mean;
//! 6. heading error against time;
//! 7. driving and 8. steering velocity against time, with their limits.
//!
//! Each figure is written as SVG and PNG. PNG text is rendered with DejaVu Sans, embedded
//! in the binary (`assets/`, Bitstream Vera licence), so a machine without fonts draws the
//! same pictures.
//!
//! The tree file is parsed here by column name ([`Tree::from_csv`]); a track log is read
//! by its one reader, `sim::rows_from_csv`, and handed over as a [`Track`]'s series. [`Figures::write`] draws
//! every figure whose data it has; [`Figures::write_only`] the [`Kind`]s asked for.
//!
//! ```
//! use geometry::{Obstacle, World};
//! use model::Pose;
//! use plot::{Figures, Kind, Limits, Scene};
//! let world = World::new(10.0, 10.0, vec![Obstacle::cylinder([4.0, 4.0], 0.5).unwrap()]).unwrap();
//! let scene = Scene {
//!     name: "demo", world: &world, inflation: 0.3, footprint: 0.22,
//!     start: Pose::new(1.0, 1.0, 0.0), goal: Pose::new(9.0, 9.0, 0.0), goal_tolerance: 0.1,
//!     hidden: &[],
//! };
//! let figures = Figures {
//!     scene, limits: Limits { v_max: 0.26, omega_max: 1.82 },
//!     tree: None, path: None, track: None, comparison: &[], controllers: &[], navigation: None,
//!     localization: None,
//! };
//! let dir = tempfile::tempdir().unwrap();
//! let written = figures.write_only(dir.path(), "demo", &[Kind::Scenario]).unwrap();
//! assert_eq!(written.len(), 2); // demo.1-scenario.svg and .png
//! ```
#![warn(missing_docs)]

mod background;
mod data;
mod draw;

pub use data::{Track, Tree, TreeEdge};
pub use draw::{
    DEFAULT_GIF_WIDTH, Figures, GIF_WIDTHS, Kind, Limits, Localization, Navigation, Scene,
};

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// An input file is not in the expected format.
    #[error("line {line}: {problem}")]
    Csv {
        /// Line number (the header is line 1).
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// The plotting library failed.
    #[error("drawing {figure}: {message}")]
    Draw {
        /// Which figure.
        figure: String,
        /// The library's message.
        message: String,
    },
    /// A figure could not be written.
    #[error("{path}: {cause}")]
    Io {
        /// File being written.
        path: String,
        /// The error (in the message, so not also a `source()`).
        cause: std::io::Error,
    },
}
