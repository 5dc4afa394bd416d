//! The coupled step with the in-place kernel, overlapped with the fluid away from the
//! bodies.
//!
//! The LB update of a grid row that no body's force can reach (beyond the band's rows,
//! widened for one step's motion) takes the driving force, known before the solid step
//! begins; and the solid step, once it has read the fluid's velocity, reads nothing of
//! the lattice (an unanchored body's). So those rows are the team's background work
//! ([`Team::with_background`]) while the leader resets the force, moves the bodies and
//! puts their force on the grid: the solid step's serial parts (the band, the window's
//! bookkeeping) then keep the other core busy with fluid instead of idle. The remaining
//! rows are updated once the force is on the grid. Each row is computed by the same
//! code whenever it runs, so the results are bit-identical to the plain sequence's
//! (`tests/overlap.rs`).

use super::{Simulation, relabel, reset_force};
use crate::boundary::{fill_ghosts_but_periodic_x, fold_after_stream};
use crate::error::Result;
use crate::solid::Solid;
use crate::solid::phases::{Phase, timed};
use crate::step::{InPlacePlan, InPlaceStep, RowForce};
use crate::team::{Join, Team};
use crate::tiles::{TileRows, Tiling};
use lbrmt_kernels::Specialisation;
use lbrmt_kernels::fused::Width;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

impl Simulation {
    /// Whether [`Simulation::overlapped_half`] can take the step: every body is in a
    /// window and has no anchor (whose pull would read the density mid-step). (A lone
    /// thread has nothing to overlap, and takes the plain sequence.)
    pub(super) fn can_overlap(&self) -> bool {
        !self.solids.is_empty()
            && self
                .solids
                .iter()
                .all(|s| matches!(s, Solid::Windowed(w) if !w.is_anchored()))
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
            for solid in &mut self.solids {
                if let Solid::Windowed(w) = solid {
                    w.gather_velocity(&domain, u, team);
                    w.grid_rows(&domain, &mut busy);
                }
            }
        }
        if self.solid_labels.iter().any(Option::is_some) {
            self.coefficients.uniform_omega = None;
        }
        let plan = InPlacePlan::new(
            self.lattice.perm(),
            kind,
            (width, specialisation),
            self.boundaries.periodic_x(),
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
        let coefficients = &self.coefficients;
        let solids = &mut self.solids;
        let forced_before = self.forced.take();
        // The free rows take the driving force without reading the grid's, which the
        // leader meanwhile sets back to it and then gives the bodies' force.
        let moved = {
            let labels = &*labels;
            let background = || {
                let Some(&j) = free.get(next_free.fetch_add(1, Ordering::Relaxed)) else {
                    return false;
                };
                if let Some(row) = take(j) {
                    plan.update(row, shape, coefficients, RowForce::Known(driving), labels);
                }
                true
            };
            team.with_background(&background, || -> Result<Vec<usize>> {
                let mut forced = timed(Phase::ForceReset, || {
                    reset_force(forced_before, [&mut *fx, &mut *fy], &domain, driving)
                });
                for solid in solids.iter_mut() {
                    if let Solid::Windowed(w) = solid {
                        w.move_body(&domain, team)?;
                        w.window_force(&domain, (driving, None, time), team)?;
                    }
                }
                for solid in solids.iter_mut() {
                    if let Solid::Windowed(w) = solid {
                        w.scatter(&domain, [&mut *fx, &mut *fy], &mut forced, Some(&busy));
                    }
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
        // The rows left, in order: the busy ones and the free ones not taken.
        let done = next_free.load(Ordering::Relaxed).min(free.len());
        let mut pending: Vec<usize> = (0..shape.ny).filter(|&j| busy[j]).collect();
        pending.extend_from_slice(&free[done..]);
        pending.sort_unstable();
        // From both ends: the leader's rows from the bottom, the helpers' from the top.
        let (fx, fy, labels) = (&*fx, &*fy, &*labels);
        timed(Phase::RemainingRows, || {
            team.run_from_both_ends(pending.len(), Join::Now, |k| {
                let j = pending[k];
                // A free row's force is the driving force at every node.
                let force = if busy[j] {
                    RowForce::Grid([fx, fy])
                } else {
                    RowForce::Known(driving)
                };
                if let Some(row) = take(j) {
                    plan.update(row, shape, coefficients, force, labels);
                }
            })
        });
        drop(rows);
        timed(Phase::Boundaries, || match kind {
            InPlaceStep::Stream => fold_after_stream(&mut self.lattice, &self.boundaries, true),
            InPlaceStep::Local => fill_ghosts_but_periodic_x(&mut self.lattice, &self.boundaries),
        });
        self.steps += 1;
        Ok(())
    }
}
