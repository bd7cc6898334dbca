//! What clearance is worth to a scenario's planners: priced on maps, not in rooms of
//! shapes (the seed scenarios keep their shortest paths), and what the file or the flag
//! says over either.
use std::path::{Path, PathBuf};

use planning::{Algorithm, ClearanceCost};
use scenario::Scenario;

fn repo(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(file)
}

#[test]
fn maps_price_clearance_unless_the_file_or_the_flag_says_otherwise() {
    let seed = Scenario::load(&repo("scenarios/seed-1.toml")).unwrap();
    assert_eq!(seed.clearance(), ClearanceCost::OFF);
    assert!(seed.planner.lattice.clearance.is_off());
    let map = Scenario::load(&repo("scenarios/maps/turtlebot3-world.toml")).unwrap();
    assert_eq!(map.clearance(), ClearanceCost::DEFAULT);
    // Every planner that prices it, the smoother and the replans get the same cost.
    let lattice = map
        .clone()
        .with_algorithm(Algorithm::Lattice)
        .with_navigation();
    assert_eq!(lattice.planner.lattice.clearance, ClearanceCost::DEFAULT);
    assert_eq!(lattice.planner.steered.clearance, lattice.planner.clearance);
    assert_eq!(
        lattice.navigation.unwrap().clearance,
        Some(ClearanceCost::DEFAULT)
    );
    let off = map
        .with_navigation()
        .with_clearance_weight(0.0)
        .with_algorithm(Algorithm::RrtStar);
    assert!(off.planner.steered.clearance.is_off() && off.planner.clearance.is_off());
    assert!(off.navigation.unwrap().clearance.unwrap().is_off());
}

#[test]
fn the_file_sets_the_weight_within_its_range() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    let text = std::fs::read_to_string(repo("scenarios/seed-1.toml")).unwrap();
    let with = |line: &str| text.replace("[planner]", &format!("[planner]\n{line}"));
    std::fs::write(&file, with("clearance_weight = 2.5")).unwrap();
    assert_eq!(Scenario::load(&file).unwrap().clearance().weight, 2.5);
    for bad in ["-1", "51", "\"six\""] {
        std::fs::write(&file, with(&format!("clearance_weight = {bad}"))).unwrap();
        let err = Scenario::load(&file).unwrap_err().to_string();
        assert!(err.contains("clearance_weight"), "{bad}: {err}");
    }
}
