use crate::assert_code;
use crate::util::{Dir, diffbot, scenario};

fn csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    (
        header,
        lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect(),
    )
}

fn num(s: &str) -> f64 {
    s.parse().unwrap()
}

/// Checks the three files of one run against contract §7 and the robot's limits.
fn check_run(dir: &Dir, name: &str) -> serde_json::Value {
    let path = std::fs::read_to_string(dir.path(&format!("{name}.path.csv"))).unwrap();
    let (header, rows) = csv(&path);
    assert_eq!(header.join(","), "t,x,y,theta,v,omega");
    assert!(rows.len() > 10);
    assert_eq!(
        &rows[0][..4],
        ["0", "1", "1", "0"],
        "the path starts at the start pose"
    );
    let last = rows.last().unwrap();
    assert!(
        (num(&last[1]) - 9.0).hypot(num(&last[2]) - 9.0) <= 0.1 + 1e-9,
        "ends within the goal range"
    );
    let mut prev = -1.0;
    for r in &rows {
        let (t, v, w) = (num(&r[0]), num(&r[4]), num(&r[5]));
        assert!(t > prev, "time strictly increasing");
        prev = t;
        assert!(
            v.abs() + w.abs() * 0.287 / 2.0 <= 0.26 + 1e-9,
            "wheel limit: v = {v}, omega = {w}"
        );
    }

    let track = std::fs::read_to_string(dir.path(&format!("{name}.track.csv"))).unwrap();
    let (header, rows) = csv(&track);
    assert_eq!(
        header[..12].join(","),
        "t,x,y,theta,x_ref,y_ref,theta_ref,v,omega,position_error,heading_error,phase"
    );
    let mut seen_posture = false;
    for r in &rows {
        let e = (num(&r[1]) - num(&r[4])).hypot(num(&r[2]) - num(&r[5]));
        assert!((e - num(&r[9])).abs() < 1e-12, "position_error column");
        assert!(
            num(&r[7]).abs() <= 0.26 && num(&r[8]).abs() <= 1.82,
            "commands within limits"
        );
        match r[11].as_str() {
            "tracking" => assert!(!seen_posture, "posture only at the end"),
            "posture" => seen_posture = true,
            other => panic!("phase {other}"),
        }
    }
    assert!(seen_posture);

    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path(&format!("{name}.summary.json"))).unwrap(),
    )
    .unwrap();
    for key in [
        "reached",
        "collided",
        "final_position_error",
        "final_heading_error",
        "mean_position_error",
        "peak_position_error",
        "min_clearance",
        "duration",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    let last = rows.last().unwrap();
    let fpe = (num(&last[1]) - 9.0).hypot(num(&last[2]) - 9.0);
    assert!((summary["final_position_error"].as_f64().unwrap() - fpe).abs() < 1e-12);
    assert!((summary["duration"].as_f64().unwrap() - num(&last[0])).abs() < 1e-12);
    summary
}

#[test]
fn run_reaches_the_goal_on_both_seed_scenarios() {
    for (name, seed) in [("seed-1", "2"), ("seed-2", "1")] {
        let dir = Dir::new();
        let r = diffbot(
            &dir,
            &[
                &"run",
                &scenario(name),
                &"--out",
                &dir.0.path(),
                &"--seed",
                &seed,
            ],
        );
        assert_code!(r, 0);
        let s = check_run(&dir, name);
        assert_eq!(s["reached"], true);
        assert_eq!(s["collided"], false);
        assert!(s["min_clearance"].as_f64().unwrap() > 0.0);
        assert!(s["final_position_error"].as_f64().unwrap() <= 0.05);
        assert!(s["final_heading_error"].as_f64().unwrap().abs() <= 0.15);
        // The report's controller reproduces the report's regime (peak 0.33 m, mean 0.07 m):
        // its next-sample target leads the robot by up to a sample.
        assert!(s["peak_position_error"].as_f64().unwrap() < 0.33, "{s}");
        assert!(s["mean_position_error"].as_f64().unwrap() < 0.1, "{s}");
        let data: Vec<String> = dir
            .files()
            .into_iter()
            .filter(|f| !f.ends_with(".png") && !f.ends_with(".svg"))
            .collect();
        assert_eq!(
            data,
            [
                "path.csv",
                "plan.json",
                "summary.json",
                "track.csv",
                "tree.csv"
            ]
            .map(|e| format!("{name}.{e}"))
        );
    }
}

#[test]
fn plan_then_track_as_separate_steps_is_reproducible() {
    let dir = Dir::new();
    let s = scenario("seed-2");
    assert_code!(
        diffbot(&dir, &[&"plan", &s, &"-o", &"a.path.csv", &"--seed", &"5"]),
        0
    );
    assert_code!(
        diffbot(&dir, &[&"plan", &s, &"-o", &"b.path.csv", &"--seed", &"5"]),
        0
    );
    assert_code!(
        diffbot(&dir, &[&"plan", &s, &"-o", &"c.path.csv", &"--seed", &"6"]),
        0
    );
    let read = |n: &str| std::fs::read(dir.path(n)).unwrap();
    assert_eq!(
        read("a.path.csv"),
        read("b.path.csv"),
        "same seed, same bytes"
    );
    assert_ne!(read("a.path.csv"), read("c.path.csv"));
    let r = diffbot(
        &dir,
        &[
            &"track",
            &s,
            &"a.path.csv",
            &"-o",
            &"a.track.csv",
            &"--summary",
            &"a.summary.json",
        ],
    );
    assert_code!(r, 0);
    let r2 = diffbot(
        &dir,
        &[
            &"track",
            &s,
            &"b.path.csv",
            &"-o",
            &"b.track.csv",
            &"--summary",
            &"b.summary.json",
        ],
    );
    assert_code!(r2, 0);
    assert_eq!(read("a.track.csv"), read("b.track.csv"));
    assert_eq!(read("a.summary.json"), read("b.summary.json"));
}

#[test]
fn the_wheel_limit_is_reported() {
    let dir = Dir::new();
    let r = diffbot(
        &dir,
        &[
            &"plan",
            &scenario("seed-1"),
            &"-o",
            &"p.csv",
            &"--planner",
            &"rrt-seed",
            &"--seed",
            &"2",
        ],
    );
    assert_code!(r, 0);
    assert!(r.stderr.contains("wheel limit"), "{}", r.stderr);
}

#[test]
fn any_start_and_goal_heading() {
    let text = std::fs::read_to_string(scenario("seed-2"))
        .unwrap()
        .replacen("theta = 0.0", "theta = -1.2", 1)
        .replacen("theta = 0.0", "theta = 2.5", 1);
    let dir = Dir::new();
    dir.write("headings.toml", &text);
    let r = diffbot(
        &dir,
        &[&"run", &"headings.toml", &"--out", &".", &"--seed", &"2"],
    );
    assert_code!(r, 0);
    let path = std::fs::read_to_string(dir.path("seed-2.path.csv")).unwrap();
    assert!(path.lines().nth(1).unwrap().starts_with("0,1,1,-1.2,"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path("seed-2.summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["reached"], true);
    assert!(s["final_heading_error"].as_f64().unwrap().abs() <= 0.15);
}

#[test]
fn a_path_through_an_obstacle_is_bad_input() {
    // Straight from the start towards the goal of a room with a cylinder in the way: a
    // path for another room, not for this one.
    let dir = Dir::new();
    dir.write(
        "line.toml",
        "[room]\nwidth = 10\nheight = 4\n[start]\nx = 1\ny = 2\n[goal]\nx = 9\ny = 2\n\
         [[obstacles]]\nkind = \"cylinder\"\ncenter = [5.0, 2.0]\nradius = 0.3\n",
    );
    dir.write(
        "line.path.csv",
        "t,x,y,theta,v,omega\n0,1,2,0,0.2,0\n40,9,2,0,0,0\n",
    );
    let r = diffbot(
        &dir,
        &[
            &"track",
            &"line.toml",
            &"line.path.csv",
            &"-o",
            &"t.csv",
            &"--summary",
            &"s.json",
        ],
    );
    assert_code!(r, 2);
    assert!(
        r.stderr.contains("line 2") && r.stderr.contains("inflation radius"),
        "{}",
        r.stderr
    );
    assert_eq!(dir.files(), ["line.path.csv", "line.toml"]);
}

#[test]
fn a_path_over_the_wheel_limit_is_bad_input() {
    // 0.26 m/s while turning at 1 rad/s asks the outer wheel for 0.40 m/s.
    let dir = Dir::new();
    dir.write(
        "open.toml",
        "[room]\nwidth = 10\nheight = 10\n[start]\nx = 5\ny = 2\n[goal]\nx = 5\ny = 2.52\ntolerance = 5\n",
    );
    dir.write("fast.path.csv", &model_row_path());
    let r = diffbot(
        &dir,
        &[
            &"track",
            &"open.toml",
            &"fast.path.csv",
            &"-o",
            &"t.csv",
            &"--summary",
            &"s.json",
        ],
    );
    assert_code!(r, 2);
    assert!(r.stderr.contains("wheel limit"), "{}", r.stderr);
}

/// One row at v = 0.26 m/s, ω = 1 rad/s for 1 s from (5, 2) heading 0, exactly integrated.
fn model_row_path() -> String {
    let (v, w, t) = (0.26f64, 1.0f64, 1.0f64);
    let r = v / w;
    let (x, y, th) = (
        5.0 + r * (w * t).sin(),
        2.0 + r * (1.0 - (w * t).cos()),
        w * t,
    );
    format!("t,x,y,theta,v,omega\n0,5,2,0,{v},{w}\n{t},{x},{y},{th},0,0\n")
}

#[test]
fn run_draws_the_figures_and_plot_redraws_them_identically() {
    let dir = Dir::new();
    assert_code!(
        diffbot(
            &dir,
            &[&"run", &scenario("seed-2"), &"--out", &".", &"--seed", &"3"]
        ),
        0
    );
    let figures: Vec<String> = dir
        .files()
        .into_iter()
        .filter(|f| f.ends_with(".png") || f.ends_with(".svg"))
        .collect();
    let names = [
        "1-scenario",
        "2-tree",
        "3-path",
        "4-trajectory",
        "5-position-error",
        "6-heading-error",
        "7-driving-velocity",
        "8-steering-velocity",
    ];
    assert_eq!(figures.len(), 2 * names.len(), "{figures:?}");
    for n in names {
        let png = std::fs::read(dir.path(&format!("seed-2.{n}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{n} is a PNG");
        let svg = std::fs::read_to_string(dir.path(&format!("seed-2.{n}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("seed-2"),
            "{n} is an SVG with its title"
        );
    }
    let before: Vec<Vec<u8>> = names
        .iter()
        .map(|n| std::fs::read(dir.path(&format!("seed-2.{n}.png"))).unwrap())
        .collect();
    for n in names {
        std::fs::remove_file(dir.path(&format!("seed-2.{n}.png"))).unwrap();
    }
    let r = diffbot(&dir, &[&"plot", &scenario("seed-2"), &"."]);
    assert_code!(r, 0);
    let after: Vec<Vec<u8>> = names
        .iter()
        .map(|n| std::fs::read(dir.path(&format!("seed-2.{n}.png"))).unwrap())
        .collect();
    assert!(
        before == after,
        "plot redraws the same pictures from the files"
    );
    assert!(
        !dir.files().iter().any(|f| f.ends_with(".tmp")),
        "no temporary files left"
    );
}

#[test]
fn both_backends_reach_the_goal_and_are_reproducible() {
    for sim in ["kinematic", "dynamic"] {
        let dir = Dir::new();
        let r = diffbot(
            &dir,
            &[
                &"run",
                &scenario("seed-2"),
                &"--out",
                &"a",
                &"--seed",
                &"4",
                &"--sim",
                &sim,
            ],
        );
        assert_code!(r, 0);
        let r = diffbot(
            &dir,
            &[
                &"run",
                &scenario("seed-2"),
                &"--out",
                &"b",
                &"--seed",
                &"4",
                &"--sim",
                &sim,
            ],
        );
        assert_code!(r, 0);
        let read = |p: &str| std::fs::read(dir.path(p)).unwrap();
        assert_eq!(
            read("a/seed-2.track.csv"),
            read("b/seed-2.track.csv"),
            "{sim}: same seed, same bytes"
        );
        let s: serde_json::Value = serde_json::from_slice(&read("a/seed-2.summary.json")).unwrap();
        assert_eq!(s["backend"], sim);
        assert_eq!(s["collided"], false);
        assert!(s["min_clearance"].as_f64().unwrap() > 0.0);
        // Odometry is what the controller saw; it is logged beside the truth.
        let track = String::from_utf8(read("a/seed-2.track.csv")).unwrap();
        assert!(
            track
                .lines()
                .next()
                .unwrap()
                .contains("odom_x,odom_y,odom_theta")
        );
        assert!(
            s["final_odometry_drift"].as_f64().unwrap() > 0.0,
            "{sim}: 4096-tick encoders are not exact"
        );
    }
}

#[test]
fn planners_by_name_and_the_benchmark() {
    let dir = Dir::new();
    for planner in ["rrt", "rrt-star", "lattice"] {
        let out = format!("{planner}.path.csv");
        let r = diffbot(
            &dir,
            &[
                &"plan",
                &scenario("seed-2"),
                &"-o",
                &out,
                &"--planner",
                &planner,
                &"--stats",
            ],
        );
        assert_code!(r, 0);
        let v: serde_json::Value = serde_json::from_str(r.stdout.trim()).unwrap();
        assert_eq!(v["planner"], planner);
        // Every planner but the report's ends on the goal pose, heading included.
        let path = std::fs::read_to_string(dir.path(&out)).unwrap();
        let last: Vec<f64> = path
            .lines()
            .last()
            .unwrap()
            .split(',')
            .map(|f| f.parse().unwrap())
            .collect();
        assert!(
            (last[1] - 9.0).abs() < 1e-6 && (last[2] - 9.0).abs() < 1e-6 && last[3].abs() < 1e-6,
            "{last:?}"
        );
    }
    let r = diffbot(
        &dir,
        &[
            &"plan",
            &scenario("seed-2"),
            &"-o",
            &"x.csv",
            &"--planner",
            &"prm",
        ],
    );
    assert_code!(r, 2);
    assert!(r.stderr.contains("unknown planner"), "{}", r.stderr);

    let r = diffbot(
        &dir,
        &[
            &"bench",
            &scenario("seed-2"),
            &"--planners",
            &"rrt,lattice",
            &"--seeds",
            &"1..3",
            &"--out",
            &"b",
        ],
    );
    assert_code!(r, 0);
    let runs = std::fs::read_to_string(dir.path("b/bench-runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 2 * 3);
    assert!(
        runs.lines()
            .skip(1)
            .all(|l| l.split(',').nth(3) == Some("true")),
        "{runs}"
    );
    let log = std::fs::read_to_string(dir.path("b/bench-seed-2.log")).unwrap();
    assert!(
        log.contains("Experiment seed-2\n")
            && log.contains("2 planners\n")
            && log.contains("3 runs\n"),
        "{log}"
    );
    assert!(dir.path("b/bench-seed-2.9-planners.png").exists());
    assert!(
        r.stdout.contains("| seed-2 | lattice | 100 % (3/3)"),
        "{}",
        r.stdout
    );
}

#[test]
fn new_planners_run_end_to_end_with_the_accurate_controller() {
    for planner in ["rrt", "lattice"] {
        let dir = Dir::new();
        let r = diffbot(
            &dir,
            &[
                &"run",
                &scenario("seed-1"),
                &"--out",
                &".",
                &"--planner",
                &planner,
                &"--seed",
                &"1",
            ],
        );
        assert_code!(r, 0);
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path("seed-1.summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(s["controller"], "kanayama", "{planner}");
        // Issue 5's targets on the default kinematic backend: profiled trajectory, Kanayama
        // tracking, fine stop rule.
        let f = |k: &str| s[k].as_f64().unwrap();
        assert!(f("peak_position_error") <= 0.05, "{planner}: {s}");
        assert!(f("mean_position_error") <= 0.01, "{planner}: {s}");
        assert!(f("final_position_error") <= 0.005, "{planner}: {s}");
        assert!(f("final_heading_error").abs() <= 0.021, "{planner}: {s}");
        assert_eq!(s["collided"], false);
        assert!(
            s["min_clearance"].as_f64().unwrap() > 0.03,
            "{planner}: {s}"
        );
        let plan: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path("seed-1.plan.json")).unwrap())
                .unwrap();
        assert_eq!(plan["planner"], planner);
        assert_eq!(plan["smoothed"], true);
    }
    // A [controller] table is the user's choice and is kept whatever the planner.
    let text = std::fs::read_to_string(scenario("seed-2")).unwrap()
        + "\n[controller]\nkind = \"io-linearization-seed\"\n";
    let dir = Dir::new();
    dir.write("mine.toml", &text);
    let r = diffbot(
        &dir,
        &[
            &"run",
            &"mine.toml",
            &"--out",
            &".",
            &"--planner",
            &"rrt",
            &"--seed",
            &"2",
        ],
    );
    assert!(r.code == 0 || r.code == 1, "{}", r.stderr);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path("seed-2.summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["controller"], "io-linearization-seed");
}

#[test]
fn compare_draws_one_line_per_controller() {
    let dir = Dir::new();
    let mut tracks = Vec::new();
    for kind in ["io-linearization-seed", "kanayama", "pure-pursuit"] {
        let text = std::fs::read_to_string(scenario("seed-2")).unwrap()
            + &format!("\n[controller]\nkind = \"{kind}\"\n");
        dir.write(&format!("{kind}.toml"), &text);
        let r = diffbot(
            &dir,
            &[
                &"run",
                &format!("{kind}.toml"),
                &"--out",
                &kind,
                &"--planner",
                &"rrt",
                &"--seed",
                &"2",
            ],
        );
        assert_code!(r, 0);
        tracks.push(format!("{kind}={kind}/seed-2.track.csv"));
    }
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"compare", &"kanayama.toml"];
    for t in &tracks {
        args.push(t);
    }
    args.extend([&"--out" as &dyn AsRef<std::ffi::OsStr>, &"cmp"]);
    let r = diffbot(&dir, &args);
    assert_code!(r, 0);
    let svg = std::fs::read_to_string(dir.path("cmp/seed-2.10-controllers.svg")).unwrap();
    for kind in ["io-linearization-seed", "kanayama", "pure-pursuit"] {
        assert!(svg.contains(kind), "the legend names {kind}");
    }
    let r = diffbot(
        &dir,
        &[
            &"compare",
            &"kanayama.toml",
            &"no-equals-sign",
            &"--out",
            &"cmp2",
        ],
    );
    assert_code!(r, 2);
}

#[test]
fn plan_writes_its_report_under_the_new_and_the_old_flag_alike() {
    let dir = Dir::new();
    let s = scenario("seed-1");
    for (flag, file) in [("--report", "new.json"), ("--summary", "old.json")] {
        assert_code!(
            diffbot(
                &dir,
                &[&"plan", &s, &"-o", &format!("{file}.csv"), &flag, &file]
            ),
            0
        );
    }
    let (new, old) = (dir.path("new.json"), dir.path("old.json"));
    let report = std::fs::read_to_string(new).unwrap();
    assert!(report.contains("\"planner\""), "{report}");
    assert_eq!(report, std::fs::read_to_string(old).unwrap());
}
