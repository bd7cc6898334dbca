//! Loads a scenario on a ROS map (map_server's YAML and PGM) with a box the map does not
//! show, plans across the TurtleBot3 world, and navigates: the lidar sees the box, the
//! navigator replans round it, and the robot reaches the goal. From the library alone.
//!
//! `cargo run --release -p mission --example navigate_map [SCENARIO] [SEED]`

use std::path::PathBuf;
use std::process::ExitCode;

use scenario::Scenario;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let file = args.next().map_or_else(
        || {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../scenarios/maps/turtlebot3-world-hidden.toml")
        },
        PathBuf::from,
    );
    let seed = match args.next().map(|s| s.parse::<u64>()) {
        None => 1,
        Some(Ok(seed)) => seed,
        Some(Err(e)) => {
            eprintln!("navigate_map: SEED: {e}");
            return ExitCode::from(2);
        }
    };
    let scenario = match Scenario::load(&file) {
        Ok(s) => s.with_navigation(),
        Err(e) => {
            eprintln!("navigate_map: {e}");
            return ExitCode::from(2);
        }
    };
    let mission = match mission::run(&scenario, seed) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("navigate_map: {}: {e}", scenario.name);
            return ExitCode::from(1);
        }
    };
    let (summary, nav) = (&mission.driven.run.summary, &mission.driven.navigation);
    println!(
        "{}: planned {:.2} m on the map; {} hidden obstacle(s)",
        scenario.name,
        mission.plan.path.length(),
        scenario.hidden.len()
    );
    if let Some(nav) = nav {
        for r in &nav.replans {
            println!(
                "  t = {:5.1} s: replanned ({}), {:.2} m with {}",
                r.t, r.reason, r.length, r.planner
            );
        }
    }
    println!(
        "  {} in {:.1} s, drove {:.2} m, closest to what the map lacks {:.3} m",
        if summary.reached {
            "reached the goal"
        } else {
            "did NOT reach the goal"
        },
        summary.duration,
        summary.distance_travelled,
        mission
            .driven
            .report(&scenario)
            .min_clearance_unknown
            .unwrap_or(f64::INFINITY)
    );
    if mission.driven.succeeded() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
