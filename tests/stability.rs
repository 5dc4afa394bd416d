//! Stability of the coupled step (SPEC §7): an all-solid periodic 32² box seeded with
//! 1e-6 velocity noise must calm down, for τ ∈ {0.6, 0.8, 1.0} and each preset's
//! material; without the velocity filter the same box blows up; and the envelope
//! recorded in `lbrmt::solid::stability::ENVELOPE` is what the sweep measures.

use lbrmt::solid::stability::{ENVELOPE, SWEEP_KAPPA_RATIOS, SWEEP_TAUS, run_noise_box, sweep};

/// Lattice G and κ of the presets (SPEC §6): shear-wave, sheet, rotor, cavity-disc.
const MATERIALS: [(&str, f64, f64); 4] = [
    ("shear-wave", 0.01, 0.03),
    ("sheet", 1.0e-4, 3.0e-4),
    ("rotor", 6.7e-4, 2.01e-3),
    ("cavity-disc", 6.94e-4, 0.0),
];

#[test]
fn noise_in_an_all_solid_box_calms_for_every_preset_material() {
    for tau in [0.6, 0.8, 1.0] {
        for (name, g, kappa) in MATERIALS {
            let outcome = run_noise_box(tau, g, kappa, true).unwrap();
            eprintln!(
                "τ = {tau}, {name}: fluctuation energy ratio {:.2e} after {} steps",
                outcome.ratio, outcome.steps
            );
            assert!(outcome.calmed(), "τ = {tau}, {name}: {outcome:?}");
        }
    }
}

#[test]
fn without_the_filter_the_same_box_blows_up() {
    let (_, g, kappa) = MATERIALS[0];
    let outcome = run_noise_box(0.8, g, kappa, false).unwrap();
    eprintln!("without the filter: {outcome:?}");
    assert!(outcome.grew(), "{outcome:?}");
}

/// The envelope that gates user cases, pinned at both its edges for every τ and κ/G it
/// records: the largest stable G of each row does not grow, and the next G of the
/// sweep (its first unstable one) does. The whole sweep is the ignored test below.
#[test]
fn the_recorded_envelope_holds_at_its_edges() {
    for row in &ENVELOPE {
        let kappa = |g: f64| row.kappa_over_g * g;
        let g = row.largest_stable_g;
        let inside = run_noise_box(row.tau, g, kappa(g), true).unwrap();
        assert!(!inside.grew(), "{row:?}: {inside:?}");
        if row.first_unstable_g.is_finite() {
            let g = row.first_unstable_g;
            let outside = run_noise_box(row.tau, g, kappa(g), true).unwrap();
            assert!(outside.grew(), "{row:?}: {outside:?}");
        }
    }
}

/// The whole sweep (about 12 s in release): `cargo test --release --test stability -- --ignored`,
/// or `cargo run --release -- stability`.
#[test]
#[ignore]
fn recorded_envelope_is_what_the_sweep_measures() {
    let measured = sweep(&SWEEP_TAUS, &SWEEP_KAPPA_RATIOS).unwrap();
    assert_eq!(measured.as_slice(), ENVELOPE.as_slice());
}
