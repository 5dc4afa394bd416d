//! The `rotor` of SPEC §6 (a seven-pointed star anchored at the centre of the 300 × 100
//! channel, turned by θ = π/2 (1 − cos(2π t/8000))), run until it stops or 8 000 steps
//! pass, printing every 500 steps. `cargo run --release --example rotor_probe [LAYERS]`.
//! With φ kept as φ₀(ξ) in the band it stopped at step 4 095, at the reversal (θ = π),
//! where the bent tips stretch the map so much that φ no longer rises across the band;
//! with the band's φ a distance (src/solid/reinit.rs) it passes, and stops near step
//! 7 250, when the curled tips, one or two nodes thick, break up.
use lbrmt::{Anchor, Body, BodyShape, Boundaries, Config, Simulation};

fn main() {
    let layers: Option<u8> = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("LAYERS is a number"));
    let center = [150.0, 50.0];
    let mut config = Config::new(300, 100, 1.0);
    config.boundaries = Boundaries::channel();
    let g = 1.0 / 1500.0;
    let mut body = Body::whole_domain(g, 3.0 * g);
    body.shape = BodyShape::Star {
        center,
        tip_radius: 30.0,
        valley_radius: 15.0,
    };
    body.anchor = Some(Anchor {
        center,
        radius: 5.0,
        amplitude: std::f64::consts::FRAC_PI_2,
        period: 8000.0,
    });
    body.band_layers = layers;
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).expect("the rotor case");
    while sim.steps() < 8000 {
        sim.run(500);
        let (area, _) = sim.body_area_and_centroid(0).expect("a body with a shape");
        let stress = sim.body_max_stress(0).expect("a body").unwrap_or(f64::NAN);
        println!(
            "step {:>5}: area {area:.1}, max |Hσ| {:.2} G",
            sim.steps(),
            stress / g
        );
        if let Some(e) = sim.failure() {
            println!("stopped: {e}");
            break;
        }
    }
}
