//! The obstacles' forces step by step, kept for the run's outputs (`forces.csv`): a
//! frame every few thousand steps is too coarse for a shedding period or for the mean
//! of a force that rings with the channel's sound waves.

use super::*;

/// The force on every obstacle at every `every`-th step, the latest [`FORCE_LOG_LIMIT`]
/// entries.
#[derive(Clone, Debug, Default)]
pub(crate) struct ForceLog {
    every: u64,
    entries: std::collections::VecDeque<(u64, Vec<[f64; 2]>)>,
}

/// The most entries kept: the oldest go first (a run's outputs read the log every
/// frame, far more often).
pub const FORCE_LOG_LIMIT: usize = 1 << 20;

impl Simulation {
    /// Logs the obstacles' forces every `every` steps from now on (0: stop), for
    /// [`Simulation::obstacle_force_log`].
    pub fn log_obstacle_forces(&mut self, every: u64) {
        self.force_log.every = every;
    }

    /// The logged forces: (step, the force on each obstacle at that step, lattice units),
    /// oldest first.
    pub fn obstacle_force_log(&self) -> impl Iterator<Item = (u64, &[[f64; 2]])> {
        self.force_log
            .entries
            .iter()
            .map(|(s, f)| (*s, f.as_slice()))
    }

    /// Counts a step done, and logs the obstacles' forces if it is one to log.
    pub(super) fn step_done(&mut self) {
        self.steps += 1;
        let log = &mut self.force_log;
        if log.every == 0 || !self.steps.is_multiple_of(log.every) {
            return;
        }
        if let Some(links) = &self.obstacles {
            if log.entries.len() == FORCE_LOG_LIMIT {
                log.entries.pop_front();
            }
            let forces = (0..links.count()).filter_map(|k| links.force(k)).collect();
            log.entries.push_back((self.steps, forces));
        }
    }
}
