//! A window's force written to the grid: the runs of grid nodes it covers, and the
//! rows an overlapped step must leave until the force is final.

use super::*;
use crate::simulation::row_blocks::within;

impl WindowedBody {
    /// The window's own rows (without a spanned axis's images) and their runs of span
    /// nodes on the grid (one, or two where the window wraps around a periodic side).
    pub(super) fn plan_scatter(&self, domain: &Domain, work: &mut Work) {
        let w = self.size[0];
        let owned = |axis: usize| {
            if self.span[axis] {
                self.images as usize..self.size[axis] - self.images as usize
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

    /// The runs of grid nodes [`WindowedBody::add_force_within`] writes, appended to
    /// `forced` in its order, without writing them (a [`RowSink`] did); each row checked
    /// against `allowed` as there.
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
    pub(super) fn check_rows(&self, allowed: &[bool]) -> Result<()> {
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
    pub(super) fn for_each_run(&self, domain: &Domain, mut f: impl FnMut(usize, usize, usize)) {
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

    /// Appends the grid runs `(first node, length)` of this step's scatter plan to `out`:
    /// every node where the body has H > 0 lies in them.
    pub(crate) fn grid_runs(&self, domain: &Domain, out: &mut Vec<(usize, usize)>) {
        self.for_each_run(domain, |_, g, len| out.push((g, len)));
    }

    /// Whether the body's density differs from the fluid's (SPEC §9).
    pub fn has_own_density(&self) -> bool {
        self.density != 1.0
    }

    /// Finds the body's excess density λ (ρ_s/ρ_f − 1) (SPEC §9) at the nodes of this
    /// step's scatter plan (every node with H > 0 is in it), for
    /// [`WindowedBody::add_excess_and_weight_within`]: the part that reads the body only,
    /// so that the bodies can take it on their own threads.
    ///
    /// λ = H (φ): SPEC's λ_q = H_q / max(1, Σ H) is H_q wherever the bodies' surfaces
    /// are a node or more apart, which contact keeps them (ΣH stays below 0.7 there).
    pub fn weigh_excess(&mut self, domain: &Domain) {
        let rise = self.density - 1.0;
        let mut excess = std::mem::take(&mut self.work.excess);
        excess.clear();
        self.for_each_run(domain, |k, _, len| {
            excess.extend(
                self.phi[k..k + len]
                    .iter()
                    .map(|&phi| smoothed_heaviside(phi, self.blur) * rise),
            );
        });
        self.work.excess = excess;
    }

    /// Adds the excess density of [`WindowedBody::weigh_excess`] to the grid's `excess`,
    /// and its weight in the fluid, the buoyancy-corrected λ (ρ_s/ρ_f − 1) g, to the
    /// force `f` (SPEC §9), at the nodes of `block` (a range of grid indices; each part
    /// starts at its first node), so that after [`WindowedBody::add_force_within`] both
    /// cover the runs the force does.
    pub fn add_excess_and_weight_within(
        &self,
        domain: &Domain,
        block: &std::ops::Range<usize>,
        excess: &mut [f64],
        [fx, fy]: [&mut [f64]; 2],
        gravity: [f64; 2],
    ) {
        let weighed = gravity != [0.0; 2];
        let mut offset = 0;
        self.for_each_run(domain, |_, g, len| {
            let values = &self.work.excess[offset..offset + len];
            offset += len;
            let Some((from, to)) = within(block, g, len) else {
                return;
            };
            let values = &values[from - g..to - g];
            let part = from - block.start..to - block.start;
            for (x, &e) in excess[part.clone()].iter_mut().zip(values) {
                *x += e;
            }
            if weighed {
                for (f, &e) in fx[part.clone()].iter_mut().zip(values) {
                    *f += e * gravity[0];
                }
                for (f, &e) in fy[part].iter_mut().zip(values) {
                    *f += e * gravity[1];
                }
            }
        });
    }

    /// Adds the force of [`WindowedBody::window_force`] to the grid's `f` at the nodes
    /// of `block` (a range of grid indices; each part starts at its first node) that the
    /// window's row spans cover: [`WindowedBody::grid_runs`] lists them.
    pub fn add_force_within(
        &self,
        domain: &Domain,
        block: &std::ops::Range<usize>,
        f: [&mut [f64]; 2],
    ) {
        let force = &self.work.force;
        let [fx, fy] = f;
        self.for_each_run(domain, |k, g, len| {
            let Some((from, to)) = within(block, g, len) else {
                return;
            };
            let window = k + from - g..k + to - g;
            let part = from - block.start..to - block.start;
            for (f, add) in [&mut *fx, &mut *fy].into_iter().zip(force) {
                for (f, &v) in f[part.clone()].iter_mut().zip(&add[window.clone()]) {
                    *f += v;
                }
            }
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
    pub(super) fn within_blur(&self, b: usize, beyond: f64) -> bool {
        let w = self.size[0];
        let level = self.blur + beyond;
        self.phi[b * w..(b + 1) * w]
            .iter()
            .zip(&self.layer[b * w..(b + 1) * w])
            .any(|(&p, &l)| l != NO_LAYER && (p < level || p.is_nan()))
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
            level: lbrmt_kernels::Level::detected(),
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
