//! The grid's shortcut of opening points from a neighbour's clearance against the plain
//! search that asks the world at every point: the same distances, in rooms of random
//! shapes (the shapes' clearance is an exact distance, which the shortcut relies on).
use super::*;
use geometry::Obstacle;
use proptest::prelude::*;
use std::cell::Cell;

thread_local! {
    static EVERY_POINT: Cell<bool> = const { Cell::new(false) };
}

/// Whether the search should ask the world at every point (the oracle's search).
pub(super) fn asking_every_point() -> bool {
    EVERY_POINT.with(Cell::get)
}

fn shape() -> impl Strategy<Value = Obstacle> {
    let at = (1.0f64..11.0, 1.0f64..11.0);
    prop_oneof![
        (at.clone(), 0.05f64..1.2).prop_map(|((x, y), r)| Obstacle::cylinder([x, y], r).unwrap()),
        (at.clone(), 0.05f64..2.0, 0.05f64..2.0, -3.2f64..3.2)
            .prop_map(|((x, y), l, w, yaw)| Obstacle::rectangle([x, y], [l, w], yaw).unwrap()),
        (at, 0.1f64..1.5).prop_map(|((x, y), r)| {
            Obstacle::polygon(&[[x - r, y - r], [x + r, y - 0.5 * r], [x, y + r]]).unwrap()
        }),
    ]
}

fn search(world: &World, goal: [f64; 2], stop: Option<StopAt>, every: bool) -> GridDistances {
    EVERY_POINT.with(|e| e.set(every));
    let grid = GridDistances::priced(
        world,
        0.3,
        0.25,
        goal,
        stop,
        ClearanceCost::OFF,
        &mut || true,
    );
    EVERY_POINT.with(|e| e.set(false));
    grid.unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn opening_points_from_a_neighbour_changes_no_distance(
        shapes in proptest::collection::vec(shape(), 0..25),
        goal in (0.0f64..12.0, 0.0f64..12.0),
        start in (0.0f64..12.0, 0.0f64..12.0),
        directed in any::<bool>(),
    ) {
        let world = World::new(12.0, 12.0, shapes).unwrap();
        let goal = [goal.0, goal.1];
        for stop in [None, Some(StopAt { point: [start.0, start.1], margin: 1.1, directed })] {
            let (fast, plain) = (search(&world, goal, stop, false), search(&world, goal, stop, true));
            prop_assert_eq!(&fast.dist, &plain.dist);
            prop_assert_eq!(fast.beyond.to_bits(), plain.beyond.to_bits());
        }
    }
}
