//! The results page's map section: `diffbot run` on every scenario in `scenarios/maps/`
//! on both backends, and `diffbot bench --pairs 100` on each map (Nav2's planner
//! benchmark protocol).

use std::path::{Path, PathBuf};

use anyhow::bail;

use crate::run::{BACKENDS, Case, Ran, metric, root, run_case, step};

/// The map scenarios, by name.
pub fn map_scenarios() -> anyhow::Result<Vec<(String, PathBuf)>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(root().join("scenarios/maps"))? {
        let p = entry?.path();
        if p.extension().is_some_and(|e| e == "toml") {
            let stem = p
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            out.push((stem, p));
        }
    }
    out.sort();
    Ok(out)
}

/// The section: one row per map and backend, the trajectory figures, the bench table.
pub fn maps_section(bin: &Path, work: &Path, figures: &Path) -> anyhow::Result<String> {
    let mut page = String::from(
        "## Maps\n\nThe shared ROS maps (`maps/`, see its README) as scenarios \
         (`scenarios/maps/`), each planned with the default planner (rrt) and tracked with \
         Kanayama's controller on both backends. Clearance is the footprint's, to the \
         nearest occupied or unknown cell *square*.\n\n\
         | map | backend | reached | path | duration | peak error | min clearance |\n\
         |---|---|---|---|---|---|---|\n",
    );
    let mut shown = Vec::new();
    for (name, file) in map_scenarios()? {
        for backend in BACKENDS {
            let dir = work.join(format!("maps/{name}-{backend}"));
            let case = Case {
                scenario: &file,
                dir: &dir,
                name: &name,
                seed: 1,
                planner: "rrt",
                backend: Some(backend),
            };
            let Some(Ran { summary: s, .. }) = run_case(bin, &case)? else {
                bail!("{name}: no path");
            };
            let plan = crate::run::json(&dir.join(format!("{name}.plan.json")))?;
            page.push_str(&format!(
                "| {name} | {backend} | {} | {:.2} m | {:.1} s | {:.3} m | {:.3} m |\n",
                if s["reached"] == true && s["collided"] == false {
                    "yes"
                } else {
                    "**no**"
                },
                metric(&plan, "path_length"),
                metric(&s, "duration"),
                metric(&s, "peak_position_error"),
                metric(&s, "min_clearance"),
            ));
            if backend == "kinematic" {
                for fig in ["2-tree", "4-trajectory"] {
                    let f = format!("{name}.{fig}.png");
                    std::fs::copy(dir.join(&f), figures.join(format!("map-{f}")))?;
                    shown.push(format!("![{name}: {fig}](results/map-{f})"));
                }
            }
        }
    }
    page.push('\n');
    page.push_str(&shown.join("\n"));
    page.push_str("\n\n");
    page.push_str(&bench_section(bin, work)?);
    Ok(page)
}

/// `diffbot bench MAP --pairs 100` per map: the tables one after another.
fn bench_section(bin: &Path, work: &Path) -> anyhow::Result<String> {
    let mut page = String::from(
        "### Map benchmark (Nav2's planner-benchmark protocol)\n\n\
         `diffbot bench scenarios/maps/NAME.toml --pairs 100`: 100 start/goal pairs per map, \
         drawn as Nav2's `tools/planner_benchmarking/metrics.py` draws them (free cells at \
         least 3 m apart, 100-cell side buffer, random headings), one seed each, release \
         build, 2 worker threads. The gap is the path length over the pair's lower bound \
         (the larger of the visibility bound over shapes and the 16-connected grid bound \
         through the map's cells). Times are wall clock on this shared 2-core machine.\n\n",
    );
    for (name, file) in map_scenarios()? {
        let out = work.join(format!("bench-{name}"));
        let (file, out_s) = (file.display().to_string(), out.display().to_string());
        let r = step(bin, &["bench", &file, "--pairs", "100", "--out", &out_s])?;
        if r.code != 0 {
            bail!("bench {name}: {}", r.stderr);
        }
        let md = std::fs::read_to_string(out.join("bench.md"))?;
        page.push_str(&format!("#### {name}\n\n"));
        page.push_str(md.trim_start_matches("# diffbot bench\n\n"));
        page.push('\n');
    }
    Ok(page)
}
