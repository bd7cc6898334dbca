//! Loads a map and prints what it holds and how long each step took:
//! `cargo run --release -p ros-map --example load_map -- maps/100by100_10.yaml`.
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file = std::env::args().nth(1).ok_or("usage: load_map MAP.yaml")?;
    let t = Instant::now();
    let grid = ros_map::load(std::path::Path::new(&file))?;
    let read = t.elapsed();
    let t = Instant::now();
    let map = geometry::GridObstacles::new(grid, false);
    let transform = t.elapsed();
    let t = Instant::now();
    let components = map.components(0.3);
    let labels = t.elapsed();
    let g = map.grid();
    let blocked = (0..g.rows())
        .flat_map(|r| (0..g.cols()).map(move |c| (c, r)))
        .filter(|&(c, r)| map.blocks(c, r))
        .count();
    println!(
        "{file}: {} × {} cells at {} m, {blocked} blocked; read {read:.1?}, distance transform {transform:.1?}, components (r = 0.3 m) {labels:.1?}",
        g.cols(),
        g.rows(),
        g.resolution()
    );
    let _ = components;
    Ok(())
}
