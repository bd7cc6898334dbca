//! Steered sampling planners on Dubins curves: `rrt` (first solution, fast) and
//! `rrt-star` (anytime, asymptotically optimal rewiring).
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

use std::time::Instant;

use geometry::World;
use model::{Dubins, Pose, integrate};
use rand::Rng;

use crate::smooth::{dubins_segments, length, segments_free};
use crate::{Config, Edge, KdTree, PlanError, Problem, Segment, TreeNode};

/// What a steered planner found: the tree (goal node last) and the work done.
pub(crate) struct Grown {
    pub tree: Vec<TreeNode>,
    pub iterations: usize,
    /// Whether the goal node is present (last).
    pub reached: bool,
    /// Seconds from the start until the first path to the goal existed.
    pub first_solution: f64,
}

/// The longest collision-free prefix of `segments` from `start`, backed off `margin`
/// metres from the first contact.
fn free_prefix(
    world: &World,
    radius: f64,
    start: Pose,
    segments: &[Segment],
    margin: f64,
) -> Vec<Segment> {
    let mut out = Vec::with_capacity(segments.len());
    let mut p = start;
    for s in segments {
        match world.first_contact(p, s.command, s.duration, radius) {
            None => {
                out.push(*s);
                p = integrate(p, s.command, s.duration);
            }
            Some(t) => {
                let keep = t - margin / s.command.v.abs().max(1e-9);
                if keep > 0.0 {
                    out.push(Segment {
                        command: s.command,
                        duration: keep,
                    });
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

fn end_of(start: Pose, segments: &[Segment]) -> Pose {
    segments
        .iter()
        .fold(start, |p, s| integrate(p, s.command, s.duration))
}

fn sample<R: Rng + ?Sized>(rng: &mut R, world: &World, margin: f64, goal: Pose, bias: f64) -> Pose {
    if rng.random_bool(bias) {
        return goal;
    }
    let x = margin + rng.random::<f64>() * (world.width() - 2.0 * margin);
    let y = margin + rng.random::<f64>() * (world.height() - 2.0 * margin);
    let theta = (rng.random::<f64>() * 2.0 - 1.0) * std::f64::consts::PI;
    Pose::new(x, y, theta)
}

/// Dubins curve from `from` to `to` if it is collision-free.
fn connect(world: &World, radius: f64, rho: f64, from: Pose, to: Pose) -> Option<Vec<Segment>> {
    let d = Dubins::shortest(from, to, rho)?;
    let segs = dubins_segments(&d);
    segments_free(world, radius, from, &segs).map(|_| segs)
}

/// One accepted extension of a steered tree.
struct Extension {
    near: usize,
    segs: Vec<Segment>,
    length: f64,
    end: Pose,
}

/// Samples (with goal bias), steers the nearest node towards the sample by the shortest
/// Dubins curve for at most `extend` metres, backs off from any contact, and rejects
/// extensions that are too short or end on an existing node.
fn extend<R: Rng + ?Sized>(
    problem: &Problem<'_>,
    config: &Config,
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
    let wanted: Vec<Segment> = d
        .truncated(config.extend)
        .into_iter()
        .map(|(command, duration)| Segment { command, duration })
        .collect();
    let segs = free_prefix(world, radius, from, &wanted, MARGIN);
    let l = length(&segs);
    if l < MIN_EXTENSION {
        return None;
    }
    let end = end_of(from, &segs);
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

/// `rrt`: the first solution.
pub(crate) fn rrt<R: Rng + ?Sized>(
    problem: &Problem<'_>,
    config: &Config,
    rng: &mut R,
) -> Result<Grown, PlanError> {
    let started = Instant::now();
    let world = problem.world();
    let radius = problem.robot().inflation;
    let (start, goal) = (problem.start(), problem.goal());
    let rho = config.rho;
    let mut tree = vec![TreeNode {
        pose: start,
        parent: None,
        edge: Edge::Root,
        length: 0.0,
    }];
    let mut index = KdTree::new();
    index.insert([start.x, start.y], 0);
    if let Some(segs) = connect(world, radius, rho, start, goal) {
        let l = length(&segs);
        tree.push(TreeNode {
            pose: goal,
            parent: Some(0),
            edge: Edge::Curve { segments: segs },
            length: l,
        });
        return Ok(Grown {
            tree,
            iterations: 0,
            reached: true,
            first_solution: started.elapsed().as_secs_f64(),
        });
    }
    for it in 1..=config.max_iterations {
        let Some(Extension {
            near,
            segs,
            length: l,
            end,
        }) = extend(problem, config, &tree, &index, rng)
        else {
            continue;
        };
        let new = tree.len();
        tree.push(TreeNode {
            pose: end,
            parent: Some(near),
            edge: Edge::Curve { segments: segs },
            length: l,
        });
        index.insert([end.x, end.y], new);
        if let Some(segs) = connect(world, radius, rho, end, goal) {
            let l = length(&segs);
            tree.push(TreeNode {
                pose: goal,
                parent: Some(new),
                edge: Edge::Curve { segments: segs },
                length: l,
            });
            return Ok(Grown {
                tree,
                iterations: it,
                reached: true,
                first_solution: started.elapsed().as_secs_f64(),
            });
        }
    }
    Ok(Grown {
        tree,
        iterations: config.max_iterations,
        reached: false,
        first_solution: f64::NAN,
    })
}

/// `rrt-star`: grows and rewires until `star_iterations` (or the time budget) run out and
/// returns the best connection to the goal found.
pub(crate) fn rrt_star<R: Rng + ?Sized>(
    problem: &Problem<'_>,
    config: &Config,
    rng: &mut R,
) -> Result<Grown, PlanError> {
    let started = Instant::now();
    let world = problem.world();
    let radius = problem.robot().inflation;
    let (start, goal) = (problem.start(), problem.goal());
    let rho = config.rho;
    let mut tree = vec![TreeNode {
        pose: start,
        parent: None,
        edge: Edge::Root,
        length: 0.0,
    }];
    let mut cost = vec![0.0];
    let mut children: Vec<Vec<usize>> = vec![Vec::new()];
    let mut index = KdTree::new();
    index.insert([start.x, start.y], 0);
    // Candidate final edges: (node, curve to the goal, its length); the best is chosen
    // by the node's cost at the end, after all rewiring.
    let mut goal_edges: Vec<(usize, Vec<Segment>, f64)> = Vec::new();
    let mut first_solution = f64::NAN;
    if let Some(segs) = connect(world, radius, rho, start, goal) {
        let l = length(&segs);
        goal_edges.push((0, segs, l));
        first_solution = started.elapsed().as_secs_f64();
    }
    let mut iterations = 0;
    let gamma = 2.5 * (world.width() * world.height() / std::f64::consts::PI).sqrt();
    while iterations < config.star_iterations {
        if config.time_budget.is_some_and(|b| started.elapsed() >= b) {
            break;
        }
        iterations += 1;
        let Some(Extension {
            near,
            segs,
            length: l,
            end,
        }) = extend(problem, config, &tree, &index, rng)
        else {
            continue;
        };
        // Neighbours within the shrinking RRT* radius (in the plane; Dubins cost ≥ it).
        let n = tree.len() as f64;
        let r = (gamma * (n.ln().max(1.0) / n).sqrt()).min(3.0 * config.extend);
        let neighbours = index.within([end.x, end.y], r * r);
        // Choose the cheapest collision-free parent, by exact forward Dubins length.
        let mut parent = (near, segs, cost[near] + l);
        let mut candidates: Vec<(f64, usize, Dubins)> = neighbours
            .iter()
            .filter(|&&k| k != near)
            .filter_map(|&k| {
                Dubins::shortest(tree[k].pose, end, rho).map(|d| (cost[k] + d.length(), k, d))
            })
            .filter(|(c, _, _)| *c < parent.2)
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (c, k, d) in candidates {
            let s = dubins_segments(&d);
            if segments_free(world, radius, tree[k].pose, &s).is_some() {
                parent = (k, s, c);
                break;
            }
        }
        let new = tree.len();
        let (p, s, c) = parent;
        let edge_len = length(&s);
        tree.push(TreeNode {
            pose: end,
            parent: Some(p),
            edge: Edge::Curve { segments: s },
            length: edge_len,
        });
        cost.push(c);
        children.push(Vec::new());
        children[p].push(new);
        index.insert([end.x, end.y], new);
        // Rewire: neighbours reached more cheaply through the new node.
        for &k in &neighbours {
            if k == 0 || k == p {
                continue;
            }
            let Some(d) = Dubins::shortest(end, tree[k].pose, rho) else {
                continue;
            };
            let through = c + d.length();
            if through + 1e-9 >= cost[k] {
                continue;
            }
            let s = dubins_segments(&d);
            if segments_free(world, radius, end, &s).is_none() {
                continue;
            }
            let old = tree[k].parent.expect("not the root");
            children[old].retain(|&x| x != k);
            children[new].push(k);
            tree[k].parent = Some(new);
            tree[k].length = length(&s);
            tree[k].edge = Edge::Curve { segments: s };
            // Propagate the saving down the subtree.
            let delta = cost[k] - through;
            let mut stack = vec![k];
            while let Some(x) = stack.pop() {
                cost[x] -= delta;
                stack.extend(children[x].iter().copied());
            }
        }
        if let Some(s) = connect(world, radius, rho, end, goal) {
            let l = length(&s);
            goal_edges.push((new, s, l));
            if first_solution.is_nan() {
                first_solution = started.elapsed().as_secs_f64();
            }
        }
    }
    let Some((node, segs, l)) = goal_edges.into_iter().min_by(|a, b| {
        (cost[a.0] + a.2)
            .total_cmp(&(cost[b.0] + b.2))
            .then(a.0.cmp(&b.0))
    }) else {
        return Ok(Grown {
            tree,
            iterations,
            reached: false,
            first_solution,
        });
    };
    tree.push(TreeNode {
        pose: goal,
        parent: Some(node),
        edge: Edge::Curve { segments: segs },
        length: l,
    });
    Ok(Grown {
        tree,
        iterations,
        reached: true,
        first_solution,
    })
}
