//! `cargo xtask demo [--seed N]`: plan, then track, every `seed-*` scenario as two steps
//! over files, one line each with the contract §5 figures beside the report's.

use std::path::Path;

use anyhow::bail;
use serde_json::Value;

use crate::run::{
    DEMO_RESTARTS, Step, arg_value, diffbot, json, metric, plan_one, root, scenarios, summary_of,
    track_one,
};

/// The report's tracking figures for one scenario, as it printed them.
pub struct ReportFigures {
    pub peak: &'static str,
    pub mean: &'static str,
    pub final_position: &'static str,
    pub final_heading: &'static str,
}

pub fn report(name: &str) -> Option<ReportFigures> {
    // contract §5: peak, mean, final position error, final heading error.
    let figures = |peak, mean, final_position, final_heading| ReportFigures {
        peak,
        mean,
        final_position,
        final_heading,
    };
    match name {
        "seed-1" => Some(figures("0.33", "0.07", "< 0.01", "≈ 0.15")),
        "seed-2" => Some(figures("< 0.30", "0.077", "< 0.01", "≈ 0.15")),
        _ => None,
    }
}

pub fn demo(args: &[String]) -> anyhow::Result<bool> {
    let bin = diffbot()?;
    let first: Option<u64> = arg_value(args, "--seed").map(|s| s.parse()).transpose()?;
    let mut all_ok = true;
    println!(
        "{:<8} {:>5} {:>8} {:>13} {:>13} {:>13} {:>15} {:>9} {:>8}",
        "scenario",
        "seed",
        "path m",
        "peak err m",
        "mean err m",
        "final err m",
        "final head rad",
        "clear m",
        "result"
    );
    for (name, file) in scenarios("seed-")? {
        let dir = root().join("out").join(&name);
        let (planned, seed) = plan_with_restarts(&bin, &file, &dir, &name, first)?;
        if planned.code != 0 {
            all_ok = false;
            println!("{name:<8} planning failed:\n{}", planned.stderr);
            continue;
        }
        let tracked = track_one(&bin, &file, &dir, &name)?;
        if tracked.code == 2 {
            bail!("{name}: track: {}", tracked.stderr);
        }
        let ok = tracked.code == 0;
        all_ok &= ok;
        let s = summary_of(&dir, &name)?;
        let plan = json(&dir.join(format!("{name}.plan.json")))?;
        print_row(&name, seed.unwrap_or(1), &plan, &s, ok);
    }
    println!("files in {}", root().join("out").display());
    Ok(all_ok)
}

/// Plans with `seed` (the scenario's own when `None`), and with the next seeds, up to
/// [`DEMO_RESTARTS`] more, while the planner finds nothing; the last try and its seed.
fn plan_with_restarts(
    bin: &Path,
    file: &Path,
    dir: &Path,
    name: &str,
    seed: Option<u64>,
) -> anyhow::Result<(Step, Option<u64>)> {
    let mut seed = seed;
    let mut planned = plan_one(bin, file, dir, name, seed, None)?;
    let base = seed.unwrap_or(1);
    let mut tries = 0;
    while planned.code == 1 && tries < DEMO_RESTARTS {
        eprint!(
            "{}",
            planned
                .stderr
                .lines()
                .filter(|l| !l.starts_with("note:"))
                .map(|l| format!("{l}\n"))
                .collect::<String>()
        );
        tries += 1;
        seed = Some(base + tries);
        eprintln!("{name}: restarting the planner with seed {}", base + tries);
        planned = plan_one(bin, file, dir, name, seed, None)?;
    }
    Ok((planned, seed))
}

/// The scenario's line of the table, from its plan and track summaries, and the report's
/// figures under it when the report has them.
fn print_row(name: &str, seed: u64, plan: &Value, s: &Value, ok: bool) {
    let f = |k: &str| metric(s, k);
    let length = format!("{:.2}", plan["path_length"].as_f64().unwrap_or(f64::NAN));
    println!(
        "{name:<8} {:>5} {:>8} {:>13.3} {:>13.3} {:>13.4} {:>15.3} {:>9.3} {:>8}",
        seed,
        length,
        f("peak_position_error"),
        f("mean_position_error"),
        f("final_position_error"),
        f("final_heading_error"),
        f("min_clearance"),
        if ok {
            "reached"
        } else if s["collided"] == true {
            "COLLIDED"
        } else {
            "MISSED"
        }
    );
    if let Some(r) = report(name) {
        println!(
            "{:<8} {:>5} {:>8} {:>13} {:>13} {:>13} {:>15}",
            "  report", "", "", r.peak, r.mean, r.final_position, r.final_heading
        );
    }
}
