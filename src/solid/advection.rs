//! The advection rate of a window's d (SPEC §4 step 2) by rows shared among the run's
//! team: Heun's two stages with ENO2 differences. Nodes whose whole stencil has d run
//! the `wide` row kernel (`rate_row_lanes`); the few at the band's edge take the masked
//! scalar path of [`View`].

// Row passes index several parallel arrays by one node index.
#![allow(clippy::needless_range_loop)]

use super::rows::{for_rows, for_rows_with, with_scratch};
use super::stencils::*;
use crate::team::Team;
use lbrmt_kernels::advect::rate_row_lanes;
use lbrmt_kernels::fused::Width;

/// The highest layer the second Heun stage advects. Only nodes next to the body can
/// turn solid in one step (the interface moves far less than a node per step), and the
/// band's d and φ beyond the solid are replaced by the extrapolation and the band
/// distance that follow, so nothing reads an advected value farther out. Nodes two or
/// more layers out are not relabelled either: one whose extrapolated d maps back into
/// the reference shape is a fold of the band's linear extension, not material, and left
/// solid it would seed a fragment with too few donors to fit its neighbours (measured:
/// `two-rotors` stopped at step 5 183 that way).
pub(crate) const LAST_ADVECTED_LAYER: u8 = 1;

/// The highest layer the first stage advects: the second stage's ENO2 stencils reach
/// two nodes beyond [`LAST_ADVECTED_LAYER`].
pub(crate) const LAST_PREDICTED_LAYER: u8 = LAST_ADVECTED_LAYER + 2;

/// The columns of `span` from a row's first node of a layer up to `last` to its last
/// one (empty where there is none); `layer` is the row's.
fn reach_span(layer: &[u8], span: std::ops::Range<usize>, last: u8) -> std::ops::Range<usize> {
    let row = &layer[span.clone()];
    match (
        row.iter().position(|&l| l <= last),
        row.iter().rposition(|&l| l <= last),
    ) {
        (Some(first), Some(end)) => span.start + first..span.start + end + 1,
        _ => span.start..span.start,
    }
}

/// The rate r = ū − (ū·∇) d of row `b` into `rx`, `ry` at its nodes of layers up to
/// `last` (0 at the others but for nodes between two of them, which may take their
/// rate). At the nodes that take the masked path, `usable` is either found and stored
/// (`Find`) or taken from the first stage (`Known`): the layers and ū are the same for
/// both.
fn rate_row(
    view: &View,
    ubar: [&[f64]; 2],
    (b, span, last): (usize, std::ops::Range<usize>, u8),
    [rx, ry]: [&mut [f64]; 2],
    mut usable: Usable,
) {
    let (w, h) = (view.w, view.h);
    let span = reach_span(&view.layer[b * w..(b + 1) * w], span, last);
    for r in [&mut *rx, &mut *ry] {
        r[..span.start].fill(0.0);
        r[span.end..].fill(0.0);
    }
    let lanes = span.start.max(2)..span.end.min(w.saturating_sub(2));
    if b >= 2 && b + 2 < h && w > 4 && !lanes.is_empty() {
        // Rows of d from two nodes before the lanes' first.
        let from = lanes.start - 2;
        let dx: [&[f64]; 5] =
            std::array::from_fn(|r| &view.d[0][(b + r - 2) * w + from..(b + r - 1) * w]);
        let dy: [&[f64]; 5] =
            std::array::from_fn(|r| &view.d[1][(b + r - 2) * w + from..(b + r - 1) * w]);
        rate_row_lanes(
            view.level,
            Width::X8,
            dx,
            dy,
            &ubar[0][b * w + lanes.start..b * w + lanes.end],
            &ubar[1][b * w + lanes.start..b * w + lanes.end],
            &mut rx[lanes.clone()],
            &mut ry[lanes.clone()],
        );
    }
    for a in span {
        let k = b * w + a;
        if view.layer[k] > last {
            (rx[a], ry[a]) = (0.0, 0.0);
        } else if view.flags[k] & FULL == 0 {
            let (u, v) = (ubar[0][k], ubar[1][k]);
            let mask = match &mut usable {
                Usable::Find(row) => {
                    row[a] = view.usable(a, b, u, v);
                    row[a]
                }
                Usable::Known(row) => row[a],
            };
            [rx[a], ry[a]] = view.masked_rate_with(a, b, u, v, mask);
        }
    }
}

/// A row's [`View::usable`] stencils: to be found, or found by the first stage.
enum Usable<'a> {
    Find(&'a mut [u16]),
    Known(&'a [u16]),
}

/// Heun's first stage (SPEC §4 step 2): r₁ = ū − (ū·∇) d at the nodes of layers up to
/// `last` ([`LAST_PREDICTED_LAYER`] in a step: those the second stage reads; 0 at most
/// others) and d* = d + r₁, by rows on the team; `usable` keeps the masked nodes'
/// stencils for the second stage. `spans` are the rows' [`super::faces::row_spans`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn first_stage(
    team: &Team,
    view: View,
    spans: &[std::ops::Range<usize>],
    ubar: [&[f64]; 2],
    [r1x, r1y]: [&mut [f64]; 2],
    [sx, sy]: [&mut [f64]; 2],
    usable: &mut [u16],
    last: u8,
) {
    let w = view.w;
    for_rows_with(
        team,
        w,
        view.h,
        [r1x, r1y, sx, sy],
        usable,
        |rows, [rx, ry, sx, sy], usable| {
            for b in rows.clone() {
                let row = (b - rows.start) * w..(b - rows.start + 1) * w;
                let (rx, ry) = (&mut rx[row.clone()], &mut ry[row.clone()]);
                rate_row(
                    &view,
                    ubar,
                    (b, spans[b].clone(), last),
                    [rx, ry],
                    Usable::Find(&mut usable[row.clone()]),
                );
                for (c, (star, r)) in [(&mut sx[row.clone()], &*rx), (&mut sy[row.clone()], &*ry)]
                    .into_iter()
                    .enumerate()
                {
                    let d = &view.d[c][b * w..(b + 1) * w];
                    for ((s, &d), &r) in star.iter_mut().zip(d).zip(r) {
                        *s = d + r;
                    }
                }
            }
        },
    );
}

/// Heun's second stage: r₂ from d* (`view`), then d += ½ (r₁ + r₂) and φ =
/// `relabel(a, b, d)` at the nodes of layers up to `last` ([`LAST_ADVECTED_LAYER`] in a
/// step; the others keep their d and φ), by rows on the team (φ needs only its node's d, so each member
/// relabels its rows as it leaves them).
#[allow(clippy::too_many_arguments)]
pub(crate) fn second_stage(
    team: &Team,
    view: View,
    spans: &[std::ops::Range<usize>],
    ubar: [&[f64]; 2],
    r1: [&[f64]; 2],
    [d_x, d_y, phi]: [&mut [f64]; 3],
    usable: &[u16],
    relabel: impl Fn(usize, usize, [f64; 2]) -> f64 + Sync,
    last: u8,
) {
    let w = view.w;
    for_rows(team, w, view.h, [d_x, d_y, phi], |rows, [dx, dy, phi]| {
        with_scratch(2 * w, |r2| {
            let (r2x, r2y) = r2.split_at_mut(w);
            for b in rows.clone() {
                let row = b * w..(b + 1) * w;
                rate_row(
                    &view,
                    ubar,
                    (b, spans[b].clone(), last),
                    [&mut *r2x, &mut *r2y],
                    Usable::Known(&usable[row.clone()]),
                );
                let r2 = [&*r2x, &*r2y];
                let local = (b - rows.start) * w..(b - rows.start + 1) * w;
                let layers = &view.layer[row.clone()];
                for (c, d) in [&mut dx[local.clone()], &mut dy[local.clone()]]
                    .into_iter()
                    .enumerate()
                {
                    for (((d, &r1), &r2), &l) in
                        d.iter_mut().zip(&r1[c][row.clone()]).zip(r2[c]).zip(layers)
                    {
                        let step = 0.5 * (r1 + r2);
                        *d += if l <= last { step } else { 0.0 };
                    }
                }
                for a in reach_span(layers, spans[b].clone(), last) {
                    let (k, l) = (local.start + a, layers[a]);
                    if l <= last {
                        phi[k] = relabel(a, b, [dx[k], dy[k]]);
                    }
                }
            }
        });
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::band::NO_LAYER;
    use crate::solid::faces::row_spans;

    /// A window of `w × 7` nodes whose columns `body` are solid (every row), with two
    /// band layers either side; d_x = 0.01 a² + 0.1 a inside, and the same plus
    /// `band_error` in the band, as if its extrapolation were off there.
    fn strip(
        w: usize,
        body: std::ops::RangeInclusive<usize>,
        band_error: f64,
    ) -> (Vec<u8>, [Vec<f64>; 2]) {
        let h = 7;
        let (lo, hi) = (*body.start(), *body.end());
        let mut layer = vec![NO_LAYER; w * h];
        let mut dx = vec![0.0; w * h];
        for k in 0..w * h {
            let a = k % w;
            let l = if body.contains(&a) {
                0
            } else if a + 2 >= lo && a < lo {
                (lo - a) as u8
            } else if a > hi && a <= hi + 2 {
                (a - hi) as u8
            } else {
                continue;
            };
            layer[k] = l;
            let x = a as f64;
            dx[k] = 0.01 * x * x + 0.1 * x + if l == 0 { 0.0 } else { band_error };
        }
        (layer, [dx, vec![0.0; w * h]])
    }

    /// The x rate at node (a, 3) for ū = (u, 0), through the same path as a step's.
    fn rate_x(w: usize, layer: &[u8], d: &[Vec<f64>; 2], a: usize, u: f64) -> f64 {
        let mut flags = Vec::new();
        stencil_flags(layer, (w, 7), &mut flags);
        let view = View {
            level: lbrmt_kernels::Level::detected(),
            w,
            h: 7,
            d: [&d[0], &d[1]],
            layer,
            flags: &flags,
        };
        let n = w * 7;
        let (mut rx, mut ry) = (vec![0.0; n], vec![0.0; n]);
        let (mut sx, mut sy) = (vec![0.0; n], vec![0.0; n]);
        let (ux, uy) = (vec![u; n], vec![0.0; n]);
        let team = Team::new(1);
        let stars = [&mut sx[..], &mut sy[..]];
        let mut spans = Vec::new();
        row_spans(layer, w, &mut spans);
        first_stage(
            &team,
            view,
            &spans,
            [&ux, &uy],
            [&mut rx, &mut ry],
            stars,
            &mut vec![0; n],
            LAST_PREDICTED_LAYER,
        );
        rx[3 * w + a]
    }

    #[test]
    fn solid_nodes_difference_inside_the_body_where_a_stencil_fits_there() {
        let (w, u) = (14, 0.02);
        let exact = |a: usize| u * (1.0 - (0.02 * a as f64 + 0.1));
        // A band error that flattens the second differences of the stencils reaching
        // into the band (0.02 − 0.015), so that ENO2 alone would choose them.
        let (layer, d) = strip(w, 4..=9, -0.015);
        // Downwind edge (the band ahead): the upwind stencil lies inside.
        for a in [8, 9] {
            let r = rate_x(w, &layer, &d, a, u);
            assert!(
                (r - exact(a)).abs() < 1e-15,
                "node {a}: {r} vs {}",
                exact(a)
            );
        }
        // Second node from the upwind edge: the centred stencil lies inside, and so
        // does the node beyond it downwind.
        let r = rate_x(w, &layer, &d, 5, u);
        assert!((r - exact(5)).abs() < 1e-15, "node 5: {r} vs {}", exact(5));
        // The upwind edge itself has no stencil inside: the band's error shows.
        let r = rate_x(w, &layer, &d, 4, u);
        assert!((r - exact(4)).abs() > 1e-5, "node 4: {r} vs {}", exact(4));
        // Flow the other way: the mirror images.
        let exact_back = |a: usize| -u * (1.0 - (0.02 * a as f64 + 0.1));
        for (a, inside) in [(4, true), (5, true), (8, true), (9, false)] {
            let r = rate_x(w, &layer, &d, a, -u);
            assert_eq!(
                (r - exact_back(a)).abs() < 1e-15,
                inside,
                "node {a}, u < 0: {r} vs {}",
                exact_back(a)
            );
        }
    }

    #[test]
    fn in_a_body_three_nodes_thick_the_centred_stencil_keeps_the_band() {
        // The middle node's centred stencil is inside, but not the node beyond it
        // downwind: ENO2 chooses among stencils with the band, as at any band node. A
        // band error that flattens the upwind stencil's second difference (0.02 − 0.015)
        // makes ENO2 choose it.
        let (w, u) = (12, 0.02);
        let (layer, clean) = strip(w, 4..=6, 0.0);
        let (_, wrong) = strip(w, 4..=6, -0.015);
        let (a, b) = (
            rate_x(w, &layer, &clean, 5, u),
            rate_x(w, &layer, &wrong, 5, u),
        );
        assert!((a - b).abs() > 1e-5, "{a} vs {b}: the band is not used");
    }

    #[test]
    fn deep_nodes_take_the_lanes_and_agree_with_the_masked_path() {
        let (w, u) = (16, 0.013);
        let (layer, d) = strip(w, 3..=12, 0.5);
        let mut flags = Vec::new();
        stencil_flags(&layer, (w, 7), &mut flags);
        let view = View {
            level: lbrmt_kernels::Level::detected(),
            w,
            h: 7,
            d: [&d[0], &d[1]],
            layer: &layer,
            flags: &flags,
        };
        for a in 2..w - 2 {
            let k = 3 * w + a;
            let full = flags[k] & FULL != 0;
            let deep = (5..=10).contains(&a);
            if layer[k] == 0 {
                assert_eq!(full, deep, "node {a}");
            }
            if full {
                let lanes = rate_x(w, &layer, &d, a, u);
                let masked = view.masked_rate(a, 3, u, 0.0)[0];
                assert_eq!(lanes.to_bits(), masked.to_bits(), "node {a}");
            }
        }
    }

    /// Both Heun stages on a disc with its band, advecting layers up to `predicted` in
    /// the first and `advected` in the second: the layers, d and φ after.
    fn heun_on_a_disc(predicted: u8, advected: u8) -> (Vec<u8>, [Vec<f64>; 2], Vec<f64>) {
        let n = 32;
        let c = 15.7;
        let phi: Vec<f64> = (0..n * n)
            .map(|k| ((k % n) as f64 - c).hypot((k / n) as f64 - c) - 8.3)
            .collect();
        let curved = |x: f64, y: f64| {
            [
                0.3 * (0.2 * x).sin() + 0.004 * y * y,
                0.2 * (0.15 * y).cos() - 0.003 * x * y,
            ]
        };
        let mut d = [vec![0.0; n * n], vec![0.0; n * n]];
        for k in 0..n * n {
            if phi[k] < 0.0 {
                [d[0][k], d[1][k]] = curved((k % n) as f64, (k / n) as f64);
            }
        }
        let mut layer = vec![0; n * n];
        let [dx, dy] = &mut d;
        super::super::band::extrapolate(
            &phi,
            [dx, dy],
            &mut layer,
            (n, n),
            5,
            &mut Default::default(),
        )
        .expect("a disc's band fits");
        let mut flags = Vec::new();
        stencil_flags(&layer, (n, n), &mut flags);
        let mut spans = Vec::new();
        row_spans(&layer, n, &mut spans);
        // A swirl, so that both signs of both components occur.
        let ubar: [Vec<f64>; 2] = [
            (0..n * n).map(|k| 0.01 * ((k / n) as f64 - c)).collect(),
            (0..n * n).map(|k| -0.012 * ((k % n) as f64 - c)).collect(),
        ];
        let ubar = [&ubar[0][..], &ubar[1][..]];
        let team = Team::new(1);
        let (mut r1, mut star) = (
            [vec![0.0; n * n], vec![0.0; n * n]],
            [vec![0.0; n * n], vec![0.0; n * n]],
        );
        let mut usable = vec![0; n * n];
        let before = d.clone();
        let first = View {
            level: lbrmt_kernels::Level::detected(),
            w: n,
            h: n,
            d: [&before[0], &before[1]],
            layer: &layer,
            flags: &flags,
        };
        {
            let v = first;
            let [r1x, r1y] = &mut r1;
            let [sx, sy] = &mut star;
            first_stage(
                &team,
                v,
                &spans,
                ubar,
                [r1x, r1y],
                [sx, sy],
                &mut usable,
                predicted,
            );
        }
        let mut phi_after = phi.clone();
        let v = View {
            level: lbrmt_kernels::Level::detected(),
            d: [&star[0], &star[1]],
            ..first
        };
        let [dx, dy] = &mut d;
        second_stage(
            &team,
            v,
            &spans,
            ubar,
            [&r1[0], &r1[1]],
            [dx, dy, &mut phi_after],
            &usable,
            |a, b, d| d[0] - 0.7 * d[1] + 0.01 * (a + 2 * b) as f64,
            advected,
        );
        (layer, d, phi_after)
    }

    #[test]
    fn advecting_only_the_layers_read_after_changes_none_of_their_values() {
        let all = NO_LAYER - 1;
        let (layer, d_all, phi_all) = heun_on_a_disc(all, all);
        let (_, d, phi) = heun_on_a_disc(LAST_PREDICTED_LAYER, LAST_ADVECTED_LAYER);
        let (_, d_short, _) = heun_on_a_disc(LAST_PREDICTED_LAYER - 1, LAST_ADVECTED_LAYER);
        let mut read = 0;
        let mut short_differs = false;
        for k in 0..layer.len() {
            if layer[k] > LAST_ADVECTED_LAYER {
                continue;
            }
            read += 1;
            for c in 0..2 {
                assert_eq!(d[c][k].to_bits(), d_all[c][k].to_bits(), "node {k}");
                short_differs |= d_short[c][k] != d_all[c][k];
            }
            assert_eq!(phi[k].to_bits(), phi_all[k].to_bits(), "node {k}");
        }
        assert!(read > 250, "{read} nodes of layers 0–1");
        // The first stage's reach is what the second stage reads: one layer less shows.
        assert!(
            short_differs,
            "the second stage reads no predicted layer-3 node"
        );
    }
}
