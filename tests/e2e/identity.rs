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
    out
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
