//! The flags `plan`, `track` and `run` share, and what each does to a scenario.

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
}

/// The extra files `run` may write.
#[derive(Debug, Clone, Copy)]
pub struct Extras {
    /// NAME.scans.csv.
    pub scans: bool,
    /// NAME.mcap.
    pub mcap: bool,
}

/// The driving flags of `track` and `run`.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct DriveFlags {
    /// Navigate: sense with the lidar, keep a local obstacle layer, replan when the path
    /// is blocked, back up when stuck (the scenario's `[navigation]`, else its defaults).
    #[arg(long)]
    pub navigate: bool,
}

impl DriveFlags {
    /// `s` with the flags applied.
    pub(crate) fn apply(&self, s: Scenario) -> Scenario {
        if self.navigate {
            s.with_navigation()
        } else {
            s
        }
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
        s
    }
}
