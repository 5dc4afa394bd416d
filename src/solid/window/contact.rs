//! Contact forces on the windows (SPEC §9): the stress between two bodies whose blur
//! zones meet, and the repulsion of a body's nodes near a no-slip wall.

use super::*;
use crate::obstacle::links::Surface;
use crate::solid::Contact;
use crate::team::Team;

/// Windows' φ as seen from one body's unwrapped coordinates.
struct Seen<'a> {
    body: &'a WindowedBody,
    /// Added to a coordinate of the first body to get this body's unwrapped one.
    shift: [isize; 2],
}

impl Seen<'_> {
    /// φ at unwrapped node (i, j) of the first body's frame, where this body has one
    /// (its band and solid; elsewhere its window holds no distance).
    #[inline]
    fn phi(&self, i: isize, j: isize) -> Option<f64> {
        let b = self.body;
        let a = i + self.shift[0] - b.origin[0];
        let c = j + self.shift[1] - b.origin[1];
        if a < 0 || c < 0 || a >= b.size[0] as isize || c >= b.size[1] as isize {
            return None;
        }
        let k = c as usize * b.size[0] + a as usize;
        (b.layer[k] != NO_LAYER).then(|| b.phi[k])
    }
}

/// The contact stress of one face from both bodies' φ at its six stencil nodes (the
/// face's two nodes, then the two beside each across): `None` where either body lacks
/// one of them or the face lies beyond either blur zone.
#[inline]
fn face_contact_stress(
    phi: [[f64; 6]; 2],
    along_x: bool,
    coefficient: f64,
    blur: f64,
) -> Option<[f64; 3]> {
    let mean = |p: &[f64; 6]| 0.5 * (p[0] + p[1]);
    let closeness =
        Contact::closeness(mean(&phi[0]), blur).min(Contact::closeness(mean(&phi[1]), blur));
    if closeness <= 0.0 {
        return None;
    }
    // Gradient at the face: the difference across it, and the mean of the two
    // differences beside it along it.
    let gradient = |p: &[f64; 6]| {
        let normal = p[1] - p[0];
        let tangential = 0.25 * ((p[3] - p[2]) + (p[5] - p[4]));
        if along_x {
            [normal, tangential]
        } else {
            [tangential, normal]
        }
    };
    let (gp, gq) = (gradient(&phi[0]), gradient(&phi[1]));
    let n = [gq[0] - gp[0], gq[1] - gp[1]];
    let length = n[0].hypot(n[1]);
    if length < 1e-12 {
        return None;
    }
    let n = [n[0] / length, n[1] / length];
    let s = -coefficient * closeness;
    Some([
        s * (n[0] * n[0] - 0.5),
        s * n[0] * n[1],
        s * (n[1] * n[1] - 0.5),
    ])
}

/// The box of a window's nodes within reach of a contact face, in unwrapped
/// coordinates `(lo, hi)` (hi exclusive), widened by a node for the face stencils:
/// a face needs φ̄ < ε, so one of its nodes has φ < ε and the other (|∇φ| ≈ 1, φ being
/// a distance outside the body) φ < ε + 1. `None` if no node is that close.
type Reach = Option<([isize; 2], [isize; 2])>;

fn reach(b: &WindowedBody) -> Reach {
    let [w, h] = b.size;
    let near = b.blur + 1.0;
    let (mut lo, mut hi) = ([isize::MAX; 2], [isize::MIN; 2]);
    for j in 0..h {
        let row = j * w..(j + 1) * w;
        for (i, (&phi, &layer)) in b.phi[row.clone()].iter().zip(&b.layer[row]).enumerate() {
            // The interior counts only near the surface: deeper nodes are not on a face
            // whose mean φ is within the blur of the other body.
            if layer != NO_LAYER && phi < near && phi > -near - 1.0 {
                let at = [b.origin[0] + i as isize, b.origin[1] + j as isize];
                for a in 0..2 {
                    lo[a] = lo[a].min(at[a] - 1);
                    hi[a] = hi[a].max(at[a] + 2);
                }
            }
        }
    }
    (lo[0] < hi[0]).then_some((lo, hi))
}

/// The shifts of `q`'s unwrapped coordinates against `p`'s under which their reach
/// boxes overlap, per axis: 0, or ± the period along a periodic axis neither spans.
/// Most pairs of a suspension are far apart: those allocate nothing.
fn overlaps(
    (p, reach_p): (&WindowedBody, ([isize; 2], [isize; 2])),
    (q, reach_q): (&WindowedBody, ([isize; 2], [isize; 2])),
    domain: &Domain,
) -> Vec<[isize; 2]> {
    // Up to three shifts an axis, on the stack.
    let shifts = |axis: usize| -> ([isize; 3], usize) {
        let (lo_p, hi_p) = (reach_p.0[axis], reach_p.1[axis]);
        let (lo_q, hi_q) = (reach_q.0[axis], reach_q.1[axis]);
        let candidates: &[isize] = if domain.periodic(axis) && !p.span[axis] && !q.span[axis] {
            &[0, 1, -1]
        } else {
            &[0]
        };
        let mut found = ([0; 3], 0);
        for s in candidates.iter().map(|k| k * domain.extent(axis)) {
            // q's node i_q is p's node i_q - shift.
            if lo_q - s < hi_p && lo_p < hi_q - s {
                found.0[found.1] = s;
                found.1 += 1;
            }
        }
        found
    };
    let (sx, nx) = shifts(0);
    let (sy, ny) = shifts(1);
    sx[..nx]
        .iter()
        .flat_map(|&x| sy[..ny].iter().map(move |&y| [x, y]))
        .collect()
}

/// The body–body contact force of every pair of `bodies` whose blur zones meet: per
/// meeting of a pair (in index order, and under each periodic shift they meet by), the
/// grid nodes it pushes, in row order, with the force on each. Each face adds its
/// stress to one node and takes it from the other: the forces sum to zero over the
/// grid. The pairs are found on the team's members, a pair at a time; adding the lists
/// to the grid in their order makes the sum independent of the threads.
pub(crate) fn body_contact_forces(
    bodies: &[WindowedBody],
    domain: &Domain,
    contact: &Contact,
    team: &Team,
) -> Vec<Vec<(usize, [f64; 2])>> {
    if contact.strength == 0.0 || bodies.len() < 2 {
        return Vec::new();
    }
    let reaches: Vec<Reach> = team.map(bodies.len(), |k| reach(&bodies[k]));
    // Every pair whose reach boxes overlap, under each shift they do, in index order.
    let mut meetings = Vec::new();
    for (ip, p) in bodies.iter().enumerate() {
        for (iq, q) in bodies.iter().enumerate().skip(ip + 1) {
            if p.span.iter().chain(&q.span).any(|&s| s) {
                // A body across a periodic axis sees its neighbours through images.
                continue;
            }
            let (Some(reach_p), Some(reach_q)) = (reaches[ip], reaches[iq]) else {
                continue;
            };
            for shift in overlaps((p, reach_p), (q, reach_q), domain) {
                meetings.push((ip, iq, shift));
            }
        }
    }
    team.map(meetings.len(), |m| {
        let (ip, iq, shift) = meetings[m];
        let (Some(reach_p), Some(reach_q)) = (reaches[ip], reaches[iq]) else {
            return Vec::new();
        };
        let Some(ContactPatch { lo, w, h, force }) = pair_contact(
            (&bodies[ip], reach_p),
            (&bodies[iq], reach_q),
            shift,
            contact,
        ) else {
            return Vec::new();
        };
        let mut pushed = Vec::new();
        for b in 0..h {
            for a in 0..w {
                let k = b * w + a;
                if force[0][k] == 0.0 && force[1][k] == 0.0 {
                    continue;
                }
                if let Some((gi, gj)) = domain.node(lo[0] + a as isize, lo[1] + b as isize) {
                    pushed.push((domain.shape.idx(gi, gj), [force[0][k], force[1][k]]));
                }
            }
        }
        pushed
    })
}

/// The contact force of one pair where their reach boxes overlap (`q` seen through
/// `shift`): on a box of `w × h` nodes from `lo`, in `p`'s unwrapped coordinates.
struct ContactPatch {
    lo: [isize; 2],
    w: usize,
    h: usize,
    force: [Vec<f64>; 2],
}

/// [`body_contact_forces`]' force of the pair `p`, `q` under `shift`; `None` where no face
/// of theirs touches.
fn pair_contact(
    (p, reach_p): (&WindowedBody, ([isize; 2], [isize; 2])),
    (q, reach_q): (&WindowedBody, ([isize; 2], [isize; 2])),
    shift: [isize; 2],
    contact: &Contact,
) -> Option<ContactPatch> {
    let g = (p.material.shear_modulus + q.material.shear_modulus).max(contact.stiffness);
    let coefficient = contact.strength * g;
    let blur = p.blur.min(q.blur);
    let seen = [
        Seen {
            body: p,
            shift: [0, 0],
        },
        Seen { body: q, shift },
    ];
    let lo = [0, 1].map(|a| reach_p.0[a].max(reach_q.0[a] - shift[a]));
    let hi = [0, 1].map(|a| reach_p.1[a].min(reach_q.1[a] - shift[a]));
    let [w, h] = [0, 1].map(|a| (hi[a] - lo[a]).max(0) as usize);
    if w < 3 || h < 3 {
        return None;
    }
    let mut force = [vec![0.0; w * h], vec![0.0; w * h]];
    let mut touched = false;
    let stencil = |i: isize, j: isize, along_x: bool, body: &Seen| -> Option<[f64; 6]> {
        let (di, dj) = if along_x { (1, 0) } else { (0, 1) };
        let (ti, tj) = (dj, di);
        // The face's own nodes first: most faces lie beyond the blur.
        if 0.5 * (body.phi(i, j)? + body.phi(i + di, j + dj)?) >= blur {
            return None;
        }
        Some([
            body.phi(i, j)?,
            body.phi(i + di, j + dj)?,
            body.phi(i - ti, j - tj)?,
            body.phi(i + ti, j + tj)?,
            body.phi(i + di - ti, j + dj - tj)?,
            body.phi(i + di + ti, j + dj + tj)?,
        ])
    };
    for b in 1..h - 1 {
        for a in 1..w - 1 {
            let (i, j) = (lo[0] + a as isize, lo[1] + b as isize);
            for along_x in [true, false] {
                let next = if along_x { (a + 1, b) } else { (a, b + 1) };
                if next.0 >= w - 1 || next.1 >= h - 1 {
                    continue;
                }
                let (Some(pp), Some(pq)) = (
                    stencil(i, j, along_x, &seen[0]),
                    stencil(i, j, along_x, &seen[1]),
                ) else {
                    continue;
                };
                let Some([sxx, sxy, syy]) =
                    face_contact_stress([pp, pq], along_x, coefficient, blur)
                else {
                    continue;
                };
                let traction = if along_x { [sxx, sxy] } else { [sxy, syy] };
                let (here, there) = (b * w + a, next.1 * w + next.0);
                for (c, t) in force.iter_mut().zip(traction) {
                    c[here] += t;
                    c[there] -= t;
                }
                touched = true;
            }
        }
    }
    touched.then_some(ContactPatch { lo, w, h, force })
}

impl WindowedBody {
    /// Adds the wall repulsion of SPEC §9 to the window's force (after
    /// [`WindowedBody::window_force`], before [`WindowedBody::add_force_within`]): at
    /// every node with φ < ε within `wall_range` of a no-slip wall, `k (1/s − 1) c(φ)`
    /// away from it.
    /// The obstacles' surfaces (`obstacles`, all but the one the body is clamped to)
    /// repel alike: s is the node's exact distance to the surface over `wall_range`, the
    /// push along the surface's outward normal.
    pub fn add_wall_contact(&mut self, domain: &Domain, contact: &Contact, obstacles: &[Surface]) {
        if !contact.walls || contact.wall_strength == 0.0 {
            return;
        }
        let [w, h] = self.size;
        let range = contact.wall_range;
        let g = self.material.shear_modulus.max(contact.stiffness);
        let k = contact.wall_strength * g / range;
        let n = [domain.extent(0) as f64, domain.extent(1) as f64];
        let b = domain.boundaries;
        // (axis, the wall's coordinate, the direction away from it) of each wall.
        let mut walls = Vec::with_capacity(4);
        for (side, axis, at, away) in [
            (b.left, 0, 0.0, 1.0),
            (b.right, 0, n[0], -1.0),
            (b.bottom, 1, 0.0, 1.0),
            (b.top, 1, n[1], -1.0),
        ] {
            // Inlets and outlets are not walls: no repulsion from them. A wall out of
            // reach of every node of the window pushes none of them (s ≥ 1 below).
            let (first, last) = (
                self.origin[axis] as f64 + 0.5,
                (self.origin[axis] + self.size[axis] as isize) as f64 - 0.5,
            );
            let nearest = if at <= first {
                first - at
            } else if at >= last {
                at - last
            } else {
                0.0
            };
            if side.is_wall() && nearest < range {
                walls.push((axis, at, away));
            }
        }
        // The obstacles whose reach meets the window (in grid coordinates, which the
        // window's unwrapped ones map to modulo a periodic side).
        let near: Vec<&Surface> = self
            .other_obstacles(obstacles)
            .filter(|surface| {
                let (lo, hi) = surface.bounds;
                (0..2).all(|axis| {
                    domain.periodic(axis)
                        || (lo[axis] - range
                            <= (self.origin[axis] + self.size[axis] as isize) as f64
                            && hi[axis] + range >= self.origin[axis] as f64)
                })
            })
            .collect();
        if walls.is_empty() && near.is_empty() {
            return;
        }
        let [fx, fy] = &mut self.work.force;
        for j in 0..h {
            for i in 0..w {
                let node = j * w + i;
                if self.layer[node] == NO_LAYER {
                    continue;
                }
                let c = Contact::closeness(self.phi[node], self.blur);
                if c == 0.0 {
                    continue;
                }
                let x = [
                    (self.origin[0] + i as isize) as f64 + 0.5,
                    (self.origin[1] + j as isize) as f64 + 0.5,
                ];
                if !near.is_empty() {
                    let at = grid_position(domain, x);
                    for surface in &near {
                        let [gx, gy] = obstacle_push(&surface.shape, at, range);
                        let scale = k * c;
                        fx[node] += scale * gx;
                        fy[node] += scale * gy;
                    }
                }
                for &(axis, at, away) in &walls {
                    let s = (x[axis] - at).abs() / range;
                    if s < 1.0 {
                        let push = away * k * (1.0 / s - 1.0) * c;
                        if axis == 0 {
                            fx[node] += push;
                        } else {
                            fy[node] += push;
                        }
                    }
                }
            }
        }
    }
}

impl WindowedBody {
    /// The obstacles a free part of this body can meet: all but the one it is clamped
    /// to.
    fn other_obstacles<'a>(&self, obstacles: &'a [Surface]) -> impl Iterator<Item = &'a Surface> {
        let clamp = self.clamped_to();
        obstacles
            .iter()
            .enumerate()
            .filter(move |&(o, _)| Some(o) != clamp)
            .map(|(_, surface)| surface)
    }
}

/// An unwrapped window position in grid coordinates (where the obstacles are): taken
/// modulo the domain along a periodic axis.
fn grid_position(domain: &Domain, x: [f64; 2]) -> [f64; 2] {
    std::array::from_fn(|axis| {
        if domain.periodic(axis) {
            x[axis].rem_euclid(domain.extent(axis) as f64)
        } else {
            x[axis]
        }
    })
}

/// (1/s − 1) n at `at`, s the distance to the obstacle's surface over `range` and n its
/// outward normal (the distance's gradient, by central differences a hundredth of a
/// node wide); zero beyond the reach and inside the obstacle, whose nodes no one reads.
fn obstacle_push(shape: &PreparedShape, at: [f64; 2], range: f64) -> [f64; 2] {
    let distance = shape.signed_distance(at);
    if !(distance > 0.0 && distance < range) {
        return [0.0; 2];
    }
    const H: f64 = 5e-3;
    let slope = |axis: usize| {
        let (mut ahead, mut behind) = (at, at);
        ahead[axis] += H;
        behind[axis] -= H;
        (shape.signed_distance(ahead) - shape.signed_distance(behind)) / (2.0 * H)
    };
    let normal = [slope(0), slope(1)];
    let length = normal[0].hypot(normal[1]);
    if length.is_nan() || length <= 0.0 {
        return [0.0; 2];
    }
    let push = range / distance - 1.0;
    [push * normal[0] / length, push * normal[1] / length]
}

/// The gap between the φ = 0 surfaces of `p` and `q`, in nodes: the least φ_p + φ_q
/// over the nodes where both have a distance (exact on the line between the nearest
/// points; negative if they overlap). `None` if their bands do not meet (the surfaces
/// are then more than about two band widths apart).
pub(crate) fn surface_gap(p: &WindowedBody, q: &WindowedBody, domain: &Domain) -> Option<f64> {
    let whole = |b: &WindowedBody| (b.origin, [0, 1].map(|a| b.origin[a] + b.size[a] as isize));
    let mut gap: Option<f64> = None;
    for shift in overlaps((p, whole(p)), (q, whole(q)), domain) {
        let seen = Seen { body: q, shift };
        let [w, h] = p.size;
        for b in 0..h {
            for a in 0..w {
                let k = b * w + a;
                if p.layer[k] == NO_LAYER {
                    continue;
                }
                let (i, j) = (p.origin[0] + a as isize, p.origin[1] + b as isize);
                if let Some(phi_q) = seen.phi(i, j) {
                    let sum = p.phi[k] + phi_q;
                    gap = Some(gap.map_or(sum, |g: f64| g.min(sum)));
                }
            }
        }
    }
    gap
}

impl WindowedBody {
    /// The gap between the body's φ = 0 surface and the nearest no-slip wall or obstacle
    /// (but the one it is clamped to), in nodes: the least (distance to the wall or the
    /// obstacle's surface + φ) over the nodes with a distance, exact where the surface
    /// faces the wall squarely. `None` without walls or obstacles.
    pub fn wall_gap(&self, domain: &Domain, obstacles: &[Surface]) -> Option<f64> {
        let n = [domain.extent(0) as f64, domain.extent(1) as f64];
        let b = domain.boundaries;
        let walls: Vec<(usize, f64)> = [
            (b.left, 0, 0.0),
            (b.right, 0, n[0]),
            (b.bottom, 1, 0.0),
            (b.top, 1, n[1]),
        ]
        .into_iter()
        .filter(|(side, _, _)| side.is_wall())
        .map(|(_, axis, at)| (axis, at))
        .collect();
        let obstacles: Vec<&Surface> = self.other_obstacles(obstacles).collect();
        if walls.is_empty() && obstacles.is_empty() {
            return None;
        }
        let mut gap = f64::INFINITY;
        for k in (0..self.layer.len()).filter(|&k| self.layer[k] != NO_LAYER) {
            let x = self.position(k);
            for &(axis, at) in &walls {
                gap = gap.min((x[axis] - at).abs() + self.phi[k]);
            }
            if !obstacles.is_empty() {
                let at = grid_position(domain, x);
                for surface in &obstacles {
                    gap = gap.min(surface.shape.signed_distance(at) + self.phi[k]);
                }
            }
        }
        gap.is_finite().then_some(gap)
    }

    /// The H-weighted mean of the fluid's velocity `u` over the body (lattice units):
    /// the body's velocity.
    pub fn mean_velocity(&self, domain: &Domain, u: [&[f64]; 2]) -> [f64; 2] {
        let (mut area, mut m) = (0.0, [0.0; 2]);
        self.for_each_run(domain, |k, g, len| {
            for n in 0..len {
                let h = smoothed_heaviside(self.phi[k + n], self.blur);
                area += h;
                m[0] += h * u[0][g + n];
                m[1] += h * u[1][g + n];
            }
        });
        let a = if area > 0.0 { area } else { 1.0 };
        [m[0] / a, m[1] / a]
    }

    /// The body's density over the fluid's.
    pub fn density(&self) -> f64 {
        self.density
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_bodies_facing_along_x_push_apart_along_x_only() {
        // p on the left (φ_p rises with x), q on the right (φ_q falls with x); a face
        // between them, both at φ = 0.5.
        let p = [0.0, 1.0, 0.0, 0.0, 1.0, 1.0];
        let q = [1.0, 0.0, 1.0, 1.0, 0.0, 0.0];
        let [sxx, sxy, syy] = face_contact_stress([p, q], true, 1.0, 1.5).unwrap();
        // Compressive along the line of centres, tensile across: the node on p's side
        // gets sxx < 0 (pushed to −x), the one on q's side −sxx > 0.
        let c = 0.5 * (1.0 - 0.5 / 1.5);
        assert!(
            (sxx + 0.5 * c).abs() < 1e-15 && sxy.abs() < 1e-15 && (syy - 0.5 * c).abs() < 1e-15
        );
        // Beyond either blur zone: nothing.
        let far = [2.0, 3.0, 2.0, 2.0, 3.0, 3.0];
        assert!(face_contact_stress([far, q], true, 1.0, 1.5).is_none());
    }
}
