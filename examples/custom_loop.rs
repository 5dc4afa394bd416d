//! A custom loop around the library: a channel with a soft disc, stepped in blocks of N
//! steps; after each block it reads the velocity without a copy (row by row from the
//! borrowed grid) and changes the driving force, as an outer solver would.
//! `cargo run --release --example custom_loop -- [N]` (default 200).
use lbrmt::{Body, BodyShape, Boundaries, Config, Forcing, Simulation};

fn main() -> Result<(), lbrmt::Error> {
    let every: u64 = std::env::args()
        .nth(1)
        .map_or(200, |s| s.parse().expect("N is a number"));
    let (nx, ny) = (160, 64);
    let mut config = Config::new(nx, ny, 0.9);
    config.boundaries = Boundaries::channel();
    config.forcing = Forcing::Uniform([1e-6, 0.0]);
    let mut body = Body::whole_domain(2e-4, 6e-4);
    body.shape = BodyShape::Disc {
        center: [40.0, 32.0],
        radius: 10.0,
    };
    config.bodies = vec![body];
    config.threads = Some(2);
    let mut sim = Simulation::new(config)?;
    let target = 0.01;
    for block in 0..10 {
        sim.try_run(every)?;
        // The centre line's velocity, read in place.
        let ux = sim.ux();
        let peak = ux.row(ny / 2).iter().copied().fold(f64::MIN, f64::max);
        // A crude controller: push harder until the peak speed reaches the target.
        let force = if peak < target { 2e-6 } else { 0.5e-6 };
        sim.set_forcing(&Forcing::Uniform([force, 0.0]))?;
        let (_, c) = sim.body_area_and_centroid(0).expect("a disc");
        println!(
            "block {block}: step {}, peak u_x {peak:.5}, force {force:.1e}, disc at x = {:.2}",
            sim.steps(),
            c[0]
        );
    }
    Ok(())
}
