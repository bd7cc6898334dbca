//! `cargo xtask controllers [--seeds A..B]`: every controller on both seed scenarios and
//! both backends, one table side by side.

use crate::run::{
    BACKENDS, Case, Ran, arg_value, diffbot, median, push_metrics, range, root, run_case, scenarios,
};

/// The summary figures of the table, in its order.
const COLUMNS: [&str; 7] = [
    "peak_position_error",
    "mean_position_error",
    "final_position_error",
    "final_heading_error",
    "omega_variation_per_metre",
    "min_clearance",
    "peak_odometry_drift",
];

/// Controllers compared (issue 5): (label, planner, `[controller]` table).
pub const CONTROLLERS: [(&str, &str, &str); 5] = [
    (
        "report profile (rrt-seed, report's controller)",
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
pub fn controllers(args: &[String]) -> anyhow::Result<String> {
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
                    let case = Case {
                        scenario: &scenario,
                        dir: &dir,
                        name: &name,
                        seed,
                        planner,
                        backend: Some(backend),
                    };
                    let Some(Ran { code, summary: v }) = run_case(&bin, &case)? else {
                        continue; // no path for this seed
                    };
                    runs += 1;
                    good += usize::from(code == 0);
                    push_metrics(&mut cols, &v, COLUMNS);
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
