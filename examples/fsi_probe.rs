//! Throughput of the `sheet` case with and without its sheet (2 threads, 2 000 steps after
//! 500 of warm-up): `cargo run --release --example fsi_probe`.
use lbrmt::{Body, BodyShape, Config, Simulation};
use std::time::Instant;

fn case(with_sheet: bool) -> Config {
    let (nx, ny, tau) = (300, 100, 1.0);
    let force = 8.0 * lbrmt_kernels::d2q9::viscosity(tau) * (1.0 / 60.0) / (ny * ny) as f64;
    let mut config = Config::new(nx, ny, tau);
    config.boundaries = lbrmt::Boundaries::channel();
    config.forcing = lbrmt::Forcing::Uniform([force, 0.0]);
    config.threads = Some(2);
    if with_sheet {
        let mut body = Body::whole_domain(1e-4, 3e-4);
        body.shape = BodyShape::Rectangle {
            center: [60.0, 50.0],
            width: 20.0,
            height: 30.0,
        };
        body.band_layers = Some(6);
        config.bodies = vec![body];
    } else {
        // The same per-node force path the coupled run takes.
        config.forcing = lbrmt::Forcing::Field {
            fx: vec![force; nx * ny],
            fy: vec![0.0; nx * ny],
        };
    }
    config
}

fn main() {
    for with_sheet in [false, true] {
        let mut sim = Simulation::new(case(with_sheet)).expect("the sheet case");
        sim.run(500);
        let start = Instant::now();
        sim.run(2000);
        let mlups = 300.0 * 100.0 * 2000.0 / start.elapsed().as_secs_f64() / 1e6;
        println!(
            "{}: {mlups:.1} MLUPS ({})",
            if with_sheet {
                "sheet"
            } else {
                "fluid only, per-node force"
            },
            sim.kernel()
        );
    }
}
