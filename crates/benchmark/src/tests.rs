use super::*;
use crate::stats::quantile;

#[test]
fn seeds_and_quantiles() {
    assert_eq!(parse_seeds("1..100"), Ok(1..=100));
    assert_eq!(parse_seeds("1..=3"), Ok(1..=3));
    assert_eq!(parse_seeds("7"), Ok(7..=7));
    assert!(parse_seeds("5..1").is_err());
    assert!(parse_seeds("a..b").is_err());
    assert!(parse_seeds("0..18446744073709551615").is_err());
    let v: Vec<f64> = (1..=100).map(f64::from).collect();
    assert_eq!(quantile(&v, 0.5), 50.0);
    assert_eq!(quantile(&v, 0.95), 95.0);
}

/// A small open room with one box between start and goal, written in a tempdir.
fn room(dir: &tempfile::TempDir, file: &str, name: &str) -> PathBuf {
    let f = dir.path().join(file);
    let text = format!(
        "name = \"{name}\"\n[room]\nwidth = 4.0\nheight = 3.0\n[start]\nx = 0.5\ny = 1.5\n[goal]\nx = 3.5\ny = 1.5\n[[obstacles]]\nkind = \"box\"\ncenter = [2.0, 1.5]\nsize = [0.4, 1.0]\n"
    );
    std::fs::write(&f, text).unwrap();
    f
}

fn options(scenarios: Vec<PathBuf>) -> Options {
    Options {
        scenarios,
        planners: vec![Algorithm::Lattice, Algorithm::Rrt],
        seeds: Some(1..=2),
        version: "test".into(),
        ..Options::default()
    }
}

#[test]
fn requests_are_refused_in_order_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (room(&dir, "a.toml", "r 1"), room(&dir, "b.toml", "r/1"));
    let refused = |o: Options| Benchmark::prepare(&o).unwrap_err().to_string();
    let mut o = options(vec![a.clone(), b.clone()]);
    o.budget_ms = f64::NAN;
    o.planners = vec![Algorithm::Rrt, Algorithm::Rrt];
    assert!(refused(o.clone()).starts_with("--budget-ms must lie in"));
    o.budget_ms = DEFAULT_BUDGET_MS;
    assert_eq!(refused(o.clone()), "--planners names rrt twice");
    o.planners = vec![Algorithm::Rrt];
    assert_eq!(
        refused(o.clone()),
        "two scenarios would write bench-r_1.log (r 1 and r/1); give them different names"
    );
    o.scenarios = vec![a];
    o.jobs = Some(0);
    assert_eq!(refused(o.clone()), "--jobs must lie in 1..=256, got 0");
    o.pairs = Some(0);
    assert_eq!(refused(o), "--pairs must lie in 1..=100000, got 0");
}

#[test]
fn a_run_returns_every_file_it_names() {
    let dir = tempfile::tempdir().unwrap();
    let bench = Benchmark::prepare(&options(vec![room(&dir, "a.toml", "tiny room")])).unwrap();
    assert_eq!(
        bench.file_names(),
        ["bench-runs.csv", "bench.md", "bench-tiny_room.log"]
    );
    let report = bench.run(&()).unwrap();
    let names: Vec<&str> = report.files.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, bench.file_names());
    let csv = std::str::from_utf8(&report.files[0].1).unwrap();
    // A header, then 2 planners × 2 seeds.
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.lines().skip(1).all(|l| l.starts_with("tiny room,")));
    assert!(report.summary().starts_with("# diffbot bench\n"));
    let log = std::str::from_utf8(&report.files[2].1).unwrap();
    assert!(
        log.starts_with("diffbot version test\nExperiment tiny_room\n"),
        "{log}"
    );
    assert!(log.contains("\n2 runs per planner\n"), "{log}");
    let [figure] = report.figures.as_slice() else {
        panic!("one figure per scenario")
    };
    assert_eq!(figure.stem, "bench-tiny_room");
    assert_eq!(
        figure.paths.len(),
        2,
        "both planners find a path in an open room"
    );
}

/// Counts what a benchmark tells its progress.
#[derive(Default)]
struct Counter {
    started: std::sync::atomic::AtomicU64,
    advanced: std::sync::atomic::AtomicU64,
    finished: std::sync::atomic::AtomicBool,
}

impl Progress for Counter {
    fn start(&self, runs: u64) {
        self.started
            .store(runs, std::sync::atomic::Ordering::Relaxed);
    }
    fn advance(&self) {
        self.advanced
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    fn finish(&self) {
        self.finished
            .store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

#[test]
fn progress_counts_every_timed_run() {
    let dir = tempfile::tempdir().unwrap();
    let bench = Benchmark::prepare(&options(vec![room(&dir, "a.toml", "p")])).unwrap();
    let counter = Counter::default();
    bench.run(&counter).unwrap();
    let load = |a: &std::sync::atomic::AtomicU64| a.load(std::sync::atomic::Ordering::Relaxed);
    assert_eq!((load(&counter.started), load(&counter.advanced)), (4, 4));
    assert!(counter.finished.load(std::sync::atomic::Ordering::Relaxed));
}
