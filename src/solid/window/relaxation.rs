//! The density relaxation that ties a body's fluid mass to its map
//! ([`super::Body::density_relaxation`], `docs/method.md`, "Tying the body's mass to
//! its map").

use super::{Domain, WindowedBody};
use lbrmt_kernels::stress::smoothed_heaviside;

impl WindowedBody {
    /// The fraction of the density gap closed each step; 0 when off.
    pub fn density_relaxation(&self) -> f64 {
        self.density_relaxation
    }

    /// Appends, for each solid node (φ < 0) whose centred stencil has d and that is not
    /// on its clamp, its grid index and −a (ρ − ρ_rest det ∇ξ), a the body's relaxation:
    /// the same nodes and the same ρ_rest/J as [`WindowedBody::density_mismatch`]. The
    /// caller removes the body's mean so that its mass is kept. Nothing if a = 0.
    pub(crate) fn density_gaps(&self, domain: &Domain, rho: &[f64], out: &mut Vec<(usize, f64)>) {
        let a = self.density_relaxation;
        if a == 0.0 {
            return;
        }
        self.for_each_run(domain, |k0, g0, len| {
            for n in 0..len {
                let k = k0 + n;
                if self.layer[k] != 0
                    || !self.owned(k)
                    || !self.has_centred_stencil(k)
                    || self.on_clamp(domain, k)
                {
                    continue;
                }
                let rest = 1.0 + smoothed_heaviside(self.phi[k], self.blur) * (self.density - 1.0);
                let target = rest * self.map_determinant(k);
                out.push((g0 + n, -a * (rho[g0 + n] - target)));
            }
        });
    }
}
