//! Open flows (SPEC §10): what leaves through an outlet.

use lbrmt::{Anchor, Body, BodyShape, Boundaries, Config, InletProfile, Side, Simulation};

/// A stiff disc held by an anchor over its whole area, 20 nodes across, in a channel
/// 4.1 diameters wide between a parabolic inlet and an outlet, at Re = Ū D/ν = 100:
/// it sheds a vortex street, which must leave through the outlet for 10 flow-through
/// times without the run failing or the flow growing: the speed stays below three
/// times the mean inflow, the mass within 1 % of the start after the first
/// flow-through, and the street is there
/// (the cross-stream velocity behind the disc swings by more than a tenth of Ū).
/// The disc is a soft body held in place (SPEC §4's anchor with no rotation): the street
/// of a rigid obstacle is `cylinder-re100`'s (`tests/obstacles.rs`).
#[test]
fn a_vortex_street_leaves_through_the_outlet() {
    let (nx, ny, d, mean) = (400usize, 82usize, 20.0, 0.04);
    let nu = mean * d / 100.0;
    let mut config = Config::new(nx, ny, 0.5 + 3.0 * nu);
    config.boundaries = Boundaries {
        left: Side::Inlet {
            mean_velocity: mean,
            profile: InletProfile::Parabolic,
            ramp_steps: 4000.0,
        },
        ..Boundaries::open_channel(mean)
    };
    let center = [80.0, 40.0];
    let mut disc = Body::whole_domain(0.05, 0.0);
    disc.shape = BodyShape::Disc {
        center,
        radius: d / 2.0,
    };
    disc.tau = Some(1.5);
    disc.anchor = Some(Anchor {
        center,
        radius: d / 2.0,
        amplitude: 0.0,
        period: 1.0,
    });
    config.bodies = vec![disc];
    let mut sim = Simulation::new(config).unwrap();
    let m0 = sim.total_mass();
    let flow_through = (nx as f64 / mean) as u64;
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for n in 0..10 * flow_through / 500 {
        sim.run(500);
        assert!(sim.failure().is_none(), "{:?}", sim.failure());
        let (ux, uy) = (sim.ux(), sim.uy());
        let fastest = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| ux.at(i, j).hypot(uy.at(i, j)))
            .fold(0.0, f64::max);
        assert!(
            fastest < 3.0 * mean,
            "speed {fastest} at step {}",
            sim.steps()
        );
        // Past the start (the inflow ramped up over 4 000 steps, and the pressure it
        // takes to push the flow through built up): the mass in the channel is that
        // of the mean pressure, within 1 % of the start.
        let drift = sim.total_mass() / m0 - 1.0;
        if n * 500 > flow_through {
            assert!(
                drift.abs() < 0.01,
                "mass changed by {drift} at step {}",
                sim.steps()
            );
        }
        if n * 500 > 4 * flow_through {
            let v = uy.at(160, 41);
            low = low.min(v);
            high = high.max(v);
        }
    }
    eprintln!("behind the disc u_y swings over [{low:.4}, {high:.4}] (Ū = {mean})");
    assert!(high - low > 0.1 * mean, "no street: u_y in [{low}, {high}]");
}
