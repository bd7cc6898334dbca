//! How many particles the filter keeps: KLD sampling's bound (Fox 2003) from the bins
//! the particles fill, and when the recovery adds particles from elsewhere.

use crate::LocalizationError;

/// How many particles to keep, and when to add random ones (nav2_amcl's names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Fewest particles.
    pub min_particles: usize,
    /// Most particles (once localized; global localization may use more).
    pub max_particles: usize,
    /// KLD sampling's bound on the error of the sampled distribution: `pf_err`.
    pub pf_err: f64,
    /// The probability that the error stays under `pf_err`: `pf_z`.
    pub pf_z: f64,
    /// Rate of the long-run average of the likelihood: `recovery_alpha_slow` (0: off).
    pub alpha_slow: f64,
    /// Rate of the short-run average: `recovery_alpha_fast`.
    pub alpha_fast: f64,
}

impl Sampling {
    /// nav2_amcl's counts and KLD bounds, recovery off as nav2 ships it.
    pub const NAV2: Self = Self {
        min_particles: 500,
        max_particles: 2000,
        pf_err: 0.05,
        pf_z: 0.99,
        alpha_slow: 0.0,
        alpha_fast: 0.0,
    };

    /// diffbot's: nav2_amcl's counts and bounds with recovery on, at the rates Thrun,
    /// Burgard and Fox suggest (0.001 and 0.1).
    pub const DEFAULT: Self = Self {
        alpha_slow: 0.001,
        alpha_fast: 0.1,
        ..Self::NAV2
    };

    /// Checks every setting.
    ///
    /// # Errors
    /// [`LocalizationError`] naming the field.
    pub fn validate(&self) -> Result<(), LocalizationError> {
        let max = crate::LocalizationConfig::MAX_PARTICLES;
        if self.min_particles == 0
            || self.min_particles > self.max_particles
            || self.max_particles > max
        {
            return Err(LocalizationError::Conflict(format!(
                "min_particles = {} and max_particles = {}: they need 1 ≤ min ≤ max ≤ {max}",
                self.min_particles, self.max_particles
            )));
        }
        model::positive("pf_err", self.pf_err)?;
        if !(self.pf_z > 0.5 && self.pf_z < 1.0) {
            return Err(LocalizationError::Conflict(format!(
                "pf_z = {}: it is a probability between 0.5 and 1",
                self.pf_z
            )));
        }
        for (name, a) in [
            ("recovery_alpha_slow", self.alpha_slow),
            ("recovery_alpha_fast", self.alpha_fast),
        ] {
            if !(0.0..=1.0).contains(&a) {
                return Err(LocalizationError::Conflict(format!(
                    "{name} = {a}: it is a rate from 0 to 1"
                )));
            }
        }
        if self.alpha_slow > 0.0 && self.alpha_fast <= self.alpha_slow {
            return Err(LocalizationError::Conflict(
                "recovery_alpha_fast must be above recovery_alpha_slow".into(),
            ));
        }
        Ok(())
    }

    /// The particles KLD sampling asks for when the draws fill `k` bins: enough that the
    /// sampled distribution is within `pf_err` (Kullback–Leibler) of the true one with
    /// probability `pf_z` (Fox 2003, with the Wilson–Hilferty approximation).
    pub fn kld_count(&self, k: usize, cap: usize) -> usize {
        if k <= 1 {
            return self.min_particles.min(cap);
        }
        let k1 = (k - 1) as f64;
        let b = 2.0 / (9.0 * k1);
        let x = 1.0 - b + b.sqrt() * normal_quantile(self.pf_z);
        let n = (k1 / (2.0 * self.pf_err) * x * x * x).ceil();
        (n.min(cap as f64) as usize).max(self.min_particles.min(cap))
    }
}

/// The upper `p` quantile of the standard normal (Acklam's rational approximation, to
/// 1e-9 for the central region KLD uses).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let poly = |c: &[f64], x: f64| c.iter().fold(0.0, |acc, &k| acc * x + k);
    if (0.02425..=0.97575).contains(&p) {
        let q = p - 0.5;
        let r = q * q;
        q * poly(&A, r) / (poly(&B, r) * r + 1.0)
    } else {
        let tail = if p < 0.5 { p } else { 1.0 - p };
        let q = (-2.0 * tail.ln()).sqrt();
        let z = poly(&C, q) / (poly(&D, q) * q + 1.0);
        if p < 0.5 { z } else { -z }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normal_quantile_and_kld_bound_match_their_tables() {
        assert!((normal_quantile(0.99) - 2.326_347_874).abs() < 1e-8);
        assert!((normal_quantile(0.5)).abs() < 1e-12);
        assert!((normal_quantile(0.999) - 3.090_232_306).abs() < 1e-7);
        let s = Sampling::DEFAULT;
        // One bin: the minimum; many bins: the cap.
        assert_eq!(s.kld_count(1, 2000), 500);
        assert_eq!(s.kld_count(10_000, 2000), 2000);
        // Fox's bound grows about linearly in k: (k−1)/(2ε)·(…)³.
        let (a, b) = (s.kld_count(100, 1 << 20), s.kld_count(200, 1 << 20));
        assert!(
            a > 500 && (b as f64 / a as f64 - 2.0).abs() < 0.25,
            "{a} {b}"
        );
    }
}
