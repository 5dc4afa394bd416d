//! Prints the sheet's area (Σ H and solid nodes), centroid and stress every 2 500 steps,
//! and at the end the map's J = 1/det ∇ξ over the solid nodes at least 2 inside
//! (φ < −2): its range, and its mean over the back and the front halves.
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
    let f = sim.body_fields(0).unwrap();
    let d = &f.displacement;
    let (_, centroid) = sim.body_area_and_centroid(0).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    let mut halves = [(0.0, 0usize); 2];
    for j in 1..ny - 1 {
        for i in 1..nx - 1 {
            let k = j * nx + i;
            let phi = f.level_set[k];
            if phi.is_nan() || phi >= -2.0 {
                continue;
            }
            let grad = |c: usize| {
                [
                    0.5 * (d[c][k + 1] - d[c][k - 1]),
                    0.5 * (d[c][k + nx] - d[c][k - nx]),
                ]
            };
            let (gx, gy) = (grad(0), grad(1));
            let jac = 1.0 / ((1.0 - gx[0]) * (1.0 - gy[1]) - gx[1] * gy[0]);
            (lo, hi) = (lo.min(jac), hi.max(jac));
            // Back (upstream) or front half, about the centroid (wrapped into the grid).
            let x = i as f64 + 0.5;
            let ahead = (x - centroid[0].rem_euclid(nx as f64) + 1.5 * nx as f64)
                .rem_euclid(nx as f64)
                > 0.5 * nx as f64;
            let h = &mut halves[usize::from(ahead)];
            (h.0, h.1) = (h.0 + jac, h.1 + 1);
        }
    }
    println!(
        "J over the solid (φ < −2): [{lo:.3}, {hi:.3}]; mean {:.3} behind the centroid, {:.3} ahead",
        halves[0].0 / halves[0].1 as f64,
        halves[1].0 / halves[1].1 as f64
    );
}
