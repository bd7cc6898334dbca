//! `cargo xtask demo [--seed N]`: plan, then track, every `seed-*` scenario as two steps
//! over files, one line each with the SPEC §5 figures beside the report's.

use anyhow::bail;

use crate::run::{
    DEMO_RESTARTS, arg_value, diffbot, json, metric, plan_one, root, scenarios, summary_of,
    track_one,
};

pub fn report(name: &str) -> Option<(&'static str, &'static str, &'static str, &'static str)> {
    // SPEC §5: peak, mean, final position error, final heading error.
    match name {
        "seed-1" => Some(("0.33", "0.07", "< 0.01", "≈ 0.15")),
        "seed-2" => Some(("< 0.30", "0.077", "< 0.01", "≈ 0.15")),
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
        let mut seed = first;
        let mut planned = plan_one(&bin, &file, &dir, &name, seed, None)?;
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
            planned = plan_one(&bin, &file, &dir, &name, seed, None)?;
        }
        if planned.code != 0 {
            all_ok = false;
            println!("{name:<8} planning failed:\n{}", planned.stderr);
            continue;
        }
        let tracked = track_one(&bin, &file, &dir, &name)?;
        if tracked.code == 2 {
            bail!("{name}: track: {}", tracked.stderr);
        }
        let s = summary_of(&dir, &name)?;
        let f = |k: &str| metric(&s, k);
        let plan = json(&dir.join(format!("{name}.plan.json")))?;
        let length = format!("{:.2}", plan["path_length"].as_f64().unwrap_or(f64::NAN));
        let ok = tracked.code == 0;
        all_ok &= ok;
        println!(
            "{name:<8} {:>5} {:>8} {:>13.3} {:>13.3} {:>13.4} {:>15.3} {:>9.3} {:>8}",
            seed.unwrap_or(1),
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
        if let Some((p, m, fe, h)) = report(&name) {
            println!(
                "{:<8} {:>5} {:>8} {p:>13} {m:>13} {fe:>13} {h:>15}",
                "  report", "", ""
            );
        }
    }
    println!("files in {}", root().join("out").display());
    Ok(all_ok)
}
