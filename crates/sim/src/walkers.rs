//! The people walking by, met by the simulated body: who touched whom, and whether the
//! robot drove into them. A walker the robot drives into is a collision like any other; a
//! walker stepping into a robot that stands, backs off or passes is not the robot's doing.

use geometry::World;
use model::Pose;
use serde::Serialize;

use crate::Summary;

/// What happened between the robot and the people walking by.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct WalkerReport {
    /// Times a walker ran into the robot while it stood, backed off or passed: not the
    /// robot's doing.
    pub hit_while_stopped: usize,
    /// Times the robot drove into a walker, faster than 5 cm/s towards it, however the
    /// touch began, or started inside one (also counted as a collision).
    pub hit_while_moving: usize,
    /// Smallest gap between the footprint and any walker (m).
    pub min_clearance: f64,
}

/// Above this speed towards a walker (m/s), a touch is the robot driving into it: a fifth
/// of the Waffle's top speed, more than the creep of a robot braking to a stop.
const DRIVING_AT: f64 = 0.05;

/// The encounters so far.
pub(crate) struct Encounters {
    report: WalkerReport,
    /// When the robot, moving, first touched a walker.
    contact: Option<f64>,
    /// Whether each walker touches the robot now (an encounter counts once).
    touching: Vec<bool>,
    /// Whether the robot drove into each walker it touches now.
    drove_in: Vec<bool>,
}

impl Encounters {
    /// None yet, but for the walkers a robot of `radius` at `start` stands inside: it is
    /// in contact with them from the first instant, never a success, whoever then moves.
    pub(crate) fn new(world: &World, radius: f64, start: Pose) -> Self {
        let inside: Vec<bool> = world
            .walkers()
            .iter()
            .map(|w| {
                let c = w.at(0.0);
                (c[0] - start.x).hypot(c[1] - start.y) < w.radius() + radius
            })
            .collect();
        let report = WalkerReport {
            min_clearance: f64::INFINITY,
            hit_while_moving: inside.iter().filter(|&&i| i).count(),
            ..WalkerReport::default()
        };
        Self {
            report,
            contact: inside.contains(&true).then_some(0.0),
            touching: inside.clone(),
            drove_in: inside,
        }
    }

    /// The walkers against the footprint of `radius` over the period from `t` in which
    /// the robot went from `moved[0]` to `moved[1]`, at four instants (the robot's position
    /// between them taken on the chord: a walker is a disk, and 5 cm of travel is the most
    /// a period sees).
    pub(crate) fn meet(&mut self, world: &World, radius: f64, moved: [Pose; 2], t: f64, dt: f64) {
        if world.walkers().is_empty() {
            return;
        }
        let [before, after] = moved;
        let velocity = [(after.x - before.x) / dt, (after.y - before.y) / dt];
        for k in 1..=4 {
            let f = f64::from(k) / 4.0;
            let (x, y) = (
                before.x + f * (after.x - before.x),
                before.y + f * (after.y - before.y),
            );
            let tau = t + f * dt;
            for (i, w) in world.walkers().iter().enumerate() {
                let c = w.at(tau);
                let (dx, dy) = (c[0] - x, c[1] - y);
                let d = dx.hypot(dy).max(1e-12);
                // How fast the robot closes the gap.
                let mine = (velocity[0] * dx + velocity[1] * dy) / d;
                let gap = d - radius - w.radius();
                self.report.min_clearance = self.report.min_clearance.min(gap);
                self.judge(i, gap < 0.0, mine, tau);
            }
        }
    }

    /// Walker `i` at one instant: touching or not, the robot closing on it at `mine` m/s.
    fn judge(&mut self, i: usize, touching: bool, mine: f64, tau: f64) {
        if touching && !self.touching[i] {
            self.drove_in[i] = false;
            if mine <= DRIVING_AT {
                self.report.hit_while_stopped += 1;
            }
        }
        // Judged at every instant, not by how the touch began: a robot that drives on into
        // a body it already touches (or starts inside) collides with it.
        if touching && mine > DRIVING_AT && !self.drove_in[i] {
            self.drove_in[i] = true;
            self.report.hit_while_moving += 1;
            self.contact.get_or_insert(tau);
        }
        self.touching[i] = touching;
    }

    /// The report and when the robot first drove into a walker; none without walkers.
    pub(crate) fn report(&self) -> Option<(WalkerReport, Option<f64>)> {
        (!self.touching.is_empty()).then_some((self.report, self.contact))
    }

    /// The summary's walker report, and a walker driven into as a collision.
    pub(crate) fn finish(&self, world: &World, summary: &mut Summary) {
        if world.walkers().is_empty() {
            return;
        }
        summary.walkers = Some(self.report);
        if let Some(t) = self.contact {
            summary.collided = true;
            summary.first_contact_time = Some(summary.first_contact_time.map_or(t, |c| c.min(t)));
        }
    }
}
