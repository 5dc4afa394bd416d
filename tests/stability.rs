//! Stability of the coupled step (SPEC §7): an all-solid periodic 32² box seeded with
//! 1e-6 velocity noise must calm down, for τ ∈ {0.6, 0.8, 1.0} and each preset's
//! material; without the velocity filter the same box blows up.

mod common;

use common::Rng;
use lbrmt::{Body, Config, Initial, Simulation};

const N: usize = 32;

/// Lattice G and κ of the presets (SPEC §6): shear-wave, sheet, rotor, cavity-disc.
const MATERIALS: [(&str, f64, f64); 4] = [
    ("shear-wave", 0.01, 0.03),
    ("sheet", 1.0e-4, 3.0e-4),
    ("rotor", 6.7e-4, 2.01e-3),
    ("cavity-disc", 6.94e-4, 0.0),
];

/// Kinetic energy of the fluctuations: the mean flow and the two modes LB conserves
/// exactly (uₓ at k = (π, 0), u_y at k = (0, π)) removed.
fn fluctuation_energy(sim: &Simulation) -> f64 {
    let (ux, uy) = (sim.ux().to_vec(), sim.uy().to_vec());
    let n = ux.len() as f64;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
    let (mx, my) = (mean(&ux), mean(&uy));
    let sign = |k: usize| if k.is_multiple_of(2) { 1.0 } else { -1.0 };
    let (mut e, mut px, mut py) = (0.0, 0.0, 0.0);
    for (k, (u, v)) in ux.iter().zip(&uy).enumerate() {
        let (i, j) = (k % N, k / N);
        e += (u - mx).powi(2) + (v - my).powi(2);
        px += (u - mx) * sign(i);
        py += (v - my) * sign(j);
    }
    e - px * px / n - py * py / n
}

fn noisy_box(tau: f64, g: f64, kappa: f64, filter: bool) -> Simulation {
    let mut rng = Rng::new(42);
    let mut config = Config::new(N, N, tau);
    config.initial = Initial::Fields {
        rho: vec![1.0; N * N],
        ux: rng.field(N * N, 1e-6),
        uy: rng.field(N * N, 1e-6),
    };
    let mut body = Body::whole_domain(g, kappa);
    body.filter_velocity = filter;
    config.bodies = vec![body];
    Simulation::new(config).unwrap()
}

#[test]
fn noise_in_an_all_solid_box_decays_for_every_preset_material() {
    for tau in [0.6, 0.8, 1.0] {
        for (name, g, kappa) in MATERIALS {
            let mut sim = noisy_box(tau, g, kappa, true);
            let start = fluctuation_energy(&sim);
            let mut ratio = f64::NAN;
            for _ in 0..50 {
                sim.run(100);
                ratio = fluctuation_energy(&sim) / start;
                if ratio < 1e-6 {
                    break;
                }
            }
            eprintln!(
                "τ = {tau}, {name}: fluctuation energy ratio {ratio:.2e} after {} steps",
                sim.steps()
            );
            assert!(
                ratio < 1e-6,
                "τ = {tau}, {name}: ratio {ratio:e} after 5 000 steps"
            );
        }
    }
}

#[test]
fn without_the_filter_the_same_box_blows_up() {
    let (_, g, kappa) = MATERIALS[0];
    let mut sim = noisy_box(0.8, g, kappa, false);
    let start = fluctuation_energy(&sim);
    sim.run(2000);
    let ratio = fluctuation_energy(&sim) / start;
    eprintln!("without the filter, after 2 000 steps: fluctuation energy ratio {ratio:e}");
    assert!(
        ratio.is_nan() || ratio >= 1e6,
        "without the filter the noise should grow: ratio {ratio:e}"
    );
}
