//! Measures the round trip of one rayon `join` inside a 2-thread pool (the per-step
//! synchronisation cost of the tiled step), with and without spinning work in between.
use std::time::Instant;
fn main() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for gap_us in [0u64, 2, 20] {
        let n = 20000;
        let t = pool.install(|| {
            let t0 = Instant::now();
            for _ in 0..n {
                let s = Instant::now();
                while s.elapsed().as_micros() < gap_us as u128 {}
                rayon::join(|| std::hint::black_box(1), || std::hint::black_box(2));
            }
            t0.elapsed().as_secs_f64()
        });
        println!(
            "gap {gap_us:>2} µs: {:.2} µs per join (beyond the gap)",
            t / n as f64 * 1e6 - gap_us as f64
        );
    }
    for gap_us in [0u64, 2] {
        let n = 20000;
        let t0 = Instant::now();
        for _ in 0..n {
            let s = Instant::now();
            while s.elapsed().as_micros() < gap_us as u128 {}
            pool.broadcast(|_| std::hint::black_box(1));
        }
        println!(
            "broadcast from outside, gap {gap_us} µs: {:.2} µs",
            t0.elapsed().as_secs_f64() / n as f64 * 1e6 - gap_us as f64
        );
    }
}
