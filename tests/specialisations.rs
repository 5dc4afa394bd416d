//! The per-node code paths (τ from the material label, force per node) must compute the
//! same bits as the uniform paths when they are given uniform data, and the initial state
//! must report u₀ even under a force (SPEC §4 "Initial state").

mod common;

use common::Rng;
use lbrmt::{Boundaries, Config, Forcing, Initial, Simulation};

fn random_channel(seed: u64) -> Config {
    let (nx, ny) = (23, 17);
    let mut rng = Rng::new(seed);
    let mut config = Config::new(nx, ny, 0.6);
    config.boundaries = Boundaries::cavity(0.02);
    config.forcing = Forcing::Uniform([3e-6, -1e-6]);
    config.initial = Initial::Fields {
        rho: vec![1.0; nx * ny],
        ux: rng.field(nx * ny, 0.03),
        uy: rng.field(nx * ny, 0.03),
    };
    config
}

fn assert_same_bits(a: &Simulation, b: &Simulation) {
    for q in 0..9 {
        let (fa, fb) = (a.population(q).unwrap(), b.population(q).unwrap());
        for j in 0..a.ny() {
            assert_eq!(fa.row(j), fb.row(j), "population {q}, row {j}");
        }
    }
}

#[test]
fn tau_by_label_equals_uniform_tau() {
    let uniform = {
        let mut c = random_channel(1);
        c.tau = 0.9;
        c
    };
    let mut by_label = random_channel(1);
    by_label.materials = vec![0.9];
    by_label.labels = vec![1; 23 * 17];
    let (mut a, mut b) = (
        Simulation::new(uniform).unwrap(),
        Simulation::new(by_label).unwrap(),
    );
    a.run(50);
    b.run(50);
    assert_same_bits(&a, &b);
}

#[test]
fn per_node_force_equals_uniform_force() {
    let a_config = random_channel(2);
    let mut b_config = random_channel(2);
    b_config.forcing = Forcing::Field {
        fx: vec![3e-6; 23 * 17],
        fy: vec![-1e-6; 23 * 17],
    };
    let (mut a, mut b) = (
        Simulation::new(a_config).unwrap(),
        Simulation::new(b_config).unwrap(),
    );
    a.run(50);
    b.run(50);
    assert_same_bits(&a, &b);
}

#[test]
fn labels_change_the_relaxation_where_they_are_set() {
    let mut config = random_channel(3);
    config.materials = vec![1.4];
    let (mut a, mut b) = (
        Simulation::new(config.clone()).unwrap(),
        Simulation::new(config).unwrap(),
    );
    let mut labels = vec![0; 23 * 17];
    labels[100] = 1;
    b.set_labels(&labels).unwrap();
    a.step();
    b.step();
    let (i, j) = (100 % 23, 100 / 23);
    assert_ne!(a.ux().at(i, j).to_bits(), 0);
    let differ =
        (0..9).any(|q| a.population(q).unwrap().at(i, j) != b.population(q).unwrap().at(i, j));
    assert!(differ, "the labelled node must relax differently");
    assert_eq!(
        a.population(0).unwrap().at(3, 3),
        b.population(0).unwrap().at(3, 3),
        "far nodes are unaffected after one step"
    );
}

#[test]
fn initial_state_reports_the_given_velocity_under_a_force() {
    let mut config = Config::new(16, 8, 0.7);
    config.forcing = Forcing::Uniform([1e-3, -2e-3]);
    config.initial = Initial::Uniform {
        rho: 1.2,
        u: [0.02, 0.01],
    };
    let sim = Simulation::new(config).unwrap();
    for j in 0..8 {
        for i in 0..16 {
            assert!((sim.ux().at(i, j) - 0.02).abs() < 1e-16);
            assert!((sim.uy().at(i, j) - 0.01).abs() < 1e-16);
            assert!((sim.rho().at(i, j) - 1.2).abs() < 1e-15);
        }
    }
    // Post-collision momentum is ρu + F/2 (SPEC §2).
    let px: f64 = (0..9)
        .map(|q| f64::from(lbrmt_kernels::d2q9::CX[q]) * sim.population(q).unwrap().at(3, 3))
        .sum();
    assert!(
        (px - (1.2 * 0.02 + 0.5e-3)).abs() < 1e-15,
        "post-collision momentum {px}"
    );
}

#[test]
fn there_are_nine_populations() {
    let sim = Simulation::new(Config::new(8, 8, 0.8)).unwrap();
    assert!(sim.population(8).is_some());
    assert!(sim.population(9).is_none());
}
