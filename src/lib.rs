//! lbrmt: 2D fluid–structure interaction with the lattice-Boltzmann reference map
//! technique (LB-RMT) on one fixed grid. See `SPEC.md` for what is computed.
//!
//! So far: the D2Q9 BGK fluid with Guo forcing, computed by the scalar reference passes
//! of [`lbrmt_kernels::reference`], with periodic, bounce-back and moving-wall boundaries.
//!
//! ```
//! use lbrmt::{Boundaries, Config, Forcing, Simulation};
//!
//! let mut config = Config::new(8, 16, 0.8);
//! config.boundaries = Boundaries::channel();
//! config.forcing = Forcing::Uniform([1e-6, 0.0]);
//! let mut sim = Simulation::new(config)?;
//! sim.run(100);
//! assert!(sim.ux().at(4, 8) > 0.0);
//! # Ok::<(), lbrmt::Error>(())
//! ```

#![deny(missing_docs)]

pub mod bench;
pub mod boundary;
pub mod checkpoint;
pub mod config;
pub mod convergence;
pub mod error;
pub mod info;
pub mod lattice;
pub mod output;
pub mod scenario;
pub mod simulation;
pub mod solid;
mod step;
pub mod team;
pub mod tiles;
pub mod units;

/// The README's examples are compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
mod readme {}

pub use boundary::{Boundaries, Side};
pub use config::{Config, Forcing, Initial};
pub use error::{Error, Result};
pub use lbrmt_kernels::{Specialisation, Variant};
pub use simulation::{BodyFields, Grid, Simulation};
pub use solid::{Anchor, Body, BodyShape};
