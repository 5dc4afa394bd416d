//! One LB time step with the scalar reference passes (SPEC §2), in SPEC order: stream the
//! whole grid, then moments, then equilibrium and collision, each as its own sweep.

use crate::lattice::{Lattice, Shape};
use lbrmt_kernels::d2q9::{CX, CY, Q};
use lbrmt_kernels::reference::{self, Force, Relaxation};
use std::ops::Range;

/// How the force and the relaxation rate vary over the grid.
#[derive(Clone, Debug)]
pub(crate) struct Coefficients {
    /// `Some` when the force is the same everywhere; otherwise the lattice's Fx, Fy.
    pub uniform_force: Option<[f64; 2]>,
    /// ω for each material label; a single entry means uniform relaxation.
    pub omega: Vec<f64>,
}

impl Coefficients {
    fn force<'a>(&self, fx: &'a [f64], fy: &'a [f64], row: Range<usize>) -> Force<'a> {
        match self.uniform_force {
            Some([fx, fy]) => Force::Uniform { fx, fy },
            None => Force::Field {
                fx: &fx[row.clone()],
                fy: &fy[row],
            },
        }
    }

    fn relaxation<'a>(&'a self, labels: &'a [u8], row: Range<usize>) -> Relaxation<'a> {
        match self.omega.as_slice() {
            [omega] => Relaxation::Uniform(*omega),
            table => Relaxation::ByLabel {
                labels: &labels[row],
                omega: table,
            },
        }
    }
}

/// The rows `range` of each of the nine arrays.
pub(crate) fn rows_mut<'a>(
    arrays: &'a mut [&mut [f64]; Q],
    range: Range<usize>,
) -> [&'a mut [f64]; Q] {
    let mut it = arrays.iter_mut();
    std::array::from_fn(|_| &mut it.next().expect("nine arrays")[range.clone()])
}

/// Moments then collision of the freshly streamed (`dst`) buffer, row by row.
fn moments_and_collide(
    shape: Shape,
    dst: &mut [&mut [f64]; Q],
    fields: (&mut [f64], &mut [f64], &mut [f64]),
    force: (&[f64], &[f64]),
    labels: &[u8],
    coefficients: &Coefficients,
) {
    let (rho, ux, uy) = fields;
    for j in 0..shape.ny as isize {
        let row = shape.row(j);
        let f: [&[f64]; Q] = std::array::from_fn(|q| &dst[q][row.clone()]);
        let force_row = coefficients.force(force.0, force.1, row.clone());
        reference::moments_row(
            f,
            force_row,
            &mut rho[row.clone()],
            &mut ux[row.clone()],
            &mut uy[row.clone()],
        );
    }
    for j in 0..shape.ny as isize {
        let row = shape.row(j);
        let force_row = coefficients.force(force.0, force.1, row.clone());
        reference::collide_row(
            rows_mut(dst, row.clone()),
            &rho[row.clone()],
            &ux[row.clone()],
            &uy[row.clone()],
            force_row,
            coefficients.relaxation(labels, row),
        );
    }
}

/// One step: pull stream from the current buffer into the other, moments, collision;
/// the other buffer becomes current. Ghosts are left for the caller to fill.
pub(crate) fn reference_step(lattice: &mut Lattice, coefficients: &Coefficients) {
    let v = lattice.step_view();
    let shape = v.shape;
    let mut dst = v.dst;
    for j in 0..shape.ny as isize {
        let row = shape.row(j);
        let src: [&[f64]; Q] = std::array::from_fn(|q| {
            let start = shape.idx(-CX[q] as isize, j - CY[q] as isize);
            &v.src[q][start..start + shape.nx]
        });
        reference::stream_row(src, rows_mut(&mut dst, row));
    }
    moments_and_collide(
        shape,
        &mut dst,
        (v.rho, v.ux, v.uy),
        (v.fx, v.fy),
        v.labels,
        coefficients,
    );
    lattice.swap();
}

/// The initial state of SPEC §4: equilibrium of (ρ₀, u₀ − F₀/(2ρ₀)) written into the
/// spare buffer from the lattice's ρ, u and F, then one collision without streaming.
pub(crate) fn initialise(lattice: &mut Lattice, coefficients: &Coefficients) {
    let v = lattice.step_view();
    let shape = v.shape;
    let mut dst = v.dst;
    for j in 0..shape.ny as isize {
        let row = shape.row(j);
        let n = row.len();
        let mut ux0 = vec![0.0; n];
        let mut uy0 = vec![0.0; n];
        for k in 0..n {
            let at = row.start + k;
            let (fx, fy) = coefficients.force(v.fx, v.fy, row.clone()).at(k);
            ux0[k] = v.ux[at] - 0.5 * fx / v.rho[at];
            uy0[k] = v.uy[at] - 0.5 * fy / v.rho[at];
        }
        reference::equilibrium_row(rows_mut(&mut dst, row.clone()), &v.rho[row], &ux0, &uy0);
    }
    moments_and_collide(
        shape,
        &mut dst,
        (v.rho, v.ux, v.uy),
        (v.fx, v.fy),
        v.labels,
        coefficients,
    );
    lattice.swap();
}
