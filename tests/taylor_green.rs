//! Taylor–Green vortex decay (SPEC §6, §7): periodic 64², τ = 0.8, u₀ = 0.01.

mod common;

use common::slope;
use lbrmt::{Config, Initial, Simulation};
use lbrmt_kernels::d2q9::{CS2, viscosity};
use std::f64::consts::PI;

const N: usize = 64;
const TAU: f64 = 0.8;
const U0: f64 = 0.01;

/// ux = −u₀ cos(kx) sin(ky), uy = u₀ sin(kx) cos(ky) at the node centres, with the
/// pressure field p = −ρ₀u₀²/4 (cos 2kx + cos 2ky) carried by the density.
fn vortex() -> (Config, Vec<f64>, Vec<f64>) {
    let k = 2.0 * PI / N as f64;
    let (mut rho, mut ux, mut uy) = (vec![], vec![], vec![]);
    let (mut mode_x, mut mode_y) = (vec![], vec![]);
    for j in 0..N {
        for i in 0..N {
            let (x, y) = (k * (i as f64 + 0.5), k * (j as f64 + 0.5));
            mode_x.push(-x.cos() * y.sin());
            mode_y.push(x.sin() * y.cos());
            ux.push(U0 * mode_x.last().unwrap());
            uy.push(U0 * mode_y.last().unwrap());
            let p = -U0 * U0 / 4.0 * ((2.0 * x).cos() + (2.0 * y).cos());
            rho.push(1.0 + p / CS2);
        }
    }
    let mut config = Config::new(N, N, TAU);
    config.initial = Initial::Fields { rho, ux, uy };
    (config, mode_x, mode_y)
}

/// The velocity amplitude: projection of (ux, uy) onto the vortex mode.
fn amplitude(sim: &Simulation, mode_x: &[f64], mode_y: &[f64]) -> f64 {
    let (ux, uy) = (sim.ux().to_vec(), sim.uy().to_vec());
    let dot: f64 = (0..ux.len())
        .map(|n| ux[n] * mode_x[n] + uy[n] * mode_y[n])
        .sum();
    let norm: f64 = (0..ux.len())
        .map(|n| mode_x[n] * mode_x[n] + mode_y[n] * mode_y[n])
        .sum();
    dot / norm
}

#[test]
fn velocity_amplitude_decays_at_two_nu_k_squared() {
    // The scalar reference and the default (fastest) kernel.
    for kernel in [Some(lbrmt::Variant::REFERENCE), None] {
        decay_rate_with(kernel);
    }
}

fn decay_rate_with(kernel: Option<lbrmt::Variant>) {
    let (mut config, mode_x, mode_y) = vortex();
    config.kernel = kernel;
    let mut sim = Simulation::new(config).unwrap();
    let a0 = amplitude(&sim, &mode_x, &mode_y);
    assert!((a0 - U0).abs() < 1e-12, "initial amplitude {a0}");
    let (mut t, mut log_a) = (vec![0.0], vec![a0.ln()]);
    loop {
        sim.step();
        let a = amplitude(&sim, &mode_x, &mode_y);
        t.push(sim.steps() as f64);
        log_a.push(a.ln());
        if a < 0.5 * a0 {
            break;
        }
        assert!(sim.steps() < 100_000, "no decay to half");
    }
    let k = 2.0 * PI / N as f64;
    let expected = 2.0 * viscosity(TAU) * k * k;
    let rate = -slope(&t, &log_a);
    let err = (rate - expected).abs() / expected;
    eprintln!(
        "Taylor–Green, kernel {kernel:?}: fitted rate {rate:.6e}, 2νk² = {expected:.6e}, relative error {err:.2e}, {} steps",
        sim.steps()
    );
    assert!(
        err <= 2e-3,
        "decay rate {rate:e} vs 2νk² = {expected:e}: relative error {err:.2e}"
    );
}
