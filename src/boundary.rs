//! Domain boundaries (SPEC §3), applied by filling the first ghost layer after each
//! collision so that the next pull stream reads the right values.
//!
//! Walls are link-wise (halfway) bounce-back: the wall lies half a node outside the last
//! fluid node, and the ghost population that a fluid node pulls is the reflection of the
//! population that node sent toward the wall. Only ghost populations that some interior
//! node pulls are written; the rest of the halo keeps whatever it had.

use crate::error::{Error, Result, finite};
use crate::lattice::{HALO, Lattice, Shape};
use lbrmt_kernels::d2q9::{CS2, CX, CY, OPP, Q, W};

/// What lies beyond one side of the domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Side {
    /// The opposite side: the domain repeats. Must be set on both sides of an axis.
    Periodic,
    /// A no-slip wall at rest, halfway outside the last node.
    Wall,
    /// A wall sliding along itself (a lid): `speed` is the tangential velocity, along +x
    /// for the bottom and top walls and along +y for the left and right ones.
    MovingWall {
        /// Tangential wall velocity in lattice units.
        speed: f64,
    },
    /// A velocity inlet: bounce-back with the moving-wall term at the inlet velocity,
    /// normal to the side and into the domain (SPEC §10).
    Inlet {
        /// The mean inflow speed across the side, lattice units, > 0.
        mean_velocity: f64,
        /// How the inflow varies across the side.
        profile: InletProfile,
        /// Steps over which the inflow ramps up as (1 − cos(π t/T))/2; 0 for none.
        ramp_steps: f64,
    },
    /// A pressure outlet at density `density` (lattice units): anti-bounce-back.
    Outlet {
        /// The outlet's density ρ_out (the pressure c_s² ρ_out).
        density: f64,
    },
}

/// The inflow across an inlet (in a case file `"uniform"` or `"parabolic"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InletProfile {
    /// The mean speed everywhere.
    Uniform,
    /// 1.5 Ū s(L − s)/(L/2)², s the distance along the side from its first wall: zero at
    /// both ends, 1.5 Ū in the middle.
    Parabolic,
}

impl InletProfile {
    /// The largest inflow speed over the mean.
    pub fn peak_over_mean(self) -> f64 {
        match self {
            InletProfile::Uniform => 1.0,
            InletProfile::Parabolic => 1.5,
        }
    }
}

impl Side {
    fn is_periodic(self) -> bool {
        self == Side::Periodic
    }

    fn describe(self) -> String {
        match self {
            Side::Periodic => "periodic".into(),
            Side::Wall => "wall".into(),
            Side::MovingWall { speed } => format!("moving wall (speed {speed})"),
            Side::Inlet { mean_velocity, .. } => format!("inlet (mean velocity {mean_velocity})"),
            Side::Outlet { density } => format!("outlet (density {density})"),
        }
    }

    /// Whether the ghost fill or the in-place fold reads the lattice's ρ and u at this
    /// side: a moving wall (its term is weighted by the wall node's ρ), an inlet or an
    /// outlet (its node's u and its inner neighbour's). Periodic sides and walls at rest
    /// read populations only.
    pub(crate) fn reads_moments(self) -> bool {
        !matches!(self, Side::Periodic | Side::Wall)
    }

    /// Whether the side lets fluid through (an inlet or an outlet): not a wall for the
    /// solid's mirrors and contact.
    pub fn is_open(self) -> bool {
        self.open().is_some()
    }

    /// Whether the side is a no-slip wall, at rest or moving.
    pub fn is_wall(self) -> bool {
        matches!(self, Side::Wall | Side::MovingWall { .. })
    }

    fn open(self) -> Option<Open> {
        match self {
            Side::Inlet {
                mean_velocity,
                profile,
                ..
            } => Some(Open::Inlet {
                mean_velocity,
                profile,
            }),
            Side::Outlet { density } => Some(Open::Outlet { density }),
            Side::Periodic | Side::Wall | Side::MovingWall { .. } => None,
        }
    }
}

/// An inlet (its ramp applied) or an outlet, as the fill uses it.
#[derive(Clone, Copy)]
enum Open {
    Inlet {
        mean_velocity: f64,
        profile: InletProfile,
    },
    Outlet {
        density: f64,
    },
}

/// The four sides of the domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundaries {
    /// x = 0.
    pub left: Side,
    /// x = nx.
    pub right: Side,
    /// y = 0.
    pub bottom: Side,
    /// y = ny.
    pub top: Side,
}

impl Boundaries {
    /// Periodic in both directions.
    pub fn periodic() -> Self {
        Boundaries {
            left: Side::Periodic,
            right: Side::Periodic,
            bottom: Side::Periodic,
            top: Side::Periodic,
        }
    }

    /// A channel: walls at the bottom and top, periodic in x.
    pub fn channel() -> Self {
        Boundaries {
            bottom: Side::Wall,
            top: Side::Wall,
            ..Self::periodic()
        }
    }

    /// A channel along x with walls at the bottom and top, a parabolic inlet of mean
    /// speed `mean_velocity` on the left and an outlet at ρ = 1 on the right.
    pub fn open_channel(mean_velocity: f64) -> Self {
        Boundaries {
            left: Side::Inlet {
                mean_velocity,
                profile: InletProfile::Parabolic,
                ramp_steps: 0.0,
            },
            right: Side::Outlet { density: 1.0 },
            bottom: Side::Wall,
            top: Side::Wall,
        }
    }

    /// A closed box whose top wall slides along +x at `lid_speed`.
    pub fn cavity(lid_speed: f64) -> Self {
        Boundaries {
            left: Side::Wall,
            right: Side::Wall,
            bottom: Side::Wall,
            top: Side::MovingWall { speed: lid_speed },
        }
    }

    /// The boundaries as they act on the populations of step `step`: an inlet's speed
    /// scaled by its ramp (1 − cos(π step/T))/2 while step < T.
    pub fn at_step(&self, step: u64) -> Boundaries {
        let ramp = |side: Side| match side {
            Side::Inlet {
                mean_velocity,
                profile,
                ramp_steps,
            } if (step as f64) < ramp_steps => Side::Inlet {
                mean_velocity: mean_velocity
                    * 0.5
                    * (1.0 - (std::f64::consts::PI * step as f64 / ramp_steps).cos()),
                profile,
                ramp_steps: 0.0,
            },
            other => other,
        };
        Boundaries {
            left: ramp(self.left),
            right: ramp(self.right),
            bottom: ramp(self.bottom),
            top: ramp(self.top),
        }
    }

    /// Whether the domain is periodic in x.
    pub fn periodic_x(&self) -> bool {
        self.left.is_periodic()
    }

    /// Whether the domain is periodic in y.
    pub fn periodic_y(&self) -> bool {
        self.bottom.is_periodic()
    }

    /// Checks that periodicity is paired and wall speeds are finite.
    pub fn validate(&self) -> Result<()> {
        let pairs = [
            (
                ("boundaries.left", self.left),
                ("boundaries.right", self.right),
            ),
            (
                ("boundaries.bottom", self.bottom),
                ("boundaries.top", self.top),
            ),
        ];
        for ((na, a), (nb, b)) in pairs {
            if a.is_periodic() != b.is_periodic() {
                return Err(Error::Conflict {
                    first: format!("{na} = {}", a.describe()),
                    second: format!("{nb} = {}", b.describe()),
                    why: "a periodic side must face a periodic side: make both periodic or both walls".into(),
                });
            }
        }
        let sides = [
            ("boundaries.left", self.left),
            ("boundaries.right", self.right),
            ("boundaries.bottom", self.bottom),
            ("boundaries.top", self.top),
        ];
        for (name, side) in sides {
            match side {
                Side::MovingWall { speed } => {
                    finite(&format!("{name}.speed"), speed)?;
                }
                Side::Inlet {
                    mean_velocity,
                    ramp_steps,
                    ..
                } => {
                    if !(mean_velocity.is_finite() && mean_velocity > 0.0) {
                        return Err(Error::out_of_range(
                            format!("{name}.inlet.mean_velocity"),
                            mean_velocity,
                            "must be finite and > 0 (the inflow, into the domain)",
                        ));
                    }
                    if !(ramp_steps.is_finite() && ramp_steps >= 0.0) {
                        return Err(Error::out_of_range(
                            format!("{name}.inlet.ramp"),
                            ramp_steps,
                            "must be finite and ≥ 0",
                        ));
                    }
                }
                Side::Outlet { density } => {
                    if !(density.is_finite() && density > 0.0) {
                        return Err(Error::out_of_range(
                            format!("{name}.outlet.density"),
                            density,
                            "must be finite and > 0",
                        ));
                    }
                }
                Side::Periodic | Side::Wall => {}
            }
        }
        let has = |f: fn(Side) -> bool| sides.iter().find(|(_, s)| f(*s)).map(|(n, _)| *n);
        match (
            has(|s| matches!(s, Side::Outlet { .. })),
            has(|s| matches!(s, Side::Inlet { .. })),
        ) {
            (Some(outlet), None) => Err(Error::Conflict {
                first: format!("{outlet} = outlet"),
                second: "no inlet".into(),
                why: "an outlet lets fluid out at a fixed pressure; without an inlet nothing drives a flow through it: add an inlet or make it a wall".into(),
            }),
            (None, Some(inlet)) => Err(Error::Conflict {
                first: format!("{inlet} = inlet"),
                second: "no outlet".into(),
                why: "the inflow must leave somewhere, or the mass grows without bound: add an outlet".into(),
            }),
            _ => Ok(()),
        }
    }
}

/// One side of the grid, as seen from the ghost line beyond it.
#[derive(Clone, Copy)]
enum Edge {
    Left,
    Right,
    Bottom,
    Top,
}

impl Edge {
    /// The unit normal into the domain.
    fn inward(self) -> (isize, isize) {
        match self {
            Edge::Left => (1, 0),
            Edge::Right => (-1, 0),
            Edge::Bottom => (0, 1),
            Edge::Top => (0, -1),
        }
    }

    /// Nodes along the edge.
    fn length(self, s: Shape) -> usize {
        match self {
            Edge::Left | Edge::Right => s.ny,
            Edge::Bottom | Edge::Top => s.nx,
        }
    }

    /// Whether population `q` travels from this edge's ghost line into the domain.
    fn enters(self, q: usize) -> bool {
        match self {
            Edge::Left => CX[q] == 1,
            Edge::Right => CX[q] == -1,
            Edge::Bottom => CY[q] == 1,
            Edge::Top => CY[q] == -1,
        }
    }

    /// The wall velocity of a wall sliding along this edge at `speed`.
    fn wall_velocity(self, speed: f64) -> (f64, f64) {
        match self {
            Edge::Left | Edge::Right => (0.0, speed),
            Edge::Bottom | Edge::Top => (speed, 0.0),
        }
    }
}

/// Fills the first ghost layer of the current populations: periodic copies first, then
/// the walls (bottom and top, then left and right, so that a corner ghost belongs to the
/// side wall, as SPEC §3 requires where a lid meets a side wall).
pub fn fill_ghosts(lattice: &mut Lattice, boundaries: &Boundaries) {
    if boundaries.periodic_x() {
        let shape = lattice.shape();
        copy_periodic_x(&mut lattice.current_mut(), shape);
    }
    fill_ghosts_but_periodic_x(lattice, boundaries);
}

/// The ghost fill for a step whose kernel already copied the periodic x ghosts of each
/// row as it wrote the row ([`copy_periodic_x_row`]), on the core that owns the row.
pub fn fill_ghosts_but_periodic_x(lattice: &mut Lattice, boundaries: &Boundaries) {
    let shape = lattice.shape();
    let (pops, [rho, ux, uy]) = lattice.current_mut_with_moments();
    let mut pops = pops;
    if boundaries.periodic_y() {
        copy_periodic_y(&mut pops, shape);
    }
    for (edge, side) in [
        (Edge::Bottom, boundaries.bottom),
        (Edge::Top, boundaries.top),
        (Edge::Left, boundaries.left),
        (Edge::Right, boundaries.right),
    ] {
        match (side, side.open()) {
            (_, Some(open)) => open_side(&mut pops, [rho, ux, uy], shape, edge, open),
            (Side::MovingWall { speed }, None) => {
                bounce_back(&mut pops, rho, shape, edge, speed, boundaries)
            }
            (Side::Wall, None) => bounce_back(&mut pops, rho, shape, edge, 0.0, boundaries),
            _ => {}
        }
    }
}

fn copy_periodic_x(pops: &mut [&mut [f64]; Q], s: Shape) {
    for (q, f) in pops.iter_mut().enumerate() {
        for j in 0..s.ny as isize {
            let start = s.idx(-(HALO as isize), j);
            copy_periodic_x_row(&mut f[start..start + s.stride], s.nx, q);
        }
    }
}

/// Periodic x ghosts of one padded row (starting at its first halo node) of
/// population `q`: the ghost before the row takes its last node if q travels right
/// (and so is pulled from there), the ghost after it its first if q travels left.
#[inline]
pub fn copy_periodic_x_row(row: &mut [f64], nx: usize, q: usize) {
    match CX[q] {
        1 => row[HALO - 1] = row[HALO + nx - 1],
        -1 => row[HALO + nx] = row[HALO],
        _ => {}
    }
}

/// Copies whole ghost rows, x halo included, so the corners come out right when x is
/// periodic too (its copies were made first); only the populations that a pull reads
/// from each ghost row (those travelling into the domain from it).
fn copy_periodic_y(pops: &mut [&mut [f64]; Q], s: Shape) {
    let ny = s.ny as isize;
    let width = s.nx + 2;
    let (bottom_row, top_row) = (s.idx(-1, 0), s.idx(-1, ny - 1));
    for (q, f) in pops.iter_mut().enumerate() {
        match CY[q] {
            1 => f.copy_within(top_row..top_row + width, s.idx(-1, -1)),
            -1 => f.copy_within(bottom_row..bottom_row + width, s.idx(-1, ny)),
            _ => {}
        }
    }
}

/// Halfway bounce-back for a wall beyond `edge`, moving tangentially at `speed`:
/// `f_q(ghost) = f̂_q̄(x_b) + 2 w_q ρ_b (c_q·u_w)/c_s²`, with `x_b = ghost + c_q` the
/// fluid node the population enters, except on a lone diagonal ([`lone_diagonal`]).
fn bounce_back(
    pops: &mut [&mut [f64]; Q],
    rho: &[f64],
    s: Shape,
    edge: Edge,
    speed: f64,
    boundaries: &Boundaries,
) {
    let (uwx, uwy) = edge.wall_velocity(speed);
    let (nx, ny) = (s.nx as isize, s.ny as isize);
    // Population by population: each writes its own array's ghosts and reads another's
    // interior, so the order is free; along a row the ghosts and their fluid nodes are
    // two runs of consecutive memory.
    for q in (0..Q).filter(|&q| edge.enters(q)) {
        let (cx, cy) = (CX[q] as isize, CY[q] as isize);
        let cu = f64::from(CX[q]) * uwx + f64::from(CY[q]) * uwy;
        let (to, from) = pair_mut(pops, q, OPP[q]);
        let lone = lone_diagonal(edge, q, boundaries, s);
        let value = |b: usize| {
            let mut value = from[b];
            if speed != 0.0 && lone != Some(b) {
                value += moving_wall_term(q, rho[b], cu);
            }
            value
        };
        match edge {
            Edge::Bottom | Edge::Top => {
                // Ghosts (t, gj), t in −1..=nx, entering (t + cx, gj + cy) where that is
                // inside.
                let gj = if matches!(edge, Edge::Bottom) { -1 } else { ny };
                let (first, last) = ((-1).max(-cx), nx.min(nx - 1 - cx));
                if first > last {
                    continue;
                }
                let (g0, b0) = (s.idx(first, gj), s.idx(first + cx, gj + cy));
                for k in 0..(last - first + 1) as usize {
                    to[g0 + k] = value(b0 + k);
                }
            }
            Edge::Left | Edge::Right => {
                let gi = if matches!(edge, Edge::Left) { -1 } else { nx };
                for t in (-1).max(-cy)..=ny.min(ny - 1 - cy) {
                    to[s.idx(gi, t)] = value(s.idx(gi + cx, t + cy));
                }
            }
        }
    }
}

/// An inlet or outlet beyond `edge`, as [`bounce_back`] does a wall: each ghost a fluid
/// node `b` pulls from gets [`open_link`]'s value. The corner ghosts are written here
/// too (left and right come last in the fill, as for walls).
fn open_side(pops: &mut [&mut [f64]; Q], moments: [&[f64]; 3], s: Shape, edge: Edge, open: Open) {
    let (nx, ny) = (s.nx as isize, s.ny as isize);
    for q in (0..Q).filter(|&q| edge.enters(q)) {
        let (cx, cy) = (CX[q] as isize, CY[q] as isize);
        let (to, from) = pair_mut(pops, q, OPP[q]);
        let mut link = |ghost: (isize, isize)| {
            let b = (ghost.0 + cx, ghost.1 + cy);
            let g = s.idx(ghost.0, ghost.1);
            to[g] = open_link(open, edge, q, from[s.idx(b.0, b.1)], b, moments, s);
        };
        match edge {
            Edge::Bottom | Edge::Top => {
                let gj = if matches!(edge, Edge::Bottom) { -1 } else { ny };
                for t in (-1).max(-cx)..=nx.min(nx - 1 - cx) {
                    link((t, gj));
                }
            }
            Edge::Left | Edge::Right => {
                let gi = if matches!(edge, Edge::Left) { -1 } else { nx };
                for t in (-1).max(-cy)..=ny.min(ny - 1 - cy) {
                    link((gi, t));
                }
            }
        }
    }
}

/// The population `q` entering fluid node `b` through an open side beyond `edge`, given
/// `reflected`, the population b sent out through that link (f̂_q̄(b)):
///
/// - an inlet: `f̂_q̄(b) + 2 w_q ρ_b (c_q·u_in)/c_s²`, u_in the inflow at the point where
///   the link crosses the side (the bounce-back of a wall moving at u_in);
/// - an outlet: `−f̂_q̄(b) + 2 w_q ρ_out (1 + (c_q·u)²/(2c_s⁴) − u²/(2c_s²))`, u
///   extrapolated to the side from b and the node inside it, u(b) + ½(u(b) − u(b + n)):
///   anti-bounce-back, which fixes the density there at ρ_out.
///
/// Both paths (ghost fill and in-place fold) call this, so they round alike.
fn open_link(
    open: Open,
    edge: Edge,
    q: usize,
    reflected: f64,
    b: (isize, isize),
    [rho, ux, uy]: [&[f64]; 3],
    s: Shape,
) -> f64 {
    let (nx_in, ny_in) = edge.inward();
    let k = s.idx(b.0, b.1);
    let (cx, cy) = (f64::from(CX[q]), f64::from(CY[q]));
    match open {
        Open::Inlet {
            mean_velocity,
            profile,
        } => {
            let speed = match profile {
                InletProfile::Uniform => mean_velocity,
                InletProfile::Parabolic => {
                    // The crossing's coordinate along the side, doubled so that it is a
                    // whole number: 2b − c (node centres at whole numbers, walls at −½
                    // and L − ½).
                    let (along, c) = if nx_in != 0 {
                        (b.1, CY[q])
                    } else {
                        (b.0, CX[q])
                    };
                    let twice = 2 * along - c as isize;
                    let len = edge.length(s) as f64;
                    let (from_first, from_last) =
                        ((twice + 1) as f64, (2.0 * len - 1.0 - twice as f64));
                    let peak = profile.peak_over_mean() * mean_velocity;
                    (peak * from_first * from_last / (len * len)).max(0.0)
                }
            };
            let cu = (cx * nx_in as f64 + cy * ny_in as f64) * speed;
            reflected + moving_wall_term(q, rho[k], cu)
        }
        Open::Outlet { density } => {
            let inner = s.idx(b.0 + nx_in, b.1 + ny_in);
            let u = [
                ux[k] + 0.5 * (ux[k] - ux[inner]),
                uy[k] + 0.5 * (uy[k] - uy[inner]),
            ];
            let cu = cx * u[0] + cy * u[1];
            let uu = u[0] * u[0] + u[1] * u[1];
            -reflected + 2.0 * W[q] * density * (1.0 + 4.5 * cu * cu - 1.5 * uu)
        }
    }
}

/// After an in-place streaming step (see `step::InPlaceStep::Stream`), brings back into
/// the boundary nodes the populations that left through the boundary, as the ghost fill
/// and a pull would have brought them in.
///
/// In that state node y holds its incoming population p in array `perm[p̄]`; where
/// `y − c_p` is outside the grid nobody wrote it. Through a periodic side it is what the
/// node on the far side sent out, sitting in the ghost beyond that side; through a wall
/// it is the population y itself sent toward the wall (array `perm[p]` at `y − c_p`),
/// plus the moving-wall term. Which side a corner link belongs to follows
/// [`fill_ghosts`]: a wall wins over a periodic copy, and a side wall over the top or
/// bottom wall.
///
/// With `rows_folded_x`, the links that leave through a periodic x side only (not also
/// through the bottom or top) are skipped: the local step's tiles fold those themselves,
/// row by row ([`fold_periodic_x_row`]).
pub fn fold_after_stream(lattice: &mut Lattice, boundaries: &Boundaries, rows_folded_x: bool) {
    let view = lattice.in_place_view();
    let s = view.shape;
    let perm = view.perm;
    let mut arrays = view.arrays;
    let rho: &[f64] = view.rho;
    let moments: [&[f64]; 3] = [rho, view.ux, view.uy];
    let (nx, ny) = (s.nx as isize, s.ny as isize);
    let (px, py) = (boundaries.periodic_x(), boundaries.periodic_y());

    // Bottom and top rows: the links that leave through the bottom or top wall. Where
    // the link stays inside in x, the whole run of nodes is one slice operation.
    for (j, cy_in, edge, side) in [
        (0, 1, Edge::Bottom, boundaries.bottom),
        (ny - 1, -1, Edge::Top, boundaries.top),
    ] {
        for p in (1..Q).filter(|&p| CY[p] as isize == cy_in) {
            let cx = CX[p] as isize;
            let (lo, hi) = (cx.max(0), nx + cx.min(0));
            if lo < hi {
                let y0 = s.idx(lo, j);
                let len = (hi - lo) as usize;
                if py {
                    // What node (i, far row) sent out sits in the ghost row beyond the
                    // far side, in the same array and column.
                    let from = s.idx(lo, j + cy_in * ny);
                    arrays[perm[OPP[p]]].copy_within(from..from + len, y0);
                } else if let Some(open) = side.open() {
                    let (to, from) = pair_mut(&mut arrays, perm[OPP[p]], perm[p]);
                    for i in lo..hi {
                        let y = s.idx(i, j);
                        let reflected = from[s.idx(i - cx, j - cy_in)];
                        to[y] = open_link(open, edge, p, reflected, (i, j), moments, s);
                    }
                } else {
                    let (to, from) = pair_mut(&mut arrays, perm[OPP[p]], perm[p]);
                    let src0 = s.idx(lo - cx, j - cy_in);
                    let cu = wall_cu(edge, side, p);
                    for k in 0..len {
                        to[y0 + k] = from[src0 + k] + moving_wall_term(p, rho[y0 + k], cu);
                    }
                    if let Some(lone) = lone_diagonal(edge, p, boundaries, s) {
                        to[lone] = from[lone - y0 + src0];
                    }
                }
            }
            for i in [0, nx - 1] {
                if i - cx < 0 || i - cx >= nx {
                    fold_link(&mut arrays, &perm, moments, s, boundaries, (i, j), p);
                }
            }
        }
    }
    // Left and right columns: links that leave through a side only. Each link writes
    // its own slot and reads one nobody here writes, so they go population by
    // population, and a wall's as one strided run.
    if !(rows_folded_x && px) {
        for (i, cx_in, edge, side) in [
            (0, 1, Edge::Left, boundaries.left),
            (nx - 1, -1, Edge::Right, boundaries.right),
        ] {
            for p in (1..Q).filter(|&p| CX[p] as isize == cx_in) {
                let cy = CY[p] as isize;
                // The rows whose link comes from a row inside: sj = j − cy in 0..ny.
                let rows = cy.max(0)..ny + cy.min(0);
                if px {
                    for j in rows {
                        fold_link(&mut arrays, &perm, moments, s, boundaries, (i, j), p);
                    }
                    continue;
                }
                let (to, from) = pair_mut(&mut arrays, perm[OPP[p]], perm[p]);
                if let Some(open) = side.open() {
                    for j in rows {
                        let reflected = from[s.idx(i - cx_in, j - cy)];
                        to[s.idx(i, j)] = open_link(open, edge, p, reflected, (i, j), moments, s);
                    }
                    continue;
                }
                let cu = wall_cu(edge, side, p);
                for j in rows {
                    let y = s.idx(i, j);
                    to[y] = from[s.idx(i - cx_in, j - cy)] + moving_wall_term(p, rho[y], cu);
                }
            }
        }
    }
}

/// Two distinct arrays of the nine, both mutable.
fn pair_mut<'a>(
    arrays: &'a mut [&mut [f64]; Q],
    a: usize,
    b: usize,
) -> (&'a mut [f64], &'a mut [f64]) {
    assert_ne!(
        a, b,
        "a population and its opposite live in different arrays"
    );
    if a < b {
        let (lo, hi) = arrays.split_at_mut(b);
        (&mut *lo[a], &mut *hi[0])
    } else {
        let (lo, hi) = arrays.split_at_mut(a);
        (&mut *hi[0], &mut *lo[b])
    }
}

/// c_p·u_w for population `p` entering through `edge` (zero for a wall at rest).
fn wall_cu(edge: Edge, side: Side, p: usize) -> f64 {
    match side {
        Side::MovingWall { speed } => {
            let (uwx, uwy) = edge.wall_velocity(speed);
            f64::from(CX[p]) * uwx + f64::from(CY[p]) * uwy
        }
        _ => 0.0,
    }
}

/// The node at which population `p`, entering through `edge`, is a moving wall's lone
/// diagonal: at the end of a bottom or top wall's row beside a side wall, the other
/// diagonal from that wall enters through the corner ghost, which belongs to the side
/// wall (SPEC §3). The moving-wall terms of a node's links sum to zero only if both
/// diagonals carry theirs (`w_p (c_p·u_w)` cancel in pairs), so the lone one carries
/// none: otherwise each end node gains or loses `2 w_d ρ_b |u_w|/c_s²` a step, and where
/// the lid drives fluid into a corner ρ_b is higher than where it leaves the other, so
/// the total mass would grow by their difference every step. That end node then meets
/// the lid as a wall at rest: the lid's profile changes at its two end nodes only.
fn lone_diagonal(edge: Edge, p: usize, boundaries: &Boundaries, s: Shape) -> Option<usize> {
    let row = match edge {
        Edge::Bottom => 0,
        Edge::Top => s.ny as isize - 1,
        Edge::Left | Edge::Right => return None,
    };
    if boundaries.periodic_x() {
        return None;
    }
    match CX[p] {
        1 => Some(s.idx(s.nx as isize - 1, row)),
        -1 => Some(s.idx(0, row)),
        _ => None,
    }
}

/// The moving-wall term `2 w_p ρ_b (c_p·u_w)/c_s²`, in one place so that every path
/// (two-buffer ghost fill, in-place fold) rounds it alike.
#[inline]
fn moving_wall_term(p: usize, rho_b: f64, cu: f64) -> f64 {
    2.0 * W[p] * rho_b * cu / CS2
}

/// Folds back one link: population `p` entering node `(i, j)` from outside the grid.
fn fold_link(
    arrays: &mut [&mut [f64]; Q],
    perm: &[usize; Q],
    moments: [&[f64]; 3],
    s: Shape,
    boundaries: &Boundaries,
    (i, j): (isize, isize),
    p: usize,
) {
    let rho = moments[0];
    let (nx, ny) = (s.nx as isize, s.ny as isize);
    let (cx, cy) = (CX[p] as isize, CY[p] as isize);
    let (si, sj) = (i - cx, j - cy);
    let (out_x, out_y) = (si < 0 || si >= nx, sj < 0 || sj >= ny);
    let y = s.idx(i, j);
    let wall = if out_x && !boundaries.periodic_x() {
        Some(if si < 0 {
            (Edge::Left, boundaries.left)
        } else {
            (Edge::Right, boundaries.right)
        })
    } else if out_y && !boundaries.periodic_y() {
        Some(if sj < 0 {
            (Edge::Bottom, boundaries.bottom)
        } else {
            (Edge::Top, boundaries.top)
        })
    } else {
        None
    };
    let value = match wall {
        Some((edge, side)) => {
            let reflected = arrays[perm[p]][s.idx(si, sj)];
            match side.open() {
                Some(open) => open_link(open, edge, p, reflected, (i, j), moments, s),
                None => reflected + moving_wall_term(p, rho[y], wall_cu(edge, side, p)),
            }
        }
        None => {
            let zi = if out_x { si.rem_euclid(nx) } else { si };
            let zj = if out_y { sj.rem_euclid(ny) } else { sj };
            arrays[perm[OPP[p]]][s.idx(zi + cx, zj + cy)]
        }
    };
    arrays[perm[OPP[p]]][y] = value;
}

/// The part of [`fold_after_stream`] for one row of a periodic x domain: the links that
/// leave through the left or right side only. `arrays` are the buffer's arrays in
/// memory order, each a padded row starting at its first halo node; `perm` the
/// lattice's permutation. Node 0 takes what node nx − 1 sent out into the ghost beyond
/// the right side, and node nx − 1 what node 0 sent into the ghost before the left.
#[inline]
pub fn fold_periodic_x_row(
    arrays: &mut [&mut [f64]; Q],
    perm: &[usize; Q],
    nx: usize,
    j: usize,
    ny: usize,
) {
    for p in 1..Q {
        let cy = CY[p] as isize;
        let from_row = j as isize - cy;
        if from_row < 0 || from_row >= ny as isize {
            continue;
        }
        let a = &mut arrays[perm[OPP[p]]];
        match CX[p] {
            1 => a[HALO] = a[HALO + nx],
            -1 => a[HALO + nx - 1] = a[HALO - 1],
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lattice whose populations encode (q, i, j), so every copy can be traced.
    fn tagged(nx: usize, ny: usize) -> Lattice {
        let mut lat = Lattice::new(nx, ny);
        let s = lat.shape();
        let mut pops = lat.current_mut();
        for (q, f) in pops.iter_mut().enumerate() {
            for j in 0..ny as isize {
                for i in 0..nx as isize {
                    f[s.idx(i, j)] = tag(q, i, j);
                }
            }
        }
        lat
    }

    fn tag(q: usize, i: isize, j: isize) -> f64 {
        (q * 1_000_000) as f64 + (i * 1000 + j) as f64
    }

    #[test]
    fn periodic_ghosts_copy_the_opposite_edge_corners_included() {
        let (nx, ny) = (5, 4);
        let mut lat = tagged(nx, ny);
        fill_ghosts(&mut lat, &Boundaries::periodic());
        let (n, m) = (nx as isize, ny as isize);
        let s = lat.shape();
        for q in 0..Q {
            for i in -1..=n {
                for j in -1..=m {
                    // Only what some interior node pulls matters.
                    if !s.is_interior(i + CX[q] as isize, j + CY[q] as isize) {
                        continue;
                    }
                    let wrap = (i.rem_euclid(n), j.rem_euclid(m));
                    assert_eq!(lat.f_at(q, i, j), tag(q, wrap.0, wrap.1), "q {q} ({i},{j})");
                }
            }
        }
    }

    #[test]
    fn every_link_into_a_wall_returns_reflected_to_its_node() {
        let (nx, ny) = (6, 5);
        let mut lat = tagged(nx, ny);
        let all_walls = Boundaries {
            left: Side::Wall,
            right: Side::Wall,
            bottom: Side::Wall,
            top: Side::Wall,
        };
        fill_ghosts(&mut lat, &all_walls);
        let s = lat.shape();
        for j in 0..ny as isize {
            for i in 0..nx as isize {
                for q in 0..Q {
                    let (si, sj) = (i - CX[q] as isize, j - CY[q] as isize);
                    if !s.is_interior(si, sj) {
                        assert_eq!(
                            lat.f_at(q, si, sj),
                            tag(OPP[q], i, j),
                            "q {q} into ({i},{j})"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn lid_adds_momentum_but_not_on_its_lone_diagonals_and_corners_belong_to_the_side_walls() {
        let (nx, ny, u) = (4, 3, 0.1);
        let mut lat = tagged(nx, ny);
        let s = lat.shape();
        for j in 0..ny as isize {
            for i in 0..nx as isize {
                lat.field_mut(crate::lattice::Field::Rho)[s.idx(i, j)] = 1.0 + 0.1 * i as f64;
            }
        }
        fill_ghosts(&mut lat, &Boundaries::cavity(u));
        let top = ny as isize;
        // Population 8 (c = (1, −1)) enters (i + 1, ny − 1) from the lid ghost (i, ny),
        // population 7 (c = (−1, −1)) enters (i, ny − 1) from (i + 1, ny). At the row's
        // ends one of the two comes through a corner ghost (the side wall's), and the
        // other carries no lid term either, so that no node gains mass from the lid.
        let last = nx as isize - 1;
        for i in 0..last {
            let lid = |node: isize| {
                let rho_b = 1.0 + 0.1 * node as f64;
                2.0 * W[8] * rho_b * u / CS2
            };
            let term8 = if i + 1 == last { 0.0 } else { lid(i + 1) };
            let expect = tag(OPP[8], i + 1, top - 1) + term8;
            assert!(
                (lat.f_at(8, i, top) - expect).abs() < 1e-9,
                "8 into {}",
                i + 1
            );
            let term7 = if i == 0 { 0.0 } else { -lid(i) };
            let expect7 = tag(OPP[7], i, top - 1) + term7;
            assert!(
                (lat.f_at(7, i + 1, top) - expect7).abs() < 1e-9,
                "7 into {i}"
            );
        }
        // The corner ghosts return plain bounce-back (side wall at rest).
        assert_eq!(lat.f_at(8, -1, top), tag(OPP[8], 0, top - 1));
        assert_eq!(
            lat.f_at(7, nx as isize, top),
            tag(OPP[7], nx as isize - 1, top - 1)
        );
    }

    #[test]
    fn an_inlet_ramps_up_as_half_a_cosine_and_then_holds() {
        let mut b = Boundaries::open_channel(0.04);
        b.left = Side::Inlet {
            mean_velocity: 0.04,
            profile: InletProfile::Uniform,
            ramp_steps: 100.0,
        };
        let speed = |step: u64| match b.at_step(step).left {
            Side::Inlet { mean_velocity, .. } => mean_velocity,
            other => panic!("{other:?}"),
        };
        assert_eq!(speed(0), 0.0);
        assert!((speed(50) - 0.02).abs() < 1e-15);
        assert!(
            (speed(25) - 0.04 * (1.0 - (0.25 * std::f64::consts::PI).cos()) / 2.0).abs() < 1e-15
        );
        assert_eq!(speed(100), 0.04);
        assert_eq!(speed(1_000_000), 0.04);
        assert_eq!(b.at_step(7).right, b.right);
    }

    #[test]
    fn unpaired_periodic_sides_are_refused_with_both_names() {
        let b = Boundaries {
            top: Side::MovingWall { speed: 0.05 },
            ..Boundaries::periodic()
        };
        let msg = b.validate().unwrap_err().to_string();
        assert!(msg.contains("boundaries.bottom = periodic"), "{msg}");
        assert!(msg.contains("boundaries.top = moving wall"), "{msg}");
    }
}
