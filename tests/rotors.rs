//! The anchored seven-pointed stars of SPEC §6 (`rotor`, `two-rotors`) run through their
//! turn and back without breaking and keep their seven-fold shape.
//!
//! `rotor` (8 000 steps, about a minute on 2 cores) runs in the default suite;
//! `two-rotors` (50 000 steps, several minutes) is ignored here and is the same as
//! `cargo run --release -- run two-rotors`:
//! `cargo test --release --test rotors -- --ignored`.

use lbrmt::Simulation;
use lbrmt::scenario::preset;
use std::f64::consts::TAU;

/// Per tip, the largest distance from the centre of the solid nodes whose reference
/// position lies in that tip's sector (of angle 2π/7 about the tip's direction): how far
/// out each arm reaches now, whatever its bending.
fn tip_radii(sim: &Simulation, body: usize, center: [f64; 2]) -> [f64; 7] {
    let f = sim.body_fields(body).expect("a body with a shape");
    let nx = sim.nx();
    let mut radius = [0.0f64; 7];
    for (k, &phi) in f.level_set.iter().enumerate() {
        if phi.is_nan() || phi >= 0.0 {
            continue;
        }
        let x = [(k % nx) as f64 + 0.5, (k / nx) as f64 + 0.5];
        let xi = [
            x[0] - f.displacement[0][k] - center[0],
            x[1] - f.displacement[1][k] - center[1],
        ];
        let angle = xi[1].atan2(xi[0]).rem_euclid(TAU);
        let sector = (angle / (TAU / 7.0) + 0.5).floor() as usize % 7;
        // Unwrapped across the periodic edge: the rotors sit well inside the domain.
        radius[sector] = radius[sector].max((x[0] - center[0]).hypot(x[1] - center[1]));
    }
    radius
}

/// (largest − smallest) / mean of the tips' radii.
fn spread(radii: &[f64; 7]) -> f64 {
    let (lo, hi) = radii
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    (hi - lo) / (radii.iter().sum::<f64>() / 7.0)
}

/// Runs a preset to its end, checking every 1 000 steps that it has not failed and that
/// each rotor keeps its tips within 10 % of each other (SPEC §6; the thesis's runs broke
/// after 4 000 and 46 500 steps).
fn run_to_the_end(name: &str, centers: &[[f64; 2]]) {
    let case = preset(name).expect("a preset");
    let steps = case.run.steps;
    let mut sim = case.simulation().expect("the preset builds");
    let (mut worst, mut at) = (0.0f64, 0);
    while sim.steps() < steps {
        sim.run(1000.min(steps - sim.steps()));
        assert!(
            sim.failure().is_none(),
            "{name}, step {}: {}",
            sim.steps(),
            sim.failure().unwrap()
        );
        for (b, &c) in centers.iter().enumerate() {
            let radii = tip_radii(&sim, b, c);
            let s = spread(&radii);
            assert!(
                s <= 0.10,
                "{name}, step {}, rotor {b}: tip radii {radii:?} spread {:.1} %",
                sim.steps(),
                100.0 * s
            );
            if s > worst {
                (worst, at) = (s, sim.steps());
            }
        }
    }
    eprintln!(
        "{name}: {steps} steps; largest spread of the tips' radii {:.1} % (step {at})",
        100.0 * worst
    );
}

#[test]
fn the_rotor_turns_and_returns_keeping_its_seven_tips() {
    run_to_the_end("rotor", &[[150.0, 50.0]]);
}

#[test]
#[ignore = "50 000 steps of two rotors: several minutes; `lbrmt run two-rotors` runs the same"]
fn two_rotors_run_their_fifty_thousand_steps_keeping_their_tips() {
    run_to_the_end("two-rotors", &[[75.0, 50.0], [225.0, 50.0]]);
}
