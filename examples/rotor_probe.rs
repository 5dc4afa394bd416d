//! The `rotor` of SPEC §6 (a seven-pointed star anchored at the centre of the 300 × 100
//! channel, turned by θ = π/2 (1 − cos(2π t/8000))), run for its 8 000 steps or until it
//! stops, printing every 500 steps (`EVERY=250` for more often):
//! `cargo run --release --example rotor_probe [LAYERS]`.
//! It prints the range of J = 1/det ∇ξ over the solid, and ∇·u and ρ near the pivot.
//! J leaves 1 by far beside the pivot (about 0.5 to 5 by step 4 000), where the soft
//! neck twists by about a radian within a few nodes, while ρ there stays within a few
//! per cent: the map is under-resolved there, not the fluid compressed.
use lbrmt::{Anchor, Body, BodyShape, Boundaries, Config, Simulation};

fn main() {
    let layers: Option<u8> = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("LAYERS is a number"));
    let center = [150.0, 50.0];
    let mut config = Config::new(300, 100, 1.0);
    config.boundaries = Boundaries::channel();
    let g = 1.0 / 1500.0;
    let mut body = Body::whole_domain(g, 3.0 * g);
    body.shape = BodyShape::Star {
        center,
        tip_radius: 30.0,
        valley_radius: 15.0,
    };
    body.anchor = Some(Anchor {
        center,
        radius: 5.0,
        amplitude: std::f64::consts::FRAC_PI_2,
        period: 8000.0,
    });
    body.band_layers = layers;
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).expect("the rotor case");
    while sim.steps() < 8000 {
        sim.run(
            std::env::var("EVERY")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(500),
        );
        let (area, _) = sim.body_area_and_centroid(0).expect("a body with a shape");
        let stress = sim.body_max_stress(0).expect("a body").unwrap_or(f64::NAN);
        // J = 1 / det ∇ξ over the solid nodes whose 4 neighbours have d.
        let f = sim.body_fields(0).expect("a body with a shape");
        let (nx, ny) = (sim.nx(), sim.ny());
        let (mut jmin, mut jmax, mut at, mut at_max) = (f64::INFINITY, 0.0f64, (0, 0), (0, 0));
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                let k = j * nx + i;
                let d = &f.displacement;
                if f.level_set[k].is_nan()
                    || f.level_set[k] >= 0.0
                    || [k - 1, k + 1, k - nx, k + nx]
                        .iter()
                        .any(|&n| d[0][n].is_nan())
                {
                    continue;
                }
                let g = |c: usize| {
                    [
                        0.5 * (d[c][k + 1] - d[c][k - 1]),
                        0.5 * (d[c][k + nx] - d[c][k - nx]),
                    ]
                };
                let (gx, gy) = (g(0), g(1));
                let jac = 1.0 / ((1.0 - gx[0]) * (1.0 - gy[1]) - gx[1] * gy[0]);
                if jac < jmin {
                    jmin = jac;
                    at = (i, j);
                }
                if jac > jmax {
                    jmax = jac;
                    at_max = (i, j);
                }
            }
        }
        let (ux, uy) = (sim.ux(), sim.uy());
        let (mut dmax, mut dsum, mut dn) = (0.0f64, 0.0, 0);
        for j in 35..65 {
            for i in 135..165 {
                let div = 0.5 * (ux.at(i + 1, j) - ux.at(i - 1, j))
                    + 0.5 * (uy.at(i, j + 1) - uy.at(i, j - 1));
                dmax = dmax.max(div.abs());
                dsum += div;
                dn += 1;
            }
        }
        let rho = sim.rho();
        let (mut rmin, mut rmax) = (f64::INFINITY, 0.0f64);
        for j in 35..65 {
            for i in 135..165 {
                rmin = rmin.min(rho.at(i, j));
                rmax = rmax.max(rho.at(i, j));
            }
        }
        println!(
            "          div u near the pivot: max {dmax:.2e}, mean {:.2e}; density in [{rmin:.4}, {rmax:.4}]",
            dsum / dn as f64
        );
        println!("          J in [{jmin:.3} at {at:?}, {jmax:.3} at {at_max:?}]");
        println!(
            "step {:>5}: area {area:.1}, max |Hσ| {:.2} G",
            sim.steps(),
            stress / g
        );
        if let Some(e) = sim.failure() {
            println!("stopped: {e}");
            break;
        }
    }
}
