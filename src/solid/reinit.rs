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

/// Rewrites φ on band layers 1..=`layers` of an `nx × ny` window (row-major) as the
/// distance to the zero contour of the φ given.
pub fn band_distance(phi: &mut [f64], layer: &[u8], (nx, ny): (usize, usize), layers: u8) {
    let raw = phi.to_vec();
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
    for k in 0..phi.len() {
        if layer[k] != 1 {
            continue;
        }
        let [left, right, down, up] = neighbours(k);
        let slope = |a: Option<usize>, b: Option<usize>| match (
            a.filter(|&n| has(n)),
            b.filter(|&n| has(n)),
        ) {
            (Some(a), Some(b)) => 0.5 * (raw[b] - raw[a]),
            (Some(a), None) => raw[k] - raw[a],
            (None, Some(b)) => raw[b] - raw[k],
            (None, None) => 0.0,
        };
        let norm = slope(left, right).hypot(slope(down, up));
        // A slope above 1 is a compressed map: the raw value is a distance there already.
        // A first-layer node is 4-adjacent to the body, so no farther than 1 from it.
        let distance = if norm < 1.0 && norm > 0.0 {
            raw[k] / norm
        } else {
            raw[k]
        };
        phi[k] = distance.clamp(0.0, 1.0);
    }
    for current in 2..=layers {
        for k in 0..phi.len() {
            if layer[k] != current {
                continue;
            }
            let [left, right, down, up] = neighbours(k);
            let lower = |n: Option<usize>| {
                n.filter(|&n| layer[n] >= 1 && layer[n] < current)
                    .map(|n| phi[n])
            };
            let along = |a, b| match (lower(a), lower(b)) {
                (Some(p), Some(q)) => Some(p.min(q)),
                (p, q) => p.or(q),
            };
            let value = match (along(left, right), along(down, up)) {
                (Some(a), Some(b)) if (a - b).abs() < 1.0 => {
                    0.5 * (a + b + (2.0 - (a - b) * (a - b)).sqrt())
                }
                (Some(a), Some(b)) => a.min(b) + 1.0,
                (Some(a), None) | (None, Some(a)) => a + 1.0,
                (None, None) => phi[k],
            };
            phi[k] = value;
        }
    }
}
