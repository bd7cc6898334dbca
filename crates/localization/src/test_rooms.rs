//! Rooms the unit tests build: cells of a `w` × `h` grid, walled round or not, with boxes.

use geometry::Cell;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// The cells of a `w` × `h` grid (row by row), a wall round its edge if `walled`, and
/// the boxes `[i, j, width, height]` (cells) occupied.
pub(crate) fn cells(w: usize, h: usize, walled: bool, boxes: &[[usize; 4]]) -> Vec<Cell> {
    let edge = |i: usize, j: usize| walled && (i == 0 || j == 0 || i == w - 1 || j == h - 1);
    let boxed = |i: usize, j: usize| {
        boxes
            .iter()
            .any(|&[a, b, bw, bh]| (a..a + bw).contains(&i) && (b..b + bh).contains(&j))
    };
    (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            if edge(i, j) || boxed(i, j) {
                Cell::Occupied
            } else {
                Cell::Free
            }
        })
        .collect()
}

/// `count` boxes of 1–4 cells a side, each corner drawn from `corners` (i, then j).
pub(crate) fn random_boxes(
    rng: &mut ChaCha8Rng,
    count: usize,
    corners: [std::ops::Range<usize>; 2],
) -> Vec<[usize; 4]> {
    (0..count)
        .map(|_| {
            let (i, j) = (
                rng.random_range(corners[0].clone()),
                rng.random_range(corners[1].clone()),
            );
            let (a, b) = (rng.random_range(1..5), rng.random_range(1..5));
            [i, j, a, b]
        })
        .collect()
}
