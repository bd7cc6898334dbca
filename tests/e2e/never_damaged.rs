//! Never wrong, never damaged: no output replaces an input by any name, printing fails
//! like any output (a closed pipe quietly, a full disk with exit 2, nothing written), one
//! reader with one set of rules for every command that reads a track log, reproducible
//! episode files, and messages that print safely. Every test builds its own inputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::assert_code;
use crate::util::{Dir, MAP_YAML, Run, diffbot, map_pgm, scenario};

/// A map scenario named `name` in `dir`: its YAML `yaml_name`, naming image `image_name`.
fn map_scenario(dir: &Dir, name: &str, yaml_name: &str, image_name: &str, walled: bool) -> PathBuf {
    std::fs::write(dir.path(image_name), map_pgm(walled)).unwrap();
    dir.write(yaml_name, &MAP_YAML.replace("m.pgm", image_name));
    dir.write(
        "s.toml",
        &format!(
            "name = \"{name}\"\n[map]\nyaml = \"{yaml_name}\"\n[start]\nx = 0.5\ny = 0.5\n[goal]\nx = 4.5\ny = 0.5\n"
        ),
    )
}

/// Every file in `dir` with its bytes, to compare before and after.
fn snapshot(dir: &Dir) -> Vec<(String, Vec<u8>)> {
    dir.files()
        .into_iter()
        .map(|f| {
            let bytes = std::fs::read(dir.path(&f)).unwrap_or_default();
            (f, bytes)
        })
        .collect()
}

fn refused_as_input(r: &Run) {
    assert_code!(r, 2);
    assert!(r.stderr.contains("is also an input"), "{}", r.stderr);
    assert!(!r.stderr.contains("refused: refused"), "{}", r.stderr);
}

#[test]
fn no_output_replaces_a_map_by_any_name() {
    let dir = Dir::new();
    let s = map_scenario(&dir, "m", "m.yaml", "m.pgm", false);
    std::fs::hard_link(dir.path("m.pgm"), dir.path("hard.pgm")).unwrap();
    std::os::unix::fs::symlink("m.yaml", dir.path("link.csv")).unwrap();
    let before = snapshot(&dir);
    for dest in ["m.yaml", "m.pgm", "./m.pgm", "hard.pgm", "link.csv"] {
        refused_as_input(&diffbot(&dir, &[&"plan", &s, &"-o", &dest]));
        refused_as_input(&diffbot(
            &dir,
            &[&"plan", &s, &"-o", &"p.csv", &"--tree", &dest],
        ));
    }
    assert_eq!(snapshot(&dir), before, "nothing written, nothing replaced");
}

#[test]
fn a_run_whose_files_would_land_on_its_map_is_refused() {
    // The map's files carry the names the run would write into the same folder.
    for (yaml, image) in [("m.summary.json", "m.pgm"), ("m.yaml", "m.tree.csv")] {
        let dir = Dir::new();
        let s = map_scenario(&dir, "m", yaml, image, false);
        let before = snapshot(&dir);
        refused_as_input(&diffbot(&dir, &[&"run", &s, &"--out", &"."]));
        assert_eq!(snapshot(&dir), before, "{yaml} {image}");
    }
    let dir = Dir::new();
    let s = map_scenario(&dir, "m", "m.yaml", "bench-m.log", false);
    let before = snapshot(&dir);
    let r = diffbot(
        &dir,
        &[&"bench", &s, &"--out", &".", &"--planners", &"lattice"],
    );
    refused_as_input(&r);
    assert_eq!(snapshot(&dir), before);
    // plot, animate and export write beside an earlier run: onto the map there, never.
    for (image, command) in [
        ("m.1-scenario.png", "plot"),
        ("m.gif", "animate"),
        ("m.mcap", "export"),
    ] {
        let dir = Dir::new();
        let s = map_scenario(&dir, "m", "m.yaml", image, false);
        assert_code!(diffbot(&dir, &[&"run", &s, &"--out", &"run"]), 0);
        std::fs::rename(dir.path(image), dir.path("run").join(image)).unwrap();
        let yaml = MAP_YAML.replace("m.pgm", &format!("run/{image}"));
        dir.write("m.yaml", &yaml);
        let before = std::fs::read(dir.path("run").join(image)).unwrap();
        refused_as_input(&diffbot(&dir, &[&command, &s, &"run"]));
        assert_eq!(std::fs::read(dir.path("run").join(image)).unwrap(), before);
    }
}

/// `diffbot args` in `dir` with standard output a pipe whose reader has already gone.
///
/// The reader is closed before the child starts: closing it after `spawn` raced the
/// child, which on a loaded machine could write its few lines into the pipe's buffer
/// first and exit 0.
fn into_closed_pipe(dir: &Dir, args: &[&dyn AsRef<std::ffi::OsStr>]) -> Run {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(env!("CARGO_BIN_EXE_diffbot"))
        .current_dir(dir.0.path())
        .args(args.iter().map(|a| a.as_ref()))
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::new(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// `diffbot args` in `dir` with standard output (or standard error) on a full disk.
fn onto_full_disk(dir: &Dir, args: &[&dyn AsRef<std::ffi::OsStr>], stderr_too: bool) -> Run {
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    let mut command = Command::new(env!("CARGO_BIN_EXE_diffbot"));
    command
        .current_dir(dir.0.path())
        .args(args.iter().map(|a| a.as_ref()))
        .stdout(full());
    if stderr_too {
        command.stderr(full());
    }
    let out = command.output().unwrap();
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::new(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

#[test]
fn printing_into_a_closed_pipe_or_a_full_disk_writes_nothing_and_never_panics() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let seed1 = scenario("seed-1");
    let commands: [Vec<&dyn AsRef<std::ffi::OsStr>>; 4] = [
        vec![&"plan", &seed1, &"-o", &"p.csv"],
        vec![&"plan", &seed1, &"-o", &"-"],
        vec![&"run", &seed1, &"--out", &"out"],
        vec![
            &"bench",
            &seed1,
            &"--planners",
            &"lattice",
            &"--seeds",
            &"1..2",
            &"--out",
            &"out",
        ],
    ];
    for args in &commands {
        let dir = Dir::new();
        let r = into_closed_pipe(&dir, args);
        assert_code!(r, 141);
        assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
        assert!(
            !r.stderr.contains("error"),
            "a closed pipe ends quietly: {}",
            r.stderr
        );
        assert!(
            dir.files().is_empty(),
            "{:?} left {:?}",
            args.len(),
            dir.files()
        );
        let r = onto_full_disk(&dir, args, false);
        assert_code!(r, 2);
        assert!(r.stderr.contains("No space left"), "{}", r.stderr);
        assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
        assert!(dir.files().is_empty(), "left {:?}", dir.files());
        // Nowhere to say anything at all: still a clean exit.
        let r = onto_full_disk(&dir, args, true);
        assert_code!(r, 2);
    }
}

/// A finished run of seed-1 in `dir/run`, its scenario copied beside it.
fn earlier_run(dir: &Dir) -> PathBuf {
    let s = dir.path("seed-1.toml");
    std::fs::copy(scenario("seed-1"), &s).unwrap();
    let r = diffbot(dir, &[&"run", &s, &"--out", &"run"]);
    assert_code!(r, 0);
    s
}

#[test]
fn every_command_that_reads_a_track_log_refuses_the_same_logs() {
    let dir = Dir::new();
    let s = earlier_run(&dir);
    let log = dir.path("run/seed-1.track.csv");
    let good = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let with = |line: usize, column: usize, value: &str| {
        let mut ls: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        let mut fields: Vec<String> = ls[line - 1].split(',').map(str::to_string).collect();
        fields[column] = value.to_string();
        ls[line - 1] = fields.join(",");
        ls.join("\n") + "\n"
    };
    let t3: String = lines[2].split(',').next().unwrap().to_string();
    let cases = [
        ("time going back", with(5, col("t"), &t3), 5),
        ("time standing still", with(4, col("t"), &t3), 4),
        ("x = 1e308", with(7, col("x"), "1e308"), 7),
        ("x beyond any scenario", with(7, col("x"), "2e6"), 7),
        ("a phase unknown", with(6, col("phase"), "flying"), 6),
        ("another scenario's start", with(2, col("x"), "3.5"), 2),
        (
            "no theta column",
            good.replacen(",theta,", ",heading,", 1),
            1,
        ),
    ];
    for (what, text, line) in cases {
        std::fs::write(&log, &text).unwrap();
        for args in [
            vec![&"plot" as &dyn AsRef<std::ffi::OsStr>, &s, &"run"],
            vec![&"animate", &s, &"run"],
            vec![&"export", &s, &"run"],
            vec![&"compare", &s, &"a=run/seed-1.track.csv", &"--out", &"cmp"],
        ] {
            let r = diffbot(&dir, &args);
            assert_code!(r, 2);
            assert!(
                r.stderr.contains(&format!("seed-1.track.csv: line {line}")),
                "{what}, {:?}: {}",
                args[0].as_ref(),
                r.stderr
            );
        }
    }
}

#[test]
fn episodes_write_the_same_files_twice() {
    let dir = Dir::new();
    let s = scenario("seed-1");
    let mut files = Vec::new();
    for out in ["a", "b"] {
        let r = diffbot(&dir, &[&"episodes", &s, &"--count", &"2", &"--out", &out]);
        assert_code!(r, 0);
        assert!(
            r.stdout.contains("wall time") || r.stdout.contains("no replans"),
            "{}",
            r.stdout
        );
        files.push(
            ["episodes.csv", "episodes.md"].map(|f| std::fs::read(dir.path(out).join(f)).unwrap()),
        );
        let timing = std::fs::read_to_string(dir.path(out).join("episodes-timing.csv")).unwrap();
        assert!(
            timing.starts_with("scenario,episode,replan,planning_ms"),
            "{timing}"
        );
    }
    assert_eq!(files[0], files[1], "the result files are the same bytes");
}

#[test]
fn control_characters_in_file_names_are_printed_escaped() {
    let dir = Dir::new();
    let s = dir.write(
        "s.toml",
        "[map]\nyaml = \"a\\u001b[31mred\\nline.yaml\"\n[start]\nx = 0.5\ny = 0.5\n[goal]\nx = 4.5\ny = 0.5\n",
    );
    let r = diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv"]);
    assert_code!(r, 2);
    assert!(!r.stderr.contains('\u{1b}'), "{:?}", r.stderr);
    assert_eq!(r.stderr.trim_end().lines().count(), 1, "{:?}", r.stderr);
    assert!(
        r.stderr.contains("\\u{1b}[31mred\\nline.yaml"),
        "{:?}",
        r.stderr
    );
}

#[test]
fn numbers_in_messages_are_readable() {
    for resolution in ["1e-300", "1e300", "5e-324"] {
        let dir = Dir::new();
        let s = map_scenario(&dir, "m", "m.yaml", "m.pgm", false);
        dir.write(
            "m.yaml",
            &MAP_YAML.replace("resolution: 0.1", &format!("resolution: {resolution}")),
        );
        let r = diffbot(&dir, &[&"plan", &s, &"-o", &"p.csv"]);
        assert_code!(r, 2);
        assert!(r.stderr.len() < 400, "{resolution}: {}", r.stderr);
    }
}

#[test]
fn a_walker_over_the_start_is_refused() {
    let dir = Dir::new();
    let text = std::fs::read_to_string(scenario("seed-1")).unwrap()
        + "\n[[walkers]]\nradius = 0.3\nwaypoints = [[1.2, 1.0]]\n";
    let s = dir.write("s.toml", &text);
    let r = diffbot(&dir, &[&"run", &s, &"--out", &"out"]);
    assert_code!(r, 2);
    assert!(
        r.stderr.contains("walkers[0]") && r.stderr.contains("inside a person"),
        "{}",
        r.stderr
    );
    assert!(dir.files() == ["s.toml"], "{:?}", dir.files());
}

#[test]
fn bench_on_an_unreachable_pair_says_so_and_never_prints_nan() {
    let dir = Dir::new();
    let s = map_scenario(&dir, "walled", "m.yaml", "m.pgm", true);
    let r = diffbot(
        &dir,
        &[
            &"bench",
            &s,
            &"--planners",
            &"lattice,rrt",
            &"--seeds",
            &"1..2",
            &"--out",
            &"out",
        ],
    );
    assert_code!(r, 0);
    let md = std::fs::read_to_string(dir.path("out/bench.md")).unwrap();
    assert!(!md.contains("NaN"), "{md}");
    assert!(
        md.contains("not connected") && md.contains("no planners figure"),
        "{md}"
    );
    // A room cut in two: no connectivity labels, so the lower bound's search says it.
    let room = dir.write(
        "room.toml",
        "name = \"cut\"\n[room]\nwidth = 10.0\nheight = 4.0\n[start]\nx = 1.0\ny = 2.0\n[goal]\nx = 9.0\ny = 2.0\n[[obstacles]]\nkind = \"box\"\ncenter = [5.0, 2.0]\nsize = [0.5, 4.0]\n",
    );
    let r = diffbot(
        &dir,
        &[
            &"bench",
            &room,
            &"--planners",
            &"lattice",
            &"--seeds",
            &"1..2",
            &"--out",
            &"room",
        ],
    );
    assert_code!(r, 0);
    for file in ["bench.md", "bench-runs.csv"] {
        let text = std::fs::read_to_string(dir.path("room").join(file)).unwrap();
        assert!(!text.contains("NaN"), "{file}: {text}");
    }
    let md = std::fs::read_to_string(dir.path("room/bench.md")).unwrap();
    assert!(
        md.contains("not connected") && md.contains("no pair has its start and goal connected"),
        "{md}"
    );
}

/// A walled 12 × 8-cell map of `resolution` m cells with a few random blocks inside, and
/// a scenario across it, in `dir`.
fn coarse_map(dir: &Dir, rng: &mut rand_chacha::ChaCha8Rng, resolution: f64) -> PathBuf {
    use rand::RngExt as _;
    let (w, h) = (12, 8);
    let mut cells = vec![254u8; w * h];
    for y in 0..h {
        for x in 0..w {
            if x == 0 || y == 0 || x == w - 1 || y == h - 1 {
                cells[y * w + x] = 0;
            }
        }
    }
    for _ in 0..4 {
        cells[rng.random_range(1..7) * w + rng.random_range(3..9)] = 0;
    }
    let mut image = format!("P5 {w} {h} 255\n").into_bytes();
    image.extend(cells);
    std::fs::write(dir.path("m.pgm"), image).unwrap();
    let yaml = MAP_YAML.replace("resolution: 0.1", &format!("resolution: {resolution}"));
    dir.write("m.yaml", &yaml);
    let (s, g) = (1.5 * resolution, [10.5 * resolution, 6.5 * resolution]);
    dir.write(
        "s.toml",
        &format!(
            "[map]\nyaml = \"m.yaml\"\n[robot]\ninflation = 0.3\n[start]\nx = {s}\ny = {s}\n[goal]\nx = {}\ny = {}\n",
            g[0], g[1]
        ),
    )
}

#[test]
fn track_takes_the_paths_plan_makes_on_coarse_maps() {
    use rand::SeedableRng as _;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(18);
    let mut tracked = 0;
    for case in 0..12 {
        let dir = Dir::new();
        let resolution = [0.5, 0.6, 0.8, 1.0][case % 4];
        let s = coarse_map(&dir, &mut rng, resolution);
        for planner in ["lattice", "rrt"] {
            let r = diffbot(
                &dir,
                &[&"plan", &s, &"-o", &"p.csv", &"--planner", &planner],
            );
            if r.code != 0 {
                continue;
            }
            let r = diffbot(
                &dir,
                &[
                    &"track",
                    &s,
                    &"p.csv",
                    &"-o",
                    &"t.csv",
                    &"--summary",
                    &"j.json",
                ],
            );
            assert_ne!(
                r.code, 2,
                "case {case}, {planner}: diffbot refused its own path: {}",
                r.stderr
            );
            tracked += 1;
        }
    }
    assert!(tracked >= 8, "only {tracked} plans to track");
}
