//! How fast the node answers, measured on the wall clock: from a scan's arrival to the
//! next command sent (what the scan changed reaches the base then), the scan's own
//! processing, and the spacing of the commands; and what came and went, to count what
//! was lost on the way.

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
    /// Odometry messages taken in, by their stamps.
    pub odometry: Arrivals,
    /// Scans taken in, by their stamps.
    pub scans: Arrivals,
    /// Commands published.
    pub commands_sent: usize,
    waiting: Vec<Instant>,
}

/// Messages of one topic that arrived: how many, and the stamps of the first and last,
/// so that a publisher of known rate shows what it sent in between.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Arrivals {
    /// Messages.
    pub count: usize,
    /// The first stamp (s).
    pub first: Option<f64>,
    /// The last stamp (s).
    pub last: Option<f64>,
}

impl Arrivals {
    pub(crate) fn arrived(&mut self, stamp: f64) {
        self.count += 1;
        self.first.get_or_insert(stamp);
        self.last = Some(stamp);
    }

    /// Messages missing between the first and the last, from a publisher of `rate_hz`.
    pub fn lost(&self, rate_hz: f64) -> Option<i64> {
        let span = self.last? - self.first?;
        let sent = (span * rate_hz).round() as i64 + 1;
        Some(sent - self.count as i64)
    }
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
        self.commands_sent += 1;
        for arrived in std::mem::take(&mut self.waiting) {
            push(&mut self.scan_to_command, arrived.elapsed());
        }
    }

    /// A period sent no command (no goal): the scans waiting for one are not late.
    pub(crate) fn no_command(&mut self) {
        self.waiting.clear();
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

    #[test]
    fn arrivals_count_what_a_steady_publisher_did_not_deliver() {
        let mut a = Arrivals::default();
        assert_eq!(a.lost(20.0), None);
        for k in (0..100).filter(|k| k % 10 != 3) {
            a.arrived(5.0 + f64::from(k) * 0.05);
        }
        assert_eq!(a.count, 90);
        assert_eq!(a.lost(20.0), Some(10));
    }
}
