//! The advection velocity of a window (SPEC §4 step 1): the grid velocity of the last
//! two steps gathered over the window and its ring, extrapolated to the mid-step,
//! mirrored at walls and filtered.

use super::*;

impl WindowedBody {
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
}
