//! The stability test of SPEC §7: an all-solid periodic 32² box seeded with 1e-6 random
//! velocity noise must calm down; swept over the material, it measures the envelope of
//! stable (τ, G, κ) that the units checks refuse to leave.

use crate::config::{Config, Initial};
use crate::error::Result;
use crate::simulation::Simulation;
use crate::solid::Body;

/// Side of the noise box.
pub const BOX: usize = 32;
/// Amplitude of the initial velocity noise.
pub const NOISE: f64 = 1e-6;
/// Steps within which the fluctuation energy must fall below [`CALM`] of its start.
pub const STEPS: u64 = 5000;
/// The fraction of the initial fluctuation energy that counts as calm.
pub const CALM: f64 = 1e-6;

/// What became of the noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Fluctuation energy over its start when the run stopped (NaN if it blew up).
    pub ratio: f64,
    /// Steps run.
    pub steps: u64,
}

impl Outcome {
    /// Whether the noise calmed down within [`STEPS`] (the test of SPEC §7).
    pub fn calmed(&self) -> bool {
        self.ratio < CALM
    }

    /// Whether the noise grew or blew up: unstable, as opposed to only slow to calm
    /// (at τ = 0.55 the solid's low viscosity leaves ~1e-4 of the energy after 5 000
    /// steps, decaying, not growing).
    pub fn grew(&self) -> bool {
        self.ratio.is_nan() || self.ratio >= 1.0
    }
}

/// Kinetic energy of the fluctuations: the mean flow and the two modes LB conserves
/// exactly (uₓ at k = (π, 0), u_y at k = (0, π)) removed.
pub fn fluctuation_energy(sim: &Simulation) -> f64 {
    let (ux, uy) = (sim.ux().to_vec(), sim.uy().to_vec());
    let nx = sim.nx();
    let n = ux.len() as f64;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
    let (mx, my) = (mean(&ux), mean(&uy));
    let sign = |k: usize| if k.is_multiple_of(2) { 1.0 } else { -1.0 };
    let (mut e, mut px, mut py) = (0.0, 0.0, 0.0);
    for (k, (u, v)) in ux.iter().zip(&uy).enumerate() {
        let (i, j) = (k % nx, k / nx);
        e += (u - mx).powi(2) + (v - my).powi(2);
        px += (u - mx) * sign(i);
        py += (v - my) * sign(j);
    }
    e - px * px / n - py * py / n
}

/// The noise box for relaxation time `tau` and material (G, κ), with or without the
/// advection-velocity filter, seeded deterministically.
pub fn noise_box(tau: f64, g: f64, kappa: f64, filter: bool) -> Result<Simulation> {
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let mut noise = || {
        // xorshift64*: deterministic noise without a dependency.
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let z = state.wrapping_mul(0x2545_F491_4F6C_DD1D);
        NOISE * ((z >> 11) as f64 / (1u64 << 52) as f64 - 1.0)
    };
    let n = BOX * BOX;
    let mut config = Config::new(BOX, BOX, tau);
    config.initial = Initial::Fields {
        rho: vec![1.0; n],
        ux: (0..n).map(|_| noise()).collect(),
        uy: (0..n).map(|_| noise()).collect(),
    };
    let mut body = Body::whole_domain(g, kappa);
    body.filter_velocity = filter;
    config.bodies = vec![body];
    Simulation::new(config)
}

/// Runs the noise box until it calms, blows up, or [`STEPS`] pass.
pub fn run_noise_box(tau: f64, g: f64, kappa: f64, filter: bool) -> Result<Outcome> {
    let mut sim = noise_box(tau, g, kappa, filter)?;
    let start = fluctuation_energy(&sim);
    let mut ratio = 1.0;
    while sim.steps() < STEPS {
        sim.run(100);
        ratio = fluctuation_energy(&sim) / start;
        if ratio < CALM || !ratio.is_finite() || ratio > 1e12 {
            break;
        }
    }
    Ok(Outcome {
        ratio: if ratio.is_finite() { ratio } else { f64::NAN },
        steps: sim.steps(),
    })
}

/// The shear moduli of the sweep: 1e-4 doubling up to 0.3.
pub fn sweep_moduli() -> Vec<f64> {
    std::iter::successors(Some(1e-4), |g| Some(g * 2.0))
        .take_while(|&g| g <= 0.3)
        .collect()
}

/// One line of the envelope, for a τ and κ/G.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeRow {
    /// Relaxation time.
    pub tau: f64,
    /// Bulk over shear modulus.
    pub kappa_over_g: f64,
    /// The largest G of the sweep whose noise calmed, every smaller one calming too
    /// (0 if none).
    pub largest_calm_g: f64,
    /// The largest G of the sweep below the first that grew.
    pub largest_stable_g: f64,
    /// The first G of the sweep whose noise grew (infinite if none did).
    pub first_unstable_g: f64,
}

/// Runs the sweep of SPEC §7 for the given τ and κ/G.
pub fn sweep(taus: &[f64], kappa_ratios: &[f64]) -> Result<Vec<EnvelopeRow>> {
    let moduli = sweep_moduli();
    let mut rows = Vec::new();
    for &tau in taus {
        for &ratio in kappa_ratios {
            let (mut calm, mut stable, mut first_unstable) = (0.0, 0.0, f64::INFINITY);
            let mut all_calm = true;
            for &g in &moduli {
                let outcome = run_noise_box(tau, g, ratio * g, true)?;
                if outcome.grew() {
                    first_unstable = g;
                    break;
                }
                stable = g;
                all_calm &= outcome.calmed();
                if all_calm {
                    calm = g;
                }
            }
            rows.push(EnvelopeRow {
                tau,
                kappa_over_g: ratio,
                largest_calm_g: calm,
                largest_stable_g: stable,
                first_unstable_g: first_unstable,
            });
        }
    }
    Ok(rows)
}

/// The τ and κ/G of the sweep of SPEC §7.
pub const SWEEP_TAUS: [f64; 5] = [0.55, 0.6, 0.8, 1.0, 1.5];
/// The κ/G of the sweep.
pub const SWEEP_KAPPA_RATIOS: [f64; 2] = [0.0, 3.0];

const fn row(tau: f64, kappa_over_g: f64, calm: f64, stable: f64, unstable: f64) -> EnvelopeRow {
    EnvelopeRow {
        tau,
        kappa_over_g,
        largest_calm_g: calm,
        largest_stable_g: stable,
        first_unstable_g: unstable,
    }
}

/// The envelope as measured on 2026-12-14 by `lbrmt stability` (the sweep of SPEC §7
/// over [`SWEEP_TAUS`] × [`SWEEP_KAPPA_RATIOS`] × [`sweep_moduli`]); the ignored test
/// `recorded_envelope_is_what_the_sweep_measures` re-measures it.
pub const ENVELOPE: [EnvelopeRow; 10] = [
    row(0.55, 0.0, 0.0, 0.0256, 0.0512),
    row(0.55, 3.0, 0.0, 0.0064, 0.0128),
    row(0.6, 0.0, 0.0128, 0.0512, 0.1024),
    row(0.6, 3.0, 0.0128, 0.0128, 0.0256),
    row(0.8, 0.0, 0.1024, 0.1024, 0.2048),
    row(0.8, 3.0, 0.0256, 0.0512, 0.1024),
    row(1.0, 0.0, 0.2048, 0.2048, f64::INFINITY),
    row(1.0, 3.0, 0.0512, 0.0512, 0.1024),
    row(1.5, 0.0, 0.2048, 0.2048, f64::INFINITY),
    row(1.5, 3.0, 0.1024, 0.1024, 0.2048),
];

/// The largest shear modulus the units checks accept for `tau` and `kappa_over_g`: half
/// the largest stable G of [`ENVELOPE`] (SPEC §7's factor-2 margin), taking the
/// smallest over the measured rows that bracket τ and κ/G. `None` outside the measured
/// ranges (τ < 0.55 or > 1.5, κ/G < 0 or > 3): there the step was never tested.
pub fn largest_accepted_shear_modulus(tau: f64, kappa_over_g: f64) -> Option<f64> {
    let bracket = |values: &[f64], v: f64| -> Option<(f64, f64)> {
        let lo = values
            .iter()
            .copied()
            .filter(|&x| x <= v)
            .fold(f64::NEG_INFINITY, f64::max);
        let hi = values
            .iter()
            .copied()
            .filter(|&x| x >= v)
            .fold(f64::INFINITY, f64::min);
        (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    };
    let (t0, t1) = bracket(&SWEEP_TAUS, tau)?;
    let (k0, k1) = bracket(&SWEEP_KAPPA_RATIOS, kappa_over_g)?;
    ENVELOPE
        .iter()
        .filter(|r| (r.tau == t0 || r.tau == t1) && (r.kappa_over_g == k0 || r.kappa_over_g == k1))
        .map(|r| r.largest_stable_g / 2.0)
        .reduce(f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_accepted_modulus_takes_the_bracketing_minimum_with_a_margin() {
        assert_eq!(largest_accepted_shear_modulus(0.8, 3.0), Some(0.0256));
        // Between τ = 0.6 and 0.8 and κ/G between 0 and 3: the smallest of four rows.
        assert_eq!(largest_accepted_shear_modulus(0.7, 1.0), Some(0.0064));
        assert_eq!(largest_accepted_shear_modulus(0.5, 3.0), None);
        assert_eq!(largest_accepted_shear_modulus(0.8, 4.0), None);
    }
}
