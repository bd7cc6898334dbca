//! Same scenario and seed, same bytes: every file `diffbot run` writes, for every planner,
//! every controller and both backends, hashed and compared with the hashes pinned in
//! `identity.txt`. A refactor that changes any output byte fails here.
//!
//! To re-pin after a deliberate change of output, run the test with
//! `DIFFBOT_PIN_IDENTITY=1` and say in the commit what changed and why.

use crate::util::{Dir, diffbot, root, scenario};

/// FNV-1a, 64 bits: enough to tell two outputs apart, and no dependency.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The runs pinned: (label, scenario text, extra arguments).
fn cases() -> Vec<(String, String, Vec<&'static str>)> {
    let text = |name: &str| std::fs::read_to_string(scenario(name)).unwrap();
    let mut out = Vec::new();
    for planner in ["rrt-seed", "rrt", "rrt-star", "lattice"] {
        out.push((
            format!("seed-1 {planner} kinematic"),
            text("seed-1"),
            vec!["--planner", planner, "--seed", "2"],
        ));
    }
    for kind in [
        "io-linearization-seed",
        "io-linearization",
        "kanayama",
        "pure-pursuit",
    ] {
        out.push((
            format!("seed-2 rrt {kind}"),
            text("seed-2") + &format!("\n[controller]\nkind = \"{kind}\"\n"),
            vec!["--planner", "rrt", "--seed", "1"],
        ));
    }
    out.push((
        "seed-2 rrt-seed dynamic".to_string(),
        text("seed-2"),
        vec!["--planner", "rrt-seed", "--seed", "1", "--sim", "dynamic"],
    ));
    out.push((
        "seed-1 lattice dynamic".to_string(),
        text("seed-1"),
        vec!["--planner", "lattice", "--sim", "dynamic"],
    ));
    out.extend(onboard_cases(&text));
    out
}

/// Runs through the robot's loop beyond the controller: navigating round a box the map
/// lacks (two replans, the scans kept), the monitor with a person crossing, and the
/// watchdog stopping a robot whose encoders fail.
fn onboard_cases(text: &dyn Fn(&str) -> String) -> Vec<(String, String, Vec<&'static str>)> {
    let hidden =
        "\n[[obstacles]]\nkind = \"box\"\ncenter = [5.0, 6.4]\nsize = [0.5, 0.5]\nknown = false\n";
    let walker = "\n[sim]\nmonitor = true\n\n[[walkers]]\nradius = 0.25\nspeed = 0.4\nwaypoints = [[5.0, 1.0], [5.0, 9.0]]\n";
    let fault = "\n[sim]\nfault = \"encoder-dropout\"\nfault_at = 10.0\n";
    vec![
        (
            "seed-1 lattice navigate hidden".to_string(),
            text("seed-1") + hidden,
            vec!["--planner", "lattice", "--navigate", "--scans"],
        ),
        (
            "seed-2 rrt monitor walker".to_string(),
            text("seed-2") + walker,
            vec!["--planner", "rrt", "--seed", "1", "--scans"],
        ),
        (
            "seed-1 lattice encoder fault".to_string(),
            text("seed-1") + fault,
            vec!["--planner", "lattice"],
        ),
    ]
}

#[test]
fn every_output_byte_is_as_pinned() {
    let mut lines = Vec::new();
    for (label, text, args) in cases() {
        let dir = Dir::new();
        let file = dir.write("scenario.toml", &text);
        let out = dir.path("out");
        let mut argv: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"run", &file, &"--out", &out];
        argv.extend(args.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
        let run = diffbot(&dir, &argv);
        assert!(run.code == 0 || run.code == 1, "{label}: {}", run.stderr);
        let mut names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for name in names {
            let bytes = std::fs::read(out.join(&name)).unwrap();
            lines.push(format!("{label} | {name} | {:016x}", fnv1a(&bytes)));
        }
    }
    let pinned_file = root().join("tests/e2e/identity.txt");
    let actual = lines.join("\n") + "\n";
    if std::env::var_os("DIFFBOT_PIN_IDENTITY").is_some() {
        std::fs::write(&pinned_file, &actual).unwrap();
        return;
    }
    let pinned = std::fs::read_to_string(&pinned_file).unwrap();
    let differ: Vec<String> = actual
        .lines()
        .zip(pinned.lines())
        .filter(|(a, p)| a != p)
        .map(|(a, p)| format!("  now    {a}\n  pinned {p}"))
        .collect();
    assert!(
        differ.is_empty() && actual.lines().count() == pinned.lines().count(),
        "outputs differ from tests/e2e/identity.txt:\n{}",
        differ.join("\n")
    );
}
