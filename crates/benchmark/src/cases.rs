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
}

impl Case {
    pub(crate) fn problem<'s>(&self, s: &'s Scenario) -> Result<Problem<'s>, PlanError> {
        Problem::new(&s.world, s.robot, self.start, self.goal)
    }
}

/// What each scenario plans: its own start and goal, or `pairs` (count, seed) drawn in
/// it, each with its lower bound (computed in parallel: on a 100 m map each is a grid
/// search).
pub(crate) fn cases(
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
        .into_par_iter()
        .map(|(scenario, pair, start, goal)| {
            let s = &scenarios[scenario];
            let problem = Problem::new(&s.world, s.robot, start, goal).ok();
            let bound = problem.as_ref().and_then(planning::lower_bound);
            // A room has no connectivity labels; there the lower bound's search says
            // whether any way joins the two.
            let connected = bound.is_some() && problem.is_some_and(|p| p.region().is_ok());
            Case {
                scenario,
                pair,
                start,
                goal,
                bound,
                connected,
            }
        })
        .collect())
}
