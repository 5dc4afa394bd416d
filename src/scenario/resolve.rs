//! A case resolved to lattice units (SPEC §5): the conversion through [`Units`] and the
//! checks that refuse what the method cannot run.

use super::*;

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
    /// Per obstacle, the scales of its force coefficients.
    pub force_references: Vec<ForceReference>,
}

/// The scales of an obstacle's force coefficients C = 2F/(ρ Ū² D), lattice units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceReference {
    /// Ū.
    pub velocity: f64,
    /// D.
    pub length: f64,
}

impl ForceReference {
    /// C_D and C_L of the force `f` (lattice units, fluid density 1).
    pub fn coefficients(&self, f: [f64; 2]) -> [f64; 2] {
        let scale = 2.0 / (self.velocity * self.velocity * self.length);
        [scale * f[0], scale * f[1]]
    }
}

impl Case {
    pub(super) fn side(&self, spec: SideSpec, units: &Units) -> Side {
        match spec {
            SideSpec::Periodic => Side::Periodic,
            SideSpec::Wall => Side::Wall,
            SideSpec::MovingWall { speed } => Side::MovingWall {
                speed: units.velocity(speed),
            },
            SideSpec::Inlet {
                profile,
                mean_velocity,
                ramp,
            } => Side::Inlet {
                mean_velocity: units.velocity(mean_velocity),
                profile,
                ramp_steps: ramp / units.dt,
            },
            SideSpec::Outlet { density } => Side::Outlet {
                density: density.map_or(1.0, |d| d / self.fluid.density),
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
                SideSpec::Inlet {
                    profile,
                    mean_velocity,
                    ..
                } => m.max(mean_velocity.abs() * profile.peak_over_mean()),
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
        // The fastest shear wave, √(G/ρ_s) over the bodies.
        let mut fastest_wave: Option<f64> = None;
        // The lightest and densest body of its own density.
        let mut density_ratios: Option<[f64; 2]> = None;
        let mut clamped_density_ratios: Option<[f64; 2]> = None;
        let gravity = match self.flow.gravity {
            None => [0.0; 2],
            Some(g) => {
                for (c, v) in g.iter().enumerate() {
                    finite(&format!("flow.gravity[{c}]"), *v)?;
                }
                [units.acceleration(g[0]), units.acceleration(g[1])]
            }
        };
        config.gravity = gravity;
        config.contact = self.contact(&units, gravity)?;
        let nu_lattice = units.viscosity(viscosity);
        let mut settling: Option<f64> = None;
        for (label, b) in self.all_bodies()? {
            let name = |f: &str| format!("{label}.{f}");
            let density_ratio = match b.density {
                None => 1.0,
                Some(rho) => {
                    let ratio = rho / self.fluid.density;
                    let (lo, hi) = (crate::MIN_DENSITY_RATIO, crate::MAX_DENSITY_RATIO);
                    if !(rho.is_finite() && (lo..=hi).contains(&ratio)) {
                        return Err(Error::out_of_range(
                            name("density"),
                            format!("{rho} kg/m³"),
                            format!(
                                "must be between {lo} and {hi} times fluid.density = {} kg/m³",
                                self.fluid.density
                            ),
                        ));
                    }
                    ratio
                }
            };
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
            let (mut g, mut kappa) = (units.modulus(g_phys), units.modulus(b.bulk_modulus));
            if b.fluid_bulk_correction {
                let s = crate::solid::fluid_bulk_scale(g, kappa, density_ratio).ok_or_else(|| {
                    Error::out_of_range(
                        name("fluid_bulk_correction"),
                        true,
                        format!(
                            "needs shear_modulus > 0 and bulk_modulus > 0 (here {g_phys} Pa and {} Pa)",
                            b.bulk_modulus
                        ),
                    )
                })?;
                (g, kappa) = (s * g, s * kappa);
            }
            let tau_s = b.tau.unwrap_or(self.fluid.tau);
            if g > 0.0 {
                // κ/G as the user meant it: 0.45 / 0.15 is 3 within rounding.
                let ratio = (kappa / g * 1e9).round() / 1e9;
                // The envelope was measured at the fluid's density. A body's waves have
                // speed² G/ρ_s, and the noise box of the envelope at ρ_s/ρ_f = 2 and 10
                // is stable to 2 and 8–10 times the G it is at 1 (docs/validation.md,
                // "Denser solids"), so a body is held to G/ρ_s, lighter or denser.
                let g_held = g / density_ratio;
                match largest_accepted_shear_modulus(tau_s, ratio) {
                    Some(limit) if g_held <= limit => {}
                    Some(limit) => {
                        return Err(Error::out_of_range(
                            name("shear_modulus"),
                            if g_held == g {
                                format!("{g_phys} Pa (lattice {g:.4e})")
                            } else {
                                format!(
                                    "{g_phys} Pa (lattice {g:.4e}, {g_held:.4e} per the body's density)"
                                )
                            },
                            format!(
                                "the coupled step is stable up to lattice G = {limit:.4e} at τ = {tau_s} and κ/G = {ratio:.2} \
                                 (src/stability.rs, half the measured limit): a finer Δx or a smaller τ lowers lattice G"
                            ),
                        ));
                    }
                    None => {
                        let taus = crate::stability::SWEEP_TAUS;
                        let (first, last) = (taus[0], taus[taus.len() - 1]);
                        let kappas = crate::stability::SWEEP_KAPPA_RATIOS;
                        let why = format!(
                            "the stability envelope was measured for {} ≤ κ/G ≤ {} and {first} ≤ τ ≤ {last} only",
                            kappas[0],
                            kappas[kappas.len() - 1]
                        );
                        return Err(if (first..=last).contains(&tau_s) {
                            Error::out_of_range(
                                format!("{} / shear_modulus", name("bulk_modulus")),
                                format!("{ratio} at τ = {tau_s}"),
                                why,
                            )
                        } else if b.tau.is_some() {
                            Error::out_of_range(name("tau"), tau_s, why)
                        } else {
                            Error::out_of_range(
                                "fluid.tau",
                                format!("{tau_s} (the body's τ too, having none of its own)"),
                                why,
                            )
                        });
                    }
                }
            }
            largest_g = Some(largest_g.map_or(g, |m: f64| m.max(g)));
            let wave = (g / density_ratio).sqrt();
            fastest_wave = Some(fastest_wave.map_or(wave, |m: f64| m.max(wave)));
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
            if density_ratio != 1.0
                && gravity != [0.0; 2]
                && let Some((lo, hi)) = b.shape.body_shape(|v| units.length(v)).bounding_box()
            {
                let radius = 0.5 * (hi[0] - lo[0]).min(hi[1] - lo[1]);
                let u = settling_speed(
                    density_ratio,
                    gravity[0].hypot(gravity[1]),
                    radius,
                    nu_lattice,
                );
                settling = Some(settling.map_or(u, |m: f64| m.max(u)));
            }
            if b.density.is_some() {
                // Clamped bodies go without the equilibrium correction, so they have a
                // calm range of their own (`units::CALM_CLAMPED_DENSITY_RATIOS`).
                let ratios = if b.clamped_to.is_some() {
                    &mut clamped_density_ratios
                } else {
                    &mut density_ratios
                };
                let [lo, hi] = ratios.unwrap_or([density_ratio; 2]);
                *ratios = Some([lo.min(density_ratio), hi.max(density_ratio)]);
            }
            let mut body = Body::whole_domain(g, kappa);
            body.density = density_ratio;
            body.tau = b.tau;
            body.tau_in_shell = b.tau_in_shell;
            body.density_relaxation = b.density_relaxation.unwrap_or(0.0);
            if let Some(damping) = b.damping {
                if !(damping.is_finite() && damping >= 0.0) {
                    return Err(Error::out_of_range(
                        name("damping"),
                        damping,
                        "must be a finite rate ≥ 0, in 1/s",
                    ));
                }
                // Per second to per step.
                body.damping = damping / units.time(1.0);
                if body.damping > crate::solid::MAX_DAMPING {
                    return Err(Error::out_of_range(
                        name("damping"),
                        format!("{damping} 1/s ({:.4} per step)", body.damping),
                        format!(
                            "must be at most {:.1} 1/s at this Δt ({} per step)",
                            crate::solid::MAX_DAMPING * units.time(1.0),
                            crate::solid::MAX_DAMPING
                        ),
                    ));
                }
            }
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
            body.clamped_to = b.clamped_to;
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
            shear_wave_speed: fastest_wave,
            settling_speed: settling,
            density_ratios,
            clamped_density_ratios,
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
        let force_references = self.obstacles(&mut config, &units, u_scale)?;
        config.probes = self
            .probes
            .iter()
            .map(|p| crate::solid::Probe {
                body: p.body,
                point: [units.length(p.point[0]), units.length(p.point[1])],
            })
            .collect();
        config.validate()?;
        Ok(Resolved {
            config,
            units,
            lattice,
            steps: self.run.steps,
            every: self.run.every,
            force_references,
        })
    }
}

/// The speed a body of density ratio `ratio` and radius `radius` settles (or rises) at
/// under gravity `g` in a fluid of viscosity `nu`, all lattice units: the smaller of
/// the viscous estimate |ρ_s/ρ_f − 1| g r² / (4ν) and the drag estimate
/// √(|ρ_s/ρ_f − 1| g π r) (weight against ½ ρ U² 2r with a drag coefficient of 1). For
/// Glowinski's settling disc (SPEC §10 `settle`) it is 1.4 times the speed reached.
pub(crate) fn settling_speed(ratio: f64, g: f64, radius: f64, nu: f64) -> f64 {
    let excess = (ratio - 1.0).abs();
    let viscous = excess * g * radius * radius / (4.0 * nu);
    let drag = (excess * g * PI * radius).sqrt();
    viscous.min(drag)
}

impl Case {
    /// Every body: the listed ones, named `bodies[k]`, then each array's discs, named
    /// `body_arrays[a] disc (i, j)`. An array that does not fit the domain, or whose
    /// discs would overlap, is refused.
    /// Adds the obstacles to `config` and returns their force references: Ū the inlet's
    /// mean velocity (or else `u_scale`), D as given or the shape's extent across x.
    fn obstacles(
        &self,
        config: &mut Config,
        units: &Units,
        u_scale: f64,
    ) -> Result<Vec<ForceReference>> {
        let d = &self.domain;
        let inlet = [d.left, d.right, d.bottom, d.top]
            .iter()
            .find_map(|s| match s {
                SideSpec::Inlet { mean_velocity, .. } => Some(*mean_velocity),
                _ => None,
            });
        let velocity = units.velocity(inlet.unwrap_or(u_scale));
        let mut references = Vec::with_capacity(self.obstacles.len());
        for (k, o) in self.obstacles.iter().enumerate() {
            let name = |f: &str| format!("obstacles[{k}].{f}");
            let shape = o.shape.body_shape(|v| units.length(v));
            shape.validate(&name("shape"))?;
            let length = match (o.reference_length, shape.bounding_box()) {
                (Some(l), _) => units.length(positive(&name("reference_length"), l)?),
                (None, Some((lo, hi))) => hi[1] - lo[1],
                (None, None) => {
                    return Err(Error::out_of_range(
                        name("shape"),
                        "whole_domain",
                        "an obstacle is a disc, rectangle, star or polygon",
                    ));
                }
            };
            if velocity <= 0.0 {
                return Err(Error::out_of_range(
                    "flow.velocity_scale",
                    units.velocity_si(velocity),
                    "an obstacle's force coefficients need a velocity scale > 0 (or an inlet)",
                ));
            }
            config.obstacles.push(crate::obstacle::Obstacle::new(shape));
            references.push(ForceReference { velocity, length });
        }
        Ok(references)
    }

    fn all_bodies(&self) -> Result<Vec<(String, BodySpec)>> {
        let mut out: Vec<(String, BodySpec)> = self
            .bodies
            .iter()
            .enumerate()
            .map(|(k, b)| (format!("bodies[{k}]"), b.clone()))
            .collect();
        for (a, array) in self.body_arrays.iter().enumerate() {
            let name = |f: &str| format!("body_arrays[{a}].{f}");
            let [cx, cy] = array.counts;
            let count = cx.saturating_mul(cy);
            if count == 0 || count > crate::solid::MAX_BODIES {
                return Err(Error::out_of_range(
                    name("counts"),
                    format!("[{cx}, {cy}]"),
                    format!("must give between 1 and {} discs", crate::solid::MAX_BODIES),
                ));
            }
            let radius = positive(&name("radius"), array.radius)?;
            for axis in 0..2 {
                finite(&name(&format!("first[{axis}]")), array.first[axis])?;
                let pitch = positive(&name(&format!("pitch[{axis}]")), array.pitch[axis])?;
                if array.counts[axis] > 1 && pitch <= 2.0 * radius {
                    return Err(Error::out_of_range(
                        name(&format!("pitch[{axis}]")),
                        format!("{pitch} m"),
                        format!(
                            "must exceed the discs' diameter {} m, or they overlap",
                            2.0 * radius
                        ),
                    ));
                }
                let size = self.domain.size[axis];
                let lo = array.first[axis] - radius;
                let hi = array.first[axis] + (array.counts[axis] - 1) as f64 * pitch + radius;
                let periodic = if axis == 0 {
                    self.domain.left == SideSpec::Periodic
                } else {
                    self.periodic_y()
                };
                if !periodic && (lo < 0.0 || hi > size) {
                    return Err(Error::out_of_range(
                        name("counts"),
                        format!("[{cx}, {cy}]"),
                        format!(
                            "more discs than fit: along {} they span {lo:.4} to {hi:.4} m, beyond the domain's 0 to {size} m",
                            ["x", "y"][axis]
                        ),
                    ));
                }
            }
            for j in 0..cy {
                for i in 0..cx {
                    let center = [
                        array.first[0] + i as f64 * array.pitch[0],
                        array.first[1] + j as f64 * array.pitch[1],
                    ];
                    out.push((
                        format!("body_arrays[{a}] disc ({i}, {j})"),
                        BodySpec {
                            shape: ShapeSpec::Disc { center, radius },
                            shear_modulus: array.shear_modulus,
                            bulk_modulus: array.bulk_modulus,
                            density: array.density,
                            tau: array.tau,
                            tau_in_shell: array.tau_in_shell,
                            density_relaxation: array.density_relaxation,
                            damping: None,
                            fluid_bulk_correction: false,
                            band_layers: array.band_layers,
                            anchor: None,
                            clamped_to: None,
                        },
                    ));
                }
            }
        }
        if out.len() > crate::solid::MAX_BODIES {
            return Err(Error::out_of_range(
                "bodies and body_arrays",
                format!("{} bodies", out.len()),
                format!("at most {}", crate::solid::MAX_BODIES),
            ));
        }
        Ok(out)
    }

    /// The contact parameters in lattice units; walls on by default under gravity.
    fn contact(&self, units: &Units, gravity: [f64; 2]) -> Result<crate::solid::Contact> {
        let spec = self.contact.unwrap_or_default();
        let defaults = crate::solid::Contact::default();
        let stiffness = match spec.stiffness {
            None => defaults.stiffness,
            Some(pa) => {
                if !(pa.is_finite() && pa >= 0.0) {
                    return Err(Error::out_of_range(
                        "contact.stiffness",
                        format!("{pa} Pa"),
                        "must be a finite number ≥ 0",
                    ));
                }
                units.modulus(pa)
            }
        };
        let wall_range = match spec.wall_range {
            None => defaults.wall_range,
            Some(m) => units.length(positive("contact.wall_range", m)?),
        };
        let contact = crate::solid::Contact {
            strength: spec.strength.unwrap_or(defaults.strength),
            stiffness,
            walls: spec.walls.unwrap_or(gravity != [0.0; 2]),
            wall_range,
            wall_strength: spec.wall_strength.unwrap_or(defaults.wall_strength),
        };
        contact.validate()?;
        Ok(contact)
    }
}
