//! Soft solids by the reference map technique (SPEC §4).
//!
//! A body's state is its displacement d = x − ξ, advected with the fluid; its stress
//! enters the fluid as the force density ∇·σ. So far only a body that fills the whole
//! periodic domain is supported (the shear wave of SPEC §6): it needs no level set, band
//! or window. Bodies with a shape, a band and a window that follows them come next.

pub mod band;
mod coupling;
mod shape;
pub mod stability;

pub(crate) use coupling::SolidState;
pub use shape::{BodyShape, STAR_POINTS};

use crate::boundary::Boundaries;
use crate::config::check_tau;
use crate::error::{Error, Result};
use lbrmt_kernels::stress::Material;

/// A body: its reference shape, material and initial displacement.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Where the body is in its reference configuration.
    pub shape: BodyShape,
    /// Shear modulus G and bulk modulus κ, per unit density, in lattice units.
    pub material: Material,
    /// Relaxation time of the solid's nodes; `None` uses the fluid's (SPEC erratum 1: the
    /// thesis's τ_s = τ_f + ½ doubles the solid's viscosity at τ = 1).
    pub tau: Option<f64>,
    /// The displacement d = x − ξ at t = 0, row-major (`j * nx + i`), x and y
    /// components; `None` starts from ξ = x.
    pub initial_displacement: Option<[Vec<f64>; 2]>,
    /// Filter the advection velocity (SPEC §4 step 1; on by default). Off only to show
    /// why it is there: without it the grid-scale mode grows by 1 + 2(κ + 4G/3) per
    /// step and the solid blows up.
    pub filter_velocity: bool,
}

impl Body {
    /// A body filling the whole periodic domain, undeformed.
    pub fn whole_domain(shear_modulus: f64, bulk_modulus: f64) -> Self {
        Body {
            shape: BodyShape::WholeDomain,
            material: Material {
                shear_modulus,
                bulk_modulus,
            },
            tau: None,
            initial_displacement: None,
            filter_velocity: true,
        }
    }
}

/// Checks the bodies of a configuration.
pub(crate) fn validate(bodies: &[Body], boundaries: &Boundaries, nodes: usize) -> Result<()> {
    for (k, body) in bodies.iter().enumerate() {
        let name = |field: &str| format!("bodies[{k}].{field}");
        let m = body.material;
        for (field, v) in [
            ("shear_modulus", m.shear_modulus),
            ("bulk_modulus", m.bulk_modulus),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::out_of_range(
                    name(field),
                    v,
                    "must be a finite number ≥ 0",
                ));
            }
        }
        if let Some(tau) = body.tau {
            check_tau(&name("tau"), tau)?;
        }
        if let Some(d) = &body.initial_displacement {
            for (c, comp) in d.iter().enumerate() {
                crate::config::check_field(
                    &name(&format!("initial_displacement[{c}]")),
                    comp,
                    nodes,
                    crate::error::finite,
                )?;
            }
        }
        body.shape.validate(&name("shape"))?;
        match body.shape {
            BodyShape::Rectangle { .. }
            | BodyShape::Disc { .. }
            | BodyShape::Star { .. }
            | BodyShape::Polygon { .. } => {
                return Err(Error::out_of_range(
                    name("shape"),
                    format!("{:?}", body.shape)
                        .split_whitespace()
                        .next()
                        .unwrap_or("a shape"),
                    "only a body that fills the whole periodic domain is supported so far \
                     (bodies with a shape need the level set and band, not built yet)",
                ));
            }
            BodyShape::WholeDomain => {
                if !(boundaries.periodic_x() && boundaries.periodic_y()) {
                    return Err(Error::Conflict {
                        first: format!("{} = whole domain", name("shape")),
                        second: "a domain with walls".into(),
                        why: "a body can fill the whole domain only if it is periodic in x and y"
                            .into(),
                    });
                }
                if bodies.len() > 1 {
                    return Err(Error::out_of_range(
                        "bodies",
                        format!("{} bodies", bodies.len()),
                        "a body that fills the whole domain must be the only one",
                    ));
                }
            }
        }
    }
    Ok(())
}
