//! Runs a fixed number of steps, for instruction counts under callgrind:
//! `valgrind --tool=callgrind target/.../examples/count_steps NX NY STEPS KERNEL`.
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (nx, ny, steps): (usize, usize, u64) = (
        a[1].parse().unwrap(),
        a[2].parse().unwrap(),
        a[3].parse().unwrap(),
    );
    let kernel: lbrmt::Variant = a[4].parse().unwrap();
    let mut sim =
        lbrmt::Simulation::new(lbrmt::bench::bench_config(kernel, nx, ny, 1, false)).unwrap();
    sim.run(steps);
    println!("{}", sim.ux().at(nx / 2, ny / 2));
}
