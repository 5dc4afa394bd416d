//! A fixed number of `sheet` steps on one thread, for callgrind.
use lbrmt::{Body, BodyShape, Config, Simulation};
fn main() {
    let steps: u64 = std::env::args().nth(1).map_or(200, |a| a.parse().unwrap());
    let (nx, ny, tau) = (300, 100, 1.0);
    let force = 8.0 * lbrmt_kernels::d2q9::viscosity(tau) * (1.0 / 60.0) / (ny * ny) as f64;
    let mut config = Config::new(nx, ny, tau);
    config.boundaries = lbrmt::Boundaries::channel();
    config.forcing = lbrmt::Forcing::Uniform([force, 0.0]);
    config.threads = Some(1);
    let mut body = Body::whole_domain(1e-4, 3e-4);
    body.shape = BodyShape::Rectangle {
        center: [60.0, 50.0],
        width: 20.0,
        height: 30.0,
    };
    body.band_layers = Some(6);
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    sim.run(steps);
    println!("{:?}", sim.body_area_and_centroid(0));
}
