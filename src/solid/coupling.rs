//! The solid part of one step (SPEC §4 steps 1, 2, 5, 6) for a body that fills the whole
//! periodic domain: filtered mid-step velocity, Heun + ENO2 advection of d, face stress,
//! and its divergence as the fluid's force density.

use super::Body;
use crate::boundary::{Boundaries, Side};
use crate::lattice::{HALO, Shape};
use lbrmt_kernels::advect::rate_row;
use lbrmt_kernels::fused::Width;
use lbrmt_kernels::stress::{Material, stress_faces, x_face_gradient, y_face_gradient};

/// The 5-point filter of the advection velocity, (−1, 4, 10, 4, −1)/16: it removes the
/// grid-scale (k = π) mode that LB streaming flips every step and changes smooth fields
/// only at O(Δx⁴). Without it the elastic force feeds that mode and the solid blows up.
pub(crate) const FILTER: [f64; 5] = [
    -1.0 / 16.0,
    4.0 / 16.0,
    10.0 / 16.0,
    4.0 / 16.0,
    -1.0 / 16.0,
];

type Pair = [Vec<f64>; 2];

/// A body's displacement and the work arrays of its step, all shaped like the lattice.
#[derive(Clone, Debug)]
pub(crate) struct SolidState {
    shape: Shape,
    material: Material,
    filter_velocity: bool,
    /// d = x − ξ, both components.
    d: Pair,
    /// The reported velocity of the step before the last, u^(n−2).
    previous_u: Pair,
    advection_u: Pair,
    scratch: Pair,
    rate: Pair,
    rate_star: Pair,
    d_star: Pair,
    /// σ_xx, σ_xy, σ_yy at the x-faces (i − ½, j), stored at (i, j), i = 0..=nx.
    x_faces: [Vec<f64>; 3],
    /// The same at the y-faces (i, j − ½), stored at (i, j), j = 0..=ny.
    y_faces: [Vec<f64>; 3],
}

fn zeros(shape: Shape) -> Vec<f64> {
    vec![0.0; shape.len()]
}

/// Copies the two halo layers of a field from the opposite side (periodic x and y).
fn fill_periodic(a: &mut [f64], s: Shape) {
    let (nx, ny) = (s.nx as isize, s.ny as isize);
    let h = HALO as isize;
    for j in 0..ny {
        for i in (-h..0).chain(nx..nx + h) {
            a[s.idx(i, j)] = a[s.idx(i.rem_euclid(nx), j)];
        }
    }
    for j in (-h..0).chain(ny..ny + h) {
        let (to, from) = (s.idx(-h, j), s.idx(-h, j.rem_euclid(ny)));
        a.copy_within(from..from + s.stride, to);
    }
}

/// Fills the two halo layers of velocity component `c` (0 = x, 1 = y): periodic sides
/// copy the opposite edge; no-slip walls mirror antisymmetrically about the wall half a
/// node outside, `u_ghost = 2 u_w − u_mirror` (SPEC §4 step 1), so the filter sees the
/// wall's velocity there. Sides along x first, then along y over whole padded rows, so a
/// corner gets each wall's mirror in turn.
pub(crate) fn fill_velocity_halo(a: &mut [f64], s: Shape, b: &Boundaries, c: usize) {
    let (nx, ny) = (s.nx as isize, s.ny as isize);
    let h = HALO as isize;
    let wall = |side: Side, tangential: usize| match side {
        Side::Periodic => None,
        Side::Wall => Some(0.0),
        Side::MovingWall { speed } => Some(if c == tangential { speed } else { 0.0 }),
    };
    let (left, right) = (wall(b.left, 1), wall(b.right, 1));
    for j in 0..ny {
        for m in 0..h {
            let (ghost_l, ghost_r) = (s.idx(-1 - m, j), s.idx(nx + m, j));
            a[ghost_l] = match left {
                None => a[s.idx((-1 - m).rem_euclid(nx), j)],
                Some(uw) => 2.0 * uw - a[s.idx(m, j)],
            };
            a[ghost_r] = match right {
                None => a[s.idx((nx + m).rem_euclid(nx), j)],
                Some(uw) => 2.0 * uw - a[s.idx(nx - 1 - m, j)],
            };
        }
    }
    let (bottom, top) = (wall(b.bottom, 0), wall(b.top, 0));
    for m in 0..h {
        for (ghost, mirror, periodic, side) in [
            (-1 - m, m, (-1 - m).rem_euclid(ny), bottom),
            (ny + m, ny - 1 - m, (ny + m).rem_euclid(ny), top),
        ] {
            for i in -h..nx + h {
                a[s.idx(i, ghost)] = match side {
                    None => a[s.idx(i, periodic)],
                    Some(uw) => 2.0 * uw - a[s.idx(i, mirror)],
                };
            }
        }
    }
}

impl SolidState {
    /// The state a checkpoint needs: d and the previous step's velocity.
    pub fn save(&self, e: &mut crate::checkpoint::Encoder) {
        for c in 0..2 {
            e.f64s(&self.d[c]);
            e.f64s(&self.previous_u[c]);
        }
    }

    /// Reads what [`SolidState::save`] wrote.
    pub fn load(&mut self, d: &mut crate::checkpoint::Decoder) -> crate::error::Result<()> {
        let n = self.shape.len();
        for c in 0..2 {
            self.d[c] = d.f64s("a body's displacement", Some(n))?;
            self.previous_u[c] = d.f64s("a body's previous velocity", Some(n))?;
        }
        Ok(())
    }

    /// The state of `body` on a grid of `shape`, with `u` the initial reported velocity.
    pub fn new(body: &Body, shape: Shape, u: [&[f64]; 2]) -> Self {
        let mut d = [zeros(shape), zeros(shape)];
        if let Some(init) = &body.initial_displacement {
            for (c, comp) in init.iter().enumerate() {
                for j in 0..shape.ny {
                    let row = shape.row(j as isize);
                    d[c][row].copy_from_slice(&comp[j * shape.nx..(j + 1) * shape.nx]);
                }
            }
        }
        SolidState {
            shape,
            material: body.material,
            filter_velocity: body.filter_velocity,
            d,
            previous_u: [u[0].to_vec(), u[1].to_vec()],
            advection_u: [zeros(shape), zeros(shape)],
            scratch: [zeros(shape), zeros(shape)],
            rate: [zeros(shape), zeros(shape)],
            rate_star: [zeros(shape), zeros(shape)],
            d_star: [zeros(shape), zeros(shape)],
            x_faces: std::array::from_fn(|_| zeros(shape)),
            y_faces: std::array::from_fn(|_| zeros(shape)),
        }
    }

    /// The displacement d = x − ξ (x and y), shaped like the lattice.
    pub fn displacement(&self) -> [&[f64]; 2] {
        [&self.d[0], &self.d[1]]
    }

    /// The interior node with the smallest det ∇ξ = 1/J (centred differences, periodic
    /// neighbours), and that value.
    pub fn smallest_det(&self) -> ((usize, usize), f64) {
        let s = self.shape;
        let (nx, ny) = (s.nx as isize, s.ny as isize);
        let at =
            |c: usize, i: isize, j: isize| self.d[c][s.idx(i.rem_euclid(nx), j.rem_euclid(ny))];
        let mut best = ((0, 0), f64::INFINITY);
        for j in 0..ny {
            for i in 0..nx {
                let g = |c: usize| {
                    [
                        0.5 * (at(c, i + 1, j) - at(c, i - 1, j)),
                        0.5 * (at(c, i, j + 1) - at(c, i, j - 1)),
                    ]
                };
                let (gx, gy) = (g(0), g(1));
                let det = (1.0 - gx[0]) * (1.0 - gy[1]) - gx[1] * gy[0];
                if det < best.1 || det.is_nan() {
                    best = ((i as usize, j as usize), det);
                    if det.is_nan() {
                        return best;
                    }
                }
            }
        }
        best
    }

    /// Steps 1–2: the filtered mid-step velocity ū = 1.5 u^(n−1) − 0.5 u^(n−2) from the
    /// last reported velocity `u`, then one Heun step of `∂t d = ū − (ū·∇) d`.
    pub fn advect(&mut self, u: [&[f64]; 2], boundaries: &Boundaries) {
        let s = self.shape;
        for (c, u) in u.into_iter().enumerate() {
            for j in 0..s.ny {
                for at in s.row(j as isize) {
                    self.advection_u[c][at] = 1.5 * u[at] - 0.5 * self.previous_u[c][at];
                }
                let row = s.row(j as isize);
                self.previous_u[c][row.clone()].copy_from_slice(&u[row]);
            }
            if self.filter_velocity {
                filter(&mut self.advection_u[c], &mut self.scratch[c], s, |a| {
                    fill_velocity_halo(a, s, boundaries, c)
                });
            }
        }
        fill_periodic(&mut self.d[0], s);
        fill_periodic(&mut self.d[1], s);
        rates(&self.d, &self.advection_u, &mut self.rate, s);
        for c in 0..2 {
            for j in 0..s.ny {
                for at in s.row(j as isize) {
                    self.d_star[c][at] = self.d[c][at] + self.rate[c][at];
                }
            }
            fill_periodic(&mut self.d_star[c], s);
        }
        rates(&self.d_star, &self.advection_u, &mut self.rate_star, s);
        for c in 0..2 {
            for j in 0..s.ny {
                for at in s.row(j as isize) {
                    self.d[c][at] += 0.5 * (self.rate[c][at] + self.rate_star[c][at]);
                }
            }
        }
    }

    /// Steps 5–6: the stress at every face from d, and its divergence written to the
    /// interior of `fx`, `fy` (arrays shaped like the lattice).
    pub fn force(&mut self, fx: &mut [f64], fy: &mut [f64]) {
        let s = self.shape;
        fill_periodic(&mut self.d[0], s);
        fill_periodic(&mut self.d[1], s);
        let (d, m) = (&self.d, self.material);
        let at = |c: usize, i: isize, j: isize| d[c][s.idx(i, j)];
        let mut grad: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; s.nx + 1]);
        for j in 0..=s.ny as isize {
            // x-faces (i − ½, j) of row j, i = 0..=nx (none for the row above the grid):
            // block[r][k] is node (i − 1 + k, j − 1 + r).
            if j < s.ny as isize {
                let gradient = |i: isize| {
                    let block = |c| {
                        std::array::from_fn(|r| {
                            std::array::from_fn(|k| at(c, i - 1 + k as isize, j - 1 + r as isize))
                        })
                    };
                    x_face_gradient(block(0), block(1))
                };
                face_row(
                    &mut self.x_faces,
                    s.idx(0, j),
                    s.nx + 1,
                    &mut grad,
                    gradient,
                    m,
                );
            }
            // y-faces (i, j − ½) of row j, i = 0..nx: block[k][r] is node (i − 1 + k, j − 1 + r).
            let gradient = |i: isize| {
                let block = |c| {
                    std::array::from_fn(|k| {
                        std::array::from_fn(|r| at(c, i - 1 + k as isize, j - 1 + r as isize))
                    })
                };
                y_face_gradient(block(0), block(1))
            };
            face_row(&mut self.y_faces, s.idx(0, j), s.nx, &mut grad, gradient, m);
        }
        let (xf, yf) = (&self.x_faces, &self.y_faces);
        for j in 0..s.ny as isize {
            for i in 0..s.nx as isize {
                let (here, right, up) = (s.idx(i, j), s.idx(i + 1, j), s.idx(i, j + 1));
                fx[here] = xf[0][right] - xf[0][here] + yf[1][up] - yf[1][here];
                fy[here] = xf[1][right] - xf[1][here] + yf[2][up] - yf[2][here];
            }
        }
    }
}

/// The stress of `count` faces of one row, stored from `start` on: their displacement
/// gradients gathered into `grad`, then evaluated in SIMD lanes.
fn face_row(
    faces: &mut [Vec<f64>; 3],
    start: usize,
    count: usize,
    grad: &mut [Vec<f64>; 4],
    gradient: impl Fn(isize) -> [f64; 4],
    m: Material,
) {
    for (i, g) in (0..count).map(|i| (i, gradient(i as isize))) {
        for (column, v) in grad.iter_mut().zip(g) {
            column[i] = v;
        }
    }
    let [sxx, sxy, syy] = faces;
    let out = [sxx, sxy, syy].map(|a| &mut a[start..start + count]);
    stress_faces(
        Width::X8,
        std::array::from_fn(|q| &grad[q][..count]),
        out,
        m,
    );
}

/// Filters `a` in x, then in y, with [`FILTER`], using `tmp` as scratch; `fill` fills
/// the halo before each pass.
fn filter(a: &mut [f64], tmp: &mut [f64], s: Shape, fill: impl Fn(&mut [f64])) {
    let h = HALO as isize;
    fill(a);
    for j in 0..s.ny as isize {
        for i in 0..s.nx as isize {
            tmp[s.idx(i, j)] = (-h..=h)
                .map(|o| FILTER[(o + h) as usize] * a[s.idx(i + o, j)])
                .sum();
        }
    }
    fill(tmp);
    for j in 0..s.ny as isize {
        for i in 0..s.nx as isize {
            a[s.idx(i, j)] = (-h..=h)
                .map(|o| FILTER[(o + h) as usize] * tmp[s.idx(i, j + o)])
                .sum();
        }
    }
}

/// The advection rate of both components of `d` with velocity `u`, row by row.
fn rates(d: &Pair, u: &Pair, out: &mut Pair, s: Shape) {
    let [rx, ry] = out;
    for j in 0..s.ny as isize {
        let rows = |c: usize| -> [&[f64]; 5] {
            std::array::from_fn(|r| {
                let start = s.idx(-(HALO as isize), j - 2 + r as isize);
                &d[c][start..start + s.nx + 2 * HALO]
            })
        };
        let row = s.row(j);
        rate_row(
            rows(0),
            rows(1),
            &u[0][row.clone()],
            &u[1][row.clone()],
            &mut rx[row.clone()],
            &mut ry[row],
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wall_mirror_makes_the_filter_exact_for_fields_that_vanish_on_the_walls() {
        // u = x y vanishes on the left and bottom walls (x = 0, y = 0, half a node outside
        // the first nodes) and is antisymmetric about both, as the mirror assumes; the
        // filter reproduces bilinear fields, so near that corner it must leave u alone.
        let s = Shape::new(12, 10);
        let walls = Boundaries::cavity(0.0);
        let mut a = zeros(s);
        for j in 0..10 {
            for i in 0..12 {
                a[s.idx(i, j)] = (i as f64 + 0.5) * (j as f64 + 0.5);
            }
        }
        let before = a.clone();
        let mut tmp = zeros(s);
        filter(&mut a, &mut tmp, s, |f| fill_velocity_halo(f, s, &walls, 0));
        for j in 0..2 {
            for i in 0..2 {
                let at = s.idx(i, j);
                assert!(
                    (a[at] - before[at]).abs() < 1e-14,
                    "({i}, {j}): {} vs {}",
                    a[at],
                    before[at]
                );
            }
        }
    }

    #[test]
    fn the_mirror_continues_a_couette_profile_through_a_moving_lid() {
        let (nx, ny, lid) = (6, 8, 0.05);
        let s = Shape::new(nx, ny);
        let b = Boundaries {
            top: Side::MovingWall { speed: lid },
            ..Boundaries::channel()
        };
        let profile = |j: isize| lid * (j as f64 + 0.5) / ny as f64;
        let mut a = zeros(s);
        for j in 0..ny as isize {
            for i in 0..nx as isize {
                a[s.idx(i, j)] = profile(j);
            }
        }
        fill_velocity_halo(&mut a, s, &b, 0);
        for j in [-2, -1, ny as isize, ny as isize + 1] {
            for i in -2..nx as isize + 2 {
                assert!(
                    (a[s.idx(i, j)] - profile(j)).abs() < 1e-15,
                    "ghost ({i}, {j})"
                );
            }
        }
        // The wall-normal component has no wall velocity: it is mirrored to −u.
        let mut v = zeros(s);
        v[s.idx(3, 0)] = 1e-3;
        fill_velocity_halo(&mut v, s, &b, 1);
        assert_eq!(v[s.idx(3, -1)], -1e-3);
    }

    #[test]
    fn the_filter_keeps_constants_and_smooth_waves_and_removes_the_grid_mode() {
        let s = Shape::new(16, 8);
        let mut tmp = zeros(s);
        let wave = |i: isize, j: isize| {
            (2.0 * std::f64::consts::PI * (i as f64 + 0.5) / 16.0).sin() + 0.0 * j as f64
        };
        let mut a = zeros(s);
        let mut grid = zeros(s);
        for j in 0..8 {
            for i in 0..16 {
                a[s.idx(i, j)] = 3.0 + wave(i, j);
                grid[s.idx(i, j)] = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
            }
        }
        let before = a.clone();
        filter(&mut a, &mut tmp, s, |f| fill_periodic(f, s));
        filter(&mut grid, &mut tmp, s, |f| fill_periodic(f, s));
        let k = 2.0 * std::f64::consts::PI / 16.0;
        // Transfer function 1 − (k⁴/16)(…): the smooth wave changes at O(k⁴).
        for j in 0..8 {
            for i in 0..16 {
                let at = s.idx(i, j);
                assert!((a[at] - before[at]).abs() < k.powi(4) / 4.0, "({i}, {j})");
                assert!(grid[at].abs() < 1e-15, "the k = π mode must vanish");
            }
        }
    }
}
