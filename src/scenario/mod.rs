//! Cases in physical units: the presets of SPEC §6 and TOML case files with the same
//! fields (`lbrmt cases --show NAME` prints a preset as a file to copy and edit).
//!
//! A case resolves to a [`Config`] in lattice units through [`Units`], with the checks of
//! SPEC §5: τ > ½, the lattice Mach number, the stability envelope of the coupled step,
//! grids large enough for a body and its band, and positive finite inputs.

use crate::boundary::{Boundaries, InletProfile, Side};
use crate::config::{Config, Forcing, Initial};
use crate::error::{Error, Result};
use crate::error::{finite, positive};
use crate::solid::{Anchor, Body, BodyShape};
use crate::stability::largest_accepted_shear_modulus;
use crate::units::{LatticeValues, Units};
use lbrmt_kernels::d2q9::CS2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

mod presets;
mod resolve;

pub use presets::{PRESETS, preset};
pub use resolve::{ForceReference, MAX_STEPS, MIN_BODY_NODES, Resolved};

/// A case, in SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// The case's name (the output directory starts with it).
    pub name: String,
    /// The domain and its boundaries.
    pub domain: DomainSpec,
    /// The fluid.
    pub fluid: FluidSpec,
    /// What drives the flow and how it starts.
    #[serde(default)]
    pub flow: FlowSpec,
    /// Soft bodies.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<BodySpec>,
    /// Lattices of equal discs, numbered after `bodies` (array by array, row by row
    /// from the first disc).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub body_arrays: Vec<BodyArraySpec>,
    /// Fixed rigid obstacles (SPEC §10): no-slip walls inside the domain, their force
    /// reported in `diagnostics.csv`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// Material points of bodies whose displacement the run reports (`history.csv`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<ProbeSpec>,
    /// The contact forces between bodies and with walls (SPEC §9); default: on between
    /// bodies, on at walls when there is gravity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactSpec>,
    /// How long to run and how often to write.
    pub run: RunSpec,
}

/// The rectangle `[0, size[0]] × [0, size[1]]` m, cut into nodes of `dx`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// Width and height, m.
    pub size: [f64; 2],
    /// Node spacing, m; must divide both sizes.
    pub dx: f64,
    /// The side at x = 0.
    pub left: SideSpec,
    /// The side at x = `size[0]`.
    pub right: SideSpec,
    /// The side at y = 0.
    pub bottom: SideSpec,
    /// The side at y = `size[1]`.
    pub top: SideSpec,
}

/// A domain side.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SideSpec {
    /// The opposite side: the domain repeats.
    Periodic,
    /// A no-slip wall at rest.
    Wall,
    /// A wall sliding along itself at `speed` m/s (+x for bottom and top, +y for left
    /// and right).
    MovingWall {
        /// Tangential speed, m/s.
        speed: f64,
    },
    /// A velocity inlet: `left = { inlet = { profile = "parabolic", mean_velocity = 0.2,
    /// ramp = 2.0 } }`. The flow enters normal to the side.
    Inlet {
        /// `"uniform"` or `"parabolic"` (zero at the side's ends, 1.5 × the mean in the
        /// middle); default parabolic.
        #[serde(default = "parabolic")]
        profile: InletProfile,
        /// The mean inflow speed across the side, m/s (> 0).
        mean_velocity: f64,
        /// Seconds over which the inflow ramps up as (1 − cos(π t/T))/2; default 0.
        #[serde(default, skip_serializing_if = "is_zero")]
        ramp: f64,
    },
    /// A pressure outlet: `right = { outlet = {} }`, at the fluid's density unless
    /// `density` (kg/m³) is given.
    Outlet {
        /// The outlet's density, kg/m³; default the fluid's.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        density: Option<f64>,
    },
}

fn parabolic() -> InletProfile {
    InletProfile::Parabolic
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Density, kg/m³.
    pub density: f64,
    /// Kinematic viscosity, m²/s; or give `reynolds` instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscosity: Option<f64>,
    /// Reynolds number on the flow's velocity and length scales, setting the viscosity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reynolds: Option<f64>,
    /// Relaxation time τ (> ½); with the viscosity and Δx it fixes Δt.
    pub tau: f64,
}

/// What drives the flow and how it starts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowSpec {
    /// The velocity scale U, m/s (for the Reynolds number and the Mach check); default:
    /// the fastest of the walls, the channel's peak and the initial velocity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_scale: Option<f64>,
    /// The length scale L, m (for the Reynolds number); default: the domain's height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_scale: Option<f64>,
    /// A uniform body force per unit mass on the fluid, m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_force: Option<[f64; 2]>,
    /// Gravity, m/s²: it acts on the bodies of their own density as the
    /// buoyancy-corrected λ (ρ_s − ρ_f) g (SPEC §9); the fluid's own weight goes into
    /// its pressure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 2]>,
    /// The body force along x that gives a plane channel between the bottom and top
    /// walls this peak velocity, m/s (8 ν u_max / H²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel_peak_velocity: Option<f64>,
    /// The initial state; default: at rest.
    #[serde(default)]
    pub initial: InitialSpec,
}

/// How the fluid (and a body filling the domain) starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum InitialSpec {
    /// At rest.
    #[default]
    Rest,
    /// A uniform velocity, m/s.
    Uniform {
        /// Velocity, m/s.
        velocity: [f64; 2],
    },
    /// The Taylor–Green vortex u = U (sin kx cos ky, −cos kx sin ky) of one wavelength
    /// per side.
    TaylorGreen {
        /// U, m/s.
        amplitude: f64,
    },
    /// The plane shear wave of SPEC §6 in a body that fills the domain: its exact
    /// displacement and velocity at t = 0.
    ShearWave {
        /// Displacement amplitude A/ω, as a fraction of the domain's width.
        displacement_amplitude: f64,
    },
}

/// A body's reference shape, m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// The whole (periodic) domain.
    WholeDomain,
    /// An axis-aligned rectangle.
    Rectangle {
        /// Centre, m.
        center: [f64; 2],
        /// Width and height, m.
        size: [f64; 2],
    },
    /// A disc.
    Disc {
        /// Centre, m.
        center: [f64; 2],
        /// Radius, m.
        radius: f64,
    },
    /// A seven-pointed star, first tip along +x.
    Star {
        /// Centre, m.
        center: [f64; 2],
        /// Tip radius, m.
        tip_radius: f64,
        /// Valley radius, m.
        valley_radius: f64,
    },
    /// A simple polygon.
    Polygon {
        /// Vertices, m, in order.
        vertices: Vec<[f64; 2]>,
    },
}

/// A fixed rigid obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Its shape (not `whole_domain`), m.
    pub shape: ShapeSpec,
    /// The length D of its force coefficients C = 2F/(ρ Ū² D), m; default its extent
    /// across x (a disc's diameter). Ū is the inlet's mean velocity, or else the flow's
    /// velocity scale.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_length: Option<f64>,
}

/// A material point of a body, followed through its reference map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// The body (index into `bodies`, from 0); default 0.
    #[serde(default)]
    pub body: usize,
    /// The point's reference position, m: in the body or on its boundary.
    pub point: [f64; 2],
}

/// An anchor turning the body's core (SPEC §4): θ(t) = A (1 − cos(2π t / T)) about the
/// shape's centre.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnchorSpec {
    /// Pivot radius r_p, m.
    pub radius: f64,
    /// A, rad: θ runs from 0 to 2A and back; A > 0 turns counter-clockwise first.
    pub amplitude: f64,
    /// T, s.
    pub period: f64,
}

/// A soft body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Reference shape.
    pub shape: ShapeSpec,
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Bulk modulus κ, Pa.
    pub bulk_modulus: f64,
    /// Density, kg/m³, from half to ten times the fluid's (SPEC §9); default the
    /// fluid's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Relaxation time of the body's nodes; default the fluid's (the thesis used τ + ½).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// With `tau`: the body's τ over its blur shell too, 1.5 nodes outside it (what a
    /// thin stiff body needs at a fluid τ near ½); default false.
    #[serde(default, skip_serializing_if = "is_false")]
    pub tau_in_shell: bool,
    /// The fraction of the gap between the fluid's density in the body and its map's
    /// closed each step, 0 to 1; default 0 (off). See [`crate::Body::density_relaxation`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_relaxation: Option<f64>,
    /// Mass-proportional damping, 1/s, for a clamped body on its way to a steady state
    /// (it vanishes there); default 0 (off). See [`crate::Body::damping`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Scale G and κ by one factor so that the body's plane-strain modulus, with the
    /// bulk modulus of the fluid it carries (ρ_s c_s² in lattice units, which LB-RMT adds
    /// to κ), is the material's: bending and its frequencies as the material's, the
    /// shear modulus below it (`docs/method.md`, "Correcting for the fluid's bulk
    /// modulus"); default false.
    #[serde(default, skip_serializing_if = "is_false")]
    pub fluid_bulk_correction: bool,
    /// Layers of the extrapolation band; default ceil(w) + 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_layers: Option<u8>,
    /// An anchor at the shape's centre.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anchor: Option<AnchorSpec>,
    /// The obstacle (index into `obstacles`, from 0) the body is clamped to: it must
    /// reach into it, and keeps d = 0 there (SPEC §10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clamped_to: Option<usize>,
}

/// A lattice of equal discs: `counts[0] × counts[1]` of them, the first centred at
/// `first`, the others `pitch` apart along x and y.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyArraySpec {
    /// Discs along x and along y.
    pub counts: [usize; 2],
    /// The first disc's centre, m.
    pub first: [f64; 2],
    /// Distance between neighbouring centres along x and along y, m.
    pub pitch: [f64; 2],
    /// The discs' radius, m.
    pub radius: f64,
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Bulk modulus κ, Pa.
    pub bulk_modulus: f64,
    /// Density, kg/m³; default the fluid's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Relaxation time of the discs' nodes; default the fluid's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// With `tau`: the discs' τ over their blur shells too; default false.
    #[serde(default, skip_serializing_if = "is_false")]
    pub tau_in_shell: bool,
    /// The discs' density relaxation, 0 to 1; default 0 (off). See
    /// [`crate::Body::density_relaxation`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_relaxation: Option<f64>,
    /// Layers of the extrapolation band; default ceil(w) + 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_layers: Option<u8>,
}

/// The contact forces of SPEC §9; every key optional.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// η, the body–body coefficient; default 8.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strength: Option<f64>,
    /// The least G_p + G_q (and a body's G at a wall), Pa; default 0: bodies with G = 0
    /// need it to repel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Push bodies off the no-slip walls and obstacles; default: when there is gravity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub walls: Option<bool>,
    /// The wall repulsion's reach, m; default 5 Δx.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_range: Option<f64>,
    /// The wall coefficient's multiple of G / w_c; default 50.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_strength: Option<f64>,
}

/// How long to run and how often to write.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Steps.
    pub steps: u64,
    /// Write outputs every this many steps (and at the end).
    #[serde(default = "default_every")]
    pub every: u64,
}

fn default_every() -> u64 {
    500
}

impl Case {
    /// The case on a grid `factor` times finer with τ kept: Δx / factor, and so Δt /
    /// factor² (τ − ½ = 3νΔt/Δx²), its steps and output cadence × factor² to cover the
    /// same time. The Mach number and a body's lattice modulus fall with Δx; the case
    /// converges at the method's order (`docs/method.md`, the cylinder presets).
    pub fn refined(&self, factor: u64) -> Result<Case> {
        let scale = factor.checked_mul(factor).filter(|_| factor >= 1);
        let grow = |v: u64| scale.and_then(|s| v.checked_mul(s));
        match (grow(self.run.steps), grow(self.run.every)) {
            (Some(steps), Some(every)) => {
                let mut case = self.clone();
                case.domain.dx /= factor as f64;
                case.run.steps = steps;
                case.run.every = every;
                Ok(case)
            }
            _ => Err(Error::out_of_range(
                "--refine",
                factor,
                format!(
                    "must be at least 1, and run.steps = {} times its square must fit in 64 bits",
                    self.run.steps
                ),
            )),
        }
    }

    /// Parses a TOML case file's text; unknown keys are refused with their name and line.
    pub fn from_toml(text: &str) -> Result<Case> {
        toml::from_str(text).map_err(|e| Error::CaseFile(e.to_string().trim_end().to_string()))
    }

    /// The simulation of this case, at step 0 (the checks of [`Case::resolve`] first).
    pub fn simulation(&self) -> Result<crate::Simulation> {
        crate::Simulation::new(self.resolve()?.config)
    }

    /// The case as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a case serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Refining by 2 with τ kept halves Δx and quarters Δt: four times the steps cover
    /// the same time, and the lattice viscosity is the same.
    #[test]
    fn a_refined_case_covers_the_same_time_on_a_finer_grid() {
        let case = preset("cylinder").unwrap();
        let (coarse, fine) = (
            case.resolve().unwrap(),
            case.refined(2).unwrap().resolve().unwrap(),
        );
        assert_eq!(
            (fine.config.nx, fine.config.ny),
            (2 * coarse.config.nx, 2 * coarse.config.ny)
        );
        let time = |r: &Resolved| r.steps as f64 * r.units.dt;
        assert!((time(&fine) - time(&coarse)).abs() < 1e-9 * time(&coarse));
        assert_eq!(fine.every, 4 * coarse.every);
        assert!((fine.lattice.viscosity - coarse.lattice.viscosity).abs() < 1e-15);
        let zero = case.refined(0).unwrap_err().to_string();
        assert!(
            zero.contains("--refine") && zero.contains("at least 1"),
            "{zero}"
        );
    }

    /// The units checks hold a body to G/ρ_s against the envelope measured at ρ_s = ρ_f
    /// (docs/validation.md, "Denser solids"): FSI2's beam (lattice G 0.0125, ρ_s/ρ_f =
    /// 10) is admitted at τ_s = 0.55, where the same beam at the fluid's density is
    /// refused, and a beam half as dense as the fluid whose G the envelope admits at
    /// the fluid's density is refused when its G/ρ_s is not.
    #[test]
    fn a_body_is_held_to_its_modulus_over_its_density() {
        let (tau, kappa_over_g) = (0.55, 5.0);
        let limit = crate::stability::largest_accepted_shear_modulus(tau, kappa_over_g).unwrap();
        let mut case = preset("turek-hron-fsi2").unwrap();
        case.bodies[0].tau = Some(tau);
        let g_lat = case.resolve().unwrap().lattice.shear_modulus.unwrap();
        assert!(
            g_lat / 10.0 <= limit && g_lat > limit,
            "{g_lat} against {limit}"
        );
        let refused = |case: &Case| {
            let err = case
                .resolve()
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            err.contains("bodies[0].shear_modulus")
        };
        case.bodies[0].density = Some(1000.0);
        assert!(refused(&case));
        // G at 0.6 of the limit: admitted at ρ_s = ρ_f, 1.2 of it per unit density at ½.
        let g = case.bodies[0].shear_modulus * 0.6 * limit / g_lat;
        (case.bodies[0].shear_modulus, case.bodies[0].bulk_modulus) = (g, kappa_over_g * g);
        assert!(case.resolve().is_ok());
        case.bodies[0].density = Some(500.0);
        assert!(refused(&case));
    }

    #[test]
    fn every_preset_prints_as_toml_that_parses_back_to_it() {
        for name in PRESETS {
            let case = preset(name).unwrap();
            let text = case.to_toml();
            assert_eq!(Case::from_toml(&text).unwrap(), case, "{name}:\n{text}");
        }
    }

    #[test]
    fn the_presets_have_the_spec_lattice_values() {
        let sheet = preset("sheet").unwrap().resolve().unwrap();
        let l = &sheet.lattice;
        assert_eq!((sheet.config.nx, sheet.config.ny), (300, 100));
        assert!((l.dt - 0.01).abs() < 1e-15 && (l.viscosity - 1.0 / 6.0).abs() < 1e-14);
        assert!((l.u_max - 1.0 / 60.0).abs() < 1e-15 && (l.reynolds - 10.0).abs() < 1e-12);
        assert!((l.shear_modulus.unwrap() - 1e-4).abs() < 1e-16);
        let cavity = preset("cavity-disc").unwrap().resolve().unwrap();
        assert!((cavity.lattice.u_max - 1.0 / 12.0).abs() < 1e-15);
        assert!((cavity.lattice.shear_modulus.unwrap() - 0.1 / 144.0).abs() < 1e-15);
        assert!(cavity.lattice.warnings()[0].contains("Mach"));
        let rotor = preset("rotor").unwrap().resolve().unwrap();
        assert!((rotor.lattice.shear_modulus.unwrap() - 1.0 / 1500.0).abs() < 1e-15);
        assert_eq!(rotor.config.bodies[0].anchor.unwrap().period, 8000.0);
    }

    #[test]
    fn unknown_keys_are_refused_with_their_name_and_line() {
        let text = preset("sheet")
            .unwrap()
            .to_toml()
            .replace("tau = 1.0", "tau = 1.0\nviscossity = 2.0");
        let err = Case::from_toml(&text).unwrap_err().to_string();
        assert!(err.contains("viscossity") && err.contains("line"), "{err}");
    }

    #[test]
    fn what_lies_outside_the_checks_is_refused_by_name() {
        let refused = |edit: &dyn Fn(&mut Case), words: &[&str]| {
            let mut case = preset("sheet").unwrap();
            edit(&mut case);
            let err = case.resolve().unwrap_err().to_string();
            for w in words {
                assert!(err.contains(w), "{err:?} lacks {w:?}");
            }
        };
        refused(&|c| c.fluid.tau = 0.5, &["fluid.tau = 0.5"]);
        refused(
            &|c| c.domain.dx = 0.007,
            &["domain.size[0] = 3", "whole number"],
        );
        refused(&|c| c.domain.dx = -0.01, &["domain.dx = -0.01"]);
        // With the viscosity given, a faster flow is a higher lattice Mach number (with
        // the Reynolds number given, the viscosity and Δt would follow it).
        refused(
            &|c| {
                c.fluid.reynolds = None;
                c.fluid.viscosity = Some(1.0 / 600.0);
                c.flow.velocity_scale = Some(0.3);
            },
            &["Mach", "0.520", "at most 0.3"],
        );
        refused(
            &|c| c.bodies[0].shear_modulus = 500.0,
            &["bodies[0].shear_modulus = 500 Pa", "stable up to"],
        );
        refused(
            &|c| c.bodies[0].density = Some(20_000.0),
            &[
                "bodies[0].density = 20000 kg/m³",
                "between 0.5 and 10",
                "fluid.density",
            ],
        );
        refused(
            &|c| c.bodies[0].density = Some(0.0),
            &["bodies[0].density = 0 kg/m³", "between 0.5 and 10"],
        );
        refused(
            &|c| c.bodies[0].density = Some(f64::NAN),
            &["bodies[0].density = NaN kg/m³"],
        );
        refused(
            &|c| c.bodies[0].shear_modulus = f64::NAN,
            &["bodies[0].shear_modulus = NaN"],
        );
        refused(
            &|c| {
                c.bodies[0].fluid_bulk_correction = true;
                c.bodies[0].bulk_modulus = 0.0;
            },
            &["bodies[0].fluid_bulk_correction = true", "bulk_modulus > 0"],
        );
        refused(
            &|c| c.fluid.viscosity = Some(1e-3),
            &["fluid.viscosity", "fluid.reynolds"],
        );
        refused(
            &|c| {
                c.bodies[0].shape = ShapeSpec::Rectangle {
                    center: [0.6, 0.5],
                    size: [0.02, 0.03],
                };
            },
            &["bodies[0].shape = 2.0 nodes across", "at least 4"],
        );
    }
}
