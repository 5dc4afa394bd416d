//! Times `Simulation::run` for a grid, thread count and tile height given on the command line.
use lbrmt::bench::{Timing, bench_config, time_steps};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (nx, ny, threads, height): (usize, usize, usize, usize) = (
        a[1].parse().unwrap(),
        a[2].parse().unwrap(),
        a[3].parse().unwrap(),
        a[4].parse().unwrap(),
    );
    let v = a
        .get(5)
        .map_or("fused-f64x8/uniform", |s| s.as_str())
        .parse()
        .unwrap();
    let mut c = bench_config(v, nx, ny, threads, true);
    c.tile_height = Some(height);
    let mut sim = lbrmt::Simulation::new(c).unwrap();
    let t = Timing {
        min_time: std::time::Duration::from_millis(400),
        repeats: 3,
        pin: true,
    };
    println!(
        "{nx}x{ny} threads {threads} tile {height}: {:.1} MLUPS",
        time_steps(&mut sim, t)
    );
}
