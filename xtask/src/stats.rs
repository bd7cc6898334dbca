//! `cargo xtask stats [--seeds A..B] [--track-seeds A..B]`: the report's planner over many
//! seeds (success rate, median time, tree size, path length) and its tracking figures.

use std::ops::RangeInclusive;
use std::path::Path;

use anyhow::bail;
use serde_json::Value;

use crate::run::{
    Case, Ran, arg_value, diffbot, median, metric, range, root, run_case, scenarios, step,
};

pub fn stats(args: &[String]) -> anyhow::Result<bool> {
    let bin = diffbot()?;
    let seeds = range(&arg_value(args, "--seeds").unwrap_or_else(|| "1..100".into()))?;
    let track_seeds = range(&arg_value(args, "--track-seeds").unwrap_or_else(|| "1..20".into()))?;
    let tmp = root().join("out/stats");
    std::fs::create_dir_all(&tmp)?;
    for (name, file) in scenarios("seed-")? {
        let scenario = Scenario {
            bin: &bin,
            name: &name,
            file: &file,
            tmp: &tmp,
        };
        println!("{}", planner_line(&scenario, seeds.clone())?);
        println!("{}", tracking_line(&scenario, track_seeds.clone())?);
    }
    Ok(true)
}

/// One scenario of the statistics: the binary that runs it and where its files go.
struct Scenario<'a> {
    bin: &'a Path,
    name: &'a str,
    file: &'a Path,
    tmp: &'a Path,
}

/// The report's planner on every seed: how often it finds a path, and the medians of
/// its time, tree, iterations and length over the seeds that do.
fn planner_line(sc: &Scenario<'_>, seeds: RangeInclusive<u64>) -> anyhow::Result<String> {
    let name = sc.name;
    let (mut time, mut tree, mut length, mut iters) = (vec![], vec![], vec![], vec![]);
    let mut found = 0;
    let total = seeds.clone().count();
    for seed in seeds {
        let path = sc.tmp.join(format!("{name}-{seed}.path.csv"));
        let r = step(
            sc.bin,
            &[
                "plan",
                &sc.file.display().to_string(),
                "-o",
                &path.display().to_string(),
                "--seed",
                &seed.to_string(),
                "--planner",
                "rrt-seed",
                "--stats",
            ],
        )?;
        match r.code {
            0 => {
                found += 1;
                let v: Value = serde_json::from_str(r.stdout.trim())?;
                time.push(v["planning_time_s"].as_f64().unwrap_or(f64::NAN) * 1e3);
                tree.push(v["tree_nodes"].as_f64().unwrap_or(f64::NAN));
                length.push(v["path_length"].as_f64().unwrap_or(f64::NAN));
                iters.push(v["iterations"].as_f64().unwrap_or(f64::NAN));
            }
            1 => {}
            _ => bail!("{name} seed {seed}: {}", r.stderr),
        }
    }
    Ok(format!(
        "{name}: planner success {found}/{total}; median over successes: time {:.2} ms, tree {:.0} nodes, {:.0} iterations, path {:.2} m",
        median(&mut time),
        median(&mut tree),
        median(&mut iters),
        median(&mut length)
    ))
}

/// `diffbot run` with the report's planner on every tracking seed that plans: how often
/// it reaches the goal without contact, and its error and clearance figures.
fn tracking_line(sc: &Scenario<'_>, seeds: RangeInclusive<u64>) -> anyhow::Result<String> {
    let name = sc.name;
    let (mut peak, mut mean, mut fin, mut head, mut clear) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut reached, mut tried) = (0, 0);
    for seed in seeds.clone() {
        let dir = sc.tmp.join(format!("{name}-run-{seed}"));
        let case = Case {
            scenario: sc.file,
            dir: &dir,
            name,
            seed,
            planner: "rrt-seed",
            backend: None,
        };
        let Some(Ran { code, summary: s }) = run_case(sc.bin, &case)? else {
            continue; // no path for this seed
        };
        tried += 1;
        reached += usize::from(code == 0);
        let f = |k: &str| metric(&s, k);
        peak.push(f("peak_position_error"));
        mean.push(f("mean_position_error"));
        fin.push(f("final_position_error"));
        head.push(f("final_heading_error"));
        clear.push(f("min_clearance"));
    }
    let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::min);
    Ok(format!(
        "{name}: tracking seeds {}..{}: {reached}/{tried} planned runs reached without contact; peak error median {:.3} (max {:.3}) m, mean error median {:.3} m, final error median {:.4} m, |final heading| median {:.3} rad, min clearance {:.3} m",
        seeds.start(),
        seeds.end(),
        median(&mut peak.clone()),
        max(&peak),
        median(&mut mean),
        median(&mut fin),
        median(&mut head),
        min(&clear)
    ))
}
