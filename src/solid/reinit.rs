//! The level set in the band as a distance from the interface.
//!
//! φ = φ₀(ξ(x)) has |∇φ| = |∇ξᵀ ∇φ₀|, which falls well below 1 where the body is
//! stretched along the interface normal: the blur zone (|φ| < w) then widens in space,
//! and at the bent tips of a rotor it reaches past any band. Outside the body only the
//! zero contour of φ₀(ξ) means anything, so the band's φ is replaced by the distance to
//! that contour: on the first layer from the local slope (φ / |∇φ|, the first-order
//! reinitialisation next to an interface), beyond it by the upwind eikonal update
//! |∇φ| = 1 layer by layer. Inside the body φ is kept as it is: it is what relabels.

use super::band::NO_LAYER;

/// Rewrites φ on the band's layers of an `nx × ny` window (row-major) as the distance
/// to the zero contour of the φ given; `fronts[l − 1]` lists the nodes of layer l.
pub fn band_distance(
    phi: &mut [f64],
    layer: &[u8],
    (nx, ny): (usize, usize),
    fronts: &[Vec<usize>],
) {
    let has = |k: usize| layer[k] != NO_LAYER;
    let neighbours = |k: usize| {
        let (i, j) = (k % nx, k / nx);
        [
            (i > 0).then(|| k - 1),
            (i + 1 < nx).then(|| k + 1),
            (j > 0).then(|| k - nx),
            (j + 1 < ny).then(|| k + nx),
        ]
    };
    let Some(first) = fronts.first() else {
        return;
    };
    // The first layer from the raw slopes, all read before any is rewritten.
    let seeds: Vec<f64> = first
        .iter()
        .map(|&k| {
            let [left, right, down, up] = neighbours(k);
            let slope = |a: Option<usize>, b: Option<usize>| match (
                a.filter(|&n| has(n)),
                b.filter(|&n| has(n)),
            ) {
                (Some(a), Some(b)) => 0.5 * (phi[b] - phi[a]),
                (Some(a), None) => phi[k] - phi[a],
                (None, Some(b)) => phi[b] - phi[k],
                (None, None) => 0.0,
            };
            let norm = slope(left, right).hypot(slope(down, up));
            // A slope above 1 is a compressed map: the raw value is a distance there
            // already. A first-layer node is 4-adjacent to the body, so no farther than 1.
            let distance = if norm < 1.0 && norm > 0.0 {
                phi[k] / norm
            } else {
                phi[k]
            };
            distance.clamp(0.0, 1.0)
        })
        .collect();
    for (&k, &v) in first.iter().zip(&seeds) {
        phi[k] = v;
    }
    for (l, front) in fronts.iter().enumerate().skip(1) {
        let current = (l + 1) as u8;
        for &k in front {
            let [left, right, down, up] = neighbours(k);
            let lower = |n: Option<usize>| {
                n.filter(|&n| layer[n] >= 1 && layer[n] < current)
                    .map(|n| phi[n])
            };
            let along = |a, b| match (lower(a), lower(b)) {
                (Some(p), Some(q)) => Some(p.min(q)),
                (p, q) => p.or(q),
            };
            phi[k] = match (along(left, right), along(down, up)) {
                (Some(a), Some(b)) if (a - b).abs() < 1.0 => {
                    0.5 * (a + b + (2.0 - (a - b) * (a - b)).sqrt())
                }
                (Some(a), Some(b)) => a.min(b) + 1.0,
                (Some(a), None) | (None, Some(a)) => a + 1.0,
                (None, None) => f64::from(current),
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::band;

    /// Layers from `phi` (as the band assigns them), then the band's distance.
    fn distances(phi: &[f64], n: usize, layers: u8) -> (Vec<u8>, Vec<f64>) {
        let mut d = [vec![0.0; n * n], vec![0.0; n * n]];
        let mut layer = vec![0; n * n];
        let [a, b] = &mut d;
        let mut scratch = band::Scratch::default();
        band::extrapolate(phi, [a, b], &mut layer, (n, n), layers, &mut scratch).expect("fittable");
        let mut out = phi.to_vec();
        band_distance(&mut out, &layer, (n, n), &scratch.fronts);
        (layer, out)
    }

    #[test]
    fn a_stretched_plane_gets_its_distance_back() {
        // φ = (y − y₀)/4: a map stretched four times along the normal.
        let (n, y0) = (24, 10.3);
        let phi: Vec<f64> = (0..n * n)
            .map(|k| ((k / n) as f64 + 0.5 - y0) / 4.0)
            .collect();
        let (layer, out) = distances(&phi, n, 6);
        for k in (0..n * n).filter(|&k| (1..=6).contains(&layer[k])) {
            let exact = (k / n) as f64 + 0.5 - y0;
            assert!(
                (out[k] - exact).abs() < 1e-12,
                "node {k}: {} vs {exact}",
                out[k]
            );
        }
    }

    #[test]
    fn a_disc_keeps_its_distance_to_first_order_accuracy() {
        let (n, r) = (40, 8.3);
        let c = n as f64 / 2.0;
        let exact = |k: usize| ((k % n) as f64 + 0.5 - c).hypot((k / n) as f64 + 0.5 - c) - r;
        let phi: Vec<f64> = (0..n * n).map(exact).collect();
        let (layer, out) = distances(&phi, n, 5);
        let worst = (0..n * n)
            .filter(|&k| (1..=5).contains(&layer[k]))
            .map(|k| (out[k] - exact(k)).abs())
            .fold(0.0, f64::max);
        // The eikonal update is first order; on a disc of radius 8 it stays within
        // a quarter of a node of the distance (measured 0.21).
        assert!(worst < 0.25, "worst {worst}");
        // Inside, φ is untouched.
        for k in (0..n * n).filter(|&k| layer[k] == 0) {
            assert_eq!(out[k], phi[k]);
        }
    }
}
