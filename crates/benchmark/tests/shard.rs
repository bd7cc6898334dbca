//! A sharded benchmark merges into the unsharded one's files, bar the wall times; shard
//! files that do not belong together are refused, naming the file.

use std::path::{Path, PathBuf};

use benchmark::{Benchmark, Options, Shard};
use planning::Algorithm;

/// A room with a box between start and goal, and the same on a pair-drawn map-free room.
fn rooms(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for (name, gap) in [("a", 0.6), ("b", 1.1)] {
        let f = dir.join(format!("{name}.toml"));
        let text = format!(
            "name = \"{name}\"\n[room]\nwidth = 5.0\nheight = 3.0\n[start]\nx = 0.5\ny = 1.5\n[goal]\nx = 4.5\ny = 1.5\n[[obstacles]]\nkind = \"box\"\ncenter = [2.5, {gap}]\nsize = [0.4, 1.0]\n"
        );
        std::fs::write(&f, text).unwrap();
        files.push(f);
    }
    files
}

fn options(scenarios: Vec<PathBuf>) -> Options {
    Options {
        scenarios,
        // The deterministic planners: rrt-star's work depends on the wall-time budget.
        planners: vec![Algorithm::Rrt, Algorithm::Lattice, Algorithm::ReportRrt],
        seeds: Some(1..=5),
        jobs: Some(2),
        version: "test".into(),
        ..Options::default()
    }
}

/// The columns of a runs CSV that are not wall times.
fn timeless_csv(bytes: &[u8]) -> Vec<String> {
    let text = std::str::from_utf8(bytes).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let timed = |name: &str| name.ends_with("_ms");
    text.lines()
        .map(|l| {
            l.split(',')
                .zip(&header)
                .filter(|(_, h)| !timed(h))
                .map(|(c, _)| c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

fn shards_of(o: &Options, n: usize) -> Vec<(PathBuf, Vec<u8>)> {
    let bench = Benchmark::prepare_shard(o).unwrap();
    (1..=n)
        .rev()
        .map(|index| {
            let shard = Shard { index, count: n };
            let bytes = bench.run_shard(o, shard, &()).unwrap();
            (PathBuf::from(shard.file_name()), bytes)
        })
        .collect()
}

#[test]
fn shards_merge_into_the_unsharded_files() {
    let dir = tempfile::tempdir().unwrap();
    let o = options(rooms(dir.path()));
    let whole = Benchmark::prepare(&o).unwrap().run(&()).unwrap();
    for n in [1, 3, 7] {
        let (_, merged) = benchmark::merge(&shards_of(&o, n)).unwrap();
        let names = |r: &benchmark::Report| r.files.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
        assert_eq!(names(&whole), names(&merged));
        assert_eq!(
            timeless_csv(&whole.files[0].1),
            timeless_csv(&merged.files[0].1),
            "{n} shards"
        );
        // The table's rows of lengths, gaps and counts, its timings aside.
        let rows = |r: &benchmark::Report| -> Vec<String> {
            r.summary()
                .lines()
                .filter(|l| l.starts_with("| ") && !l.contains(" ms |"))
                .map(str::to_string)
                .collect()
        };
        assert_eq!(rows(&whole), rows(&merged));
        for (w, m) in whole.figures.iter().zip(&merged.figures) {
            assert_eq!(w.paths.len(), m.paths.len());
            for ((lw, pw), (lm, pm)) in w.paths.iter().zip(&m.paths) {
                assert_eq!((lw, pw.to_csv()), (lm, pm.to_csv()));
            }
        }
    }
}

#[test]
fn shards_that_do_not_belong_together_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let files = rooms(dir.path());
    let o = options(files.clone());
    let shards = shards_of(&o, 3);
    let refused = |set: &[(PathBuf, Vec<u8>)]| benchmark::merge(set).unwrap_err().to_string();
    // One missing.
    assert!(
        refused(&shards[..2]).contains("missing"),
        "{}",
        refused(&shards[..2])
    );
    // One twice.
    let twice = [shards[0].clone(), shards[0].clone(), shards[1].clone()];
    assert!(refused(&twice).contains("twice"), "{}", refused(&twice));
    // A shard of another benchmark.
    let other = Options {
        seeds: Some(1..=4),
        ..o.clone()
    };
    let mut mixed = shards.clone();
    mixed[1] = shards_of(&other, 3).remove(1);
    let message = refused(&mixed);
    assert!(message.contains("another benchmark"), "{message}");
    assert!(
        message.starts_with(&mixed[1].0.display().to_string()),
        "{message}"
    );
    // Not a shard file at all, named.
    let mut junk = shards.clone();
    junk[2] = (PathBuf::from("junk.json"), b"{\"runs\": 3}".to_vec());
    assert!(
        refused(&junk).starts_with("junk.json: not a shard file"),
        "{}",
        refused(&junk)
    );
    // A scenario edited after the shards ran.
    let text = std::fs::read_to_string(&files[0]).unwrap();
    std::fs::write(&files[0], text.replace("gap", "gap ").replace("0.6", "0.7")).unwrap();
    assert!(refused(&shards).contains("inputs"), "{}", refused(&shards));
}

#[test]
fn shard_specs_parse_or_say_why() {
    assert_eq!(Shard::parse("2/5"), Ok(Shard { index: 2, count: 5 }));
    for bad in ["0/5", "6/5", "1/0", "a/2", "3", "1/2/3", ""] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    let every: Vec<usize> = (0..20)
        .filter(|&k| {
            (1..=4)
                .filter(|&i| Shard { index: i, count: 4 }.owns(k))
                .count()
                == 1
        })
        .collect();
    assert_eq!(every.len(), 20, "each run is owned by exactly one shard");
}

#[test]
fn pairs_on_a_map_shard_their_bounds_too() {
    let map =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/maps/turtlebot3-world.toml");
    let o = Options {
        scenarios: vec![map],
        planners: vec![Algorithm::Rrt, Algorithm::Lattice],
        seeds: Some(1..=2),
        pairs: Some(7),
        jobs: Some(2),
        version: "test".into(),
        ..Options::default()
    };
    let whole = Benchmark::prepare(&o).unwrap().run(&()).unwrap();
    // More shards than scenarios: most own no scenario's clearances, some no case.
    let (_, merged) = benchmark::merge(&shards_of(&o, 4)).unwrap();
    assert_eq!(
        timeless_csv(&whole.files[0].1),
        timeless_csv(&merged.files[0].1)
    );
    // The bounds came from the shards, not recomputed: they are there on every row.
    let csv = timeless_csv(&merged.files[0].1);
    let column = |name: &str| csv[0].split(',').position(|h| h == name).unwrap();
    for row in &csv[1..] {
        let cells: Vec<&str> = row.split(',').collect();
        assert!(!cells[column("lower_bound")].is_empty(), "{row}");
        assert!(!cells[column("best_clearance")].is_empty(), "{row}");
    }
}
