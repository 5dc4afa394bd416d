//! The density relaxation that ties a body's fluid mass to its map
//! (`Body::density_relaxation`, `docs/method.md`, "Tying the body's mass to its map"):
//! it keeps mass and momentum, leaves bodies at rest at rest, gives the same bits in
//! every population layout and on any number of threads, and holds ρJ at ρ_rest where
//! without it the two drift apart.

use lbrmt::{Body, BodyShape, Boundaries, Config, Forcing, Obstacle, Side, Simulation, Variant};
use lbrmt_kernels::d2q9::viscosity;

/// A channel 120 × 48, periodic along x between walls, driven to a Poiseuille peak of
/// `peak`, τ = 0.8, with a soft disc (G = 0.025, κ = 3G, radius 10) clamped at its
/// centre to a fixed disc of radius 4, relaxing by `a`: a small
/// `docs/cases/clamped-disc.toml`. With `free_dense`, also a free disc twice the
/// fluid's density downstream, relaxing by `a` too.
fn clamped_disc(a: f64, peak: f64, free_dense: bool) -> Config {
    let (nx, ny, tau) = (120, 48, 0.8);
    let mut config = Config::new(nx, ny, tau);
    config.boundaries = Boundaries {
        left: Side::Periodic,
        right: Side::Periodic,
        bottom: Side::Wall,
        top: Side::Wall,
    };
    let force = 8.0 * viscosity(tau) * peak / (ny * ny) as f64;
    config.forcing = Forcing::Uniform([force, 0.0]);
    config.obstacles = vec![Obstacle::new(BodyShape::Disc {
        center: [36.0, 24.0],
        radius: 4.0,
    })];
    let mut disc = Body::whole_domain(0.025, 0.075);
    disc.shape = BodyShape::Disc {
        center: [36.0, 24.0],
        radius: 10.0,
    };
    disc.clamped_to = Some(0);
    disc.density_relaxation = a;
    config.bodies = vec![disc];
    if free_dense {
        let mut free = Body::whole_domain(0.02, 0.02);
        free.shape = BodyShape::Disc {
            center: [84.0, 26.0],
            radius: 7.0,
        };
        free.density = 2.0;
        free.density_relaxation = a;
        config.bodies.push(free);
    }
    config
}

fn run(mut config: Config, kernel: &str, threads: usize, steps: u64) -> Simulation {
    config.kernel = Some(kernel.parse::<Variant>().expect("a known kernel"));
    config.threads = Some(threads);
    let mut sim = Simulation::new(config).unwrap();
    sim.run(steps);
    assert!(sim.failure().is_none(), "{kernel}: {:?}", sim.failure());
    sim
}

/// Every population and ρ at every interior node, in order.
fn state(sim: &Simulation) -> Vec<u64> {
    let mut bits = Vec::new();
    for q in 0..9 {
        let f = sim.population(q).unwrap();
        for j in 0..sim.ny() {
            bits.extend(f.row(j).iter().map(|v| v.to_bits()));
        }
    }
    for j in 0..sim.ny() {
        bits.extend(sim.rho().row(j).iter().map(|v| v.to_bits()));
    }
    bits
}

/// The relaxation is added where each layout keeps the post-collision populations
/// before the boundary pass, so the two-buffer kernel on one thread and the in-place
/// kernel on two (its streaming and local halves, and an odd step left over) give the
/// same bits, as they do without it; and the relaxation does act (the state differs
/// from the unrelaxed run's).
#[test]
fn the_relaxation_gives_the_same_bits_in_place_and_in_two_buffers_on_one_or_two_threads() {
    let steps = 1201;
    let config = clamped_disc(0.1, 0.05, true);
    let two_buffer = state(&run(config.clone(), "fused-f64x4/field", 1, steps));
    for (kernel, threads) in [("fused-f64x4-aa/field", 2), ("fused-f64x4-aa/field", 1)] {
        let other = state(&run(config.clone(), kernel, threads, steps));
        let differing = two_buffer
            .iter()
            .zip(&other)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differing, 0, "{kernel} on {threads} threads");
    }
    let unrelaxed = state(&run(
        clamped_disc(0.0, 0.05, true),
        "fused-f64x4/field",
        1,
        steps,
    ));
    assert_ne!(two_buffer, unrelaxed, "the relaxation changed nothing");
}

/// In a periodic box, with no obstacle to leak through, the relaxation adds no mass
/// (each body's δρ sums to zero) and no momentum (rest-weighted populations carry
/// none): a soft disc of twice the fluid's density, deformed by a decaying shear wave,
/// keeps the box's mass to 1e-13 and its momentum to 1e-13 of the largest ρ|u| sum,
/// while its fluid's density is pulled toward its map's (the mismatch below 2e-3,
/// where without the relaxation it reaches 1.1e-2).
#[test]
fn the_relaxation_keeps_mass_and_momentum() {
    let (n, tau) = (64usize, 0.8);
    let mut config = Config::new(n, n, tau);
    let mut disc = Body::whole_domain(0.01, 0.03);
    disc.shape = BodyShape::Disc {
        center: [32.0, 32.0],
        radius: 12.0,
    };
    disc.density = 2.0;
    disc.density_relaxation = 0.2;
    config.bodies = vec![disc];
    let u0 = 0.02;
    let wave =
        |k: usize| u0 * (2.0 * std::f64::consts::PI * ((k / n) as f64 + 0.5) / n as f64).sin();
    config.initial = lbrmt::Initial::Fields {
        rho: vec![1.0; n * n],
        ux: (0..n * n).map(wave).collect(),
        uy: vec![0.0; n * n],
    };
    config.kernel = Some("fused-f64x4-aa/field".parse().unwrap());
    let mut sim = Simulation::new(config).unwrap();
    let (mass0, p0) = (sim.total_mass(), sim.total_momentum());
    let scale = (0..n)
        .flat_map(|j| sim.ux().row(j).iter().map(|u| u.abs()).collect::<Vec<_>>())
        .sum::<f64>();
    sim.run(3000);
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    let (mass, p) = (sim.total_mass(), sim.total_momentum());
    assert!(
        ((mass - mass0) / mass0).abs() < 1e-13,
        "mass {mass0} → {mass}"
    );
    for c in 0..2 {
        assert!(
            (p[c] - p0[c]).abs() < 1e-13 * scale,
            "momentum[{c}] {} → {} (scale {scale})",
            p0[c],
            p[c]
        );
    }
    let mismatch = sim.body_motion(0).unwrap().density_mismatch;
    assert!(mismatch < 2e-3, "density mismatch {mismatch:e}");
}

/// Bodies of density 0.5, 1, 2 and 10 times the fluid's at rest in fluid at rest stay
/// at rest with the relaxation on: their fluid is at ρ_rest and J = 1, so δρ is at most
/// round-off (velocities below 1e-12 after 1 000 steps, SPEC §9's bound for bodies at
/// rest, and the density within 1e-12 of where it started).
#[test]
fn bodies_at_rest_stay_at_rest_with_the_relaxation() {
    for density in [0.5, 1.0, 2.0, 10.0] {
        let n = 48usize;
        let mut config = Config::new(n, n, 1.0);
        let mut disc = Body::whole_domain(0.02, 0.02);
        disc.shape = BodyShape::Disc {
            center: [24.0, 24.0],
            radius: 9.0,
        };
        disc.density = density;
        disc.tau = Some(1.0);
        disc.density_relaxation = 0.5;
        config.bodies = vec![disc];
        let mut sim = Simulation::new(config).unwrap();
        let rho0: Vec<f64> = (0..n).flat_map(|j| sim.rho().row(j).to_vec()).collect();
        sim.run(1000);
        assert!(sim.failure().is_none(), "{density}: {:?}", sim.failure());
        let mut worst_u = 0.0_f64;
        let mut worst_rho = 0.0_f64;
        for j in 0..n {
            for i in 0..n {
                worst_u = worst_u.max(sim.ux().at(i, j).hypot(sim.uy().at(i, j)));
                worst_rho = worst_rho.max((sim.rho().at(i, j) - rho0[j * n + i]).abs());
            }
        }
        assert!(
            worst_u < 1e-12,
            "ρ_s/ρ_f = {density}: |u| up to {worst_u:e}"
        );
        assert!(
            worst_rho < 1e-12,
            "ρ_s/ρ_f = {density}: ρ moved by {worst_rho:e}"
        );
    }
}

/// In a steady flow past a clamped soft disc nothing but the relaxation ties the fluid's
/// mass in the disc to its map: ∂t ln ρJ = ∇·(ū − u) along the material, and the
/// advection velocity's filter makes ū differ from u at the interface. The continuum's
/// ρJ = ρ_rest is the expectation: without the relaxation the largest |ρJ/ρ_rest − 1|
/// over the disc's solid nodes grows steadily, past 10 % by 16 000 steps; with a = 0.1
/// it levels off below 5 % (the nodes beside the clamp, which the relaxation leaves
/// out, set it). The box's mass drifts (through the obstacle's interpolated
/// bounce-back) by no more with it than without.
#[test]
fn the_relaxation_holds_a_clamped_disc_s_fluid_to_its_map() {
    let steps = 16_000;
    let mismatch_and_drift = |a: f64| {
        let mut config = clamped_disc(a, 0.05, false);
        config.kernel = Some("fused-f64x4-aa/field".parse().unwrap());
        let mut sim = Simulation::new(config).unwrap();
        let mass0 = sim.total_mass();
        let mut worst = 0.0_f64;
        for _ in 0..steps / 1000 {
            sim.run(1000);
            assert!(sim.failure().is_none(), "a = {a}: {:?}", sim.failure());
            worst = worst.max(sim.body_motion(0).unwrap().density_mismatch);
        }
        (worst, ((sim.total_mass() - mass0) / mass0).abs())
    };
    let (without, drift_without) = mismatch_and_drift(0.0);
    let (with, drift_with) = mismatch_and_drift(0.1);
    assert!(without > 0.1, "without the relaxation: {without:e}");
    assert!(with < 0.05, "with the relaxation: {with:e}");
    assert!(
        drift_with <= 2.0 * drift_without.max(1e-7),
        "mass drift {drift_with:e} with, {drift_without:e} without"
    );
}
