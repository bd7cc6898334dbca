//! The node's brain driven by hand, as the wire drives it: a unicycle that does what it is
//! told, a lidar on it, odometry and scans fed at their rates, and the brain's commands
//! and statuses checked. No DDS.

use model::{Command, Pose, integrate};
use planning::{Algorithm, Obstacle, World};
use ros2_node::{Brain, NodeConfig, Outcome, Status};

const DT: f64 = 0.05;

/// A robot in `truth` whose odometry frame sits at `odom_in_map` in the map.
struct Body {
    truth: World,
    pose: Pose,
    twist: Command,
    odom_in_map: Pose,
    lidar: lidar::Lidar,
}

impl Body {
    fn new(truth: World, pose: Pose) -> Self {
        Self {
            truth,
            pose,
            twist: Command::ZERO,
            odom_in_map: Pose::new(0.0, 0.0, 0.0),
            lidar: lidar::Lidar::new(lidar::LidarConfig::LDS_01, 3).unwrap(),
        }
    }

    /// Odometry and, every fourth period, a scan for the brain at step `k`.
    fn sense(&mut self, brain: &mut Brain, k: usize) {
        let t = k as f64 * DT;
        let odom = self.odom_in_map.inverse().compose(self.pose);
        brain.odometry(t, odom, self.twist);
        if k.is_multiple_of(4) {
            let scan = self.lidar.scan(&self.truth, self.pose, t);
            brain.scan(t, &scan);
        }
    }

    fn act(&mut self, command: Option<Command>) {
        self.twist = command.unwrap_or(Command::ZERO);
        self.pose = integrate(self.pose, self.twist, DT);
    }
}

/// Runs periods from step `from` until an outcome or `steps`; the statuses said and the
/// outcome.
fn drive(
    brain: &mut Brain,
    body: &mut Body,
    from: usize,
    steps: usize,
) -> (Vec<Status>, Option<Outcome>) {
    let mut said = Vec::new();
    for k in from..from + steps {
        body.sense(brain, k);
        let out = brain.tick(k as f64 * DT);
        said.extend(out.statuses);
        if out.outcome.is_some() {
            return (said, out.outcome);
        }
        body.act(out.command);
    }
    (said, None)
}

fn room() -> World {
    World::new(8.0, 4.0, vec![]).unwrap()
}

/// A brain for this body, which acts on a command within the period.
fn config() -> NodeConfig {
    let mut c = NodeConfig::turtlebot3(Algorithm::Lattice);
    c.pilot.reaction = DT;
    c
}

fn brain_on(world: &World) -> Brain {
    let mut b = Brain::new(config());
    b.set_map(world.clone());
    b
}

#[test]
fn it_drives_round_a_box_the_map_lacks_and_says_so() {
    let known = room();
    let truth = known.with_obstacles(vec![
        Obstacle::rectangle([4.0, 2.0], [0.5, 0.5], 0.0).unwrap(),
    ]);
    let mut brain = brain_on(&known);
    let mut body = Body::new(truth.clone(), Pose::new(1.0, 2.0, 0.0));
    body.sense(&mut brain, 0);
    brain.goal(0.0, Pose::new(7.0, 2.0, 0.0));
    let (said, outcome) = drive(&mut brain, &mut body, 0, 4000);
    assert_eq!(outcome, Some(Outcome::Reached), "{said:?}");
    let words: Vec<&str> = said.iter().map(Status::word).collect();
    for w in ["waiting", "accepted", "following", "replanning", "reached"] {
        assert!(words.contains(&w), "{w} missing from {words:?}");
    }
    assert!(truth.clearance(body.pose.x, body.pose.y, 0.22) > 0.0);
}

#[test]
fn stale_odometry_stops_the_robot_until_it_comes_back() {
    let world = room();
    let mut brain = brain_on(&world);
    let mut body = Body::new(world.clone(), Pose::new(1.0, 2.0, 0.0));
    body.sense(&mut brain, 0);
    brain.goal(0.0, Pose::new(7.0, 2.0, 0.0));
    let _ = drive(&mut brain, &mut body, 0, 40);
    assert!(
        body.twist.v > 0.05,
        "moving before the gap: {:?}",
        body.twist
    );
    // No odometry arrives for 0.6 s: the last command is held, then dropped to zero once the
    // odometry is 0.5 s old.
    let mut stopped_at = None;
    for k in 40..52 {
        let t = k as f64 * DT;
        // The lidar goes on: only the odometry is missing.
        if k % 4 == 0 {
            let scan = body.lidar.scan(&body.truth, body.pose, t);
            brain.scan(t, &scan);
        }
        let out = brain.tick(t);
        if stopped_at.is_none() && out.command != Some(Command::ZERO) {
            assert_eq!(out.command, Some(body.twist), "step {k}");
        }
        if out.command == Some(Command::ZERO) && stopped_at.is_none() {
            stopped_at = Some(k);
            assert!(
                matches!(&out.statuses[..], [Status::Stopped(why)] if why.starts_with("odometry stale")),
                "{:?}",
                out.statuses
            );
        }
    }
    // Last odometry at step 39 (1.95 s); stale past 2.45 s: step 50 at the latest.
    let k = stopped_at.expect("the robot was stopped");
    assert!((49..=50).contains(&k), "{k}");
    // Fresh odometry again: it drives on to the goal.
    let (said, outcome) = drive(&mut brain, &mut body, 52, 4000);
    assert_eq!(outcome, Some(Outcome::Reached), "{said:?}");
}

#[test]
fn a_new_goal_pre_empts_the_old_one() {
    let world = room();
    let mut brain = brain_on(&world);
    let mut body = Body::new(world.clone(), Pose::new(1.0, 2.0, 0.0));
    body.sense(&mut brain, 0);
    brain.goal(0.0, Pose::new(7.0, 2.0, 0.0));
    let _ = drive(&mut brain, &mut body, 0, 60);
    let second = Pose::new(2.0, 3.0, std::f64::consts::PI);
    brain.goal(60.0 * DT, second);
    assert_eq!(brain.status(), &Status::Accepted(second));
    let (said, outcome) = drive(&mut brain, &mut body, 60, 4000);
    assert_eq!(outcome, Some(Outcome::Reached), "{said:?}");
    assert!(body.pose.distance(&second) < 0.06, "{:?}", body.pose);
}

#[test]
fn goals_it_cannot_take_are_given_up_with_the_reason() {
    let world = room().with_obstacles(vec![
        Obstacle::rectangle([6.0, 2.0], [1.0, 1.0], 0.0).unwrap(),
    ]);
    // No map yet.
    let mut brain = Brain::new(config());
    brain.odometry(0.0, Pose::new(1.0, 2.0, 0.0), Command::ZERO);
    brain.goal(0.0, Pose::new(3.0, 2.0, 0.0));
    let out = brain.tick(0.0);
    assert_eq!(out.outcome, Some(Outcome::GaveUp("no map yet".into())));
    assert_eq!(out.command, None, "an idle node sends nothing");
    // A goal inside an obstacle, and one outside the room.
    brain.set_map(world);
    for goal in [Pose::new(6.0, 2.0, 0.0), Pose::new(50.0, 2.0, 0.0)] {
        brain.goal(0.0, goal);
        let out = brain.tick(0.05);
        let Some(Outcome::GaveUp(reason)) = out.outcome else {
            panic!("{goal:?} taken: {out:?}")
        };
        assert!(
            reason.starts_with("no path") || reason.starts_with("cannot plan"),
            "{reason}"
        );
        assert!(!brain.driving());
    }
}

#[test]
fn an_initial_pose_places_odometry_on_the_map() {
    // The odometry frame starts where the robot was switched on: (1, 2) facing +y in the
    // map. Odometry says (0, 0, 0) there; the initial pose tells the brain where that is.
    let world = room();
    let mut brain = brain_on(&world);
    let start = Pose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
    let mut body = Body::new(world.clone(), start);
    body.odom_in_map = start;
    body.sense(&mut brain, 0);
    brain.set_initial_pose(start, nalgebra::Matrix3::zeros());
    let p = brain.pose().unwrap();
    assert!(p.distance(&start) < 1e-12 && (p.theta - start.theta).abs() < 1e-12);
    let goal = Pose::new(6.0, 1.0, 0.0);
    brain.goal(0.0, goal);
    let (said, outcome) = drive(&mut brain, &mut body, 0, 4000);
    assert_eq!(outcome, Some(Outcome::Reached), "{said:?}");
    assert!(
        body.pose.distance(&goal) < 0.06,
        "the truth: {:?}",
        body.pose
    );
}

#[test]
fn a_stop_sends_a_zero_command_and_says_why() {
    let world = room();
    let mut brain = brain_on(&world);
    let mut body = Body::new(world.clone(), Pose::new(1.0, 2.0, 0.0));
    body.sense(&mut brain, 0);
    brain.goal(0.0, Pose::new(7.0, 2.0, 0.0));
    let _ = drive(&mut brain, &mut body, 0, 30);
    let out = brain.stop("told to stop");
    assert_eq!(out.command, Some(Command::ZERO));
    assert_eq!(out.statuses, vec![Status::Stopped("told to stop".into())]);
    assert!(!brain.driving());
    assert_eq!(brain.tick(2.0).command, None);
}
