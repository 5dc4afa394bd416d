//! The presets of SPEC §6, as cases in SI units.

use super::*;

/// The names of the presets, in the order `lbrmt cases` lists them.
pub const PRESETS: [&str; 15] = [
    "poiseuille",
    "taylor-green",
    "shear-wave",
    "sheet",
    "rotor",
    "two-rotors",
    "cavity-disc",
    "settle",
    "dkt",
    "mix",
    "cylinder",
    "cylinder-re100",
    "turek-hron-fsi1",
    "turek-hron-fsi2",
    "turek-hron-fsi3",
];

/// A closed box of `size` m with nodes of `dx`, walls on every side.
fn walled_box(size: [f64; 2], dx: f64) -> DomainSpec {
    DomainSpec {
        size,
        dx,
        left: SideSpec::Wall,
        right: SideSpec::Wall,
        bottom: SideSpec::Wall,
        top: SideSpec::Wall,
    }
}

/// Turek & Hron (2006)'s FSI cases: the cylinder of Schäfer & Turek in a 2.5 m channel,
/// the beam 0.35 × 0.02 m clamped behind it (the rectangle from the cylinder's centre to
/// the tip A), A followed by a probe; ρ_f = 1000 kg/m³, ν_s = 0.4, so κ = λ + μ = 5μ in
/// plane strain. The inflow of mean `mean` m/s ramps over 2 s; the beam has shear
/// modulus `shear_modulus` Pa, density `density` kg/m³ (the fluid's if `None`) and its
/// own τ over its blur shell too; Δx = 2.5 mm (8 nodes across the beam).
fn turek_hron(
    name: &str,
    mean: f64,
    (shear_modulus, density): (f64, Option<f64>),
    (tau_f, tau_s): (f64, f64),
    steps: u64,
) -> Case {
    let mut case = cylinder_channel(name, mean, 2.0, tau_f, steps);
    case.domain.size = [2.5, 0.41];
    case.domain.dx = 0.0025;
    case.fluid.density = 1000.0;
    case.bodies = vec![BodySpec {
        shape: ShapeSpec::Rectangle {
            center: [0.4, 0.2],
            size: [0.4, 0.02],
        },
        shear_modulus,
        bulk_modulus: 5.0 * shear_modulus,
        density,
        tau: Some(tau_s),
        band_layers: None,
        tau_in_shell: true,
        density_relaxation: None,
        damping: None,
        fluid_bulk_correction: false,
        anchor: None,
        clamped_to: Some(0),
    }];
    case.probes = vec![ProbeSpec {
        body: 0,
        point: [0.6, 0.2],
    }];
    case
}

/// The damping of FSI1's beam, 1/s: some 2ω of its swing about its rest (ω ≈ 4.2/s)
/// times the three its mass must move with the fluid's (`docs/method.md`, "Damping a
/// steady structure").
const FSI1_DAMPING: f64 = 25.0;

/// The density relaxation of the presets' bodies that travel or sit in a flow: it keeps
/// their fluid's mass on their map, which without it comes apart from the map as the
/// flow passes (`docs/method.md`, "Tying the body's mass to its map").
const PRESET_DENSITY_RELAXATION: Option<f64> = Some(0.01);

/// A stiff disc of water-like density ratio `density / 1000` for the settling cases:
/// κ = 0 and τ_s = 1, where the stability envelope admits the largest G (the solid
/// viscosity hardly acts in a body that hardly deforms).
fn stiff_disc(center: [f64; 2], radius: f64, shear_modulus: f64, density: f64) -> BodySpec {
    BodySpec {
        shape: ShapeSpec::Disc { center, radius },
        shear_modulus,
        bulk_modulus: 0.0,
        density: Some(density),
        tau: Some(1.0),
        band_layers: None,
        tau_in_shell: false,
        density_relaxation: PRESET_DENSITY_RELAXATION,
        damping: None,
        fluid_bulk_correction: false,
        anchor: None,
        clamped_to: None,
    }
}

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
        body_arrays: Vec::new(),
        obstacles: Vec::new(),
        probes: Vec::new(),
        contact: None,
        run: RunSpec { steps, every: 500 },
    }
}

/// Schäfer & Turek (1996)'s channel, 2.2 × 0.41 m, with its cylinder of r = 0.05 m at
/// (0.2, 0.2): a parabolic inlet of mean `mean_velocity` (ramped over `ramp` s) on the
/// left, an outlet on the right, walls at the bottom and top; ρ = 1, ν = 10⁻³ m²/s.
/// Δx = 5 mm is 20 nodes across the cylinder; the force coefficients take Ū = the mean
/// inflow and D = 0.1 m (their definition); the Reynolds number the run prints is on
/// the peak inflow, 1.5 times theirs.
fn cylinder_channel(name: &str, mean_velocity: f64, ramp: f64, tau: f64, steps: u64) -> Case {
    Case {
        name: name.into(),
        domain: DomainSpec {
            size: [2.2, 0.41],
            dx: 0.005,
            left: SideSpec::Inlet {
                profile: InletProfile::Parabolic,
                mean_velocity,
                ramp,
            },
            right: SideSpec::Outlet { density: None },
            bottom: SideSpec::Wall,
            top: SideSpec::Wall,
        },
        fluid: FluidSpec {
            density: 1.0,
            viscosity: Some(1e-3),
            reynolds: None,
            tau,
        },
        flow: FlowSpec {
            length_scale: Some(0.1),
            ..FlowSpec::default()
        },
        bodies: Vec::new(),
        body_arrays: Vec::new(),
        probes: Vec::new(),
        obstacles: vec![ObstacleSpec {
            shape: ShapeSpec::Disc {
                center: [0.2, 0.2],
                radius: 0.05,
            },
            reference_length: None,
        }],
        contact: None,
        run: RunSpec {
            steps,
            every: steps / 20,
        },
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
        tau_in_shell: false,
        density_relaxation: None,
        damping: None,
        fluid_bulk_correction: false,
        anchor: Some(AnchorSpec {
            radius: 0.05,
            amplitude,
            period: 80.0,
        }),
        clamped_to: None,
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
                body_arrays: Vec::new(),
                obstacles: Vec::new(),
                probes: Vec::new(),
                contact: None,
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
            body_arrays: Vec::new(),
            obstacles: Vec::new(),
            probes: Vec::new(),
            contact: None,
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
                tau_in_shell: false,
                density_relaxation: None,
                damping: None,
                fluid_bulk_correction: false,
                anchor: None,
                clamped_to: None,
            }],
            body_arrays: Vec::new(),
            obstacles: Vec::new(),
            probes: Vec::new(),
            contact: None,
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
                tau_in_shell: false,
                density_relaxation: None,
                damping: None,
                fluid_bulk_correction: false,
                anchor: None,
                clamped_to: None,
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
        // Schäfer & Turek 1996, 2D-1: Re = 20 on the mean inflow 0.2 m/s, steady. τ = 0.6
        // puts the peak inflow at lattice 0.05 (Δt = 0.83 ms). The inflow ramps over 4 s,
        // longer than the channel's slowest sound wave (inlet to outlet and back twice,
        // 2.5 s at this Δx), which a quicker start rings and the fluid hardly damps;
        // 24 s (two flow-throughs) brings C_D to within 0.3 % of its end value.
        "cylinder" => cylinder_channel(name, 0.2, 4.0, 0.6, 28_800),
        // 2D-2: Re = 100 on the mean inflow 1 m/s, periodic shedding, at 40 nodes across
        // the cylinder (at 20, C_D's peak is 1.7 % above the benchmark's). τ = 0.53 puts
        // the peak inflow at lattice 0.0375 (Δt = 62.5 µs); 16 s holds some 50 periods.
        "cylinder-re100" => {
            let mut case = cylinder_channel(name, 1.0, 1.0, 0.53, 256_000);
            case.domain.dx = 0.0025;
            case
        }
        // Turek & Hron 2006, FSI1: steady. 8 nodes across the beam; τ_f = 0.506 puts its
        // lattice G at 0.0125, which the beam holds with its own τ_s = 1.5 over its blur
        // shell too (without the shell it blows up: FSI1 is steady, so the solid
        // viscosity does not change its answer; docs/method.md). Its fluid is tied to its
        // map, and it is damped (FSI1_DAMPING), which vanishes at rest and takes out its
        // swing about it; the flow's own slower approach to rest sets the run's length
        // (docs/method.md, "Damping a steady structure"). 7 s of flow.
        "turek-hron-fsi1" => {
            let mut case = turek_hron(name, 0.2, (5e5, None), (0.506, 1.5), 560_000);
            case.bodies[0].density_relaxation = PRESET_DENSITY_RELAXATION;
            case.bodies[0].damping = Some(FSI1_DAMPING);
            case
        }
        // FSI2: μ_s = 0.5 MPa, ρ_s = 10 ρ_f, Ū = 1 m/s (Re 100), periodic. The same grid;
        // τ_f = 0.506 puts the lattice G at 0.0125 again, which the bulk envelope admits
        // at ρ_s/ρ_f = 10 from τ_s = 0.55. The beam's interface is less stable than its
        // bulk: τ_s 0.55, 0.6, 0.8 and 1.0 blow up at the tip within the 2 s ramp, and
        // 1.5, the least τ_s tried that does not, stops at 6.7 s, the excess density
        // feeding back at the beam's corners (docs/method.md, "The heavy beam, FSI2").
        // τ_s = 1.5 damps the 2 Hz mode in some 3.8 s, 7.6 periods. 15 s of flow.
        // Its beam goes without the density relaxation: at 0.01 the run passed 6.7 s but
        // the beam hardly swung and the forces spiked from 6.7 s (docs/method.md).
        "turek-hron-fsi2" => turek_hron(name, 1.0, (5e5, Some(1.0e4)), (0.506, 1.5), 1_200_000),
        // FSI3: μ_s = 2 MPa, Ū = 2 m/s (Re 200), periodic. 10 nodes across the beam (Δx =
        // 2 mm): at FSI1's 8 its frequency is 5.9 % above the benchmark's. τ_f = 0.50375
        // puts the lattice G at 0.0125 (Δt = 5 µs), and τ_s = 0.8 is the least τ whose
        // envelope admits it: a Kelvin–Voigt viscosity that damps the 5.3 Hz mode in some
        // 36 s, 190 periods. The beam's fluid is tied to its map: without it the beam's
        // density mismatch grew from 8 s and the forces rang ever harder (docs/method.md,
        // "The oscillating case"). 10 s of flow.
        "turek-hron-fsi3" => {
            let mut case = turek_hron(name, 2.0, (2e6, None), (0.50375, 0.8), 2_000_000);
            case.domain.dx = 0.002;
            case.bodies[0].density_relaxation = PRESET_DENSITY_RELAXATION;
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
                tau_in_shell: false,
                density_relaxation: None,
                damping: None,
                fluid_bulk_correction: false,
                anchor: None,
                clamped_to: None,
            }],
            body_arrays: Vec::new(),
            obstacles: Vec::new(),
            probes: Vec::new(),
            contact: None,
            run: RunSpec {
                steps: 40_000,
                every: 1000,
            },
        },
        // Glowinski et al. 2001, case A: a disc of d = 0.25 cm, ρ_s = 1.25 g/cm³ settling
        // from (1, 4) cm in a 2 × 6 cm channel of water-like fluid (ν = 0.1 cm²/s); in SI.
        // d = 20 nodes; τ = 0.6 puts the peak speed (Re 17.3: 6.9 cm/s) at lattice
        // 0.029; G = 460 Pa is lattice 0.080, G/(ρU²) ≈ 96: round to well under 1 %.
        "settle" => Case {
            name: name.into(),
            domain: walled_box([0.02, 0.06], 1.25e-4),
            fluid: FluidSpec {
                density: 1000.0,
                viscosity: Some(1e-5),
                reynolds: None,
                tau: 0.6,
            },
            flow: FlowSpec {
                gravity: Some([0.0, -9.81]),
                velocity_scale: Some(0.07),
                length_scale: Some(0.0025),
                ..FlowSpec::default()
            },
            bodies: vec![stiff_disc([0.01, 0.04], 0.00125, 460.0, 1250.0)],
            body_arrays: Vec::new(),
            obstacles: Vec::new(),
            probes: Vec::new(),
            contact: None,
            run: RunSpec {
                steps: 9600,
                every: 400,
            },
        },
        // Drafting, kissing, tumbling: two discs of d = 0.2 cm, ρ_s = 1.01 g/cm³, in a
        // 2 × 8 cm box of ν = 0.01 cm²/s, for 6 s; d = 16 nodes, τ = 0.52 puts 4 cm/s at
        // lattice 0.033, G = 80 Pa is lattice 0.056 (G/(ρU²) ≈ 50).
        "dkt" => Case {
            name: name.into(),
            domain: walled_box([0.02, 0.08], 1.25e-4),
            fluid: FluidSpec {
                density: 1000.0,
                viscosity: Some(1e-6),
                reynolds: None,
                tau: 0.52,
            },
            flow: FlowSpec {
                gravity: Some([0.0, -9.81]),
                velocity_scale: Some(0.04),
                length_scale: Some(0.002),
                ..FlowSpec::default()
            },
            bodies: vec![
                stiff_disc([0.01, 0.068], 0.001, 80.0, 1010.0),
                stiff_disc([0.00999, 0.072], 0.001, 80.0, 1010.0),
            ],
            body_arrays: Vec::new(),
            obstacles: Vec::new(),
            probes: Vec::new(),
            contact: None,
            run: RunSpec {
                steps: 57_600,
                every: 960,
            },
        },
        // yue-sun/lbrmt `sims/fsi_mix.cfg`: a 300 × 300 box (1 m, ν = 5e-3, τ = 1),
        // 10 × 10 discs of radius 12 nodes at a pitch of 29 (κ = 0), the upper half
        // 1.25 ρ_f, the lower 0.83 ρ_f. The cfg gives no gravity. Ours, 10 m/s², lets the
        // halves trade places within the 50 000 steps (4 m/s² got them halfway). Its
        // G = 0.1 ρ_f (100 Pa, lattice 1.2e-3) is far too soft for that weight: a column
        // of five heavy discs presses on the lowest with several G, which flattened discs
        // and pushed surfaces through the contact's reach. G = 2000 Pa (lattice 0.025,
        // inside the envelope at τ = 1) keeps them apart (docs/validation.md).
        "mix" => {
            let pitch = 29.0 / 300.0;
            let first = 19.5 / 300.0;
            let array = |y: f64, density: f64| BodyArraySpec {
                counts: [10, 5],
                first: [first, y],
                pitch: [pitch, pitch],
                radius: 0.04,
                shear_modulus: 2000.0,
                bulk_modulus: 0.0,
                density: Some(density),
                tau: None,
                band_layers: None,
                tau_in_shell: false,
                // At 0.01, as settle and dkt; with 0.1 the run stopped at step 42 350, a
                // light disc's neighbourhood past the Mach check (docs/method.md, "The
                // suspension presets").
                density_relaxation: PRESET_DENSITY_RELAXATION,
            };
            Case {
                name: name.into(),
                domain: walled_box([1.0, 1.0], 1.0 / 300.0),
                fluid: FluidSpec {
                    density: 1000.0,
                    viscosity: Some(5e-3),
                    reynolds: None,
                    tau: 1.0,
                },
                flow: FlowSpec {
                    gravity: Some([0.0, -10.0]),
                    velocity_scale: Some(0.08),
                    length_scale: Some(0.08),
                    ..FlowSpec::default()
                },
                bodies: Vec::new(),
                body_arrays: vec![array(first, 830.0), array(first + 5.0 * pitch, 1250.0)],
                obstacles: Vec::new(),
                probes: Vec::new(),
                contact: None,
                run: RunSpec {
                    steps: 50_000,
                    every: 500,
                },
            }
        }
        other => {
            return Err(Error::out_of_range(
                "case",
                other,
                format!("must be one of {} or a .toml file", PRESETS.join(", ")),
            ));
        }
    })
}
