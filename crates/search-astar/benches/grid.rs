//! A* expansions on a 200 × 200 grid with a wall: the cost of one expansion is the run
//! time divided by the expansions reported.
use criterion::{Criterion, criterion_group, criterion_main};
use search_astar::astar_with_stats;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let n = 200i32;
    let blocked = |x: i32, y: i32| x == n / 2 && y < n - 10;
    let succ = |&(x, y): &(i32, i32)| {
        [(1, 0), (-1, 0), (0, 1), (0, -1)]
            .into_iter()
            .map(move |(dx, dy)| (x + dx, y + dy))
            .filter(|&(a, b)| a >= 0 && b >= 0 && a < n && b < n && !blocked(a, b))
            .map(|p| (p, 1u32))
    };
    let goal = (n - 1, 0);
    let h = |&(x, y): &(i32, i32)| ((goal.0 - x).abs() + (goal.1 - y).abs()) as u32;
    let (_, stats) = astar_with_stats(&(0, 0), succ, h, |p| *p == goal);
    println!(
        "astar/grid_200_wall: {} expansions per search",
        stats.expanded
    );
    c.bench_function("astar/grid_200_wall", |b| {
        b.iter(|| astar_with_stats(black_box(&(0, 0)), succ, h, |p| *p == goal))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
