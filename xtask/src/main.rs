//! `cargo xtask`: runs the real `diffbot` binary over the scenarios in `scenarios/`, the
//! way the report's Matlab and ROS halves met only through files. It never links the
//! libraries; everything it knows it reads from the files diffbot writes.
//!
//! - `cargo xtask plan [--seed N]`: plan every scenario into `out/NAME/`;
//! - `cargo xtask track`: track every planned path in `out/NAME/`;
//! - `cargo xtask demo [--seed N]`: both halves for every `seed-*` scenario, one line each
//!   with the contract §5 figures beside the report's;
//! - `cargo xtask stats [--seeds A..B] [--track-seeds A..B]`: planner success rate, median
//!   planning time, tree size and path length over many seeds, and tracking figures;
//! - `cargo xtask controllers [--seeds A..B]`: every controller on both seed scenarios and
//!   both backends, seeds 1–20, one table side by side;
//! - `cargo xtask report`: both seed scenarios on both simulator backends, and every map
//!   scenario with the map benchmark (`bench --pairs 100`), written to
//!   `docs/results.md` with their figures in `docs/results/`;
//! - `cargo xtask soak N`: N random scenarios through every planner and both backends,
//!   reporting panics, timeouts, collisions and checker failures; `--shard I/N` runs a
//!   share of them and `cargo xtask soak-merge` joins the shards' report.

mod controllers;
mod demo;
mod maps;
mod pipeline;
mod report;
mod run;
mod soak;
mod soak_shards;
mod stats;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("plan") => pipeline::plan_all(&args),
        Some("track") => pipeline::track_all(),
        Some("demo") => demo::demo(&args),
        Some("stats") => stats::stats(&args),
        Some("report") => report::report_page(),
        Some("soak") => soak::soak(&args),
        Some("soak-merge") => soak_shards::merge(&args),
        Some("controllers") => controllers::controllers(&args).map(|t| {
            print!("{t}");
            true
        }),
        _ => {
            eprintln!(
                "usage: cargo xtask <plan [--seed N] | track | demo [--seed N] | stats [--seeds A..B] [--track-seeds A..B] | report | controllers [--seeds A..B] | soak N [--seed S] [--jobs J] [--time-limit T] [--shard I/N] | soak-merge SHARD...>"
            );
            return std::process::ExitCode::from(2);
        }
    };
    match result {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => std::process::ExitCode::from(1),
        Err(e) => {
            eprintln!("xtask: error: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
