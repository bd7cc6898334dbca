//! `cargo xtask soak N [--seed S] [--jobs J] [--time-limit T]`: N random scenarios (rooms
//! 2–60 m, 0–80 obstacles of every kind, random headings), each run with every planner,
//! on the kinematic and the dynamic backend in turn; reports panics, timeouts, collisions,
//! conformance-checker failures (when `DIFFBOT_CONFORMANCE_PYTHON` names a Python with its
//! packages) and the slowest cases. The scenarios are in `out/soak/`, so any case can be
//! rerun by hand. Same N and seed, same scenarios.

use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::run::{arg_value, diffbot, root, step, summary_of};

pub(crate) const PLANNERS: [&str; 4] = ["rrt-seed", "rrt", "rrt-star", "lattice"];

/// One random scenario as TOML: a room, start and goal clear of everything, obstacles.
pub fn scenario(index: u64, rng: &mut ChaCha8Rng) -> String {
    let w = rng.random_range(2.0..60.0f64);
    let h = rng.random_range(2.0..60.0f64);
    let clear = 0.6; // start and goal keep this from walls and obstacles
    let at = |rng: &mut ChaCha8Rng| {
        [
            rng.random_range(clear..(w - clear).max(clear + 1e-3)),
            rng.random_range(clear..(h - clear).max(clear + 1e-3)),
        ]
    };
    let start = at(rng);
    let mut goal = at(rng);
    for _ in 0..20 {
        if (goal[0] - start[0]).hypot(goal[1] - start[1]) > 0.5 * w.min(h) {
            break;
        }
        goal = at(rng);
    }
    let mut text = format!(
        "name = \"soak-{index}\"\n[room]\nwidth = {w}\nheight = {h}\n[start]\nx = {}\ny = {}\ntheta = {}\n[goal]\nx = {}\ny = {}\ntheta = {}\n",
        start[0],
        start[1],
        rng.random_range(-PI..PI),
        goal[0],
        goal[1],
        rng.random_range(-PI..PI),
    );
    let n = rng.random_range(0..=80usize);
    let scale = 0.08 * w.min(h).max(2.0);
    for _ in 0..n {
        let c = at(rng);
        let size = rng.random_range(0.05..scale.max(0.06));
        // Keep start and goal clear: an obstacle near either is left out.
        let near = |p: [f64; 2]| (p[0] - c[0]).hypot(p[1] - c[1]) < size * 1.5 + clear;
        if near(start) || near(goal) {
            continue;
        }
        obstacle(&mut text, rng, c, size);
    }
    text
}

fn obstacle(text: &mut String, rng: &mut ChaCha8Rng, c: [f64; 2], size: f64) {
    match rng.random_range(0..3) {
        0 => {
            let _ = write!(
                text,
                "[[obstacles]]\nkind = \"cylinder\"\ncenter = [{}, {}]\nradius = {size}\n",
                c[0], c[1]
            );
        }
        1 => {
            let _ = write!(
                text,
                "[[obstacles]]\nkind = \"box\"\ncenter = [{}, {}]\nsize = [{}, {}]\nyaw = {}\n",
                c[0],
                c[1],
                2.0 * size,
                size * rng.random_range(0.2..1.0f64),
                rng.random_range(-PI..PI)
            );
        }
        _ => {
            // A convex polygon: points on a circle at increasing angles.
            let k = rng.random_range(3..8usize);
            let mut angles: Vec<f64> = (0..k).map(|_| rng.random_range(0.0..TAU)).collect();
            angles.sort_by(f64::total_cmp);
            angles.dedup_by(|a, b| (*a - *b).abs() < 0.05);
            if angles.len() < 3 {
                angles = vec![0.0, 2.1, 4.2];
            }
            let vs: Vec<String> = angles
                .iter()
                .map(|a| format!("[{}, {}]", c[0] + size * a.cos(), c[1] + size * a.sin()))
                .collect();
            let _ = write!(
                text,
                "[[obstacles]]\nkind = \"polygon\"\nvertices = [{}]\n",
                vs.join(", ")
            );
        }
    }
}

/// One run's outcome.
#[derive(Debug, Clone)]
pub(crate) struct Case {
    pub scenario: PathBuf,
    pub planner: &'static str,
    pub backend: &'static str,
    pub code: i32,
    pub seconds: f64,
    pub panicked: bool,
    pub timed_out: bool,
    pub collided: bool,
    pub fault: bool,
    /// A track summary was written (the planner found a path).
    pub tracked: bool,
    pub checker: Option<String>,
}

fn run_case(
    bin: &Path,
    file: &Path,
    planner: &'static str,
    backend: &'static str,
    limit: &str,
) -> Case {
    let dir = file.with_extension("").join(format!("{planner}-{backend}"));
    let (file_arg, dir_arg) = (file.display().to_string(), dir.display().to_string());
    let args = [
        "run",
        &file_arg,
        "--out",
        &dir_arg,
        "--planner",
        planner,
        "--sim",
        backend,
        "--time-limit",
        limit,
    ];
    let started = Instant::now();
    let (code, stderr) = match step(bin, &args) {
        Ok(r) => (r.code, r.stderr),
        Err(e) => (-1, e.to_string()),
    };
    let seconds = started.elapsed().as_secs_f64();
    let stem = file
        .file_stem()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let summary = summary_of(&dir, &stem).ok();
    let flag = |k: &str| summary.as_ref().is_some_and(|s| s[k] == true);
    let checker = (code == 0 || code == 1)
        .then(|| check(file, &dir, &stem))
        .flatten();
    Case {
        scenario: file.to_path_buf(),
        planner,
        backend,
        code,
        seconds,
        panicked: stderr.contains("panicked") || !(0..=2).contains(&code),
        timed_out: stderr.contains("time limit"),
        collided: flag("collided"),
        fault: summary.as_ref().is_some_and(|s| s["fault"].is_string()),
        tracked: summary.is_some(),
        checker,
    }
}

/// The conformance checker's failures on a run's files, if it is available and failed.
fn check(scenario: &Path, dir: &Path, stem: &str) -> Option<String> {
    let python = std::env::var_os("DIFFBOT_CONFORMANCE_PYTHON")?;
    let at = |ext: &str| dir.join(format!("{stem}.{ext}"));
    if !at("summary.json").exists() {
        return None;
    }
    let out = std::process::Command::new(python)
        .arg(root().join("../shared/conformance/validate.py"))
        .arg(scenario)
        .args(["--path".as_ref(), at("path.csv").as_os_str()])
        .args(["--track".as_ref(), at("track.csv").as_os_str()])
        .args(["--summary".as_ref(), at("summary.json").as_os_str()])
        .output()
        .ok()?;
    (out.status.code() == Some(1)).then(|| {
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_default();
        v["failures"].to_string()
    })
}

/// `cargo xtask soak N [--shard I/N]`.
pub fn soak(args: &[String]) -> anyhow::Result<bool> {
    let n: u64 = args.get(1).map_or(Ok(100), |s| s.parse())?;
    let seed: u64 = arg_value(args, "--seed").map_or(Ok(1), |s| s.parse())?;
    let jobs: usize = arg_value(args, "--jobs").map_or(Ok(2), |s| s.parse())?;
    let limit = arg_value(args, "--time-limit").unwrap_or_else(|| "10".into());
    let shard = arg_value(args, "--shard")
        .map(|s| crate::soak_shards::parse_shard(&s))
        .transpose()?;
    let bin = diffbot()?;
    let work = root().join("out/soak");
    std::fs::create_dir_all(&work)?;
    // Every scenario is drawn (one stream), so shard I's are the unsharded run's.
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut files = Vec::new();
    let owned = |i: u64| shard.is_none_or(|(index, count)| i % count == index - 1);
    for i in 0..n {
        let text = scenario(i, &mut rng);
        let file = work.join(format!("soak-{i}.toml"));
        if owned(i) {
            std::fs::write(&file, text)?;
        }
        files.push(file);
    }
    let work_list: Vec<(usize, &'static str)> = (0..files.len())
        .filter(|&i| owned(i as u64))
        .flat_map(|i| PLANNERS.iter().map(move |p| (i, *p)))
        .collect();
    let started = Instant::now();
    let cases = run_all(&bin, &files, &work_list, jobs, &limit);
    let seconds = started.elapsed().as_secs_f64();
    if let Some((index, count)) = shard {
        let file = work.join(format!("soak-shard-{index}-of-{count}.json"));
        let text = crate::soak_shards::shard_json(&cases, n, seed, &limit, (index, count), seconds);
        std::fs::write(&file, text)?;
        println!(
            "soak shard {index}/{count}: {} runs in {seconds:.0} s -> {}",
            cases.len(),
            shown(&file)
        );
    } else {
        let report = soak_report(&cases, n, seconds);
        print!("{report}");
        std::fs::write(work.join("soak.md"), &report)?;
    }
    Ok(clean(&cases))
}

/// No panic, no collision, no checker failure.
pub(crate) fn clean(cases: &[Case]) -> bool {
    cases
        .iter()
        .all(|c| !c.panicked && !c.collided && c.checker.is_none())
}

/// Runs `work_list` (scenario index, planner) on `jobs` threads.
fn run_all(
    bin: &Path,
    files: &[PathBuf],
    work_list: &[(usize, &'static str)],
    jobs: usize,
    limit: &str,
) -> Vec<Case> {
    let next = Mutex::new(0usize);
    let cases = Mutex::new(Vec::with_capacity(work_list.len()));
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                loop {
                    let k = {
                        let mut g = next.lock().expect("no panic holds it");
                        let k = *g;
                        *g += 1;
                        k
                    };
                    let Some(&(i, planner)) = work_list.get(k) else {
                        break;
                    };
                    let backend = if i % 2 == 0 { "kinematic" } else { "dynamic" };
                    let case = run_case(bin, &files[i], planner, backend, limit);
                    cases.lock().expect("no panic holds it").push(case);
                }
            });
        }
    });
    cases.into_inner().expect("threads joined")
}

/// A scenario's file as the report shows it: relative to the repository.
pub(crate) fn shown(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

pub(crate) fn soak_report(cases: &[Case], n: u64, seconds: f64) -> String {
    let mut out = format!(
        "# diffbot soak\n\n{n} scenarios, {} runs in {seconds:.0} s (every planner; even scenarios on the kinematic backend, odd on the dynamic one)\n\n| planner | runs | reached (exit 0) | no path (exit 1) | not reached (exit 1) | bad input (exit 2) | timeouts | watchdog stops | collisions | panics | checker failures |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
        cases.len()
    );
    for p in PLANNERS {
        let these: Vec<&Case> = cases.iter().filter(|c| c.planner == p).collect();
        let count = |f: &dyn Fn(&Case) -> bool| these.iter().filter(|c| f(c)).count();
        let _ = writeln!(
            out,
            "| {p} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            these.len(),
            count(&|c| c.code == 0),
            count(&|c| c.code == 1 && !c.tracked),
            count(&|c| c.code == 1 && c.tracked),
            count(&|c| c.code == 2),
            count(&|c| c.timed_out),
            count(&|c| c.fault),
            count(&|c| c.collided),
            count(&|c| c.panicked),
            count(&|c| c.checker.is_some()),
        );
    }
    let mut problems: Vec<&Case> = cases
        .iter()
        .filter(|c| c.panicked || c.collided || c.checker.is_some() || c.code == 2)
        .collect();
    problems.truncate(50);
    if !problems.is_empty() {
        out.push_str("\n## Cases to look at\n\n");
        for c in problems {
            let _ = writeln!(
                out,
                "- {} {} {}: exit {}{}{}{}",
                shown(&c.scenario),
                c.planner,
                c.backend,
                c.code,
                if c.panicked { ", PANIC" } else { "" },
                if c.collided { ", COLLIDED" } else { "" },
                c.checker
                    .as_deref()
                    .map(|f| format!(", checker: {f}"))
                    .unwrap_or_default()
            );
        }
    }
    let mut slow: Vec<&Case> = cases.iter().collect();
    slow.sort_by(|a, b| b.seconds.total_cmp(&a.seconds));
    out.push_str("\n## Slowest runs\n\n");
    for c in slow.iter().take(10) {
        let _ = writeln!(
            out,
            "- {:.2} s: {} {} {} (exit {})",
            c.seconds,
            shown(&c.scenario),
            c.planner,
            c.backend,
            c.code
        );
    }
    out
}
