//! `Simulation`: a validated configuration, its lattice, and the time loop.

use crate::boundary::{Boundaries, fill_ghosts};
use crate::config::{Config, Forcing, Initial, check_field, check_labels};
use crate::error::{Result, finite};
use crate::lattice::{Field, Lattice, Shape};
use crate::step::{Coefficients, initialise, reference_step};
use lbrmt_kernels::Variant;

/// A read-only view of one per-node field over the interior nodes.
#[derive(Clone, Copy, Debug)]
pub struct Grid<'a> {
    data: &'a [f64],
    shape: Shape,
}

impl<'a> Grid<'a> {
    /// Nodes along x.
    pub fn nx(&self) -> usize {
        self.shape.nx
    }

    /// Nodes along y.
    pub fn ny(&self) -> usize {
        self.shape.ny
    }

    /// The value at interior node `(i, j)`, `i < nx`, `j < ny`.
    pub fn at(&self, i: usize, j: usize) -> f64 {
        assert!(
            i < self.shape.nx && j < self.shape.ny,
            "node ({i}, {j}) is outside the grid"
        );
        self.data[self.shape.idx(i as isize, j as isize)]
    }

    /// The interior nodes of row `j`, contiguous.
    pub fn row(&self, j: usize) -> &'a [f64] {
        assert!(j < self.shape.ny, "row {j} is outside the grid");
        &self.data[self.shape.row(j as isize)]
    }

    /// Every interior value, row-major (`index = j * nx + i`).
    pub fn to_vec(&self) -> Vec<f64> {
        (0..self.shape.ny)
            .flat_map(|j| self.row(j).iter().copied())
            .collect()
    }

    /// Sum over the interior nodes.
    pub fn sum(&self) -> f64 {
        (0..self.shape.ny)
            .map(|j| self.row(j).iter().sum::<f64>())
            .sum()
    }
}

/// Writes `value(n)` at every interior node, `n` counting row-major (`j * nx + i`).
fn fill_interior<T>(data: &mut [T], shape: Shape, value: impl Fn(usize) -> T) {
    for j in 0..shape.ny {
        for (k, at) in shape.row(j as isize).enumerate() {
            data[at] = value(j * shape.nx + k);
        }
    }
}

/// A running simulation.
#[derive(Clone, Debug)]
pub struct Simulation {
    lattice: Lattice,
    boundaries: Boundaries,
    coefficients: Coefficients,
    kernel: Variant,
    steps: u64,
}

impl Simulation {
    /// Validates `config`, allocates the lattice and builds the initial state of SPEC §4
    /// (post-collision at t = 0, ghosts filled).
    pub fn new(config: Config) -> Result<Self> {
        config.validate()?;
        let mut lattice = Lattice::new(config.nx, config.ny);
        let shape = lattice.shape();
        match &config.initial {
            Initial::Uniform { rho, u } => {
                fill_interior(lattice.field_mut(Field::Rho), shape, |_| *rho);
                fill_interior(lattice.field_mut(Field::Ux), shape, |_| u[0]);
                fill_interior(lattice.field_mut(Field::Uy), shape, |_| u[1]);
            }
            Initial::Fields { rho, ux, uy } => {
                fill_interior(lattice.field_mut(Field::Rho), shape, |n| rho[n]);
                fill_interior(lattice.field_mut(Field::Ux), shape, |n| ux[n]);
                fill_interior(lattice.field_mut(Field::Uy), shape, |n| uy[n]);
            }
        }
        let mut omega = vec![1.0 / config.tau];
        omega.extend(config.materials.iter().map(|tau| 1.0 / tau));
        let mut sim = Simulation {
            lattice,
            boundaries: config.boundaries,
            coefficients: Coefficients {
                uniform_force: None,
                omega,
            },
            kernel: config.kernel,
            steps: 0,
        };
        sim.store_forcing(&config.forcing);
        if !config.labels.is_empty() {
            sim.store_labels(&config.labels);
        }
        initialise(&mut sim.lattice, &sim.coefficients);
        fill_ghosts(&mut sim.lattice, &sim.boundaries);
        Ok(sim)
    }

    fn store_forcing(&mut self, forcing: &Forcing) {
        let shape = self.lattice.shape();
        self.coefficients.uniform_force = match forcing {
            Forcing::Uniform(f) => {
                fill_interior(self.lattice.field_mut(Field::Fx), shape, |_| f[0]);
                fill_interior(self.lattice.field_mut(Field::Fy), shape, |_| f[1]);
                Some(*f)
            }
            Forcing::Field { fx, fy } => {
                fill_interior(self.lattice.field_mut(Field::Fx), shape, |n| fx[n]);
                fill_interior(self.lattice.field_mut(Field::Fy), shape, |n| fy[n]);
                None
            }
        };
    }

    /// Replaces the force density used from the next step on.
    pub fn set_forcing(&mut self, forcing: &Forcing) -> Result<()> {
        let nodes = self.nx() * self.ny();
        match forcing {
            Forcing::Uniform([fx, fy]) => {
                finite("force.x", *fx)?;
                finite("force.y", *fy)?;
            }
            Forcing::Field { fx, fy } => {
                check_field("force.x", fx, nodes, finite)?;
                check_field("force.y", fy, nodes, finite)?;
            }
        }
        self.store_forcing(forcing);
        Ok(())
    }

    /// Sets each node's material label (row-major, `nx * ny` values): 0 is the fluid,
    /// `k ≥ 1` relaxes with `materials[k − 1]` of the configuration.
    pub fn set_labels(&mut self, labels: &[u8]) -> Result<()> {
        let shape = self.lattice.shape();
        check_labels(
            labels,
            shape.nx * shape.ny,
            self.coefficients.omega.len() - 1,
        )?;
        self.store_labels(labels);
        Ok(())
    }

    fn store_labels(&mut self, labels: &[u8]) {
        let shape = self.lattice.shape();
        fill_interior(self.lattice.labels_mut(), shape, |n| labels[n]);
    }

    /// Advances one time step.
    pub fn step(&mut self) {
        match self.kernel {
            Variant::Reference => reference_step(&mut self.lattice, &self.coefficients),
        }
        fill_ghosts(&mut self.lattice, &self.boundaries);
        self.steps += 1;
    }

    /// Advances `n` time steps.
    pub fn run(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Steps taken since t = 0.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Nodes along x.
    pub fn nx(&self) -> usize {
        self.lattice.shape().nx
    }

    /// Nodes along y.
    pub fn ny(&self) -> usize {
        self.lattice.shape().ny
    }

    /// The kernel variant computing the steps.
    pub fn kernel(&self) -> Variant {
        self.kernel
    }

    fn grid(&self, field: Field) -> Grid<'_> {
        Grid {
            data: self.lattice.field(field),
            shape: self.lattice.shape(),
        }
    }

    /// Density of the last step.
    pub fn rho(&self) -> Grid<'_> {
        self.grid(Field::Rho)
    }

    /// Velocity (x) of the last step: `ρu = Σ f c + F/2`.
    pub fn ux(&self) -> Grid<'_> {
        self.grid(Field::Ux)
    }

    /// Velocity (y) of the last step.
    pub fn uy(&self) -> Grid<'_> {
        self.grid(Field::Uy)
    }

    /// Total mass Σ ρ over the interior nodes.
    pub fn total_mass(&self) -> f64 {
        self.rho().sum()
    }

    /// Total momentum Σ ρu over the interior nodes.
    pub fn total_momentum(&self) -> [f64; 2] {
        let (rho, ux, uy) = (self.rho(), self.ux(), self.uy());
        let mut p = [0.0; 2];
        for j in 0..self.ny() {
            for ((r, u), v) in rho.row(j).iter().zip(ux.row(j)).zip(uy.row(j)) {
                p[0] += r * u;
                p[1] += r * v;
            }
        }
        p
    }

    /// The lattice, for inspection of populations and layout.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }
}
