use super::*;
use geometry::{Cell, GridObstacles, Obstacle, OccupancyGrid};
use proptest::prelude::*;

/// The widest path by brute force: the largest level at which the two points are joined
/// through points of at least that value (a flood fill per distinct value).
fn brute(value: &[f32], [nx, ny]: [usize; 2], a: usize, b: usize) -> Option<f64> {
    let mut levels: Vec<f32> = value.iter().copied().filter(|v| !v.is_nan()).collect();
    levels.sort_by(|x, y| y.total_cmp(x));
    levels.dedup();
    levels.into_iter().find_map(|level| {
        let open = |k: usize| value[k] >= level;
        if !(open(a) && open(b)) {
            return None;
        }
        let mut seen = vec![false; value.len()];
        let mut stack = vec![a];
        seen[a] = true;
        while let Some(k) = stack.pop() {
            let (i, j) = ((k % nx) as i64, (k / nx) as i64);
            for di in -1..=1 {
                for dj in -1..=1 {
                    let (u, w) = (i + di, j + dj);
                    if u < 0 || w < 0 || u >= nx as i64 || w >= ny as i64 {
                        continue;
                    }
                    let n = w as usize * nx + u as usize;
                    if !seen[n] && open(n) {
                        seen[n] = true;
                        stack.push(n);
                    }
                }
            }
        }
        seen[b].then_some(f64::from(level))
    })
}

proptest! {
    #[test]
    fn the_union_find_levels_are_the_brute_force_widest_paths(
        nx in 1usize..9,
        ny in 1usize..9,
        cells in proptest::collection::vec(prop_oneof![Just(f32::NAN), 0.0f32..3.0], 64),
        ends in proptest::collection::vec((0usize..64, 0usize..64), 1..6),
    ) {
        let value = &cells[..nx * ny];
        let ends: Vec<Option<[usize; 2]>> =
            ends.iter().map(|&(a, b)| Some([a % (nx * ny), b % (nx * ny)])).collect();
        let got = bottlenecks(value, [nx, ny], &ends);
        for (e, g) in ends.iter().zip(got) {
            let [a, b] = e.unwrap();
            prop_assert_eq!(g, brute(value, [nx, ny], a, b), "{:?}", e);
        }
    }
}

#[test]
fn a_corridor_on_a_map_gives_its_half_width_less_the_disk() {
    // 10 m × 1.2 m of free cells between occupied rows; a pillar of 0.4 m narrows it.
    let (cols, rows) = (200, 34);
    let mut cells = vec![Cell::Free; cols * rows];
    for i in 0..cols {
        cells[i] = Cell::Occupied;
        cells[(rows - 1) * cols + i] = Cell::Occupied;
    }
    let grid = OccupancyGrid::new(cols, rows, 0.05, [0.0, 0.0], cells).unwrap();
    let open = World::on_map(GridObstacles::new(grid.clone(), false), vec![]);
    // Free from y = 0.05 to 1.65: the widest path keeps 0.8 − 0.3 from both walls.
    let pair = [([1.0, 0.85], [9.0, 0.85])];
    let best = best_least_clearances(&open, 0.3, &pair).unwrap()[0].unwrap();
    assert!((best - 0.5).abs() < 0.036, "{best}");
    let pillar = Obstacle::cylinder([5.0, 0.45], 0.4).unwrap();
    let narrowed = World::on_map(GridObstacles::new(grid, false), vec![pillar]);
    // Past the pillar, the gap is from y = 0.85 to 1.65: 0.4 − 0.3 each side at best.
    let best = best_least_clearances(&narrowed, 0.3, &pair).unwrap()[0].unwrap();
    assert!((best - 0.1).abs() < 0.036, "{best}");
    // Nothing gets through with a disk of 0.45.
    assert_eq!(
        best_least_clearances(&narrowed, 0.45, &pair).unwrap(),
        vec![None]
    );
}

#[test]
fn a_path_along_a_wall_grazes_for_the_share_it_runs_near_it() {
    let room = World::new(10.0, 4.0, vec![]).unwrap();
    // A 0.3 m disk 0.33 m above the bottom wall for 4 m, up 0.67 m facing +y, then 1 m
    // above it for 4 m.
    let path = Path::from_csv(
        "t,x,y,theta,v,omega\n0,1,0.33,0,0.2,0\n20,5,0.33,1.5707963267948966,0.2,0\n\
         23.35,5,1,0,0.2,0\n43.35,9,1,0,0,0\n",
    )
    .unwrap();
    let p = profile(&room, &path, 0.3);
    assert!((p.least - 0.03).abs() < 1e-9, "{p:?}");
    let near = 4.0 + 0.02; // the 4 m along the wall, and 2 cm of the climb
    let share = near / path.length();
    assert!((p.grazing_share - share).abs() < 0.005, "{p:?} {share}");
}
