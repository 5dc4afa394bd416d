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
        }
    }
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

    /// A closed box whose top wall slides along +x at `lid_speed`.
    pub fn cavity(lid_speed: f64) -> Self {
        Boundaries {
            left: Side::Wall,
            right: Side::Wall,
            bottom: Side::Wall,
            top: Side::MovingWall { speed: lid_speed },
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
        for (name, side) in [
            ("boundaries.left", self.left),
            ("boundaries.right", self.right),
            ("boundaries.bottom", self.bottom),
            ("boundaries.top", self.top),
        ] {
            if let Side::MovingWall { speed } = side {
                finite(&format!("{name}.speed"), speed)?;
            }
        }
        Ok(())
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
    /// The ghost nodes of this edge's first halo line, corners included.
    fn ghosts(self, s: Shape) -> impl Iterator<Item = (isize, isize)> {
        let (nx, ny) = (s.nx as isize, s.ny as isize);
        let (fixed, along, n) = match self {
            Edge::Left => (-1, true, ny),
            Edge::Right => (nx, true, ny),
            Edge::Bottom => (-1, false, nx),
            Edge::Top => (ny, false, nx),
        };
        (-1..=n).map(move |t| if along { (fixed, t) } else { (t, fixed) })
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
    let (pops, rho) = lattice.current_mut_with_rho();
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
        match side {
            Side::Periodic => {}
            Side::Wall => bounce_back(&mut pops, rho, shape, edge, 0.0),
            Side::MovingWall { speed } => bounce_back(&mut pops, rho, shape, edge, speed),
        }
    }
}

fn copy_periodic_x(pops: &mut [&mut [f64]; Q], s: Shape) {
    for f in pops.iter_mut() {
        for j in 0..s.ny as isize {
            let start = s.idx(-(HALO as isize), j);
            copy_periodic_x_row(&mut f[start..start + s.stride], s.nx);
        }
    }
}

/// Periodic x ghosts of one padded row (starting at its first halo node): the ghost
/// before the row takes its last node, the ghost after it its first.
#[inline]
pub fn copy_periodic_x_row(row: &mut [f64], nx: usize) {
    row[HALO - 1] = row[HALO + nx - 1];
    row[HALO + nx] = row[HALO];
}

/// Copies whole ghost rows, x halo included, so the corners come out right when x is
/// periodic too (its copies were made first).
fn copy_periodic_y(pops: &mut [&mut [f64]; Q], s: Shape) {
    let ny = s.ny as isize;
    let width = s.nx + 2;
    let (bottom_row, top_row) = (s.idx(-1, 0), s.idx(-1, ny - 1));
    for f in pops.iter_mut() {
        f.copy_within(top_row..top_row + width, s.idx(-1, -1));
        f.copy_within(bottom_row..bottom_row + width, s.idx(-1, ny));
    }
}

/// Halfway bounce-back for a wall beyond `edge`, moving tangentially at `speed`:
/// `f_q(ghost) = f̂_q̄(x_b) + 2 w_q ρ_b (c_q·u_w)/c_s²`, with `x_b = ghost + c_q` the
/// fluid node the population enters.
fn bounce_back(pops: &mut [&mut [f64]; Q], rho: &[f64], s: Shape, edge: Edge, speed: f64) {
    let (uwx, uwy) = edge.wall_velocity(speed);
    for (gi, gj) in edge.ghosts(s) {
        let ghost = s.idx(gi, gj);
        for q in (0..Q).filter(|&q| edge.enters(q)) {
            let (bi, bj) = (gi + CX[q] as isize, gj + CY[q] as isize);
            if !s.is_interior(bi, bj) {
                continue;
            }
            let b = s.idx(bi, bj);
            let mut value = pops[OPP[q]][b];
            if speed != 0.0 {
                let cu = f64::from(CX[q]) * uwx + f64::from(CY[q]) * uwy;
                value += 2.0 * W[q] * rho[b] * cu / CS2;
            }
            pops[q][ghost] = value;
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
        for q in 0..Q {
            for i in -1..=n {
                for j in -1..=m {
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
    fn lid_adds_momentum_and_corners_belong_to_the_side_walls() {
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
        // Population 8 (c = (1, −1)) enters (i + 1, ny − 1) from the lid ghost (i, ny).
        for i in 0..nx as isize - 1 {
            let rho_b = 1.0 + 0.1 * (i + 1) as f64;
            let expect = tag(OPP[8], i + 1, top - 1) + 2.0 * W[8] * rho_b * u / CS2;
            assert!((lat.f_at(8, i, top) - expect).abs() < 1e-9);
            let expect7 = tag(OPP[7], i, top - 1) - 2.0 * W[7] * (1.0 + 0.1 * i as f64) * u / CS2;
            assert!((lat.f_at(7, i + 1, top) - expect7).abs() < 1e-9);
        }
        // The corner ghosts return plain bounce-back (side wall at rest).
        assert_eq!(lat.f_at(8, -1, top), tag(OPP[8], 0, top - 1));
        assert_eq!(
            lat.f_at(7, nx as isize, top),
            tag(OPP[7], nx as isize - 1, top - 1)
        );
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
