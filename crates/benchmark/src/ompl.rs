//! `bench`'s OMPL benchmark logs: one per scenario, as OMPL's own `ompl_benchmark_statistics.py`
//! parses them (so the runs load into Planner Arena beside OMPL's planners), with the host
//! and the date the way OMPL writes them.

use std::fmt::Write as _;

use planning::Algorithm;
use scenario::shown;

use crate::Benchmark;
use crate::host::Host;
use crate::runs::RunRecord;

/// A value of an OMPL log's run line: empty where there is none (the parser reads an
/// empty field as NULL).
fn ompl_value(x: f64) -> String {
    if x.is_finite() {
        x.to_string()
    } else {
        String::new()
    }
}

/// One planner's block of an OMPL log: its properties, one line per run, then the best
/// cost over time of each run for an anytime planner (Planner Arena's progress plots).
fn ompl_planner<'r>(log: &mut String, p: Algorithm, runs: impl Iterator<Item = &'r RunRecord>) {
    let _ = writeln!(log, "diffbot_{}", p.name().replace('-', "_"));
    let _ = writeln!(log, "0 common properties");
    let props = [
        "time REAL",
        "solved BOOLEAN",
        "solution length REAL",
        "simplified solution length REAL",
        "simplification time REAL",
        "graph states INTEGER",
        "iterations INTEGER",
        "first solution time REAL",
        "seed INTEGER",
    ];
    let _ = writeln!(log, "{} properties for each run", props.len());
    for prop in props {
        let _ = writeln!(log, "{prop}");
    }
    let these: Vec<&RunRecord> = runs.collect();
    let _ = writeln!(log, "{} runs", these.len());
    for r in &these {
        let fields = [
            ompl_value(r.total_ms / 1e3),
            u8::from(r.solved).to_string(),
            ompl_value(r.unsimplified_length),
            ompl_value(r.length),
            ompl_value(r.simplification_ms / 1e3),
            r.tree_nodes.to_string(),
            r.iterations.to_string(),
            ompl_value(r.first_solution_ms / 1e3),
            r.seed.to_string(),
        ];
        // OMPL ends every value with "; ", the last too.
        for f in fields {
            let _ = write!(log, "{f}; ");
        }
        log.push('\n');
    }
    if p == Algorithm::RrtStar {
        let _ = writeln!(log, "2 progress properties\ntime REAL\nbest cost REAL");
        let _ = writeln!(log, "{} runs", these.len());
        for r in &these {
            for (t, cost) in &r.progress {
                let _ = write!(log, "{t},{cost},;");
            }
            log.push('\n');
        }
    }
    let _ = writeln!(log, ".");
}

/// The OMPL benchmark log format (OMPL's documentation, "The benchmark logfile format",
/// and what `ompl_benchmark_statistics.py` parses) for scenario `i`: its header, then
/// one block per planner.
pub(crate) fn ompl_log(plan: &Benchmark, i: usize, runs: &[RunRecord], host: &Host) -> String {
    let s = &plan.scenarios[i];
    let (seeds, budget) = (&plan.seeds, plan.budget);
    // One bound per experiment: the scenario's own, or none for many drawn pairs.
    let bound = match plan
        .cases
        .iter()
        .filter(|c| c.scenario == i)
        .collect::<Vec<_>>()[..]
    {
        [c] if c.pair.is_none() => c.bound.filter(|b| b.is_finite()),
        _ => None,
    };
    let mut log = String::new();
    let _ = writeln!(log, "diffbot version {}", plan.version);
    let _ = writeln!(
        log,
        "Experiment {}",
        shown(&s.name).replace(char::is_whitespace, "_")
    );
    // OMPL writes "name TYPE = value", and its parser splits on " = ".
    match bound {
        Some(b) => {
            let _ = writeln!(log, "1 experiment properties\nlower_bound REAL = {b}");
        }
        None => log.push_str("0 experiment properties\n"),
    }
    let _ = writeln!(log, "Running on {}", host.name);
    let _ = writeln!(log, "Starting at {}", host.started);
    let _ = writeln!(
        log,
        "<<<|\nDubins/unicycle planning for a disk robot of radius {} m; room {} x {} m; {} obstacles\n|>>>",
        s.robot.inflation,
        s.world.width(),
        s.world.height(),
        s.world.obstacles().len()
    );
    let _ = writeln!(log, "<<<|\n{}\n|>>>", host.cpu);
    let _ = writeln!(log, "{} is the random seed", seeds.start());
    let _ = writeln!(log, "{} seconds per run", budget.as_secs_f64());
    let _ = writeln!(log, "0 MB per run");
    // Every case of the scenario (its own start and goal, or each drawn pair) per seed.
    let cases = plan.cases.iter().filter(|c| c.scenario == i).count() as u64;
    let _ = writeln!(
        log,
        "{} runs per planner",
        cases * (seeds.end() - seeds.start() + 1)
    );
    let total: f64 = runs
        .iter()
        .filter(|r| r.scenario == i)
        .map(|r| r.total_ms / 1e3)
        .sum();
    let _ = writeln!(log, "{total} seconds spent to collect the data");
    let _ = writeln!(log, "{} planners", plan.planners.len());
    for &p in &plan.planners {
        ompl_planner(
            &mut log,
            p,
            runs.iter().filter(|r| r.scenario == i && r.planner == p),
        );
    }
    log
}
