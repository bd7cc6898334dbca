//! A map's cells as the figures' background: free, occupied and unknown in three tones
//! and the band the inflated disk cannot enter shaded, at no more blocks than the figure
//! has pixels, merged into runs so a 100 m map stays a small SVG.

use geometry::GridObstacles;

/// What one block of the background shows, in drawing order of precedence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Tone {
    Free,
    Band,
    Unknown,
    Occupied,
}

/// A horizontal run of blocks of one tone: `[x0, x1] × [y0, y1]` in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Run {
    pub tone: Tone,
    pub x: [f64; 2],
    pub y: [f64; 2],
}

/// The map as runs of blocks no finer than `pixels` across its longer side: a block is
/// occupied when any of its cells is, else unknown when any is, else band when the disk
/// of `inflation` at its centre would touch something. Free runs are left out (the
/// figure is white).
pub(crate) fn runs(map: &GridObstacles, inflation: f64, pixels: usize) -> Vec<Run> {
    let g = map.grid();
    let step = g.cols().max(g.rows()).div_ceil(pixels.max(1)).max(1);
    let (bx, by) = (g.cols().div_ceil(step), g.rows().div_ceil(step));
    let side = step as f64 * g.resolution();
    let [ox, oy] = g.origin();
    let mut out = Vec::new();
    for j in 0..by {
        let mut current: Option<(Tone, usize)> = None;
        for i in 0..=bx {
            let tone = (i < bx).then(|| block_tone(map, i * step, j * step, step, inflation));
            match (current, tone) {
                (Some((t, _)), Some(u)) if t == u => {}
                _ => {
                    if let Some((t, start)) = current.take()
                        && t != Tone::Free
                    {
                        let x1 = (ox + i as f64 * side).min(ox + g.cols() as f64 * g.resolution());
                        let y1 =
                            (oy + (j + 1) as f64 * side).min(oy + g.rows() as f64 * g.resolution());
                        out.push(Run {
                            tone: t,
                            x: [ox + start as f64 * side, x1],
                            y: [oy + j as f64 * side, y1],
                        });
                    }
                    current = tone.map(|u| (u, i));
                }
            }
        }
    }
    out
}

/// The rectangle `([x0, y0], [x1, y1])` (m) holding every cell the map knows (free or
/// occupied); `None` when it knows none.
pub(crate) fn known_extent(map: &GridObstacles) -> Option<([f64; 2], [f64; 2])> {
    let g = map.grid();
    let (mut c0, mut r0, mut c1, mut r1) = (usize::MAX, usize::MAX, 0, 0);
    for (k, cell) in g.cells().iter().enumerate() {
        if *cell != geometry::Cell::Unknown {
            let (c, r) = (k % g.cols(), k / g.cols());
            (c0, r0, c1, r1) = (c0.min(c), r0.min(r), c1.max(c), r1.max(r));
        }
    }
    (c0 != usize::MAX).then(|| {
        let [ox, oy] = g.origin();
        let s = g.resolution();
        (
            [ox + c0 as f64 * s, oy + r0 as f64 * s],
            [ox + (c1 + 1) as f64 * s, oy + (r1 + 1) as f64 * s],
        )
    })
}

fn block_tone(map: &GridObstacles, c0: usize, r0: usize, step: usize, inflation: f64) -> Tone {
    let g = map.grid();
    let (c1, r1) = ((c0 + step).min(g.cols()), (r0 + step).min(g.rows()));
    let mut tone = Tone::Free;
    for r in r0..r1 {
        for c in c0..c1 {
            match g.cell(c, r) {
                geometry::Cell::Occupied => return Tone::Occupied,
                geometry::Cell::Unknown => tone = Tone::Unknown,
                geometry::Cell::Free => {}
            }
        }
    }
    if tone == Tone::Free {
        let x = g.origin()[0] + (c0 + c1) as f64 / 2.0 * g.resolution();
        let y = g.origin()[1] + (r0 + r1) as f64 / 2.0 * g.resolution();
        if map.distance(x, y) < inflation {
            tone = Tone::Band;
        }
    }
    tone
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::{Cell, OccupancyGrid};

    #[test]
    fn a_wall_is_one_run_with_its_band_beside_it() {
        let mut cells = vec![Cell::Free; 40 * 10];
        for r in 0..10 {
            cells[r * 40 + 20] = Cell::Occupied;
        }
        cells[0] = Cell::Unknown;
        let g = OccupancyGrid::new(40, 10, 0.1, [1.0, 2.0], cells).unwrap();
        let m = GridObstacles::new(g, false);
        let runs = runs(&m, 0.25, 1000);
        let row0: Vec<_> = runs.iter().filter(|r| r.y[0] == 2.0).collect();
        assert_eq!(row0[0].tone, Tone::Unknown);
        let wall = row0.iter().find(|r| r.tone == Tone::Occupied).unwrap();
        assert!((wall.x[0] - 3.0).abs() < 1e-12 && (wall.x[1] - 3.1).abs() < 1e-12);
        assert!(
            row0.iter()
                .any(|r| r.tone == Tone::Band && (r.x[1] - 3.0).abs() < 1e-12)
        );
        // Coarser than the grid: one block per 4 cells, the wall still shows.
        let coarse = super::runs(&m, 0.25, 10);
        assert!(coarse.iter().any(|r| r.tone == Tone::Occupied));
    }
}
