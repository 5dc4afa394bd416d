//! Fixed obstacles (SPEC §10): the momentum they take from the fluid, and the
//! Schäfer–Turek cylinder's force coefficients.

use lbrmt::scenario::preset;
use lbrmt::{BodyShape, Boundaries, Config, Forcing, Obstacle, Simulation};

/// A disc in a periodic box, the fluid driven by a uniform force: in the steady state
/// nothing else takes momentum from the fluid, so the force on the disc by momentum
/// exchange must equal the driving force summed over the fluid nodes; by the box's
/// mirror symmetry about the disc's centre line the lift is zero. And the mass sum
/// leaves out the disc's nodes: it starts at one per fluid node.
#[test]
fn the_force_on_an_obstacle_balances_the_driving_force_in_a_periodic_box() {
    let (nx, ny, g) = (48usize, 32usize, 2e-6);
    let mut config = Config::new(nx, ny, 0.8);
    config.boundaries = Boundaries::periodic();
    config.forcing = Forcing::Uniform([g, 0.0]);
    config.obstacles = vec![Obstacle::new(BodyShape::Disc {
        center: [20.3, 16.0],
        radius: 6.3,
    })];
    let mut sim = Simulation::new(config).unwrap();
    let fluid = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .filter(|&(i, j)| !sim.in_obstacle(i, j))
        .count();
    assert!(fluid < nx * ny - 100, "{fluid} fluid nodes");
    assert!((sim.total_mass() - fluid as f64).abs() < 1e-12 * fluid as f64);
    // The slowest viscous mode decays as exp(−ν k² t), k = 2π/ny, ν = 0.1: 60 000 steps
    // are some 230 decay times.
    sim.run(60_000);
    let [fx, fy] = sim.obstacle_force(0).unwrap();
    let driving = g * fluid as f64;
    assert!(
        (fx - driving).abs() < 1e-6 * driving,
        "drag {fx:e} against the driving force {driving:e}"
    );
    assert!(fy.abs() < 1e-9 * driving, "lift {fy:e}");
}

/// Schäfer & Turek (1996)'s 2D-1 at the preset's 20 nodes across the cylinder: C_D and
/// C_L within 2 % and 10 % of the published 5.58 and 0.0107 (the bars of SPEC §10 hold at
/// 80 nodes: `docs/validation.md`, and the ignored test below). Some 10 s in release.
#[test]
fn the_cylinder_at_re_20_has_schafer_and_turek_s_drag_and_lift() {
    let resolved = preset("cylinder").unwrap().resolve().unwrap();
    let reference = resolved.force_references[0];
    let mut sim = Simulation::new(resolved.config).unwrap();
    // The mean over the last few seconds, where the start still rings faintly.
    sim.run(resolved.steps - 4800);
    let (mut cd, mut cl, mut n) = (0.0, 0.0, 0.0);
    for _ in 0..48 {
        sim.run(100);
        let [d, l] = reference.coefficients(sim.obstacle_force(0).unwrap());
        cd += d;
        cl += l;
        n += 1.0;
    }
    let (cd, cl) = (cd / n, cl / n);
    assert!((cd - 5.58).abs() < 0.02 * 5.58, "C_D = {cd}");
    assert!((cl - 0.0107).abs() < 0.1 * 0.0107, "C_L = {cl}");
}
