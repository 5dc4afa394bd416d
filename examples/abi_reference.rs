//! The Rust API's side of `tests/c/run_sheet.c`: the same case and steps, the same
//! digest line, so that `tests/c/run.sh` can compare the two bit for bit.
//! `cargo run --release --example abi_reference -- CASE.toml [STEPS]`.
use lbrmt::scenario::Case;

fn digest(v: &[f64]) -> u64 {
    v.iter()
        .flat_map(|x| x.to_le_bytes())
        .fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: abi_reference CASE.toml [STEPS]");
    let steps: u64 = args.next().map_or(1000, |s| s.parse().expect("STEPS"));
    let text = std::fs::read_to_string(&path).expect("the case file");
    let case = Case::from_toml(&text).expect("a case");
    let mut sim = case.simulation().expect("the simulation");
    sim.try_run(steps).expect("the run");
    let ux = sim.ux().to_vec();
    let (area, c) = sim.body_area_and_centroid(0).unwrap_or((0.0, [0.0, 0.0]));
    println!(
        "steps {} nx {} ny {} velocity_x {:016x} area {} centroid {} {}",
        sim.steps(),
        sim.nx(),
        sim.ny(),
        digest(&ux),
        fmt17(area),
        fmt17(c[0]),
        fmt17(c[1])
    );
}

/// C's `%.17g`.
fn fmt17(v: f64) -> String {
    let s = format!("{v:.16e}");
    let (mantissa, exp) = s.split_once('e').expect("an exponent");
    let exp: i32 = exp.parse().expect("a number");
    if (-5..17).contains(&exp) {
        let digits = (16 - exp).max(0) as usize;
        let fixed = format!("{v:.digits$}");
        if fixed.contains('.') {
            fixed
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            fixed
        }
    } else {
        let m = mantissa.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
    }
}
