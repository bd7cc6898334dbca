//! The matcher against an exhaustive search of every cell and heading.
use super::*;
use geometry::{Cell, GridObstacles, OccupancyGrid, World};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

type Misses = Vec<[[f64; 2]; MISS_SAMPLES]>;

/// A room of random boxes on a grid (its origin and the march's step off the cells'
/// multiples, so that no end point lies exactly between two corners, where the
/// filter's rounding and the matcher's may differ), its field, and a scan from
/// `truth`: the end
/// points of beams marched to the first occupied cell within [`REACH`], and points
/// along the beams that found none.
fn scene(seed: u64) -> (World, LikelihoodField, Vec<[f64; 2]>, Misses, Pose) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (w, h, res) = (48, 36, 0.05);
    let boxes = crate::test_rooms::random_boxes(&mut rng, 6, [2..w - 6, 2..h - 6]);
    let cells = crate::test_rooms::cells(w, h, true, &boxes);
    let grid = OccupancyGrid::new(w, h, res, [-0.3013, 0.2007], cells.clone()).unwrap();
    let world = World::on_map(GridObstacles::new(grid, false), vec![]);
    let model = crate::SensorModel {
        range_max: 3.5,
        ..crate::LocalizationConfig::DEFAULT.sensor
    };
    let field = LikelihoodField::new(&world, &model).unwrap();
    let k = rng.random_range(0..field.free_cells());
    let ([x, y], side) = field.free_cell(k);
    let truth = Pose::new(
        x + side * 0.3,
        y + side * 0.6,
        rng.random::<f64>() * 6.0 - 3.0,
    );
    let (mut beams, mut misses) = (Vec::new(), Vec::new());
    for b in 0..40 {
        let a = truth.theta + b as f64 * std::f64::consts::TAU / 40.0;
        let rel = a - truth.theta;
        let mut r = 0.0;
        let mut hit = false;
        while r < REACH {
            r += 0.0097;
            let (px, py) = (truth.x + r * a.cos(), truth.y + r * a.sin());
            let (i, j) = (((px + 0.3013) / res).floor(), ((py - 0.2007) / res).floor());
            if i < 0.0 || j < 0.0 || i >= w as f64 || j >= h as f64 {
                break;
            }
            if cells[j as usize * w + i as usize] == Cell::Occupied {
                beams.push([r * rel.cos(), r * rel.sin()]);
                hit = true;
                break;
            }
        }
        if !hit {
            misses.push(std::array::from_fn(|k| {
                let d = REACH * (k + 1) as f64 / MISS_SAMPLES as f64;
                [d * rel.cos(), d * rel.sin()]
            }));
        }
    }
    (world, field, beams, misses, truth)
}

/// How far the scenes' scans see (m): less than the room, so some beams miss.
const REACH: f64 = 1.2;

/// Every candidate cell at every heading, scored as the search scores a leaf.
fn exhaustive(
    field: &LikelihoodField,
    beams: &[[f64; 2]],
    misses: &[[[f64; 2]; MISS_SAMPLES]],
    cells: &[usize],
) -> Vec<Match> {
    let tables = Tables::new(field, beams, misses, cells).unwrap();
    let mut all = Vec::new();
    for &c in cells {
        let index = field.cell_index(c);
        let cols = field.corners()[0];
        let (ci, cj) = ((index % cols) as i64, (index / cols) as i64);
        for k in 0..tables.headings {
            let (s, co) = tables.heading(k).sin_cos();
            let corner = |[bx, by]: [f64; 2]| {
                let du = ((co * bx - s * by) / field.resolution() + 1.0).floor() as i64;
                let dv = ((s * bx + co * by) / field.resolution() + 1.0).floor() as i64;
                field.corner_score(ci + du, cj + dv)
            };
            let hits: f32 = beams.iter().map(|&b| corner(b)).sum();
            let wall = field.wall_score();
            let seen = misses
                .iter()
                .filter(|ray| ray.iter().any(|&p| corner(p) >= wall))
                .count();
            let score = hits + seen as f32 * field.far_score();
            let i = (ci - tables.low[0]) as i32;
            let j = (cj - tables.low[1]) as i32;
            let n = Node {
                heading: k as u32,
                i,
                j,
                level: 0,
                bound: score,
            };
            all.push(Match {
                pose: tables.pose(&n, field),
                score,
                heading_step: tables.step,
            });
        }
    }
    all.sort_by(|a, b| b.score.total_cmp(&a.score));
    all
}

const SEARCH: MatchSearch = MatchSearch {
    max_matches: 6,
    margin: 40.0,
    separation: [0.3, 0.3],
};

#[test]
fn the_best_match_is_the_best_of_every_pose_and_scores_as_the_filter_does() {
    let mut missed = 0;
    for seed in 0..8 {
        let (_, field, beams, misses, truth) = scene(seed);
        missed += misses.len();
        let cells: Vec<usize> = (0..field.free_cells()).collect();
        let found = best_matches(&field, &beams, &misses, &cells, &SEARCH);
        let all = exhaustive(&field, &beams, &misses, &cells);
        assert_eq!(found[0].score, all[0].score, "seed {seed}");
        for m in &found {
            // The filter's own weighing of the pose agrees (to rounding of a sum).
            let fit = crate::filter::scan_fit(&field, m.pose, &beams, &misses);
            assert!(
                (fit - m.score).abs() < 1e-3 * fit.abs().max(1.0),
                "{fit} {m:?}"
            );
            assert!(m.score >= found[0].score - SEARCH.margin);
            // No two are one place.
            let twins = found.iter().filter(|o| {
                o.pose.distance(&m.pose) < SEARCH.separation[0]
                    && model::wrap_angle(o.pose.theta - m.pose.theta).abs() < SEARCH.separation[1]
            });
            assert_eq!(twins.count(), 1, "seed {seed}: {m:?}");
        }
        for (a, b) in found.iter().zip(found.iter().skip(1)) {
            assert!(a.score >= b.score);
        }
        // Not vacuous: the scan singles out the truth.
        let e = found[0].pose.distance(&truth);
        let turn = model::wrap_angle(found[0].pose.theta - truth.theta).abs();
        assert!(
            e < 0.1 && turn < 0.1,
            "seed {seed}: {:?} against {truth:?}",
            found[0]
        );
    }
    assert!(missed > 20, "{missed}");
}

#[test]
fn a_subset_of_cells_is_searched_alone() {
    let (_, field, beams, misses, truth) = scene(3);
    let far: Vec<usize> = (0..field.free_cells())
        .filter(|&k| {
            let ([x, y], _) = field.free_cell(k);
            (x - truth.x).hypot(y - truth.y) > 0.6
        })
        .collect();
    let found = best_matches(&field, &beams, &misses, &far, &SEARCH);
    assert!(!found.is_empty());
    let all = exhaustive(&field, &beams, &misses, &far);
    assert_eq!(found[0].score, all[0].score);
    assert!(found.iter().all(|m| m.pose.distance(&truth) > 0.55));
    assert!(best_matches(&field, &[], &[], &far, &SEARCH).is_empty());
    assert!(best_matches(&field, &beams, &misses, &[], &SEARCH).is_empty());
    // Misses alone still place the robot somewhere.
    assert!(!best_matches(&field, &[], &misses, &far, &SEARCH).is_empty());
}

#[test]
fn a_small_search_by_the_table_s_edge_clamps_its_lookups_and_stays_exact() {
    // A few cells by the room's corner: blocks of 8 cells, beams of 1.2 m reaching far
    // off the table, where the window stops and lookups clamp.
    for seed in [1, 4, 6] {
        let (_, field, beams, misses, _) = scene(seed);
        let corner: Vec<usize> = (0..field.free_cells())
            .filter(|&k| {
                let ([x, y], _) = field.free_cell(k);
                x < -0.05 && y < 0.45
            })
            .collect();
        assert!((4..64).contains(&corner.len()), "{}", corner.len());
        let found = best_matches(&field, &beams, &misses, &corner, &SEARCH);
        let all = exhaustive(&field, &beams, &misses, &corner);
        assert_eq!(found[0].score, all[0].score, "seed {seed}");
        // A 30 m lidar's misses in a room of 2.4 m: offsets far past the table both ways.
        let long: Vec<_> = misses
            .iter()
            .map(|ray| ray.map(|[x, y]| [25.0 * x, 25.0 * y]))
            .collect();
        let found = best_matches(&field, &beams, &long, &corner, &SEARCH);
        let all = exhaustive(&field, &beams, &long, &corner);
        assert_eq!(found[0].score, all[0].score, "seed {seed}");
        let one = best_matches(&field, &beams, &misses, &corner[..1], &SEARCH);
        assert_eq!(
            one[0].score,
            exhaustive(&field, &beams, &misses, &corner[..1])[0].score
        );
    }
}

#[test]
fn points_that_are_not_finite_find_nothing() {
    let (_, field, mut beams, misses, _) = scene(2);
    let cells: Vec<usize> = (0..field.free_cells()).collect();
    beams.push([f64::NAN, 1.0]);
    assert!(best_matches(&field, &beams, &misses, &cells, &SEARCH).is_empty());
    beams.pop();
    beams.push([f64::INFINITY, 0.0]);
    assert!(best_matches(&field, &beams, &misses, &cells, &SEARCH).is_empty());
    beams.pop();
    beams.push([1e12, 0.0]);
    assert!(best_matches(&field, &beams, &misses, &cells, &SEARCH).is_empty());
}
