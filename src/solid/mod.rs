//! Soft solids by the reference map technique (SPEC §4).
//!
//! A body's state is its displacement d = x − ξ, advected with the fluid; its stress
//! enters the fluid as the force density ∇·σ. Every body lives in a window that follows
//! it (`window/`), with its level set and band; a body that fills the whole periodic
//! domain (the shear wave of SPEC §6) is a window spanning both periodic axes, all of it
//! solid, with no band.

mod advection;
pub(crate) mod band;
mod contact;
mod faces;
mod reinit;
mod rows;
pub(crate) mod shape;
mod stencils;
mod window;

pub use contact::Contact;
pub use shape::{BodyShape, STAR_POINTS};
pub(crate) use window::{Domain, WindowedBody, body_contact_forces, surface_gap};

use crate::boundary::Boundaries;
use crate::config::check_tau;
use crate::error::{Error, Result};
use lbrmt_kernels::stress::Material;

/// An anchor pulling a body's core toward a prescribed rigid rotation (SPEC §4): the
/// nodes whose reference position lies within `radius` of `center` feel
/// `F = ρ K H(|ξ − c| − r_p) (c + R(θ(t)) (ξ − c) − x)`, `θ(t) = A (1 − cos(2π t / T))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    /// The pivot c, in reference coordinates.
    pub center: [f64; 2],
    /// The pivot radius r_p.
    pub radius: f64,
    /// A: θ runs from 0 to 2A and back; A > 0 turns counter-clockwise first.
    pub amplitude: f64,
    /// T, in steps.
    pub period: f64,
}

/// The largest [`Body::damping`] per step: the explicit damping takes at most this
/// fraction of a node's velocity in one step, far from the 1 where it would reverse it.
pub const MAX_DAMPING: f64 = 0.1;

/// The factor s by which a body's G and κ (lattice units) are scaled so that, with the
/// bulk modulus ρ_s c_s² of the fluid it carries (its mass follows the map, so its
/// pressure resists the body's area change: `docs/method.md`, "The fluid in a body
/// stiffens it"), its plane-strain modulus is the material's:
/// 4 (sκ + ρ_s c_s²) sG / (s(κ + G) + ρ_s c_s²) = 4κG / (κ + G), the positive root of
/// κ s² + (ρ_s c_s² − κ) s − κ ρ_s c_s² / (κ + G) = 0, in (0, 1). `None` unless G, κ and
/// ρ_s are positive and finite.
pub(crate) fn fluid_bulk_scale(shear: f64, bulk: f64, density: f64) -> Option<f64> {
    let fluid = density * lbrmt_kernels::d2q9::CS2;
    if !([shear, bulk, fluid]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0))
    {
        return None;
    }
    let b = fluid - bulk;
    let c = bulk * fluid / (bulk + shear);
    Some((-b + (b * b + 4.0 * bulk * c).sqrt()) / (2.0 * bulk))
}

/// The anchor's stiffness K, per step² in lattice units (SPEC §4).
pub const ANCHOR_STIFFNESS: f64 = 0.01;

impl Anchor {
    /// Refuses non-finite values and a radius or period ≤ 0, naming `prefix.field`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        for (field, v, positive) in [
            ("center[0]", self.center[0], false),
            ("center[1]", self.center[1], false),
            ("radius", self.radius, true),
            ("amplitude", self.amplitude, false),
            ("period", self.period, true),
        ] {
            if !v.is_finite() || (positive && v <= 0.0) {
                let allowed = if positive {
                    "must be a finite number > 0"
                } else {
                    "must be finite"
                };
                return Err(Error::out_of_range(format!("{prefix}.{field}"), v, allowed));
            }
        }
        Ok(())
    }

    /// θ at step `t`.
    pub fn angle(&self, t: f64) -> f64 {
        self.amplitude * (1.0 - (2.0 * std::f64::consts::PI * t / self.period).cos())
    }
}

/// A body: its reference shape, material and initial displacement.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Where the body is in its reference configuration.
    pub shape: BodyShape,
    /// Shear modulus G and bulk modulus κ, per unit density, in lattice units.
    pub material: Material,
    /// The body's density over the fluid's, from [`MIN_DENSITY_RATIO`] to
    /// [`MAX_DENSITY_RATIO`]; 1 for a neutrally buoyant body. Other than 1, the fluid's
    /// equilibrium is shifted where the body is (SPEC §9).
    pub density: f64,
    /// Relaxation time of the solid's nodes (for a body with a shape, those with φ < 0,
    /// relabelled every step); `None` uses the fluid's (SPEC erratum 1: the thesis's
    /// τ_s = τ_f + ½ doubles the solid's viscosity at τ = 1).
    pub tau: Option<f64>,
    /// With `tau`: the body's τ also over its blur shell outside φ = 0 (0 ≤ φ < w,
    /// where H > 0), not only inside it. The shell carries the interface's stress; at
    /// the fluid's τ near ½ a thin stiff body there goes unstable (`docs/method.md`,
    /// "The blur shell's τ"). It makes the fluid within w of the body as viscous as the
    /// body, a set of nodes whose edge moves by whole rows: on FSI1 at 8 nodes across
    /// the beam the shell's width (not its τ) changes the tip by up to a factor of three
    /// (`docs/method.md`, "The grid holds FSI1's tip").
    pub tau_in_shell: bool,
    /// The fraction a of the gap between the fluid's density in the body and the one its
    /// map gives (ρ_rest/J) closed each step, from 0 (off) to 1: after each collision
    /// every solid node takes δρ = −a (ρ − ρ_rest/J), less the body's mean of it so
    /// that its mass is kept, as rest-weighted populations w_i δρ (no momentum). It ties
    /// the fluid's mass in a body to its map, which nothing else does (`docs/method.md`,
    /// "Tying the body's mass to its map"); a departure from SPEC.
    pub density_relaxation: f64,
    /// Mass-proportional damping c, per step, from 0 (off) to [`MAX_DAMPING`]: the
    /// force density −c ρ_s ū on the nodes wholly inside the body (H = 1), ū the
    /// advection velocity. A map at rest has ū = 0 at every node it advects, so the
    /// damping vanishes at a steady state and leaves it unchanged; on the way there it
    /// takes the beam's slow ringing out. Only for a clamped body ([`Body::clamped_to`]):
    /// a free body's steady motion would be damped too. A departure from SPEC for steady
    /// problems (`docs/method.md`, "Damping a steady structure").
    pub damping: f64,
    /// The displacement d = x − ξ at t = 0, row-major (`j * nx + i`), x and y
    /// components; `None` starts from ξ = x.
    pub initial_displacement: Option<[Vec<f64>; 2]>,
    /// Filter the advection velocity (SPEC §4 step 1; on by default). Off only to show
    /// why it is there: without it the grid-scale mode grows by 1 + 2(κ + 4G/3) per
    /// step and the solid blows up.
    pub filter_velocity: bool,
    /// Layers of the extrapolation band; `None`: ceil(w) + 3 (SPEC §4 step 4). A body
    /// stretched strongly needs more (the run stops with an error saying so).
    pub band_layers: Option<u8>,
    /// An anchor (rotors); `None` for a free body.
    pub anchor: Option<Anchor>,
    /// The obstacle (index into [`crate::Config::obstacles`]) the body is clamped to:
    /// d = 0 wherever the body overlaps it (SPEC §10); `None` for a free body.
    pub clamped_to: Option<usize>,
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
            density: 1.0,
            tau: None,
            tau_in_shell: false,
            density_relaxation: 0.0,
            damping: 0.0,
            initial_displacement: None,
            filter_velocity: true,
            band_layers: None,
            anchor: None,
            clamped_to: None,
        }
    }
}

/// A material point of a body whose displacement a run reports (SPEC §10: the tip of
/// Turek–Hron's beam).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probe {
    /// The body (index into [`crate::Config::bodies`]).
    pub body: usize,
    /// The point's reference position X, lattice units: inside the body or on its
    /// boundary.
    pub point: [f64; 2],
}

/// How far outside its body's reference shape a probe may lie (nodes): a point on the
/// boundary, such as a beam's tip, within rounding.
const PROBE_OUTSIDE: f64 = 0.5;

/// Checks the probes against the bodies.
pub(crate) fn validate_probes(probes: &[Probe], bodies: &[Body]) -> Result<()> {
    for (k, p) in probes.iter().enumerate() {
        let Some(body) = bodies.get(p.body) else {
            return Err(Error::out_of_range(
                format!("probes[{k}].body"),
                p.body,
                format!("must name one of the {} bodies (from 0)", bodies.len()),
            ));
        };
        let phi = body.shape.signed_distance(p.point).unwrap_or(0.0);
        if !(p.point.iter().all(|v| v.is_finite()) && phi <= PROBE_OUTSIDE) {
            return Err(Error::out_of_range(
                format!("probes[{k}].point"),
                format!(
                    "[{}, {}] ({phi:.3} nodes outside the body)",
                    p.point[0], p.point[1]
                ),
                format!(
                    "must lie in bodies[{}] or within {PROBE_OUTSIDE} nodes of its boundary",
                    p.body
                ),
            ));
        }
    }
    Ok(())
}

/// The most bodies a configuration may hold.
pub const MAX_BODIES: usize = 10_000;

/// The lightest body, over the fluid's density.
pub const MIN_DENSITY_RATIO: f64 = 0.5;
/// The densest body, over the fluid's density.
pub const MAX_DENSITY_RATIO: f64 = 10.0;

/// Checks the bodies of a configuration.
pub(crate) fn validate(bodies: &[Body], boundaries: &Boundaries, extent: [usize; 2]) -> Result<()> {
    let nodes = extent[0] * extent[1];
    if bodies.len() > MAX_BODIES {
        return Err(Error::out_of_range(
            "bodies",
            format!("{} bodies", bodies.len()),
            format!("at most {MAX_BODIES}"),
        ));
    }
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
        if !(MIN_DENSITY_RATIO..=MAX_DENSITY_RATIO).contains(&body.density) {
            return Err(Error::out_of_range(
                name("density"),
                body.density,
                format!(
                    "the body's density over the fluid's must be between {MIN_DENSITY_RATIO} and {MAX_DENSITY_RATIO}"
                ),
            ));
        }
        if let Some(tau) = body.tau {
            check_tau(&name("tau"), tau)?;
        }
        if let Some(a) = body.anchor {
            a.validate(&name("anchor"))?;
            if body.shape == BodyShape::WholeDomain {
                return Err(Error::out_of_range(
                    name("anchor"),
                    "given",
                    "a body that fills the domain cannot be anchored",
                ));
            }
        }
        if body.tau_in_shell && body.tau.is_none() {
            return Err(Error::out_of_range(
                name("tau_in_shell"),
                "true",
                "needs the body's own tau (the shell takes the body's τ)",
            ));
        }
        if !(0.0..=1.0).contains(&body.density_relaxation) {
            return Err(Error::out_of_range(
                name("density_relaxation"),
                body.density_relaxation,
                "must be between 0 (off) and 1 (the fraction of the gap closed each step)",
            ));
        }
        if !(0.0..=MAX_DAMPING).contains(&body.damping) {
            return Err(Error::out_of_range(
                name("damping"),
                body.damping,
                format!("must be between 0 (off) and {MAX_DAMPING} per step"),
            ));
        }
        if body.damping > 0.0 && body.clamped_to.is_none() {
            return Err(Error::out_of_range(
                name("damping"),
                body.damping,
                "applies to a clamped body only (clamped_to): a free body's steady motion would be damped too",
            ));
        }
        if let Some(layers) = body.band_layers
            && !(2..=32).contains(&layers)
        {
            return Err(Error::out_of_range(
                name("band_layers"),
                layers,
                "must be between 2 and 32",
            ));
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
                if body.initial_displacement.is_some() {
                    return Err(Error::out_of_range(
                        name("initial_displacement"),
                        "given",
                        "a body with a shape starts undeformed (ξ = x) for now",
                    ));
                }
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
    check_placement(bodies, boundaries, extent)?;
    Ok(())
}

/// Refuses a body that reaches beyond a wall by more than half a node, and two bodies
/// that overlap (a grid node inside both; along a periodic axis, through the edge too).
/// Bands and blur zones may overlap: contact keeps the bodies apart (SPEC §9).
fn check_placement(bodies: &[Body], boundaries: &Boundaries, extent: [usize; 2]) -> Result<()> {
    let n = extent.map(|n| n as f64);
    let periodic = [boundaries.periodic_x(), boundaries.periodic_y()];
    let boxes: Vec<_> = bodies.iter().map(|b| b.shape.bounding_box()).collect();
    let sides = [["left", "right"], ["bottom", "top"]];
    for (k, bb) in boxes.iter().enumerate() {
        let Some((lo, hi)) = bb else { continue };
        for axis in 0..2 {
            if periodic[axis] {
                continue;
            }
            let beyond = if lo[axis] < -0.5 {
                Some((sides[axis][0], lo[axis]))
            } else if hi[axis] > n[axis] + 0.5 {
                Some((sides[axis][1], hi[axis]))
            } else {
                None
            };
            if let Some((side, at)) = beyond {
                return Err(Error::out_of_range(
                    format!("bodies[{k}].shape"),
                    format!("reaching {at:.1} nodes along {}", ["x", "y"][axis]),
                    format!(
                        "the body reaches outside the domain [0, {}] across the {side} wall",
                        n[axis]
                    ),
                ));
            }
        }
    }
    let shapes: Vec<_> = bodies
        .iter()
        .map(|b| shape::PreparedShape::new(&b.shape))
        .collect();
    for a in 0..bodies.len() {
        for b in a + 1..bodies.len() {
            let (Some((lo_a, hi_a)), Some((lo_b, hi_b))) = (boxes[a], boxes[b]) else {
                continue;
            };
            let (Some(sa), Some(sb)) = (&shapes[a], &shapes[b]) else {
                continue;
            };
            let shifts = |axis: usize| -> Vec<f64> {
                if periodic[axis] {
                    vec![0.0, n[axis], -n[axis]]
                } else {
                    vec![0.0]
                }
            };
            for sx in shifts(0) {
                for sy in shifts(1) {
                    let s = [sx, sy];
                    // b's box, moved by s, against a's.
                    let lo = [0, 1].map(|k| lo_a[k].max(lo_b[k] + s[k]));
                    let hi = [0, 1].map(|k| hi_a[k].min(hi_b[k] + s[k]));
                    if lo[0] >= hi[0] || lo[1] >= hi[1] {
                        continue;
                    }
                    for j in (lo[1] - 0.5).floor() as i64..=(hi[1] - 0.5).ceil() as i64 {
                        for i in (lo[0] - 0.5).floor() as i64..=(hi[0] - 0.5).ceil() as i64 {
                            let x = [i as f64 + 0.5, j as f64 + 0.5];
                            if sa.signed_distance(x) < 0.0
                                && sb.signed_distance([x[0] - s[0], x[1] - s[1]]) < 0.0
                            {
                                return Err(Error::Conflict {
                                    first: format!("bodies[{a}]"),
                                    second: format!("bodies[{b}]"),
                                    why: format!(
                                        "they overlap (node ({i}, {j}) lies inside both): move them apart"
                                    ),
                                });
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(())
}
