//! What every subcommand shares: finding the workspace and the built binary, running
//! `diffbot` over files, and reading back what it wrote.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};
use serde_json::Value;

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

/// Builds the release binary and returns its path, as cargo reports it: wherever
/// `CARGO_TARGET_DIR` or a config puts the target folder.
pub fn diffbot() -> anyhow::Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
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
            "--message-format=json-render-diagnostics",
        ])
        .stderr(std::process::Stdio::inherit())
        .output()
        .context("running cargo build")?;
    if !out.status.success() {
        bail!("building diffbot failed");
    }
    executable(&String::from_utf8_lossy(&out.stdout), "diffbot")
        .context("cargo built diffbot but did not say where")
}

/// The executable of binary `name` among cargo's JSON build messages.
fn executable(messages: &str, name: &str) -> Option<PathBuf> {
    messages
        .lines()
        .filter_map(|line| serde_json::from_str::<Value>(line).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == name)
        .find_map(|m| m["executable"].as_str().map(PathBuf::from))
}

pub fn scenarios(prefix: &str) -> anyhow::Result<Vec<(String, PathBuf)>> {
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

pub struct Step {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

pub fn step(bin: &Path, args: &[&str]) -> anyhow::Result<Step> {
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

pub fn arg_value(args: &[String], flag: &str) -> Option<String> {
    args.iter()
        .position(|a| a == flag)
        .and_then(|i| args.get(i + 1))
        .cloned()
}

pub fn range(text: &str) -> anyhow::Result<std::ops::RangeInclusive<u64>> {
    let (a, b) = text
        .split_once("..")
        .with_context(|| format!("{text}: expected A..B"))?;
    Ok(a.parse()?..=b.parse()?)
}

/// How many further seeds `demo` and `report` try when the report's planner exhausts its
/// budget (the default planner, `rrt`, does not; the report's does at 9 % of seeds). The
/// planner is incomplete at 10 000 iterations (about 9 % of seeds find nothing, see
/// `cargo xtask stats`); restarting with the next seed is what its users do by hand.
pub const DEMO_RESTARTS: u64 = 5;

pub fn plan_one(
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
    let summary = dir.join(format!("{name}.plan.json"));
    args.extend(["--tree".into(), tree.display().to_string()]);
    args.extend(["--report".into(), summary.display().to_string()]);
    if let Some(s) = seed {
        args.extend(["--seed".into(), s.to_string()]);
    }
    if let Some(p) = planner {
        args.extend(["--planner".into(), p.to_string()]);
    }
    step(bin, &args.iter().map(String::as_str).collect::<Vec<_>>())
}

pub fn track_one(bin: &Path, scenario: &Path, dir: &Path, name: &str) -> anyhow::Result<Step> {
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

pub fn median(v: &mut [f64]) -> f64 {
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

pub const BACKENDS: [&str; 2] = ["kinematic", "dynamic"];

/// One `diffbot run`: `scenario` (called `name`) into `dir` with a seed, a planner and,
/// unless the scenario's own, a simulator backend.
pub struct Case<'a> {
    pub scenario: &'a Path,
    pub dir: &'a Path,
    pub name: &'a str,
    pub seed: u64,
    pub planner: &'a str,
    pub backend: Option<&'a str>,
}

/// A run that planned: its exit code and the track summary it wrote.
pub struct Ran {
    pub code: i32,
    pub summary: Value,
}

/// Runs `case`: `None` when the planner found no path. Bad input (exit 2) is an error.
pub fn run_case(bin: &Path, case: &Case<'_>) -> anyhow::Result<Option<Ran>> {
    let (name, planner) = (case.name, case.planner);
    let (scenario, dir, seed) = (
        case.scenario.display().to_string(),
        case.dir.display().to_string(),
        case.seed.to_string(),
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
    if let Some(b) = case.backend {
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
    Ok(Some(Ran {
        code: r.code,
        summary: summary_of(out, name)?,
    }))
}

/// The track summary `diffbot` wrote in `dir`.
pub fn summary_of(dir: &Path, name: &str) -> anyhow::Result<Value> {
    json(&dir.join(format!("{name}.summary.json")))
}

/// A JSON file diffbot wrote.
pub fn json(file: &Path) -> anyhow::Result<Value> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not JSON", file.display()))
}

/// A summary figure by name; the final heading error by its size, as the tables compare.
pub fn metric(v: &Value, key: &str) -> f64 {
    let x = v[key].as_f64().unwrap_or(f64::NAN);
    if key == "final_heading_error" {
        x.abs()
    } else {
        x
    }
}

/// Appends the figures `keys` of the summary `v` to their columns.
pub fn push_metrics<const N: usize>(columns: &mut [Vec<f64>; N], v: &Value, keys: [&str; N]) {
    for (c, k) in columns.iter_mut().zip(keys) {
        c.push(metric(v, k));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_binary_is_where_cargo_says() {
        let messages = concat!(
            r#"{"reason":"compiler-artifact","target":{"name":"model"},"executable":null}"#,
            "\n",
            r#"{"reason":"compiler-artifact","target":{"name":"diffbot"},"executable":"/cache/t/release/diffbot"}"#,
            "\n",
            r#"{"reason":"build-finished","success":true}"#,
        );
        assert_eq!(
            executable(messages, "diffbot"),
            Some(PathBuf::from("/cache/t/release/diffbot"))
        );
        assert_eq!(executable(messages, "other"), None);
    }
}
