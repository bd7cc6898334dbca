//! `cargo xtask report`: both seed scenarios on both simulator backends, the controllers'
//! table and the planner benchmark, written to `docs/results.md` with their figures in
//! `docs/results/`.

use std::path::Path;

use serde_json::Value;

use anyhow::bail;

use crate::controllers::{CONTROLLERS, controllers};
use crate::demo::report;
use crate::run::{
    BACKENDS, Case, DEMO_RESTARTS, Ran, diffbot, median, metric, plan_one, push_metrics, root,
    run_case, scenarios, step,
};

/// The runs of the results page: label, file key, backend, and the `[sim]` table that
/// makes the variant (empty: the backend's defaults).
pub const VARIANTS: [(&str, &str, &str, &str); 4] = [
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

pub const VARIANT_NOTES: &str = "\n*ideal loop*: instant motors, no latency, exact odometry (issue 2's loop). \
*kinematic*: the default, with a 30 ms motor lag, 30 rad/s² wheel acceleration limit, one period of \
latency and 4096-tick encoders. *dynamic*: rapier2d rigid body with slipping tyres and noisy \
encoders. *worn tyres*: the dynamic backend with tyre radii 0.3 % over and 0.2 % under the \
nominal radius odometry uses; the controller stops where odometry says the goal is, and the \
truth is elsewhere.\n\n";

/// Where the report's files go.
struct Places {
    bin: std::path::PathBuf,
    /// `docs/results/`: the figures the page shows.
    figures: std::path::PathBuf,
    /// `out/report/`: every run's files.
    work: std::path::PathBuf,
}

/// `cargo xtask report`: runs both seed scenarios on both backends and the planner
/// benchmark, and writes `docs/results.md`. Everything on the page but the benchmark's
/// wall-clock times is deterministic.
pub fn report_page() -> anyhow::Result<bool> {
    let docs = root().join("docs");
    let at = Places {
        bin: diffbot()?,
        figures: docs.join("results"),
        work: root().join("out/report"),
    };
    std::fs::create_dir_all(&at.figures)?;
    std::fs::create_dir_all(&at.work)?;
    let mut page = String::from(
        "# Results\n\nWritten by `cargo xtask report` from `diffbot run` on the seed scenarios \
         ([contract §3](contract.md#the-two-seed-scenarios)) with the report profile (the report's planner and controller), on both \
         simulator backends. Errors and clearances are measured on the true pose; the \
         controller sees odometry.\n\n",
    );
    let mut ok = true;
    for (name, file) in scenarios("seed-")? {
        let seed = first_planning_seed(&at, &file, &name)?;
        page.push_str(&format!("## {name} (planner seed {seed})\n\n"));
        let (table, all_reached) = variants_table(&at, &file, &name, seed)?;
        ok &= all_reached;
        page.push_str(&table);
        page.push_str(VARIANT_NOTES);
        page.push('\n');
        page.push_str(&sweep_table(&at, &file, &name)?);
        page.push_str(&figure_links(&name));
    }
    page.push_str(&controllers_section(&at)?);
    page.push_str(&planners_section(&at)?);
    page.push_str(&crate::maps::maps_section(&at.bin, &at.work, &at.figures)?);
    std::fs::write(docs.join("results.md"), page)?;
    println!("wrote {}", docs.join("results.md").display());
    Ok(ok)
}

/// The scenario's seed, or the next ones when the report's planner finds nothing.
fn first_planning_seed(at: &Places, file: &Path, name: &str) -> anyhow::Result<u64> {
    let mut seed = 1;
    while seed <= 1 + DEMO_RESTARTS {
        let probe = plan_one(
            &at.bin,
            file,
            &at.work.join("probe"),
            name,
            Some(seed),
            Some("rrt-seed"),
        )?;
        if probe.code == 0 {
            break;
        }
        seed += 1;
    }
    Ok(seed)
}

/// One row per variant beside the report's, and the variants' figures copied into
/// `docs/results/`; also whether every default variant reached the goal.
fn variants_table(
    at: &Places,
    file: &Path,
    name: &str,
    seed: u64,
) -> anyhow::Result<(String, bool)> {
    let mut table = String::from(
        "| run | peak position error | mean position error | final position error | final heading error | min clearance | odometry drift (final) | peak tyre slip | reached |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    if let Some(r) = report(name) {
        let (p, m, f, h) = (r.peak, r.mean, r.final_position, r.final_heading);
        table.push_str(&format!(
            "| report (Gazebo) | {p} m | {m} m | {f} m | {h} rad | | | | yes |\n"
        ));
    }
    let base = std::fs::read_to_string(file)?;
    let mut ok = true;
    for (label, key, backend, sim_table) in VARIANTS {
        // A variant is the scenario with a [sim] table of its own.
        let scenario = if sim_table.is_empty() {
            file.to_path_buf()
        } else {
            let f = at.work.join(format!("{name}-{key}.toml"));
            std::fs::write(&f, format!("{base}\n[sim]\n{sim_table}"))?;
            f
        };
        let dir = at.work.join(format!("{name}-{key}"));
        let case = Case {
            scenario: &scenario,
            dir: &dir,
            name,
            seed,
            planner: "rrt-seed",
            backend: Some(backend),
        };
        let Some(Ran { code, summary: s }) = run_case(&at.bin, &case)? else {
            bail!("{name} {label}: no path for planner seed {seed}");
        };
        ok &= code == 0 || !sim_table.is_empty();
        table.push_str(&variant_row(label, &s));
        if key == "worn" {
            std::fs::copy(
                dir.join(format!("{name}.4-trajectory.png")),
                at.figures.join(format!("{name}-worn.4-trajectory.png")),
            )?;
        }
        if sim_table.is_empty() {
            copy_figures(&dir, &at.figures, name, backend)?;
        }
    }
    Ok((table, ok))
}

fn variant_row(label: &str, s: &Value) -> String {
    let f = |k: &str| metric(s, k);
    format!(
        "| diffbot, {label} | {:.3} m | {:.3} m | {:.4} m | {:.3} rad | {:.3} m | {:.4} m | {:.4} m/s | {} |\n",
        f("peak_position_error"),
        f("mean_position_error"),
        f("final_position_error"),
        f("final_heading_error"),
        f("min_clearance"),
        f("final_odometry_drift"),
        f("peak_slip_speed"),
        if s["reached"] == true && s["collided"] == false {
            "yes"
        } else {
            "**no**"
        }
    )
}

/// The PNG figures of a run into `docs/results/`: the planning ones once (from the
/// kinematic run), the tracking ones per backend.
fn copy_figures(dir: &Path, figures: &Path, name: &str, backend: &str) -> anyhow::Result<()> {
    for entry in std::fs::read_dir(dir)? {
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
    Ok(())
}

/// The summary figures of the sweep table, in its order.
const SWEEP_COLUMNS: [&str; 6] = [
    "peak_position_error",
    "mean_position_error",
    "final_position_error",
    "final_heading_error",
    "min_clearance",
    "final_odometry_drift",
];

/// Planner seeds 1..20 per backend: how the figures spread.
fn sweep_table(at: &Places, file: &Path, name: &str) -> anyhow::Result<String> {
    let mut table = String::from(
        "Over planner seeds 1–20 (seeds whose plan fails are left out):\n\n| backend | runs | reached without contact | peak error median (max) | mean error median | final error median | abs. final heading median | min clearance (min) | final odometry drift median (max) |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for backend in BACKENDS {
        let mut cols: [Vec<f64>; 6] = Default::default();
        let (mut runs, mut good) = (0, 0);
        for s in 1..=20u64 {
            let dir = at.work.join(format!("sweep/{name}-{backend}-{s}"));
            let case = Case {
                scenario: file,
                dir: &dir,
                name,
                seed: s,
                planner: "rrt-seed",
                backend: Some(backend),
            };
            let Some(Ran { code, summary: v }) = run_case(&at.bin, &case)? else {
                continue;
            };
            runs += 1;
            good += usize::from(code == 0);
            push_metrics(&mut cols, &v, SWEEP_COLUMNS);
        }
        let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
        let min = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::min);
        let [peak, mean, fin, head, clear, drift] = &mut cols;
        table.push_str(&format!(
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
    Ok(table)
}

fn figure_links(name: &str) -> String {
    let mut page = format!(
        "\n### Odometry drift with worn tyres (dynamic backend)\n\n![worn tyres](results/{name}-worn.4-trajectory.png)\n"
    );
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
    page
}

/// The controllers' table (issue 5) and, per scenario, every controller's position error
/// in one figure (planner seed 2, kinematic backend).
fn controllers_section(at: &Places) -> anyhow::Result<String> {
    let mut page = String::from(
        "## Controllers\n\n`cargo xtask controllers`: seeds 1–20 of both seed scenarios on both backends. \
        Errors are against the time-indexed reference on the true pose; the controller sees odometry. \
        Every row but the first plans with `rrt` and its velocity profile.\n\n",
    );
    page.push_str(&controllers(&["--seeds".into(), "1..20".into()])?);
    page.push('\n');
    for (name, file) in scenarios("seed-")? {
        let cwork = root().join("out/controllers");
        let mut args = vec!["compare".to_string(), file.display().to_string()];
        for (k, (label, _, _)) in CONTROLLERS.iter().enumerate() {
            let track = cwork.join(format!("{name}-kinematic-{k}-2/{name}.track.csv"));
            if track.exists() {
                args.push(format!("{label}={}", track.display()));
            }
        }
        args.extend(["--out".into(), at.figures.display().to_string()]);
        let r = step(
            &at.bin,
            &args.iter().map(String::as_str).collect::<Vec<_>>(),
        )?;
        if r.code != 0 {
            bail!("compare: {}", r.stderr);
        }
        let _ = std::fs::remove_file(at.figures.join(format!("{name}.10-controllers.svg")));
        page.push_str(&format!("![{name}: position error by controller, planner seed 2, kinematic backend](results/{name}.10-controllers.png)\n"));
    }
    page.push('\n');
    Ok(page)
}

/// The planner benchmark (issue 4): its table and every planner's path.
fn planners_section(at: &Places) -> anyhow::Result<String> {
    let bench_dir = at.work.join("bench");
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
    let r = step(
        &at.bin,
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    )?;
    if r.code != 0 {
        bail!("bench: {}", r.stderr);
    }
    let mut page = String::from(
        "## Planners\n\n`diffbot bench scenarios/seed-1.toml scenarios/seed-2.toml --seeds 1..100` \
        (release build, 2 worker threads on this 2-core machine; times are wall clock and vary between runs, \
        so only the ratios in one run mean much). The gap is the path length over the lower bound, the \
        shortest path of a point through C_free (visibility graph over inscribed C-obstacles).\n\n",
    );
    let md = std::fs::read_to_string(bench_dir.join("bench.md"))?;
    page.push_str(md.trim_start_matches("# diffbot bench\n\n"));
    page.push('\n');
    for (name, _) in scenarios("seed-")? {
        let fig = format!("bench-{name}.9-planners.png");
        std::fs::copy(bench_dir.join(&fig), at.figures.join(&fig))?;
        page.push_str(&format!(
            "![{name}: every planner's path, seed 1](results/{fig})\n"
        ));
    }
    Ok(page)
}
