//! The cases `lbrmt bench` times, shared with the criterion benches
//! (`benches/kernels.rs` includes this file).

use lbrmt::{Boundaries, Config, Forcing, Specialisation, Variant};

/// The benchmark case for a variant: a periodic box driven by a small body force, given
/// per node for `/field` variants (so they read the force and label arrays).
pub fn bench_config(kernel: Variant, nx: usize, ny: usize, threads: usize, pin: bool) -> Config {
    let mut config = Config::new(nx, ny, 0.8);
    config.boundaries = Boundaries::periodic();
    config.forcing = Forcing::Uniform([1e-7, 0.0]);
    if kernel.specialisation() == Some(Specialisation::Field) {
        config.forcing = Forcing::Field {
            fx: vec![1e-7; nx * ny],
            fy: vec![0.0; nx * ny],
        };
        config.materials = vec![0.9];
    }
    config.kernel = Some(kernel);
    config.threads = Some(threads);
    config.pin_threads = pin;
    config
}

/// The coupled cases `lbrmt bench --fsi` times (SPEC §6 values, in lattice units).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FsiCase {
    /// `sheet`: 300 × 100, walls top and bottom, periodic in x, a 20 × 30 sheet at
    /// (60, 50) in a body-force channel flow with u_max = 1/60, τ = 1, G = 1e-4, κ = 3G.
    Sheet,
    /// `cavity-disc`: 200 × 200 lid-driven cavity (u_lid = 1/12, τ = 1, Re = 100) with a
    /// disc of radius 40 at (120, 100), G = 0.1 u_lid² ≈ 6.94e-4, κ = 0.
    CavityDisc,
}

impl FsiCase {
    /// Both cases.
    pub const ALL: [FsiCase; 2] = [FsiCase::Sheet, FsiCase::CavityDisc];

    /// The case's preset name.
    pub fn name(self) -> &'static str {
        match self {
            FsiCase::Sheet => "sheet",
            FsiCase::CavityDisc => "cavity-disc",
        }
    }

    /// The case with its body, or the same grid and flow without it.
    pub fn config(self, with_body: bool, threads: usize, pin: bool) -> Config {
        use lbrmt::{Body, BodyShape, Side};
        let tau = 1.0;
        let (mut config, body) = match self {
            FsiCase::Sheet => {
                let (nx, ny) = (300, 100);
                let mut config = Config::new(nx, ny, tau);
                config.boundaries = Boundaries::channel();
                let u_max = 1.0 / 60.0;
                let force = 8.0 * lbrmt_kernels::d2q9::viscosity(tau) * u_max / (ny * ny) as f64;
                config.forcing = Forcing::Uniform([force, 0.0]);
                let mut body = Body::whole_domain(1e-4, 3e-4);
                body.shape = BodyShape::Rectangle {
                    center: [60.0, 50.0],
                    width: 20.0,
                    height: 30.0,
                };
                (config, body)
            }
            FsiCase::CavityDisc => {
                let n = 200;
                let lid = 1.0 / 12.0;
                let mut config = Config::new(n, n, tau);
                config.boundaries = Boundaries {
                    left: Side::Wall,
                    right: Side::Wall,
                    bottom: Side::Wall,
                    top: Side::MovingWall { speed: lid },
                };
                let mut body = Body::whole_domain(0.1 * lid * lid, 0.0);
                body.shape = BodyShape::Disc {
                    center: [120.0, 100.0],
                    radius: 40.0,
                };
                (config, body)
            }
        };
        if with_body {
            config.bodies = vec![body];
        }
        config.threads = Some(threads);
        config.pin_threads = pin;
        config
    }
}
