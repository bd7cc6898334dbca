//! Plans and tracks the seed-1 scenario (contract §3) from the libraries alone: a room with two
//! cylinders and a box, the default planner with its defaults, the controller that goes
//! with it, and the kinematic simulator with the Waffle's motors and encoders.
//!
//! `cargo run --example plan_and_track [PLANNER] [SEED]`, PLANNER one of rrt-seed, rrt,
//! rrt-star, lattice.

use planning::{Algorithm, Config, Obstacle, Pose, Problem, Robot, World};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let algorithm = match args.next() {
        Some(name) => Algorithm::from_name(&name)
            .ok_or_else(|| format!("unknown planner {name:?} (known: {})", Algorithm::names()))?,
        None => Algorithm::Rrt,
    };
    let seed: u64 = args.next().map_or(Ok(1), |s| s.parse())?;

    let world = World::new(
        10.0,
        10.0,
        vec![
            Obstacle::cylinder([4.0, 4.0], 0.5)?,
            Obstacle::cylinder([6.3, 6.6], 0.5)?,
            Obstacle::rectangle([8.25, 7.6], [2.5, 1.0], 0.0)?,
        ],
    )?;
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
    let problem = Problem::new(&world, robot, start, goal)?;
    let plan = planning::plan(
        &problem,
        algorithm,
        &Config::for_algorithm(&robot, algorithm),
        seed,
    )?;
    println!(
        "{}: {:.2} m, {:.1} s, {} tree nodes in {} iterations",
        algorithm.name(),
        plan.path.length(),
        plan.path.duration(),
        plan.planned.tree.len(),
        plan.planned.iterations
    );

    let controller = planning::controller_for(algorithm);
    let run = sim::simulate(
        &world,
        &robot,
        &plan.path,
        goal,
        &controller,
        &sim::SimConfig::KINEMATIC,
        seed,
    );
    let s = &run.summary;
    println!(
        "{}: {} in {:.1} s; position error peak {:.3} m, final {:.4} m; min clearance {:.3} m",
        controller.name(),
        if s.reached && !s.collided {
            "reached the goal"
        } else {
            "did NOT reach the goal"
        },
        s.duration,
        s.peak_position_error,
        s.final_position_error,
        s.min_clearance
    );
    if s.reached && !s.collided {
        Ok(())
    } else {
        Err("the goal was not reached".into())
    }
}
