//! The coupled step with the in-place kernel, overlapped with the fluid away from the
//! bodies.
//!
//! The LB update of a grid row that no body's force can reach (beyond the rows next to
//! nodes within the blur, widened for one step's motion: `WindowedBody::grid_rows`)
//! takes the driving force, known before the solid step
//! begins; and the solid step, once it has read the fluid's velocity, reads nothing of
//! the lattice (an unanchored body's). So those rows are the team's background work
//! ([`Team::with_background`]) while the leader resets the force, moves the bodies and
//! puts their force on the grid: the solid step's serial parts (the band, the window's
//! bookkeeping) then keep the other core busy with fluid instead of idle. The remaining
//! rows are updated once their force is on the grid: the face pass puts each row's
//! force there as it finishes it (whichever member computed the row), and with a single
//! body a helper done with the free rows takes the busy ones whose force is final while
//! the pass goes on. Each row is computed by the same code whenever it runs, so the
//! results are bit-identical to the plain sequence's (`tests/overlap.rs`).

use super::phases::{Phase, timed};
use super::{Runs, Simulation, relabel, reset_force};
use crate::error::Result;
use crate::lattice::HALO;
use crate::step::{InPlacePlan, InPlaceStep, MomentRows, RowForce};
use crate::team::{Join, Team};
use crate::tiles::{TileRows, Tiling, field_rows};
use lbrmt_kernels::Specialisation;
use lbrmt_kernels::fused::Width;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

impl Simulation {
    /// Whether [`Simulation::overlapped_half`] can take the step: every body is in a
    /// window and has no anchor (whose pull would read the density mid-step) and the
    /// fluid's density (the overlapped rows carry no excess density). (A lone thread
    /// has nothing to overlap, and takes the plain sequence.)
    pub(super) fn can_overlap(&self) -> bool {
        // One body, free, of the fluid's density, and nothing for it to touch: the
        // overlapped step has no place for the other bodies' contact, wall repulsion or
        // the excess density, nor for the density relaxation.
        self.solids.len() == 1
            && !self.contact.walls
            && self
                .solids
                .iter()
                .all(|w| !w.is_anchored() && !w.has_own_density() && w.density_relaxation() == 0.0)
    }

    /// The solid step and then one in-place half step of kind `kind`, with the rows away
    /// from the bodies updated during the solid step. On a body's failure the rows
    /// updated by then have taken this step and the others have not.
    pub(super) fn overlapped_half(
        &mut self,
        team: &Team,
        width: Width,
        specialisation: Specialisation,
        kind: InPlaceStep,
    ) -> Result<()> {
        let domain = self.domain();
        let shape = domain.shape;
        let driving = self.driving;
        // The force is for the coming step, n = steps + 1 (SPEC §4: θ at t = n).
        let time = (self.steps + 1) as f64;
        // What reads the lattice comes first: the advection velocity, and which rows
        // the bodies' force may reach.
        let mut busy = vec![false; shape.ny];
        {
            let (u, _) = self.lattice.velocity_and_force_mut();
            for w in &mut self.solids {
                w.gather_velocity(&domain, u, team);
                w.grid_rows(&domain, &mut busy);
            }
        }
        if self.solid_labels.iter().any(Option::is_some) {
            self.coefficients.uniform_omega = None;
        }
        let plan = InPlacePlan::new(
            self.lattice.perm(),
            kind,
            (self.level, width, specialisation),
            (self.boundaries.periodic_x(), MomentRows::All),
        );
        let view = self.lattice.in_place_view();
        let (fx, fy, labels) = (view.fx, view.fy, view.labels);
        // One slot per grid row (a tile of height 1): rows are taken by index, so that
        // the few hundred bytes of slices per row are not moved about. The grid is cut
        // into them by whoever first takes a row, usually the helper with its first
        // background row, so that the leader starts on the bodies at once.
        let uncut = Mutex::new(Some((view.arrays, (view.rho, view.ux, view.uy))));
        let rows: OnceLock<Vec<Mutex<Option<TileRows>>>> = OnceLock::new();
        let take = |j: usize| {
            let rows = rows.get_or_init(|| {
                timed(Phase::RowSplit, || {
                    let (arrays, fields) = uncut
                        .lock()
                        .expect("the grid is cut whole")
                        .take()
                        .expect("the grid is cut once");
                    let rows = plan.tiles(arrays, fields, shape, &Tiling::new(1, shape.ny));
                    rows.into_iter().map(|r| Mutex::new(Some(r))).collect()
                })
            });
            rows[j].lock().expect("rows are taken whole").take()
        };
        let free: Vec<usize> = (0..shape.ny).filter(|&j| !busy[j]).collect();
        let next_free = AtomicUsize::new(0);
        let busy_rows: Vec<usize> = (0..shape.ny).filter(|&j| busy[j]).collect();
        let next_busy = AtomicUsize::new(0);
        let coefficients = &self.coefficients;
        let windowed = self.solids.len();
        // A busy row may go ahead once its force is final: with one body, as soon as the
        // face pass has finished its row; with several (whose forces add up in a row) or
        // with solid labels (which change after the solid step), only after the step.
        let early = windowed == 1 && self.solid_labels.iter().all(Option::is_none);
        let ready: Vec<AtomicBool> = (0..shape.ny).map(|_| AtomicBool::new(false)).collect();
        let solids = &mut self.solids;
        let forced_before = self.forced.take();
        // The grid's force row by row, once the leader has set it back to the driving
        // force: each body's face pass adds its rows as it finishes them.
        type ForceRow<'a> = Mutex<[&'a mut [f64]; 2]>;
        let force_rows: OnceLock<Vec<ForceRow>> = OnceLock::new();
        let mut whole_force = Some([fx, fy]);
        let busy_row = |j: usize, labels: &[u8]| {
            let rows = force_rows
                .get()
                .expect("the force is cut before any row is busy");
            let force = rows[j].lock().expect("a row's force is written whole");
            let [fx, fy] = &*force;
            if let Some(row) = take(j) {
                let force = RowForce::Rows([&**fx, &**fy]);
                plan.update(row, shape, coefficients, force, labels);
            }
        };
        let sink = |j: usize, runs: &[(usize, usize, usize)], [wx, wy]: [&[f64]; 2]| {
            let rows = force_rows
                .get()
                .expect("the force is cut before the bodies move");
            {
                let mut force = rows[j].lock().expect("a row's force is written whole");
                let [fx, fy] = &mut *force;
                for &(a, gi, len) in runs {
                    let g = HALO + gi;
                    for (f, add) in [(&mut **fx, wx), (&mut **fy, wy)] {
                        for (f, &v) in f[g..g + len].iter_mut().zip(&add[a..a + len]) {
                            *f += v;
                        }
                    }
                }
            }
            if early {
                ready[j].store(true, Ordering::Release);
            }
        };
        // The free rows take the driving force without reading the grid's, which the
        // leader meanwhile sets back to it and then gives the bodies' force; then the
        // busy rows whose force is final, in row order.
        let moved = {
            let labels = &*labels;
            let background = || {
                if let Some(&j) = free.get(next_free.fetch_add(1, Ordering::Relaxed)) {
                    if let Some(row) = take(j) {
                        plan.update(row, shape, coefficients, RowForce::Known(driving), labels);
                    }
                    return true;
                }
                let n = next_busy.load(Ordering::Acquire);
                let Some(&j) = busy_rows.get(n).filter(|_| early) else {
                    return false;
                };
                // Not final yet: the caller comes back (and joins any pass that does not
                // yield to the background meanwhile).
                if !ready[j].load(Ordering::Acquire)
                    || next_busy
                        .compare_exchange(n, n + 1, Ordering::AcqRel, Ordering::Relaxed)
                        .is_err()
                {
                    std::hint::spin_loop();
                    return true;
                }
                busy_row(j, labels);
                true
            };
            team.with_background(&background, || -> Result<Runs> {
                let [fx, fy] = whole_force.take().expect("the force is taken once");
                let mut forced = timed(Phase::ForceReset, || {
                    reset_force(forced_before, [&mut *fx, &mut *fy], &domain, driving)
                });
                let [rows_x, rows_y] = [fx, fy].map(|f| field_rows(f, shape));
                let rows = rows_x
                    .into_iter()
                    .zip(rows_y)
                    .map(|(x, y)| Mutex::new([x, y]));
                if force_rows.set(rows.collect()).is_err() {
                    unreachable!("the force is cut once");
                }
                for w in solids.iter_mut() {
                    w.move_body(&domain, team)?;
                    w.window_force(&domain, (driving, None, time), team, Some(&sink))?;
                    w.forced_nodes(&domain, &mut forced, &busy)?;
                }
                Ok(forced)
            })
        };
        self.forced = Some(moved?);
        timed(Phase::Relabel, || {
            relabel(
                solids,
                &self.solid_labels,
                &mut self.labelled,
                labels,
                &domain,
            )
        });
        // The rows left, in order: the busy ones not taken early and the free ones not
        // taken.
        let done = next_free.load(Ordering::Relaxed).min(free.len());
        let early_rows = next_busy.load(Ordering::Relaxed).min(busy_rows.len());
        let mut pending: Vec<usize> = busy_rows[early_rows..].to_vec();
        pending.extend_from_slice(&free[done..]);
        pending.sort_unstable();
        // From both ends: the leader's rows from the bottom, the helpers' from the top.
        let labels = &*labels;
        timed(Phase::RemainingRows, || {
            team.run_from_both_ends(pending.len(), Join::Now, |k| {
                let j = pending[k];
                if busy[j] {
                    busy_row(j, labels);
                } else if let Some(row) = take(j) {
                    // A free row's force is the driving force at every node.
                    plan.update(row, shape, coefficients, RowForce::Known(driving), labels);
                }
            })
        });
        drop(force_rows);
        drop(rows);
        timed(Phase::Boundaries, || self.in_place_boundaries(kind));
        self.step_done();
        Ok(())
    }
}
