//! Nothing lost, nothing silent (issue 6): a resumed run is the straight run bit for
//! bit; damaged checkpoints are refused; an unstable run stops with the node and the
//! quantity and keeps its last good checkpoint; one thread and two agree.

use lbrmt::Simulation;
use lbrmt::scenario::preset;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lbrmt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lbrmt"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lbrmt-ck-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    dir
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `case` run 2 000 steps straight, and 1 000 + resume 1 000: the final checkpoints
/// (populations, every body's ξ, φ and layers, the step, the case) are the same bytes,
/// and so are the diagnostics and the series.
fn restart_is_exact(case: &str) {
    restart_is_exact_with(case, case, &[]);
}

/// [`restart_is_exact`] for `case` run with the extra arguments `set` (named `name`).
fn restart_is_exact_with(name: &str, case: &str, set: &[&str]) {
    let (a, b) = (scratch(&format!("{name}-a")), scratch(&format!("{name}-b")));
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    let run = |steps: &str, out: &str| {
        let mut args = vec![
            "run", case, "--steps", steps, "--every", "500", "--out", out,
        ];
        args.extend_from_slice(set);
        ok(&lbrmt(&args));
    };
    run("2000", a_s);
    run("1000", b_s);
    ok(&lbrmt(&["resume", b_s, "--steps", "1000"]));
    let read = |d: &Path, f: &str| std::fs::read(d.join(f)).unwrap();
    let (ca, cb) = (read(&a, "checkpoint.bin"), read(&b, "checkpoint.bin"));
    assert!(ca == cb, "{case}: the checkpoints differ");
    let checkpoint = lbrmt::checkpoint::RunCheckpoint::from_bytes(&ca).unwrap();
    assert_eq!(checkpoint.step, 2000);
    assert_eq!(read(&a, "diagnostics.csv"), read(&b, "diagnostics.csv"));
    assert_eq!(read(&a, "frames.pvd"), read(&b, "frames.pvd"));
    if a.join("history.csv").exists() {
        assert_eq!(read(&a, "history.csv"), read(&b, "history.csv"));
    }
    let rows = String::from_utf8(read(&b, "diagnostics.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 5, "{rows}");
    for d in [a, b] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn a_resumed_sheet_is_the_straight_run_bit_for_bit() {
    restart_is_exact("sheet");
}

/// The checkpoint carries the case, and with it the body's density (SPEC §9).
#[test]
fn a_resumed_sheet_twice_as_dense_as_its_fluid_is_the_straight_run_bit_for_bit() {
    restart_is_exact_with("dense-sheet", "sheet", &["--set", "bodies.0.density=3000"]);
}

/// Through an inlet and an outlet, resumed while the inflow still ramps up (the ramp
/// is read from the step count the checkpoint carries).
#[test]
fn a_resumed_sheet_in_an_open_channel_is_the_straight_run_bit_for_bit() {
    restart_is_exact_with(
        "open-sheet",
        "sheet",
        &[
            "--set",
            "domain.left={ inlet = { mean_velocity = 0.01, ramp = 15.0 } }",
            "--set",
            "domain.right={ outlet = {} }",
        ],
    );
}

/// An obstacle's links and the force log: `history.csv` resumes where it stopped.
#[test]
fn a_resumed_cylinder_is_the_straight_run_bit_for_bit() {
    restart_is_exact("cylinder");
}

#[test]
fn a_resumed_rotor_is_the_straight_run_bit_for_bit() {
    restart_is_exact("rotor");
}

#[test]
fn one_thread_and_two_and_two_tile_heights_give_the_same_sheet() {
    let run = |threads: usize, tile: Option<usize>| {
        let mut config = preset("sheet").unwrap().resolve().unwrap().config;
        config.threads = Some(threads);
        config.tile_height = tile;
        let mut sim = Simulation::new(config).unwrap();
        sim.run(500);
        sim.state()
    };
    let reference = run(1, None);
    assert!(run(2, None) == reference, "1 vs 2 threads differ");
    assert!(run(2, Some(7)) == reference, "tile heights differ");
}

#[test]
fn damaged_and_foreign_checkpoints_are_refused_with_a_reason() {
    let dir = scratch("damaged");
    let d = dir.to_str().unwrap();
    ok(&lbrmt(&[
        "run",
        "taylor-green",
        "--steps",
        "100",
        "--every",
        "50",
        "--out",
        d,
    ]));
    let path = dir.join("checkpoint.bin");
    let good = std::fs::read(&path).unwrap();
    let refused = |bytes: &[u8], words: &[&str]| {
        std::fs::write(&path, bytes).unwrap();
        std::fs::remove_file(dir.join("checkpoint.prev")).ok();
        let out = lbrmt(&["resume", d, "--steps", "10"]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        for w in words {
            assert!(err.contains(w), "{err:?} lacks {w:?}");
        }
    };
    refused(&good[..good.len() / 2], &["truncated"]);
    let mut flipped = good.clone();
    let k = flipped.len() - 100;
    flipped[k] ^= 0x04;
    refused(&flipped, &["checksum"]);
    let mut version = good.clone();
    version[8..12].copy_from_slice(&7u32.to_le_bytes());
    refused(&version, &["format version 7"]);
    let mut grid = good.clone();
    grid[12..20].copy_from_slice(&65u64.to_le_bytes());
    refused(&grid, &["grid", "64 × 64"]);
    refused(b"", &["header"]);
    // A damaged latest checkpoint falls back to the one before it.
    std::fs::write(&path, &good).unwrap();
    ok(&lbrmt(&["resume", d, "--steps", "10"]));
    std::fs::write(&path, b"garbage").unwrap();
    let out = lbrmt(&["resume", d, "--steps", "10"]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr).contains("resuming from"));
    std::fs::remove_dir_all(dir).ok();
}

/// A force far beyond the flow the case claims: the health check stops the run within
/// 50 steps of the speed passing the Mach bound, names the step, the node and the
/// quantity, and the last good checkpoint loads.
#[test]
fn an_unstable_run_stops_with_the_node_and_keeps_its_last_good_checkpoint() {
    let dir = scratch("unstable");
    let d = dir.to_str().unwrap();
    let out = lbrmt(&[
        "run",
        "poiseuille",
        "--out",
        d,
        "--checkpoint-every",
        "100",
        "--set",
        "flow.velocity_scale=0.1",
        "--set",
        "flow.channel_peak_velocity=2.0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("lattice Mach number") && err.contains("at node (") && err.contains("x = "),
        "{err}"
    );
    let step: u64 = err
        .split("step ")
        .nth(1)
        .and_then(|s| s.split(':').next())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or_else(|| panic!("no step in {err}"));
    let bytes = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    let checkpoint = lbrmt::checkpoint::RunCheckpoint::from_bytes(&bytes).unwrap();
    assert!(
        checkpoint.step < step && step - checkpoint.step <= 100,
        "{} vs {step}",
        checkpoint.step
    );
    // The state it holds was healthy: it resumes.
    let resumed = lbrmt(&["resume", d, "--steps", "1"]);
    ok(&resumed);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_run_that_cannot_write_its_outputs_fails_before_computing() {
    let out = lbrmt(&["run", "sheet", "--out", "/proc/no-such/dir"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/proc/no-such/dir") && !err.contains("steps in"),
        "{err}"
    );
}

/// Saving the state and loading it into a fresh simulation of the same case continues
/// it bit for bit, for every preset: no body, a body filling the domain, bodies with
/// shapes, at walls, anchored. (What the CLI's checkpoint adds around the state is
/// covered above.)
#[test]
fn every_preset_continues_bit_for_bit_from_its_saved_state() {
    for name in lbrmt::scenario::PRESETS {
        let config = preset(name).unwrap().resolve().unwrap().config;
        let state = |sim: &Simulation| sim.state();
        let mut straight = Simulation::new(config.clone()).unwrap();
        straight.run(61);
        let mut first = Simulation::new(config.clone()).unwrap();
        first.run(30);
        let saved = state(&first);
        let mut resumed = Simulation::new(config).unwrap();
        resumed.restore_state(&saved).unwrap();
        resumed.run(31);
        assert!(
            state(&resumed) == state(&straight),
            "{name}: the resumed state differs"
        );
    }
}

/// The health check sees a folded map: a body filling the domain whose displacement
/// d_x = a sin(2πx/L) has a k > 1, so det ∇ξ = 1 − a k cos(kx) < 0 where cos ≈ 1.
#[test]
fn a_folded_body_fails_the_health_check_at_the_fold() {
    let n = 32;
    let k = 2.0 * std::f64::consts::PI / n as f64;
    let a = 1.5 / k;
    let mut config = lbrmt::Config::new(n, 4, 0.8);
    config.boundaries = lbrmt::Boundaries::periodic();
    let mut body = lbrmt::Body::whole_domain(1e-3, 3e-3);
    body.initial_displacement = Some([
        (0..n * 4)
            .map(|m| a * (k * ((m % n) as f64 + 0.5)).sin())
            .collect(),
        vec![0.0; n * 4],
    ]);
    config.bodies = vec![body];
    let sim = Simulation::new(config).unwrap();
    let err = sim.health().unwrap_err().to_string();
    assert!(err.contains("bodies[0] J = 1/det ∇ξ = -"), "{err}");
    // The fold is where cos(kx) is largest: x = 0.5 or n − 0.5.
    assert!(
        err.contains("at node (0, ") || err.contains(&format!("at node ({}, ", n - 1)),
        "{err}"
    );
    // An unfolded map passes.
    let mut config = lbrmt::Config::new(n, 4, 0.8);
    config.boundaries = lbrmt::Boundaries::periodic();
    config.bodies = vec![lbrmt::Body::whole_domain(1e-3, 3e-3)];
    assert!(Simulation::new(config).unwrap().health().is_ok());
}
