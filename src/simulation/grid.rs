//! Read-only views of a simulation's fields.

use crate::lattice::Shape;

/// A body's displacement and level set on the grid, row-major (`j * nx + i`), NaN where
/// the body has no d (beyond its band).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyFields {
    /// d = x − ξ, x and y components.
    pub displacement: [Vec<f64>; 2],
    /// φ = φ₀(ξ): negative inside the body; in the band, the distance to the interface.
    pub level_set: Vec<f64>,
}

/// A read-only view of one per-node field over the interior nodes.
#[derive(Clone, Copy, Debug)]
pub struct Grid<'a> {
    pub(super) data: &'a [f64],
    pub(super) shape: Shape,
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

    /// The whole array the view reads, without a copy: node (i, j) is
    /// `data[first + j * stride + i]` (the rest is halo and padding). Borrowed from the
    /// simulation, so valid until it next steps.
    pub fn raw(&self) -> (&'a [f64], usize, usize) {
        (self.data, self.shape.idx(0, 0), self.shape.stride)
    }

    /// Sum over the interior nodes.
    pub fn sum(&self) -> f64 {
        (0..self.shape.ny)
            .map(|j| self.row(j).iter().sum::<f64>())
            .sum()
    }
}
