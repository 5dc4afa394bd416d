//! A fixed number of steps of a coupled bench case, for profilers:
//! `cargo run --release --example fsi_steps [sheet|cavity-disc] [STEPS] [THREADS]`.
//! With `--features phase-timers`, also the solid step's time per phase.
use lbrmt::Simulation;
use lbrmt::bench::FsiCase;
use lbrmt::solid::phases::{Phase, total};

fn main() {
    let mut args = std::env::args().skip(1);
    let case = match args.next().as_deref() {
        Some("cavity-disc") => FsiCase::CavityDisc,
        _ => FsiCase::Sheet,
    };
    let steps: u64 = args.next().map_or(200, |a| a.parse().expect("STEPS"));
    let threads: usize = args.next().map_or(1, |a| a.parse().expect("THREADS"));
    let mut sim = Simulation::new(case.config(true, threads, true)).expect("the case");
    let start = std::time::Instant::now();
    sim.try_run(steps).expect("the run");
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{}: {steps} steps on {threads} thread(s): {:.1} µs per step, {:.1} MLUPS",
        case.name(),
        1e6 * secs / steps as f64,
        (sim.nx() * sim.ny()) as f64 * steps as f64 / secs / 1e6
    );
    let (mut solid, mut other) = (0.0, 0.0);
    for phase in Phase::ALL {
        if let Some(t) = total(phase) {
            let us = 1e6 * t.as_secs_f64() / steps as f64;
            if phase.is_solid() {
                solid += us;
            } else if !matches!(phase, Phase::LeaderWaits | Phase::HelperWaits) {
                other += us;
            }
            println!("  {:<18} {us:7.1} µs per step", format!("{phase:?}"));
        }
    }
    if solid > 0.0 {
        println!("  {:<18} {solid:7.1} µs per step", "solid, all phases");
        println!("  {:<18} {other:7.1} µs per step", "the rest, timed");
    }
}
