//! The health check a run makes every few steps: what makes a run meaningless, named
//! with its step, node and value.

use super::*;

impl Simulation {
    /// Checks the state for what makes a run meaningless (cheap: one pass over the grid
    /// and the bodies' solid nodes): a non-finite or non-positive density, a non-finite
    /// velocity, a lattice Mach number above [`crate::units::MAX_MACH`], J ≤ 0 in a
    /// body, or a body's solid on an obstacle other than the one it is clamped to (a free
    /// body meets an obstacle through the fluid only, with no contact force). The error
    /// names the step, the node, the quantity and its value, or the body and the
    /// obstacle.
    pub fn health(&self) -> Result<()> {
        let (rho, ux, uy) = (self.rho(), self.ux(), self.uy());
        let fail = |i: usize, j: usize, quantity: &str, value: f64| Error::Health {
            step: self.steps,
            i,
            j,
            quantity: quantity.into(),
            value,
        };
        let c_s = lbrmt_kernels::d2q9::CS2.sqrt();
        // The worst node, not the first in scan order: a blow-up spreads from where it
        // starts, and the start is what the user needs.
        let mut lowest = (f64::INFINITY, 0, 0);
        let mut fastest = (0.0f64, 0, 0);
        for j in 0..self.ny() {
            let (r, u, v) = (rho.row(j), ux.row(j), uy.row(j));
            for i in 0..self.nx() {
                if !r[i].is_finite() {
                    return Err(fail(i, j, "density", r[i]));
                }
                if !u[i].is_finite() {
                    return Err(fail(i, j, "velocity x", u[i]));
                }
                if !v[i].is_finite() {
                    return Err(fail(i, j, "velocity y", v[i]));
                }
                if r[i] < lowest.0 {
                    lowest = (r[i], i, j);
                }
                let mach = u[i].hypot(v[i]) / c_s;
                if mach > fastest.0 {
                    fastest = (mach, i, j);
                }
            }
        }
        if lowest.0 <= 0.0 {
            return Err(fail(lowest.1, lowest.2, "density", lowest.0));
        }
        if fastest.0 > crate::units::MAX_MACH {
            return Err(fail(fastest.1, fastest.2, "lattice Mach number", fastest.0));
        }
        let domain = self.domain();
        for (k, w) in self.solids.iter().enumerate() {
            if let Some(((i, j), det)) = w.smallest_det(&domain)
                && (det.is_nan() || det <= 0.0)
            {
                return Err(fail(i, j, &format!("bodies[{k}] J = 1/det ∇ξ"), 1.0 / det));
            }
        }
        self.bodies_clear_of_obstacles()
    }

    /// A body's solid nodes (φ < 0) on an obstacle's. The obstacle's wall stops the
    /// body's fluid, but nothing holds its solid off the obstacle's nodes (no contact
    /// force), where its map would be advected by a velocity of 0 and the fluid it
    /// carries would not exist: a run where that happens is stopped there.
    fn bodies_clear_of_obstacles(&self) -> Result<()> {
        let Some(links) = &self.obstacles else {
            return Ok(());
        };
        let (nx, ny) = (self.nx() as isize, self.ny() as isize);
        for (k, w) in self.solids.iter().enumerate() {
            for x in w.solid_positions() {
                let (i, j) = (
                    (x[0].floor() as isize).rem_euclid(nx),
                    (x[1].floor() as isize).rem_euclid(ny),
                );
                let o = links.obstacle_at((j * nx + i) as usize);
                if let Some(o) = o.filter(|&o| w.clamped_to() != Some(o)) {
                    return Err(Error::Solid {
                        body: k,
                        what: format!(
                            "step {}: its solid reached obstacles[{o}] at node ({i}, {j}); bodies have no contact with obstacles: keep them apart",
                            self.steps
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}
