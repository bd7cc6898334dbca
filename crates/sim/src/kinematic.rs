//! The kinematic backend: the exact unicycle, driven by wheels that lag, are limited in
//! speed and acceleration, and may slip on the ground.

use geometry::World;
use model::{Command, Pose, Robot, integrate};
use rand_chacha::ChaCha8Rng;

use crate::actuator::{DriveFaults, MotorConfig, Motors};
use crate::odometry::normal;
use crate::{Plant, StepOutcome};

#[derive(Debug, Clone)]
pub(crate) struct Kinematic {
    robot: Robot,
    pose: Pose,
    motors: Motors,
    angles: (f64, f64),
    substeps: usize,
    slip: f64,
    /// Scratch: the constant-command pieces of the last period, for the contact check.
    pieces: Vec<(Pose, Command, f64)>,
    /// Largest |ground − rim| speed of either wheel (m/s).
    peak_slip: f64,
}

impl Kinematic {
    pub fn new(robot: Robot, start: Pose, motor: MotorConfig, slip: f64, substeps: usize) -> Self {
        // With instant motors and no slip a whole period is one exact arc.
        let substeps = if motor.is_ideal() && slip == 0.0 {
            1
        } else {
            substeps.max(1)
        };
        Self {
            robot,
            pose: start,
            motors: Motors::new(motor, robot),
            angles: (0.0, 0.0),
            substeps,
            slip,
            pieces: Vec::new(),
            peak_slip: 0.0,
        }
    }
}

impl Plant for Kinematic {
    fn pose(&self) -> Pose {
        self.pose
    }

    fn wheel_angles(&self) -> (f64, f64) {
        self.angles
    }

    fn peak_slip(&self) -> (f64, f64) {
        (self.peak_slip, 0.0)
    }

    fn set_drive_faults(&mut self, faults: DriveFaults) {
        self.motors.faults = faults;
    }

    fn carry(&mut self, pose: Pose) {
        self.pose = pose;
        self.motors.stop();
    }

    fn velocity(&self) -> Command {
        self.robot
            .command_from_wheels(self.motors.speeds.0, self.motors.speeds.1)
    }

    fn step(
        &mut self,
        command: Command,
        dt: f64,
        world: &World,
        rng: &mut ChaCha8Rng,
    ) -> StepOutcome {
        self.motors.command(command);
        let (er, el) = if self.slip > 0.0 {
            (self.slip * normal(rng), self.slip * normal(rng))
        } else {
            (0.0, 0.0)
        };
        let h = dt / self.substeps as f64;
        let start = self.pose;
        self.pieces.clear();
        let mut travelled = 0.0;
        for _ in 0..self.substeps {
            self.motors.advance(h);
            let (wr, wl) = self.motors.speeds;
            let r = self.robot.wheel_radius;
            self.peak_slip = self
                .peak_slip
                .max((er * wr * r).abs())
                .max((el * wl * r).abs());
            self.angles.0 += wr * h;
            self.angles.1 += wl * h;
            // The ground moves (1 + ε) times as far as the wheel's rim.
            let ground = self
                .robot
                .command_from_wheels(wr * (1.0 + er), wl * (1.0 + el));
            self.pieces.push((self.pose, ground, h));
            travelled += ground.v.abs() * h;
            self.pose = integrate(self.pose, ground, h);
        }
        // Nothing is reachable beyond the distance travelled: skip the exact check when
        // the footprint starts farther than that from everything (the map's lower bound
        // suffices to rule contact out).
        let clearance = world.clearance(start.x, start.y, self.robot.footprint_radius);
        let mut contact = None;
        if clearance <= travelled + geometry::CONTACT_EPS {
            let mut t0 = 0.0;
            for &(p, c, h) in &self.pieces {
                // On a map the bound alone would call a robot a tenth of a metre clear of
                // a coarse wall touching it: contact is confirmed exactly.
                if let Some(tc) = world.first_contact_exact(p, c, h, self.robot.footprint_radius) {
                    contact = Some(t0 + tc);
                    break;
                }
                t0 += h;
            }
        }
        StepOutcome { contact }
    }
}
