//! Whether one scan tells the estimate's place from every other on the map: what a robot
//! that has only turned in place knows, since its scans, all from one place, are one
//! piece of evidence however many updates the filter made of them.

use super::{Localizer, MATCHES};
use crate::{Match, MatchSearch};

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
    /// Whether the last update's scan fits the estimate's place better, by `gap` (0 if
    /// negative), than every other place the scan matcher finds on the map, half a metre
    /// or half a radian from it or more. The matcher's best is exact; the places after it
    /// are the best its search met (a search past [`crate::MAX_NODES`] stops early). It
    /// searches the whole map (0.1 s on Nav2's depot): for a decision made once, such as
    /// setting off after a global start.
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
        let found = crate::best_matches(field, &self.beams, &self.misses, &all, &search);
        let [apart, turned] = MATCHES.separation;
        let away = |m: &&Match| {
            m.pose.distance(&e.pose) > apart
                || model::wrap_angle(m.pose.theta - e.pose.theta).abs() > turned
        };
        // The place is judged as the matcher sees it, on its cells and headings, as the
        // rival is: the estimate's own continuous pose would fit better by the rounding.
        let own = match found.iter().find(|m| !away(m)) {
            Some(m) => m.score,
            None => crate::filter::scan_fit(field, e.pose, &self.beams, &self.misses),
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
    fn before_any_estimate_nothing_is_known() {
        let world = room(&[]);
        let (lds, config) = (LidarConfig::LDS_01, LocalizationConfig::DEFAULT);
        let l = Localizer::new(&world, &config, &lds, Initial::Global, 1).unwrap();
        assert_eq!(l.uniqueness(1.0), Uniqueness::Unchecked);
    }
}
