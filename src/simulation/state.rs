//! A simulation's whole state as bytes, for checkpoints: what continues a run bit for
//! bit in a simulation built from the same configuration.

use super::*;

impl Simulation {
    /// The state a checkpoint needs to continue this run bit for bit (the lattice with
    /// both buffers, the step, the forcing, the bodies), as bytes for
    /// [`Simulation::restore_state`].
    pub fn state(&self) -> Vec<u8> {
        let mut e = crate::checkpoint::Encoder::default();
        self.save_state(&mut e);
        e.into_bytes()
    }

    /// Continues from what [`Simulation::state`] gave, in a simulation built from the
    /// same configuration; bytes of another configuration, damaged or left over are
    /// refused with [`Error::Checkpoint`].
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<()> {
        let mut d = crate::checkpoint::Decoder::new(bytes);
        self.load_state(&mut d)?;
        d.finish()
    }

    pub(crate) fn save_state(&self, e: &mut crate::checkpoint::Encoder) {
        e.u64(self.steps);
        e.f64(self.driving[0]);
        e.f64(self.driving[1]);
        e.bool(self.coefficients.uniform_force.is_some());
        let f = self.coefficients.uniform_force.unwrap_or_default();
        e.f64(f[0]);
        e.f64(f[1]);
        e.bool(self.coefficients.uniform_omega.is_some());
        e.f64(self.coefficients.uniform_omega.unwrap_or_default());
        e.bool(self.forced.is_some());
        // Node by node, as before the runs: checkpoints keep their format.
        let nodes: Vec<usize> = (self.forced.iter().flatten())
            .flat_map(|&(g, len)| g..g + len)
            .collect();
        e.usizes(&nodes);
        e.usizes(&self.labelled.iter().map(|&(g, _)| g).collect::<Vec<_>>());
        e.bytes(&self.labelled.iter().map(|&(_, l)| l).collect::<Vec<_>>());
        self.lattice.save(e);
        e.usize(self.solids.len());
        for solid in &self.solids {
            solid.save(e);
        }
    }

    pub(crate) fn load_state(&mut self, d: &mut crate::checkpoint::Decoder) -> Result<()> {
        let steps = d.u64("the step")?;
        let driving = [d.f64("the driving force")?, d.f64("the driving force")?];
        let has_force = d.bool("the force flag")?;
        let force = [d.f64("the force")?, d.f64("the force")?];
        let has_omega = d.bool("the ω flag")?;
        let omega = d.f64("ω")?;
        let has_forced = d.bool("the forced flag")?;
        let forced = d.usizes("the forced nodes")?;
        let labelled_nodes = d.usizes("the labelled nodes")?;
        let labelled_labels = d.bytes("the labelled labels", Some(labelled_nodes.len()))?;
        let len = self.lattice.shape().len();
        if let Some(&g) = forced.iter().chain(&labelled_nodes).find(|&&g| g >= len) {
            return Err(Error::Checkpoint(format!(
                "node index {g} lies outside the grid"
            )));
        }
        self.lattice.load(d)?;
        let bodies = d.usize("the number of bodies")?;
        if bodies != self.solids.len() {
            return Err(Error::Checkpoint(format!(
                "{bodies} bodies where the case has {}",
                self.solids.len()
            )));
        }
        let domain = self.domain();
        for solid in &mut self.solids {
            solid.load(&domain, d)?;
        }
        self.steps = steps;
        self.driving = driving;
        self.coefficients.uniform_force = has_force.then_some(force);
        self.coefficients.uniform_omega = has_omega.then_some(omega);
        self.forced = has_forced.then(|| node_runs(&forced));
        self.labelled = labelled_nodes.into_iter().zip(labelled_labels).collect();
        self.failure = None;
        Ok(())
    }
}
