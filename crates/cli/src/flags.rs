//! The flags `plan`, `track` and `run` share, and what each does to a scenario.

use std::path::PathBuf;

use planning::Algorithm;

use scenario::Scenario;

/// The planner flags of `plan` and `run`.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct PlannerFlags {
    /// Planner, overriding the scenario's `[planner] algorithm`: rrt-seed (the report's),
    /// rrt, rrt-star or lattice.
    #[arg(long, value_parser = crate::parse_planner)]
    pub planner: Option<Algorithm>,
    /// Give up planning after this many seconds (default: the scenario's
    /// `[planner] time_limit`, else 60); exit 1 when it runs out.
    #[arg(long, value_parser = crate::parse_time_limit)]
    pub time_limit: Option<f64>,
    /// How many extra metres a metre driven against the inflation band costs the
    /// planners (0: shortest paths), overriding `[planner] clearance_weight` (default:
    /// 6 on maps, 0 in rooms of shapes).
    #[arg(long, value_parser = crate::parse_clearance_weight)]
    pub clearance_weight: Option<f64>,
}

/// The driving flags of `track` and `run`.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct DriveFlags {
    /// Navigate: sense with the lidar, keep a local obstacle layer, replan when the path
    /// is blocked, back up when stuck (the scenario's `[navigation]`, else its defaults).
    #[arg(long)]
    pub navigate: bool,
    /// Do not localize: drive on odometry alone, even on a map with a lidar (where the
    /// robot otherwise runs AMCL against the map, as `[localization]` sets it).
    #[arg(long)]
    pub no_localization: bool,
}

impl DriveFlags {
    /// `s` with the flags applied.
    pub(crate) fn apply(&self, mut s: Scenario) -> Scenario {
        if self.navigate {
            s = s.with_navigation();
        }
        if self.no_localization {
            s = s.with_localization(false);
        }
        s
    }
}

impl PlannerFlags {
    /// `s` with the flags applied.
    pub(crate) fn apply(&self, mut s: Scenario) -> Scenario {
        if let Some(a) = self.planner {
            s = s.with_algorithm(a);
        }
        if let Some(t) = self.time_limit {
            s = s.with_time_limit(t);
        }
        if let Some(w) = self.clearance_weight {
            s = s.with_clearance_weight(w);
        }
        s
    }
}

/// `diffbot plan`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct PlanArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Path file to write (CSV); `-` for standard output.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Planner seed; overrides the scenario's `[planner] seed`.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Also write the RRT (one row per node) to this CSV file.
    #[arg(long)]
    pub tree: Option<PathBuf>,
    /// Also write the plan report (`run`'s NAME.plan.json) to this JSON file; `--summary`
    /// is its old spelling.
    #[arg(long, alias = "summary", value_name = "PLAN.json")]
    pub report: Option<PathBuf>,
    /// Print the plan report as one JSON object on stdout (with the wall time).
    #[arg(long)]
    pub stats: bool,
    #[command(flatten)]
    pub planner: PlannerFlags,
}

/// `diffbot track`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct TrackArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Path file (CSV) from `diffbot plan`.
    pub path: PathBuf,
    /// Track log to write (CSV).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Summary to write (JSON).
    #[arg(long)]
    pub summary: PathBuf,
    /// Seed of the simulator's noise (encoders, slip); default the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulator backend, overriding the scenario's `[sim] backend`.
    #[arg(long, value_enum)]
    pub sim: Option<crate::SimBackend>,
    #[command(flatten)]
    pub drive: DriveFlags,
    /// Also write the lidar's scans to this CSV file (needs a lidar: `[sim] monitor
    /// = true` or --navigate).
    #[arg(long, value_name = "FILE")]
    pub scans: Option<PathBuf>,
}

/// `diffbot run`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Planner and simulator seed; overrides the scenario's `[planner] seed`.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulator backend, overriding the scenario's `[sim] backend`.
    #[arg(long, value_enum)]
    pub sim: Option<crate::SimBackend>,
    #[command(flatten)]
    pub planner: PlannerFlags,
    #[command(flatten)]
    pub drive: DriveFlags,
    /// Also write the lidar's scans as NAME.scans.csv (needs a lidar: `[sim] monitor =
    /// true` or --navigate).
    #[arg(long)]
    pub scans: bool,
    /// Also write the run as NAME.mcap: ROS 2 messages for Foxglove and ros2 bag.
    #[arg(long)]
    pub mcap: bool,
}
