//! The shear wave of SPEC §6: an all-solid periodic domain carrying a plane shear wave,
//! and the exact solution of the linearised problem it is measured against (the
//! convergence study of `lbrmt convergence shear-wave` runs it on several grids).
//!
//! With k = 2π/L, c² = G/ρ, ν = c_s²(τ_s − ½), λ = νk²/2, ω = √(c²k² − λ²) and
//! θ = k(x − U₀t) − ωt:
//!
//! ```text
//! v_y = −A e^(−λt) sin θ,   ξ = (x − U₀t,  y + A e^(−λt) (ω cos θ − λ sin θ) / (ω² + λ²))
//! ```
//!
//! Every grid runs to the same physical time, one period 2π/ω, and reports
//! E_ξ = (1/N) Σ (|ΔX| + |ΔY|) / L and E_v = (1/N) Σ |Δv_y| / A.

use crate::boundary::Boundaries;
use crate::config::{Config, Initial};
use crate::error::{Error, Result};
use crate::simulation::Simulation;
use crate::solid::Body;
use lbrmt_kernels::d2q9::viscosity;
use std::f64::consts::PI;

/// One shear-wave run, in lattice units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearWave {
    /// Nodes along x (the wavelength L).
    pub n: usize,
    /// Nodes along y: the wave is y-invariant, so a strip of 4 suffices.
    pub ny: usize,
    /// Relaxation time (fluid and solid alike).
    pub tau: f64,
    /// Shear wave speed c (G = c² ρ).
    pub wave_speed: f64,
    /// Bulk modulus over shear modulus (J = 1 for the wave, so κ does not enter).
    pub kappa_over_g: f64,
    /// Displacement amplitude A/ω over L.
    pub displacement_amplitude: f64,
    /// Uniform flow U₀ along x carrying the wave.
    pub drift: f64,
    /// Relax the solid with the thesis's τ_s = τ + ½ while comparing with the exact
    /// solution for the viscosity it assumed, c_s²(τ − ½) (SPEC erratum 1).
    pub thesis_viscosity: bool,
}

impl ShearWave {
    /// The SPEC §6 preset on an `n × 4` strip: c = 0.1, τ = 0.8, κ = 3G, A/ω = 1e-5 L.
    pub fn preset(n: usize, drift: f64) -> Self {
        ShearWave {
            n,
            ny: 4,
            tau: 0.8,
            wave_speed: 0.1,
            kappa_over_g: 3.0,
            displacement_amplitude: 1e-5,
            drift,
            thesis_viscosity: false,
        }
    }

    fn constants(&self) -> (f64, f64, f64, f64) {
        let k = 2.0 * PI / self.n as f64;
        let lambda = viscosity(self.tau) * k * k / 2.0;
        let omega = (self.wave_speed * self.wave_speed * k * k - lambda * lambda).sqrt();
        let amplitude = omega * self.displacement_amplitude * self.n as f64;
        (k, lambda, omega, amplitude)
    }

    /// The exact (d_x, d_y, v_y) at node centre x and time t.
    pub fn exact(&self, x: f64, t: f64) -> (f64, f64, f64) {
        let (k, lambda, omega, a) = self.constants();
        let theta = k * (x - self.drift * t) - omega * t;
        let decay = a * (-lambda * t).exp();
        let eta = decay * (omega * theta.cos() - lambda * theta.sin())
            / (omega * omega + lambda * lambda);
        (self.drift * t, -eta, -decay * theta.sin())
    }

    /// Steps in one period 2π/ω.
    pub fn steps(&self) -> u64 {
        let (_, _, omega, _) = self.constants();
        (2.0 * PI / omega).round() as u64
    }

    /// The configuration of the run.
    pub fn config(&self) -> Result<Config> {
        let (nx, ny) = (self.n, self.ny);
        if !(self.wave_speed.is_finite() && self.wave_speed > 0.0) {
            return Err(Error::out_of_range(
                "wave_speed",
                self.wave_speed,
                "must be a finite number > 0",
            ));
        }
        let g = self.wave_speed * self.wave_speed;
        let mut config = Config::new(nx, ny, self.tau);
        config.boundaries = Boundaries::periodic();
        let node = |i: usize| self.exact(i as f64 + 0.5, 0.0);
        let per_node =
            |f: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..nx * ny).map(|n| f(n % nx)).collect() };
        config.initial = Initial::Fields {
            rho: vec![1.0; nx * ny],
            ux: vec![self.drift; nx * ny],
            uy: per_node(&|i| node(i).2),
        };
        let mut body = Body::whole_domain(g, self.kappa_over_g * g);
        if self.thesis_viscosity {
            body.tau = Some(self.tau + 0.5);
        }
        body.initial_displacement = Some([per_node(&|i| node(i).0), per_node(&|i| node(i).1)]);
        config.bodies = vec![body];
        Ok(config)
    }

    /// Runs one period and returns (E_ξ, E_v).
    pub fn errors(&self) -> Result<(f64, f64)> {
        let mut sim = Simulation::new(self.config()?)?;
        let steps = self.steps();
        sim.run(steps);
        let (_, _, _, a) = self.constants();
        let t = steps as f64;
        let body = sim.body_fields(0).ok_or_else(|| Error::Solid {
            body: 0,
            what: "the wave's body is missing".into(),
        })?;
        let [dx, dy] = &body.displacement;
        let uy = sim.uy();
        let (mut e_xi, mut e_v) = (0.0, 0.0);
        for j in 0..self.ny {
            for i in 0..self.n {
                let (ex, ey, ev) = self.exact(i as f64 + 0.5, t);
                let k = j * self.n + i;
                e_xi += (dx[k] - ex).abs() + (dy[k] - ey).abs();
                e_v += (uy.at(i, j) - ev).abs();
            }
        }
        let nodes = (self.n * self.ny) as f64;
        Ok((e_xi / nodes / self.n as f64, e_v / nodes / a))
    }
}
