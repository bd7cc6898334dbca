//! The brain localizing by itself, driven by hand: a unicycle whose odometry drifts (its
//! wheels read 2 % long), a lidar on it, and the brain's pose checked against the truth.
//! No DDS.

use localization::Initial;
use model::{Command, Pose, integrate};
use nalgebra::Matrix3;
use planning::{Algorithm, Obstacle, World};
use ros2_node::{Brain, InitialPose, NodeConfig, Outcome, Status};

const DT: f64 = 0.05;

/// How much longer than the truth the odometry reads each step.
const DRIFT: f64 = 1.02;

/// A robot at `pose` in `truth`, its odometry starting where it starts (odom = map at
/// first), integrating the twist `DRIFT` times too long.
struct Body {
    truth: World,
    pose: Pose,
    odom: Pose,
    twist: Command,
    lidar: lidar::Lidar,
}

impl Body {
    fn new(truth: World, pose: Pose) -> Self {
        Self {
            truth,
            pose,
            odom: pose,
            twist: Command::ZERO,
            lidar: lidar::Lidar::new(lidar::LidarConfig::LDS_01, 3).unwrap(),
        }
    }

    /// Odometry and, every fourth period (5 Hz, the LDS-01's), a scan at step `k`.
    fn sense(&mut self, brain: &mut Brain, k: usize) {
        let t = k as f64 * DT;
        brain.odometry(t, self.odom, self.twist);
        if k.is_multiple_of(4) {
            let scan = self.lidar.scan(&self.truth, self.pose, t);
            brain.scan(t, &scan);
        }
    }

    fn act(&mut self, command: Option<Command>) {
        self.twist = command.unwrap_or(Command::ZERO);
        self.pose = integrate(self.pose, self.twist, DT);
        let read = Command::new(self.twist.v * DRIFT, self.twist.omega * DRIFT);
        self.odom = integrate(self.odom, read, DT);
    }
}

/// What a drive came to: the statuses, the outcome, the brain's worst position error
/// against the truth, and the odometry's.
struct Drive {
    said: Vec<Status>,
    outcome: Option<Outcome>,
    worst: f64,
    odometry_worst: f64,
    updates: usize,
}

fn drive(brain: &mut Brain, body: &mut Body, from: usize, steps: usize) -> Drive {
    let mut d = Drive {
        said: Vec::new(),
        outcome: None,
        worst: 0.0,
        odometry_worst: 0.0,
        updates: 0,
    };
    for k in from..from + steps {
        body.sense(brain, k);
        let out = brain.tick(k as f64 * DT);
        assert_eq!(out.map_to_odom, Some(brain.map_to_odom()));
        d.updates += usize::from(out.localization.is_some());
        d.said.extend(out.statuses);
        let pose = brain.pose().unwrap();
        d.worst = d.worst.max(pose.distance(&body.pose));
        d.odometry_worst = d.odometry_worst.max(body.odom.distance(&body.pose));
        if out.outcome.is_some() {
            d.outcome = out.outcome;
            return d;
        }
        body.act(out.command);
    }
    d
}

/// The TurtleBot3 world as its scenario gives it to `diffbot node --scenario`: the
/// map, the start, the goal, and the node's settings.
fn turtlebot3_world() -> (scenario::Scenario, NodeConfig) {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/maps/turtlebot3-world.toml"
    );
    let s = scenario::Scenario::load(std::path::Path::new(file)).unwrap();
    let mut c = NodeConfig::from_scenario(&s);
    // This body acts on a command within the period.
    c.pilot.reaction = DT;
    (s, c)
}

/// A room with two pillars and a box, none of them symmetric to another.
fn room() -> World {
    World::new(
        6.0,
        4.0,
        vec![
            Obstacle::cylinder([4.2, 2.9], 0.3).unwrap(),
            Obstacle::cylinder([1.2, 0.8], 0.2).unwrap(),
            Obstacle::rectangle([2.9, 3.4], [0.6, 1.2], 0.0).unwrap(),
        ],
    )
    .unwrap()
}

fn localizing(initial_pose: Option<Initial>) -> NodeConfig {
    let mut c = NodeConfig::turtlebot3(Algorithm::Lattice).with_localization(true);
    c.pilot.reaction = DT;
    c.initial_pose = initial_pose;
    c
}

#[test]
fn from_the_scenarios_start_the_pose_stays_on_the_truth_while_odometry_drifts() {
    let (s, config) = turtlebot3_world();
    assert!(config.localization.is_some());
    let mut brain = Brain::new(config);
    brain.set_map(s.world.clone());
    let mut body = Body::new(s.world.clone(), s.start);
    body.sense(&mut brain, 0);
    brain.goal(0.0, s.goal);
    let there = drive(&mut brain, &mut body, 0, 4000);
    assert_eq!(there.outcome, Some(Outcome::Reached), "{:?}", there.said);
    assert!(
        body.pose.distance(&s.goal) < 0.1,
        "the truth: {:?}",
        body.pose
    );
    // And back, the odometry drifting on. Only the pose is judged on the way back: its
    // last metre threads the pillars to the start, where with this body the monitor's
    // holds and the watchdog can end the drive short (a navigation matter, open in
    // docs/localization.md), whatever the localizer does.
    brain.goal(400.0, s.start);
    let back = drive(&mut brain, &mut body, 8000, 4000);
    assert!(back.outcome.is_some(), "{:?}", back.said);
    let (worst, odometry_worst) = (
        there.worst.max(back.worst),
        there.odometry_worst.max(back.odometry_worst),
    );
    eprintln!(
        "odometry off by up to {odometry_worst:.3} m, the localized pose by {worst:.3} m, {} updates",
        there.updates + back.updates
    );
    assert!(there.updates + back.updates >= 20);
    assert!(odometry_worst > 0.1, "odometry off by {odometry_worst} m");
    assert!(worst < 0.05, "the pose was off by {worst} m");
}

#[test]
fn an_initial_pose_starts_the_localizer_again_round_it() {
    // The scenario's start is wrong by 0.6 m: the robot stands elsewhere.
    let truth = Pose::new(1.0, 2.0, 0.0);
    let wrong = Pose::new(1.6, 1.7, 0.3);
    let mut brain = Brain::new(localizing(Some(Initial::Pose {
        pose: wrong,
        std: [0.05, 0.05, 0.05],
    })));
    let world = room();
    brain.set_map(world.clone());
    let mut body = Body::new(world.clone(), truth);
    // Odometry starts at the identity, as a base switched on there.
    body.odom = Pose::new(0.0, 0.0, 0.0);
    body.sense(&mut brain, 0);
    assert!(brain.pose().unwrap().distance(&truth) > 0.3);
    let covariance = Matrix3::from_diagonal(&[0.1 * 0.1, 0.1 * 0.1, 0.05 * 0.05].into());
    let near = Pose::new(1.08, 1.95, 0.04);
    assert_eq!(brain.set_initial_pose(near, covariance), InitialPose::Taken);
    assert!(brain.pose().unwrap().distance(&near) < 1e-9);
    let goal = Pose::new(5.0, 1.5, 0.0);
    brain.goal(0.0, goal);
    let d = drive(&mut brain, &mut body, 1, 4000);
    assert_eq!(d.outcome, Some(Outcome::Reached), "{:?}", d.said);
    assert!(
        body.pose.distance(&goal) < 0.1,
        "the truth: {:?}",
        body.pose
    );
    // Within the filter's own spread (the drive from the scenario's start holds it to
    // 5 cm); 0.6 m off, it would not have reached the goal.
    let end = brain.pose().unwrap().distance(&body.pose);
    assert!(end < 0.1, "the pose is off by {end} m");
}

#[test]
fn a_goal_waits_while_the_localizer_searches() {
    // No start, and no scan yet: the filter has particles over the whole room and no
    // idea which of them is right.
    let mut brain = Brain::new(localizing(None));
    let world = room();
    brain.set_map(world.clone());
    let truth = Pose::new(1.0, 2.0, 0.0);
    let mut body = Body::new(world.clone(), truth);
    brain.odometry(0.0, body.odom, Command::ZERO);
    assert!(brain.localizer().unwrap().estimate().is_none());
    brain.goal(0.0, Pose::new(5.0, 1.5, 0.0));
    assert_eq!(brain.status(), &Status::Waiting("localizing".into()));
    let out = brain.tick(0.0);
    assert_eq!(out.command, None);
    assert!(!brain.driving());
    let covariance = Matrix3::from_diagonal(&[0.01, 0.01, 0.01].into());
    brain.set_initial_pose(truth, covariance);
    let out = brain.tick(DT);
    // Not before the filter has weighed a scan round the new pose.
    assert!(!brain.driving(), "{out:?}");
    body.sense(&mut brain, 4);
    let out = brain.tick(4.0 * DT);
    assert!(brain.driving(), "{:?}", out.statuses);
    assert!(matches!(out.statuses[0], Status::Accepted(_)), "{out:?}");
}

#[test]
fn hostile_initial_poses_are_refused_or_tamed_without_a_panic() {
    let world = room();
    let truth = Pose::new(1.0, 2.0, 0.0);
    let diagonal = Matrix3::from_diagonal(&[0.01, 0.01, 0.01].into());
    let mut asymmetric = diagonal;
    asymmetric[(0, 1)] = 5.0;
    let hostile = [
        (
            Pose::new(f64::NAN, 2.0, 0.0),
            diagonal,
            InitialPose::Refused,
        ),
        (Pose::new(1e300, 2.0, 0.0), diagonal, InitialPose::Refused),
        (
            Pose::new(1.0, f64::INFINITY, 0.0),
            diagonal,
            InitialPose::Refused,
        ),
        (truth, -diagonal, InitialPose::CovarianceReplaced),
        (
            truth,
            Matrix3::repeat(f64::NAN),
            InitialPose::CovarianceReplaced,
        ),
        (
            truth,
            Matrix3::repeat(f64::INFINITY),
            InitialPose::CovarianceReplaced,
        ),
        (truth, diagonal * 1e300, InitialPose::CovarianceReplaced),
        (truth, asymmetric, InitialPose::CovarianceReplaced),
    ];
    for (pose, covariance, expected) in hostile {
        // Before the map, before odometry, and with both.
        let mut brain = Brain::new(localizing(None));
        assert_eq!(brain.set_initial_pose(pose, covariance), expected);
        brain.set_map(world.clone());
        assert_eq!(brain.set_initial_pose(pose, covariance), expected);
        let mut body = Body::new(world.clone(), truth);
        body.sense(&mut brain, 0);
        assert_eq!(brain.set_initial_pose(pose, covariance), expected);
        body.sense(&mut brain, 4);
        let _ = brain.tick(0.2);
        assert!(brain.pose().unwrap().is_finite());
        assert!(brain.map_to_odom().is_finite());
        if expected == InitialPose::CovarianceReplaced {
            assert!(brain.pose().unwrap().distance(&truth) < 0.15);
        }
    }
}

#[test]
fn map_to_odom_from_tf_is_ignored_while_localizing_and_taken_otherwise() {
    let world = room();
    let shift = Pose::new(0.5, 0.0, 0.0);
    let mut brain = Brain::new(localizing(Some(Initial::Pose {
        pose: Pose::new(1.0, 2.0, 0.0),
        std: [0.05; 3],
    })));
    brain.set_map(world.clone());
    brain.set_map_to_odom(shift);
    assert_eq!(brain.map_to_odom(), Pose::new(0.0, 0.0, 0.0));
    let mut plain = Brain::new(localizing(None).with_localization(false));
    plain.set_map(world);
    plain.set_map_to_odom(shift);
    assert_eq!(plain.map_to_odom(), shift);
    assert_eq!(plain.tick(0.0).map_to_odom, None);
    assert!(plain.localizer().is_none());
}
