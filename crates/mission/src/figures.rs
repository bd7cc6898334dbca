//! What a mission's figures show (drawn by `plot`): the scenario's scene and limits, a
//! track log's series, and for a navigating run the replans, what was seen, and the scan
//! nearest in time to the closest approach to anything.

use model::Pose;
use scenario::Scenario;

use crate::Driven;

/// What every map figure of `s` shows.
pub fn scene(s: &Scenario) -> plot::Scene<'_> {
    plot::Scene {
        name: &s.name,
        world: &s.world,
        inflation: s.robot.inflation,
        footprint: s.robot.footprint_radius,
        start: s.start,
        goal: s.goal,
        goal_tolerance: s.goal_tolerance,
        hidden: &s.hidden,
    }
}

/// The velocity limits drawn on the figures of `s`.
pub fn limits(s: &Scenario) -> plot::Limits {
    plot::Limits {
        v_max: s.robot.v_max,
        omega_max: s.robot.omega_max,
    }
}

/// The series of a track log's rows that the figures draw.
pub fn track_series(rows: &[sim::Row]) -> plot::Track {
    let column = |f: fn(&sim::Row) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    plot::Track {
        t: column(|r| r.t),
        x: column(|r| r.pose.x),
        y: column(|r| r.pose.y),
        theta: column(|r| r.pose.theta),
        v: column(|r| r.command.v),
        omega: column(|r| r.command.omega),
        position_error: column(sim::Row::position_error),
        heading_error: column(sim::Row::heading_error),
        posture: rows
            .iter()
            .map(|r| r.phase != control::Phase::Tracking)
            .collect(),
        odometry: Some((column(|r| r.odometry.x), column(|r| r.odometry.y))),
        clearance: Some(column(|r| r.clearance)),
        estimate: rows.iter().all(|r| r.estimate.is_some()).then(|| {
            let at = |f: fn(Pose) -> f64| rows.iter().filter_map(|r| r.estimate.map(f)).collect();
            (at(|p| p.x), at(|p| p.y))
        }),
    }
}

/// Figure 4's and the replay's particle clouds, for a run that localized.
pub fn localization_figure(snapshots: &[sim::Snapshot]) -> plot::Localization {
    plot::Localization {
        clouds: snapshots
            .iter()
            .map(|s| (s.t, s.cloud.iter().map(|p| [p.x, p.y]).collect()))
            .collect(),
    }
}

/// Figure 4's navigation layer, for a run that navigated: the replanned paths, what was
/// seen, and the scan nearest in time to the closest approach to anything.
pub fn navigation_figure(driven: &Driven) -> Option<plot::Navigation> {
    let n = driven.navigation.as_ref()?;
    let run = &driven.run;
    let closest = run
        .rows
        .iter()
        .min_by(|a, b| a.clearance.total_cmp(&b.clearance))
        .map_or(0.0, |r| r.t);
    let scan = run
        .scans
        .iter()
        .min_by(|a, b| {
            (a.time - closest)
                .abs()
                .total_cmp(&(b.time - closest).abs())
        })
        .map(|s| s.points().collect())
        .unwrap_or_default();
    Some(plot::Navigation {
        replans: n.paths.clone(),
        discovered: n.discovered.clone(),
        scan,
    })
}
