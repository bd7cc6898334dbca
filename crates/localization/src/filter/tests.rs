//! Low-variance resampling draws each particle its share.
use super::*;
use rand::SeedableRng;

fn particles(weights: &[f64]) -> Vec<Particle> {
    weights
        .iter()
        .enumerate()
        .map(|(i, &w)| Particle {
            pose: Pose::new(i as f64, 0.0, 0.0),
            weight: w,
        })
        .collect()
}

#[test]
fn low_variance_resampling_draws_each_particle_its_share() {
    let weights = [0.5, 0.25, 0.125, 0.125, 0.0];
    let from = particles(&weights);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for n in [1, 7, 8, 100, 1001] {
        let mut into = Vec::new();
        systematic(&from, n, &mut rng, &mut into);
        assert_eq!(into.len(), n);
        for (i, w) in weights.iter().enumerate() {
            let count = into.iter().filter(|p| p.pose.x == i as f64).count() as f64;
            let share = w * n as f64;
            assert!(
                count >= share.floor() && count <= share.ceil(),
                "{n} {i} {count}"
            );
        }
    }
}
