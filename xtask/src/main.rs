//! `cargo xtask`: runs the real `diffbot` binary over the scenarios in `scenarios/`, the
//! way the report's Matlab and ROS halves met only through files. It never links the
//! libraries; everything it knows it reads from the files diffbot writes.
//!
//! - `cargo xtask plan [--seed N]`: plan every scenario into `out/NAME/`;
//! - `cargo xtask track`: track every planned path in `out/NAME/`;
//! - `cargo xtask demo [--seed N]`: both halves for every `seed-*` scenario, one line each
//!   with the SPEC §5 figures beside the report's;
//! - `cargo xtask stats [--seeds A..B] [--track-seeds A..B]`: planner success rate, median
//!   planning time, tree size and path length over many seeds, and tracking figures;
//! - `cargo xtask controllers [--seeds A..B]`: every controller on both seed scenarios and
//!   both backends, seeds 1–20, one table side by side;
//! - `cargo xtask report`: both seed scenarios on both simulator backends, written to
//!   `docs/results.md` with their figures in `docs/results/`.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};
use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

/// Builds the release binary once and returns its path.
fn diffbot() -> anyhow::Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(root())
        .args([
            "build",
            "--quiet",
            "--release",
            "--locked",
            "--package",
            "cli",
            "--bin",
            "diffbot",
        ])
        .status()
        .context("running cargo build")?;
    if !status.success() {
        bail!("building diffbot failed");
    }
    Ok(root().join("target/release/diffbot"))
}

fn scenarios(prefix: &str) -> anyhow::Result<Vec<(String, PathBuf)>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(root().join("scenarios"))? {
        let p = entry?.path();
        let stem = p
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        if p.extension().is_some_and(|e| e == "toml") && stem.starts_with(prefix) {
            out.push((stem, p));
        }
    }
    out.sort();
    Ok(out)
}

struct Step {
    code: i32,
    stdout: String,
    stderr: String,
}

fn step(bin: &Path, args: &[&str]) -> anyhow::Result<Step> {
    let out = Command::new(bin)
        .args(args)
        .output()
        .with_context(|| format!("running diffbot {}", args.join(" ")))?;
    Ok(Step {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    })
}

fn arg_value(args: &[String], flag: &str) -> Option<String> {
    args.iter()
        .position(|a| a == flag)
        .and_then(|i| args.get(i + 1))
        .cloned()
}

fn range(text: &str) -> anyhow::Result<std::ops::RangeInclusive<u64>> {
    let (a, b) = text
        .split_once("..")
        .with_context(|| format!("{text}: expected A..B"))?;
    Ok(a.parse()?..=b.parse()?)
}

/// How many further seeds `demo` and `report` try when the report's planner exhausts its
/// budget (the default planner, `rrt`, does not; the report's does at 9 % of seeds). The
/// planner is incomplete at 10 000 iterations (about 9 % of seeds find nothing, see
/// `cargo xtask stats`); restarting with the next seed is what its users do by hand.
const DEMO_RESTARTS: u64 = 5;

fn plan_one(
    bin: &Path,
    scenario: &Path,
    dir: &Path,
    name: &str,
    seed: Option<u64>,
    planner: Option<&str>,
) -> anyhow::Result<Step> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{name}.path.csv"));
    let tree = dir.join(format!("{name}.tree.csv"));
    let mut args = vec![
        "plan".to_string(),
        scenario.display().to_string(),
        "-o".into(),
        path.display().to_string(),
    ];
    args.extend(["--tree".into(), tree.display().to_string()]);
    if let Some(s) = seed {
        args.extend(["--seed".into(), s.to_string()]);
    }
    if let Some(p) = planner {
        args.extend(["--planner".into(), p.to_string()]);
    }
    step(bin, &args.iter().map(String::as_str).collect::<Vec<_>>())
}

fn track_one(bin: &Path, scenario: &Path, dir: &Path, name: &str) -> anyhow::Result<Step> {
    let file = |ext: &str| dir.join(format!("{name}.{ext}")).display().to_string();
    step(
        bin,
        &[
            "track",
            &scenario.display().to_string(),
            &file("path.csv"),
            "-o",
            &file("track.csv"),
            "--summary",
            &file("summary.json"),
        ],
    )
}

fn report(name: &str) -> Option<(&'static str, &'static str, &'static str, &'static str)> {
    // SPEC §5: peak, mean, final position error, final heading error.
    match name {
        "seed-1" => Some(("0.33", "0.07", "< 0.01", "≈ 0.15")),
        "seed-2" => Some(("< 0.30", "0.077", "< 0.01", "≈ 0.15")),
        _ => None,
    }
}

fn demo(args: &[String]) -> anyhow::Result<bool> {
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
        let s: Value = serde_json::from_str(&std::fs::read_to_string(
            dir.join(format!("{name}.summary.json")),
        )?)?;
        let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
        let length = planned
            .stdout
            .split("path of ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .unwrap_or("?")
            .to_string();
        let ok = tracked.code == 0;
        all_ok &= ok;
        println!(
            "{name:<8} {:>5} {:>8} {:>13.3} {:>13.3} {:>13.4} {:>15.3} {:>9.3} {:>8}",
            seed.unwrap_or(1),
            length,
            f("peak_position_error"),
            f("mean_position_error"),
            f("final_position_error"),
            f("final_heading_error").abs(),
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

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn stats(args: &[String]) -> anyhow::Result<bool> {
    let bin = diffbot()?;
    let seeds = range(&arg_value(args, "--seeds").unwrap_or_else(|| "1..100".into()))?;
    let track_seeds = range(&arg_value(args, "--track-seeds").unwrap_or_else(|| "1..20".into()))?;
    let tmp = root().join("out/stats");
    std::fs::create_dir_all(&tmp)?;
    for (name, file) in scenarios("seed-")? {
        let (mut time, mut tree, mut length, mut iters) = (vec![], vec![], vec![], vec![]);
        let mut found = 0;
        let total = seeds.clone().count();
        for seed in seeds.clone() {
            let path = tmp.join(format!("{name}-{seed}.path.csv"));
            let r = step(
                &bin,
                &[
                    "plan",
                    &file.display().to_string(),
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
        println!(
            "{name}: planner success {found}/{total}; median over successes: time {:.2} ms, tree {:.0} nodes, {:.0} iterations, path {:.2} m",
            median(&mut time),
            median(&mut tree),
            median(&mut iters),
            median(&mut length)
        );
        let (mut peak, mut mean, mut fin, mut head, mut clear) =
            (vec![], vec![], vec![], vec![], vec![]);
        let (mut reached, mut tried) = (0, 0);
        for seed in track_seeds.clone() {
            let dir = tmp.join(format!("{name}-run-{seed}"));
            let Some((code, s)) = run_case(&bin, &file, &dir, &name, seed, "rrt-seed", None)?
            else {
                continue; // no path for this seed
            };
            tried += 1;
            reached += usize::from(code == 0);
            let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
            peak.push(f("peak_position_error"));
            mean.push(f("mean_position_error"));
            fin.push(f("final_position_error"));
            head.push(f("final_heading_error").abs());
            clear.push(f("min_clearance"));
        }
        let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
        let min = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::min);
        println!(
            "{name}: tracking seeds {}..{}: {reached}/{tried} planned runs reached without contact; peak error median {:.3} (max {:.3}) m, mean error median {:.3} m, final error median {:.4} m, |final heading| median {:.3} rad, min clearance {:.3} m",
            track_seeds.start(),
            track_seeds.end(),
            median(&mut peak.clone()),
            max(&peak),
            median(&mut mean),
            median(&mut fin),
            median(&mut head),
            min(&clear)
        );
    }
    Ok(true)
}

const BACKENDS: [&str; 2] = ["kinematic", "dynamic"];

/// The runs of the results page: label, file key, backend, and the `[sim]` table that
/// makes the variant (empty: the backend's defaults).
const VARIANTS: [(&str, &str, &str, &str); 4] = [
    (
        "ideal loop",
        "ideal",
        "kinematic",
        "motor_time_constant = 0\nwheel_acceleration = 0\nlatency_periods = 0\nencoder_ticks_per_rev = 0\n",
    ),
    ("kinematic", "kinematic", "kinematic", ""),
    ("dynamic", "dynamic", "dynamic", ""),
    (
        "dynamic, worn tyres (+0.3 % / −0.2 % radius)",
        "worn",
        "dynamic",
        "backend = \"dynamic\"\ntyre_radius_error = [0.003, -0.002]\n",
    ),
];

const VARIANT_NOTES: &str = "\n*ideal loop*: instant motors, no latency, exact odometry (issue 2's loop). \
*kinematic*: the default, with a 30 ms motor lag, 30 rad/s² wheel acceleration limit, one period of \
latency and 4096-tick encoders. *dynamic*: rapier2d rigid body with slipping tyres and noisy \
encoders. *worn tyres*: the dynamic backend with tyre radii 0.3 % over and 0.2 % under the \
nominal radius odometry uses; the controller stops where odometry says the goal is, and the \
truth is elsewhere.\n\n";

/// One `diffbot run` of `scenario` into `dir` with the given seed, planner and (optional)
/// backend: `None` when the planner found no path, else the exit code and the summary.
/// Bad input (exit 2) is an error.
fn run_case(
    bin: &Path,
    scenario: &Path,
    dir: &Path,
    name: &str,
    seed: u64,
    planner: &str,
    backend: Option<&str>,
) -> anyhow::Result<Option<(i32, Value)>> {
    let (scenario, dir, seed) = (
        scenario.display().to_string(),
        dir.display().to_string(),
        seed.to_string(),
    );
    let mut args = vec![
        "run",
        &scenario,
        "--out",
        &dir,
        "--seed",
        &seed,
        "--planner",
        planner,
    ];
    if let Some(b) = backend {
        args.extend(["--sim", b]);
    }
    let r = step(bin, &args)?;
    if r.code == 2 {
        bail!("{name}, seed {seed}, {planner}: {}", r.stderr);
    }
    let out = Path::new(&dir);
    if !out.join(format!("{name}.summary.json")).exists() {
        return Ok(None);
    }
    Ok(Some((r.code, summary_of(out, name)?)))
}

fn summary_of(dir: &Path, name: &str) -> anyhow::Result<Value> {
    let file = dir.join(format!("{name}.summary.json"));
    Ok(serde_json::from_str(
        &std::fs::read_to_string(&file).with_context(|| format!("reading {}", file.display()))?,
    )?)
}

/// `cargo xtask report`: runs both seed scenarios on both backends and the planner
/// benchmark, and writes `docs/results.md`. Everything on the page but the benchmark's
/// wall-clock times is deterministic.
fn report_page() -> anyhow::Result<bool> {
    let bin = diffbot()?;
    let docs = root().join("docs");
    let figures = docs.join("results");
    std::fs::create_dir_all(&figures)?;
    let work = root().join("out/report");
    let mut page = String::from(
        "# Results\n\nWritten by `cargo xtask report` from `diffbot run` on the seed scenarios \
         (SPEC §3) with the seed profile (the report's planner and controller), on both \
         simulator backends. Errors and clearances are measured on the true pose; the \
         controller sees odometry.\n\n",
    );
    let mut ok = true;
    for (name, file) in scenarios("seed-")? {
        // The scenario's seed, or the next ones when the report's planner finds nothing.
        let mut seed = 1;
        while seed <= 1 + DEMO_RESTARTS {
            let probe = plan_one(
                &bin,
                &file,
                &work.join("probe"),
                &name,
                Some(seed),
                Some("rrt-seed"),
            )?;
            if probe.code == 0 {
                break;
            }
            seed += 1;
        }
        page.push_str(&format!(
            "## {name} (planner seed {seed})

"
        ));
        page.push_str("| run | peak position error | mean position error | final position error | final heading error | min clearance | odometry drift (final) | peak tyre slip | reached |
|---|---|---|---|---|---|---|---|---|
");
        if let Some((p, m, f, h)) = report(&name) {
            page.push_str(&format!(
                "| report (Gazebo) | {p} m | {m} m | {f} m | {h} rad | | | | yes |
"
            ));
        }
        let base = std::fs::read_to_string(&file)?;
        for (label, key, backend, sim_table) in VARIANTS {
            // A variant is the scenario with a [sim] table of its own.
            let scenario = if sim_table.is_empty() {
                file.clone()
            } else {
                let f = work.join(format!("{name}-{key}.toml"));
                std::fs::create_dir_all(&work)?;
                std::fs::write(&f, format!("{base}\n[sim]\n{sim_table}"))?;
                f
            };
            let dir = work.join(format!("{name}-{key}"));
            let Some((code, s)) = run_case(
                &bin,
                &scenario,
                &dir,
                &name,
                seed,
                "rrt-seed",
                Some(backend),
            )?
            else {
                bail!("{name} {label}: no path for planner seed {seed}");
            };
            ok &= code == 0 || !sim_table.is_empty();
            let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
            page.push_str(&format!(
                "| diffbot, {label} | {:.3} m | {:.3} m | {:.4} m | {:.3} rad | {:.3} m | {:.4} m | {:.4} m/s | {} |\n",
                f("peak_position_error"),
                f("mean_position_error"),
                f("final_position_error"),
                f("final_heading_error").abs(),
                f("min_clearance"),
                f("final_odometry_drift"),
                f("peak_slip_speed"),
                if s["reached"] == true && s["collided"] == false { "yes" } else { "**no**" }
            ));
            if !sim_table.is_empty() {
                if key == "worn" {
                    std::fs::copy(
                        dir.join(format!("{name}.4-trajectory.png")),
                        figures.join(format!("{name}-worn.4-trajectory.png")),
                    )?;
                }
                continue;
            }
            for entry in std::fs::read_dir(&dir)? {
                let p = entry?.path();
                let fname = p
                    .file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned();
                let planning = ["1-scenario", "2-tree", "3-path"]
                    .iter()
                    .any(|k| fname.contains(k));
                if fname.ends_with(".png") && (backend == "kinematic" || !planning) {
                    let dest = if planning {
                        fname.clone()
                    } else {
                        fname.replacen(&format!("{name}."), &format!("{name}-{backend}."), 1)
                    };
                    std::fs::copy(&p, figures.join(dest))?;
                }
            }
        }
        page.push_str(VARIANT_NOTES);
        page.push('\n');
        // Seeds 1..20: how the figures spread.
        page.push_str("Over planner seeds 1–20 (seeds whose plan fails are left out):\n\n| backend | runs | reached without contact | peak error median (max) | mean error median | final error median | abs. final heading median | min clearance (min) | final odometry drift median (max) |\n|---|---|---|---|---|---|---|---|---|\n");
        for backend in BACKENDS {
            let mut cols: [Vec<f64>; 6] = Default::default();
            let (mut runs, mut good) = (0, 0);
            for s in 1..=20u64 {
                let dir = work.join(format!("sweep/{name}-{backend}-{s}"));
                let Some((code, v)) =
                    run_case(&bin, &file, &dir, &name, s, "rrt-seed", Some(backend))?
                else {
                    continue;
                };
                runs += 1;
                good += usize::from(code == 0);
                let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
                for (c, x) in cols.iter_mut().zip([
                    f("peak_position_error"),
                    f("mean_position_error"),
                    f("final_position_error"),
                    f("final_heading_error").abs(),
                    f("min_clearance"),
                    f("final_odometry_drift"),
                ]) {
                    c.push(x);
                }
            }
            let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
            let min = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::min);
            let [peak, mean, fin, head, clear, drift] = &mut cols;
            page.push_str(&format!(
                "| {backend} | {runs} | {good} | {:.3} ({:.3}) m | {:.3} m | {:.4} m | {:.3} rad | {:.3} ({:.3}) m | {:.4} ({:.4}) m |\n",
                median(&mut peak.clone()),
                max(peak),
                median(mean),
                median(fin),
                median(head),
                median(&mut clear.clone()),
                min(clear),
                median(&mut drift.clone()),
                max(drift)
            ));
        }
        page.push_str(&format!(
            "\n### Odometry drift with worn tyres (dynamic backend)\n\n![worn tyres](results/{name}-worn.4-trajectory.png)\n"
        ));
        page.push_str(&format!("\n### Planning\n\n![scenario](results/{name}.1-scenario.png)\n![tree](results/{name}.2-tree.png)\n![path](results/{name}.3-path.png)\n"));
        for backend in BACKENDS {
            page.push_str(&format!("\n### Tracking, {backend} backend\n\n"));
            for fig in [
                "4-trajectory",
                "5-position-error",
                "6-heading-error",
                "7-driving-velocity",
                "8-steering-velocity",
            ] {
                page.push_str(&format!("![{fig}](results/{name}-{backend}.{fig}.png)\n"));
            }
        }
        page.push('\n');
    }
    // Controllers (issue 5).
    page.push_str("## Controllers\n\n`cargo xtask controllers`: seeds 1–20 of both seed scenarios on both backends. \
        Errors are against the time-indexed reference on the true pose; the controller sees odometry. \
        Every row but the first plans with `rrt` and its velocity profile.\n\n");
    page.push_str(&controllers(&["--seeds".into(), "1..20".into()])?);
    page.push('\n');
    // The comparison figure: seed 1 of each scenario, kinematic backend, every controller.
    for (name, _) in scenarios("seed-")? {
        let cwork = root().join("out/controllers");
        let mut args = vec![
            "compare".to_string(),
            root()
                .join("scenarios")
                .join(format!("{name}.toml"))
                .display()
                .to_string(),
        ];
        for (k, (label, _, _)) in CONTROLLERS.iter().enumerate() {
            let track = cwork.join(format!("{name}-kinematic-{k}-2/{name}.track.csv"));
            if track.exists() {
                args.push(format!("{label}={}", track.display()));
            }
        }
        args.extend(["--out".into(), figures.display().to_string()]);
        let r = step(&bin, &args.iter().map(String::as_str).collect::<Vec<_>>())?;
        if r.code != 0 {
            bail!("compare: {}", r.stderr);
        }
        let _ = std::fs::remove_file(figures.join(format!("{name}.10-controllers.svg")));
        page.push_str(&format!("![{name}: position error by controller, planner seed 2, kinematic backend](results/{name}.10-controllers.png)\n"));
    }
    page.push('\n');

    // Planners (issue 4): the benchmark table and the paths of every planner.
    let bench_dir = work.join("bench");
    let mut args: Vec<String> = vec!["bench".into()];
    args.extend(
        scenarios("seed-")?
            .into_iter()
            .map(|(_, f)| f.display().to_string()),
    );
    args.extend([
        "--seeds".into(),
        "1..100".into(),
        "--out".into(),
        bench_dir.display().to_string(),
    ]);
    let r = step(&bin, &args.iter().map(String::as_str).collect::<Vec<_>>())?;
    if r.code != 0 {
        bail!("bench: {}", r.stderr);
    }
    page.push_str("## Planners\n\n`diffbot bench scenarios/seed-1.toml scenarios/seed-2.toml --seeds 1..100` \
        (release build, 2 worker threads on this 2-core machine; times are wall clock and vary between runs, \
        so only the ratios in one run mean much). The gap is the path length over the lower bound, the \
        shortest path of a point through C_free (visibility graph over inscribed C-obstacles).\n\n");
    let md = std::fs::read_to_string(bench_dir.join("bench.md"))?;
    page.push_str(md.trim_start_matches("# diffbot bench\n\n"));
    page.push('\n');
    for (name, _) in scenarios("seed-")? {
        let fig = format!("bench-{name}.9-planners.png");
        std::fs::copy(bench_dir.join(&fig), figures.join(&fig))?;
        page.push_str(&format!(
            "![{name}: every planner's path, seed 1](results/{fig})\n"
        ));
    }
    std::fs::write(docs.join("results.md"), page)?;
    println!("wrote {}", docs.join("results.md").display());
    Ok(ok)
}

/// Controllers compared (issue 5): (label, planner, `[controller]` table).
const CONTROLLERS: [(&str, &str, &str); 5] = [
    (
        "seed profile (rrt-seed, report's controller)",
        "rrt-seed",
        "",
    ),
    (
        "io-linearization-seed on a profiled rrt path",
        "rrt",
        "kind = \"io-linearization-seed\"\n",
    ),
    (
        "io-linearization (corrected)",
        "rrt",
        "kind = \"io-linearization\"\n",
    ),
    ("kanayama", "rrt", "kind = \"kanayama\"\n"),
    ("regulated pure pursuit", "rrt", "kind = \"pure-pursuit\"\n"),
];

/// `cargo xtask controllers`: the markdown table of every controller, side by side.
fn controllers(args: &[String]) -> anyhow::Result<String> {
    let bin = diffbot()?;
    let seeds = range(&arg_value(args, "--seeds").unwrap_or_else(|| "1..20".into()))?;
    let work = root().join("out/controllers");
    std::fs::create_dir_all(&work)?;
    let mut table = String::from(
        "| scenario | backend | controller | runs reached | peak error max | mean error median | final error max | abs. final heading max | ω variation per m, median | min clearance | odometry drift max |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, file) in scenarios("seed-")? {
        let base = std::fs::read_to_string(&file)?;
        for backend in BACKENDS {
            for (k, (label, planner, controller)) in CONTROLLERS.iter().enumerate() {
                let scenario = work.join(format!("{name}-{k}.toml"));
                let text = if controller.is_empty() {
                    base.clone()
                } else {
                    format!("{base}\n[controller]\n{controller}")
                };
                std::fs::write(&scenario, text)?;
                let mut cols: [Vec<f64>; 7] = Default::default();
                let (mut runs, mut good) = (0, 0);
                for seed in seeds.clone() {
                    let dir = work.join(format!("{name}-{backend}-{k}-{seed}"));
                    let Some((code, v)) =
                        run_case(&bin, &scenario, &dir, &name, seed, planner, Some(backend))?
                    else {
                        continue; // no path for this seed
                    };
                    runs += 1;
                    good += usize::from(code == 0);
                    let f = |key: &str| v[key].as_f64().unwrap_or(f64::NAN);
                    for (c, x) in cols.iter_mut().zip([
                        f("peak_position_error"),
                        f("mean_position_error"),
                        f("final_position_error"),
                        f("final_heading_error").abs(),
                        f("omega_variation_per_metre"),
                        f("min_clearance"),
                        f("peak_odometry_drift"),
                    ]) {
                        c.push(x);
                    }
                }
                let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
                let min = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::min);
                let [peak, mean, fin, head, tv, clear, drift] = &mut cols;
                table.push_str(&format!(
                    "| {name} | {backend} | {label} | {good}/{runs} | {:.3} m | {:.4} m | {:.4} m | {:.4} rad | {:.2} rad/m | {:.3} m | {:.4} m |\n",
                    max(peak),
                    median(mean),
                    max(fin),
                    max(head),
                    median(tv),
                    min(clear),
                    max(drift)
                ));
            }
        }
    }
    Ok(table)
}

fn plan_all(args: &[String]) -> anyhow::Result<bool> {
    let bin = diffbot()?;
    let seed: Option<u64> = arg_value(args, "--seed").map(|s| s.parse()).transpose()?;
    let mut ok = true;
    for (name, file) in scenarios("")? {
        let r = plan_one(
            &bin,
            &file,
            &root().join("out").join(&name),
            &name,
            seed,
            None,
        )?;
        print!("{}", r.stdout);
        eprint!("{}", r.stderr);
        ok &= r.code == 0;
    }
    Ok(ok)
}

fn track_all() -> anyhow::Result<bool> {
    let bin = diffbot()?;
    let mut ok = true;
    for (name, file) in scenarios("")? {
        let dir = root().join("out").join(&name);
        if !dir.join(format!("{name}.path.csv")).exists() {
            eprintln!(
                "{name}: no path file in {} (run cargo xtask plan first)",
                dir.display()
            );
            ok = false;
            continue;
        }
        let r = track_one(&bin, &file, &dir, &name)?;
        print!("{}", r.stdout);
        eprint!("{}", r.stderr);
        ok &= r.code == 0;
    }
    Ok(ok)
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("plan") => plan_all(&args),
        Some("track") => track_all(),
        Some("demo") => demo(&args),
        Some("stats") => stats(&args),
        Some("report") => report_page(),
        Some("controllers") => controllers(&args).map(|t| {
            print!("{t}");
            true
        }),
        _ => {
            eprintln!(
                "usage: cargo xtask <plan [--seed N] | track | demo [--seed N] | stats [--seeds A..B] [--track-seeds A..B] | report | controllers [--seeds A..B]>"
            );
            return std::process::ExitCode::from(2);
        }
    };
    match result {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => std::process::ExitCode::from(1),
        Err(e) => {
            eprintln!("xtask: error: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
