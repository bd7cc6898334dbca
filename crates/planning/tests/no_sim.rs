//! `planning` sits below `sim`: sim's examples and tests plan with it, so a dependency of
//! planning on sim, even a dev-dependency for a test or a doc example, would make the two
//! crates a loop. Tracking examples live in `crates/sim/examples`.

#[test]
fn planning_names_no_sim_dependency() {
    let manifest = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"))
        .expect("planning's manifest is readable");
    let sim = manifest.lines().map(str::trim_start).find(|l| {
        l.strip_prefix("sim")
            .is_some_and(|r| r.starts_with(['.', ' ', '=']))
    });
    assert_eq!(sim, None, "planning's Cargo.toml depends on sim");
}
