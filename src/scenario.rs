//! Cases in physical units: the presets of SPEC §6 and TOML case files with the same
//! fields (`lbrmt cases --show NAME` prints a preset as a file to copy and edit).
//!
//! A case resolves to a [`Config`] in lattice units through [`Units`], with the checks of
//! SPEC §5: τ > ½, the lattice Mach number, the stability envelope of the coupled step,
//! grids large enough for a body and its band, and positive finite inputs.

use crate::boundary::{Boundaries, Side};
use crate::config::{Config, Forcing, Initial};
use crate::error::positive;
use crate::error::{Error, Result};
use crate::solid::{Anchor, Body, BodyShape};
use crate::stability::largest_accepted_shear_modulus;
use crate::units::{LatticeValues, Units};
use lbrmt_kernels::d2q9::CS2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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
    /// Density, kg/m³: must equal the fluid's (no density-ratio model yet); default the
    /// fluid's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Relaxation time of the body's nodes; default the fluid's (the thesis used τ + ½).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// Layers of the extrapolation band; default ceil(w) + 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_layers: Option<u8>,
    /// An anchor at the shape's centre.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anchor: Option<AnchorSpec>,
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

/// The names of the presets, in the order `lbrmt cases` lists them.
pub const PRESETS: [&str; 7] = [
    "poiseuille",
    "taylor-green",
    "shear-wave",
    "sheet",
    "rotor",
    "two-rotors",
    "cavity-disc",
];

fn walls_top_bottom() -> (SideSpec, SideSpec, SideSpec, SideSpec) {
    (
        SideSpec::Periodic,
        SideSpec::Periodic,
        SideSpec::Wall,
        SideSpec::Wall,
    )
}

/// The `sheet` domain and fluid: 3 × 1 m, Δx = 1 cm, walls top and bottom, ρ = 1500,
/// ν from Re = 10 on u_max = 1/60 m/s and H = 1 m, τ = 1 (Δt = 0.01 s).
fn channel(name: &str, steps: u64) -> Case {
    let (left, right, bottom, top) = walls_top_bottom();
    Case {
        name: name.into(),
        domain: DomainSpec {
            size: [3.0, 1.0],
            dx: 0.01,
            left,
            right,
            bottom,
            top,
        },
        fluid: FluidSpec {
            density: 1500.0,
            viscosity: Some(1.0 / 600.0),
            reynolds: None,
            tau: 1.0,
        },
        flow: FlowSpec::default(),
        bodies: Vec::new(),
        run: RunSpec { steps, every: 500 },
    }
}

fn rotor_body(center: [f64; 2], amplitude: f64) -> BodySpec {
    BodySpec {
        shape: ShapeSpec::Star {
            center,
            tip_radius: 0.30,
            valley_radius: 0.15,
        },
        shear_modulus: 1.0,
        bulk_modulus: 3.0,
        density: None,
        tau: None,
        band_layers: None,
        anchor: Some(AnchorSpec {
            radius: 0.05,
            amplitude,
            period: 80.0,
        }),
    }
}

/// A preset of SPEC §6 by name.
pub fn preset(name: &str) -> Result<Case> {
    let periodic = || DomainSpec {
        size: [1.0, 1.0],
        dx: 1.0 / 64.0,
        left: SideSpec::Periodic,
        right: SideSpec::Periodic,
        bottom: SideSpec::Periodic,
        top: SideSpec::Periodic,
    };
    Ok(match name {
        "poiseuille" => {
            let (left, right, bottom, top) = walls_top_bottom();
            Case {
                name: name.into(),
                domain: DomainSpec {
                    size: [2.0, 1.0],
                    dx: 1.0 / 32.0,
                    left,
                    right,
                    bottom,
                    top,
                },
                fluid: FluidSpec {
                    density: 1000.0,
                    viscosity: Some(1e-2),
                    reynolds: None,
                    tau: 0.8,
                },
                flow: FlowSpec {
                    channel_peak_velocity: Some(0.1),
                    ..FlowSpec::default()
                },
                bodies: Vec::new(),
                run: RunSpec {
                    steps: 20_000,
                    every: 1000,
                },
            }
        }
        "taylor-green" => Case {
            name: name.into(),
            domain: periodic(),
            fluid: FluidSpec {
                density: 1.0,
                viscosity: Some(1e-2),
                reynolds: None,
                tau: 0.8,
            },
            flow: FlowSpec {
                // 0.01 in lattice units: Δx/Δt = 6.4 m/s here.
                initial: InitialSpec::TaylorGreen { amplitude: 0.064 },
                ..FlowSpec::default()
            },
            bodies: Vec::new(),
            run: RunSpec {
                steps: 5000,
                every: 500,
            },
        },
        "shear-wave" => Case {
            name: name.into(),
            domain: periodic(),
            fluid: FluidSpec {
                density: 1.0,
                viscosity: Some(1e-2),
                reynolds: None,
                tau: 0.8,
            },
            flow: FlowSpec {
                velocity_scale: None,
                initial: InitialSpec::ShearWave {
                    displacement_amplitude: 1e-5,
                },
                ..FlowSpec::default()
            },
            bodies: vec![BodySpec {
                shape: ShapeSpec::WholeDomain,
                // c = 0.1 in lattice units: G/ρ = 0.01 (Δx/Δt)² = 0.4096 m²/s².
                shear_modulus: 0.4096,
                bulk_modulus: 3.0 * 0.4096,
                density: None,
                tau: None,
                band_layers: None,
                anchor: None,
            }],
            run: RunSpec {
                steps: 641,
                every: 64,
            },
        },
        "sheet" => {
            let mut case = channel(name, 25_000);
            case.fluid.viscosity = None;
            case.fluid.reynolds = Some(10.0);
            case.flow.velocity_scale = Some(1.0 / 60.0);
            case.flow.channel_peak_velocity = Some(1.0 / 60.0);
            case.bodies = vec![BodySpec {
                shape: ShapeSpec::Rectangle {
                    center: [0.6, 0.5],
                    size: [0.2, 0.3],
                },
                shear_modulus: 0.15,
                bulk_modulus: 0.45,
                density: None,
                tau: None,
                band_layers: None,
                anchor: None,
            }];
            case
        }
        "rotor" => {
            let mut case = channel(name, 8000);
            case.flow.velocity_scale = Some(0.06 * CS2.sqrt());
            case.bodies = vec![rotor_body([1.5, 0.5], PI / 2.0)];
            case
        }
        "two-rotors" => {
            let mut case = channel(name, 50_000);
            case.flow.velocity_scale = Some(0.06 * CS2.sqrt());
            case.bodies = vec![
                rotor_body([0.75, 0.5], PI / 2.0),
                rotor_body([2.25, 0.5], -PI / 2.0),
            ];
            case
        }
        "cavity-disc" => Case {
            name: name.into(),
            domain: DomainSpec {
                size: [1.0, 1.0],
                dx: 1.0 / 200.0,
                left: SideSpec::Wall,
                right: SideSpec::Wall,
                bottom: SideSpec::Wall,
                top: SideSpec::MovingWall { speed: 1.0 },
            },
            fluid: FluidSpec {
                density: 1.0,
                viscosity: None,
                reynolds: Some(100.0),
                tau: 1.0,
            },
            flow: FlowSpec::default(),
            bodies: vec![BodySpec {
                shape: ShapeSpec::Disc {
                    center: [0.6, 0.5],
                    radius: 0.2,
                },
                shear_modulus: 0.1,
                bulk_modulus: 0.0,
                density: None,
                tau: None,
                band_layers: None,
                anchor: None,
            }],
            run: RunSpec {
                steps: 40_000,
                every: 1000,
            },
        },
        other => {
            return Err(Error::out_of_range(
                "case",
                other,
                format!("must be one of {} or a .toml file", PRESETS.join(", ")),
            ));
        }
    })
}

/// The most steps a case may ask for.
pub const MAX_STEPS: u64 = 10_000_000_000;

/// The fewest nodes a body may measure across its bounding box.
pub const MIN_BODY_NODES: f64 = 4.0;

impl ShapeSpec {
    /// The shape with every length mapped by `length` (metres to nodes, say).
    fn body_shape(&self, length: impl Fn(f64) -> f64) -> BodyShape {
        let p = |v: &[f64; 2]| [length(v[0]), length(v[1])];
        match self {
            ShapeSpec::WholeDomain => BodyShape::WholeDomain,
            ShapeSpec::Rectangle { center, size } => BodyShape::Rectangle {
                center: p(center),
                width: length(size[0]),
                height: length(size[1]),
            },
            ShapeSpec::Disc { center, radius } => BodyShape::Disc {
                center: p(center),
                radius: length(*radius),
            },
            ShapeSpec::Star {
                center,
                tip_radius,
                valley_radius,
            } => BodyShape::Star {
                center: p(center),
                tip_radius: length(*tip_radius),
                valley_radius: length(*valley_radius),
            },
            ShapeSpec::Polygon { vertices } => BodyShape::Polygon {
                vertices: vertices.iter().map(p).collect(),
            },
        }
    }
}

/// A case resolved to lattice units.
#[derive(Clone, Debug)]
pub struct Resolved {
    /// The simulation's configuration.
    pub config: Config,
    /// The scales.
    pub units: Units,
    /// The effective lattice values.
    pub lattice: LatticeValues,
    /// Steps to run.
    pub steps: u64,
    /// Output cadence.
    pub every: u64,
}

impl Case {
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

    fn side(&self, spec: SideSpec, units: &Units) -> Side {
        match spec {
            SideSpec::Periodic => Side::Periodic,
            SideSpec::Wall => Side::Wall,
            SideSpec::MovingWall { speed } => Side::MovingWall {
                speed: units.velocity(speed),
            },
        }
    }

    fn nodes(&self, axis: usize) -> Result<usize> {
        let name = format!("domain.size[{axis}]");
        let size = positive(&name, self.domain.size[axis])?;
        let n = size / self.domain.dx;
        let rounded = n.round();
        if (n - rounded).abs() > 1e-6 * n || rounded < 1.0 {
            return Err(Error::out_of_range(
                name,
                size,
                format!(
                    "must be a whole number of nodes of domain.dx = {}",
                    self.domain.dx
                ),
            ));
        }
        Ok(rounded as usize)
    }

    /// The velocity scale, m/s (see [`FlowSpec::velocity_scale`]).
    fn velocity_scale(&self, viscosity: Option<f64>) -> f64 {
        if let Some(u) = self.flow.velocity_scale {
            return u;
        }
        let d = &self.domain;
        let walls = [d.left, d.right, d.bottom, d.top]
            .iter()
            .fold(0.0f64, |m, s| match s {
                SideSpec::MovingWall { speed } => m.max(speed.abs()),
                _ => m,
            });
        let initial = match self.flow.initial {
            InitialSpec::Uniform { velocity } => velocity[0].hypot(velocity[1]),
            InitialSpec::TaylorGreen { amplitude } => amplitude.abs(),
            _ => 0.0,
        };
        let channel = self.flow.channel_peak_velocity.unwrap_or(0.0).abs();
        let body_force = match (self.flow.body_force, viscosity) {
            // The peak of the channel flow that force would drive.
            (Some(f), Some(nu)) if !self.periodic_y() => {
                f[0].hypot(f[1]) * d.size[1] * d.size[1] / (8.0 * nu)
            }
            _ => 0.0,
        };
        walls.max(initial).max(channel).max(body_force)
    }

    fn periodic_y(&self) -> bool {
        self.domain.bottom == SideSpec::Periodic
    }

    /// Resolves the case to lattice units with the checks of SPEC §5.
    pub fn resolve(&self) -> Result<Resolved> {
        let d = &self.domain;
        positive("domain.dx", d.dx)?;
        let (nx, ny) = (self.nodes(0)?, self.nodes(1)?);
        // Before anything the size of the grid is allocated.
        if nx
            .checked_mul(ny)
            .is_none_or(|n| n > crate::config::MAX_NODES)
        {
            return Err(Error::out_of_range(
                "domain.size / domain.dx",
                format!("{nx} × {ny} nodes"),
                format!("at most {} nodes", crate::config::MAX_NODES),
            ));
        }
        let length = self.flow.length_scale.unwrap_or(d.size[1]);
        positive("flow.length_scale", length)?;
        let viscosity = match (self.fluid.viscosity, self.fluid.reynolds) {
            (Some(nu), None) => positive("fluid.viscosity", nu)?,
            (None, Some(re)) => {
                positive("fluid.reynolds", re)?;
                let u = positive(
                    "flow.velocity_scale (needed by fluid.reynolds)",
                    self.velocity_scale(None),
                )?;
                u * length / re
            }
            (Some(_), Some(_)) => {
                return Err(Error::Conflict {
                    first: "fluid.viscosity".into(),
                    second: "fluid.reynolds".into(),
                    why: "give one: the Reynolds number sets the viscosity".into(),
                });
            }
            (None, None) => {
                return Err(Error::out_of_range(
                    "fluid.viscosity",
                    "missing",
                    "give fluid.viscosity (m²/s) or fluid.reynolds",
                ));
            }
        };
        let units = Units::new(d.dx, self.fluid.tau, viscosity, self.fluid.density)?;
        let u_scale = self.velocity_scale(Some(viscosity));
        if !u_scale.is_finite() || u_scale < 0.0 {
            return Err(Error::out_of_range(
                "flow.velocity_scale",
                u_scale,
                "must be finite and ≥ 0",
            ));
        }

        let mut config = Config::new(nx, ny, self.fluid.tau);
        config.boundaries = Boundaries {
            left: self.side(d.left, &units),
            right: self.side(d.right, &units),
            bottom: self.side(d.bottom, &units),
            top: self.side(d.top, &units),
        };
        let mut force = [0.0; 2];
        if let Some(f) = self.flow.body_force {
            for (c, v) in f.iter().enumerate() {
                if !v.is_finite() {
                    return Err(Error::out_of_range(
                        format!("flow.body_force[{c}]"),
                        v,
                        "must be finite",
                    ));
                }
                force[c] += units.acceleration(*v);
            }
        }
        if let Some(peak) = self.flow.channel_peak_velocity {
            positive("flow.channel_peak_velocity", peak)?;
            if self.periodic_y() {
                return Err(Error::Conflict {
                    first: "flow.channel_peak_velocity".into(),
                    second: "domain.bottom = periodic".into(),
                    why: "a channel needs walls at the bottom and the top".into(),
                });
            }
            force[0] += units.acceleration(8.0 * viscosity * peak / (d.size[1] * d.size[1]));
        }
        config.forcing = Forcing::Uniform(force);
        let node_x = |i: usize| (i as f64 + 0.5) * d.dx;
        config.initial = match self.flow.initial {
            InitialSpec::Rest | InitialSpec::ShearWave { .. } => Initial::Uniform {
                rho: 1.0,
                u: [0.0, 0.0],
            },
            InitialSpec::Uniform { velocity } => Initial::Uniform {
                rho: 1.0,
                u: [units.velocity(velocity[0]), units.velocity(velocity[1])],
            },
            InitialSpec::TaylorGreen { amplitude } => {
                let u0 = units.velocity(amplitude);
                let (kx, ky) = (2.0 * PI / d.size[0], 2.0 * PI / d.size[1]);
                let at = |n: usize| (node_x(n % nx), (n / nx) as f64 * d.dx + 0.5 * d.dx);
                Initial::Fields {
                    rho: vec![1.0; nx * ny],
                    ux: (0..nx * ny)
                        .map(|n| {
                            let (x, y) = at(n);
                            u0 * (kx * x).sin() * (ky * y).cos()
                        })
                        .collect(),
                    uy: (0..nx * ny)
                        .map(|n| {
                            let (x, y) = at(n);
                            -u0 * (kx * x).cos() * (ky * y).sin()
                        })
                        .collect(),
                }
            }
        };

        let mut largest_g: Option<f64> = None;
        for (k, b) in self.bodies.iter().enumerate() {
            let name = |f: &str| format!("bodies[{k}].{f}");
            if let Some(rho) = b.density
                && rho != self.fluid.density
            {
                return Err(Error::out_of_range(
                    name("density"),
                    rho,
                    format!(
                        "must equal fluid.density = {} (no density-ratio model yet)",
                        self.fluid.density
                    ),
                ));
            }
            let g_phys = b.shear_modulus;
            if !(g_phys.is_finite() && g_phys >= 0.0) {
                return Err(Error::out_of_range(
                    name("shear_modulus"),
                    g_phys,
                    "must be a finite number ≥ 0",
                ));
            }
            if !(b.bulk_modulus.is_finite() && b.bulk_modulus >= 0.0) {
                return Err(Error::out_of_range(
                    name("bulk_modulus"),
                    b.bulk_modulus,
                    "must be a finite number ≥ 0",
                ));
            }
            let (g, kappa) = (units.modulus(g_phys), units.modulus(b.bulk_modulus));
            let tau_s = b.tau.unwrap_or(self.fluid.tau);
            if g > 0.0 {
                // κ/G as the user meant it: 0.45 / 0.15 is 3 within rounding.
                let ratio = (kappa / g * 1e9).round() / 1e9;
                match largest_accepted_shear_modulus(tau_s, ratio) {
                    Some(limit) if g <= limit => {}
                    Some(limit) => {
                        return Err(Error::out_of_range(
                            name("shear_modulus"),
                            format!("{g_phys} Pa (lattice {g:.4e})"),
                            format!(
                                "the coupled step is stable up to lattice G = {limit:.4e} at τ = {tau_s} and κ/G = {ratio:.2} \
                                 (src/solid/stability.rs, half the measured limit): a finer Δx or a smaller τ lowers lattice G"
                            ),
                        ));
                    }
                    None => {
                        return Err(Error::out_of_range(
                            format!("{} / shear_modulus", name("bulk_modulus")),
                            format!("{ratio} at τ = {tau_s}"),
                            "the stability envelope was measured for 0 ≤ κ/G ≤ 3 and 0.55 ≤ τ ≤ 1.5 only",
                        ));
                    }
                }
            }
            largest_g = Some(largest_g.map_or(g, |m: f64| m.max(g)));
            if let Some((lo, hi)) = b.shape.body_shape(|v| v).bounding_box() {
                let thinnest = (hi[0] - lo[0]).min(hi[1] - lo[1]) / d.dx;
                if thinnest < MIN_BODY_NODES {
                    return Err(Error::out_of_range(
                        name("shape"),
                        format!("{thinnest:.1} nodes across"),
                        format!(
                            "a body must be at least {MIN_BODY_NODES} nodes across (its interface is 3 nodes wide): a finer domain.dx"
                        ),
                    ));
                }
            }
            let mut body = Body::whole_domain(g, kappa);
            body.tau = b.tau;
            body.band_layers = b.band_layers;
            let p = |v: [f64; 2]| [units.length(v[0]), units.length(v[1])];
            body.shape = b.shape.body_shape(|v| units.length(v));
            if let Some(a) = b.anchor {
                let center = match &b.shape {
                    ShapeSpec::Rectangle { center, .. }
                    | ShapeSpec::Disc { center, .. }
                    | ShapeSpec::Star { center, .. } => p(*center),
                    _ => {
                        return Err(Error::out_of_range(
                            name("anchor"),
                            "given",
                            "an anchor needs a shape with a centre (rectangle, disc or star)",
                        ));
                    }
                };
                body.anchor = Some(Anchor {
                    center,
                    radius: units.length(positive(&name("anchor.radius"), a.radius)?),
                    amplitude: a.amplitude,
                    period: units.time(positive(&name("anchor.period"), a.period)?),
                });
            }
            if let InitialSpec::ShearWave {
                displacement_amplitude,
            } = self.flow.initial
            {
                if b.shape != ShapeSpec::WholeDomain {
                    return Err(Error::Conflict {
                        first: "flow.initial = shear_wave".into(),
                        second: name("shape"),
                        why: "the shear wave lives in a body that fills the domain".into(),
                    });
                }
                let wave = crate::shear_wave::ShearWave {
                    n: nx,
                    ny,
                    tau: self.fluid.tau,
                    wave_speed: g.sqrt(),
                    kappa_over_g: if g > 0.0 { kappa / g } else { 0.0 },
                    displacement_amplitude,
                    drift: 0.0,
                    thesis_viscosity: false,
                };
                let wave_config = wave.config()?;
                config.initial = wave_config.initial;
                body.initial_displacement = wave_config.bodies[0].initial_displacement.clone();
            }
            config.bodies.push(body);
        }
        if matches!(self.flow.initial, InitialSpec::ShearWave { .. }) && self.bodies.is_empty() {
            return Err(Error::out_of_range(
                "flow.initial",
                "shear_wave",
                "needs a body filling the domain",
            ));
        }
        let u_max = units.velocity(u_scale);
        let nu = units.viscosity(viscosity);
        let lattice = LatticeValues {
            tau: self.fluid.tau,
            viscosity: nu,
            dx: units.dx,
            dt: units.dt,
            u_max,
            mach: u_max / CS2.sqrt(),
            reynolds: u_max * units.length(length) / nu,
            shear_modulus: largest_g,
            shear_wave_speed: largest_g.map(f64::sqrt),
        };
        lattice.check()?;
        if self.run.steps > MAX_STEPS {
            return Err(Error::out_of_range(
                "run.steps",
                self.run.steps,
                format!("at most {MAX_STEPS} (a year of a small grid on this machine)"),
            ));
        }
        if self.run.every == 0 {
            return Err(Error::out_of_range("run.every", 0, "must be at least 1"));
        }
        config.validate()?;
        Ok(Resolved {
            config,
            units,
            lattice,
            steps: self.run.steps,
            every: self.run.every,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            &|c| c.bodies[0].density = Some(1000.0),
            &["bodies[0].density = 1000", "fluid.density"],
        );
        refused(
            &|c| c.bodies[0].shear_modulus = f64::NAN,
            &["bodies[0].shear_modulus = NaN"],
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
