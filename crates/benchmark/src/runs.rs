//! The timed runs: one record per (case, planner, seed), the runs CSV, and the replanned
//! paths each scenario's figure draws.

use std::time::{Duration, Instant};

use planning::{Algorithm, Plan, PlanError};
use rayon::prelude::*;
use scenario::{Scenario, file_stem};

use crate::cases::Case;
use crate::{Benchmark, PathsFigure, Progress};

/// One planner run.
#[derive(Debug, Clone)]
pub(crate) struct RunRecord {
    pub scenario: usize,
    pub case: usize,
    pub planner: Algorithm,
    pub seed: u64,
    pub solved: bool,
    pub first_solution_ms: f64,
    pub total_ms: f64,
    pub length: f64,
    /// The length before smoothing (m).
    pub unsimplified_length: f64,
    pub simplification_ms: f64,
    pub tree_nodes: usize,
    pub iterations: usize,
    /// An anytime planner's best cost over time: (s, cost).
    pub progress: Vec<(f64, f64)>,
    /// The path's clearance profile ([`planning::clearance::profile`]).
    pub clearance: Option<planning::clearance::ClearanceProfile>,
    /// How the path drives ([`planning::shape::shape`]).
    pub shape: Option<planning::shape::PathShape>,
}

/// One benchmark run: the scenario with `planner`'s defaults, the anytime planner bounded
/// by `budget` of wall time as OMPL's benchmarks bound them.
fn bench_plan(
    s: &Scenario,
    case: &Case,
    planner: Algorithm,
    seed: u64,
    budget: Duration,
) -> Result<Plan, PlanError> {
    // No copy of the scenario: the timed run measures planning, not cloning the world.
    let config = s.config_for(planner).anytime(budget);
    planning::plan(&case.problem(s)?, planner, &config, seed)
}

/// Every (case, planner, seed) in the canonical order: cases, then planners, then seeds.
/// A shard's runs are numbered by their place in it.
pub(crate) fn work(plan: &Benchmark) -> Vec<(usize, Algorithm, u64)> {
    let mut work = Vec::new();
    for i in 0..plan.cases.len() {
        for &a in &plan.planners {
            work.extend(plan.seeds.clone().map(|s| (i, a, s)));
        }
    }
    work
}

/// The runs of `items` (cases, planners, seeds), in parallel (on the caller's pool),
/// telling `progress`.
pub(crate) fn run_items(
    plan: &Benchmark,
    items: &[(usize, Algorithm, u64)],
    progress: &dyn Progress,
) -> Vec<RunRecord> {
    progress.start(items.len() as u64);
    let runs = items
        .par_iter()
        .map(|&(i, planner, seed)| {
            let case = &plan.cases[i];
            let s = &plan.scenarios[case.scenario];
            let t0 = Instant::now();
            // Once cancelled, the runs left are skipped (the caller discards them all).
            let result =
                (!plan.cancelled()).then(|| bench_plan(s, case, planner, seed, plan.budget));
            let total_ms = t0.elapsed().as_secs_f64() * 1e3;
            progress.advance();
            let mut record = RunRecord {
                scenario: case.scenario,
                case: i,
                planner,
                seed,
                solved: false,
                first_solution_ms: f64::NAN,
                total_ms,
                length: f64::NAN,
                unsimplified_length: f64::NAN,
                simplification_ms: f64::NAN,
                tree_nodes: 0,
                iterations: 0,
                progress: Vec::new(),
                clearance: None,
                shape: None,
            };
            if let Some(Ok(o)) = result {
                // Measured after the clock stopped: what the path is, not planning time.
                record.clearance = Some(planning::clearance::profile(
                    &s.world,
                    &o.path,
                    s.robot.inflation,
                ));
                record.shape = Some(planning::shape::shape(&o.path, &s.robot));
                record.solved = true;
                record.first_solution_ms = o.planned.first_solution_time * 1e3;
                record.length = o.path.length();
                record.unsimplified_length = o.unsimplified_length;
                record.simplification_ms = o.simplification_time * 1e3;
                record.tree_nodes = o.planned.tree.len();
                record.iterations = o.planned.iterations;
                record.progress = o.planned.progress;
            }
            record
        })
        .collect();
    progress.finish();
    runs
}

/// `bench-runs.csv`'s header.
const RUNS_HEADER: [&str; 27] = [
    "scenario",
    "planner",
    "seed",
    "solved",
    "first_solution_ms",
    "total_ms",
    "length",
    "lower_bound",
    "gap",
    "tree_nodes",
    "iterations",
    "pair",
    "start_x",
    "start_y",
    "start_theta",
    "goal_x",
    "goal_y",
    "goal_theta",
    "unsimplified_length",
    "simplification_ms",
    "least_clearance",
    "best_clearance",
    "clearance_ratio",
    "grazing_share",
    "turns_in_place",
    "turns_on_the_way",
    "time_ratio",
];

/// `bench-runs.csv`: one line per run, quoted where a field needs it (RFC 4180), so a
/// scenario named `room A, v2` stays one field in pandas.
pub(crate) fn runs_csv(plan: &Benchmark, runs: &[RunRecord]) -> Vec<u8> {
    // Writing to memory cannot fail, and every record has the header's length.
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(RUNS_HEADER).expect("a write to memory");
    for r in runs {
        let case = &plan.cases[r.case];
        let lb = case.bound.unwrap_or(f64::NAN);
        let (a, b) = (case.start, case.goal);
        let mut record = vec![
            plan.scenarios[r.scenario].name.clone(),
            r.planner.name().to_string(),
            r.seed.to_string(),
            r.solved.to_string(),
        ];
        // Empty where there is no number (as pandas reads a missing value), never "NaN".
        let cell = |x: f64| {
            if x.is_finite() {
                x.to_string()
            } else {
                String::new()
            }
        };
        record.extend([r.first_solution_ms, r.total_ms, r.length, lb, r.length / lb].map(cell));
        record.extend([r.tree_nodes, r.iterations].map(|n| n.to_string()));
        record.push(case.pair.map_or_else(String::new, |k| k.to_string()));
        record.extend(
            [
                a.x,
                a.y,
                a.theta,
                b.x,
                b.y,
                b.theta,
                r.unsimplified_length,
                r.simplification_ms,
            ]
            .map(cell),
        );
        let least = r.clearance.map_or(f64::NAN, |c| c.least);
        let best = case.best_clearance.unwrap_or(f64::NAN);
        // A best of 0 (an end on the band) makes no ratio, as in bench.md.
        let ratio = if best > 0.0 { least / best } else { f64::NAN };
        let grazing = r.clearance.map_or(f64::NAN, |c| c.grazing_share);
        record.extend([least, best, ratio, grazing].map(cell));
        record.push(
            r.shape
                .map_or_else(String::new, |s| s.turns_in_place.to_string()),
        );
        record.push(
            r.shape
                .map_or_else(String::new, |s| s.turns_on_the_way.to_string()),
        );
        record.push(cell(r.shape.map_or(f64::NAN, |s| s.time_ratio)));
        w.write_record(&record).expect("a write to memory");
    }
    w.into_inner().expect("a flush to memory")
}

/// Per scenario with a case: every planner's path for the first seed, on the first case
/// whose start and goal are connected (else its first).
pub(crate) fn figures(plan: &Benchmark) -> Vec<PathsFigure> {
    let seed = *plan.seeds.start();
    let mut figures = Vec::new();
    for (i, s) in plan.scenarios.iter().enumerate() {
        let mut cases = plan.cases.iter().filter(|c| c.scenario == i);
        let Some(case) = cases.clone().find(|c| c.connected).or_else(|| cases.next()) else {
            continue;
        };
        let mut paths = Vec::new();
        for &p in &plan.planners {
            if let Ok(o) = bench_plan(s, case, p, seed, plan.budget) {
                paths.push((format!("{} (seed {seed})", p.name()), o.path));
            }
        }
        figures.push(PathsFigure {
            scenario: i,
            stem: format!("bench-{}", file_stem(&s.name)),
            start: case.start,
            goal: case.goal,
            paths,
        });
    }
    figures
}
