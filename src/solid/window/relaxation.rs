//! The density relaxation that ties a body's fluid mass to its map
//! ([`super::Body::density_relaxation`], `docs/method.md`, "Tying the body's mass to
//! its map").

use super::{Domain, WindowedBody};

impl WindowedBody {
    /// The fraction of the density gap closed each step; 0 when off.
    pub fn density_relaxation(&self) -> f64 {
        self.density_relaxation
    }

    /// Appends, for each solid node (φ < 0) whose centred stencil has d and that is not
    /// on its clamp, its grid index and −a (ρ − ρ_rest det ∇ξ), a the body's relaxation:
    /// the nodes and ρ_rest/J of [`WindowedBody::density_mismatch`]. The caller removes
    /// the body's mean so that its mass is kept. Nothing if a = 0.
    pub(crate) fn density_gaps(&self, domain: &Domain, rho: &[f64], out: &mut Vec<(usize, f64)>) {
        let a = self.density_relaxation;
        if a == 0.0 {
            return;
        }
        self.for_each_map_density(domain, |g, target| out.push((g, -a * (rho[g] - target))));
    }
}
