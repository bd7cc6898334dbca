//! `bench.md`: the lower bounds, the run's settings and one row per scenario and planner.

use std::fmt::Write as _;

use scenario::shown;

use crate::cases::Case;
use crate::runs::RunRecord;
use crate::stats::{quantile, sorted};
use crate::{Benchmark, PathsFigure};

/// `bench.md`: the lower bounds, the run's settings and the table.
pub(crate) fn summary(
    plan: &Benchmark,
    runs: &[RunRecord],
    total_s: f64,
    threads: usize,
) -> String {
    let mut md = String::from("# diffbot bench\n\n");
    for (i, s) in plan.scenarios.iter().enumerate() {
        let cases: Vec<&Case> = plan.cases.iter().filter(|c| c.scenario == i).collect();
        let name = shown(&s.name);
        if let [case] = cases.as_slice()
            && case.pair.is_none()
        {
            let _ = match case.bound {
                Some(b) => writeln!(
                    md,
                    "- {name}: lower bound (shortest point path in C_free) {b:.4} m"
                ),
                None => writeln!(
                    md,
                    "- {name}: no lower bound: the start and goal are not connected"
                ),
            };
        } else {
            let bounds = sorted(cases.iter().filter_map(|c| c.bound));
            let cut = cases.iter().filter(|c| !c.connected).count();
            let median = if bounds.is_empty() {
                "none (no pair connected)".to_string()
            } else {
                format!("median {:.3} m", quantile(&bounds, 0.5))
            };
            let _ = writeln!(
                md,
                "- {name}: {} pairs drawn as Nav2's planner benchmark draws them, {cut} of them \
                 unreachable by the connectivity check (left out of success); lower bounds \
                 {median}",
                cases.len(),
            );
        }
        if s.world.map().is_some() {
            let (load, labels) = plan.load_s[i];
            let _ = writeln!(
                md,
                "- {name}: map load {:.1} ms (parse and distance transform), connectivity labels {:.1} ms",
                load * 1e3,
                labels * 1e3
            );
        }
    }
    let _ = writeln!(
        md,
        "- seeds {}..{}, rrt-star budget {} ms, {} runs in {:.1} s on {threads} threads",
        plan.seeds.start(),
        plan.seeds.end(),
        plan.budget.as_millis(),
        runs.len(),
        total_s,
    );
    if let Some(mb) = peak_rss_mb() {
        let _ = writeln!(md, "- peak resident memory {mb:.0} MB");
    }
    md.push('\n');
    md.push_str(&table(plan, runs));
    md.push('\n');
    md.push_str(&clearance_table(plan, runs));
    md
}

/// One row per scenario and planner: how far the solved paths keep from everything,
/// against the most any path between the same two poses could keep.
fn clearance_table(plan: &Benchmark, runs: &[RunRecord]) -> String {
    let mut table = String::from(
        "| scenario | planner | least clearance median | of the best possible: median (p10) | share ≥ 0.25 of it | length grazing the band (< 5 cm) median | turns on the spot: median (max) | of them on the way: median (max) | duration / (length / v_max) median |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for (i, s) in plan.scenarios.iter().enumerate() {
        for &p in &plan.planners {
            let ok: Vec<&RunRecord> = runs
                .iter()
                .filter(|r| r.scenario == i && r.planner == p && r.solved)
                .collect();
            let profiles = || ok.iter().filter_map(|r| r.clearance.map(|c| (r, c)));
            let least = sorted(profiles().map(|(_, c)| c.least));
            let ratio = sorted(profiles().filter_map(|(r, c)| {
                let best = plan.cases[r.case].best_clearance?;
                (best > 0.0).then_some(c.least / best)
            }));
            let grazing = sorted(profiles().map(|(_, c)| c.grazing_share));
            let shapes = || ok.iter().filter_map(|r| r.shape);
            let turns = sorted(shapes().map(|s| s.turns_in_place as f64));
            let on_the_way = sorted(shapes().map(|s| s.turns_on_the_way as f64));
            let time = sorted(shapes().map(|s| s.time_ratio));
            let share = if ratio.is_empty() {
                f64::NAN
            } else {
                ratio.iter().filter(|&&q| q >= 0.25).count() as f64 / ratio.len() as f64
            };
            let _ = writeln!(
                table,
                "| {} | {} | {} m | {} ({}) | {} % | {} % | {} ({}) | {} ({}) | {} |",
                shown(&s.name),
                p.name(),
                f(quantile(&least, 0.5), 3),
                f(quantile(&ratio, 0.5), 3),
                f(quantile(&ratio, 0.1), 3),
                f(100.0 * share, 0),
                f(100.0 * quantile(&grazing, 0.5), 1),
                f(quantile(&turns, 0.5), 1),
                f(turns.last().copied().unwrap_or(f64::NAN), 0),
                f(quantile(&on_the_way, 0.5), 1),
                f(on_the_way.last().copied().unwrap_or(f64::NAN), 0),
                f(quantile(&time, 0.5), 2),
            );
        }
    }
    table
}

/// The process's peak resident set (MB), where the system says (Linux's `VmHWM`).
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// One row per scenario and planner: success (over the pairs the connectivity check lets
/// through), medians and spreads.
fn table(plan: &Benchmark, runs: &[RunRecord]) -> String {
    let mut table = String::from(
        "| scenario | planner | success | first solution median (p95) | total time median | path length median | gap median (max) | tree nodes median |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for (i, s) in plan.scenarios.iter().enumerate() {
        for &p in &plan.planners {
            let these: Vec<&RunRecord> = runs
                .iter()
                .filter(|r| r.scenario == i && r.planner == p && plan.cases[r.case].connected)
                .collect();
            let ok: Vec<&&RunRecord> = these.iter().filter(|r| r.solved).collect();
            let first = sorted(ok.iter().map(|r| r.first_solution_ms));
            let total = sorted(ok.iter().map(|r| r.total_ms));
            let length = sorted(ok.iter().map(|r| r.length));
            let gap = sorted(
                ok.iter()
                    .map(|r| r.length / plan.cases[r.case].bound.unwrap_or(f64::NAN)),
            );
            let nodes = sorted(ok.iter().map(|r| r.tree_nodes as f64));
            let _ = writeln!(
                table,
                "| {} | {} | {:.0} % ({}/{}) | {} ({}) ms | {} ms | {} m | {} ({}) | {} |",
                shown(&s.name),
                p.name(),
                100.0 * ok.len() as f64 / these.len().max(1) as f64,
                ok.len(),
                these.len(),
                f(quantile(&first, 0.5), 3),
                f(quantile(&first, 0.95), 3),
                f(quantile(&total, 0.5), 2),
                f(quantile(&length, 0.5), 3),
                f(quantile(&gap, 0.5), 4),
                f(gap.last().copied().unwrap_or(f64::NAN), 4),
                f(quantile(&nodes, 0.5), 0),
            );
        }
    }
    table
}

/// `x` to `digits` decimals; a dash where there is no number (no run solved, or no pair
/// connected), never "NaN".
fn f(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "–".to_string()
    }
}

/// One line per figure with no path to draw, saying why.
pub(crate) fn missing_figures(plan: &Benchmark, figures: &[PathsFigure]) -> String {
    let seed = *plan.seeds.start();
    let mut missing = String::new();
    for f in figures.iter().filter(|f| f.paths.is_empty()) {
        let connected = plan
            .cases
            .iter()
            .any(|c| c.scenario == f.scenario && c.connected);
        let why = if connected {
            format!("no planner found a path with seed {seed}")
        } else {
            "no pair has its start and goal connected".to_string()
        };
        let name = shown(&plan.scenarios[f.scenario].name);
        let _ = writeln!(missing, "- {name}: no planners figure: {why}");
    }
    missing
}
