//! Coarse maps (0.2–1.0 m cells) with nothing on them the map does not show: wherever the
//! robot driving the plan blind gets to the goal without contact, the navigating robot
//! must get there too, and the collision monitor must not stop it. The map's own walls,
//! seen by the lidar, are what the planner already planned around: neither the monitor
//! nor a replan may make the planned, free path impossible.
//!
//! Each map is a map_server YAML and a PGM written to a tempdir and read back through
//! `ros_map`, as a scenario's `[map]` is.

use std::path::Path;

use navigation::NavConfig;
use planning::{Algorithm, Config, GridObstacles, Pose, Problem, Robot, World};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random map: a square of 10–14 m in cells of 0.2–1.0 m, with random blocks of
/// occupied cells, written as `map.pgm` and `map.yaml` in `dir`; returns the YAML's path.
fn write_random_map(dir: &Path, rng: &mut ChaCha8Rng) -> std::path::PathBuf {
    let resolution = rng.random_range(0.2..=1.0f64);
    let side = rng.random_range(10.0..14.0f64);
    let n = ((side / resolution).ceil() as usize).max(4);
    // Row 0 of the image is the map's top; the blocks do not care which way up.
    let mut pixels = vec![254u8; n * n];
    let blocks = rng.random_range(3..=9usize);
    for _ in 0..blocks {
        // Blocks of 0.4–2.5 m, at least a cell.
        let cells = |rng: &mut ChaCha8Rng| {
            ((rng.random_range(0.4..2.5f64) / resolution).round() as usize).clamp(1, n / 2)
        };
        let (w, h) = (cells(rng), cells(rng));
        let (c0, r0) = (rng.random_range(0..n - w), rng.random_range(0..n - h));
        for r in r0..r0 + h {
            pixels[r * n + c0..r * n + c0 + w].fill(0);
        }
    }
    let mut pgm = format!("P5\n{n} {n}\n255\n").into_bytes();
    pgm.extend_from_slice(&pixels);
    std::fs::write(dir.join("map.pgm"), pgm).unwrap();
    let yaml = dir.join("map.yaml");
    std::fs::write(
        &yaml,
        format!(
            "image: map.pgm\nmode: trinary\nresolution: {resolution}\norigin: [0.0, 0.0, 0]\n\
             negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"
        ),
    )
    .unwrap();
    yaml
}

/// A free pose of `world` for `robot`, uniformly drawn, if one turns up.
fn free_pose(world: &World, robot: &Robot, rng: &mut ChaCha8Rng) -> Option<Pose> {
    (0..200).find_map(|_| {
        let x = world.origin()[0] + rng.random_range(0.0..world.width());
        let y = world.origin()[1] + rng.random_range(0.0..world.height());
        let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        (world.signed_distance(x, y) >= robot.inflation).then(|| Pose::new(x, y, theta))
    })
}

/// One coarse case: the world, start, goal and the plain plan, if the draw gives a pair
/// at least 4 m apart that the default planner joins.
struct Case {
    world: World,
    goal: Pose,
    path: planning::Path,
    resolution: f64,
}

fn case(seed: u64, robot: Robot, algorithm: Algorithm) -> Option<Case> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dir = tempfile::tempdir().unwrap();
    let yaml = write_random_map(dir.path(), &mut rng);
    let grid = ros_map::load(&yaml).unwrap();
    let resolution = grid.resolution();
    let world = World::on_map(GridObstacles::new(grid, false), vec![]);
    let start = free_pose(&world, &robot, &mut rng)?;
    let goal = (0..50)
        .filter_map(|_| free_pose(&world, &robot, &mut rng))
        .find(|g| g.distance(&start) >= 4.0)?;
    let problem = Problem::new(&world, robot, start, goal).ok()?;
    let config = Config::for_algorithm(&robot, algorithm);
    let plan = planning::plan(&problem, algorithm, &config, seed).ok()?;
    Some(Case {
        world,
        goal,
        path: plan.path,
        resolution,
    })
}

/// Of the maps drawn from `seeds` where the plain plan keeps the footprint clear and the
/// blind run reaches the goal without contact, how many there were, and a line for each
/// the navigating run did not reach cleanly, or the collision monitor stopped.
fn navigate_coarse_maps(seeds: std::ops::Range<u64>) -> (usize, Vec<String>) {
    let (eligible, failures, _) = navigate_and_count(seeds);
    (eligible, failures)
}

/// [`navigate_coarse_maps`], with the monitor's stops, the replans and the time driven,
/// summed over the maps.
fn navigate_and_count(seeds: std::ops::Range<u64>) -> (usize, Vec<String>, [f64; 3]) {
    let mut sums = [0.0; 3];
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let algorithm = Algorithm::Rrt;
    let controller = planning::controller_for(algorithm);
    let sim = sim::SimConfig::KINEMATIC;
    let (mut eligible, mut failures) = (0, Vec::new());
    for seed in seeds {
        let Some(c) = case(seed, robot, algorithm) else {
            continue;
        };
        if c.world
            .path_contact(&c.path, 0.0, robot.footprint_radius)
            .is_some()
        {
            continue;
        }
        let blind = sim::simulate(&c.world, &robot, &c.path, c.goal, &controller, &sim, seed);
        if !blind.summary.reached || blind.summary.collided {
            continue;
        }
        eligible += 1;
        let trip = sim::Trip {
            world: &c.world,
            robot,
            path: &c.path,
            goal: c.goal,
            controller,
        };
        let (run, report) = mission::navigate(&trip, &c.world, &sim, NavConfig::default(), seed);
        let s = &run.summary;
        let stops = s.monitor.map_or(0, |m| m.stops);
        sums[0] += stops as f64;
        sums[1] += report.replans.len() as f64;
        sums[2] += s.duration;
        // Nothing is on the way but what the plan went round: the monitor has no cause
        // to stop the robot.
        if !s.reached || s.collided || stops > 0 {
            failures.push(format!(
                "seed {seed} ({:.2} m cells): reached {}, collided {}, gave up {:?}, \
                 {} replans, {} failed, {} marked, monitor {:?}",
                c.resolution,
                s.reached,
                s.collided,
                s.gave_up,
                report.replans.len(),
                report.failed_replans,
                report.marked_cells,
                s.monitor,
            ));
        }
    }
    (eligible, failures, sums)
}

#[test]
fn navigation_reaches_every_coarse_map_goal_the_blind_run_reaches() {
    let (eligible, failures) = navigate_coarse_maps(0..16);
    assert!(eligible >= 8, "only {eligible} of 16 maps were usable");
    assert!(
        failures.is_empty(),
        "{} of {eligible} coarse maps not navigated:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The count over more maps, for the record: `COARSE_MAPS=200 cargo test -p
/// navigation --test coarse_maps -- --ignored --nocapture`.
#[test]
#[ignore]
fn survey() {
    let n = std::env::var("COARSE_MAPS").map_or(100, |v| v.parse().unwrap());
    let (eligible, failures, [stops, replans, time]) = navigate_and_count(0..n);
    println!(
        "{} of {eligible} coarse maps navigated (of {n} drawn); {stops} monitor stops, \
         {replans} replans, {time:.0} s driven in all",
        eligible - failures.len()
    );
    for f in &failures {
        println!("{f}");
    }
}

/// The sensing of a robot standing at `pose` at `t`, on `path` at its start.
fn standing<'a>(
    scan: &'a lidar::Scan,
    path: &'a planning::Path,
    pose: Pose,
    t: f64,
    held: bool,
) -> navigation::Sensing<'a> {
    navigation::Sensing {
        t,
        odometry: pose,
        scan,
        path,
        path_time: 0.0,
        command: planning::Command::ZERO,
        monitor_stopped: held,
        spread: [0.0; 2],
        odom: pose,
        map_to_odom: Pose::new(0.0, 0.0, 0.0),
    }
}

#[test]
fn a_plan_is_not_blocked_by_the_map_it_was_planned_on() {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let mut lidar = lidar::Lidar::new(lidar::LidarConfig::LDS_01, 1).unwrap();
    let mut dipping = 0;
    for seed in 0..100 {
        let Some(c) = case(seed, robot, Algorithm::Rrt) else {
            continue;
        };
        // The map's distance is a lower bound, and not a continuous one: stepped from the
        // timed path's samples, it can dip under the inflation the planner kept.
        if c.world
            .path_contact(&c.path, 0.0, robot.inflation)
            .is_none()
        {
            continue;
        }
        dipping += 1;
        let start = c.path.start();
        let duration = c.path.duration();
        let mut nav =
            navigation::Replanner::new(&c.world, robot, c.goal, NavConfig::default(), duration, 1);
        let scan = lidar.scan(&c.world, start, 0.0);
        let decision =
            navigation::Navigator::decide(&mut nav, &standing(&scan, &c.path, start, 0.0, false));
        assert_eq!(
            decision,
            navigation::Decision::Keep,
            "seed {seed}: {:?}",
            nav.report()
        );
    }
    assert!(dipping >= 2, "only {dipping} plans dip under the inflation");
}

#[test]
fn a_robot_held_beside_a_coarse_wall_plans_with_the_clearance_the_first_plan_had() {
    // An empty map of 0.5 m cells, the start 0.4 m from its edge: the first plan may start
    // there with the full 0.3 m inflation, so a replan from there must too.
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let cells = vec![planning::Cell::Free; 20 * 8];
    let grid = planning::OccupancyGrid::new(20, 8, 0.5, [0.0, 0.0], cells).unwrap();
    let world = World::on_map(GridObstacles::new(grid, false), vec![]);
    let (start, goal) = (Pose::new(1.0, 0.4, 0.0), Pose::new(9.0, 2.0, 0.0));
    let problem = Problem::new(&world, robot, start, goal).unwrap();
    let config = Config::for_algorithm(&robot, Algorithm::Lattice);
    let plan = planning::plan(&problem, Algorithm::Lattice, &config, 1).unwrap();
    let nav_config = NavConfig::default();
    let duration = plan.path.duration();
    let mut nav = navigation::Replanner::new(&world, robot, goal, nav_config, duration, 1);
    let mut lidar = lidar::Lidar::new(lidar::LidarConfig::LDS_01, 1).unwrap();
    // Held by the monitor, scan after scan, until the navigator plans anew.
    let mut decisions = Vec::new();
    for k in 0..=10 {
        let t = f64::from(k) * 0.2;
        let scan = lidar.scan(&world, start, t);
        let sensing = standing(&scan, &plan.path, start, t, true);
        decisions.push(navigation::Navigator::decide(&mut nav, &sensing));
    }
    let replans = &nav.report().replans;
    assert_eq!(nav.report().failed_replans, 0, "{decisions:?}");
    assert_eq!(replans.len(), 1, "{decisions:?}");
    assert_eq!(replans[0].reason, "held by the monitor");
    assert!(
        (replans[0].inflation - robot.inflation).abs() < 1e-9,
        "{replans:?}"
    );
    assert!(
        matches!(decisions.last(), Some(navigation::Decision::Keep)),
        "{decisions:?}"
    );
}

/// Unknown boxes on coarse maps, for the record (the benchmark's episodes, one per map,
/// with and without a person crossing): `COARSE_MAPS=100 cargo test -p navigation --test
/// coarse_maps hidden_survey -- --ignored --nocapture`.
#[test]
#[ignore]
fn hidden_survey() {
    let n = std::env::var("COARSE_MAPS").map_or(100, |v| v.parse().unwrap());
    let robot = Robot::TURTLEBOT3_WAFFLE;
    for walkers in [0, 1] {
        let (mut episodes, mut reached, mut collided, mut stops) = (0, 0, 0, 0);
        for seed in 0..n {
            let Some(c) = case(seed, robot, Algorithm::Rrt) else {
                continue;
            };
            let setup = benchmark::episodes::Setup {
                start: c.path.start(),
                known: c.world,
                robot,
                goal: c.goal,
                path: c.path,
                controller: planning::controller_for(Algorithm::Rrt),
                sim: sim::SimConfig::KINEMATIC,
                nav: NavConfig::default(),
                walkers,
                localization: None,
            };
            let e = benchmark::episodes::run(&setup, seed);
            episodes += 1;
            reached += usize::from(e.reached);
            collided += usize::from(e.collided);
            if e.collided {
                println!("map {seed}: {e:?}");
            }
            stops += e.monitor_stops;
        }
        println!(
            "{walkers} walkers: {reached} of {episodes} reached, {collided} collisions the \
             robot caused, {stops} monitor stops"
        );
    }
}
