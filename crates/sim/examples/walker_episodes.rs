//! 200 episodes of a person crossing a seed scenario's planned path (random place, angle,
//! reach and speed up to 0.5 m/s; both backends), each run blind and with the collision
//! monitor: how often the robot drives into the walker, how often the walker walks into
//! the waiting robot, how often the goal is reached.
//! `cargo run --release -p sim --example walker_episodes`.
use onboard::MonitorConfig;
use planning::{Algorithm, Config, Pose, Problem, Robot};
use rand::{RngExt, SeedableRng};
use sim::{SimConfig, simulate};
fn main() {
    let robot = Robot::TURTLEBOT3_WAFFLE;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut n, mut blind_hits, mut mon_moving, mut mon_stopped, mut reached) = (0, 0, 0, 0, 0);
    for ep in 0..200u64 {
        let known = if ep % 2 == 0 {
            geometry::layouts::seed1()
        } else {
            geometry::layouts::seed2()
        };
        let (start, goal) = (Pose::new(1.0, 1.0, 0.0), Pose::new(9.0, 9.0, 0.0));
        let problem = Problem::new(&known, robot, start, goal).unwrap();
        let plan = planning::plan(
            &problem,
            Algorithm::Rrt,
            &Config::for_algorithm(&robot, Algorithm::Rrt),
            ep + 1,
        )
        .unwrap();
        let s = plan.path.samples();
        let p = s[((s.len() - 1) as f64 * rng.random_range(0.15..0.85)) as usize].pose;
        let a = p.theta + std::f64::consts::FRAC_PI_2 + rng.random_range(-0.5..0.5);
        let reach = rng.random_range(1.0..3.0);
        let speed = rng.random_range(0.1..0.5);
        let w = geometry::Walker::across([p.x, p.y], a, reach, 0.25, speed).unwrap();
        let truth = known.clone().with_walkers(vec![w]);
        let controller = planning::controller_for(Algorithm::Rrt);
        let mut config = if ep % 4 < 2 {
            SimConfig::KINEMATIC
        } else {
            SimConfig::DYNAMIC
        };
        let blind = simulate(&truth, &robot, &plan.path, goal, &controller, &config, ep);
        config.monitor = Some(MonitorConfig::LDS_01);
        let run = simulate(&truth, &robot, &plan.path, goal, &controller, &config, ep);
        let (b, m) = (blind.summary.walkers.unwrap(), run.summary.walkers.unwrap());
        n += 1;
        blind_hits += usize::from(b.hit_while_moving > 0);
        mon_moving += usize::from(m.hit_while_moving > 0);
        mon_stopped += usize::from(m.hit_while_stopped > 0);
        reached += usize::from(run.summary.reached);
    }
    println!(
        "{n} episodes: blind drove into the walker in {blind_hits}; with the monitor in {mon_moving}, walked into while waiting {mon_stopped}, reached {reached}"
    );
}
