//! The soak in shards: `cargo xtask soak N --shard I/N'` runs the scenarios `i` with
//! `i mod N' == I − 1` (every planner each) and writes `out/soak/soak-shard-I-of-N'.json`;
//! `cargo xtask soak-merge FILES...` checks that the files are the N' shards of one soak
//! (same N, seed and time limit, each shard once, every scenario and planner once) and
//! writes `out/soak/soak.md`, the unsharded report. The Python package's
//! `diffbot.sweep.soak` runs the shards as Ray tasks.

use std::path::PathBuf;

use anyhow::{Context as _, bail};
use serde_json::{Value, json};

use crate::run::root;
use crate::soak::{Case, PLANNERS, clean, soak_report};

const FORMAT: &str = "diffbot-soak-shard";

/// `I/N` (1 ≤ I ≤ N).
pub fn parse_shard(text: &str) -> anyhow::Result<(u64, u64)> {
    let (i, n) = text
        .split_once('/')
        .with_context(|| format!("--shard {text}: expected I/N"))?;
    let (i, n): (u64, u64) = (i.parse()?, n.parse()?);
    if n == 0 || i == 0 || i > n {
        bail!("--shard {text}: the shard must lie in 1..=N");
    }
    Ok((i, n))
}

/// A shard's file: what defines the soak, and its runs.
pub fn shard_json(
    cases: &[Case],
    n: u64,
    seed: u64,
    limit: &str,
    (index, count): (u64, u64),
    seconds: f64,
) -> String {
    let runs: Vec<Value> = cases
        .iter()
        .map(|c| {
            json!({
                "scenario": c.scenario.strip_prefix(root()).unwrap_or(&c.scenario),
                "planner": c.planner,
                "backend": c.backend,
                "code": c.code,
                "seconds": c.seconds,
                "panicked": c.panicked,
                "timed_out": c.timed_out,
                "collided": c.collided,
                "fault": c.fault,
                "tracked": c.tracked,
                "checker": c.checker,
            })
        })
        .collect();
    let file = json!({
        "format": FORMAT,
        "n": n,
        "seed": seed,
        "time_limit": limit,
        "shard": [index, count],
        "seconds": seconds,
        "runs": runs,
    });
    serde_json::to_string_pretty(&file).expect("JSON in memory")
}

/// The soak's scenario count as a shard file records it.
fn defined_n(v: &Value) -> anyhow::Result<u64> {
    v["n"].as_u64().context("n")
}

/// The index k of a run's scenario file, `soak-k.toml`.
fn scenario_index(c: &Case) -> Option<u64> {
    let stem = c.scenario.file_stem()?.to_str()?;
    stem.strip_prefix("soak-")?.parse().ok()
}

/// One run back from a shard file.
fn case(v: &Value) -> Option<Case> {
    let name = |key: &str, known: &[&'static str]| {
        let text = v[key].as_str()?;
        known.iter().copied().find(|k| *k == text)
    };
    Some(Case {
        scenario: root().join(v["scenario"].as_str()?),
        planner: name("planner", &PLANNERS)?,
        backend: name("backend", &["kinematic", "dynamic"])?,
        code: i32::try_from(v["code"].as_i64()?).ok()?,
        seconds: v["seconds"].as_f64()?,
        panicked: v["panicked"].as_bool()?,
        timed_out: v["timed_out"].as_bool()?,
        collided: v["collided"].as_bool()?,
        fault: v["fault"].as_bool()?,
        tracked: v["tracked"].as_bool()?,
        checker: v["checker"].as_str().map(str::to_string),
    })
}

/// What the shard files held: the soak's scenario count and shard count, the shards
/// given, their runs and their shard time.
struct Shards {
    n: u64,
    count: u64,
    seen: Vec<u64>,
    cases: Vec<Case>,
    seconds: f64,
}

/// Reads the shard files, checking that they are shards of one soak, each once, each
/// run its shard's.
fn read(files: &[PathBuf]) -> anyhow::Result<Shards> {
    let mut head: Option<Value> = None;
    let mut all = Shards {
        n: 0,
        count: 0,
        seen: Vec::new(),
        cases: Vec::new(),
        seconds: 0.0,
    };
    for f in files {
        let text = std::fs::read_to_string(f).with_context(|| format!("{}", f.display()))?;
        let v: Value =
            serde_json::from_str(&text).with_context(|| format!("{}: not JSON", f.display()))?;
        if v["format"] != FORMAT {
            bail!("{}: not a soak shard", f.display());
        }
        let defined = json!([v["n"], v["seed"], v["time_limit"], v["shard"][1]]);
        match &head {
            None => head = Some(defined),
            Some(d) if *d != defined => bail!("{}: a shard of another soak", f.display()),
            Some(_) => {}
        }
        let (n, count) = (defined_n(&v)?, v["shard"][1].as_u64().context("shard")?);
        let index = v["shard"][0].as_u64().context("shard")?;
        if !(1..=count).contains(&index) || all.seen.contains(&index) {
            bail!(
                "{}: shard {index}/{count} is no shard, or given twice",
                f.display()
            );
        }
        all.seen.push(index);
        (all.n, all.count) = (n, count);
        all.seconds += v["seconds"].as_f64().unwrap_or(0.0);
        for run in v["runs"].as_array().context("runs")? {
            let c = case(run).with_context(|| format!("{}: a run is unreadable", f.display()))?;
            // Scenario k is shard k mod N + 1's, and k < n.
            if scenario_index(&c).is_none_or(|k| k >= n || k % count != index - 1) {
                let what = c.scenario.display();
                bail!("{}: {what} is not shard {index}/{count}'s", f.display());
            }
            all.cases.push(c);
        }
    }
    Ok(all)
}

/// `cargo xtask soak-merge [--partial] FILES...`: with `--partial`, some of the shards,
/// reported as what ran (a soak too long for the time at hand, sampled evenly).
pub fn merge(args: &[String]) -> anyhow::Result<bool> {
    let partial = args.iter().any(|a| a == "--partial");
    let files: Vec<PathBuf> = args[1..]
        .iter()
        .filter(|a| *a != "--partial")
        .map(PathBuf::from)
        .collect();
    if files.is_empty() {
        bail!("usage: cargo xtask soak-merge [--partial] out/soak/soak-shard-*.json");
    }
    let Shards {
        n,
        count,
        mut seen,
        cases,
        seconds,
    } = read(&files)?;
    if seen.len() as u64 != count && !partial {
        let given = seen.len();
        bail!("{given} of {count} shards given (--partial reports them anyway)");
    }
    // The scenarios the given shards own, each with every planner once.
    let owned = (0..n).filter(|i| seen.contains(&(i % count + 1))).count() as u64;
    let mut keys: Vec<(String, &str)> = cases
        .iter()
        .map(|c| (c.scenario.display().to_string(), c.planner))
        .collect();
    keys.sort();
    keys.dedup();
    if keys.len() != cases.len() || cases.len() as u64 != owned * PLANNERS.len() as u64 {
        let (runs, per) = (cases.len(), PLANNERS.len());
        bail!("the shards hold {runs} runs, not each of their {owned} scenarios' {per} runs once");
    }
    seen.sort_unstable();
    let which = if seen.len() as u64 == count {
        format!("in {count} shards")
    } else {
        let list: Vec<String> = seen.iter().map(u64::to_string).collect();
        let list = list.join(", ");
        format!("shards {list} of {count} only: {owned} of the {n} scenarios")
    };
    let report = soak_report(&cases, owned, seconds).replacen(
        " s (every planner;",
        &format!(" s of shard time, {which} (every planner;"),
        1,
    );
    print!("{report}");
    std::fs::write(root().join("out/soak/soak.md"), &report)?;
    Ok(clean(&cases))
}
