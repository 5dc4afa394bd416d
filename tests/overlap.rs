//! The overlapped coupled step (the fluid rows away from the bodies updated while the
//! bodies move) must give the bits of the plain sequence: solid step, then the LB step.
//! The two-buffer kernel on one thread takes the plain sequence; the in-place kernel on
//! two threads overlaps. Two bodies, one with a τ of its own, are carried along a
//! periodic channel far enough that their windows follow them across rows and across
//! the periodic edge.

use lbrmt::{Body, BodyShape, Boundaries, Config, Forcing, Side, Simulation, Variant};
use lbrmt_kernels::d2q9::viscosity;

fn channel(kernel: &str, threads: usize) -> Simulation {
    let (nx, ny, tau) = (40, 120, 0.8);
    let mut config = Config::new(nx, ny, tau);
    config.boundaries = Boundaries {
        left: Side::Wall,
        right: Side::Wall,
        bottom: Side::Periodic,
        top: Side::Periodic,
    };
    let u_max = 0.06;
    let force = 8.0 * viscosity(tau) * u_max / (nx * nx) as f64;
    config.forcing = Forcing::Uniform([0.0, force]);
    let mut disc = Body::whole_domain(2e-3, 2e-3);
    disc.shape = BodyShape::Disc {
        center: [20.0, 95.0],
        radius: 6.0,
    };
    disc.tau = Some(1.1);
    let mut block = Body::whole_domain(1e-3, 3e-3);
    block.shape = BodyShape::Rectangle {
        center: [20.0, 40.0],
        width: 12.0,
        height: 8.0,
    };
    config.bodies = vec![disc, block];
    config.kernel = Some(kernel.parse::<Variant>().expect("a known kernel"));
    config.threads = Some(threads);
    // The flow needs a while to start; begin with it at its steady profile.
    config.initial = lbrmt::Initial::Fields {
        rho: vec![1.0; nx * ny],
        ux: vec![0.0; nx * ny],
        uy: (0..nx * ny)
            .map(|k| {
                let x = (k % nx) as f64 + 0.5;
                4.0 * u_max * x * (nx as f64 - x) / (nx * nx) as f64
            })
            .collect(),
    };
    Simulation::new(config).expect("the channel case")
}

#[test]
fn the_overlapped_step_gives_the_bits_of_the_sequential_one() {
    let steps = 1200;
    let mut plain = channel("fused-f64x8/field", 1);
    let mut overlapped = channel("fused-f64x8-aa/field", 2);
    let start = plain.body_area_and_centroid(0).unwrap().1;
    plain.run(steps);
    overlapped.run(steps);
    for sim in [&plain, &overlapped] {
        assert!(sim.failure().is_none(), "{:?}", sim.failure());
    }
    // Far enough that the windows have moved: the disc's centroid has travelled many
    // nodes up, across the periodic edge.
    let end = plain.body_area_and_centroid(0).unwrap().1;
    let travelled = (end[1] - start[1]).rem_euclid(120.0);
    assert!(
        travelled > 25.0,
        "the disc moved only {travelled:.1} nodes in y ({start:?} → {end:?})"
    );
    let fields = |sim: &Simulation| [sim.rho().to_vec(), sim.ux().to_vec(), sim.uy().to_vec()];
    assert!(
        fields(&plain) == fields(&overlapped),
        "ρ or u differ between the plain and the overlapped steps"
    );
    // Bit patterns, since the fields are NaN beyond the band.
    let body = |sim: &Simulation, k: usize| {
        let f = sim.body_fields(k).expect("a body with a shape");
        let [dx, dy] = f.displacement;
        [dx, dy, f.level_set].map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
    };
    for k in 0..2 {
        assert!(
            body(&plain, k) == body(&overlapped, k),
            "body {k}'s d or φ differ between the plain and the overlapped steps"
        );
    }
}
