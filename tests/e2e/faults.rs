//! Every injected fault ends in a safe stop (or the goal), never a contact: the watchdog
//! sees that the robot does not do what it is told and stops it.

use crate::bad_input::{rejects, seed1_text};
use crate::util::{Dir, diffbot};

#[test]
fn every_injected_fault_ends_in_a_safe_stop() {
    let faults = [
        "encoder-dropout",
        "stuck-right-wheel",
        "stuck-left-wheel",
        "weak-left-wheel",
        "latency-burst",
        "lost-commands",
    ];
    for fault in faults {
        for sim in ["kinematic", "dynamic"] {
            let dir = Dir::new();
            let text = format!(
                "{}\n[sim]\nfault = \"{fault}\"\nfault_at = 20\n",
                seed1_text()
            );
            let s = dir.write("f.toml", &text);
            let r = diffbot(&dir, &[&"run", &s, &"--sim", &sim, &"--out", &"o"]);
            let summary: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(dir.path("o/seed-1.summary.json")).unwrap(),
            )
            .unwrap();
            let what = format!("{fault} on {sim}: {}", r.stderr);
            assert_eq!(summary["collided"], false, "{what}");
            if summary["reached"] == true {
                assert_eq!(r.code, 0, "{what}");
                continue;
            }
            assert_eq!(r.code, 1, "{what}");
            assert!(r.stderr.contains("stopped at t = "), "{what}");
            assert!(summary["fault"].is_string(), "{what}");
            let track = std::fs::read_to_string(dir.path("o/seed-1.track.csv")).unwrap();
            let last = track.lines().last().unwrap();
            // contract §7's phases only: the stop is logged as the run's last phase.
            assert!(last.contains(",posture,"), "{what}: {last}");
            let cmd: Vec<f64> = last
                .split(',')
                .skip(7)
                .take(2)
                .map(|x| x.parse().unwrap())
                .collect();
            assert_eq!(cmd, [0.0, 0.0], "{what}: stopped");
            // At rest at the end: the actual speed (column 15) is about zero.
            let v_actual: f64 = last.split(',').nth(14).unwrap().parse().unwrap();
            assert!(v_actual.abs() < 1e-2, "{what}: {last}");
        }
    }
}

#[test]
fn fault_settings_are_checked() {
    let base = seed1_text();
    rejects(
        &format!("{base}\n[sim]\nfault = \"gremlins\"\n"),
        "sim.fault",
        "unknown fault",
    );
    rejects(
        &format!("{base}\n[sim]\nfault_at = 3\n"),
        "sim.fault_at",
        "goes with fault",
    );
    rejects(
        &format!("{base}\n[sim]\nfault = \"weak-left-wheel\"\nfault_strength = -1\n"),
        "sim.fault_strength",
        "must lie in",
    );
}
