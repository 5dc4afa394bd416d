//! The layout of `history.csv` (and of the same columns in `diagnostics.csv`): per
//! obstacle the force on it and C_D, C_L; per probe its displacement; SI units.

use crate::scenario::ForceReference;
use crate::units::Units;
use std::fmt::Write as _;

/// The columns of `obstacles` obstacles' forces and `probes` probes' displacements.
pub(super) fn history_columns(obstacles: usize, probes: usize) -> String {
    let mut h = String::new();
    for k in 0..obstacles {
        let _ = write!(
            h,
            ",obstacle{k}_fx_n_per_m,obstacle{k}_fy_n_per_m,obstacle{k}_cd,obstacle{k}_cl"
        );
    }
    for k in 0..probes {
        let _ = write!(h, ",probe{k}_ux_m,probe{k}_uy_m");
    }
    h
}

/// The header of `history.csv` for `obstacles` obstacles and `probes` probes: their
/// forces and displacements step by step (every step the simulation logs,
/// [`crate::Simulation::log_history`]).
pub fn history_header(obstacles: usize, probes: usize) -> String {
    format!("step,time_s{}", history_columns(obstacles, probes))
}

/// The values of [`history_columns`] from `values` (lattice units: the obstacles' forces,
/// then the probes' displacements): per obstacle F_x and F_y in N/m, C_D and C_L; per
/// probe its displacement in m.
pub(super) fn history_values(
    values: &[[f64; 2]],
    references: &[ForceReference],
    units: &Units,
) -> String {
    let mut row = String::new();
    let (forces, probes) = values.split_at(references.len().min(values.len()));
    for (f, reference) in forces.iter().zip(references) {
        let [cd, cl] = reference.coefficients(*f);
        let _ = write!(
            row,
            ",{:e},{:e},{cd:e},{cl:e}",
            units.force_per_length_si(f[0]),
            units.force_per_length_si(f[1])
        );
    }
    for u in probes {
        let _ = write!(
            row,
            ",{:e},{:e}",
            units.length_si(u[0]),
            units.length_si(u[1])
        );
    }
    row
}
