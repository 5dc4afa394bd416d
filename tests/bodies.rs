//! Bodies with a shape, in windows that follow them (SPEC §4, §7).

use lbrmt::{Body, BodyShape, Config, Initial, Simulation};

/// A disc carried by a uniform flow once across a periodic box keeps its shape: area
/// within 0.5 %, centroid at U t within 0.5 node, max |Hσ| below 1e-3 G (SPEC §7), and
/// its fluid's mass moves with its map (density mismatch below 1e-10). It
/// crosses the periodic edge on the way, so the window must follow it unwrapped.
#[test]
fn a_disc_carried_across_a_periodic_box_keeps_its_shape() {
    let (nx, ny, u, g) = (64, 40, 0.02, 1e-3);
    let mut config = Config::new(nx, ny, 0.8);
    config.initial = Initial::Uniform {
        rho: 1.0,
        u: [u, 0.0],
    };
    let mut body = Body::whole_domain(g, 3.0 * g);
    body.shape = BodyShape::Disc {
        center: [40.0, 20.0],
        radius: 8.0,
    };
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    let (area0, c0) = sim.body_area_and_centroid(0).unwrap();
    let steps = (nx as f64 / u).round() as u64;
    for _ in 0..steps / 400 {
        sim.run(400);
        assert!(sim.failure().is_none(), "{:?}", sim.failure());
    }
    sim.run(steps % 400);
    let (area, c) = sim.body_area_and_centroid(0).unwrap();
    let travelled = u * sim.steps() as f64;
    let stress = sim.body_max_stress(0).unwrap().unwrap();
    eprintln!(
        "after {} steps: area {area:.4} vs {area0:.4} ({:+.3} %), centroid x {:.3} (expected {:.3}), y {:.3} vs {:.3}, max |Hσ| {stress:.2e} = {:.2e} G",
        sim.steps(),
        100.0 * (area / area0 - 1.0),
        c[0],
        c0[0] + travelled,
        c[1],
        c0[1],
        stress / g
    );
    let mismatch = sim.body_motion(0).unwrap().density_mismatch;
    assert!(mismatch < 1e-10, "density mismatch {mismatch:e}");
    assert!((area / area0 - 1.0).abs() < 5e-3, "area {area} vs {area0}");
    assert!(
        (c[0] - (c0[0] + travelled)).abs() < 0.5,
        "centroid x {} vs {}",
        c[0],
        c0[0] + travelled
    );
    assert!(
        (c[1] - c0[1]).abs() < 0.5,
        "centroid y {} vs {}",
        c[1],
        c0[1]
    );
    assert!(stress < 1e-3 * g, "max |Hσ| = {stress:e}");
    assert!(
        (area0 - std::f64::consts::PI * 64.0).abs() < 0.02 * area0,
        "initial area {area0}"
    );
}

/// In a periodic box the stress force is a divergence: summed over the domain it
/// vanishes, whatever the deformation, so a disc deformed by a vortex leaves the total
/// momentum unchanged (there is no driving force) while it carries real stress.
#[test]
fn a_deforming_disc_exerts_no_net_force_on_a_periodic_box() {
    let (n, u0, g) = (64usize, 0.02, 2e-3);
    let k = 2.0 * std::f64::consts::PI / n as f64;
    let (mut ux, mut uy) = (Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (k * (i as f64 + 0.5), k * (j as f64 + 0.5));
            ux.push(-u0 * x.cos() * y.sin());
            uy.push(u0 * x.sin() * y.cos());
        }
    }
    let mut config = Config::new(n, n, 0.8);
    config.initial = Initial::Fields {
        rho: vec![1.0; n * n],
        ux,
        uy,
    };
    let mut body = Body::whole_domain(g, 3.0 * g);
    body.shape = BodyShape::Disc {
        center: [24.0, 28.0],
        radius: 10.0,
    };
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    let p0 = sim.total_momentum();
    let mut largest_stress: f64 = 0.0;
    for _ in 0..10 {
        sim.run(100);
        assert!(sim.failure().is_none(), "{:?}", sim.failure());
        let [fx, fy] = sim.force();
        let total = [fx.sum(), fy.sum()];
        let magnitude: f64 = fx
            .to_vec()
            .iter()
            .chain(&fy.to_vec())
            .map(|v| v.abs())
            .sum();
        assert!(magnitude > 0.0, "the disc must carry stress");
        for (a, t) in total.iter().enumerate() {
            assert!(
                t.abs() <= 1e-12 * magnitude,
                "step {}: Σ F[{a}] = {t:e} of Σ|F| = {magnitude:e}",
                sim.steps()
            );
        }
        largest_stress = largest_stress.max(sim.body_max_stress(0).unwrap().unwrap());
    }
    let p = sim.total_momentum();
    let scale: f64 = sim.ux().to_vec().iter().map(|v| v.abs()).sum();
    eprintln!(
        "momentum change {:e}, {:e} (scale {scale:e}); largest |Hσ| {:.2e} G",
        p[0] - p0[0],
        p[1] - p0[1],
        largest_stress / g
    );
    assert!((p[0] - p0[0]).abs() < 1e-12 * scale && (p[1] - p0[1]).abs() < 1e-12 * scale);
    assert!(
        largest_stress > 1e-3 * g,
        "the vortex should deform the disc"
    );
}

/// The thesis's sheet (SPEC §6 `sheet`, lattice values of erratum 4): 300 × 100, walls
/// top and bottom, a body force for Re = 10 on u_max = 1/60, τ = 1, a 20 × 30 sheet at
/// (60, 50) with G = 1e-4, κ = 3G. Over 25 000 steps mass is conserved to 1e-10 and the
/// sheet travels downstream across the periodic edge.
///
/// Its area stays within SPEC §7's 2 %: measured +0.72 % (Σ H). It was +2.82 % while the
/// advection's stencils at solid nodes reached into the band, whose linear extrapolation
/// of the curved d is first order there (see `passes::View::axis_mask`). Σ H det(∇ξ),
/// the area the body came from, stays within 0.5 % of the start: the level set and the
/// map agree.
#[test]
fn the_sheet_is_carried_downstream_across_the_periodic_edge() {
    let (nx, ny, tau) = (300, 100, 1.0);
    let nu = lbrmt_kernels::d2q9::viscosity(tau);
    let u_max = 1.0 / 60.0;
    let force = 8.0 * nu * u_max / (ny * ny) as f64;
    let mut config = Config::new(nx, ny, tau);
    config.boundaries = lbrmt::Boundaries::channel();
    config.forcing = lbrmt::Forcing::Uniform([force, 0.0]);
    let g = 1.0e-4;
    let mut body = Body::whole_domain(g, 3.0 * g);
    body.shape = BodyShape::Rectangle {
        center: [60.0, 50.0],
        width: 20.0,
        height: 30.0,
    };
    // The default band (ceil(w) + 3 = 5 layers): since the band's φ is a distance it
    // carries the stretched sheet (with φ₀(ξ) there it stopped at step 17 933).
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    let m0 = sim.total_mass();
    let (area0, c0) = sim.body_area_and_centroid(0).unwrap();
    let reference0 = sim.body_reference_area(0).unwrap();
    for _ in 0..25 {
        sim.run(1000);
        assert!(
            sim.failure().is_none(),
            "step {}: {:?}",
            sim.steps(),
            sim.failure()
        );
    }
    let (area, c) = sim.body_area_and_centroid(0).unwrap();
    let drift = (sim.total_mass() - m0).abs() / m0;
    let stress = sim.body_max_stress(0).unwrap().unwrap();
    eprintln!(
        "sheet after {} steps: centroid ({:.1}, {:.2}) from ({:.1}, {:.2}), area {:+.3} %, mass drift {drift:.1e}, max |Hσ| {:.2e} G",
        sim.steps(),
        c[0],
        c[1],
        c0[0],
        c0[1],
        100.0 * (area / area0 - 1.0),
        stress / g
    );
    assert!(drift <= 1e-10, "mass drift {drift:e}");
    assert!(
        c[0] > nx as f64,
        "the sheet should cross the periodic edge: centroid x {}",
        c[0]
    );
    assert!((area / area0 - 1.0).abs() < 0.02, "area {area} vs {area0}");
    let reference = sim.body_reference_area(0).unwrap();
    assert!(
        (reference / reference0 - 1.0).abs() < 5e-3,
        "Σ H det ∇ξ {reference} vs {reference0}: the level set and the map disagree"
    );
    assert!(
        (c[1] - c0[1]).abs() < 5.0,
        "the sheet should stay near the centre line: y {}",
        c[1]
    );
}

/// The orientation of a set of points: the angle of the principal axis of their second
/// moments, in (−π/2, π/2].
fn principal_angle(nodes: &[[f64; 2]]) -> f64 {
    let n = nodes.len() as f64;
    let (mx, my) = nodes
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[0] / n, b + p[1] / n));
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in nodes {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    0.5 * (2.0 * sxy).atan2(sxx - syy)
}

/// An anchor turns a body: a stiff 30 × 10 rectangle anchored at its centre in fluid at
/// rest follows θ(t) = A (1 − cos(2π t/T)): its long axis points at θ when θ peaks
/// (t = T/2) and back at 0 when it returns (t = T).
#[test]
fn an_anchored_rectangle_follows_the_prescribed_rotation() {
    use std::f64::consts::PI;
    let center = [40.0, 40.0];
    let mut config = Config::new(80, 80, 0.8);
    let g = 0.01;
    let mut body = Body::whole_domain(g, 3.0 * g);
    body.shape = BodyShape::Rectangle {
        center,
        width: 30.0,
        height: 10.0,
    };
    let anchor = lbrmt::Anchor {
        center,
        radius: 4.0,
        amplitude: PI / 8.0,
        period: 6000.0,
    };
    body.anchor = Some(anchor);
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    assert!(principal_angle(&sim.body_solid_positions(0).unwrap()).abs() < 1e-12);
    sim.run(3000);
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    let peak = principal_angle(&sim.body_solid_positions(0).unwrap());
    sim.run(3000);
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    let back = principal_angle(&sim.body_solid_positions(0).unwrap());
    eprintln!(
        "anchored rectangle: axis at t = T/2 {peak:.4} (θ = {:.4}), at t = T {back:.4}",
        anchor.angle(3000.0)
    );
    assert!(
        (peak - anchor.angle(3000.0)).abs() < 0.05,
        "axis {peak} vs θ {}",
        anchor.angle(3000.0)
    );
    assert!(back.abs() < 0.05, "axis {back} after the return");
}

/// The solid's row passes split a window's rows among the team; no node depends on the
/// split, so one thread and two give the same bits.
#[test]
fn one_thread_and_two_give_the_same_bits_with_a_body() {
    let run = |threads: usize| {
        let (nx, ny) = (96, 48);
        let mut config = Config::new(nx, ny, 1.0);
        config.boundaries = lbrmt::Boundaries::channel();
        config.forcing = lbrmt::Forcing::Uniform([2e-6, 0.0]);
        config.threads = Some(threads);
        let mut body = Body::whole_domain(2e-4, 6e-4);
        body.shape = BodyShape::Rectangle {
            center: [30.0, 24.0],
            width: 10.0,
            height: 16.0,
        };
        config.bodies = vec![body];
        let mut sim = Simulation::new(config).unwrap();
        sim.run(301);
        assert!(sim.failure().is_none(), "{:?}", sim.failure());
        let fields = sim.body_fields(0).unwrap();
        (sim.ux().to_vec(), sim.force()[1].to_vec(), fields)
    };
    let (u1, f1, b1) = run(1);
    let (u2, f2, b2) = run(2);
    assert_eq!(bits(&u1), bits(&u2));
    assert_eq!(bits(&f1), bits(&f2));
    assert!(
        f1.iter().any(|&f| f.abs() > 1e-9),
        "the body exerts a force"
    );
    for c in 0..2 {
        assert_eq!(bits(&b1.displacement[c]), bits(&b2.displacement[c]));
    }
    assert_eq!(bits(&b1.level_set), bits(&b2.level_set));
}

/// A driving force set after the start reaches the fluid, and only the fluid: the
/// momentum gained per step is the force times Σ(1 − H) (the stress sums to zero).
#[test]
fn set_forcing_drives_the_fluid_around_a_body() {
    let (nx, ny) = (48, 32);
    let mut config = Config::new(nx, ny, 0.9);
    let mut body = Body::whole_domain(1e-3, 3e-3);
    body.shape = BodyShape::Disc {
        center: [20.0, 16.0],
        radius: 6.0,
    };
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    let f = 1e-6;
    sim.set_forcing(&lbrmt::Forcing::Uniform([f, 0.0])).unwrap();
    // The reported velocity of a step holds half its force, so the first step after
    // the change gains F/2; from then on each gains F.
    sim.run(1);
    let (area, _) = sim.body_area_and_centroid(0).unwrap();
    let before = sim.total_momentum();
    sim.run(1);
    let gained = sim.total_momentum()[0] - before[0];
    let expected = f * ((nx * ny) as f64 - area);
    assert!(
        (gained / expected - 1.0).abs() < 1e-9,
        "gained {gained:e}, expected {expected:e}"
    );
    let field = lbrmt::Forcing::Field {
        fx: vec![0.0; nx * ny],
        fy: vec![0.0; nx * ny],
    };
    let err = sim.set_forcing(&field).unwrap_err().to_string();
    assert!(err.contains("forcing") && err.contains("uniform"), "{err}");
}

/// The bodies' fields into the caller's arrays equal the allocating accessor's, and a
/// wrong length or body is an error.
#[test]
fn body_fields_copy_into_caller_arrays() {
    let mut config = Config::new(48, 32, 0.9);
    let mut body = Body::whole_domain(1e-3, 3e-3);
    body.shape = BodyShape::Disc {
        center: [20.0, 16.0],
        radius: 6.0,
    };
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    sim.run(5);
    let n = 48 * 32;
    let (mut dx, mut dy, mut phi) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    sim.copy_body_fields(0, [&mut dx, &mut dy], &mut phi)
        .unwrap();
    let owned = sim.body_fields(0).unwrap();
    assert_eq!(bits(&phi), bits(&owned.level_set));
    assert_eq!(bits(&dx), bits(&owned.displacement[0]));
    assert!(phi.iter().any(|p| p.is_nan()) && phi.iter().any(|&p| p < 0.0));
    let mut short = vec![0.0; n - 1];
    let err = sim
        .copy_body_fields(0, [&mut dx, &mut dy], &mut short)
        .unwrap_err();
    assert!(
        err.to_string().contains("level_set (length) = 1535"),
        "{err}"
    );
    assert!(
        sim.copy_body_fields(1, [&mut dx, &mut dy], &mut phi)
            .is_err()
    );
}

/// An anchor's pull reaches every node with d whose ξ lies near the pivot, wherever the
/// pivot is: here in the band above a body, beyond the rows next to its blur (whose
/// elastic force is 0, and which the force's bookkeeping may otherwise leave out). In
/// fluid at rest, after one step d is still 0 (ū = 0), so the pull there is the formula
/// of SPEC §4 at ξ = x with ρ = 1.
#[test]
fn an_anchor_pulls_band_nodes_beyond_the_blur() {
    use lbrmt_kernels::stress::{BLUR_HALF_WIDTH, smoothed_heaviside};
    let mut config = Config::new(40, 48, 0.8);
    let mut body = Body::whole_domain(1e-3, 3e-3);
    body.shape = BodyShape::Rectangle {
        center: [20.0, 20.0],
        width: 10.0,
        height: 10.0,
    };
    // The body's top edge is at y = 25; the pivot 4 nodes above it, in layers 4 and 5.
    let anchor = lbrmt::Anchor {
        center: [20.0, 29.0],
        radius: 1.0,
        amplitude: 0.5,
        period: 8.0,
    };
    body.anchor = Some(anchor);
    config.bodies = vec![body];
    let mut sim = Simulation::new(config).unwrap();
    sim.run(1);
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    let (s, c) = anchor.angle(1.0).sin_cos();
    let [fx, fy] = sim.force();
    let mut pulled = 0;
    for (i, j) in [(19, 28), (20, 28), (19, 29), (20, 29)] {
        let x = [i as f64 + 0.5, j as f64 + 0.5];
        let rel = [x[0] - anchor.center[0], x[1] - anchor.center[1]];
        let h = smoothed_heaviside(rel[0].hypot(rel[1]) - anchor.radius, BLUR_HALF_WIDTH);
        let target = [
            anchor.center[0] + c * rel[0] - s * rel[1],
            anchor.center[1] + s * rel[0] + c * rel[1],
        ];
        let k = lbrmt::ANCHOR_STIFFNESS * h;
        let expected = [k * (target[0] - x[0]), k * (target[1] - x[1])];
        let got = [fx.at(i, j), fy.at(i, j)];
        for a in 0..2 {
            assert!(
                (got[a] - expected[a]).abs() <= 1e-12 * expected[0].hypot(expected[1]),
                "node ({i}, {j}) component {a}: {} vs {}",
                got[a],
                expected[a]
            );
        }
        pulled += usize::from(expected[0].hypot(expected[1]) > 1e-4);
    }
    assert_eq!(pulled, 4, "every node checked is pulled");
}

/// Once a run has stopped, later steps report why it stopped, whatever the error: the
/// first failure itself, not a new one blamed on body 0.
#[test]
fn a_stopped_run_reports_its_own_failure_on_later_steps() {
    let n = 64;
    let mut config = Config::new(n, n, 0.8);
    config.boundaries = lbrmt::Boundaries::periodic();
    let mut disc = Body::whole_domain(1e-3, 0.0);
    disc.shape = BodyShape::Disc {
        center: [32.0, 32.0],
        radius: 8.0,
    };
    disc.band_layers = Some(12);
    // A second body far from the first, so that the failing one is body 1.
    let mut other = disc.clone();
    other.shape = BodyShape::Rectangle {
        center: [32.0, 4.0],
        width: 40.0,
        height: 5.0,
    };
    other.band_layers = None;
    config.bodies = vec![other, disc];
    // Six nodes a step: far beyond what a lattice Boltzmann flow represents, so the
    // disc's band cannot follow it.
    config.initial = Initial::Uniform {
        rho: 1.0,
        u: [0.0, 6.0],
    };
    let mut sim = Simulation::new(config).unwrap();
    sim.run(20);
    let first = sim.failure().cloned().expect("the run stops");
    match sim.try_run(1) {
        Err(lbrmt::Error::Stopped(why)) => assert_eq!(why.to_string(), first.to_string()),
        other => panic!("expected the earlier failure, got {other:?}"),
    }
}

/// The density mismatch |ρJ/ρ_rest − 1| (`BodyMotion::density_mismatch`) at t = 0
/// of a body of density `density` (over the fluid's) filling a periodic 48 × 16 box,
/// given d_x = `amplitude` sin(k x), k = 2π/48, in fluid at its rest density.
fn mismatch_of_a_strained_solid(density: f64, amplitude: f64) -> f64 {
    let (nx, ny) = (48usize, 16usize);
    let k = 2.0 * std::f64::consts::PI / nx as f64;
    let mut config = Config::new(nx, ny, 0.8);
    let mut body = Body::whole_domain(1e-3, 3e-3);
    body.density = density;
    let mut d = [vec![0.0; nx * ny], vec![0.0; nx * ny]];
    for j in 0..ny {
        for i in 0..nx {
            d[0][j * nx + i] = amplitude * (k * (i as f64 + 0.5)).sin();
        }
    }
    body.initial_displacement = Some(d);
    config.bodies = vec![body];
    let sim = Simulation::new(config).unwrap();
    sim.body_motion(0).unwrap().density_mismatch
}

/// The fluid's mass and the map agree where nothing has moved them apart: an
/// unstrained solid has no mismatch, at the fluid's density or twice it (the fluid
/// starts at the body's rest density, SPEC §9). Strained by d_x = A sin(k x) with the
/// fluid's density unchanged, the map's J at x is 1/(1 − A sin k cos(k x)) (the
/// centred difference of the sine), and the mismatch is its largest departure from 1
/// over the nodes.
#[test]
fn the_density_mismatch_is_the_area_change_of_the_map_the_fluid_did_not_follow() {
    let (nx, amplitude) = (48, 0.5);
    let k = 2.0 * std::f64::consts::PI / nx as f64;
    let expected = (0..nx)
        .map(|i| {
            let j = 1.0 / (1.0 - amplitude * k.sin() * (k * (i as f64 + 0.5)).cos());
            (j - 1.0).abs()
        })
        .fold(0.0, f64::max);
    assert!(expected > 0.06, "{expected}");
    for density in [1.0, 2.0] {
        let none = mismatch_of_a_strained_solid(density, 0.0);
        assert!(none < 1e-14, "density {density}: unstrained {none:e}");
        let strained = mismatch_of_a_strained_solid(density, amplitude);
        assert!(
            (strained - expected).abs() < 1e-12,
            "density {density}: {strained} against {expected}"
        );
    }
}

/// A step writes ρ and u only on the rows that something reads before the next step
/// (the bodies' windows and rings, the sides that read them) and everywhere at a run's
/// last step; stepped one step at a time every step is a last step. So a run in one
/// call must give the bits of that one: discs carried across rows and the periodic edge
/// (their windows follow them), on one thread and on two (one disc takes the
/// overlapped step there, two do not), and presets with walls, gravity, contact, a
/// clamped beam, an inlet and an outlet.
#[test]
fn bodies_read_only_moments_their_runs_wrote() {
    let disc = |center: [f64; 2]| {
        let mut body = Body::whole_domain(1e-3, 3e-3);
        body.shape = BodyShape::Disc {
            center,
            radius: 6.0,
        };
        body
    };
    let mut cases = Vec::new();
    for (bodies, threads) in [(1, 1), (1, 2), (2, 2)] {
        let mut config = Config::new(48, 40, 0.8);
        config.initial = Initial::Uniform {
            rho: 1.0,
            u: [0.02, 0.04],
        };
        config.bodies = [disc([14.0, 30.0]), disc([36.0, 12.0])][..bodies].to_vec();
        config.threads = Some(threads);
        cases.push((
            format!("{bodies} disc(s), {threads} thread(s)"),
            config,
            300,
        ));
    }
    for name in ["dkt", "turek-hron-fsi1", "cavity-disc"] {
        let config = lbrmt::scenario::preset(name)
            .unwrap()
            .resolve()
            .unwrap()
            .config;
        cases.push((name.to_string(), config, 40));
    }
    for (what, config, steps) in cases {
        let mut whole = Simulation::new(config.clone()).unwrap();
        whole.run(steps);
        let mut stepped = Simulation::new(config).unwrap();
        for _ in 0..steps {
            stepped.step();
        }
        assert!(
            whole.failure().is_none() && stepped.failure().is_none(),
            "{what}"
        );
        if what.contains("disc(s)") {
            let (_, c) = whole.body_area_and_centroid(0).unwrap();
            assert!(
                c[1] > 40.0 || c[1] < 28.0,
                "{what}: the disc did not cross rows: {c:?}"
            );
        }
        let fields = |sim: &Simulation| {
            let mut all: Vec<(String, Vec<u64>)> = (0..9)
                .map(|q| (format!("f{q}"), bits(&sim.population(q).unwrap().to_vec())))
                .collect();
            all.push(("ρ".into(), bits(&sim.rho().to_vec())));
            all.push(("u_x".into(), bits(&sim.ux().to_vec())));
            all.push(("u_y".into(), bits(&sim.uy().to_vec())));
            for (c, f) in sim.force().iter().enumerate() {
                all.push((format!("F{c}"), bits(&f.to_vec())));
            }
            for k in 0..sim.body_count() {
                let b = sim.body_fields(k).unwrap();
                all.push((format!("body {k} d_x"), bits(&b.displacement[0])));
                all.push((format!("body {k} d_y"), bits(&b.displacement[1])));
                all.push((format!("body {k} φ"), bits(&b.level_set)));
            }
            all
        };
        for ((name, a), (_, b)) in fields(&whole).into_iter().zip(fields(&stepped)) {
            assert!(a == b, "{what}: {name} differs");
        }
    }
}

/// The bit patterns of `v`, to compare fields exactly.
fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}
