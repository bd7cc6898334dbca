//! The estimate from a particle set: particles grouped into clusters of touching KLD bins
//! (as nav2_amcl's kd-tree clusters them), each cluster's weight, mean and covariance, and
//! the heaviest as the pose. When the map leaves more than one place that fits, the other
//! clusters stay visible as [`Hypothesis`]es and the [`Confidence`] says so, rather than
//! a confident wrong pose.

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

use model::{Pose, wrap_angle};
use nalgebra::{Matrix3, Vector3};

use crate::filter::{BIN_HEADINGS, BinHasher, Particle, bin};

/// A cluster's share of the weight from which it counts as a hypothesis.
pub const HYPOTHESIS_SHARE: f64 = 0.1;

/// The heaviest cluster's share from which the pose counts as found...
pub const LOCALIZED_SHARE: f64 = 0.9;

/// ...when its position spreads no more than this (m, standard deviation along its
/// widest axis)...
pub const LOCALIZED_POSITION_STD: f64 = 0.25;

/// ...and its heading no more than this (rad, standard deviation).
pub const LOCALIZED_HEADING_STD: f64 = 0.25;

/// One place the particles put the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Hypothesis {
    /// The weighted mean (the heading's circular mean).
    pub pose: Pose,
    /// Its share of the weight.
    pub weight: f64,
    /// The covariance of (x, y, θ), headings measured from the mean.
    pub covariance: Matrix3<f64>,
}

impl Hypothesis {
    /// The standard deviations of its position (along its widest axis, m) and heading
    /// (rad).
    pub fn spread(&self) -> [f64; 2] {
        spread(&self.covariance)
    }
}

/// The standard deviations of a covariance's position (widest axis) and heading.
pub(crate) fn spread(covariance: &Matrix3<f64>) -> [f64; 2] {
    let xy = covariance.fixed_view::<2, 2>(0, 0).into_owned();
    [
        xy.symmetric_eigenvalues().max().max(0.0).sqrt(),
        covariance[(2, 2)].max(0.0).sqrt(),
    ]
}

/// How far to trust the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Confidence {
    /// One cluster holds nearly all the weight, tightly.
    Localized,
    /// Several places fit: this many clusters each hold at least [`HYPOTHESIS_SHARE`].
    Ambiguous {
        /// How many.
        hypotheses: usize,
    },
    /// Spread out: still searching, or lost.
    Searching,
}

impl Confidence {
    /// The summary's and the status's spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            Confidence::Localized => "localized",
            Confidence::Ambiguous { .. } => "ambiguous",
            Confidence::Searching => "searching",
        }
    }
}

/// The filter's answer: the heaviest cluster, and what else it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The pose (the heaviest cluster's mean).
    pub pose: Pose,
    /// Its covariance.
    pub covariance: Matrix3<f64>,
    /// How far to trust it.
    pub confidence: Confidence,
    /// The clusters of at least [`HYPOTHESIS_SHARE`], heaviest first (at least one).
    pub hypotheses: Vec<Hypothesis>,
    /// How many particles there were.
    pub particles: usize,
}

/// Running sums of one cluster.
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    w: f64,
    x: f64,
    y: f64,
    cos: f64,
    sin: f64,
}

/// Groups `particles` into clusters and estimates the pose; `None` for an empty set.
pub fn estimate(particles: &[Particle]) -> Option<Estimate> {
    if particles.is_empty() {
        return None;
    }
    let (of, clusters) = label(particles);
    let mut sums = vec![Sums::default(); clusters];
    for (p, &c) in particles.iter().zip(&of) {
        let s = &mut sums[c];
        s.w += p.weight;
        s.x += p.weight * p.pose.x;
        s.y += p.weight * p.pose.y;
        s.cos += p.weight * p.pose.theta.cos();
        s.sin += p.weight * p.pose.theta.sin();
    }
    let total: f64 = sums.iter().map(|s| s.w).sum::<f64>().max(f64::MIN_POSITIVE);
    let means: Vec<Pose> = sums
        .iter()
        .map(|s| {
            let w = s.w.max(f64::MIN_POSITIVE);
            Pose::new(s.x / w, s.y / w, s.sin.atan2(s.cos))
        })
        .collect();
    let mut covariance = vec![Matrix3::zeros(); clusters];
    for (p, &c) in particles.iter().zip(&of) {
        let m = means[c];
        let d = Vector3::new(
            p.pose.x - m.x,
            p.pose.y - m.y,
            wrap_angle(p.pose.theta - m.theta),
        );
        covariance[c] += p.weight * d * d.transpose();
    }
    let mut order: Vec<usize> = (0..clusters).collect();
    // Heaviest first; equal weights keep the order the particles gave.
    order.sort_by(|&a, &b| sums[b].w.total_cmp(&sums[a].w).then(a.cmp(&b)));
    let hypothesis = |c: usize| {
        let m = covariance[c] / sums[c].w.max(f64::MIN_POSITIVE);
        Hypothesis {
            pose: means[c],
            weight: sums[c].w / total,
            // (w·a)·b and (w·b)·a differ in the last bit: exactly symmetric, the matrix
            // reads back from its upper triangle.
            covariance: (m + m.transpose()) * 0.5,
        }
    };
    let mut hypotheses: Vec<Hypothesis> = order
        .iter()
        .map(|&c| hypothesis(c))
        .take_while(|h| h.weight >= HYPOTHESIS_SHARE)
        .collect();
    if hypotheses.is_empty() {
        hypotheses.push(hypothesis(order[0]));
    }
    let best = &hypotheses[0];
    let confidence = judge(best, hypotheses.len());
    Some(Estimate {
        pose: best.pose,
        covariance: best.covariance,
        confidence,
        particles: particles.len(),
        hypotheses,
    })
}

/// The confidence in `best` among `count` hypotheses.
fn judge(best: &Hypothesis, count: usize) -> Confidence {
    let [widest, heading] = best.spread();
    if count >= 2 {
        Confidence::Ambiguous { hypotheses: count }
    } else if best.weight >= LOCALIZED_SHARE
        && widest <= LOCALIZED_POSITION_STD
        && heading <= LOCALIZED_HEADING_STD
    {
        Confidence::Localized
    } else {
        Confidence::Searching
    }
}

/// Each particle's cluster, and how many clusters: bins that touch (across a face, an
/// edge or a corner, headings wrapping round) are one cluster.
fn label(particles: &[Particle]) -> (Vec<usize>, usize) {
    let mut index: HashMap<(i64, i64, i64), usize, BuildHasherDefault<BinHasher>> =
        HashMap::default();
    let mut bins = Vec::new();
    let of_bin: Vec<usize> = particles
        .iter()
        .map(|p| {
            let b = bin(p.pose);
            *index.entry(b).or_insert_with(|| {
                bins.push(b);
                bins.len() - 1
            })
        })
        .collect();
    let mut parent: Vec<usize> = (0..bins.len()).collect();
    for (i, &(x, y, a)) in bins.iter().enumerate() {
        for dx in -1..=1 {
            for dy in -1..=1 {
                for da in -1..=1 {
                    let n = (x + dx, y + dy, (a + da).rem_euclid(BIN_HEADINGS));
                    if let Some(&j) = index.get(&n) {
                        union(&mut parent, i, j);
                    }
                }
            }
        }
    }
    // Clusters numbered in the order their first particle comes.
    let mut number = vec![usize::MAX; bins.len()];
    let mut clusters = 0;
    let of = of_bin
        .iter()
        .map(|&b| {
            let root = find(&mut parent, b);
            if number[root] == usize::MAX {
                number[root] = clusters;
                clusters += 1;
            }
            number[root]
        })
        .collect();
    (of, clusters)
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller root wins, so the labels do not depend on the order of unions.
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi] = lo;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, theta: f64, weight: f64) -> Particle {
        Particle {
            pose: Pose::new(x, y, theta),
            weight,
        }
    }

    #[test]
    fn two_separate_places_are_two_hypotheses_and_ambiguous() {
        let mut ps: Vec<Particle> = (0..50)
            .map(|i| at(1.0 + 0.002 * i as f64, 1.0, 0.1, 0.011))
            .collect();
        ps.extend((0..50).map(|i| at(5.0 + 0.002 * i as f64, 3.0, -3.1, 0.009)));
        let e = estimate(&ps).unwrap();
        assert_eq!(e.hypotheses.len(), 2);
        assert_eq!(e.confidence, Confidence::Ambiguous { hypotheses: 2 });
        assert!((e.hypotheses[0].weight - 0.55).abs() < 1e-9);
        assert!((e.pose.x - 1.049).abs() < 1e-9 && (e.pose.y - 1.0).abs() < 1e-12);
    }

    #[test]
    fn one_tight_cluster_across_the_heading_seam_is_localized() {
        // Headings either side of ±π: one cluster, mean at π, small spread.
        let ps: Vec<Particle> = (0..100)
            .map(|i| {
                let side = if i % 2 == 0 { 1.0 } else { -1.0 };
                at(
                    2.0 + 0.01 * (i % 5) as f64,
                    2.0,
                    side * (std::f64::consts::PI - 0.01),
                    0.01,
                )
            })
            .collect();
        let e = estimate(&ps).unwrap();
        assert_eq!(e.confidence, Confidence::Localized);
        assert_eq!(e.hypotheses.len(), 1);
        assert!(wrap_angle(e.pose.theta - std::f64::consts::PI).abs() < 1e-9);
        assert!(
            (e.covariance[(2, 2)] - 1e-4).abs() < 1e-9,
            "{}",
            e.covariance
        );
        assert!(
            (e.covariance[(0, 0)] - 2e-4).abs() < 1e-9,
            "{}",
            e.covariance
        );
    }
}
