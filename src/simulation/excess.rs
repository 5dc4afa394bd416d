//! The equilibrium's correction for the excess density of bodies of their own density
//! (docs/method.md §4, "A dense body carried by its flow";
//! [`lbrmt_kernels::d2q9::equilibrium_correction`]).

use super::Runs;
use super::row_blocks::{for_row_blocks, rows_touched, within};
use crate::lattice::{ExcessMut, HALO, Shape};
use crate::step::Coefficients;
use crate::team::Team;
use lbrmt_kernels::d2q9::CS2;

/// Zeroes `a` over `runs`, or everywhere when `None` (no runs recorded yet: the first
/// step, or the first after a checkpoint is loaded).
pub(super) fn clear_runs(a: &mut [f64], runs: Option<&Runs>) {
    match runs {
        Some(runs) => {
            for &(g, len) in runs {
                a[g..g + len].fill(0.0);
            }
        }
        None => a.fill(0.0),
    }
}

/// Sets the correction A = (τ − ½) c_s² (u ⊗ ∇Δρ + ∇Δρ ⊗ u + (u·∇Δρ) I) over the grid
/// runs `runs` (the free dense bodies'), after zeroing it over `previous` (the runs of
/// every body's force the step before, which hold the last step's; the whole grid when
/// `None`): ∇Δρ by central differences, τ the node's (from its label), u the
/// velocity of the last step. That u lags the collision's by a step; taken from the
/// collision itself, the correction fed the lattice's staggered mode at a loaded
/// clamped beam, and filtered (3 × 3 binomial) it did as well (docs/method.md §4). A
/// neighbour across a periodic side is read where it wraps to. Outside the runs A is
/// zero: they cover each free dense body's band, which reaches beyond its blur; a node
/// where two bands meet is in both and set twice to the same value.
///
/// The team's members take blocks of whole grid rows ([`for_row_blocks`]), each
/// clearing and then setting only its rows: a node's A reads nothing the pass writes,
/// so the bits do not depend on the threads.
pub(super) fn set_excess_correction(
    shape: Shape,
    periodic: [bool; 2],
    excess: ExcessMut<'_>,
    coefficients: &Coefficients,
    (previous, runs): (Option<&Runs>, &Runs),
    team: &Team,
) {
    let ExcessMut {
        density,
        mut correction,
        velocity,
        labels,
        ..
    } = excess;
    let stride = shape.stride;
    let previous = match previous {
        Some(previous) => previous.as_slice(),
        None => {
            for a in correction.iter_mut() {
                clear_runs(a, None);
            }
            &[]
        }
    };
    let ranges = previous.iter().chain(runs).map(|&(g, len)| g..g + len);
    let rows = rows_touched(ranges, stride, 0, shape.len() / stride);
    let fields = Fields {
        shape,
        periodic,
        density,
        velocity,
        labels,
        coefficients,
    };
    for_row_blocks(team, stride, rows, correction, |block, out| {
        for &(g, len) in previous {
            if let Some((from, to)) = within(&block, g, len) {
                for a in out.iter_mut() {
                    a[from - block.start..to - block.start].fill(0.0);
                }
            }
        }
        // A body's run lies in one grid row, so in one block.
        for &run in runs.iter().filter(|&&(g, _)| block.contains(&g)) {
            fields.correct_run(run, block.start, out);
        }
    });
}

/// What the correction reads.
struct Fields<'a> {
    shape: Shape,
    periodic: [bool; 2],
    density: &'a [f64],
    velocity: [&'a [f64]; 2],
    labels: &'a [u8],
    coefficients: &'a Coefficients,
}

impl Fields<'_> {
    /// A over the run of `len` nodes from grid node `g`, into `out`, which holds the
    /// grid's A from node `start` on.
    fn correct_run(&self, (g, len): (usize, usize), start: usize, out: &mut [&mut [f64]; 3]) {
        let Fields {
            shape,
            periodic,
            density,
            velocity: [ux, uy],
            labels,
            coefficients,
        } = self;
        let [xx, xy, yy] = out;
        let (nx, ny) = (shape.nx as isize, shape.ny as isize);
        let stride = shape.stride;
        // The indices of (i ± 1, j), wrapped into the interior across a periodic side; a
        // node beyond a side that is not periodic is a halo node, where Δρ is zero. Only
        // a run's first and last node can lie on a side, so the others take n ± 1 without
        // the wrap's divisions.
        let wrapped = |i: isize, j: isize| {
            let i = if periodic[0] { i.rem_euclid(nx) } else { i };
            let j = if periodic[1] { j.rem_euclid(ny) } else { j };
            shape.idx(i, j)
        };
        let j = (g / stride) as isize - HALO as isize;
        let i0 = (g % stride) as isize - HALO as isize;
        debug_assert!(
            i0 >= 0 && i0 + len as isize <= nx,
            "a run lies in the interior"
        );
        // The row's neighbours above and below, the same offset for the whole run.
        let (below, above) = (wrapped(i0, j - 1), wrapped(i0, j + 1));
        for (k, n) in (g..g + len).enumerate() {
            let i = i0 + k as isize;
            let (left, right) = if i == 0 || i == nx - 1 {
                (wrapped(i - 1, j), wrapped(i + 1, j))
            } else {
                (n - 1, n + 1)
            };
            let gx = 0.5 * (density[right] - density[left]);
            let gy = 0.5 * (density[above + k] - density[below + k]);
            // Only where the excess is positive: for a body lighter than the fluid the
            // correction built from the last step's u made a body at rest less stable
            // than none (docs/method.md §4), and `mix`'s light discs broke up with it.
            if (gx == 0.0 && gy == 0.0) || density[n] <= 0.0 {
                continue;
            }
            let omega = coefficients
                .uniform_omega
                .unwrap_or_else(|| coefficients.omega[usize::from(labels[n])]);
            let scale = CS2 * (1.0 / omega - 0.5);
            let (u, v) = (ux[n], uy[n]);
            let ug = u * gx + v * gy;
            let local = n - start;
            xx[local] = scale * (2.0 * u * gx + ug);
            xy[local] = scale * (u * gy + v * gx);
            yy[local] = scale * (2.0 * v * gy + ug);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs that start and end on the grid's sides, on a grid periodic in x, in y, in
    /// both and in neither, on one thread and shared among three: the correction must be
    /// the one formed with every neighbour wrapped (or read in the halo) as the plain
    /// formula says, bit for bit.
    #[test]
    fn the_correction_reads_each_neighbour_where_it_wraps_to() {
        let shape = Shape::new(13, 9);
        let len = shape.len();
        // Δρ, u and labels that differ at every node, halo included (where Δρ is not
        // zero here, so that a neighbour read in the halo instead of wrapped shows).
        let field = |seed: f64| -> Vec<f64> {
            (0..len)
                .map(|n| 0.3 + ((n as f64 + seed) * 0.7548776662).fract())
                .collect()
        };
        let (ux, uy) = (field(0.1), field(0.2));
        let labels: Vec<u8> = (0..len).map(|n| (n % 2) as u8).collect();
        let coefficients = Coefficients {
            uniform_force: None,
            omega: vec![1.0 / 0.8, 1.0 / 1.3],
            uniform_omega: None,
        };
        let runs: Runs = [
            (0, 0, 13),
            (3, 0, 4),
            (8, 8, 5),
            (2, 5, 8),
            (0, 4, 1),
            (12, 6, 1),
        ]
        .iter()
        .map(|&(i, j, n)| (shape.idx(i, j), n))
        .collect();
        for (periodic, threads) in [
            ([false, false], 1),
            ([true, false], 1),
            ([false, true], 1),
            ([true, true], 1),
            ([false, false], 3),
            ([true, true], 3),
        ] {
            let mut density = field(0.3);
            let mut correction = [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
            let mut force = [vec![0.0; len], vec![0.0; len]];
            let [xx, xy, yy] = correction.each_mut().map(|c| &mut c[..]);
            let [fx, fy] = force.each_mut().map(|f| &mut f[..]);
            let excess = ExcessMut {
                density: &mut density,
                correction: [xx, xy, yy],
                force: [fx, fy],
                velocity: [&ux, &uy],
                labels: &labels,
            };
            // On three members the runs' rows fall into six blocks of one or two rows.
            let workers = crate::tiles::Workers::new(threads, false).unwrap();
            workers.with_team(|team| {
                set_excess_correction(shape, periodic, excess, &coefficients, (None, &runs), team)
            });
            let at = |i: isize, j: isize| {
                let (nx, ny) = (shape.nx as isize, shape.ny as isize);
                let i = if periodic[0] { i.rem_euclid(nx) } else { i };
                let j = if periodic[1] { j.rem_euclid(ny) } else { j };
                density[shape.idx(i, j)]
            };
            for &(g, n) in &runs {
                for k in g..g + n {
                    let (i, j) = (
                        (k % shape.stride) as isize - HALO as isize,
                        (k / shape.stride) as isize - HALO as isize,
                    );
                    let gx = 0.5 * (at(i + 1, j) - at(i - 1, j));
                    let gy = 0.5 * (at(i, j + 1) - at(i, j - 1));
                    let omega = coefficients.omega[usize::from(labels[k])];
                    let scale = CS2 * (1.0 / omega - 0.5);
                    let ug = ux[k] * gx + uy[k] * gy;
                    let want = [
                        scale * (2.0 * ux[k] * gx + ug),
                        scale * (ux[k] * gy + uy[k] * gx),
                        scale * (2.0 * uy[k] * gy + ug),
                    ];
                    for (c, w) in correction.iter().zip(want) {
                        assert_eq!(c[k].to_bits(), w.to_bits(), "{periodic:?} node ({i}, {j})");
                    }
                }
            }
        }
    }
}
