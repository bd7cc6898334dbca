//! The dynamic backend: a rigid-body simulation on rapier2d (top-down, no gravity in the
//! plane), in which the robot is pushed by the forces its two tyres make on the floor.
//!
//! # Model
//! - **Chassis**: one rigid body with the Waffle's mass (1.8 kg, ROBOTIS e-manual) and the
//!   yaw inertia of a uniform 0.281 × 0.306 m block, I = m (L² + W²) / 12 = 0.0259 kg m²,
//!   its centre of mass on the wheel axle. Its collider is the footprint disk (0.22 m), so
//!   touching an obstacle or wall is a real contact that the solver resolves; it is
//!   reported as a collision.
//! - **Wheels**: two, at (0, ±d/2) in the body frame, each a rotor with effective inertia
//!   `wheel_inertia` (wheel plus the servo's rotor seen through its 212.6:1 gearbox) driven by
//!   a velocity servo: torque = clamp(K (ω_set − ω), ±`torque_limit`), with K chosen so the
//!   loaded wheel settles with the motor time constant of [`crate::MotorConfig`]. The set
//!   point goes through the same latency and acceleration limit as in the kinematic backend.
//! - **Tyres**: a linear slip model inside a friction circle. Longitudinal force
//!   F_x = C_x (r ω − v_x), lateral F_y = −C_y v_y, with v the floor velocity of the contact
//!   point; when |F| exceeds μ N (N = the wheel's share of the weight) it is scaled onto the
//!   circle and the tyre slides. So the wheels slip under hard acceleration and in tight
//!   fast turns, and odometry (which counts wheel rotation) drifts from the truth.
//!   The wheel's spin is integrated implicitly in the slip force, which is stiff.
//! - **Tyre radii** differ from the nominal radius odometry assumes by
//!   `tyre_radius_error`, so odometry drifts even without slip.
//! - Sources: mass, wheel radius and separation from the TurtleBot3 e-manual; the XM430-W210's
//!   stall torque is 3 N m at 12 V, of which `torque_limit` allows half continuously; the
//!   friction coefficient (0.9) and slip stiffnesses are typical of rubber on a hard floor
//!   and are configurable.

use geometry::{ObstacleKind, World};
use model::{Command, Pose, Robot};
use rand_chacha::ChaCha8Rng;
use rapier2d_f64::prelude::*;

use crate::actuator::{DriveFaults, MotorConfig, Motors};
use crate::{Plant, StepOutcome};

/// Physical parameters of the dynamic backend.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicConfig {
    /// Robot mass (kg).
    pub mass: f64,
    /// Yaw moment of inertia (kg m²).
    pub inertia: f64,
    /// Effective rotational inertia of one wheel with its drive train (kg m²).
    pub wheel_inertia: f64,
    /// Largest motor torque at the wheel (N m).
    pub torque_limit: f64,
    /// Tyre–floor friction coefficient μ.
    pub friction: f64,
    /// Longitudinal slip stiffness C_x (N per m/s of slip velocity).
    pub longitudinal_stiffness: f64,
    /// Lateral stiffness C_y (N per m/s of sideways velocity).
    pub lateral_stiffness: f64,
    /// Share of the weight on the two drive wheels (the rest is on the casters).
    pub drive_load: f64,
    /// Relative error of each tyre's rolling radius against the nominal one odometry uses
    /// (right, left): load and wear make real tyres differ by a few tenths of a percent,
    /// the classic systematic odometry error (Borenstein's UMBmark). 0 by default: the
    /// odometry is calibrated, and drift comes from slip and encoder noise.
    pub tyre_radius_error: (f64, f64),
}

/// A map's blocking cells as one voxel collider in the map's frame. Only cells on the
/// edge of a blocked region are kept: a body can only reach the inside through them.
fn map_voxels(map: &geometry::GridObstacles) -> Option<ColliderBuilder> {
    let g = map.grid();
    let (cols, rows) = (g.cols() as i64, g.rows() as i64);
    let blocked = |c: i64, r: i64| {
        c < 0 || r < 0 || c >= cols || r >= rows || map.blocks(c as usize, r as usize)
    };
    let mut keys = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            let edge = [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|&(dc, dr)| !blocked(c + dc, r + dr));
            if blocked(c, r) && edge {
                keys.push(IVector::new(c as _, r as _));
            }
        }
    }
    (!keys.is_empty()).then(|| {
        let s = g.resolution();
        ColliderBuilder::voxels(v2(s, s), &keys)
    })
}

/// The walls, the map and the obstacles as fixed colliders.
fn add_statics(physics: &mut PhysicsWorld, world: &World) {
    // Walls: thick slabs just outside the room.
    let (w, h, t) = (world.width(), world.height(), 1.0);
    let [ox, oy] = world.origin();
    for (cx, cy, hx, hy) in [
        (w / 2.0, -t / 2.0, w / 2.0 + t, t / 2.0),
        (w / 2.0, h + t / 2.0, w / 2.0 + t, t / 2.0),
        (-t / 2.0, h / 2.0, t / 2.0, h / 2.0 + t),
        (w + t / 2.0, h / 2.0, t / 2.0, h / 2.0 + t),
    ] {
        physics.insert(
            RigidBodyBuilder::fixed().translation(v2(ox + cx, oy + cy)),
            ColliderBuilder::cuboid(hx, hy),
        );
    }
    if let Some(collider) = world.map().and_then(map_voxels) {
        physics.insert(
            RigidBodyBuilder::fixed().translation(v2(ox, oy)),
            collider.friction(0.5).restitution(0.0),
        );
    }
    for o in world.obstacles() {
        let (body, collider) = match o.kind() {
            ObstacleKind::Cylinder { center, radius } => (
                RigidBodyBuilder::fixed().translation(v2(center[0], center[1])),
                ColliderBuilder::ball(*radius),
            ),
            ObstacleKind::Box { center, size, yaw } => (
                RigidBodyBuilder::fixed()
                    .translation(v2(center[0], center[1]))
                    .rotation(*yaw),
                ColliderBuilder::cuboid(size[0] / 2.0, size[1] / 2.0),
            ),
            ObstacleKind::Polygon { vertices } => {
                let pts: Vec<Vector> = vertices.iter().map(|v| v2(v[0], v[1])).collect();
                let Some(c) = ColliderBuilder::convex_polyline(pts) else {
                    continue;
                };
                (RigidBodyBuilder::fixed(), c)
            }
        };
        physics.insert(body, collider.friction(0.5).restitution(0.0));
    }
}

impl DynamicConfig {
    /// TurtleBot3 Waffle on a hard floor (sources in the module documentation).
    pub const WAFFLE: Self = Self {
        mass: 1.8,
        inertia: 1.8 * (0.281 * 0.281 + 0.306 * 0.306) / 12.0,
        wheel_inertia: 1.0e-3,
        torque_limit: 1.5,
        friction: 0.9,
        longitudinal_stiffness: 300.0,
        lateral_stiffness: 300.0,
        drive_load: 0.9,
        tyre_radius_error: (0.0, 0.0),
    };
}

const GRAVITY: f64 = 9.81;

pub(crate) struct Dynamic {
    robot: Robot,
    params: DynamicConfig,
    physics: PhysicsWorld,
    body: RigidBodyHandle,
    collider: ColliderHandle,
    motors: Motors,
    /// Wheel angular speeds (right, left), rad/s, and angles, rad.
    spin: (f64, f64),
    angles: (f64, f64),
    gain: f64,
    substeps: usize,
    /// Largest longitudinal slip speed |r ω − v_x| and sideways skid speed |v_y| seen at
    /// either tyre (m/s).
    peak_slip: (f64, f64),
}

impl std::fmt::Debug for Dynamic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dynamic")
            .field("pose", &self.pose())
            .field("spin", &self.spin)
            .finish_non_exhaustive()
    }
}

fn v2(x: f64, y: f64) -> Vector {
    Vector::new(x, y)
}

impl Dynamic {
    pub fn new(
        robot: Robot,
        start: Pose,
        motor: MotorConfig,
        params: DynamicConfig,
        world: &World,
        substeps: usize,
    ) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = v2(0.0, 0.0);
        physics.integration_parameters.dt = 1.0; // set per step below
        add_statics(&mut physics, world);
        let chassis = RigidBodyBuilder::dynamic()
            .translation(v2(start.x, start.y))
            .rotation(start.theta)
            .additional_mass_properties(MassProperties::new(
                v2(0.0, 0.0),
                params.mass,
                params.inertia,
            ));
        let (body, collider) = physics.insert(
            chassis,
            ColliderBuilder::ball(robot.footprint_radius)
                .density(0.0)
                .friction(0.5)
                .restitution(0.0),
        );
        // Servo gain for the motor time constant with the wheel carrying half the robot.
        let loaded = params.wheel_inertia + robot.wheel_radius.powi(2) * params.mass / 2.0;
        let tau = motor.time_constant.max(0.005);
        let gain = loaded / tau;
        // The servo loop itself gives the lag; the set point keeps latency and the
        // acceleration limit.
        let profile = MotorConfig {
            time_constant: 0.0,
            ..motor
        };
        Self {
            robot,
            params,
            physics,
            body,
            collider,
            motors: Motors::new(profile, robot),
            spin: (0.0, 0.0),
            angles: (0.0, 0.0),
            gain,
            substeps: substeps.max(1),
            peak_slip: (0.0, 0.0),
        }
    }

    /// One wheel: servo torque, implicit spin update, tyre force (world frame) at `point`.
    fn wheel(
        &mut self,
        spin: f64,
        setpoint: f64,
        radius_error: f64,
        point: Vector,
        heading: Vector,
        h: f64,
    ) -> (f64, Vector) {
        let p = &self.params;
        let r = self.robot.wheel_radius * (1.0 + radius_error);
        let body = &self.physics.bodies[self.body];
        let v = body.velocity_at_point(point);
        let lateral = v2(-heading.y, heading.x);
        let (vx, vy) = (v.dot(heading), v.dot(lateral));
        let torque = (self.gain * (setpoint - spin)).clamp(-p.torque_limit, p.torque_limit);
        let cx = p.longitudinal_stiffness;
        // J ω' = J ω + h (τ − r C_x (r ω' − v_x)), solved for ω'.
        let mut next = (p.wheel_inertia * spin + h * (torque + r * cx * vx))
            / (p.wheel_inertia + h * r * r * cx);
        let mut fx = cx * (r * next - vx);
        let mut fy = -p.lateral_stiffness * vy;
        let limit = p.friction * p.drive_load * p.mass * GRAVITY / 2.0;
        let f = fx.hypot(fy);
        if f > limit {
            // Sliding: the force sits on the friction circle and the wheel spins freely
            // against it.
            fx *= limit / f;
            fy *= limit / f;
            next = spin + h * (torque - r * fx) / p.wheel_inertia;
        }
        self.peak_slip.0 = self.peak_slip.0.max((r * next - vx).abs());
        self.peak_slip.1 = self.peak_slip.1.max(vy.abs());
        (next, heading * fx + lateral * fy)
    }
}

impl Plant for Dynamic {
    fn pose(&self) -> Pose {
        let b = &self.physics.bodies[self.body];
        let t = b.translation();
        Pose::new(t.x, t.y, b.rotation().angle())
    }

    fn wheel_angles(&self) -> (f64, f64) {
        self.angles
    }

    fn peak_slip(&self) -> (f64, f64) {
        self.peak_slip
    }

    fn set_drive_faults(&mut self, faults: DriveFaults) {
        self.motors.faults = faults;
    }

    fn carry(&mut self, pose: Pose) {
        let b = &mut self.physics.bodies[self.body];
        b.set_translation(v2(pose.x, pose.y), true);
        b.set_rotation(rotation_from_angle(pose.theta), true);
        b.set_linvel(v2(0.0, 0.0), true);
        b.set_angvel(0.0, true);
        self.motors.stop();
        self.spin = (0.0, 0.0);
    }

    fn velocity(&self) -> Command {
        let b = &self.physics.bodies[self.body];
        let theta = b.rotation().angle();
        let v = b.linvel();
        Command::new(v.x * theta.cos() + v.y * theta.sin(), b.angvel())
    }

    fn step(
        &mut self,
        command: Command,
        dt: f64,
        world: &World,
        _rng: &mut ChaCha8Rng,
    ) -> StepOutcome {
        self.motors.command(command);
        let h = dt / self.substeps as f64;
        self.physics.integration_parameters.dt = h;
        let half = self.robot.wheel_separation / 2.0;
        let mut contact = None;
        for k in 0..self.substeps {
            self.motors.advance(h);
            let (sp_r, sp_l) = self.motors.speeds;
            let pose = self.pose();
            let heading = v2(pose.theta.cos(), pose.theta.sin());
            let left = v2(-heading.y, heading.x);
            let centre = v2(pose.x, pose.y);
            let (pr, pl) = (centre - left * half, centre + left * half);
            let (er, el) = self.params.tyre_radius_error;
            let (wr, fr) = self.wheel(self.spin.0, sp_r, er, pr, heading, h);
            let (wl, fl) = self.wheel(self.spin.1, sp_l, el, pl, heading, h);
            self.angles.0 += 0.5 * (self.spin.0 + wr) * h;
            self.angles.1 += 0.5 * (self.spin.1 + wl) * h;
            self.spin = (wr, wl);
            let body = &mut self.physics.bodies[self.body];
            body.reset_forces(true);
            body.add_force_at_point(fr, pr, true);
            body.add_force_at_point(fl, pl, true);
            self.physics.step();
            if contact.is_none() {
                let p = self.pose();
                let touching = self
                    .physics
                    .contact_pairs_with(self.collider)
                    .any(|c| c.has_any_active_contact());
                if touching || world.exact_clearance(p.x, p.y, self.robot.footprint_radius) < 0.0 {
                    contact = Some((k + 1) as f64 * h);
                }
            }
        }
        StepOutcome { contact }
    }
}
