//! Steering on Dubins curves, shared by [`crate::rrt`] and [`crate::rrt_star`].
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
use planner_core::{Problem, TreeNode};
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

fn sample<R: Rng + ?Sized>(rng: &mut R, world: &World, margin: f64, goal: Pose, bias: f64) -> Pose {
    if rng.random_bool(bias) {
        return goal;
    }
    let [ox, oy] = world.origin();
    let x = ox + margin + rng.random::<f64>() * (world.width() - 2.0 * margin);
    let y = oy + margin + rng.random::<f64>() * (world.height() - 2.0 * margin);
    let theta = (rng.random::<f64>() * 2.0 - 1.0) * std::f64::consts::PI;
    Pose::new(x, y, theta)
}

/// Dubins curve from `from` to `to` if it is collision-free.
pub(crate) fn connect(
    world: &World,
    radius: f64,
    rho: f64,
    from: Pose,
    to: Pose,
) -> Option<Vec<Motion>> {
    let d = Dubins::shortest(from, to, rho)?;
    let segs: Vec<Motion> = d.motions().collect();
    world.motions_free(from, &segs, radius).map(|_| segs)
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
    rng: &mut R,
) -> Option<Extension> {
    let world = problem.world();
    let radius = problem.robot().inflation;
    let q = sample(rng, world, radius, problem.goal(), config.goal_bias);
    let (near, _) = index.nearest([q.x, q.y]).expect("the tree holds its root");
    let from = tree[near].pose;
    let d = Dubins::shortest(from, q, config.rho)?;
    let wanted = d.truncated(config.extend);
    let segs = free_prefix(world, radius, from, &wanted, MARGIN);
    let l = model::length(&segs);
    if l < MIN_EXTENSION {
        return None;
    }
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
