//! Drives the 55 m serpentine through Nav2's depot on worn tyres twice, on odometry alone
//! and localizing against the map with the lidar (AMCL), and prints how far each ended
//! from the goal and how far the localizer's estimate was from the truth. From the
//! library alone.
//!
//! `cargo run --release -p mission --example worn_tyres [SEED]`

use std::path::PathBuf;
use std::process::ExitCode;

use scenario::Scenario;

fn main() -> ExitCode {
    let seed = match std::env::args().nth(1).map(|s| s.parse::<u64>()) {
        None => 1,
        Some(Ok(seed)) => seed,
        Some(Err(e)) => {
            eprintln!("worn_tyres: SEED: {e}");
            return ExitCode::from(2);
        }
    };
    let file =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/maps/depot-worn.toml");
    let scenario = match Scenario::load(&file) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("worn_tyres: {e}");
            return ExitCode::from(2);
        }
    };
    for localize in [false, true] {
        let s = scenario.clone().with_localization(localize);
        let mission = match mission::run(&s, seed) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("worn_tyres: {e}");
                return ExitCode::from(1);
            }
        };
        let r = &mission.driven.run.summary;
        let how = if localize {
            "localizing"
        } else {
            "on odometry"
        };
        println!(
            "{how}: {} {:.3} m from the goal, odometry {:.2} m off the truth at the end",
            if r.reached {
                "reached,"
            } else {
                "did not reach,"
            },
            r.final_position_error,
            r.final_odometry_drift
        );
        if let Some(l) = &r.localization {
            println!(
                "  estimate against the truth: median {:.3} m, 95th percentile {:.3} m, final {:.3} m, {} updates",
                l.error_median, l.error_p95, l.error_final, l.updates
            );
        }
    }
    ExitCode::SUCCESS
}
