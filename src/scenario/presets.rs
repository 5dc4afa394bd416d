//! The presets of SPEC §6, as cases in SI units.

use super::*;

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
