//! Steering on Dubins curves: what the steered planners (`rrt` and `rrt-star`) share. It
//! names neither, so they depend on it and not the other way round.
//!
//! Both steer with the exact shortest Dubins curve of radius ρ from a tree node towards
//! the sample, driven until it would touch something or has gone `extend` metres, sample
//! the goal pose with probability `goal_bias`, and try an exact Dubins connection to the
//! goal pose (heading included) from every new node.
//!
//! Dubins distance is asymmetric: the curve from a to b is not the curve from b to a
//! reversed, because the car only drives forward. Every cost here is the length of the
//! curve in the direction the robot will drive it — parent to child when choosing a
//! parent, new node to neighbour when rewiring — never a symmetric stand-in.

use geometry::World;
use model::{Dubins, Motion, Pose, integrate};
use planner_core::turning::{time_cost as cost, turn_and_drive, turn_drive_turn};
use planner_core::{PlanError, Problem, Region, TreeNode};
use rand::{Rng, RngExt};

use crate::{KdTree, SteeredConfig};

/// The longest collision-free prefix of `motions` from `start`, backed off `margin`
/// metres from the first contact.
fn free_prefix(
    world: &World,
    radius: f64,
    start: Pose,
    motions: &[Motion],
    margin: f64,
) -> Vec<Motion> {
    let mut out = Vec::with_capacity(motions.len());
    let mut p = start;
    for s in motions {
        match world.first_contact(p, s.command, s.duration, radius) {
            None => {
                out.push(*s);
                p = integrate(p, s.command, s.duration);
            }
            Some(t) => {
                let keep = t - margin / s.command.v.abs().max(1e-9);
                if keep > 0.0 {
                    out.push(Motion::new(s.command, keep));
                } else {
                    // Back off into the previous piece instead.
                    let mut need = -keep * s.command.v.abs();
                    while need > 0.0 {
                        let Some(last) = out.last_mut() else { break };
                        let len = last.command.v.abs() * last.duration;
                        if len > need {
                            last.duration -= need / last.command.v.abs();
                            need = 0.0;
                        } else {
                            need -= len;
                            out.pop();
                        }
                    }
                }
                break;
            }
        }
    }
    out
}

/// Where [`extend`] draws its samples: the room, or on a map the rectangle of the start's
/// part of the free space, rejecting samples outside that part.
pub(crate) struct Sampler {
    low: [f64; 2],
    high: [f64; 2],
    region: Option<Region>,
}

/// Draws before a map sampler settles for a sample outside the start's region.
const REJECTIONS: usize = 64;

impl Sampler {
    pub(crate) fn new(problem: &Problem<'_>) -> Result<Self, PlanError> {
        let world = problem.world();
        let m = problem.radius();
        let [ox, oy] = world.origin();
        let (low, high) = (
            [ox + m, oy + m],
            [ox + world.width() - m, oy + world.height() - m],
        );
        Ok(match problem.region()? {
            None => Self {
                low,
                high,
                region: None,
            },
            Some(r) => Self {
                low: [low[0].max(r.low[0]), low[1].max(r.low[1])],
                high: [high[0].min(r.high[0]), high[1].min(r.high[1])],
                region: Some(r),
            },
        })
    }

    /// RRT*'s neighbourhood constant: it scales with the free space's measure, the room's
    /// area, or on a map the rectangle of the start's region.
    pub(crate) fn rewire_gamma(&self, world: &World) -> f64 {
        let area = match self.region {
            Some(_) => (self.high[0] - self.low[0]) * (self.high[1] - self.low[1]),
            None => world.width() * world.height(),
        };
        2.5 * (area / std::f64::consts::PI).sqrt()
    }

    fn sample<R: Rng + ?Sized>(&self, rng: &mut R, goal: Pose, bias: f64) -> Pose {
        if rng.random_bool(bias) {
            return goal;
        }
        let mut draw = || {
            let x = self.low[0] + rng.random::<f64>() * (self.high[0] - self.low[0]);
            let y = self.low[1] + rng.random::<f64>() * (self.high[1] - self.low[1]);
            let theta = (rng.random::<f64>() * 2.0 - 1.0) * std::f64::consts::PI;
            Pose::new(x, y, theta)
        };
        let mut q = draw();
        if let Some(region) = &self.region {
            for _ in 0..REJECTIONS {
                if region.contains(q.x, q.y) {
                    break;
                }
                q = draw();
            }
        }
        q
    }
}

/// The cheaper collision-free way from `from` to the pose `to`: the shortest Dubins
/// curve, or turning in place to face `to`, driving straight and turning to its heading.
pub(crate) fn connect(
    world: &World,
    radius: f64,
    rho: f64,
    from: Pose,
    to: Pose,
) -> Option<Vec<Motion>> {
    let dubins: Option<Vec<Motion>> =
        Dubins::shortest(from, to, rho).map(|d| d.motions().collect());
    let turning = turn_drive_turn(from, to);
    let mut options: Vec<Vec<Motion>> = dubins.into_iter().chain([turning]).collect();
    options.sort_by(|a, b| cost(a, rho).total_cmp(&cost(b, rho)));
    options
        .into_iter()
        .find(|segs| world.motions_contact(from, segs, radius).is_none())
}

/// One accepted extension of a steered tree.
pub(crate) struct Extension {
    pub near: usize,
    pub segs: Vec<Motion>,
    pub length: f64,
    pub end: Pose,
}

/// Samples (with goal bias), steers the nearest node towards the sample by the shortest
/// Dubins curve for at most `extend` metres, backs off from any contact, and rejects
/// extensions that are too short or end on an existing node.
pub(crate) fn extend<R: Rng + ?Sized>(
    problem: &Problem<'_>,
    config: &SteeredConfig,
    tree: &[TreeNode],
    index: &KdTree,
    sampler: &Sampler,
    rng: &mut R,
) -> Option<Extension> {
    let world = problem.world();
    let radius = problem.robot().inflation;
    let q = sampler.sample(rng, problem.goal(), config.goal_bias);
    let (near, _) = index.nearest([q.x, q.y]).expect("the tree holds its root");
    let from = tree[near].pose;
    // The Dubins curve first, as a car would steer; when it is blocked at once (a node
    // facing a wall, a dead end), the base turns in place towards the sample and drives.
    let rho = config.rho;
    let dubins = Dubins::shortest(from, q, rho).map(|d| d.truncated(config.extend));
    let turning = turn_and_drive(from, [q.x, q.y], config.extend);
    let segs = dubins
        .iter()
        .chain([&turning])
        .map(|wanted| free_prefix(world, radius, from, wanted, MARGIN))
        .find(|segs| model::length(segs) >= MIN_EXTENSION)?;
    let l = cost(&segs, rho);
    let end = model::drive(from, &segs);
    let dup2 = config.duplicate_distance * config.duplicate_distance;
    if index
        .nearest([end.x, end.y])
        .is_some_and(|(_, d2)| d2 < dup2)
    {
        return None;
    }
    Some(Extension {
        near,
        segs,
        length: l,
        end,
    })
}

/// Backing-off distance from a contact when an extension is cut short (m).
const MARGIN: f64 = 0.02;
/// Extensions shorter than this are not worth a node (m).
const MIN_EXTENSION: f64 = 0.05;
