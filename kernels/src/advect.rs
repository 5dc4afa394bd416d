//! Advection of the reference map's displacement d = x − ξ (SPEC §4 step 2):
//! `∂t d = ū − (ū·∇) d`, in space by second-order ENO. [`rate_row`] is the plain
//! reference; [`rate_row_lanes`] evaluates the same operations in `wide` lanes (both
//! ENO branches, then a select), bit for bit equal to it.

use crate::fused::Width;
use crate::lanes::Lanes;
use wide::{f64x4, f64x8};

/// The ENO2 derivative at the centre of five equally spaced values `q[0..5]` (nodes −2..2)
/// for a velocity `u`: the upwind one-sided 3-point difference or the centred one,
/// whichever has the smaller second difference (ties: upwind).
#[inline]
pub fn eno2(q: [f64; 5], u: f64) -> f64 {
    let centred = q[3] - 2.0 * q[2] + q[1];
    if u > 0.0 {
        let upwind = q[2] - 2.0 * q[1] + q[0];
        (q[2] - q[1])
            + 0.5
                * if upwind.abs() <= centred.abs() {
                    upwind
                } else {
                    centred
                }
    } else {
        let upwind = q[4] - 2.0 * q[3] + q[2];
        (q[3] - q[2])
            - 0.5
                * if upwind.abs() <= centred.abs() {
                    upwind
                } else {
                    centred
                }
    }
}

/// [`eno2`] where only the nodes with `has[k]` carry d (the centre always does): a 3-point
/// stencil is a candidate only if all its nodes have d; with neither, the one-sided
/// 2-point difference upwind, else downwind, else 0 (first order where a stencil node
/// has no d, SPEC §4 step 2). With every node present it is [`eno2`], bit for bit.
#[inline]
pub fn eno2_masked(q: [f64; 5], has: [bool; 5], u: f64) -> f64 {
    let centred = (has[1] && has[3]).then(|| q[3] - 2.0 * q[2] + q[1]);
    let (upwind, near, far) = if u > 0.0 {
        (
            (has[0] && has[1]).then(|| q[2] - 2.0 * q[1] + q[0]),
            has[1],
            has[3],
        )
    } else {
        (
            (has[3] && has[4]).then(|| q[4] - 2.0 * q[3] + q[2]),
            has[3],
            has[1],
        )
    };
    let (back, ahead) = (q[2] - q[1], q[3] - q[2]);
    let (first_order, sign) = if u > 0.0 { (back, 0.5) } else { (ahead, -0.5) };
    match (upwind, centred) {
        (Some(a), Some(b)) => first_order + sign * if a.abs() <= b.abs() { a } else { b },
        (Some(a), None) => first_order + sign * a,
        (None, Some(b)) => first_order + sign * b,
        (None, None) => match (near, far) {
            (true, _) => first_order,
            (false, true) => {
                if u > 0.0 {
                    ahead
                } else {
                    back
                }
            }
            (false, false) => 0.0,
        },
    }
}

/// The advection rate of d for one row of `n` nodes: `r = ū − (ū·∇) d` per component.
///
/// `dx[r]` and `dy[r]` are rows `j − 2 + r` (r = 0..5) of the two components of d, each
/// starting two nodes before the row's first node (so node k of the row is `[k + 2]`);
/// `ux`, `uy` the advection velocity of the row's nodes; `rx`, `ry` receive the rates.
pub fn rate_row(
    dx: [&[f64]; 5],
    dy: [&[f64]; 5],
    ux: &[f64],
    uy: &[f64],
    rx: &mut [f64],
    ry: &mut [f64],
) {
    let n = rx.len();
    for k in 0..n {
        let (u, v) = (ux[k], uy[k]);
        let along_x = |c: &[&[f64]; 5]| -> [f64; 5] { std::array::from_fn(|o| c[2][k + o]) };
        let along_y = |c: &[&[f64]; 5]| -> [f64; 5] { std::array::from_fn(|r| c[r][k + 2]) };
        let (dxdx, dxdy) = (eno2(along_x(&dx), u), eno2(along_y(&dx), v));
        let (dydx, dydy) = (eno2(along_x(&dy), u), eno2(along_y(&dy), v));
        rx[k] = u - (u * dxdx + v * dxdy);
        ry[k] = v - (u * dydx + v * dydy);
    }
}

/// Lanes that can pick between two values per lane.
trait Select: Lanes {
    fn abs(self) -> Self;
    /// Per lane: `if a <= b { t } else { f }`.
    fn if_le(a: Self, b: Self, t: Self, f: Self) -> Self;
    /// Per lane: `if u > 0 { t } else { f }`.
    fn if_positive(u: Self, t: Self, f: Self) -> Self;
}

impl Select for f64 {
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn if_le(a: Self, b: Self, t: Self, f: Self) -> Self {
        if a <= b { t } else { f }
    }
    #[inline(always)]
    fn if_positive(u: Self, t: Self, f: Self) -> Self {
        if u > 0.0 { t } else { f }
    }
}

macro_rules! select_for_wide {
    ($t:ty) => {
        impl Select for $t {
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn if_le(a: Self, b: Self, t: Self, f: Self) -> Self {
                a.simd_le(b).select(t, f)
            }
            #[inline(always)]
            fn if_positive(u: Self, t: Self, f: Self) -> Self {
                u.simd_gt(<$t>::splat(0.0)).select(t, f)
            }
        }
    };
}
select_for_wide!(f64x4);
select_for_wide!(f64x8);

/// [`eno2`] with both branches evaluated and the right one selected per lane.
#[inline(always)]
fn eno2_lanes<V: Select>(q: [V; 5], u: V) -> V {
    let two = V::splat(2.0);
    let half = V::splat(0.5);
    let centred = q[3] - two * q[2] + q[1];
    let pick = |upwind: V| V::if_le(upwind.abs(), centred.abs(), upwind, centred);
    let from_left = (q[2] - q[1]) + half * pick(q[2] - two * q[1] + q[0]);
    let from_right = (q[3] - q[2]) - half * pick(q[4] - two * q[3] + q[2]);
    V::if_positive(u, from_left, from_right)
}

fn rate_run<V: Select>(
    dx: [&[f64]; 5],
    dy: [&[f64]; 5],
    ux: &[f64],
    uy: &[f64],
    rx: &mut [f64],
    ry: &mut [f64],
) {
    let n = rx.len();
    let (ux, uy, ry) = (&ux[..n], &uy[..n], &mut ry[..n]);
    let dx = dx.map(|r| &r[..n + 4]);
    let dy = dy.map(|r| &r[..n + 4]);
    let pack = |k: usize, rx: &mut [f64], ry: &mut [f64]| {
        let (u, v) = (V::load(ux, k), V::load(uy, k));
        let along_x = |c: &[&[f64]; 5]| -> [V; 5] { std::array::from_fn(|o| V::load(c[2], k + o)) };
        let along_y = |c: &[&[f64]; 5]| -> [V; 5] { std::array::from_fn(|r| V::load(c[r], k + 2)) };
        let (dxdx, dxdy) = (eno2_lanes(along_x(&dx), u), eno2_lanes(along_y(&dx), v));
        let (dydx, dydy) = (eno2_lanes(along_x(&dy), u), eno2_lanes(along_y(&dy), v));
        (u - (u * dxdx + v * dxdy)).store(rx, k);
        (v - (u * dydx + v * dydy)).store(ry, k);
    };
    let mut k = 0;
    while k + V::WIDTH <= n {
        pack(k, rx, ry);
        k += V::WIDTH;
    }
    if k < n && n >= V::WIDTH {
        // The remainder as the row's last whole pack, which repeats a few nodes: each
        // node's rate depends on its own inputs only, and the lanes give the scalar
        // path's bits, so the repeated ones are written again unchanged.
        pack(n - V::WIDTH, rx, ry);
    } else if k < n {
        rate_row(
            dx.map(|r| &r[k..]),
            dy.map(|r| &r[k..]),
            &ux[k..],
            &uy[k..],
            &mut rx[k..],
            &mut ry[k..],
        );
    }
}

/// [`rate_row`] in lanes of `width`, bit for bit equal to it.
///
/// # Panics
/// If a row of d is shorter than `rx.len() + 4` or another slice shorter than `rx`.
pub fn rate_row_lanes(
    width: Width,
    dx: [&[f64]; 5],
    dy: [&[f64]; 5],
    ux: &[f64],
    uy: &[f64],
    rx: &mut [f64],
    ry: &mut [f64],
) {
    match width {
        Width::Scalar => rate_run::<f64>(dx, dy, ux, uy, rx, ry),
        Width::X4 => rate_run::<f64x4>(dx, dy, ux, uy, rx, ry),
        Width::X8 => rate_run::<f64x8>(dx, dy, ux, uy, rx, ry),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn lanes_are_the_reference_bit_for_bit() {
        let mut rng: Xoshiro256PlusPlus = SeedableRng::seed_from_u64(11);
        let mut next = || rng.random_range(-0.5..0.5);
        // 21 nodes: two packs of eight and a remainder, taken as the last whole pack;
        // 5: shorter than a pack; signs of u and v mixed.
        for n in [21, 5] {
            let rows: Vec<Vec<f64>> = (0..10)
                .map(|_| (0..n + 4).map(|_| next()).collect())
                .collect();
            let (ux, uy): (Vec<f64>, Vec<f64>) = (0..n).map(|_| (next(), next())).unzip();
            let dx: [&[f64]; 5] = std::array::from_fn(|r| rows[r].as_slice());
            let dy: [&[f64]; 5] = std::array::from_fn(|r| rows[5 + r].as_slice());
            let (mut rx, mut ry) = (vec![0.0; n], vec![0.0; n]);
            rate_row(dx, dy, &ux, &uy, &mut rx, &mut ry);
            for width in [Width::Scalar, Width::X4, Width::X8] {
                let (mut lx, mut ly) = (vec![0.0; n], vec![0.0; n]);
                rate_row_lanes(width, dx, dy, &ux, &uy, &mut lx, &mut ly);
                for k in 0..n {
                    assert_eq!(lx[k].to_bits(), rx[k].to_bits(), "{width:?} node {k}");
                    assert_eq!(ly[k].to_bits(), ry[k].to_bits(), "{width:?} node {k}");
                }
            }
        }
    }

    #[test]
    fn eno2_is_exact_for_quadratics_and_picks_the_smoother_stencil() {
        let quad = |x: f64| 0.3 * x * x - 1.1 * x + 2.0;
        let q: [f64; 5] = std::array::from_fn(|k| quad(k as f64 - 2.0));
        // Exact derivative at 0: −1.1; both 3-point stencils are exact on a quadratic.
        assert!((eno2(q, 1.0) + 1.1).abs() < 1e-14);
        assert!((eno2(q, -1.0) + 1.1).abs() < 1e-14);
        // A kink upwind: the centred stencil is smoother and is chosen.
        let kink = [10.0, 0.0, 0.0, 1.0, 2.0];
        assert_eq!(eno2(kink, 1.0), 0.5 * (kink[3] - kink[1]));
        // Downwind kink with u > 0: the upwind stencil is smoother and is chosen.
        let far = [0.0, 1.0, 2.0, 3.0, -50.0];
        assert_eq!(eno2(far, 1.0), 1.0);
    }

    #[test]
    fn masked_eno2_is_eno2_with_every_node_and_exact_for_lines_with_any() {
        let mut rng: Xoshiro256PlusPlus = SeedableRng::seed_from_u64(7);
        let mut next = || rng.random_range(-0.5..0.5);
        for _ in 0..1000 {
            let q: [f64; 5] = std::array::from_fn(|_| next());
            let u = next();
            assert_eq!(eno2_masked(q, [true; 5], u).to_bits(), eno2(q, u).to_bits());
        }
        let line: [f64; 5] = std::array::from_fn(|k| 0.25 * k as f64 - 1.0);
        for mask in 0u32..32 {
            let mut has: [bool; 5] = std::array::from_fn(|k| mask & (1 << k) != 0);
            has[2] = true;
            for u in [0.3, -0.3] {
                let d = eno2_masked(line, has, u);
                let expected = if has[1] || has[3] { 0.25 } else { 0.0 };
                assert!((d - expected).abs() < 1e-15, "mask {mask:05b}, u {u}: {d}");
            }
        }
    }

    #[test]
    fn a_uniform_velocity_translates_a_linear_field_at_the_exact_rate() {
        // d = (a x + b y, c x + e y): r = u − (u·∇) d exactly for any velocity.
        let (a, b, c, e) = (0.01, -0.02, 0.03, 0.005);
        let (u, v) = (0.02, -0.01);
        let n = 7;
        let rows = |f: &dyn Fn(f64, f64) -> f64| -> Vec<Vec<f64>> {
            (0..5)
                .map(|r| {
                    (0..n + 4)
                        .map(|i| f(i as f64 - 2.0, r as f64 - 2.0))
                        .collect()
                })
                .collect()
        };
        let dx = rows(&|x, y| a * x + b * y);
        let dy = rows(&|x, y| c * x + e * y);
        let (ux, uy) = (vec![u; n], vec![v; n]);
        let (mut rx, mut ry) = (vec![0.0; n], vec![0.0; n]);
        rate_row(
            std::array::from_fn(|r| dx[r].as_slice()),
            std::array::from_fn(|r| dy[r].as_slice()),
            &ux,
            &uy,
            &mut rx,
            &mut ry,
        );
        for k in 0..n {
            assert!((rx[k] - (u - (u * a + v * b))).abs() < 1e-16);
            assert!((ry[k] - (v - (u * c + v * e))).abs() < 1e-16);
        }
    }
}
