//! Navigation episodes on a seed scenario: unknown obstacles on the path, optionally a
//! walker. `cargo run --release -p navigation --example episodes -- [COUNT] [WALKERS]`.
use benchmark::episodes::{self, Setup};
use planning::{Algorithm, Config, Pose, Problem, Robot};

fn main() {
    let mut args = std::env::args().skip(1);
    let count: u64 = args.next().map_or(50, |a| a.parse().expect("a count"));
    let walkers: usize = args
        .next()
        .map_or(0, |a| a.parse().expect("a walker count"));
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let known = geometry::layouts::seed1();
    let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
    let config = Config::for_algorithm(&robot, Algorithm::Lattice);
    let problem = Problem::new(&known, robot, start, goal).unwrap();
    let plan = planning::plan(&problem, Algorithm::Lattice, &config, 1).unwrap();
    let setup = Setup {
        known: known.clone(),
        robot,
        start,
        goal,
        path: plan.path,
        controller: planning::controller_for(Algorithm::Lattice),
        sim: sim::SimConfig::KINEMATIC,
        nav: navigation::NavConfig::default(),
        walkers,
        localization: None,
    };
    let (mut reached, mut collided, mut replans, mut times) = (0, 0, 0, Vec::new());
    for i in 0..count {
        let e = episodes::run(&setup, i);
        reached += usize::from(e.reached);
        collided += usize::from(e.collided);
        replans += e.replans;
        if !e.reached || e.collided {
            println!(
                "{i}: {} obstacles, reached {}, collided {}, replans {}, recoveries {}, stops {}, {:?}, clearance {:.3}",
                e.obstacles,
                e.reached,
                e.collided,
                e.replans,
                e.recoveries,
                e.monitor_stops,
                e.reason,
                e.min_clearance_unknown
            );
        }
        times.extend(e.planning_ms);
    }
    times.sort_by(f64::total_cmp);
    let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
    println!(
        "{count} episodes: reached {reached}, collided {collided}, replans {replans}, median planning {median:.2} ms"
    );
}
