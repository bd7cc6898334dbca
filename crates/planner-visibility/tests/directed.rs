//! The heuristic's grid headed for the start: where it settles a point it agrees with the
//! search from the goal alone, and where it does not it never says more than the true
//! grid distance (the A* bound it gives is a bound), in rooms of random pillars.
use geometry::{ClearanceCost, Obstacle, World};
use planner_visibility::{GridDistances, StopAt};

fn pillars(seed: u64) -> World {
    // A small linear congruential stream: the test needs variety, not quality.
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let obstacles = (0..12)
        .map(|_| {
            Obstacle::cylinder(
                [2.0 + 16.0 * next(), 2.0 + 16.0 * next()],
                0.2 + 0.4 * next(),
            )
            .unwrap()
        })
        .collect();
    World::new(20.0, 20.0, obstacles).unwrap()
}

#[test]
fn a_directed_grid_agrees_where_it_settled_and_bounds_elsewhere() {
    for seed in 0..20 {
        let world = pillars(seed);
        let (goal, start) = ([7.0, 10.0], [13.0, 10.0]);
        if [goal, start]
            .iter()
            .any(|p| world.clearance(p[0], p[1], 0.3) < 0.0)
        {
            continue; // a pillar on an end: no problem to ask about
        }
        for cost in [ClearanceCost::OFF, ClearanceCost::DEFAULT] {
            let grid = |stop: Option<StopAt>| {
                GridDistances::priced(&world, 0.3, 0.25, goal, stop, cost, &mut || true).unwrap()
            };
            let stop = |directed| StopAt {
                point: start,
                margin: 1.1,
                directed,
            };
            let (full, directed, disk) =
                (grid(None), grid(Some(stop(true))), grid(Some(stop(false))));
            // The point of heading for the start: far fewer points settled.
            assert!(
                2 * directed.settled() < disk.settled(),
                "seed {seed}: {} settled against {}",
                directed.settled(),
                disk.settled()
            );
            let truth = full.at(start[0], start[1]);
            assert!(truth > 0.0, "seed {seed}: the start is reached");
            // The start itself is settled, so exact up to the directed search's rounding.
            let d = directed.at(start[0], start[1]);
            assert!(
                (d - truth).abs() <= 0.05 * truth,
                "seed {seed}: {d} against {truth}"
            );
            for i in 0..80 {
                for j in 0..80 {
                    let (x, y) = (0.25 * f64::from(i), 0.25 * f64::from(j));
                    if world.clearance(x, y, 0.3) < 0.0 {
                        continue; // in a C-obstacle: no state is ever there
                    }
                    let (a, b) = (directed.at(x, y), full.at(x, y));
                    assert!(
                        a <= b * 1.01 + 0.05,
                        "seed {seed} at ({x}, {y}): {a} above {b}"
                    );
                }
            }
        }
    }
}
