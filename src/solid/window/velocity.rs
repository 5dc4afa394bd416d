//! The advection velocity of a window (SPEC §4 step 1): the grid velocity of the last
//! two steps gathered over the window and its ring, extrapolated to the mid-step,
//! mirrored at walls and filtered.

use super::*;
use lbrmt_kernels::filter::weighted_sum_5;

/// Rows beyond the window and its ring whose moments a body may read in the next step:
/// a window that moves in its solid step (at most [`MARGIN`] beyond its band, which
/// moved by under a node) reads the fluid's velocity at its new band's nodes, which lay
/// within the old window or a node beyond it.
const MOVE_ROWS: isize = 2;

impl WindowedBody {
    /// Marks in `rows` (one per grid row) the rows whose ρ and u the body reads between
    /// this step's collision and the next: its window and ring (the advection velocity,
    /// the excess density's correction, the density relaxation, the clamp's momentum),
    /// widened by [`MOVE_ROWS`].
    pub fn fluid_rows(&self, domain: &Domain, rows: &mut [bool]) {
        let reach = RING + MOVE_ROWS;
        let first = self.origin[1] - reach;
        let last = self.origin[1] + self.size[1] as isize - 1 + reach;
        for j in first..=last.min(first + domain.extent(1) - 1) {
            if let Some((_, gj)) = domain.node(0, j) {
                rows[gj as usize] = true;
            }
        }
    }

    pub(super) fn remember_velocity(&mut self, domain: &Domain, u: [&[f64]; 2]) {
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

    /// The part of step 1 that reads the lattice, the only part of the motion that
    /// does: the fluid's u on the window and its ring, as 1.5 u^(n−1) − 0.5 u^(n−2).
    pub fn gather_velocity(&mut self, domain: &Domain, u: [&[f64]; 2], team: &Team) {
        timed(Phase::AdvectionVelocity, || {
            self.advection_velocity(domain, u, team)
        });
    }

    /// ū = 1.5 u^(n−1) − 0.5 u^(n−2) on the window and its ring, into `work.ring`: NaN
    /// beyond walls, for [`WindowedBody::filter_velocity`] to mirror.
    pub(super) fn advection_velocity(&mut self, domain: &Domain, u: [&[f64]; 2], team: &Team) {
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
    pub(super) fn filter_velocity(&mut self, domain: &Domain, team: &Team) {
        let rs = self.ring_size();
        let mut ub = std::mem::take(&mut self.work.ring);
        let unwrapped = |k: usize| {
            (
                self.origin[0] - RING + (k % rs[0]) as isize,
                self.origin[1] - RING + (k / rs[0]) as isize,
            )
        };
        // Walls: u_ghost = 2 u_w − u_mirror; inlets and outlets: u_ghost = u_mirror;
        // along x first, then along y.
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
                    // An inlet or outlet lets the flow through: the velocity continues
                    // unchanged across it (an even mirror), where a wall's no-slip makes
                    // it odd about the wall's velocity.
                    if side.is_open() {
                        ub[c][k] = ub[c][m];
                        continue;
                    }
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
            let level = self.level;
            for_rows(team, w, h, [out_x, out_y], |rows, parts| {
                let ring_rows = rows.start..rows.end + 2 * r;
                with_scratch(ring_rows.len() * w, |tmp| {
                    for (c, part) in parts.into_iter().enumerate() {
                        // Five shifted slices of one length, so that both passes vectorise,
                        // as wide as the run's level allows.
                        let filter = |into: &mut [f64], q: [&[f64]; 5]| {
                            weighted_sum_5(level, FILTER, q, into);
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The filtered advection velocity ū of a disc's window in an `n` grid with
    /// `boundaries`, the grid's velocity being `u(x, y)` at both of the last two steps;
    /// returned with each window node's position.
    fn filtered(
        boundaries: Boundaries,
        n: [usize; 2],
        center: [f64; 2],
        u: impl Fn(f64, f64) -> [f64; 2],
    ) -> Vec<([f64; 2], [f64; 2])> {
        let shape = Shape::new(n[0], n[1]);
        let domain = Domain {
            shape,
            boundaries,
            level: lbrmt_kernels::Level::detected(),
        };
        let mut field = [vec![0.0; shape.len()], vec![0.0; shape.len()]];
        for j in 0..n[1] {
            for i in 0..n[0] {
                let v = u(i as f64 + 0.5, j as f64 + 0.5);
                let g = shape.idx(i as isize, j as isize);
                field[0][g] = v[0];
                field[1][g] = v[1];
            }
        }
        let mut body = Body::whole_domain(1e-3, 0.0);
        body.shape = BodyShape::Disc {
            center,
            radius: 3.0,
        };
        let grid = [field[0].as_slice(), field[1].as_slice()];
        let mut w = WindowedBody::new(0, &body, &domain, grid).unwrap();
        let team = Team::new(1);
        w.gather_velocity(&domain, grid, &team);
        w.filter_velocity(&domain, &team);
        (0..w.size[0] * w.size[1])
            .map(|k| (w.position(k), [w.work.ubar[0][k], w.work.ubar[1][k]]))
            .collect()
    }

    #[test]
    fn the_wall_mirror_makes_the_filter_exact_for_fields_that_vanish_on_the_walls() {
        // u = x y vanishes on the left and bottom walls and is antisymmetric about both,
        // as the mirror assumes; the filter reproduces bilinear fields, so near that
        // corner ū must be u.
        let walls = Boundaries::cavity(0.0);
        let nodes = filtered(walls, [24, 24], [6.0, 6.0], |x, y| [x * y, 0.0]);
        let near: Vec<_> = nodes
            .iter()
            .filter(|(x, _)| x[0] < 3.0 && x[1] < 3.0)
            .collect();
        assert_eq!(near.len(), 9, "the window reaches the corner");
        for (x, ubar) in near {
            assert!((ubar[0] - x[0] * x[1]).abs() < 1e-14, "{x:?}: {ubar:?}");
        }
    }

    #[test]
    fn the_mirror_continues_a_couette_profile_through_a_moving_lid() {
        // Along the lid the profile continues linearly to the lid's speed at the wall;
        // across it the normal component vanishes there: linear fields that the mirror
        // continues and the filter keeps.
        let (n, lid) = (16, 0.05);
        let b = Boundaries {
            top: Side::MovingWall { speed: lid },
            ..Boundaries::channel()
        };
        let profile = |y: f64| lid * y / n as f64;
        let normal = |y: f64| 1e-3 * (n as f64 - y);
        let nodes = filtered(b, [40, n], [20.0, 11.0], |_, y| [profile(y), normal(y)]);
        let near: Vec<_> = nodes
            .iter()
            .filter(|(x, _)| x[1] > n as f64 - 3.0)
            .collect();
        assert!(!near.is_empty(), "the window reaches the lid");
        for (x, ubar) in near {
            assert!((ubar[0] - profile(x[1])).abs() < 1e-15, "{x:?}: {ubar:?}");
            assert!((ubar[1] - normal(x[1])).abs() < 1e-15, "{x:?}: {ubar:?}");
        }
    }

    #[test]
    fn the_mirror_carries_a_flow_unchanged_through_an_inlet_and_an_outlet() {
        // A uniform stream along x with a linear cross-stream part: the even mirror at
        // an open side continues what is constant across it, and the filter keeps it; a
        // wall's odd mirror would bend it toward zero there (as it still does beside the
        // channel's walls).
        let (n, u) = (40, 0.03);
        let field = |_: f64, y: f64| [u, 1e-4 * y];
        for x0 in [5.0, n as f64 - 5.0] {
            let nodes = filtered(Boundaries::open_channel(u), [n, 24], [x0, 12.0], field);
            let near: Vec<_> = nodes
                .iter()
                // Beside the open side, clear of the channel's walls (whose mirror the
                // uniform stream does not satisfy).
                .filter(|(x, _)| {
                    (x[0] < 2.0 || x[0] > n as f64 - 2.0) && (3.0..21.0).contains(&x[1])
                })
                .collect();
            assert!(!near.is_empty(), "the window reaches the open side");
            for (x, ubar) in near {
                let expect = field(x[0], x[1]);
                assert!((ubar[0] - expect[0]).abs() < 1e-15, "{x:?}: {ubar:?}");
                assert!((ubar[1] - expect[1]).abs() < 1e-15, "{x:?}: {ubar:?}");
            }
        }
    }

    #[test]
    fn the_filter_keeps_constants_and_smooth_waves_and_removes_the_grid_mode() {
        let n = 32;
        let k = 2.0 * std::f64::consts::PI / n as f64;
        let periodic = Boundaries::periodic();
        let grid_mode = |x: f64, y: f64| {
            let (i, j) = ((x - 0.5) as i64, (y - 0.5) as i64);
            if (i + j) % 2 == 0 { 1.0 } else { -1.0 }
        };
        let nodes = filtered(periodic, [n, n], [16.0, 16.0], |x, y| {
            [3.0 + (k * x).sin(), grid_mode(x, y)]
        });
        // Transfer function 1 − (k⁴/16)(…): the smooth wave changes at O(k⁴).
        for (x, ubar) in nodes {
            let smooth = 3.0 + (k * x[0]).sin();
            assert!((ubar[0] - smooth).abs() < k.powi(4) / 4.0, "{x:?}");
            assert!(ubar[1].abs() < 1e-15, "{x:?}: the k = π mode must vanish");
        }
    }
}
