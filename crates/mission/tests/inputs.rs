//! A path file or a track log read back is checked against its scenario: the planner's
//! own output passes, and each way of not belonging names the line that does not.

use model::{Command, Path, PathSample, Pose};
use scenario::Scenario;

fn seed1() -> Scenario {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/seed-1.toml");
    Scenario::load(std::path::Path::new(file)).unwrap()
}

fn with(path: &Path, change: impl Fn(&mut Vec<PathSample>)) -> Path {
    let mut samples = path.samples().to_vec();
    change(&mut samples);
    Path::new(samples).unwrap()
}

#[test]
fn a_planned_path_belongs_and_each_mismatch_names_its_line() {
    let s = seed1();
    let plan = mission::plan(&s, 1).unwrap();
    mission::check_path_file(&plan.path, &s).unwrap();
    mission::check_path(&s, &plan.path).unwrap();
    // Another scenario's start.
    let moved = with(&plan.path, |v| {
        v[0].pose = Pose::new(v[0].pose.x + 0.5, v[0].pose.y, 0.0)
    });
    let e = mission::check_path_file(&moved, &s).unwrap_err();
    assert!(e.line == 2 && e.problem.contains("another scenario"), "{e}");
    // A row asking a wheel for twice the top speed.
    let k = plan.path.samples().len() / 2;
    let fast = with(&plan.path, |v| {
        v[k].command = Command::new(2.0 * s.robot.v_max, 0.0)
    });
    let e = mission::check_path_file(&fast, &s).unwrap_err();
    assert_eq!(e.line, k + 2, "{e}");
    assert!(e.problem.contains("wheel limit"), "{e}");
    // Ends short of the goal range.
    let n = plan.path.samples().len();
    let short = Path::new(plan.path.samples()[..n / 2].to_vec()).unwrap();
    let e = mission::check_path_file(&short, &s).unwrap_err();
    assert!(
        e.line == n / 2 + 1 && e.problem.contains("goal range"),
        "{e}"
    );
}

#[test]
fn a_track_log_must_start_at_the_start_and_stay_near_the_world() {
    let s = seed1();
    let plan = mission::plan(&s, 1).unwrap();
    let driven = mission::drive(&s, &plan.path, 1).unwrap();
    let mut rows = driven.run.rows.clone();
    mission::check_track_log(&rows, &s).unwrap();
    rows[3].odometry.x = 2e6;
    let e = mission::check_track_log(&rows, &s).unwrap_err();
    assert_eq!(e.line, 5, "{e}");
    rows[0].pose.y += 1.0;
    assert_eq!(mission::check_track_log(&rows, &s).unwrap_err().line, 2);
}
