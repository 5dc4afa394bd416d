//! The bodies' density relaxation ([`crate::Body::density_relaxation`]), applied to the
//! post-collision populations after each step's kernel and before its boundary pass, so
//! that the ghost fill, the folds and the obstacles' links see the relaxed populations
//! as they see any other post-collision state. Wherever a layout keeps population q of
//! node x, it takes the same w_q δρ(x) in one addition, so the two-buffer and in-place
//! kernels keep their identical bits.

use super::Simulation;
use super::row_blocks::{for_row_blocks, rows_touched};
use crate::lattice::{Field, HALO};
use crate::team::Team;
use lbrmt_kernels::d2q9::{CX, CY, OPP, Q, W};

/// Where the kernel just run left the post-collision population q of node x.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Collided {
    /// At x in q's array: the two-buffer step and the in-place local half.
    AtNode,
    /// At x + c_q in the array of q̄: the in-place streaming half.
    Streamed,
}

impl Simulation {
    /// Adds each relaxing body's w_q δρ to the post-collision populations, δρ from
    /// [`crate::solid::WindowedBody::density_gaps`] over the body's nodes outside the
    /// obstacles, less its mean there (the body's mass is kept to round-off), the bodies
    /// in order (the bits do not depend on the threads). Nodes with a link to an
    /// obstacle are left out: held near a density of the map's there, they keep a
    /// steady density gradient along the links that the links' interpolated
    /// bounce-back turns into a steady gain or loss of mass (`docs/method.md`, "Tying
    /// the body's mass to its map"), where left free they settle.
    pub(super) fn relax_body_density(&mut self, team: &Team, collided: Collided) {
        if self.solids.iter().all(|w| w.density_relaxation() == 0.0) {
            return;
        }
        let domain = self.domain();
        let shape = domain.shape;
        let (rho, links) = (self.lattice.field(Field::Rho), self.obstacles.as_ref());
        // Each body's gaps on its own thread (they read the grid's ρ only), with their
        // mean, summed in the order found; then sorted by node, for the blocks below.
        let per_body = team.map(self.solids.len(), |k| {
            let w = &self.solids[k];
            let mut gaps = Vec::new();
            w.density_gaps(&domain, rho, &mut gaps);
            if let Some(links) = links {
                let covered = |i: isize, j: isize| {
                    (0..shape.nx as isize).contains(&i)
                        && (0..shape.ny as isize).contains(&j)
                        && links.covers(j as usize * shape.nx + i as usize)
                };
                gaps.retain(|&(g, _)| {
                    let (i, j) = (
                        (g % shape.stride) as isize - HALO as isize,
                        (g / shape.stride) as isize - HALO as isize,
                    );
                    (0..Q).all(|q| !covered(i + CX[q] as isize, j + CY[q] as isize))
                });
            }
            let mean = if gaps.is_empty() {
                0.0
            } else {
                gaps.iter().map(|&(_, d)| d).sum::<f64>() / gaps.len() as f64
            };
            gaps.sort_unstable_by_key(|&(g, _)| g);
            (gaps, mean)
        });
        // The populations take them by blocks of grid rows on the team, each block the
        // bodies in order: a node's additions come in body order on any number of
        // threads. A body adds once to each location (its nodes differ, and so do
        // their images under one shift).
        let stride = shape.stride;
        let offsets: [isize; Q] =
            std::array::from_fn(|q| CX[q] as isize + CY[q] as isize * stride as isize);
        // How far, in nodes and in rows, a node's write lands from it.
        let (reach, reach_rows) = match collided {
            Collided::AtNode => (0, 0),
            Collided::Streamed => (stride + 1, 1),
        };
        let extents = per_body
            .iter()
            .filter_map(|(gaps, _)| Some(gaps.first()?.0..gaps.last()?.0 + 1));
        let rows = rows_touched(extents, stride, reach_rows, shape.len() / stride);
        for_row_blocks(
            team,
            stride,
            rows,
            self.lattice.current_mut(),
            |block, f| {
                let (lo, hi) = (block.start.saturating_sub(reach), block.end + reach);
                for (gaps, mean) in &per_body {
                    let first = gaps.partition_point(|&(g, _)| g < lo);
                    for &(g, d) in gaps[first..].iter().take_while(|&&(g, _)| g < hi) {
                        let d = d - mean;
                        match collided {
                            Collided::AtNode => {
                                if block.contains(&g) {
                                    for q in 0..Q {
                                        f[q][g - block.start] += W[q] * d;
                                    }
                                }
                            }
                            Collided::Streamed => {
                                for q in 0..Q {
                                    let to = g.wrapping_add_signed(offsets[q]);
                                    if block.contains(&to) {
                                        f[OPP[q]][to - block.start] += W[q] * d;
                                    }
                                }
                            }
                        }
                    }
                }
            },
        );
    }
}
