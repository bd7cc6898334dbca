//! The navigation benchmark's files: many episodes per scenario, in parallel, then one
//! line per episode (`episodes.csv`), a table (`episodes.md`), and the replans' wall time
//! apart (`episodes-timing.csv`), which is never the same twice.

use std::fmt::Write as _;

use scenario::shown;

use super::Episode;
use crate::stats::{quantile, sorted};

/// People crossing the path per episode unless told otherwise.
pub const DEFAULT_WALKERS: usize = 0;
/// Where the files go unless told otherwise.
pub const DEFAULT_OUT: &str = "out/episodes";
/// Episodes per scenario unless told otherwise.
pub const DEFAULT_COUNT: u64 = 500;
/// Most episodes per scenario.
pub const MAX_EPISODES: u64 = 100_000;
/// Most walkers per episode.
pub const MAX_WALKERS: usize = 20;

/// One scenario's episodes.
#[derive(Debug, Clone)]
pub struct Results {
    /// The scenario's name.
    pub name: String,
    /// The simulator backend it ran on.
    pub backend: &'static str,
    /// Its episodes, by index.
    pub episodes: Vec<Episode>,
}

/// `episodes.csv`: one line per episode, quoted where a field needs it (RFC 4180: a
/// reason holds commas).
pub fn episodes_csv(results: &[Results]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = [
        "scenario",
        "episode",
        "obstacles",
        "walkers",
        "reached",
        "collided",
        "hit_while_stopped",
        "replans",
        "failed_replans",
        "recoveries",
        "monitor_stops",
        "min_clearance_unknown",
        "min_clearance_walkers",
        "duration",
        "reason",
    ];
    // The localizer's columns only when some scenario localized, so that the others'
    // files keep their bytes.
    let localized = results
        .iter()
        .any(|r| r.episodes.iter().any(|e| e.localization.is_some()));
    let mut header: Vec<&str> = header.to_vec();
    if localized {
        header.extend(LOCALIZATION_COLUMNS);
    }
    w.write_record(&header).expect("writing to memory");
    for r in results {
        for e in &r.episodes {
            let mut record = vec![r.name.clone(), e.index.to_string()];
            record.extend([e.obstacles, e.walkers].map(|n| n.to_string()));
            record.extend([e.reached, e.collided].map(|b| b.to_string()));
            let counts = [
                e.hit_while_stopped,
                e.replans,
                e.failed_replans,
                e.recoveries,
                e.monitor_stops,
            ];
            record.extend(counts.map(|n| n.to_string()));
            let figures = [e.min_clearance_unknown, e.min_clearance_walkers, e.duration];
            record.extend(figures.map(|x| x.to_string()));
            record.push(e.reason.clone());
            if localized {
                record.extend(localization_fields(e));
            }
            w.write_record(&record).expect("writing to memory");
        }
    }
    w.into_inner().expect("writing to memory")
}

/// What `episodes.csv` gains when the robot localized (empty for an episode that did not).
const LOCALIZATION_COLUMNS: [&str; 5] = [
    "localization_error_median",
    "localization_error_p95",
    "localization_error_final",
    "localization_heading_error_median",
    "localization_confidence",
];

fn localization_fields(e: &Episode) -> Vec<String> {
    let Some(l) = &e.localization else {
        return vec![String::new(); LOCALIZATION_COLUMNS.len()];
    };
    let mut out: Vec<String> = [
        l.error_median,
        l.error_p95,
        l.error_final,
        l.heading_error_median,
    ]
    .map(|x| x.to_string())
    .to_vec();
    out.push(l.confidence.to_string());
    out
}

/// The localizer's figures over a scenario's episodes, when it localized: the median of
/// their median errors, the worst 95th percentile and the worst final error.
fn localization_line(r: &Results) -> Option<String> {
    let mut medians: Vec<f64> = r
        .episodes
        .iter()
        .filter_map(|e| e.localization.as_ref().map(|l| l.error_median))
        .collect();
    if medians.is_empty() {
        return None;
    }
    medians.sort_by(f64::total_cmp);
    let worst = |f: fn(&sim::LocalizationSummary) -> f64| {
        r.episodes
            .iter()
            .filter_map(|e| e.localization.as_ref().map(f))
            .fold(0.0, f64::max)
    };
    Some(format!(
        "- {}: localized in {} episodes; error median of medians {:.3} m, worst 95th percentile {:.3} m, worst final {:.3} m",
        shown(&r.name),
        medians.len(),
        medians[medians.len() / 2],
        worst(|l| l.error_p95),
        worst(|l| l.error_final),
    ))
}

/// `episodes-timing.csv`: the wall time of every replan, one row each.
pub fn timing_csv(results: &[Results]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["scenario", "episode", "replan", "planning_ms"])
        .expect("writing to memory");
    for r in results {
        for e in &r.episodes {
            for (k, ms) in e.planning_ms.iter().enumerate() {
                let record = [
                    &r.name,
                    &e.index.to_string(),
                    &k.to_string(),
                    &ms.to_string(),
                ];
                w.write_record(record).expect("writing to memory");
            }
        }
    }
    w.into_inner().expect("writing to memory")
}

/// The replan times per scenario, for standard output (wall time: not in the results).
pub fn timing_lines(results: &[Results]) -> String {
    let mut text = String::new();
    for r in results {
        let times = sorted(
            r.episodes
                .iter()
                .flat_map(|e| e.planning_ms.iter().copied()),
        );
        if times.is_empty() {
            let _ = writeln!(text, "{}: no replans", shown(&r.name));
        } else {
            let _ = writeln!(
                text,
                "{}: {} replans, planning time median {:.2} ms, p95 {:.2} ms (wall time)",
                shown(&r.name),
                times.len(),
                quantile(&times, 0.5),
                quantile(&times, 0.95)
            );
        }
    }
    text
}

/// `episodes.md`: the table, one row per scenario, then the episodes that failed.
pub fn table(results: &[Results], count: u64, walkers: usize) -> String {
    let mut md = format!(
        "# Navigation episodes\n\n{count} episodes per scenario, 1 to 5 unknown obstacles on or near the path, {walkers} walker(s) crossing at up to 0.5 m/s.\n\n",
    );
    md.push_str("| scenario | backend | episodes | reached | collisions (robot's) | hit while stopped | not reached | replans / episode | recoveries | min clearance to unknown |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for r in results {
        table_row(&mut md, r);
    }
    let located: Vec<String> = results.iter().filter_map(localization_line).collect();
    if !located.is_empty() {
        md.push_str("\nLocalization against the map (estimate against the truth):\n\n");
        for l in &located {
            md.push_str(l);
            md.push('\n');
        }
    }
    let failures: Vec<String> = results
        .iter()
        .flat_map(|r| {
            r.episodes
                .iter()
                .filter(|e| !e.reached || e.collided)
                .map(move |e| failure_line(&r.name, e))
        })
        .collect();
    if !failures.is_empty() {
        md.push_str("\nEpisodes that did not reach the goal, or collided:\n\n");
        for f in failures.iter().take(50) {
            md.push_str(f);
            md.push('\n');
        }
    }
    md
}

fn table_row(md: &mut String, r: &Results) {
    let episodes = &r.episodes;
    let n = episodes.len() as f64;
    let reached = episodes.iter().filter(|e| e.reached).count();
    let collided = episodes.iter().filter(|e| e.collided).count();
    let stopped_hits: usize = episodes.iter().map(|e| e.hit_while_stopped).sum();
    let missed = episodes.iter().filter(|e| !e.reached).count();
    let replans: usize = episodes.iter().map(|e| e.replans).sum();
    let recoveries: usize = episodes.iter().map(|e| e.recoveries).sum();
    let clearance = episodes
        .iter()
        .map(|e| e.min_clearance_unknown)
        .fold(f64::INFINITY, f64::min);
    let _ = writeln!(
        md,
        "| {} | {} | {} | {:.1} % | {collided} | {stopped_hits} | {missed} | {:.2} | {recoveries} | {clearance:.3} m |",
        shown(&r.name).replace('|', "\\|"),
        r.backend,
        episodes.len(),
        100.0 * reached as f64 / n,
        replans as f64 / n,
    );
}

fn failure_line(name: &str, e: &Episode) -> String {
    format!(
        "- {} episode {}: {}{}",
        shown(name),
        e.index,
        if e.collided { "COLLIDED; " } else { "" },
        if e.reason.is_empty() {
            "reached the goal"
        } else {
            &e.reason
        }
    )
}
