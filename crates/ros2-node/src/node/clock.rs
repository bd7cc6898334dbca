//! The node's clock.

use std::time::{Duration, Instant};

/// The node's clock: the wall's since it started, or the latest `/clock`.
pub(super) struct NodeClock {
    started: Instant,
    sim: Option<f64>,
    pub(super) use_sim: bool,
    /// When `/clock` last moved (wall).
    pub(super) sim_moved: Instant,
    /// The wall and `/clock` a second or more ago, to gauge how fast `/clock` runs.
    anchor: Option<(Instant, f64)>,
    /// `/clock` seconds per wall second, as last gauged.
    pub(super) scale: f64,
}

impl NodeClock {
    /// Started now; on `/clock` when `use_sim`.
    pub(super) fn new(use_sim: bool) -> Self {
        Self {
            started: Instant::now(),
            sim: None,
            use_sim,
            sim_moved: Instant::now(),
            anchor: None,
            scale: 1.0,
        }
    }

    /// `/clock` said `t`.
    pub(super) fn observe(&mut self, t: f64) {
        if self.sim != Some(t) {
            self.sim = Some(t);
            self.sim_moved = Instant::now();
        }
        match self.anchor {
            Some((wall, sim)) if wall.elapsed() >= Duration::from_secs(1) => {
                let scale = (t - sim) / wall.elapsed().as_secs_f64();
                if scale.is_finite() && scale > 0.0 {
                    self.scale = scale;
                }
                self.anchor = Some((Instant::now(), t));
            }
            Some(_) => {}
            None => self.anchor = Some((Instant::now(), t)),
        }
    }

    pub(super) fn now(&self) -> Option<f64> {
        if self.use_sim {
            self.sim
        } else {
            Some(self.started.elapsed().as_secs_f64())
        }
    }
}
