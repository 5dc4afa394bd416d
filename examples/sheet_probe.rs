//! Prints the sheet's area (Σ H and solid nodes), centroid and stress every 2 500 steps.
use lbrmt::{Body, BodyShape, Config, Simulation};
fn main() {
    let band: u8 = std::env::args().nth(1).map_or(6, |a| a.parse().unwrap());
    // Refinement by r at fixed τ (diffusive scaling): Δx/r, Δt/r², u/r, G/r², steps × r².
    let r: usize = std::env::args().nth(2).map_or(1, |a| a.parse().unwrap());
    let rf = r as f64;
    let (nx, ny, tau) = (300 * r, 100 * r, 1.0);
    let force = 8.0 * lbrmt_kernels::d2q9::viscosity(tau) * (1.0 / 60.0 / rf) / (ny * ny) as f64;
    let mut config = Config::new(nx, ny, tau);
    config.boundaries = lbrmt::Boundaries::channel();
    config.forcing = lbrmt::Forcing::Uniform([force, 0.0]);
    let g = 1e-4 / (rf * rf);
    let mut body = Body::whole_domain(g, 3.0 * g);
    body.shape = BodyShape::Rectangle {
        center: [60.0 * rf, 50.0 * rf],
        width: 20.0 * rf,
        height: 30.0 * rf,
    };
    body.band_layers = Some(band);
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    let (a0, _) = sim.body_area_and_centroid(0).unwrap();
    let n0 = sim.body_solid_nodes(0).unwrap() as f64;
    let r0 = sim.body_reference_area(0).unwrap();
    for _ in 0..10 {
        sim.run(2500 * (r * r) as u64);
        if let Some(e) = sim.failure() {
            println!("{e}");
            break;
        }
        let (a, c) = sim.body_area_and_centroid(0).unwrap();
        let n = sim.body_solid_nodes(0).unwrap() as f64;
        let r = sim.body_reference_area(0).unwrap();
        print!("ΣH det∇ξ {:+.3} %  ", 100.0 * (r / r0 - 1.0));
        println!(
            "step {:>6}: ΣH {:+.3} %, nodes {:+.3} %, centroid ({:.1}, {:.2}), max|Hσ| {:.2} G",
            sim.steps(),
            100.0 * (a / a0 - 1.0),
            100.0 * (n / n0 - 1.0),
            c[0],
            c[1],
            sim.body_max_stress(0).unwrap().unwrap() / g
        );
    }
}
