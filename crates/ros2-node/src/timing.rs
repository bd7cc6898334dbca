//! How fast the node answers, measured on the wall clock: from a scan's arrival to the
//! next command sent (what the scan changed reaches the base then), the scan's own
//! processing, and the spacing of the commands.

use std::time::{Duration, Instant};

/// At most this many samples of each kind are kept (hours at 20 Hz).
const MAX_SAMPLES: usize = 1 << 20;

/// The node's timings (ms).
#[derive(Debug, Clone, Default)]
pub struct Timing {
    /// Scan arrival to the next command sent.
    pub scan_to_command: Vec<f64>,
    /// Scan arrival to the brain having taken it in.
    pub scan_processing: Vec<f64>,
    /// Between consecutive commands.
    pub command_periods: Vec<f64>,
    waiting: Vec<Instant>,
}

fn push(v: &mut Vec<f64>, d: Duration) {
    if v.len() < MAX_SAMPLES {
        v.push(d.as_secs_f64() * 1e3);
    }
}

impl Timing {
    pub(crate) fn scan_taken(&mut self, arrived: Instant) {
        push(&mut self.scan_processing, arrived.elapsed());
        if self.waiting.len() < 64 {
            self.waiting.push(arrived);
        }
    }

    pub(crate) fn command_sent(&mut self) {
        for arrived in std::mem::take(&mut self.waiting) {
            push(&mut self.scan_to_command, arrived.elapsed());
        }
    }

    pub(crate) fn period(&mut self, since_last: Duration) {
        push(&mut self.command_periods, since_last);
    }
}

/// The `q` quantile (0…1) of `v` (nearest rank); none of an empty one.
pub fn quantile(v: &[f64], q: f64) -> Option<f64> {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return None;
    }
    s.sort_by(f64::total_cmp);
    let k = ((q.clamp(0.0, 1.0) * s.len() as f64).ceil() as usize).clamp(1, s.len());
    Some(s[k - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), Some(50.0));
        assert_eq!(quantile(&v, 0.99), Some(99.0));
        assert_eq!(quantile(&v, 1.0), Some(100.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
