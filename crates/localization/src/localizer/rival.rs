//! Whether the scans tell the estimate's place from every other on the map: the last
//! scan, joined by odometry to those of the last few places it was taken apart from. A
//! robot that has only turned in place has one place's evidence however many updates
//! the filter made of it; one that drove has a wider view, which look-alike places
//! (racks, pillars) share far less often than one scan.

use std::collections::VecDeque;

use model::Pose;

use super::{Localizer, MATCHES};
use crate::misses::MISS_SAMPLES;
use crate::{Match, MatchSearch};

/// How far apart (m) the places of the joined views are.
pub const VIEW_APART: f64 = 0.5;

/// How many earlier views are joined to the last scan: with [`VIEW_APART`], the last two
/// metres or so of driving, over which odometry's drift is a centimetre or two.
pub const VIEWS_JOINED: usize = 4;

/// Earlier updates' points, each with the odometry pose it was taken from, at least
/// [`VIEW_APART`] apart, the latest [`VIEWS_JOINED`].
#[derive(Debug, Clone, Default)]
pub(super) struct Views {
    kept: VecDeque<View>,
}

#[derive(Debug, Clone)]
struct View {
    odom: Pose,
    beams: Vec<[f64; 2]>,
    misses: Vec<[[f64; 2]; MISS_SAMPLES]>,
}

impl Views {
    /// Keeps an update's points taken from `odom`, if it is a new place.
    pub(super) fn keep(
        &mut self,
        odom: Pose,
        beams: &[[f64; 2]],
        misses: &[[[f64; 2]; MISS_SAMPLES]],
    ) {
        if self
            .kept
            .back()
            .is_some_and(|v| v.odom.distance(&odom) < VIEW_APART)
        {
            return;
        }
        if self.kept.len() == VIEWS_JOINED {
            self.kept.pop_front();
        }
        self.kept.push_back(View {
            odom,
            beams: beams.to_vec(),
            misses: misses.to_vec(),
        });
    }

    /// Forgets them: odometry no longer joins them to what comes.
    pub(super) fn clear(&mut self) {
        self.kept.clear();
    }

    /// `beams` and `misses`, taken from `odom`, with the kept views taken at least
    /// [`VIEW_APART`] from it, carried into its frame by odometry.
    fn joined(
        &self,
        odom: Pose,
        beams: &[[f64; 2]],
        misses: &[[[f64; 2]; MISS_SAMPLES]],
    ) -> (Vec<[f64; 2]>, Vec<[[f64; 2]; MISS_SAMPLES]>) {
        let (mut all_beams, mut all_misses) = (beams.to_vec(), misses.to_vec());
        for v in self
            .kept
            .iter()
            .filter(|v| v.odom.distance(&odom) >= VIEW_APART)
        {
            let rel = odom.inverse().compose(v.odom);
            let (s, c) = rel.theta.sin_cos();
            let carry = |p: [f64; 2]| [rel.x + c * p[0] - s * p[1], rel.y + s * p[0] + c * p[1]];
            all_beams.extend(v.beams.iter().map(|&p| carry(p)));
            all_misses.extend(v.misses.iter().map(|m| m.map(carry)));
        }
        (all_beams, all_misses)
    }
}

/// What the last update's scan says of the estimate's place against the rest of the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Uniqueness {
    /// No other place fits within the gap asked of the estimate's own fit.
    Unique,
    /// Another place (more than half a metre or half a radian from the estimate) fits
    /// within the gap.
    Rivalled {
        /// The best such place.
        place: Match,
        /// How much better it fits than the estimate (negative: worse), in the summed
        /// log-likelihood the filter weighs by.
        margin: f32,
    },
    /// Not known: no estimate yet, a field whose scores are not log-likelihoods (nav2's
    /// sum of cubes), a map too large for the matcher's tables ([`crate::MAX_WINDOW`]), or a
    /// gap that is not a number.
    Unchecked,
}

impl Localizer {
    /// Whether the last update's scan, joined to the points of up to [`VIEWS_JOINED`]
    /// earlier updates from places at least [`VIEW_APART`] apart (carried by odometry),
    /// fits the estimate's place better, by `gap` (0 if negative), than every other place
    /// the scan matcher finds on the map, half a metre or half a radian from it or more.
    /// The matcher's best is exact; the places after it are the best its search met (a
    /// search past [`crate::MAX_NODES`] stops early). It searches the whole map (0.1 s a
    /// view on Nav2's depot): for a decision made once, such as setting off after a global
    /// start.
    pub fn uniqueness(&self, gap: f32) -> Uniqueness {
        let Some(e) = &self.estimate else {
            return Uniqueness::Unchecked;
        };
        let field = &self.field;
        if field.kind() != crate::FieldModel::Product || !gap.is_finite() {
            return Uniqueness::Unchecked;
        }
        let Some(all) = self.everywhere() else {
            return Uniqueness::Unchecked;
        };
        let gap = gap.max(0.0);
        // The estimate's own place is among the matches, or something fits better: four
        // leave room for it, its rival and their neighbours.
        let search = MatchSearch {
            max_matches: 4,
            margin: gap + 1.0,
            ..MATCHES
        };
        let Some(odom) = self.last else {
            return Uniqueness::Unchecked;
        };
        let (beams, misses) = self.views.joined(odom, &self.beams, &self.misses);
        let found = crate::best_matches(field, &beams, &misses, &all, &search);
        let [apart, turned] = MATCHES.separation;
        let away = |m: &&Match| {
            m.pose.distance(&e.pose) > apart
                || model::wrap_angle(m.pose.theta - e.pose.theta).abs() > turned
        };
        // The place is judged as the matcher sees it, on its cells and headings, as the
        // rival is: the estimate's own continuous pose would fit better by the rounding.
        let own = match found.iter().find(|m| !away(m)) {
            Some(m) => m.score,
            None => crate::filter::scan_fit(field, e.pose, &beams, &misses),
        };
        match found.iter().find(away) {
            Some(&place) if place.score > own - gap => Uniqueness::Rivalled {
                place,
                margin: place.score - own,
            },
            _ if found.is_empty() => Uniqueness::Unchecked,
            _ => Uniqueness::Unique,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Initial, LocalizationConfig};
    use geometry::{GridObstacles, OccupancyGrid, World};
    use lidar::{Lidar, LidarConfig};
    use model::Pose;

    /// A 4 m × 3 m walled room of 5 cm cells with the boxes `[i, j, width, height]`
    /// (cells) in it.
    fn room(boxes: &[[usize; 4]]) -> World {
        let cells = crate::test_rooms::cells(80, 60, true, boxes);
        let grid = OccupancyGrid::new(80, 60, 0.05, [0.0, 0.0], cells).unwrap();
        World::on_map(GridObstacles::new(grid, false), vec![])
    }

    /// A localizer that knows the robot is at `truth`, updated on one scan from there.
    fn sure_at(world: &World, truth: Pose) -> Localizer {
        let (lds, config) = (LidarConfig::LDS_01, LocalizationConfig::DEFAULT);
        let initial = Initial::Pose {
            pose: truth,
            std: [0.02, 0.02, 0.02],
        };
        let mut l = Localizer::new(world, &config, &lds, initial, 3).unwrap();
        let scan = Lidar::new(lds, 3).unwrap().scan(world, truth, 0.0);
        l.force_update();
        assert!(l.observe(truth, &scan));
        l
    }

    #[test]
    fn a_room_turned_half_round_onto_itself_has_a_rival_at_the_mirror_pose() {
        // Two boxes placed point-symmetrically about the room's centre (2.0, 1.5).
        let world = room(&[[10, 10, 8, 4], [62, 46, 8, 4]]);
        let truth = Pose::new(1.025, 2.025, 0.3);
        let mirror = Pose::new(
            4.0 - truth.x,
            3.0 - truth.y,
            truth.theta - std::f64::consts::PI,
        );
        let l = sure_at(&world, truth);
        let Uniqueness::Rivalled { place, margin } = l.uniqueness(1.0) else {
            panic!("{:?}", l.uniqueness(1.0));
        };
        assert!(place.pose.distance(&mirror) < 0.2, "{place:?}");
        assert!(model::wrap_angle(place.pose.theta - mirror.theta).abs() < 0.2);
        assert!(margin.abs() < 1.0, "{margin}");
    }

    #[test]
    fn a_room_with_nothing_like_it_is_unique() {
        let world = room(&[[10, 10, 8, 4], [40, 30, 4, 20], [60, 8, 12, 3]]);
        let l = sure_at(&world, Pose::new(1.025, 2.025, 0.3));
        assert_eq!(l.uniqueness(1.0), Uniqueness::Unique);
    }

    #[test]
    fn joined_views_land_on_the_map_where_they_were_seen() {
        let (a, b) = (Pose::new(1.0, 2.0, 0.4), Pose::new(2.1, 1.3, -2.0));
        let world: Vec<[f64; 2]> = vec![[3.0, 1.0], [0.5, -0.5], [-1.0, 4.0]];
        let seen_from = |p: Pose, w: [f64; 2]| {
            let r = p.inverse().compose(Pose::new(w[0], w[1], 0.0));
            [r.x, r.y]
        };
        let beams_a: Vec<[f64; 2]> = world.iter().map(|&w| seen_from(a, w)).collect();
        let misses_a = vec![[seen_from(a, world[0]); MISS_SAMPLES]];
        let mut views = Views::default();
        views.keep(a, &beams_a, &misses_a);
        // A view from the same place is not a new one.
        views.keep(Pose::new(1.1, 2.0, 0.0), &beams_a, &misses_a);
        assert_eq!(views.kept.len(), 1);
        let (beams, misses) = views.joined(b, &[[0.0, 0.0]], &[]);
        assert_eq!((beams.len(), misses.len()), (4, 1));
        for (p, w) in beams[1..].iter().zip(&world) {
            let on_map = b.compose(Pose::new(p[0], p[1], 0.0));
            assert!((on_map.x - w[0]).abs() < 1e-12 && (on_map.y - w[1]).abs() < 1e-12);
        }
        // From where the view was taken it is not joined: it would count one place twice.
        assert_eq!(views.joined(a, &[], &[]).0.len(), 0);
    }

    #[test]
    fn driving_does_not_tell_apart_a_room_that_is_its_own_mirror() {
        let world = room(&[[10, 10, 8, 4], [62, 46, 8, 4]]);
        let (lds, config) = (LidarConfig::LDS_01, LocalizationConfig::DEFAULT);
        let start = Pose::new(1.025, 2.025, 0.0);
        let initial = Initial::Pose {
            pose: start,
            std: [0.02, 0.02, 0.02],
        };
        let mut l = Localizer::new(&world, &config, &lds, initial, 3).unwrap();
        let mut lidar = Lidar::new(lds, 3).unwrap();
        for k in 0..8 {
            let truth = Pose::new(start.x + 0.25 * f64::from(k), start.y, 0.0);
            let scan = lidar.scan(&world, truth, f64::from(k));
            l.force_update();
            assert!(l.observe(truth, &scan));
        }
        assert!(l.views.kept.len() >= 3, "{}", l.views.kept.len());
        assert!(
            matches!(l.uniqueness(1.0), Uniqueness::Rivalled { .. }),
            "{:?}",
            l.uniqueness(1.0)
        );
    }

    #[test]
    fn starting_again_round_a_place_keeps_the_views_a_reset_forgets() {
        let world = room(&[[10, 10, 8, 4], [40, 30, 4, 20]]);
        let mut l = sure_at(&world, Pose::new(1.025, 2.025, 0.0));
        let mut lidar = Lidar::new(LidarConfig::LDS_01, 4).unwrap();
        for k in 1..4 {
            let truth = Pose::new(1.025 + 0.6 * f64::from(k), 2.025, 0.0);
            l.force_update();
            assert!(l.observe(truth, &lidar.scan(&world, truth, f64::from(k))));
        }
        let kept = l.views.kept.len();
        assert!(kept >= 3, "{kept}");
        let there = Pose::new(2.825, 2.025, 0.0);
        l.start_again_at(there, [0.05, 0.05, 0.02], there).unwrap();
        assert_eq!(l.views.kept.len(), kept);
        assert!(l.pose(there).distance(&there) < 0.1);
        assert!(
            l.start_again_at(Pose::new(f64::NAN, 0.0, 0.0), [0.1; 3], there)
                .is_err()
        );
        l.reset(Initial::Global, None).unwrap();
        assert!(l.views.kept.is_empty());
    }

    #[test]
    fn before_any_estimate_nothing_is_known() {
        let world = room(&[]);
        let (lds, config) = (LidarConfig::LDS_01, LocalizationConfig::DEFAULT);
        let l = Localizer::new(&world, &config, &lds, Initial::Global, 1).unwrap();
        assert_eq!(l.uniqueness(1.0), Uniqueness::Unchecked);
    }
}
