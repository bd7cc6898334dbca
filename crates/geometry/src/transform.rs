//! The exact Euclidean distance transform of a lattice of seed points (the grid's
//! half-cell lattice, seeded where a blocking square touches it), in linear time:
//! Meijster, Roerdink and Hesselink's two-phase algorithm in integer arithmetic. It knows
//! nothing of cells, so the grid depends on it and not the other way round. Phase one finds, per lattice column, the
//! distance along it to the nearest seed; phase two takes, per row, the lower envelope of
//! the parabolas those distances define. Rows are independent in phase two and column
//! strips in phase one, so both run on every core; the result does not depend on how
//! many.

use rayon::prelude::*;

/// No seed in the column: farther than any distance on a grid.
const FAR: u32 = u32::MAX / 4;

/// Squared distances (in lattice steps²) from every vertex of the `nx × ny` lattice to the
/// nearest seed, row by row; `u32::MAX` when there is no seed. `seeds` is the lattice row
/// by row, taken by value so that it is freed before phase two.
pub(crate) fn vertex_transform(seeds: Vec<bool>, nx: usize, ny: usize) -> Vec<u32> {
    // Zeroed memory comes from the system untouched; phase one writes every entry, so
    // its pages are first touched by the workers, in parallel.
    let mut g = vec![0; nx * ny];
    columns(&seeds, &mut g, nx, ny);
    drop(seeds);
    g.par_chunks_exact_mut(nx).for_each_init(
        || {
            (
                vec![0u32; nx],
                vec![0usize; nx],
                vec![0i64; nx],
                vec![0i64; nx],
            )
        },
        |(line, apex, start, key), row| {
            line.copy_from_slice(row);
            envelope(line, row, apex, start, key);
        },
    );
    g
}

/// Phase one: `g[j][i]` = distance along column i from row j to the nearest seed, or
/// [`FAR`]. Two sweeps over the rows, in vertical strips, one per worker.
fn columns(seeds: &[bool], g: &mut [u32], nx: usize, ny: usize) {
    let strips = rayon::current_num_threads().clamp(1, nx);
    let width = nx.div_ceil(strips);
    // Each strip gets its slice of every row: disjoint borrows, no copying.
    let mut parts: Vec<Vec<&mut [u32]>> = (0..strips).map(|_| Vec::with_capacity(ny)).collect();
    for row in g.chunks_exact_mut(nx) {
        let mut rest = row;
        for part in &mut parts {
            let take = width.min(rest.len());
            let (head, tail) = rest.split_at_mut(take);
            part.push(head);
            rest = tail;
        }
    }
    parts.into_par_iter().enumerate().for_each(|(k, mut rows)| {
        let x0 = k * width;
        let Some(w) = rows.first().map(|r| r.len()) else {
            return;
        };
        let mut last = vec![FAR; w];
        for (j, row) in rows.iter_mut().enumerate() {
            let s = &seeds[j * nx + x0..j * nx + x0 + w];
            for ((d, l), &seed) in row.iter_mut().zip(last.iter_mut()).zip(s) {
                *l = if seed {
                    0
                } else {
                    l.saturating_add(1).min(FAR)
                };
                *d = *l;
            }
        }
        last.fill(FAR);
        for row in rows.iter_mut().rev() {
            for (d, l) in row.iter_mut().zip(last.iter_mut()) {
                *l = if *d == 0 {
                    0
                } else {
                    l.saturating_add(1).min(FAR)
                };
                *d = (*d).min(*l);
            }
        }
    });
}

/// Phase two on one row: `out[x] = min_i (x − i)² + g[i]²`, or `u32::MAX` when every
/// `g[i]` is [`FAR`]. With `key[i] = i² + g[i]²`, parabola i at x is `x² − 2xi + key[i]`,
/// so comparisons need no squares of x and the crossing of two parabolas one division.
fn envelope(g: &[u32], out: &mut [u32], apex: &mut [usize], start: &mut [i64], key: &mut [i64]) {
    let n = g.len();
    for (i, (k, &gi)) in key.iter_mut().zip(g).enumerate() {
        *k = (i * i) as i64 + i64::from(gi) * i64::from(gi);
    }
    // Parabola i at x, less the x² every parabola shares.
    let f = |x: i64, i: usize| key[i] - 2 * x * i as i64;
    let mut q: isize = -1;
    for u in 0..n {
        if g[u] >= FAR {
            continue;
        }
        while q >= 0 {
            let (t, s) = (start[q as usize], apex[q as usize]);
            if f(t, s) > f(t, u) {
                q -= 1;
            } else {
                break;
            }
        }
        if q < 0 {
            q = 0;
            apex[0] = u;
            start[0] = 0;
        } else {
            let i = apex[q as usize];
            // The first x at which u is at least as low as i. Floating-point division is
            // exact here: the numerator is below 2³¹ and the denominator below 2¹⁶, so
            // a quotient that is not an integer is at least 2⁻¹⁶ from one, far more than
            // its rounding error; and it is several times faster than integer division.
            let w = 1 + (key[u] - key[i]).div_euclid(2 * (u - i) as i64);
            if w < n as i64 {
                q += 1;
                apex[q as usize] = u;
                start[q as usize] = w.max(0);
            }
        }
    }
    if q < 0 {
        out.fill(u32::MAX);
        return;
    }
    let mut q = q as usize;
    for x in (0..n).rev() {
        let x2 = (x * x) as i64;
        out[x] = (x2 + f(x as i64, apex[q])) as u32;
        if x as i64 == start[q] && q > 0 {
            q -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The whole transform against its definition, on lattices of any shape with seeds
        /// anywhere or nowhere: it needs no grid, only the seeds.
        #[test]
        fn the_transform_is_the_nearest_seed(
            nx in 1usize..12,
            ny in 1usize..12,
            bits in proptest::collection::vec(prop_oneof![4 => Just(false), 1 => Just(true)], 144),
        ) {
            let seeds = bits[..nx * ny].to_vec();
            let got = vertex_transform(seeds.clone(), nx, ny);
            for (k, &d) in got.iter().enumerate() {
                let (x, y) = ((k % nx) as i64, (k / nx) as i64);
                let truth = seeds
                    .iter()
                    .enumerate()
                    .filter(|&(_, &s)| s)
                    .map(|(m, _)| ((m % nx) as i64 - x).pow(2) + ((m / nx) as i64 - y).pow(2))
                    .min()
                    .map_or(u32::MAX, |t| t as u32);
                prop_assert_eq!(d, truth, "vertex ({}, {})", x, y);
            }
        }

        /// Phase two against its definition, on rows with seeds anywhere or nowhere.
        #[test]
        fn the_envelope_is_the_minimum(g in proptest::collection::vec(prop_oneof![Just(FAR), 0u32..50], 1..60)) {
            let n = g.len();
            let mut out = vec![0; n];
            envelope(&g, &mut out, &mut vec![0; n], &mut vec![0; n], &mut vec![0; n]);
            for (x, &o) in out.iter().enumerate() {
                let truth = g
                    .iter()
                    .enumerate()
                    .filter(|&(_, &gi)| gi < FAR)
                    .map(|(i, &gi)| ((x as i64 - i as i64).pow(2) + i64::from(gi).pow(2)) as u32)
                    .min()
                    .unwrap_or(u32::MAX);
                prop_assert_eq!(o, truth);
            }
        }
    }
}
