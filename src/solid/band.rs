//! The extrapolation band around a body (SPEC §4 step 4): the displacement d is carried
//! outward from the solid, layer by layer, by weighted linear least squares, so that the
//! faces near the interface and the advection stencils see smooth values.
//!
//! Layer 0 is the solid (φ < 0); layer k the nodes 4-adjacent to layer k − 1 and in no
//! layer yet. A band node gets the fit `d ≈ A Δi + B Δj + C` in coordinates relative to
//! itself over the donors of lower layers in a (2r + 1)² window, weights
//! 2^−(|Δi| + |Δj|); r starts at 2 and grows while there are fewer than 3 donors or the
//! 3 × 3 normal matrix's reciprocal condition number (1-norm) is below 1e-8, up to 6. Its
//! value is C.

use crate::team::Team;

/// No layer: beyond the band.
pub const NO_LAYER: u8 = u8::MAX;

const FIRST_RADIUS: isize = 2;
const LAST_RADIUS: isize = 6;
const MIN_DONORS: usize = 3;
const MIN_RCOND: f64 = 1e-8;

const SIDE: usize = 2 * LAST_RADIUS as usize + 1;

/// What a donor at (Δi, Δj) adds to the normal equations: its weight
/// w = 2^−(|Δi| + |Δj|) (an exact power of two) times 1, Δi, Δj, Δi², Δi Δj, Δj², for
/// every offset of the largest window, `MOMENTS[Δj + 6][Δi + 6]`.
const MOMENTS: [[[f64; 6]; SIDE]; SIDE] = {
    let mut table = [[[0.0; 6]; SIDE]; SIDE];
    let mut b = 0;
    while b < SIDE {
        let mut a = 0;
        while a < SIDE {
            let (di, dj) = (a as f64 - LAST_RADIUS as f64, b as f64 - LAST_RADIUS as f64);
            let mut w = 1.0;
            let mut k = 0;
            while k
                < (a as isize - LAST_RADIUS).unsigned_abs()
                    + (b as isize - LAST_RADIUS).unsigned_abs()
            {
                w /= 2.0;
                k += 1;
            }
            table[b][a] = [w, w * di, w * dj, w * di * di, w * di * dj, w * dj * dj];
            a += 1;
        }
        b += 1;
    }
    table
};

/// A band node that no window up to the largest radius could fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unfittable {
    /// The node, in window coordinates.
    pub node: (usize, usize),
    /// Its layer.
    pub layer: u8,
    /// Donors found in the largest window.
    pub donors: usize,
}

/// Assigns layers 0..=`layers` from `phi` on an `nx × ny` window (row-major) and
/// extrapolates both components of `d` into layers 1..=`layers`; `fronts[l − 1]` gets the
/// nodes of layer l, in order. A layer's fits read only
/// lower layers, so the team shares each layer's nodes.
pub(crate) fn extrapolate(
    team: &Team,
    phi: &[f64],
    d: [&mut [f64]; 2],
    layer: &mut [u8],
    (nx, ny): (usize, usize),
    layers: u8,
    fronts: &mut Vec<Vec<usize>>,
) -> Result<(), Unfittable> {
    assert!(
        phi.len() == nx * ny && layer.len() == nx * ny,
        "window arrays must have nx * ny nodes"
    );
    assert!(layers < NO_LAYER, "at most {} layers", NO_LAYER - 1);
    let [dx, dy] = d;
    let mut front: Vec<usize> = Vec::new();
    for (k, (l, &p)) in layer.iter_mut().zip(phi).enumerate() {
        *l = if p < 0.0 { 0 } else { NO_LAYER };
        if p < 0.0 {
            front.push(k);
        }
    }
    fronts.resize_with(usize::from(layers), Vec::new);
    for current in 1..=layers {
        let mut next = std::mem::take(&mut fronts[usize::from(current) - 1]);
        next.clear();
        for &k in &front {
            let (i, j) = (k % nx, k / nx);
            let neighbours = [
                (i > 0).then(|| k - 1),
                (i + 1 < nx).then(|| k + 1),
                (j > 0).then(|| k - nx),
                (j + 1 < ny).then(|| k + nx),
            ];
            for n in neighbours.into_iter().flatten() {
                if layer[n] == NO_LAYER {
                    layer[n] = current;
                    next.push(n);
                }
            }
        }
        next.sort_unstable();
        let fits = {
            let (layer, d) = (&*layer, [&*dx, &*dy]);
            super::rows::map(team, next.len(), Ok([0.0; 2]), |n| {
                let k = next[n];
                fit(layer, d, (nx, ny), (k % nx, k / nx), current)
            })
        };
        for (&k, value) in next.iter().zip(fits) {
            [dx[k], dy[k]] = value?;
        }
        if current > 1 {
            fronts[usize::from(current) - 2] = front;
        }
        front = next;
    }
    if layers > 0 {
        fronts[usize::from(layers) - 1] = front;
    }
    Ok(())
}

/// The fitted values C of both components at node (i, j) of layer `current`.
fn fit(
    layer: &[u8],
    d: [&[f64]; 2],
    (nx, ny): (usize, usize),
    (i, j): (usize, usize),
    current: u8,
) -> Result<[f64; 2], Unfittable> {
    let mut donors = 0;
    let (i, j) = (i as isize, j as isize);
    for r in FIRST_RADIUS..=LAST_RADIUS {
        // Σ w (1, Δi, Δj, Δi², Δi Δj, Δj²) and Σ w d (Δi, Δj, 1) per component.
        let mut sums = [0.0; 6];
        let mut rhs = [[0.0; 3]; 2];
        donors = 0;
        for sj in (j - r).max(0)..=(j + r).min(ny as isize - 1) {
            let moments = &MOMENTS[(sj - j + LAST_RADIUS) as usize];
            let row = sj as usize * nx;
            for si in (i - r).max(0)..=(i + r).min(nx as isize - 1) {
                let s = row + si as usize;
                if layer[s] >= current {
                    continue;
                }
                donors += 1;
                let m = &moments[(si - i + LAST_RADIUS) as usize];
                for (t, v) in sums.iter_mut().zip(m) {
                    *t += v;
                }
                for c in 0..2 {
                    let v = d[c][s];
                    rhs[c][0] += m[1] * v;
                    rhs[c][1] += m[2] * v;
                    rhs[c][2] += m[0] * v;
                }
            }
        }
        if donors < MIN_DONORS {
            continue;
        }
        let [w, wi, wj, wii, wij, wjj] = sums;
        let m = [[wii, wij, wi], [wij, wjj, wj], [wi, wj, w]];
        if let Some(inv) = inverse(&m)
            && 1.0 / (norm1(&m) * norm1(&inv)) >= MIN_RCOND
        {
            let c = |rhs: [f64; 3]| inv[2][0] * rhs[0] + inv[2][1] * rhs[1] + inv[2][2] * rhs[2];
            return Ok([c(rhs[0]), c(rhs[1])]);
        }
    }
    Err(Unfittable {
        node: (i as usize, j as usize),
        layer: current,
        donors,
    })
}

fn norm1(m: &[[f64; 3]; 3]) -> f64 {
    (0..3)
        .map(|c| (0..3).map(|r| m[r][c].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The inverse of a 3 × 3 matrix by its adjugate; `None` if singular.
fn inverse(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let cof = |r: usize, c: usize| {
        let (r0, r1) = ((r + 1) % 3, (r + 2) % 3);
        let (c0, c1) = ((c + 1) % 3, (c + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let det = m[0][0] * cof(0, 0) + m[0][1] * cof(0, 1) + m[0][2] * cof(0, 2);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    Some(std::array::from_fn(|r| {
        std::array::from_fn(|c| cof(c, r) / det)
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disc of radius `radius` nodes centred in an `n × n` window: φ in node units.
    fn disc_phi(n: usize, radius: f64) -> Vec<f64> {
        let c = n as f64 / 2.0;
        (0..n * n)
            .map(|k| ((k % n) as f64 + 0.5 - c).hypot((k / n) as f64 + 0.5 - c) - radius)
            .collect()
    }

    fn run(
        phi: &[f64],
        n: usize,
        f: &dyn Fn(f64, f64) -> [f64; 2],
        layers: u8,
    ) -> (Vec<u8>, [Vec<f64>; 2]) {
        let mut d = [vec![f64::NAN; n * n], vec![f64::NAN; n * n]];
        for k in 0..n * n {
            if phi[k] < 0.0 {
                let v = f((k % n) as f64, (k / n) as f64);
                d[0][k] = v[0];
                d[1][k] = v[1];
            }
        }
        let mut layer = vec![0; n * n];
        let [a, b] = &mut d;
        extrapolate(
            &Team::new(1),
            phi,
            [a, b],
            &mut layer,
            (n, n),
            layers,
            &mut Vec::new(),
        )
        .expect("a disc is fittable");
        (layer, d)
    }

    #[test]
    fn layers_grow_by_one_node_and_stop_after_the_last() {
        let n = 40;
        let phi = disc_phi(n, 8.0);
        let (layer, _) = run(&phi, n, &|_, _| [0.0, 0.0], 4);
        for k in 0..n * n {
            let (i, j) = (k % n, k / n);
            let l = layer[k];
            if l != 0 && l != NO_LAYER {
                // A node of layer l has a 4-neighbour in layer l − 1 and none below it.
                let nb =
                    [(i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)].map(|(a, b)| layer[b * n + a]);
                assert_eq!(
                    nb.iter().copied().min(),
                    Some(l - 1),
                    "node ({i}, {j}) of layer {l}"
                );
            }
        }
        assert!(layer.contains(&4) && !layer.contains(&5));
    }

    #[test]
    fn a_linear_displacement_is_reproduced_exactly_in_every_layer() {
        let n = 40;
        let phi = disc_phi(n, 8.0);
        let f = |x: f64, y: f64| [0.013 * x - 0.021 * y + 0.7, -0.004 * x + 0.009 * y - 0.2];
        let (layer, d) = run(&phi, n, &f, 6);
        let mut checked = 0;
        for k in 0..n * n {
            if layer[k] != NO_LAYER && layer[k] > 0 {
                let e = f((k % n) as f64, (k / n) as f64);
                for c in 0..2 {
                    assert!(
                        (d[c][k] - e[c]).abs() < 1e-12,
                        "layer {} node {k}: {} vs {}",
                        layer[k],
                        d[c][k],
                        e[c]
                    );
                }
                checked += 1;
            }
        }
        assert!(checked > 200);
    }

    #[test]
    fn a_quadratic_displacement_is_extrapolated_at_second_order() {
        // The same disc in node units, the field sampled at spacing h: the error of a
        // linear fit to a smooth field falls as h².
        let n = 40;
        let phi = disc_phi(n, 8.0);
        let error = |h: f64| {
            let f = |x: f64, y: f64| {
                let (x, y) = (x * h, y * h);
                [0.5 * x * x - 0.3 * x * y + 0.2 * y, 0.1 * y * y + 0.4 * x]
            };
            let (layer, d) = run(&phi, n, &f, 4);
            (0..n * n)
                .filter(|&k| layer[k] != NO_LAYER && layer[k] > 0)
                .map(|k| (d[0][k] - f((k % n) as f64, (k / n) as f64)[0]).abs())
                .fold(0.0, f64::max)
        };
        let (coarse, fine) = (error(0.02), error(0.01));
        let order = (coarse / fine).log2();
        assert!(
            order > 1.9 && order < 2.1,
            "errors {coarse:e} → {fine:e}: order {order}"
        );
    }

    #[test]
    fn a_lone_solid_node_cannot_be_fitted_and_the_error_names_the_node() {
        let n = 9;
        let mut phi = vec![1.0; n * n];
        phi[4 * n + 4] = -0.5;
        let mut d = [vec![0.0; n * n], vec![0.0; n * n]];
        let mut layer = vec![0; n * n];
        let [a, b] = &mut d;
        let err = extrapolate(
            &Team::new(1),
            &phi,
            [a, b],
            &mut layer,
            (n, n),
            3,
            &mut Vec::new(),
        )
        .unwrap_err();
        assert_eq!(err.layer, 1);
        assert_eq!(err.donors, 1);
        assert!(
            [(3, 4), (5, 4), (4, 3), (4, 5)].contains(&err.node),
            "{err:?}"
        );
    }

    #[test]
    fn a_one_node_thick_line_is_ill_conditioned_beside_it_and_refused() {
        // All donors on one row: the fit cannot see a gradient across it.
        let n = 15;
        let phi: Vec<f64> = (0..n * n)
            .map(|k| if k / n == 7 { -0.5 } else { 1.0 })
            .collect();
        let mut d = [vec![0.0; n * n], vec![0.0; n * n]];
        let mut layer = vec![0; n * n];
        let [a, b] = &mut d;
        let err = extrapolate(
            &Team::new(1),
            &phi,
            [a, b],
            &mut layer,
            (n, n),
            2,
            &mut Vec::new(),
        )
        .unwrap_err();
        assert_eq!(err.layer, 1);
        assert!(err.donors >= MIN_DONORS);
    }
}
