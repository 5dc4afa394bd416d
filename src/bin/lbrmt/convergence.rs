//! The shear-wave convergence study (SPEC §6, §7): [`ShearWave`] on increasing grids, each
//! run to one period, with the observed orders of E_ξ and E_v between successive grids.

use lbrmt::Error;
use lbrmt::shear_wave::ShearWave;
use std::fmt::Write as _;

type Result<T> = std::result::Result<T, Error>;

/// One row of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Nodes per wavelength.
    pub n: usize,
    /// Grid spacing in units of L.
    pub dx: f64,
    /// Steps to one period.
    pub steps: u64,
    /// E_ξ.
    pub e_xi: f64,
    /// E_v.
    pub e_v: f64,
    /// Observed order of E_ξ against the previous grid.
    pub order_xi: Option<f64>,
    /// Observed order of E_v against the previous grid.
    pub order_v: Option<f64>,
}

/// The study over `grids` (increasing), with a drift U₀ (0 for the plain wave).
pub fn shear_wave_study(grids: &[usize], drift: f64) -> Result<Vec<Row>> {
    if !drift.is_finite() || drift.abs() > 0.1 {
        return Err(Error::out_of_range(
            "--drift",
            drift,
            "must be a finite lattice velocity with |U₀| ≤ 0.1",
        ));
    }
    let mut rows: Vec<Row> = Vec::new();
    for &n in grids {
        if n < 8 {
            return Err(Error::out_of_range(
                "--grids",
                n,
                "each grid must have at least 8 nodes per wavelength",
            ));
        }
        let wave = ShearWave::preset(n, drift);
        let (e_xi, e_v) = wave.errors()?;
        let order = |prev: f64, now: f64, m: usize| (prev / now).ln() / (n as f64 / m as f64).ln();
        let (order_xi, order_v) = match rows.last() {
            Some(p) => (Some(order(p.e_xi, e_xi, p.n)), Some(order(p.e_v, e_v, p.n))),
            None => (None, None),
        };
        rows.push(Row {
            n,
            dx: 1.0 / n as f64,
            steps: wave.steps(),
            e_xi,
            e_v,
            order_xi,
            order_v,
        });
    }
    Ok(rows)
}

/// The rows as CSV with the columns `n,dx,steps,e_xi,e_v,order_xi,order_v`.
pub fn to_csv(rows: &[Row]) -> String {
    let mut out = String::from("n,dx,steps,e_xi,e_v,order_xi,order_v\n");
    let opt = |o: Option<f64>| o.map(|v| format!("{v:.4}")).unwrap_or_default();
    for r in rows {
        let _ = writeln!(
            out,
            "{},{:e},{},{:.6e},{:.6e},{},{}",
            r.n,
            r.dx,
            r.steps,
            r.e_xi,
            r.e_v,
            opt(r.order_xi),
            opt(r.order_v)
        );
    }
    out
}

/// The shear wave of SPEC §6 against its exact solution: second-order convergence in
/// E_ξ and E_v, plain and carried by a uniform flow (SPEC §7).
#[cfg(test)]
mod tests {
    use super::*;

    fn assert_orders(drift: f64) {
        let rows = shear_wave_study(&[64, 128, 256, 512], drift).unwrap();
        eprint!("drift {drift}:\n{}", to_csv(&rows));
        for r in &rows[1..] {
            let (ox, ov) = (r.order_xi.unwrap(), r.order_v.unwrap());
            assert!(
                ox >= 1.7 && ov >= 1.7,
                "n = {}: orders {ox:.3}, {ov:.3} below 1.7",
                r.n
            );
        }
        let last = rows.last().unwrap();
        let (ox, ov) = (last.order_xi.unwrap(), last.order_v.unwrap());
        assert!(
            ox >= 1.85 && ov >= 1.85,
            "256 → 512: orders {ox:.3}, {ov:.3} below 1.85"
        );
    }

    #[test]
    fn plain_shear_wave_converges_at_second_order() {
        assert_orders(0.0);
    }

    #[test]
    fn drifted_shear_wave_converges_at_second_order() {
        assert_orders(0.01);
    }

    #[test]
    fn the_square_gives_the_strip_errors() {
        // The wave is y-invariant: an n × n square must give the n × 4 strip's errors.
        let strip = ShearWave::preset(64, 0.01);
        let square = ShearWave { ny: 64, ..strip };
        let (a, b) = (strip.errors().unwrap(), square.errors().unwrap());
        assert!(
            (a.0 - b.0).abs() <= 1e-9 * a.0 && (a.1 - b.1).abs() <= 1e-9 * a.1,
            "{a:?} vs {b:?}"
        );
    }

    #[test]
    fn the_thesis_solid_viscosity_misses_the_exact_solution_by_ten_times() {
        // SPEC erratum 1: τ_s = τ_f + ½ relaxes the solid with c_s² τ_f, not the assumed
        // c_s² (τ_f − ½); measured against the assumed one, its error is ≥ 10× ours.
        let ours = ShearWave::preset(128, 0.0);
        let thesis = ShearWave {
            thesis_viscosity: true,
            ..ours
        };
        let (e_ours, e_thesis) = (ours.errors().unwrap(), thesis.errors().unwrap());
        eprintln!(
            "n = 128: E_v ours {:.3e}, thesis {:.3e}; E_ξ ours {:.3e}, thesis {:.3e}",
            e_ours.1, e_thesis.1, e_ours.0, e_thesis.0
        );
        assert!(
            e_thesis.1 >= 10.0 * e_ours.1,
            "E_v: {e_thesis:?} vs {e_ours:?}"
        );
        assert!(
            e_thesis.0 >= 10.0 * e_ours.0,
            "E_ξ: {e_thesis:?} vs {e_ours:?}"
        );
    }

    #[test]
    fn setting_a_driving_force_keeps_the_solid_force() {
        // The whole-domain body leaves no fluid for a driving force to act on; setting one
        // must neither switch to a uniform-force kernel nor drop the solid's stress. The
        // driving force is put on the grid and taken off again where H = 1, so the two
        // runs agree to the populations' round-off (their ulp is ~1e-17), not bit for
        // bit; left on, the force would have added n F = 1e-3 to the velocity.
        let wave = ShearWave::preset(64, 0.0);
        let mut a = lbrmt::Simulation::new(wave.config().unwrap()).unwrap();
        let mut b = lbrmt::Simulation::new(wave.config().unwrap()).unwrap();
        b.set_forcing(&lbrmt::Forcing::Uniform([1e-5, 0.0]))
            .unwrap();
        assert_eq!(
            b.kernel().specialisation(),
            Some(lbrmt::Specialisation::Field)
        );
        a.run(100);
        b.run(100);
        let (ua, ub) = (a.uy().to_vec(), b.uy().to_vec());
        let scale = ua.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = ua
            .iter()
            .zip(&ub)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(scale > 1e-7 && worst <= 1e-14, "{worst:e} of {scale:e}");
    }

    #[test]
    fn studies_refuse_bad_grids_and_drifts() {
        let msg = shear_wave_study(&[4], 0.0).unwrap_err().to_string();
        assert!(msg.contains("--grids = 4"), "{msg}");
        let msg = shear_wave_study(&[64], 0.5).unwrap_err().to_string();
        assert!(msg.contains("--drift = 0.5"), "{msg}");
    }
}
