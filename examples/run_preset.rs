//! Runs a preset through the library, the way `lbrmt run` does without its outputs:
//! `cargo run --release --example run_preset -- [NAME] [STEPS]` (default: sheet, 2 000).
use lbrmt::scenario::preset;

fn main() -> Result<(), lbrmt::Error> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "sheet".into());
    let case = preset(&name)?;
    let steps = args
        .next()
        .map_or(2000, |s| s.parse().expect("STEPS is a number"));
    let resolved = case.resolve()?;
    println!("{}", resolved.lattice.describe());
    let mut sim = lbrmt::Simulation::new(resolved.config)?;
    sim.try_run(steps)?;
    println!(
        "{name}: {steps} steps (t = {:.3} s), mass {:.12}, momentum {:?}",
        resolved.units.time_si(sim.steps() as f64),
        sim.total_mass(),
        sim.total_momentum()
    );
    for k in 0..sim.body_count() {
        if let Some((area, c)) = sim.body_area_and_centroid(k) {
            println!(
                "body {k}: area {area:.2} nodes², centroid ({:.2}, {:.2}) nodes",
                c[0], c[1]
            );
        }
    }
    Ok(())
}
