//! The row passes of a windowed body's step (SPEC §4 steps 2, 5, 6), shared among the
//! run's team: the advection rate, the H-weighted face stress and its divergence.
//!
//! Nodes whose whole stencil has d run the `wide` row kernels (`rate_row_lanes`,
//! `stress_faces`); the few at the band's edge take the masked scalar path.

// Row passes index several parallel arrays by one node index.
#![allow(clippy::needless_range_loop)]

use super::band::NO_LAYER;
use super::rows::{for_rows, for_rows_with, with_scratch};
use crate::team::Team;
use lbrmt_kernels::advect::{eno2_masked, rate_row_lanes};
use lbrmt_kernels::fused::Width;
use lbrmt_kernels::stress::{
    Material, face_heavisides, stress_faces, x_face_gradient, y_face_gradient,
};
use std::sync::Mutex;

/// A window's displacement and layers, `w × h` nodes, row-major.
#[derive(Clone, Copy)]
pub(crate) struct View<'a> {
    pub w: usize,
    pub h: usize,
    pub d: [&'a [f64]; 2],
    pub layer: &'a [u8],
    /// [`stencil_flags`] of `layer`.
    pub flags: &'a [u8],
}

/// The node and the two either side of it along x and y have d, and if the node is
/// solid, they are all solid: ENO2 needs no mask.
const FULL: u8 = 1;
/// The node's 3 × 3 block has d: every face stencil stored at it is complete.
const INNER: u8 = 2;
/// The bit of the node itself in [`View::axis_usable`].
const CENTRE: u8 = 1 << 2;

/// Per node, [`FULL`] and [`INNER`] from the layers of a `w × h` window.
pub(crate) fn stencil_flags(layer: &[u8], (w, h): (usize, usize), flags: &mut Vec<u8>) {
    flags.clear();
    flags.resize(w * h, 0);
    if w < 3 || h < 3 {
        return;
    }
    // Per node, bits of what its row holds around it: the node has d (HAS) or is solid
    // (SOLID); both x-neighbours at ±1 have d (NEAR) or are solid (SOLID_NEAR); both at
    // ±2 have d (FAR) or are solid (SOLID_FAR). Whole rows at a time, so that it
    // vectorises: the layers change every step and this runs over the whole window.
    const HAS: u8 = 1;
    const NEAR: u8 = 2;
    const FAR: u8 = 4;
    const SOLID: u8 = 8;
    const SOLID_NEAR: u8 = 16;
    const SOLID_FAR: u8 = 32;
    let own = |l: u8| (u8::from(l != NO_LAYER) * HAS) | (u8::from(l == 0) * SOLID);
    let mut runs = vec![0u8; w * h];
    for (row, out) in layer.chunks_exact(w).zip(runs.chunks_exact_mut(w)) {
        for (o, &l) in out.iter_mut().zip(row) {
            *o = own(l);
        }
        // Near pairs: a − 1 and a + 1; far pairs: a − 2 and a + 2. Shifted slices
        // zipped rather than indexed: 8 % fewer instructions for the flags (callgrind).
        let pairs = |reach: usize| row.iter().zip(&row[2 * reach..]);
        for (o, (&l, &r)) in out[1..w - 1].iter_mut().zip(pairs(1)) {
            let both = own(l) & own(r);
            *o |= ((both & HAS) * NEAR) | ((both & SOLID) * (SOLID_NEAR / SOLID));
        }
        if w >= 5 {
            for (o, (&l, &r)) in out[2..w - 2].iter_mut().zip(pairs(2)) {
                let both = own(l) & own(r);
                *o |= ((both & HAS) * FAR) | ((both & SOLID) * (SOLID_FAR / SOLID));
            }
        }
    }
    // The 3 × 3 block: its three rows each have the node and both neighbours. Bitwise
    // `&` and `|` on the conditions rather than `&&`, so that the rows vectorise.
    let triple = HAS | NEAR;
    let solid_pairs = SOLID_NEAR | SOLID_FAR;
    for b in 1..h - 1 {
        let row = |r: usize| &runs[r * w..(r + 1) * w];
        let (below, here, above) = (row(b - 1), row(b), row(b + 1));
        let out = &mut flags[b * w..(b + 1) * w];
        if b >= 2 && b + 2 < h {
            let (far_below, far_above) = (row(b - 2), row(b + 2));
            for a in 1..w - 1 {
                let (n, s, e) = (below[a], here[a], above[a]);
                let inner = (n & s & e & triple) == triple;
                let fluid_or_deep = (s & SOLID == 0)
                    | ((s & solid_pairs == solid_pairs)
                        & ((n & e & far_below[a] & far_above[a]) & SOLID != 0));
                let full = inner
                    & (s & FAR != 0)
                    & (far_below[a] & HAS != 0)
                    & (far_above[a] & HAS != 0)
                    & fluid_or_deep;
                out[a] = (u8::from(inner) * INNER) | (u8::from(full) * FULL);
            }
        } else {
            for a in 1..w - 1 {
                let inner = (below[a] & here[a] & above[a] & triple) == triple;
                out[a] = u8::from(inner) * INNER;
            }
        }
    }
}

impl View<'_> {
    #[inline]
    fn has(&self, a: isize, b: isize) -> bool {
        a >= 0
            && b >= 0
            && (a as usize) < self.w
            && (b as usize) < self.h
            && self.layer[b as usize * self.w + a as usize] != NO_LAYER
    }

    /// Which of the five nodes along `axis` (offsets −2..2, bits 0..5) ENO2 may use at
    /// node (a, b) for the velocity component `u` along that axis.
    ///
    /// At a solid node, stencils that stay inside the body are preferred: a band value
    /// is a linear extrapolation, off by O(h² ∂²d) wherever d is curved, so a difference
    /// across the interface is only first order, and its error accumulates as the body
    /// travels (the `sheet`'s area grew 2.8 % over 25 000 steps with every stencil
    /// allowed, 0.7 % with this). The band is used where no 3-point stencil inside the
    /// body exists. The centred stencil counts as inside only where the body also
    /// holds the far downwind node: in thinner parts, dropping the upwind stencil
    /// removes the dissipation that keeps them stable (the `rotor`'s tips blew up at
    /// step 5 140 without this condition).
    fn axis_usable(&self, (a, b): (isize, isize), axis: usize, u: f64) -> u8 {
        let (w, h) = (self.w as isize, self.h as isize);
        let (mut has, mut solid) = (0u8, 0u8);
        if a >= 2 && b >= 2 && a + 2 < w && b + 2 < h {
            // Inside the window's edges, as a band node is unless a wall clips it.
            let (k, step) = ((b * w + a) as usize, if axis == 0 { 1 } else { self.w });
            for o in 0..5 {
                let l = self.layer[k + o * step - 2 * step];
                has |= u8::from(l != NO_LAYER) << o;
                solid |= u8::from(l == 0) << o;
            }
        } else {
            for o in 0..5 {
                let off = o as isize - 2;
                let (x, y) = if axis == 0 {
                    (a + off, b)
                } else {
                    (a, b + off)
                };
                if x >= 0 && y >= 0 && x < w && y < h {
                    let l = self.layer[y as usize * self.w + x as usize];
                    has |= u8::from(l != NO_LAYER) << o;
                    solid |= u8::from(l == 0) << o;
                }
            }
        }
        if solid & CENTRE == 0 {
            return has;
        }
        let bit = |o: u8| solid & (1 << o) != 0;
        let (upwind, far_downwind) = if u > 0.0 {
            (bit(0) && bit(1), bit(4))
        } else {
            (bit(3) && bit(4), bit(0))
        };
        let centred = bit(1) && bit(3) && far_downwind;
        if upwind || centred { solid } else { has }
    }

    /// Both axes' [`View::axis_usable`] at node (a, b), x in the low byte: what
    /// [`View::masked_rate_with`] needs besides d, the same for both Heun stages of a step.
    fn usable(&self, a: usize, b: usize, u: f64, v: f64) -> u16 {
        let (ai, bi) = (a as isize, b as isize);
        u16::from(self.axis_usable((ai, bi), 0, u))
            | (u16::from(self.axis_usable((ai, bi), 1, v)) << 8)
    }

    /// [`View::masked_rate_with`], the node's stencils found here.
    #[cfg(test)]
    fn masked_rate(&self, a: usize, b: usize, u: f64, v: f64) -> [f64; 2] {
        self.masked_rate_with(a, b, u, v, self.usable(a, b, u, v))
    }

    /// The rate at a node whose stencil lacks some d or reaches out of the body: ENO2
    /// where it can, first order where it cannot (SPEC §4 step 2), over the stencils
    /// `usable` allows ([`View::usable`]).
    fn masked_rate_with(&self, a: usize, b: usize, u: f64, v: f64, usable: u16) -> [f64; 2] {
        let k = b * self.w + a;
        let velocity = [u, v];
        let mut rate = [0.0; 2];
        for (c, r) in rate.iter_mut().enumerate() {
            let d = self.d[c];
            let mut grad = [0.0; 2];
            for (axis, g) in grad.iter_mut().enumerate() {
                let mask = (usable >> (8 * axis)) as u8;
                let step = if axis == 0 { 1 } else { self.w };
                // A masked-out offset is never read, so it may lie outside the window.
                let mut q = [0.0; 5];
                let mut has = [false; 5];
                for o in 0..5 {
                    has[o] = mask & (1 << o) != 0;
                    if has[o] {
                        q[o] = d[k + o * step - 2 * step];
                    }
                }
                *g = eno2_masked(q, has, velocity[axis]);
            }
            *r = velocity[c] - (u * grad[0] + v * grad[1]);
        }
        rate
    }
}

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
/// stencils for the second stage. `spans` are the rows' [`row_spans`].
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

/// What the face pass needs besides the window's d.
pub(crate) struct FaceInputs<'a> {
    pub phi: &'a [f64],
    pub blur: f64,
    pub material: Material,
    /// The columns and rows of the faces needed; the others are images of a spanned
    /// axis (SPAN_IMAGES in `window.rs`) and get no stress.
    pub kept: [std::ops::Range<usize>; 2],
    /// Which of the window's edges (left, right, bottom, top) lie on a domain wall.
    pub walls: [bool; 4],
    /// Per row, the columns from its first node with d to its last ([`row_spans`]):
    /// a face with a node outside them has no stress.
    pub spans: &'a [std::ops::Range<usize>],
}

/// Per row of a `w`-wide window, the columns from its first node with d to its last
/// (empty where it has none), into `spans`.
pub(crate) fn row_spans(layer: &[u8], w: usize, spans: &mut Vec<std::ops::Range<usize>>) {
    spans.clear();
    spans.extend(layer.chunks_exact(w).map(|row| {
        match (
            row.iter().position(|&l| l != NO_LAYER),
            row.iter().rposition(|&l| l != NO_LAYER),
        ) {
            (Some(first), Some(last)) => first..last + 1,
            _ => 0..0,
        }
    }));
}

/// The face pass's per-row scratch, kept by each thread from one chunk of rows to the
/// next: allocating it per chunk cost more than a chunk's faces on two threads.
#[derive(Default)]
struct FaceScratch {
    weights: Vec<f64>,
    faces: Vec<(usize, f64)>,
    grad: [Vec<f64>; 4],
    run: [Vec<f64>; 4],
    stress: [Vec<f64>; 3],
    run_stress: [Vec<f64>; 3],
    /// The last rows' [`blurred_columns`], by row: a row's are read by its x-faces and
    /// the y-faces below and above it.
    blurred: [Option<(usize, std::ops::Range<usize>)>; 2],
}

impl FaceScratch {
    /// Room for a row `w` wide, for a pass over φ as it is now; every entry is written
    /// before it is read.
    fn fit(&mut self, w: usize) {
        self.blurred = [None, None];
        self.weights.resize(w, 0.0);
        self.faces.resize(w, (0, 0.0));
        for v in self.grad.iter_mut().chain(&mut self.run) {
            v.resize(w, 0.0);
        }
        for v in self.stress.iter_mut().chain(&mut self.run_stress) {
            v.resize(w, 0.0);
        }
    }
}

thread_local! {
    static FACE_SCRATCH: std::cell::RefCell<FaceScratch> = std::cell::RefCell::default();
}

/// Hσ at the x-faces (a − ½, b) and y-faces (a, b − ½), stored at (a, b), at every face
/// whose nodes both have d and whose H is positive; `Err((a, b))` names a node whose
/// face carries stress but whose stencil leaves the band.
pub(crate) fn face_stress(
    team: &Team,
    view: View,
    inputs: &FaceInputs,
    sx: [&mut [f64]; 3],
    sy: [&mut [f64]; 3],
) -> Result<(), (isize, isize)> {
    let (w, h) = (view.w, view.h);
    let failure = Mutex::new(None);
    let [a0, a1, a2] = sx;
    let [b0, b1, b2] = sy;
    for_rows(team, w, h, [a0, a1, a2, b0, b1, b2], |rows, parts| {
        let [x0, x1, x2, y0, y1, y2] = parts;
        let mut outs = [[x0, x1, x2], [y0, y1, y2]];
        FACE_SCRATCH.with_borrow_mut(|scratch| {
            scratch.fit(w);
            for b in rows.clone() {
                let local = (b - rows.start) * w..(b - rows.start + 1) * w;
                for (x_face, out) in [true, false].into_iter().zip(outs.iter_mut()) {
                    let mut row = out.each_mut().map(|o| &mut o[local.clone()]);
                    face_row((&view, inputs), b, x_face, &mut row, scratch, &failure);
                }
            }
        });
    });
    match failure.into_inner().expect("a failure is stored whole") {
        Some(node) => Err(node),
        None => Ok(()),
    }
}

/// Hσ at the x-faces (a − ½, b) of row b (`x_face`) or its y-faces (a, b − ½), stored
/// at a, into `out` (a row each of σ_xx, σ_xy, σ_yy): where a face's nodes both have d
/// and its H is positive; 0 at the others. A node whose face carries stress but whose
/// stencil leaves the band goes into `failure`.
///
/// Every face's H, and whether its node's whole 3 × 3 block has d: then its ∇d comes
/// straight from the arrays, in one run over the row from the first such face to the
/// last, all in lanes. The others that carry stress, at the band's edge, are listed with
/// their ∇d.
fn face_row(
    (view, inputs): (&View, &FaceInputs),
    b: usize,
    x_face: bool,
    out: &mut [&mut [f64]; 3],
    scratch: &mut FaceScratch,
    failure: &Mutex<Option<(isize, isize)>>,
) {
    let (w, h) = (view.w, view.h);
    let FaceScratch {
        weights,
        faces,
        grad,
        run,
        stress,
        run_stress,
        blurred,
    } = scratch;
    let [dx, dy] = view.d;
    for o in out.iter_mut() {
        o.fill(0.0);
    }
    if !inputs.kept[1].contains(&b) {
        return;
    }
    let (across, along) = if x_face { (1, w) } else { (w, 1) };
    if !x_face && b == 0 {
        return;
    }
    // Both of a face's nodes must have d: at the x-faces, a − 1 and a in the
    // row's span; at the y-faces, a in this row's span and the one below.
    let span = &inputs.spans[b];
    let columns = if x_face {
        span.start + 1..span.end
    } else {
        let below = &inputs.spans[b - 1];
        span.start.max(below.start)..span.end.min(below.end)
    };
    // A face whose nodes both lie beyond the blur (φ ≥ w) has H = 0 and so no stress:
    // the faces needed lie beside the nodes within it, a few layers short of the span
    // on either side.
    let mut blurred_row = |b: usize| match blurred.iter().flatten().find(|(row, _)| *row == b) {
        Some((_, columns)) => columns.clone(),
        None => {
            let columns = blurred_columns(inputs, w, b);
            blurred.rotate_left(1);
            blurred[1] = Some((b, columns.clone()));
            columns
        }
    };
    let within = if x_face {
        let hot = blurred_row(b);
        hot.start..hot.end + usize::from(!hot.is_empty())
    } else {
        let (here, below) = (blurred_row(b), blurred_row(b - 1));
        match (here.is_empty(), below.is_empty()) {
            (true, _) => below,
            (_, true) => here,
            _ => here.start.min(below.start)..here.end.max(below.end),
        }
    };
    let columns = columns.start.max(inputs.kept[0].start).max(within.start)
        ..columns.end.min(inputs.kept[0].end).min(within.end);
    if columns.is_empty() {
        return;
    }
    let row = b * w..(b + 1) * w;
    // A face's first node lies `across` before its second (columns.start ≥ 1
    // at x-faces, b ≥ 1 at y-faces).
    let k0 = row.start + columns.start;
    let here = &inputs.phi[k0..k0 + columns.len()];
    let behind = &inputs.phi[k0 - across..k0 - across + columns.len()];
    face_heavisides(here, behind, inputs.blur, &mut weights[columns.clone()]);
    let flags = &view.flags[row.clone()];
    let direct = |a: usize| flags[a] & INNER != 0 && weights[a] != 0.0;
    let first = columns.clone().find(|&a| direct(a));
    let last = columns.clone().rev().find(|&a| direct(a));
    let mut n = 0;
    // Faces with stress but not direct are few (where a wall or the
    // window's edge clips a stencil): eight at a time, a whole chunk
    // skipped without a branch per face where it holds none.
    let listed = |a: usize| flags[a] & INNER == 0 && weights[a] != 0.0;
    let chunks = columns
        .clone()
        .step_by(8)
        .map(|a| a..(a + 8).min(columns.end));
    let holds_any = |chunk: &std::ops::Range<usize>| {
        let (f, w) = (&flags[chunk.clone()], &weights[chunk.clone()]);
        f.iter()
            .zip(w)
            .fold(false, |any, (&f, &w)| any | ((f & INNER == 0) & (w != 0.0)))
    };
    for a in chunks.filter(holds_any).flatten() {
        if !listed(a) {
            continue;
        }
        let (ai, bi) = (a as isize, b as isize);
        let k = b * w + a;
        if view.layer[k] == NO_LAYER || view.layer[k - across] == NO_LAYER {
            continue;
        }
        // Rows r = 0, 1, 2 of a block are tangential offsets −1, 0, 1. A row
        // beyond a wall (no d in the halo, SPEC §4) is extrapolated linearly
        // from the two inside, which makes the tangential difference there
        // one-sided.
        let beyond_wall = |na: isize, nb: isize| {
            if x_face {
                (nb < 0 && inputs.walls[2]) || (nb >= h as isize && inputs.walls[3])
            } else {
                (na < 0 && inputs.walls[0]) || (na >= w as isize && inputs.walls[1])
            }
        };
        let block = |c: usize| -> Option<[[f64; 2]; 3]> {
            let mut block = [[0.0; 2]; 3];
            let mut walled = None;
            for (r, row) in block.iter_mut().enumerate() {
                for (k2, v) in row.iter_mut().enumerate() {
                    let (na, nb) = if x_face {
                        (ai - 1 + k2 as isize, bi - 1 + r as isize)
                    } else {
                        (ai - 1 + r as isize, bi - 1 + k2 as isize)
                    };
                    if !view.has(na, nb) {
                        if r != 1 && beyond_wall(na, nb) {
                            walled = Some(r);
                            continue;
                        }
                        return None;
                    }
                    *v = view.d[c][nb as usize * w + na as usize];
                }
            }
            if let Some(r) = walled {
                for k2 in 0..2 {
                    block[r][k2] = 2.0 * block[1][k2] - block[2 - r][k2];
                }
            }
            Some(block)
        };
        let (Some(bx), Some(by)) = (block(0), block(1)) else {
            failure
                .lock()
                .expect("a failure is stored whole")
                .get_or_insert((ai, bi));
            continue;
        };
        let g = if x_face {
            x_face_gradient(bx, by)
        } else {
            y_face_gradient(bx, by)
        };
        for q in 0..4 {
            grad[q][n] = g[q];
        }
        faces[n] = (a, weights[a]);
        n += 1;
    }
    let [s0, s1, s2] = &mut *stress;
    stress_faces(
        Width::X8,
        [&grad[0][..n], &grad[1][..n], &grad[2][..n], &grad[3][..n]],
        [&mut s0[..n], &mut s1[..n], &mut s2[..n]],
        inputs.material,
    );
    for (f, &(a, weight)) in faces[..n].iter().enumerate() {
        for q in 0..3 {
            out[q][a] = weight * stress[q][f];
        }
    }
    let (Some(first), Some(last)) = (first, last) else {
        return;
    };
    // Every node from `first` to `last` lies at least one from the window's
    // edges (the run's ends have whole 3 × 3 blocks), so the stencils of the
    // faces between, direct or not, stay in the arrays; only the direct
    // ones' stress is kept.
    let len = last + 1 - first;
    let at = |offset: isize| {
        let start = (b * w + first).wrapping_add_signed(offset);
        start..start + len
    };
    let (up, down) = (along as isize, -(along as isize));
    let behind = -(across as isize);
    for (c, d) in [dx, dy].into_iter().enumerate() {
        let (here, back) = (&d[at(0)], &d[at(behind)]);
        let (here_up, back_up) = (&d[at(up)], &d[at(behind + up)]);
        let (here_down, back_down) = (&d[at(down)], &d[at(behind + down)]);
        let (normal, tangential) = if x_face {
            (2 * c, 2 * c + 1)
        } else {
            (2 * c + 1, 2 * c)
        };
        for (g, (h, p)) in run[normal][..len].iter_mut().zip(here.iter().zip(back)) {
            *g = h - p;
        }
        let ups = here_up.iter().zip(back_up);
        let downs = here_down.iter().zip(back_down);
        for (g, ((hu, bu), (hd, bd))) in run[tangential][..len].iter_mut().zip(ups.zip(downs)) {
            *g = (hu + bu - hd - bd) / 4.0;
        }
    }
    let [s0, s1, s2] = &mut *run_stress;
    stress_faces(
        Width::X8,
        [
            &run[0][..len],
            &run[1][..len],
            &run[2][..len],
            &run[3][..len],
        ],
        [&mut s0[..len], &mut s1[..len], &mut s2[..len]],
        inputs.material,
    );
    // A select, not a product with H: a face between two direct ones may
    // have a stencil without d, or a folded one, and so any stress, even
    // NaN; those listed above keep theirs.
    let flags = &flags[first..=last];
    let weights = &weights[first..=last];
    let [o0, o1, o2] = out.each_mut().map(|o| &mut o[first..last + 1]);
    let [r0, r1, r2] = run_stress.each_ref().map(|r| &r[..len]);
    for f in 0..len {
        let (weight, flag) = (weights[f], flags[f]);
        let direct = flag & INNER != 0 && weight != 0.0;
        for (o, r) in [
            (&mut o0[f], r0[f]),
            (&mut o1[f], r1[f]),
            (&mut o2[f], r2[f]),
        ] {
            *o = if direct { weight * r } else { *o };
        }
    }
}

/// The columns of row `b` of a `w`-wide window, within its span, from its first node
/// with φ < the blur's half width (or φ NaN) to its last: beyond them φ ≥ the blur.
fn blurred_columns(inputs: &FaceInputs, w: usize, b: usize) -> std::ops::Range<usize> {
    let span = inputs.spans[b].clone();
    let phi = &inputs.phi[b * w + span.start..b * w + span.end];
    let within = |p: &f64| p < &inputs.blur || p.is_nan();
    match (phi.iter().position(within), phi.iter().rposition(within)) {
        (Some(first), Some(last)) => span.start + first..span.start + last + 1,
        _ => span.start..span.start,
    }
}

/// ∇·(Hσ) plus `extra(k)` (thesis Eq. 2.17) into `out` at the nodes of each row's span
/// ([`row_spans`]), from the faces as [`face_stress`] computes them; beyond the spans
/// every face is 0 and so is `extra`, and `out` is left as it was.
///
/// Row by row: a row's x-faces and the y-faces below and above it go into row buffers
/// that stay in the core's first-level cache, and its force follows at once, instead of
/// the six face arrays of the window being written and read back (~0.5 MB a step on
/// `cavity-disc`, from the third-level cache after the fluid's rows have passed).
///
/// Each row's force is handed to `finished(b, [fx, fy])` as soon as it is final, so
/// that it can go on to the grid while the pass goes on.
pub(crate) fn face_force(
    team: &Team,
    view: View,
    inputs: &FaceInputs,
    extra: impl Fn(usize) -> [f64; 2] + Sync,
    out: [&mut [f64]; 2],
    finished: &(dyn Fn(usize, [&[f64]; 2]) + Sync),
) -> Result<(), (isize, isize)> {
    let (w, h) = (view.w, view.h);
    let failure = Mutex::new(None);
    for_rows(team, w, h, out, |rows, [fx, fy]| {
        FACE_SCRATCH.with_borrow_mut(|scratch| {
            scratch.fit(w);
            ROW_FACES.with_borrow_mut(|buffer| {
                // Each row is written whole (by `face_row`) before it is read.
                buffer.resize(9 * w, 0.0);
                let [mut x_faces, mut y_below, mut y_above] = {
                    let mut rows = buffer.chunks_exact_mut(3 * w);
                    [(); 3].map(|_| {
                        let mut parts = rows.next().expect("nine rows").chunks_exact_mut(w);
                        [(); 3].map(|_| parts.next().expect("three components"))
                    })
                };
                let faces = |b: usize,
                             x_face: bool,
                             row: &mut [&mut [f64]; 3],
                             scratch: &mut FaceScratch| {
                    face_row((&view, inputs), b, x_face, row, scratch, &failure)
                };
                faces(rows.start, false, &mut y_below, scratch);
                for b in rows.clone() {
                    faces(b, true, &mut x_faces, scratch);
                    let above = if b + 1 < h {
                        faces(b + 1, false, &mut y_above, scratch);
                        Some(&y_above)
                    } else {
                        None
                    };
                    let local = (b - rows.start) * w..(b - rows.start + 1) * w;
                    divergence_row(
                        (b, w, inputs.spans[b].clone()),
                        (&x_faces, &y_below, above),
                        &extra,
                        [&mut fx[local.clone()], &mut fy[local.clone()]],
                    );
                    finished(b, [&fx[local.clone()], &fy[local]]);
                    std::mem::swap(&mut y_below, &mut y_above);
                }
            });
        });
    });
    match failure.into_inner().expect("a failure is stored whole") {
        Some(node) => Err(node),
        None => Ok(()),
    }
}

thread_local! {
    /// [`face_force`]'s rows of faces: x-faces of a row, y-faces below it and above it.
    static ROW_FACES: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// A row of faces' σ_xx, σ_xy and σ_yy.
type FaceRow<'a> = [&'a mut [f64]; 3];

/// The force of row `b` (its `span`) into `out` from its x-faces and the y-faces below
/// and above it (`None` at the window's top: 0). Whole spans per operation, so that the
/// differences vectorise; each node still sums ((right − left) + up) − down + extra in
/// that order. Faces beyond the window are 0.
fn divergence_row(
    (b, w, span): (usize, usize, std::ops::Range<usize>),
    (across, below, above): (&FaceRow, &FaceRow, Option<&FaceRow>),
    extra: &impl Fn(usize) -> [f64; 2],
    out: [&mut [f64]; 2],
) {
    let [fx, fy] = out;
    for (c, o) in [&mut *fx, &mut *fy].into_iter().enumerate() {
        let (across, below) = (&across[c][..w], &below[c + 1][..w]);
        // The nodes with a face to their right in the window, then the last column's.
        let inner = span.start..span.end.min(w - 1).max(span.start);
        let right = across.get(inner.start + 1..).unwrap_or(&[]);
        for ((o, &r), &l) in o[inner.clone()].iter_mut().zip(right).zip(&across[inner]) {
            *o = r - l;
        }
        if span.end == w && !span.is_empty() {
            o[w - 1] = 0.0 - across[w - 1];
        }
        let o = &mut o[span.clone()];
        match above {
            Some(above) => {
                for (o, &v) in o.iter_mut().zip(&above[c + 1][span.clone()]) {
                    *o += v;
                }
            }
            // The top face is 0; adding it still turns a −0 difference into +0, as the
            // reference's sum with a 0 face does, so the bits match the reference's.
            None => o.iter_mut().for_each(|o| *o += 0.0),
        }
        for (o, &v) in o.iter_mut().zip(&below[span.clone()]) {
            *o -= v;
        }
    }
    for a in span {
        let e = extra(b * w + a);
        fx[a] += e[0];
        fy[a] += e[1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn stencil_flags_are_their_definitions_on_random_layers() {
        let (w, h) = (17, 13);
        let mut rng: rand::rngs::Xoshiro256PlusPlus = rand::SeedableRng::seed_from_u64(5);
        for _ in 0..50 {
            let layer: Vec<u8> = (0..w * h)
                .map(|_| match rand::RngExt::random_range(&mut rng, 0..8) {
                    0 => NO_LAYER,
                    1 | 2 => rand::RngExt::random_range(&mut rng, 1..5),
                    _ => 0,
                })
                .collect();
            let mut flags = Vec::new();
            stencil_flags(&layer, (w, h), &mut flags);
            let at = |a: isize, b: isize| {
                (a >= 0 && b >= 0 && (a as usize) < w && (b as usize) < h)
                    .then(|| layer[b as usize * w + a as usize])
            };
            let has = |a, b| at(a, b).is_some_and(|l| l != NO_LAYER);
            let solid = |a, b| at(a, b) == Some(0);
            for b in 0..h as isize {
                for a in 0..w as isize {
                    let inner = (-1..=1).all(|j| (-1..=1).all(|i| has(a + i, b + j)));
                    let cross = [
                        (-2, 0),
                        (-1, 0),
                        (1, 0),
                        (2, 0),
                        (0, -2),
                        (0, -1),
                        (0, 1),
                        (0, 2),
                    ];
                    let full = inner
                        && cross.iter().all(|&(i, j)| has(a + i, b + j))
                        && (!solid(a, b) || cross.iter().all(|&(i, j)| solid(a + i, b + j)));
                    let got = flags[b as usize * w + a as usize];
                    assert_eq!(got & INNER != 0, inner, "INNER at ({a}, {b})");
                    assert_eq!(got & FULL != 0, full, "FULL at ({a}, {b})");
                }
            }
        }
    }

    /// A disc of d's layers centred at `centre` in a `w × h` window whose edges `walls`
    /// (left, right, bottom, top) lie on walls, a smooth non-rigid d: each face the pass
    /// stores must be x/y_face_gradient + cauchy_stress of its block, times H of its mean
    /// φ, with a block row beyond a wall extrapolated linearly from the two inside
    /// (SPEC §4); every other face 0; and [`face_force`] their divergence. Returns how
    /// many faces carry stress, and how many of those have a row beyond a wall.
    fn faces_against_the_reference(
        centre: (f64, f64),
        (w, h): (usize, usize),
        walls: [bool; 4],
    ) -> (usize, usize) {
        let radius = 6.3;
        let layers = 5;
        let mut layer = vec![NO_LAYER; w * h];
        let mut phi = vec![f64::INFINITY; w * h];
        let mut d = [vec![0.0; w * h], vec![0.0; w * h]];
        for k in 0..w * h {
            let (x, y) = ((k % w) as f64 - centre.0, (k / w) as f64 - centre.1);
            let p = x.hypot(y) - radius;
            if p < layers as f64 {
                layer[k] = p.max(0.0).ceil() as u8;
                phi[k] = p;
                d[0][k] = 0.004 * x * y + 0.01 * y;
                d[1][k] = -0.003 * x * x + 0.002 * y * y;
            }
        }
        let mut flags = Vec::new();
        stencil_flags(&layer, (w, h), &mut flags);
        let view = View {
            w,
            h,
            d: [&d[0], &d[1]],
            layer: &layer,
            flags: &flags,
        };
        let material = Material {
            shear_modulus: 1e-3,
            bulk_modulus: 2e-3,
        };
        let mut spans = Vec::new();
        row_spans(&layer, w, &mut spans);
        let inputs = FaceInputs {
            phi: &phi,
            blur: 1.5,
            material,
            kept: [0..w, 0..h],
            walls,
            spans: &spans,
        };
        let mut sx: [Vec<f64>; 3] = std::array::from_fn(|_| vec![f64::NAN; w * h]);
        let mut sy: [Vec<f64>; 3] = std::array::from_fn(|_| vec![f64::NAN; w * h]);
        {
            let [x0, x1, x2] = &mut sx;
            let [y0, y1, y2] = &mut sy;
            face_stress(&Team::new(1), view, &inputs, [x0, x1, x2], [y0, y1, y2])
                .expect("the band covers every stressed face");
        }
        // The fused pass's force: ((right − left) + up) − down + extra of those faces at
        // every node of a row's span, bit for bit, and the rest left as it was.
        let extra = |k: usize| [1e-7 * k as f64, -2e-7 * (k % 7) as f64];
        let (mut fx, mut fy) = (vec![7.0; w * h], vec![7.0; w * h]);
        face_force(
            &Team::new(1),
            view,
            &inputs,
            extra,
            [&mut fx, &mut fy],
            &|_, _| {},
        )
        .expect("the band covers every stressed face");
        for b in 0..h {
            for a in 0..w {
                let k = b * w + a;
                let expected = if spans[b].contains(&a) {
                    let right = |c: usize| if a + 1 < w { sx[c][k + 1] } else { 0.0 };
                    let up = |c: usize| if b + 1 < h { sy[c][k + w] } else { 0.0 };
                    let e = extra(k);
                    [
                        ((right(0) - sx[0][k]) + up(1)) - sy[1][k] + e[0],
                        ((right(1) - sx[1][k]) + up(2)) - sy[2][k] + e[1],
                    ]
                } else {
                    [7.0; 2]
                };
                assert_eq!(
                    [fx[k].to_bits(), fy[k].to_bits()],
                    expected.map(f64::to_bits),
                    "force at ({a}, {b}): {:?} vs {expected:?}",
                    [fx[k], fy[k]]
                );
            }
        }
        let (mut stressed, mut walled) = (0, 0);
        for (x_face, out) in [(true, &sx), (false, &sy)] {
            for b in 0..h {
                for a in 0..w {
                    let k = b * w + a;
                    // A face's first node lies across it, in the window (no face before
                    // the first column or row).
                    let expected = match if x_face {
                        a.checked_sub(1)
                    } else {
                        b.checked_sub(1)
                    } {
                        None => [0.0; 3],
                        Some(before) => {
                            let p = if x_face {
                                b * w + before
                            } else {
                                before * w + a
                            };
                            let weight = lbrmt_kernels::stress::smoothed_heaviside(
                                0.5 * (phi[k] + phi[p]),
                                1.5,
                            );
                            if weight > 0.0 {
                                stressed += 1;
                                // Block row r, column q: node (a − 1 + q, b − 1 + r) of an
                                // x-face, (a − 1 + r, b − 1 + q) of a y-face.
                                let node = |c: usize, r: usize, q: usize| -> Option<f64> {
                                    let (na, nb) = if x_face {
                                        (a as isize - 1 + q as isize, b as isize - 1 + r as isize)
                                    } else {
                                        (a as isize - 1 + r as isize, b as isize - 1 + q as isize)
                                    };
                                    ((0..w as isize).contains(&na) && (0..h as isize).contains(&nb))
                                        .then(|| d[c][nb as usize * w + na as usize])
                                };
                                let mut beyond = false;
                                let block = |c: usize, beyond: &mut bool| -> [[f64; 2]; 3] {
                                    std::array::from_fn(|r| {
                                        std::array::from_fn(|q| {
                                            node(c, r, q).unwrap_or_else(|| {
                                                *beyond = true;
                                                let far = node(c, 2 - r, q).expect("inside");
                                                2.0 * node(c, 1, q).expect("inside") - far
                                            })
                                        })
                                    })
                                };
                                let (bx, by) = (block(0, &mut beyond), block(1, &mut beyond));
                                walled += usize::from(beyond);
                                let g = if x_face {
                                    x_face_gradient(bx, by)
                                } else {
                                    y_face_gradient(bx, by)
                                };
                                lbrmt_kernels::stress::cauchy_stress(g, material)
                                    .map(|v| weight * v)
                            } else {
                                [0.0; 3]
                            }
                        }
                    };
                    let scale = expected.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
                    for q in 0..3 {
                        let ulps =
                            (out[q][k] - expected[q]).abs() / lbrmt_kernels::agreement::ulp(scale);
                        assert!(
                            ulps <= lbrmt_kernels::stress::LANE_ULPS,
                            "{} face at ({a}, {b}), component {q}: {} vs {} ({ulps} ulps)",
                            if x_face { "x" } else { "y" },
                            out[q][k],
                            expected[q]
                        );
                    }
                }
            }
        }
        (stressed, walled)
    }

    #[test]
    fn every_face_is_the_reference_stress_of_its_block_weighted_by_h() {
        let (stressed, walled) = faces_against_the_reference((11.7, 10.2), (24, 22), [false; 4]);
        assert!(
            stressed > 300 && walled == 0,
            "{stressed} faces carry stress, {walled} walled"
        );
    }

    #[test]
    fn faces_against_a_wall_extrapolate_the_row_beyond_it() {
        // The disc cut by a wall along the window's bottom edge: the x-faces of the first
        // row have no d below them (the faces listed apart from the lanes' runs).
        let (stressed, walled) =
            faces_against_the_reference((11.7, 2.4), (24, 14), [false, false, true, false]);
        assert!(
            stressed > 200 && walled >= 10,
            "{stressed} faces carry stress, {walled} walled"
        );
    }

    #[test]
    fn deep_nodes_take_the_lanes_and_agree_with_the_masked_path() {
        let (w, u) = (16, 0.013);
        let (layer, d) = strip(w, 3..=12, 0.5);
        let mut flags = Vec::new();
        stencil_flags(&layer, (w, 7), &mut flags);
        let view = View {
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
