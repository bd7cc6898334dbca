//! What a benchmark plans: each scenario's own start and goal, or pairs drawn in it, each
//! with its lower bound.

use std::path::PathBuf;

use planning::{PlanError, Pose, Problem};
use rayon::prelude::*;
use scenario::Scenario;

use crate::BenchError;

/// One start/goal pair to plan: the scenario's own, or one drawn.
#[derive(Debug, Clone)]
pub(crate) struct Case {
    pub scenario: usize,
    /// Index among the drawn pairs; `None` for the scenario's own start and goal.
    pub pair: Option<usize>,
    pub start: Pose,
    pub goal: Pose,
    /// Lower bound on the path length ([`planning::lower_bound`]).
    pub bound: Option<f64>,
    /// On a map, whether the connectivity check lets the pair through.
    pub connected: bool,
    /// The largest least clearance any path between the two can keep
    /// ([`planning::clearance::best_least_clearances`]; m).
    pub best_clearance: Option<f64>,
}

impl Case {
    pub(crate) fn problem<'s>(&self, s: &'s Scenario) -> Result<Problem<'s>, PlanError> {
        Problem::new(&s.world, s.robot, self.start, self.goal)
    }
}

/// What each scenario plans: its own start and goal, or `pairs` (count, seed) drawn in
/// it, with no bounds yet ([`bound`] gives them).
pub(crate) fn draw(
    scenarios: &[Scenario],
    files: &[PathBuf],
    pairs: Option<(usize, u64)>,
) -> Result<Vec<Case>, BenchError> {
    let mut cases = Vec::new();
    for (i, s) in scenarios.iter().enumerate() {
        match pairs {
            None => cases.push((i, None, s.start, s.goal)),
            Some((n, seed)) => {
                let drawn = planning::pairs::draw(&s.world, s.robot.inflation, n, seed).map_err(
                    |source| BenchError::Draw {
                        file: files[i].clone(),
                        source,
                    },
                )?;
                cases.extend(
                    drawn
                        .into_iter()
                        .enumerate()
                        .map(|(k, pair)| (i, Some(k), pair.start, pair.goal)),
                );
            }
        }
    }
    Ok(cases
        .into_iter()
        .map(|(scenario, pair, start, goal)| Case {
            scenario,
            pair,
            start,
            goal,
            bound: None,
            connected: false,
            best_clearance: None,
        })
        .collect())
}

/// Bounds the cases `case` picks (their lower bound and connectivity; in parallel: on a
/// 100 m map each is a grid search), and the best clearances of every case of the
/// scenarios `scenario` picks (one sweep per scenario). A shard bounds its share of them.
pub(crate) fn bound(
    scenarios: &[Scenario],
    cases: &mut [Case],
    case: &(dyn Fn(usize) -> bool + Sync),
    scenario: &(dyn Fn(usize) -> bool + Sync),
) {
    cases
        .par_iter_mut()
        .enumerate()
        .filter(|(c, _)| case(*c))
        .for_each(|(_, c)| {
            let s = &scenarios[c.scenario];
            let problem = Problem::new(&s.world, s.robot, c.start, c.goal).ok();
            c.bound = problem.as_ref().and_then(planning::lower_bound);
            // A room has no connectivity labels; there the lower bound's search says
            // whether any way joins the two.
            c.connected = c.bound.is_some() && problem.is_some_and(|p| p.region().is_ok());
        });
    best_clearances(scenarios, cases, scenario);
}

/// Each case's best least clearance, for the scenarios `which` picks: one lattice sweep
/// per scenario for all its pairs. A world too large for the sweep leaves them unknown.
fn best_clearances(
    scenarios: &[Scenario],
    cases: &mut [Case],
    which: &(dyn Fn(usize) -> bool + Sync),
) {
    let best: Vec<Vec<Option<f64>>> = scenarios
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            if !which(i) {
                return Vec::new();
            }
            let pairs: Vec<([f64; 2], [f64; 2])> = cases
                .iter()
                .filter(|c| c.scenario == i)
                .map(|c| ([c.start.x, c.start.y], [c.goal.x, c.goal.y]))
                .collect();
            planning::clearance::best_least_clearances(&s.world, s.robot.inflation, &pairs)
                .unwrap_or_else(|_| vec![None; pairs.len()])
        })
        .collect();
    let mut next = vec![0usize; scenarios.len()];
    for c in cases {
        if which(c.scenario) {
            c.best_clearance = best[c.scenario][next[c.scenario]];
            next[c.scenario] += 1;
        }
    }
}
