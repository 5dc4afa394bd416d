//! A body with a shape, kept in a dense window that follows it (SPEC §4).
//!
//! The window is a box of nodes in unwrapped coordinates: along a periodic axis its
//! nodes may lie beyond the domain and map to grid nodes modulo its size, so d = x − ξ
//! stays continuous as the body crosses the edge; along a walled axis it is clipped to
//! the domain. Work is proportional to the window's area, not the domain's.

// Node loops index several parallel arrays (d, φ, layers, ū) by one node index; zipped
// iterators over five arrays would hide more than they show.
#![allow(clippy::needless_range_loop)]

use super::band::{self, NO_LAYER};
use super::coupling::FILTER;
use super::passes::{
    FaceInputs, LAST_ADVECTED_LAYER, LAST_PREDICTED_LAYER, View, face_force, face_stress,
    first_stage, row_spans, second_stage, stencil_flags,
};
use super::rows::{for_rows, with_scratch};
use super::shape::PreparedShape;
use super::{Body, BodyShape};
use crate::boundary::{Boundaries, Side};
use crate::error::{Error, Result};
use crate::lattice::Shape;
use crate::simulation::phases::{Phase, timed};
use crate::team::Team;
use lbrmt_kernels::stress::{BLUR_HALF_WIDTH, Material, smoothed_heaviside};

/// Nodes between the band and the window's edge after the window moves.
const MARGIN: isize = 4;
/// The window moves when the band comes within this many nodes of its edge.
const SHIFT_WITHIN: isize = 2;
/// The ring of nodes around the window over which the advection velocity is formed.
const RING: isize = 2;
/// Along a periodic axis that a body spans, its window holds the whole period plus
/// this many image nodes on each side, so that every stencil (the widest is the band's
/// least-squares window) sees periodic neighbours without wrapping indices.
const SPAN_IMAGES: isize = 8;
/// Rows beyond those [`WindowedBody::grid_rows`] finds that the next step's force may
/// reach, to spare: the nodes it looks for are already a step's motion (under a node,
/// SPEC §5) beyond the blur.
const MOTION_ROWS: isize = 1;

/// The domain a window lives in.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Domain {
    pub shape: Shape,
    pub boundaries: Boundaries,
}

impl Domain {
    fn periodic(&self, axis: usize) -> bool {
        if axis == 0 {
            self.boundaries.periodic_x()
        } else {
            self.boundaries.periodic_y()
        }
    }

    fn extent(&self, axis: usize) -> isize {
        (if axis == 0 {
            self.shape.nx
        } else {
            self.shape.ny
        }) as isize
    }

    /// The grid columns of the `n` unwrapped columns from `first` on (`None` beyond a
    /// wall), found once per pass rather than per node.
    fn columns(&self, first: isize, n: usize, into: &mut Vec<Option<isize>>) {
        into.clear();
        into.extend((0..n).map(|a| self.node(first + a as isize, 0).map(|(i, _)| i)));
    }

    /// The grid node of unwrapped node `(i, j)`, if it lies in the domain.
    fn node(&self, i: isize, j: isize) -> Option<(isize, isize)> {
        let wrap = |v: isize, axis: usize| {
            let n = self.extent(axis);
            if self.periodic(axis) {
                Some(v.rem_euclid(n))
            } else {
                (0..n).contains(&v).then_some(v)
            }
        };
        Some((wrap(i, 0)?, wrap(j, 1)?))
    }
}

/// φ₀(ξ) at a window's nodes, ξ = x − d; along a spanned axis the shape has no ends, so
/// ξ is pinned at the shape's centre there.
#[derive(Clone, Copy)]
pub(crate) struct LevelSet<'a> {
    origin: [isize; 2],
    pinned: [Option<f64>; 2],
    distance: &'a PreparedShape,
}

impl LevelSet<'_> {
    /// φ₀(x − d) at window node (a, b) with displacement `d`.
    #[inline]
    pub fn at(&self, a: usize, b: usize, d: [f64; 2]) -> f64 {
        let x = [
            (self.origin[0] + a as isize) as f64 + 0.5,
            (self.origin[1] + b as isize) as f64 + 0.5,
        ];
        let xi: [f64; 2] =
            std::array::from_fn(|axis| self.pinned[axis].unwrap_or(x[axis] - d[axis]));
        self.distance.signed_distance(xi)
    }
}

/// A body's window and fields.
#[derive(Clone, Debug)]
pub(crate) struct WindowedBody {
    index: usize,
    /// The reference shape, ready for its distance at every node each step.
    distance: PreparedShape,
    material: Material,
    layers: u8,
    blur: f64,
    filter: bool,
    anchor: Option<super::Anchor>,
    /// The periodic axes the body spans (a slab across a channel): the window covers
    /// the period and its images, never moves along them, and φ₀ ignores them.
    span: [bool; 2],
    /// Along each spanned axis, the shape's centre, where ξ is pinned ([`LevelSet`]).
    pinned: [Option<f64>; 2],
    /// Which of the window's edges (left, right, bottom, top) lie on a domain wall.
    at_wall: [bool; 4],
    /// Unwrapped index of the window's first node, and the window's size.
    origin: [isize; 2],
    size: [usize; 2],
    d: [Vec<f64>; 2],
    phi: Vec<f64>,
    layer: Vec<u8>,
    /// u^(n−1) at the window and its ring, remembered for the mid-step velocity.
    previous_u: [Vec<f64>; 2],
    /// Scratch arrays of a step, kept to spare allocations.
    work: Work,
}

/// Scratch arrays of a step: sized to the window on use.
#[derive(Clone, Debug, Default)]
struct Work {
    ring: [Vec<f64>; 2],
    ubar: [Vec<f64>; 2],
    r1: [Vec<f64>; 2],
    star: [Vec<f64>; 2],
    /// The stencils of the nodes that take the masked path, from the first Heun stage
    /// for the second.
    usable: Vec<u16>,
    force: [Vec<f64>; 2],
    flags: Vec<u8>,
    /// Scratch: the grid column of each column of the window or its ring (`None` beyond
    /// a wall).
    columns: Vec<Option<isize>>,
    /// `flags` belong to the current layers: the face pass and the next step's rates
    /// share one computation.
    flags_current: bool,
    /// Per row, the columns from its first node with d to its last.
    spans: Vec<std::ops::Range<usize>>,
    /// The band's nodes, layer by layer, and its fits' scratch.
    band: band::Scratch,
    /// Where each window row's force goes on the grid ([`WindowedBody::plan_scatter`]).
    scatter: ScatterPlan,
}

/// Per window row, its grid row and the runs of its span's nodes that lie on the grid:
/// (window column, grid column, length), each run one slice operation.
#[derive(Clone, Debug, Default)]
struct ScatterPlan {
    rows: Vec<Option<ScatterRow>>,
    runs: Vec<(usize, usize, usize)>,
}

#[derive(Clone, Debug)]
struct ScatterRow {
    grid_row: usize,
    runs: std::ops::Range<usize>,
    /// The row's span has nodes (with or without runs on the grid).
    spanned: bool,
}

/// Takes one window row's force as soon as it is final: its grid row, its runs (window
/// column, grid column, length) and the row's `[fx, fy]` in window columns.
pub type RowSink<'a> = &'a (dyn Fn(usize, &[(usize, usize, usize)], [&[f64]; 2]) + Sync);

fn solid_error(index: usize, what: String) -> Error {
    Error::Solid { body: index, what }
}

impl WindowedBody {
    /// The body at t = 0 (ξ = x), its window around its shape and band.
    pub fn new(index: usize, body: &Body, domain: &Domain, u: [&[f64]; 2]) -> Result<Self> {
        let (lo, hi) = body.shape.bounding_box().expect("a body with a shape");
        let layers = body.band_layers.unwrap_or(BLUR_HALF_WIDTH.ceil() as u8 + 3);
        let pad = isize::from(layers) + MARGIN + 1;
        let mut origin = [0; 2];
        let mut end = [0; 2];
        let mut span = [false; 2];
        for axis in 0..2 {
            origin[axis] = lo[axis].floor() as isize - pad;
            end[axis] = hi[axis].ceil() as isize + pad;
            let n = domain.extent(axis);
            if domain.periodic(axis) && hi[axis] - lo[axis] >= n as f64 {
                if !matches!(body.shape, BodyShape::Rectangle { .. }) {
                    return Err(solid_error(
                        index,
                        format!(
                            "the body is as wide as the periodic domain ({n} nodes) along axis {axis}; only a rectangle may span a periodic axis"
                        ),
                    ));
                }
                span[axis] = true;
                origin[axis] = -SPAN_IMAGES;
                end[axis] = n + SPAN_IMAGES;
            } else if domain.periodic(axis) {
                if end[axis] - origin[axis] > n {
                    return Err(solid_error(
                        index,
                        format!(
                            "the body and its band ({} nodes) do not fit in the domain ({n} nodes) along axis {axis}",
                            end[axis] - origin[axis]
                        ),
                    ));
                }
            } else {
                if lo[axis] < 0.0 || hi[axis] > n as f64 {
                    return Err(solid_error(
                        index,
                        format!("the body reaches outside the domain [0, {n}] along axis {axis}"),
                    ));
                }
                origin[axis] = origin[axis].max(0);
                end[axis] = end[axis].min(n);
            }
        }
        let size = [(end[0] - origin[0]) as usize, (end[1] - origin[1]) as usize];
        let nodes = size[0] * size[1];
        let mut w = WindowedBody {
            index,
            distance: PreparedShape::new(&body.shape).expect("a body with a shape"),
            material: body.material,
            layers,
            blur: BLUR_HALF_WIDTH,
            filter: body.filter_velocity,
            anchor: body.anchor,
            span,
            pinned: std::array::from_fn(|axis| span[axis].then(|| 0.5 * (lo[axis] + hi[axis]))),
            at_wall: [false; 4],
            origin,
            size,
            d: [vec![0.0; nodes], vec![0.0; nodes]],
            phi: vec![f64::INFINITY; nodes],
            layer: vec![NO_LAYER; nodes],
            previous_u: [Vec::new(), Vec::new()],
            work: Work::default(),
        };
        w.find_walls(domain);
        for k in 0..nodes {
            w.phi[k] = w.level(k);
            w.layer[k] = if w.phi[k] < 0.0 { 0 } else { NO_LAYER };
        }
        w.extrapolate()?;
        let ring = w.ring_nodes();
        w.previous_u = [vec![f64::NAN; ring], vec![f64::NAN; ring]];
        w.remember_velocity(domain, u);
        Ok(w)
    }

    /// φ₀(ξ) at node `k`, ξ = x − d; along a spanned axis the shape has no ends, so ξ
    /// is taken at the shape's centre there.
    fn level(&self, k: usize) -> f64 {
        self.level_at(k % self.size[0], k / self.size[0], k)
    }

    /// [`Self::level`] at node `k` = (a, b), its coordinates known.
    #[inline]
    fn level_at(&self, a: usize, b: usize, k: usize) -> f64 {
        self.level_set().at(a, b, [self.d[0][k], self.d[1][k]])
    }

    /// φ₀(x − d) as a function of a node and its d, apart from the window's arrays (so
    /// that a pass writing d can relabel as it goes).
    fn level_set(&self) -> LevelSet<'_> {
        LevelSet {
            origin: self.origin,
            pinned: self.pinned,
            distance: &self.distance,
        }
    }

    /// Whether node `k` is the body's own, not the image of one across a spanned axis.
    fn owned(&self, k: usize) -> bool {
        let ab = [k % self.size[0], k / self.size[0]];
        (0..2).all(|axis| {
            !self.span[axis]
                || (SPAN_IMAGES as usize..self.size[axis] - SPAN_IMAGES as usize)
                    .contains(&ab[axis])
        })
    }

    /// Copies the period's nodes onto their images along the spanned axes.
    fn refresh_images(&mut self) {
        self.work.flags_current = false;
        let [w, h] = self.size;
        let images = SPAN_IMAGES as usize;
        for axis in 0..2 {
            if !self.span[axis] {
                continue;
            }
            let period = self.size[axis] - 2 * images;
            for k in 0..w * h {
                let ab = [k % w, k / w];
                let v = ab[axis];
                let source = if v < images {
                    v + period
                } else if v >= images + period {
                    v - period
                } else {
                    continue;
                };
                let src = if axis == 0 {
                    ab[1] * w + source
                } else {
                    source * w + ab[0]
                };
                self.d[0][k] = self.d[0][src];
                self.d[1][k] = self.d[1][src];
                self.phi[k] = self.phi[src];
                self.layer[k] = self.layer[src];
            }
        }
    }

    fn position(&self, k: usize) -> [f64; 2] {
        let (a, b) = (k % self.size[0], k / self.size[0]);
        [
            (self.origin[0] + a as isize) as f64 + 0.5,
            (self.origin[1] + b as isize) as f64 + 0.5,
        ]
    }

    fn ring_size(&self) -> [usize; 2] {
        [
            self.size[0] + 2 * RING as usize,
            self.size[1] + 2 * RING as usize,
        ]
    }

    fn ring_nodes(&self) -> usize {
        let s = self.ring_size();
        s[0] * s[1]
    }

    fn remember_velocity(&mut self, domain: &Domain, u: [&[f64]; 2]) {
        let rs = self.ring_size();
        for k in 0..rs[0] * rs[1] {
            let (i, j) = (
                self.origin[0] - RING + (k % rs[0]) as isize,
                self.origin[1] - RING + (k / rs[0]) as isize,
            );
            if let Some((gi, gj)) = domain.node(i, j) {
                for c in 0..2 {
                    self.previous_u[c][k] = u[c][domain.shape.idx(gi, gj)];
                }
            }
        }
    }

    /// Layers from φ and the band's d; checks that the outer layer carries no stress.
    fn extrapolate(&mut self) -> Result<()> {
        self.work.flags_current = false;
        for (p, l) in self.phi.iter_mut().zip(&self.layer) {
            if *l == NO_LAYER {
                *p = f64::INFINITY;
            }
        }
        let [dx, dy] = &mut self.d;
        let (dx, dy) = (dx.as_mut_slice(), dy.as_mut_slice());
        let (phi, layer, band) = (&self.phi, &mut self.layer, &mut self.work.band);
        timed(Phase::Band, || band::extrapolate(phi, [dx, dy], layer, (self.size[0], self.size[1]), self.layers, band)).map_err(|e| {
            let (i, j) = (self.origin[0] + e.node.0 as isize, self.origin[1] + e.node.1 as isize);
            solid_error(
                self.index,
                format!("band node ({i}, {j}) of layer {} cannot be fitted ({} donors): the body is too thin here", e.layer, e.donors),
            )
        })?;
        for k in 0..self.phi.len() {
            match self.layer[k] {
                NO_LAYER => {
                    self.phi[k] = f64::INFINITY;
                    self.d[0][k] = 0.0;
                    self.d[1][k] = 0.0;
                }
                // Beyond the second layer the distance below replaces φ₀(ξ) entirely.
                l if l > 2 => self.phi[k] = f64::from(l),
                _ => {}
            }
        }
        timed(Phase::BandDistance, || {
            // The first layer's distance comes from the slope of φ₀(ξ) over layers 0–2.
            self.relabel_first_layers();
            super::reinit::band_distance(
                &mut self.phi,
                &self.layer,
                (self.size[0], self.size[1]),
                &self.work.band.fronts,
            );
            self.refresh_images();
        });
        let outer = self.work.band.fronts.last().map_or(&[][..], Vec::as_slice);
        for &k in outer {
            match self.layer[k] {
                NO_LAYER | 0 => {}
                l => {
                    let x = self.position(k);
                    if l == self.layers && smoothed_heaviside(self.phi[k], self.blur) > 0.0 {
                        return Err(solid_error(
                            self.index,
                            format!(
                                "band node ({:.0}, {:.0}) of the outer layer {l} has φ = {:.3}, inside the interface: \
                                 the body is stretched too strongly for the band (widen it: band_layers)",
                                x[0] - 0.5,
                                x[1] - 0.5,
                                self.phi[k]
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Steps 1–4: the filtered mid-step velocity, Heun + ENO2 advection of d wherever
    /// the rest of the step reads it (the solid and the band's first layer), relabelling,
    /// the band; then the window follows the body.
    pub fn advect(&mut self, domain: &Domain, u: [&[f64]; 2], team: &Team) -> Result<()> {
        self.gather_velocity(domain, u, team);
        self.move_body(domain, team)
    }

    /// The part of step 1 that reads the lattice, the only part of the motion that
    /// does: the fluid's u on the window and its ring, as 1.5 u^(n−1) − 0.5 u^(n−2).
    pub fn gather_velocity(&mut self, domain: &Domain, u: [&[f64]; 2], team: &Team) {
        timed(Phase::AdvectionVelocity, || {
            self.advection_velocity(domain, u, team)
        });
    }

    /// Steps 1–4 after [`WindowedBody::gather_velocity`]: ū mirrored at walls and
    /// filtered, then the motion; they read and write the window's state only, so an
    /// overlapped step runs them while any row of the grid is updated (on `sheet`,
    /// sharing the filter's pass with the helper had gained nothing over the leader's
    /// doing it alone: 11.3 against 11.2 µs a step for the whole advection velocity).
    pub fn move_body(&mut self, domain: &Domain, team: &Team) -> Result<()> {
        timed(Phase::AdvectionVelocity, || {
            self.filter_velocity(domain, team)
        });
        let [w, h] = self.size;
        let n = w * h;
        let work = &mut self.work;
        for v in work.r1.iter_mut().chain(&mut work.star) {
            v.resize(n, 0.0);
        }
        work.usable.resize(n, 0);
        let ubar = [work.ubar[0].as_slice(), work.ubar[1].as_slice()];
        if !work.flags_current {
            timed(Phase::Flags, || {
                stencil_flags(&self.layer, (w, h), &mut work.flags)
            });
            work.flags_current = true;
        }
        row_spans(&self.layer, w, &mut work.spans);
        let (layer, flags, spans) = (&self.layer, &work.flags, &work.spans);
        fn view<'a>(
            (w, h): (usize, usize),
            d: &'a [Vec<f64>; 2],
            layer: &'a [u8],
            flags: &'a [u8],
        ) -> View<'a> {
            View {
                w,
                h,
                d: [&d[0], &d[1]],
                layer,
                flags,
            }
        }
        {
            let [r1x, r1y] = &mut work.r1;
            let [sx, sy] = &mut work.star;
            let view = view((w, h), &self.d, layer, flags);
            let usable = &mut work.usable;
            timed(Phase::FirstStage, || {
                first_stage(
                    team,
                    view,
                    spans,
                    ubar,
                    [r1x, r1y],
                    [sx, sy],
                    usable,
                    LAST_PREDICTED_LAYER,
                )
            });
        }
        let r1 = [work.r1[0].as_slice(), work.r1[1].as_slice()];
        let level = LevelSet {
            origin: self.origin,
            pinned: self.pinned,
            distance: &self.distance,
        };
        let [dx, dy] = &mut self.d;
        let phi = &mut self.phi;
        let view = view((w, h), &work.star, layer, flags);
        timed(Phase::SecondStage, || {
            second_stage(
                team,
                view,
                spans,
                ubar,
                r1,
                [dx, dy, phi],
                &work.usable,
                |a, b, d| level.at(a, b, d),
                LAST_ADVECTED_LAYER,
            )
        });
        self.refresh_images();
        self.extrapolate()?;
        timed(Phase::Follow, || self.follow(domain));
        Ok(())
    }

    /// φ = φ₀(x − d) at the band's first two layers, from their lists: a few hundred
    /// nodes, not worth a pass over the window or the team.
    fn relabel_first_layers(&mut self) {
        let w = self.size[0];
        let level = LevelSet {
            origin: self.origin,
            pinned: self.pinned,
            distance: &self.distance,
        };
        for front in self.work.band.fronts.iter().take(2) {
            for &k in front {
                self.phi[k] = level.at(k % w, k / w, [self.d[0][k], self.d[1][k]]);
            }
        }
    }

    /// ū = 1.5 u^(n−1) − 0.5 u^(n−2) on the window and its ring, into `work.ring`: NaN
    /// beyond walls, for [`WindowedBody::filter_velocity`] to mirror.
    fn advection_velocity(&mut self, domain: &Domain, u: [&[f64]; 2], team: &Team) {
        let rs = self.ring_size();
        let mut ub = std::mem::take(&mut self.work.ring);
        let mut columns = std::mem::take(&mut self.work.columns);
        domain.columns(self.origin[0] - RING, rs[0], &mut columns);
        // Nodes beyond a wall start as NaN, for the mirror to fill; a ring inside
        // the domain is written whole by the gather, and its last values can stay.
        let inside = columns.iter().all(Option::is_some)
            && domain.node(0, self.origin[1] - RING).is_some()
            && domain
                .node(0, self.origin[1] - RING + rs[1] as isize - 1)
                .is_some();
        for c in 0..2 {
            if !inside {
                ub[c].clear();
            }
            ub[c].resize(rs[0] * rs[1], f64::NAN);
        }
        // The ring's columns as runs of consecutive grid columns (one, or two where the
        // window wraps around a periodic side): (first ring column, its grid column,
        // length), so that each run is one slice operation per row.
        let mut runs: Vec<(usize, usize, usize)> = Vec::new();
        for (a, gi) in columns.iter().enumerate() {
            let Some(gi) = *gi else { continue };
            match runs.last_mut() {
                Some((a0, g0, len)) if *a0 + *len == a && *g0 + *len == gi as usize => *len += 1,
                _ => runs.push((a, gi as usize, 1)),
            }
        }
        {
            let [u0, u1] = &mut ub;
            let [p0, p1] = &mut self.previous_u;
            let origin = self.origin;
            let runs = &runs;
            for_rows(
                team,
                rs[0],
                rs[1],
                [u0, u1, p0, p1],
                |rows, [u0, u1, p0, p1]| {
                    for b in rows.clone() {
                        let Some((_, gj)) = domain.node(0, origin[1] - RING + b as isize) else {
                            continue;
                        };
                        let local = (b - rows.start) * rs[0];
                        for &(a0, gi0, len) in runs {
                            let (k, g) = (local + a0, domain.shape.idx(gi0 as isize, gj));
                            for (c, (ub, previous)) in [(&mut *u0, &mut *p0), (&mut *u1, &mut *p1)]
                                .into_iter()
                                .enumerate()
                            {
                                for ((ub, previous), &now) in ub[k..k + len]
                                    .iter_mut()
                                    .zip(&mut previous[k..k + len])
                                    .zip(&u[c][g..g + len])
                                {
                                    let before = if previous.is_nan() { now } else { *previous };
                                    *ub = 1.5 * now - 0.5 * before;
                                    *previous = now;
                                }
                            }
                        }
                    }
                },
            );
        }
        self.work.ring = ub;
        self.work.columns = columns;
    }

    /// The ring of [`WindowedBody::advection_velocity`] mirrored at walls and filtered,
    /// into `work.ubar` on the window's nodes.
    fn filter_velocity(&mut self, domain: &Domain, team: &Team) {
        let rs = self.ring_size();
        let mut ub = std::mem::take(&mut self.work.ring);
        let unwrapped = |k: usize| {
            (
                self.origin[0] - RING + (k % rs[0]) as isize,
                self.origin[1] - RING + (k / rs[0]) as isize,
            )
        };
        // Walls: u_ghost = 2 u_w − u_mirror, along x first, then along y.
        for axis in 0..2 {
            if domain.periodic(axis) {
                continue;
            }
            let n = domain.extent(axis);
            let first = self.origin[axis] - RING;
            if first >= 0 && first + rs[axis] as isize <= n {
                continue;
            }
            let b = domain.boundaries;
            let (low, high) = if axis == 0 {
                (b.left, b.right)
            } else {
                (b.bottom, b.top)
            };
            for k in 0..rs[0] * rs[1] {
                let (i, j) = unwrapped(k);
                let v = if axis == 0 { i } else { j };
                let (mirror, side) = if v < 0 {
                    (-1 - v, low)
                } else if v >= n {
                    (2 * n - 1 - v, high)
                } else {
                    continue;
                };
                let (mi, mj) = if axis == 0 { (mirror, j) } else { (i, mirror) };
                let (ma, mb) = (mi - (self.origin[0] - RING), mj - (self.origin[1] - RING));
                if ma < 0 || mb < 0 || ma >= rs[0] as isize || mb >= rs[1] as isize {
                    continue;
                }
                let m = mb as usize * rs[0] + ma as usize;
                for c in 0..2 {
                    let tangential = if axis == 0 { 1 } else { 0 };
                    let uw = match side {
                        Side::MovingWall { speed } if c == tangential => speed,
                        _ => 0.0,
                    };
                    ub[c][k] = 2.0 * uw - ub[c][m];
                }
            }
        }
        let [w, h] = self.size;
        let r = RING as usize;
        let work = &mut self.work;
        let [out_x, out_y] = &mut work.ubar;
        out_x.resize(w * h, 0.0);
        out_y.resize(w * h, 0.0);
        if !self.filter {
            for (c, out) in [out_x, out_y].into_iter().enumerate() {
                for b in 0..h {
                    out[b * w..(b + 1) * w]
                        .copy_from_slice(&ub[c][(b + r) * rs[0] + r..(b + r) * rs[0] + r + w]);
                }
            }
        } else {
            // Per member, the x pass on its rows' ring rows (its rows and the 2 × RING
            // beyond, which the neighbouring member also passes), then the y pass: one
            // pass of the team, and each member's rows stay in its own cache.
            let ub = &ub;
            for_rows(team, w, h, [out_x, out_y], |rows, parts| {
                let ring_rows = rows.start..rows.end + 2 * r;
                with_scratch(ring_rows.len() * w, |tmp| {
                    for (c, part) in parts.into_iter().enumerate() {
                        // Five shifted slices of one length, so that both passes vectorise.
                        let filter = |into: &mut [f64], q: [&[f64]; 5]| {
                            let n = into.len();
                            let [q0, q1, q2, q3, q4] = q.map(|q| &q[..n]);
                            for a in 0..n {
                                into[a] = FILTER[0] * q0[a]
                                    + FILTER[1] * q1[a]
                                    + FILTER[2] * q2[a]
                                    + FILTER[3] * q3[a]
                                    + FILTER[4] * q4[a];
                            }
                        };
                        for (t_row, b) in tmp.chunks_exact_mut(w).zip(ring_rows.clone()) {
                            let row = &ub[c][b * rs[0]..(b + 1) * rs[0]];
                            filter(t_row, std::array::from_fn(|o| &row[o..o + w]));
                        }
                        for b in rows.clone() {
                            let local = b - rows.start;
                            filter(
                                &mut part[local * w..(local + 1) * w],
                                std::array::from_fn(|o| &tmp[(local + o) * w..(local + o + 1) * w]),
                            );
                        }
                    }
                });
            });
        }
        work.ring = ub;
    }

    /// Moves (and if needed grows) the window when the band nears its edge: centred on
    /// the band's box, at least [`MARGIN`] nodes beyond it; clipped at walls.
    fn follow(&mut self, domain: &Domain) {
        let [w, h] = self.size;
        let (mut lo, mut hi) = ([isize::MAX; 2], [isize::MIN; 2]);
        for (b, row) in self.layer.chunks_exact(w).take(h).enumerate() {
            let first = row.iter().position(|&l| l != NO_LAYER);
            let last = row.iter().rposition(|&l| l != NO_LAYER);
            if let (Some(first), Some(last)) = (first, last) {
                lo = [lo[0].min(first as isize), lo[1].min(b as isize)];
                hi = [hi[0].max(last as isize), hi[1].max(b as isize)];
            }
        }
        let (mut origin, mut size) = (self.origin, self.size);
        let mut moved = false;
        for axis in 0..2 {
            if self.span[axis] {
                continue;
            }
            let extent = self.size[axis] as isize;
            let n = domain.extent(axis);
            let wall_low = !domain.periodic(axis) && self.origin[axis] == 0;
            let wall_high = !domain.periodic(axis) && self.origin[axis] + extent == n;
            if (lo[axis] >= SHIFT_WITHIN || wall_low)
                && (hi[axis] <= extent - 1 - SHIFT_WITHIN || wall_high)
            {
                continue;
            }
            let (first, last) = (
                self.origin[axis] + lo[axis] - MARGIN,
                self.origin[axis] + hi[axis] + 1 + MARGIN,
            );
            let new_extent = extent.max(last - first);
            let mut start = (first + last) / 2 - new_extent / 2;
            let mut stop = start + new_extent;
            if !domain.periodic(axis) {
                start = start.max(0);
                stop = stop.min(n);
            }
            origin[axis] = start;
            size[axis] = (stop - start) as usize;
            moved = true;
        }
        if moved {
            self.reframe(origin, size);
            self.find_walls(domain);
        }
    }

    fn find_walls(&mut self, domain: &Domain) {
        for axis in 0..2 {
            let walled = !domain.periodic(axis);
            let end = self.origin[axis] + self.size[axis] as isize;
            self.at_wall[2 * axis] = walled && self.origin[axis] == 0;
            self.at_wall[2 * axis + 1] = walled && end == domain.extent(axis);
        }
    }

    /// Re-creates the window at `origin` with `size`, keeping what overlaps.
    fn reframe(&mut self, origin: [isize; 2], size: [usize; 2]) {
        self.work.flags_current = false;
        let nodes = size[0] * size[1];
        let mut d = [vec![0.0; nodes], vec![0.0; nodes]];
        let mut phi = vec![f64::INFINITY; nodes];
        let mut layer = vec![NO_LAYER; nodes];
        let old = |i: isize, j: isize| {
            let (a, b) = (i - self.origin[0], j - self.origin[1]);
            (a >= 0 && b >= 0 && (a as usize) < self.size[0] && (b as usize) < self.size[1])
                .then(|| b as usize * self.size[0] + a as usize)
        };
        for k in 0..nodes {
            let (i, j) = (
                origin[0] + (k % size[0]) as isize,
                origin[1] + (k / size[0]) as isize,
            );
            if let Some(o) = old(i, j) {
                d[0][k] = self.d[0][o];
                d[1][k] = self.d[1][o];
                phi[k] = self.phi[o];
                layer[k] = self.layer[o];
            }
        }
        let ring = [size[0] + 2 * RING as usize, size[1] + 2 * RING as usize];
        let old_ring = self.ring_size();
        let mut previous = [
            vec![f64::NAN; ring[0] * ring[1]],
            vec![f64::NAN; ring[0] * ring[1]],
        ];
        for k in 0..ring[0] * ring[1] {
            let (i, j) = (
                origin[0] - RING + (k % ring[0]) as isize,
                origin[1] - RING + (k / ring[0]) as isize,
            );
            let (a, b) = (i - (self.origin[0] - RING), j - (self.origin[1] - RING));
            if a >= 0 && b >= 0 && (a as usize) < old_ring[0] && (b as usize) < old_ring[1] {
                let o = b as usize * old_ring[0] + a as usize;
                previous[0][k] = self.previous_u[0][o];
                previous[1][k] = self.previous_u[1][o];
            }
        }
        self.origin = origin;
        self.size = size;
        self.d = d;
        self.phi = phi;
        self.layer = layer;
        self.previous_u = previous;
    }

    /// Steps 5–6: the H-weighted stress at every face whose stencil nodes all have d,
    /// its divergence added to `f`, and the driving force `driving` removed where the
    /// body is (weighted by the node's H).
    /// `rho` is the density of the last step, `time` the step the force is for (the
    /// anchor's θ is evaluated there); the runs of grid nodes written are appended to
    /// `forced`.
    pub fn add_force(
        &mut self,
        domain: &Domain,
        f: [&mut [f64]; 2],
        (driving, rho, time): ([f64; 2], &[f64], f64),
        team: &Team,
        forced: &mut crate::simulation::Runs,
    ) -> Result<()> {
        self.window_force(domain, (driving, Some(rho), time), team, None)?;
        self.scatter(domain, f, forced);
        Ok(())
    }

    /// [`WindowedBody::add_force`] up to the force on the window's own nodes, which
    /// [`WindowedBody::scatter`] then adds to the grid: this part reads no lattice field
    /// but ρ, and that only for an anchored body (which must then be given `rho`).
    /// `sink`, if given, receives each of the window's own rows as soon as its force is
    /// final, in whatever order the team finishes them (those beyond the grid's rows
    /// not at all).
    pub fn window_force(
        &mut self,
        domain: &Domain,
        (driving, rho, time): ([f64; 2], Option<&[f64]>, f64),
        team: &Team,
        sink: Option<RowSink>,
    ) -> Result<()> {
        let [w, h] = self.size;
        let mut work = std::mem::take(&mut self.work);
        if !work.flags_current {
            timed(Phase::Flags, || {
                stencil_flags(&self.layer, (w, h), &mut work.flags)
            });
            work.flags_current = true;
        }
        row_spans(&self.layer, w, &mut work.spans);
        let this = &*self;
        let anchor = self.anchor.map(|a| (a, a.angle(time).sin_cos()));
        // Driving force removed where the body is, the anchor's pull: per node.
        let extra = |k: usize| {
            let mut e = [0.0; 2];
            if this.layer[k] == NO_LAYER {
                return e;
            }
            if driving != [0.0; 2] {
                // Most nodes are deep inside, where H is 1: no polynomial for them.
                let phi = this.phi[k];
                let weight = if phi <= -this.blur {
                    1.0
                } else {
                    smoothed_heaviside(phi, this.blur)
                };
                e[0] -= driving[0] * weight;
                e[1] -= driving[1] * weight;
            }
            if let Some((anchor, (s, c))) = anchor {
                let x = this.position(k);
                let xi = [x[0] - this.d[0][k], x[1] - this.d[1][k]];
                let rel = [xi[0] - anchor.center[0], xi[1] - anchor.center[1]];
                let pull = smoothed_heaviside(
                    (rel[0] * rel[0] + rel[1] * rel[1]).sqrt() - anchor.radius,
                    this.blur,
                );
                let (a, b) = ((k % w) as isize, (k / w) as isize);
                if pull > 0.0
                    && let Some((gi, gj)) = domain.node(this.origin[0] + a, this.origin[1] + b)
                {
                    let target = [
                        anchor.center[0] + c * rel[0] - s * rel[1],
                        anchor.center[1] + s * rel[0] + c * rel[1],
                    ];
                    let rho = rho.expect("an anchored body is given the density")
                        [domain.shape.idx(gi, gj)];
                    let k_rho = super::ANCHOR_STIFFNESS * rho * pull;
                    e[0] += k_rho * (target[0] - x[0]);
                    e[1] += k_rho * (target[1] - x[1]);
                }
            }
            e
        };
        for v in work.force.iter_mut() {
            v.resize(w * h, 0.0);
        }
        self.plan_scatter(domain, &mut work);
        let Work {
            force: [wx, wy],
            scatter: plan,
            flags,
            spans,
            ..
        } = &mut work;
        let finished = |b: usize, row: [&[f64]; 2]| {
            if let (Some(sink), Some(Some(r))) = (sink, plan.rows.get(b)) {
                sink(r.grid_row, &plan.runs[r.runs.clone()], row);
            }
        };
        // The faces and their divergence in one pass (the phase timers count it as the
        // face stress's).
        let view = self.face_view(flags);
        let inputs = self.face_inputs(spans);
        let result = timed(Phase::FaceStress, || {
            face_force(team, view, &inputs, extra, [wx, wy], &finished)
        })
        .map_err(|node| self.face_error(node));
        self.work = work;
        result
    }

    /// The window's own rows (without a spanned axis's images) and their runs of span
    /// nodes on the grid (one, or two where the window wraps around a periodic side).
    fn plan_scatter(&self, domain: &Domain, work: &mut Work) {
        let w = self.size[0];
        let owned = |axis: usize| {
            if self.span[axis] {
                SPAN_IMAGES as usize..self.size[axis] - SPAN_IMAGES as usize
            } else {
                0..self.size[axis]
            }
        };
        domain.columns(self.origin[0], w, &mut work.columns);
        let ScatterPlan { rows, runs } = &mut work.scatter;
        rows.clear();
        rows.resize(self.size[1], None);
        runs.clear();
        // A row none of whose nodes or their 4-neighbours lies within the blur has a
        // force of +0 everywhere (no face with H > 0, no H at a node): it adds nothing,
        // and stays off the grid rows the step waits for (`grid_rows`). But for an
        // anchor's pull, which reaches any node with d whose ξ lies near the pivot,
        // wherever the pivot is.
        let h = self.size[1];
        let anchored = self.anchor.is_some();
        let blurred: Vec<bool> = (0..h)
            .map(|b| anchored || self.within_blur(b, 0.0))
            .collect();
        let forced = |b: usize| blurred[b.saturating_sub(1)..(b + 2).min(h)].contains(&true);
        for b in owned(1) {
            let Some((_, gj)) = domain.node(0, self.origin[1] + b as isize) else {
                continue;
            };
            let (columns, span) = (owned(0), &work.spans[b]);
            let span = if forced(b) { span.clone() } else { 0..0 };
            let span = &span;
            let first = runs.len();
            // Beyond its span a row's force is 0: the driving force stays as it is.
            let mut a = columns.start.max(span.start);
            let end = columns.end.min(span.end);
            while a < end {
                let Some(gi) = work.columns[a] else {
                    a += 1;
                    continue;
                };
                let mut len = 1;
                while a + len < end && work.columns[a + len] == Some(gi + len as isize) {
                    len += 1;
                }
                runs.push((a, gi as usize, len));
                a += len;
            }
            rows[b] = Some(ScatterRow {
                grid_row: gj as usize,
                runs: first..runs.len(),
                spanned: !span.is_empty(),
            });
        }
    }

    /// The runs of grid nodes [`WindowedBody::scatter`] writes, appended to `forced` in
    /// its order, without writing them (a [`RowSink`] did); each row checked against
    /// `allowed` as there.
    pub fn forced_nodes(
        &self,
        domain: &Domain,
        forced: &mut crate::simulation::Runs,
        allowed: &[bool],
    ) -> Result<()> {
        self.check_rows(allowed)?;
        self.for_each_run(domain, |_, g, len| forced.push((g, len)));
        Ok(())
    }

    /// Refuses a plan that writes a grid row not `allowed`: an overlapped step updated
    /// such a row with the force of before, so the body moved further in one step than
    /// [`WindowedBody::grid_rows`] allows for.
    fn check_rows(&self, allowed: &[bool]) -> Result<()> {
        let mut rows = self.work.scatter.rows.iter().flatten();
        match rows.find(|row| row.spanned && !allowed[row.grid_row]) {
            None => Ok(()),
            Some(row) => Err(solid_error(
                self.index,
                format!(
                    "its force reaches grid row {}, beyond the rows it could reach at the \
                     start of the step (those within {} rows of its blur zone): it moved \
                     more than a node in one step; lower the flow's or the body's speed \
                     (a lattice speed above 1 is not a flow the lattice Boltzmann step \
                     represents)",
                    row.grid_row,
                    1 + MOTION_ROWS
                ),
            )),
        }
    }

    /// `f(window node, grid node, length)` for each run of the plan, in row order.
    fn for_each_run(&self, domain: &Domain, mut f: impl FnMut(usize, usize, usize)) {
        let w = self.size[0];
        let plan = &self.work.scatter;
        for (b, row) in plan.rows.iter().enumerate() {
            let Some(row) = row else { continue };
            for &(a, gi, len) in &plan.runs[row.runs.clone()] {
                f(
                    b * w + a,
                    domain.shape.idx(gi as isize, row.grid_row as isize),
                    len,
                );
            }
        }
    }

    /// Adds the force of [`WindowedBody::window_force`] to the grid's `f` at the nodes
    /// of the window's row spans, appending their runs to `forced`.
    pub fn scatter(
        &mut self,
        domain: &Domain,
        f: [&mut [f64]; 2],
        forced: &mut crate::simulation::Runs,
    ) {
        let [fx, fy] = f;
        timed(Phase::Scatter, || {
            let force = &self.work.force;
            self.for_each_run(domain, |k, g, len| {
                for (f, add) in [&mut *fx, &mut *fy].into_iter().zip(force) {
                    for (f, &v) in f[g..g + len].iter_mut().zip(&add[k..k + len]) {
                        *f += v;
                    }
                }
                forced.push((g, len));
            });
        });
    }

    /// Marks in `rows` (one per grid row) the rows the force of the coming step may
    /// reach. A node's force comes from its own H and its four faces', so it is 0 unless
    /// the node or a 4-neighbour lies within the blur ([`WindowedBody::within_blur`]);
    /// a step's motion (less than a node, SPEC §5) moves φ by less than a node where it
    /// is a distance, as it is outside the body. So the rows next to those with a node
    /// of φ < w + 1 now, widened by [`MOTION_ROWS`]; the band's outer layers and the
    /// margin beyond keep the driving force, and go with the fluid away from the body.
    pub fn grid_rows(&self, domain: &Domain, rows: &mut [bool]) {
        let h = self.size[1];
        let near = |b: usize| self.within_blur(b, 1.0);
        let (Some(first), Some(last)) = ((0..h).find(|&b| near(b)), (0..h).rfind(|&b| near(b)))
        else {
            return;
        };
        let reach = 1 + MOTION_ROWS;
        let (first, last) = (first as isize - reach, last as isize + reach);
        for b in first.max(0)..=last.min(h as isize - 1) {
            if let Some((_, gj)) = domain.node(0, self.origin[1] + b) {
                rows[gj as usize] = true;
            }
        }
    }

    /// Whether row `b` has a node with d whose φ lies below the blur's half width plus
    /// `beyond` (or is NaN, which the face pass also takes as within).
    fn within_blur(&self, b: usize, beyond: f64) -> bool {
        let w = self.size[0];
        let level = self.blur + beyond;
        self.phi[b * w..(b + 1) * w]
            .iter()
            .zip(&self.layer[b * w..(b + 1) * w])
            .any(|(&p, &l)| l != NO_LAYER && (p < level || p.is_nan()))
    }

    /// Whether the body has an anchor (whose pull reads the fluid's density).
    pub fn is_anchored(&self) -> bool {
        self.anchor.is_some()
    }

    /// The largest |Hσ| component over the faces.
    pub fn max_stress(&self) -> Result<f64> {
        let (mut sx, mut sy) = (Default::default(), Default::default());
        let mut flags = Vec::new();
        stencil_flags(&self.layer, (self.size[0], self.size[1]), &mut flags);
        let mut spans = Vec::new();
        row_spans(&self.layer, self.size[0], &mut spans);
        self.face_stress(&Team::new(1), &mut sx, &mut sy, &flags, &spans)?;
        Ok(sx
            .iter()
            .chain(&sy)
            .flatten()
            .fold(0.0, |m: f64, v| m.max(v.abs())))
    }

    /// Hσ at the x-faces (a − ½, b) and y-faces (a, b − ½), stored at (a, b): at every
    /// face whose stencil nodes all have d; an error where a face with H > 0 lacks one.
    fn face_stress(
        &self,
        team: &Team,
        sx: &mut [Vec<f64>; 3],
        sy: &mut [Vec<f64>; 3],
        flags: &[u8],
        spans: &[std::ops::Range<usize>],
    ) -> Result<()> {
        let [w, h] = self.size;
        for v in sx.iter_mut().chain(sy.iter_mut()) {
            v.resize(w * h, 0.0);
        }
        let inputs = self.face_inputs(spans);
        let [x0, x1, x2] = sx;
        let [y0, y1, y2] = sy;
        face_stress(
            team,
            self.face_view(flags),
            &inputs,
            [x0, x1, x2],
            [y0, y1, y2],
        )
        .map_err(|node| self.face_error(node))
    }

    /// The window's d, layers and `flags` as the face pass reads them.
    fn face_view<'a>(&'a self, flags: &'a [u8]) -> View<'a> {
        View {
            w: self.size[0],
            h: self.size[1],
            d: [&self.d[0], &self.d[1]],
            layer: &self.layer,
            flags,
        }
    }

    /// What the face pass needs besides the window's d, with the rows' `spans`.
    fn face_inputs<'a>(&'a self, spans: &'a [std::ops::Range<usize>]) -> FaceInputs<'a> {
        let images = SPAN_IMAGES as usize;
        FaceInputs {
            phi: &self.phi,
            blur: self.blur,
            material: self.material,
            walls: self.at_wall,
            spans,
            // The force of the body's own nodes needs faces up to one past the period;
            // images farther out would only repeat them.
            kept: std::array::from_fn(|axis| {
                if self.span[axis] {
                    images..self.size[axis] - images + 1
                } else {
                    0..self.size[axis]
                }
            }),
        }
    }

    /// The error for window node `(a, b)`, whose face carries stress but whose stencil
    /// leaves the band.
    fn face_error(&self, (a, b): (isize, isize)) -> Error {
        let (i, j) = (self.origin[0] + a, self.origin[1] + b);
        solid_error(
            self.index,
            format!(
                "the face at node ({i}, {j}) carries stress but its stencil leaves the band: widen it (band_layers)"
            ),
        )
    }

    /// Replaces the anchor.
    pub fn set_anchor(&mut self, anchor: Option<super::Anchor>) {
        self.anchor = anchor;
    }

    /// The state a checkpoint needs: the window's place and size, d, φ, the layers and
    /// the previous step's velocity over the window and its ring.
    pub fn save(&self, e: &mut crate::checkpoint::Encoder) {
        for axis in 0..2 {
            e.isize(self.origin[axis]);
            e.usize(self.size[axis]);
        }
        e.f64s(&self.d[0]);
        e.f64s(&self.d[1]);
        e.f64s(&self.phi);
        e.bytes(&self.layer);
        e.f64s(&self.previous_u[0]);
        e.f64s(&self.previous_u[1]);
    }

    /// Reads what [`WindowedBody::save`] wrote.
    pub fn load(&mut self, domain: &Domain, d: &mut crate::checkpoint::Decoder) -> Result<()> {
        let mut origin = [0; 2];
        let mut size = [0; 2];
        for axis in 0..2 {
            origin[axis] = d.isize("a window's origin")?;
            size[axis] = d.usize("a window's size")?;
            let n = domain.extent(axis);
            let fits = if self.span[axis] {
                origin[axis] == -SPAN_IMAGES && size[axis] as isize == n + 2 * SPAN_IMAGES
            } else if domain.periodic(axis) {
                size[axis] as isize <= n
            } else {
                origin[axis] >= 0 && origin[axis] + size[axis] as isize <= n
            };
            if !fits || size[axis] == 0 {
                return Err(Error::Checkpoint(format!(
                    "body {}'s window (origin {}, size {}) along axis {axis} does not fit this domain",
                    self.index, origin[axis], size[axis]
                )));
            }
        }
        let nodes = size[0] * size[1];
        let ring = (size[0] + 2 * RING as usize) * (size[1] + 2 * RING as usize);
        let dx = d.f64s("a body's displacement", Some(nodes))?;
        let dy = d.f64s("a body's displacement", Some(nodes))?;
        let phi = d.f64s("a body's level set", Some(nodes))?;
        let layer = d.bytes("a body's layers", Some(nodes))?;
        let ux = d.f64s("a body's previous velocity", Some(ring))?;
        let uy = d.f64s("a body's previous velocity", Some(ring))?;
        self.origin = origin;
        self.size = size;
        self.d = [dx, dy];
        self.phi = phi;
        self.layer = layer;
        self.work.flags_current = false;
        self.previous_u = [ux, uy];
        self.find_walls(domain);
        Ok(())
    }

    /// d and φ of the nodes that have d, written at their grid nodes (`j * nx + i`).
    pub fn write_fields(&self, domain: &Domain, d: [&mut [f64]; 2], phi: &mut [f64]) {
        let [dx, dy] = d;
        for k in (0..self.layer.len()).filter(|&k| self.layer[k] != NO_LAYER && self.owned(k)) {
            let (a, b) = ((k % self.size[0]) as isize, (k / self.size[0]) as isize);
            if let Some((i, j)) = domain.node(self.origin[0] + a, self.origin[1] + b) {
                let g = j as usize * domain.shape.nx + i as usize;
                dx[g] = self.d[0][k];
                dy[g] = self.d[1][k];
                phi[g] = self.phi[k];
            }
        }
    }

    /// The lattice indices of the grid nodes inside the body (φ < 0), appended to `out`.
    pub fn solid_grid_nodes(&self, domain: &Domain, out: &mut Vec<usize>) {
        let w = self.size[0];
        for k in (0..self.layer.len()).filter(|&k| self.layer[k] == 0 && self.owned(k)) {
            let (a, b) = ((k % w) as isize, (k / w) as isize);
            if let Some((i, j)) = domain.node(self.origin[0] + a, self.origin[1] + b) {
                out.push(domain.shape.idx(i, j));
            }
        }
    }

    /// The unwrapped positions of the nodes inside the body (φ < 0).
    pub fn solid_positions(&self) -> Vec<[f64; 2]> {
        (0..self.layer.len())
            .filter(|&k| self.layer[k] == 0 && self.owned(k))
            .map(|k| self.position(k))
            .collect()
    }

    /// Σ H det(∇ξ) over the nodes whose centred stencil has d: the body's reference
    /// area, if the level set and the map agree (∫ det ∇ξ dA over the body is the area
    /// it came from, whatever the deformation).
    pub fn reference_area(&self) -> f64 {
        let [w, h] = self.size;
        let has = |a: usize, b: usize| self.layer[b * w + a] != NO_LAYER;
        let mut total = 0.0;
        for b in 1..h.saturating_sub(1) {
            for a in 1..w.saturating_sub(1) {
                let k = b * w + a;
                let weight = smoothed_heaviside(self.phi[k], self.blur);
                if weight == 0.0
                    || !self.owned(k)
                    || !(has(a - 1, b) && has(a + 1, b) && has(a, b - 1) && has(a, b + 1))
                {
                    continue;
                }
                total += weight * self.map_determinant(k);
            }
        }
        total
    }

    /// det ∇ξ = det(I − ∇d) at node `k` by centred differences (its four neighbours must
    /// have d): 1/J.
    fn map_determinant(&self, k: usize) -> f64 {
        let w = self.size[0];
        let grad = |c: usize| {
            [
                0.5 * (self.d[c][k + 1] - self.d[c][k - 1]),
                0.5 * (self.d[c][k + w] - self.d[c][k - w]),
            ]
        };
        let (gx, gy) = (grad(0), grad(1));
        (1.0 - gx[0]) * (1.0 - gy[1]) - gx[1] * gy[0]
    }

    /// The solid node (grid i, j) with the smallest det ∇ξ = 1/J, and that value, over
    /// the nodes whose centred stencil has d; `None` if there is none.
    pub fn smallest_det(&self, domain: &Domain) -> Option<((usize, usize), f64)> {
        let [w, h] = self.size;
        let has = |k: usize| self.layer[k] != NO_LAYER;
        let mut best: Option<(usize, f64)> = None;
        for b in 1..h.saturating_sub(1) {
            for a in 1..w.saturating_sub(1) {
                let k = b * w + a;
                if self.layer[k] != 0
                    || !self.owned(k)
                    || !(has(k - 1) && has(k + 1) && has(k - w) && has(k + w))
                {
                    continue;
                }
                let det = self.map_determinant(k);
                if best.is_none_or(|(_, v)| det < v || det.is_nan()) {
                    best = Some((k, det));
                }
            }
        }
        let (k, det) = best?;
        let (i, j) = domain.node(
            self.origin[0] + (k % w) as isize,
            self.origin[1] + (k / w) as isize,
        )?;
        Some(((i as usize, j as usize), det))
    }

    /// Nodes with φ < 0: the body's area to within its perimeter's staircase.
    pub fn solid_nodes(&self) -> usize {
        (0..self.layer.len())
            .filter(|&k| self.layer[k] == 0 && self.owned(k))
            .count()
    }

    /// Σ H over the window's nodes (the body's area), and its H-weighted centroid in
    /// unwrapped coordinates.
    pub fn area_and_centroid(&self) -> (f64, [f64; 2]) {
        let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for k in (0..self.phi.len()).filter(|&k| self.owned(k)) {
            let hk = smoothed_heaviside(self.phi[k], self.blur);
            let x = self.position(k);
            area += hk;
            cx += hk * x[0];
            cy += hk * x[1];
        }
        (area, [cx / area, cy / area])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body whose force reaches a grid row the overlapped step did not reserve for it
    /// (it moved further than a node in one step) is an error of that body.
    #[test]
    fn a_force_beyond_the_reserved_rows_is_the_bodys_error() {
        let shape = Shape::new(48, 48);
        let domain = Domain {
            shape,
            boundaries: Boundaries::periodic(),
        };
        let mut body = Body::whole_domain(1e-3, 0.0);
        body.shape = BodyShape::Disc {
            center: [24.0, 24.0],
            radius: 6.0,
        };
        let u = vec![0.0; shape.len()];
        let mut window = WindowedBody::new(3, &body, &domain, [&u, &u]).unwrap();
        window
            .window_force(&domain, ([0.0, 0.0], None, 0.0), &Team::new(1), None)
            .unwrap();
        let mut reserved = vec![false; 48];
        window.grid_rows(&domain, &mut reserved);
        let mut runs = Vec::new();
        window.forced_nodes(&domain, &mut runs, &reserved).unwrap();
        assert!(!runs.is_empty());
        // The disc's rows reserved but one it forces.
        let first = reserved.iter().position(|&r| r).unwrap();
        reserved[first + 3] = false;
        runs.clear();
        match window.forced_nodes(&domain, &mut runs, &reserved) {
            Err(Error::Solid { body: 3, what }) => {
                assert!(what.contains(&format!("grid row {}", first + 3)), "{what}")
            }
            other => panic!("expected the body's error, got {other:?}"),
        }
    }
}
