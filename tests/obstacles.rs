//! Fixed obstacles (SPEC §10): the momentum they take from the fluid, and the
//! Schäfer–Turek cylinder's force coefficients.

use lbrmt::scenario::preset;
use lbrmt::{BodyShape, Boundaries, Config, Forcing, Obstacle, Simulation};
use lbrmt_kernels::stress::{BLUR_HALF_WIDTH, smoothed_heaviside};

/// A disc in a periodic box, the fluid driven by a uniform force: in the steady state
/// nothing else takes momentum from the fluid, so the force on the disc by momentum
/// exchange must equal the driving force summed over the fluid nodes; by the box's
/// mirror symmetry about the disc's centre line the lift is zero. And the mass sum
/// leaves out the disc's nodes: it starts at one per fluid node.
#[test]
fn the_force_on_an_obstacle_balances_the_driving_force_in_a_periodic_box() {
    let (nx, ny, g) = (48usize, 32usize, 2e-6);
    let mut config = Config::new(nx, ny, 0.8);
    config.boundaries = Boundaries::periodic();
    config.forcing = Forcing::Uniform([g, 0.0]);
    config.obstacles = vec![Obstacle::new(BodyShape::Disc {
        center: [20.3, 16.0],
        radius: 6.3,
    })];
    let mut sim = Simulation::new(config).unwrap();
    let fluid = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .filter(|&(i, j)| !sim.in_obstacle(i, j))
        .count();
    assert!(fluid < nx * ny - 100, "{fluid} fluid nodes");
    assert!((sim.total_mass() - fluid as f64).abs() < 1e-12 * fluid as f64);
    // The slowest viscous mode decays as exp(−ν k² t), k = 2π/ny, ν = 0.1: 60 000 steps
    // are some 230 decay times.
    sim.run(60_000);
    let [fx, fy] = sim.obstacle_force(0).unwrap();
    let driving = g * fluid as f64;
    assert!(
        (fx - driving).abs() < 1e-6 * driving,
        "drag {fx:e} against the driving force {driving:e}"
    );
    assert!(fy.abs() < 1e-9 * driving, "lift {fy:e}");
}

/// Schäfer & Turek (1996)'s 2D-1 at the preset's 20 nodes across the cylinder: C_D and
/// C_L within 2 % and 10 % of the published 5.58 and 0.0107 (the bars of SPEC §10 hold at
/// 80 nodes: `docs/validation.md`, and the ignored test below).
#[test]
fn the_cylinder_at_re_20_has_schafer_and_turek_s_drag_and_lift() {
    let resolved = preset("cylinder").unwrap().resolve().unwrap();
    let reference = resolved.force_references[0];
    let mut sim = Simulation::new(resolved.config).unwrap();
    // The mean over the last few seconds, where the start still rings faintly.
    sim.run(resolved.steps - 4800);
    let (mut cd, mut cl, mut n) = (0.0, 0.0, 0.0);
    for _ in 0..48 {
        sim.run(100);
        let [d, l] = reference.coefficients(sim.obstacle_force(0).unwrap());
        cd += d;
        cl += l;
        n += 1.0;
    }
    let (cd, cl) = (cd / n, cl / n);
    assert!((cd - 5.58).abs() < 0.02 * 5.58, "C_D = {cd}");
    assert!((cl - 0.0107).abs() < 0.1 * 0.0107, "C_L = {cl}");
}

/// The preset `name` refined `refine` times (τ kept, so Δt falls as Δx² and the steps
/// grow by its square), run to its end: per step from the last fifth (the midrange of
/// C_D and C_L there, and their largest values), and the lift's period from its upward
/// crossings of its mean over the second half.
fn cylinder_at(name: &str, refine: u64) -> (f64, f64, f64, f64, Option<f64>) {
    let case = preset(name).unwrap().refined(refine).unwrap();
    let resolved = case.resolve().unwrap();
    let (steps, reference, dt) = (
        resolved.steps,
        resolved.force_references[0],
        resolved.units.dt,
    );
    let mut sim = Simulation::new(resolved.config).unwrap();
    sim.run(steps / 2);
    let mut series = Vec::new();
    while sim.steps() < steps {
        sim.run(2);
        series.push(reference.coefficients(sim.obstacle_force(0).unwrap()));
    }
    let fifth = &series[series.len() * 3 / 5..];
    let range = |c: usize| {
        fifth
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v[c]), hi.max(v[c]))
            })
    };
    let ((d_lo, d_hi), (l_lo, l_hi)) = (range(0), range(1));
    let mean_lift = series.iter().map(|v| v[1]).sum::<f64>() / series.len() as f64;
    let ups: Vec<usize> = (1..series.len())
        .filter(|&n| series[n - 1][1] < mean_lift && series[n][1] >= mean_lift)
        .collect();
    let period = (ups.len() >= 3)
        .then(|| 2.0 * (ups[ups.len() - 1] - ups[0]) as f64 / (ups.len() - 1) as f64 * dt);
    (0.5 * (d_lo + d_hi), 0.5 * (l_lo + l_hi), d_hi, l_hi, period)
}

/// SPEC §10's bars for `cylinder`: C_D in [5.57, 5.59] and C_L in [0.0104, 0.0110] at
/// 80 nodes across, converging over 20, 40 and 80 (the order from the three, printed).
/// Long: `docs/validation.md` has its run times, figures and the `lbrmt run` commands
/// that give the same.
#[test]
#[ignore]
fn the_cylinder_at_re_20_converges_to_schafer_and_turek_s_values() {
    let runs: Vec<(f64, f64)> = [1, 2, 4]
        .iter()
        .map(|&r| {
            let (cd, cl, ..) = cylinder_at("cylinder", r);
            eprintln!("{} nodes across: C_D = {cd:.5}, C_L = {cl:.6}", 20 * r);
            (cd, cl)
        })
        .collect();
    let (cd, cl) = runs[2];
    assert!((5.57..=5.59).contains(&cd), "C_D = {cd} at 80 nodes");
    assert!((0.0104..=0.0110).contains(&cl), "C_L = {cl} at 80 nodes");
    let order = ((runs[0].0 - runs[1].0) / (runs[1].0 - runs[2].0)).log2();
    eprintln!("C_D converges at order {order:.2}");
    assert!(order > 1.0, "C_D converges at order {order}");
}

/// SPEC §10's bars for `cylinder-re100` (40 nodes across): St in [0.295, 0.305], C_D,max
/// within 1 % of [3.22, 3.24], C_L,max within 3 % of [0.99, 1.01].
#[test]
#[ignore]
fn the_cylinder_at_re_100_sheds_at_schafer_and_turek_s_strouhal_number() {
    let (_, _, cd_max, cl_max, period) = cylinder_at("cylinder-re100", 1);
    let strouhal = 0.1 / (1.0 * period.expect("the lift oscillates"));
    eprintln!("St = {strouhal:.4}, C_D,max = {cd_max:.4}, C_L,max = {cl_max:.4}");
    assert!((0.295..=0.305).contains(&strouhal), "St = {strouhal}");
    assert!(
        (3.22 * 0.99..=3.24 * 1.01).contains(&cd_max),
        "C_D,max = {cd_max}"
    );
    assert!(
        (0.99 * 0.97..=1.01 * 1.03).contains(&cl_max),
        "C_L,max = {cl_max}"
    );
}

/// A cylinder of radius 6 centred at `cylinder` and, clamped to it, a beam 40 × 8
/// centred at `beam` of shear and bulk moduli `moduli`, as the case's only obstacle
/// and body.
fn add_cylinder_and_beam(
    config: &mut Config,
    cylinder: [f64; 2],
    beam: [f64; 2],
    moduli: (f64, f64),
) {
    config.obstacles = vec![Obstacle::new(BodyShape::Disc {
        center: cylinder,
        radius: 6.0,
    })];
    let mut body = lbrmt::Body::whole_domain(moduli.0, moduli.1);
    body.shape = BodyShape::Rectangle {
        center: beam,
        width: 40.0,
        height: 8.0,
    };
    body.clamped_to = Some(0);
    config.bodies = vec![body];
}

/// A channel 60 nodes wide between a parabolic inlet (Ū = 0.001) and an outlet, τ = 1,
/// with a cylinder of D = 12 on its centre line and, clamped to it, a soft beam
/// (G = 0.02, κ = 5G) 8 nodes thick reaching 40 nodes from the cylinder's centre, its
/// tip followed by a probe. At this Reynolds number (0.07) the viscous stress on the
/// beam, some 2e-4, stretches it by about a per cent.
fn cylinder_and_beam() -> Simulation {
    let (nx, ny, mean) = (240usize, 60usize, 0.001);
    let mut config = Config::new(nx, ny, 1.0);
    config.boundaries = Boundaries::open_channel(mean);
    add_cylinder_and_beam(&mut config, [50.0, 30.0], [70.0, 30.0], (0.02, 0.1));
    config.probes = vec![lbrmt::Probe {
        body: 0,
        point: [90.0, 30.0],
    }];
    Simulation::new(config).unwrap()
}

/// The momentum the populations carry into the box `[x0, x1) × [y0, y1)` in one
/// streaming step, from the post-collision populations.
fn momentum_into(sim: &Simulation, [x0, x1, y0, y1]: [isize; 4]) -> [f64; 2] {
    let inside = |i: isize, j: isize| (x0..x1).contains(&i) && (y0..y1).contains(&j);
    let (cx, cy) = (lbrmt_kernels::d2q9::CX, lbrmt_kernels::d2q9::CY);
    let mut flux = [0.0; 2];
    for q in 1..9 {
        let f = sim.population(q).unwrap();
        for j in 0..sim.ny() as isize {
            for i in 0..sim.nx() as isize {
                let (to_i, to_j) = (i + cx[q] as isize, j + cy[q] as isize);
                let sign = match (inside(i, j), inside(to_i, to_j)) {
                    (false, true) => 1.0,
                    (true, false) => -1.0,
                    _ => continue,
                };
                let v = sign * f.at(i as usize, j as usize);
                flux[0] += v * f64::from(cx[q]);
                flux[1] += v * f64::from(cy[q]);
            }
        }
    }
    flux
}

/// The force on a structure with a clamped body is the obstacle's momentum exchange
/// plus what the body's stress passes to it (SPEC §10). In the steady state it must be
/// the momentum the populations carry into a box around the structure (an independent
/// balance: nothing else inside takes any), to 1e-4 of the drag; the lift is zero by
/// symmetry; the tip starts where it is and moves downstream, by less than a node;
/// before the first step the force is zero.
#[test]
fn the_force_on_a_clamped_beam_balances_the_momentum_flowing_in() {
    let mut sim = cylinder_and_beam();
    assert_eq!(sim.probe_displacement(0), Some([0.0, 0.0]));
    // Before any step the fluid at rest has exchanged no momentum with the structure.
    let start = sim.obstacle_force(0).unwrap();
    assert!(
        start.iter().all(|f| f.abs() < 1e-15),
        "force before the first step {start:?}"
    );
    sim.run(30_000);
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    // Averaged over what is left of the channel's sound waves (their period is some
    // 4 × 240 / c_s = 1 660 steps).
    let (mut drag, mut lift, mut flux) = (0.0, 0.0, [0.0; 2]);
    let samples = 200;
    for _ in 0..samples {
        sim.run(20);
        let f = sim.obstacle_force(0).unwrap();
        let m = momentum_into(&sim, [30, 110, 12, 48]);
        drag += f[0] / samples as f64;
        lift += f[1] / samples as f64;
        flux[0] += m[0] / samples as f64;
        flux[1] += m[1] / samples as f64;
    }
    assert!(
        (drag - flux[0]).abs() < 1e-4 * drag,
        "drag {drag:e} against the momentum flowing in {:e}",
        flux[0]
    );
    assert!(
        (lift - flux[1]).abs() < 1e-4 * drag,
        "lift {lift:e} against {:e}",
        flux[1]
    );
    assert!(lift.abs() < 1e-3 * drag, "lift {lift:e}");
    let tip = sim.probe_displacement(0).unwrap();
    eprintln!(
        "drag {drag:e}, momentum in {:e}, tip displacement {tip:?}",
        flux[0]
    );
    assert!(
        tip[0] > 0.0 && tip[0] < 1.0 && tip[1].abs() < 1e-3,
        "tip moved by {tip:?}"
    );
}

/// A heavy disc (ρ_s = 2ρ_f, r = 6) released above a flat obstacle 40 × 8 whose top is
/// at y = 16, in a 60² box with walls, with or without the wall contact.
fn disc_above_an_obstacle(contact: bool) -> Simulation {
    let mut config = Config::new(60, 60, 0.8);
    config.boundaries = Boundaries {
        left: lbrmt::Side::Wall,
        right: lbrmt::Side::Wall,
        ..Boundaries::channel()
    };
    config.obstacles = vec![Obstacle::new(BodyShape::Rectangle {
        center: [30.0, 12.0],
        width: 40.0,
        height: 8.0,
    })];
    let mut disc = lbrmt::Body::whole_domain(0.01, 0.0);
    disc.shape = BodyShape::Disc {
        center: [30.0, 35.0],
        radius: 6.0,
    };
    disc.density = 2.0;
    config.bodies = vec![disc];
    config.gravity = [0.0, -1e-4];
    config.contact.walls = contact;
    Simulation::new(config).unwrap()
}

/// Runs `sim` 20 000 steps, checking its health throughout; returns the height of the
/// disc's bottom above y = 0, its speed at the end over the fastest it fell, and its
/// gap to the walls and obstacles as the diagnostics report it.
fn settle_onto_obstacle(mut sim: Simulation) -> (f64, f64, f64) {
    let speed = |sim: &Simulation| {
        let v = sim.body_motion(0).unwrap().velocity;
        v[0].hypot(v[1])
    };
    let mut fastest: f64 = 0.0;
    for _ in 0..400 {
        sim.run(50);
        assert!(sim.failure().is_none(), "{:?}", sim.failure());
        sim.health().unwrap();
        fastest = fastest.max(speed(&sim));
    }
    let motion = sim.body_motion(0).unwrap();
    (
        motion.centroid[1] - 6.0,
        speed(&sim) / fastest,
        motion.gap_to_walls.unwrap(),
    )
}

/// Without the contact a free body meets an obstacle through the fluid alone (its
/// no-slip wall): a heavy disc settling onto one must come to rest on it, its solid
/// clear of the obstacle's nodes, so that the health check (which would stop a run
/// whose body reached them) passes throughout.
#[test]
fn a_free_disc_settles_onto_an_obstacle_and_rests_there() {
    let (bottom, speed, _) = settle_onto_obstacle(disc_above_an_obstacle(false));
    // The obstacle's top is at y = 16: the disc's bottom rests within a node above it.
    assert!(
        (16.0..17.0).contains(&bottom),
        "the disc's bottom is at {bottom}"
    );
    assert!(
        speed < 0.02,
        "the disc still moves at {speed} of its fastest"
    );
}

/// With the wall contact on, obstacles repel free bodies as walls do (SPEC §9's law
/// with the exact distance to the obstacle's surface): the same disc comes to rest
/// more than a node above the obstacle (SPEC §9: never closer than a node), and no
/// farther than the repulsion reaches: 5 nodes from the obstacle to the disc's nodes
/// it pushes, which lie up to the blur's 1.5 nodes outside its surface. The gap the
/// diagnostics report is that to the obstacle (the box's walls are farther), which the
/// centroid gives to within half a node.
#[test]
fn the_wall_contact_holds_a_free_disc_off_an_obstacle() {
    let (bottom, speed, gap) = settle_onto_obstacle(disc_above_an_obstacle(true));
    assert!(
        (17.0..22.5).contains(&bottom),
        "the disc's bottom is at {bottom}, the obstacle's top at 16"
    );
    assert!(
        (gap - (bottom - 16.0)).abs() < 0.5,
        "gap {gap} against {} from the centroid",
        bottom - 16.0
    );
    assert!(
        speed < 0.02,
        "the disc still moves at {speed} of its fastest"
    );
}

/// The preset `turek-hron-fsi1` (its results: `docs/method.md`) builds: its beam is
/// clamped to the cylinder and relaxes with its own τ over its shell, and its probe sits
/// at the beam's tip, undisplaced at the start.
#[test]
fn the_turek_hron_preset_builds_with_its_clamp_and_probe() {
    let case = lbrmt::scenario::preset("turek-hron-fsi1").unwrap();
    let resolved = case.resolve().unwrap();
    assert_eq!(resolved.config.bodies[0].clamped_to, Some(0));
    assert!(resolved.config.bodies[0].tau_in_shell);
    assert_eq!(resolved.config.bodies[0].density_relaxation, 0.01);
    let damping = resolved.config.bodies[0].damping / resolved.units.dt;
    assert!((damping - 25.0).abs() < 1e-9, "damping {damping} 1/s");
    let tip = resolved.config.probes[0].point;
    assert!((tip[0] * resolved.units.dx - 0.6).abs() < 1e-12, "{tip:?}");
    let sim = Simulation::new(resolved.config).unwrap();
    assert_eq!(sim.probe_displacement(0), Some([0.0, 0.0]));
}

/// `turek-hron-fsi1` comes to rest: Turek & Hron's FSI1 is steady, and with its beam's
/// fluid tied to its map (`Body::density_relaxation`) the tip must stop where the flow
/// puts it. Without the relaxation it creeps back to the axis (1.25 mm at 6 s, −0.03 mm
/// at 10 s). Over 5–7 s of the preset (damped: `Body::damping`) the tip's u_y moves by
/// less than 1e-3 of itself and u_y is above 0.5 mm (the flow does lift it). Long (the
/// preset to 7 s): `docs/validation.md` has the figures and its `lbrmt run`.
#[test]
#[ignore]
fn the_turek_hron_fsi1_beam_comes_to_rest() {
    let resolved = preset("turek-hron-fsi1").unwrap().resolve().unwrap();
    let (dx, dt) = (resolved.units.dx, resolved.units.dt);
    let mut sim = Simulation::new(resolved.config).unwrap();
    let at = |t: f64| (t / dt).round() as u64;
    sim.run(at(5.0));
    let tip_at_5 = sim.probe_displacement(0).unwrap()[1] * dx;
    sim.run(at(7.0) - sim.steps());
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    let tip_at_7 = sim.probe_displacement(0).unwrap()[1] * dx;
    assert!(tip_at_7 > 0.5e-3, "u_y(A) = {tip_at_7} m at 7 s");
    assert!(
        (tip_at_7 - tip_at_5).abs() < 1e-3 * tip_at_7,
        "u_y(A) = {tip_at_5} m at 5 s, {tip_at_7} m at 7 s"
    );
}

/// `turek-hron-fsi3` swings as Turek & Hron's FSI3 does (issue 23's bars, their 2006
/// values): over 5–10 s (some 27 periods) the tip's u_y(A) amplitude, (max − min)/2,
/// within 10 % of 34.38 mm, its frequency within 5 % of 5.3 Hz, and the drag's
/// (max + min)/2 within 5 % of 457.3 N/m. The frequency counts an upward crossing of
/// u_y's midrange only after u_y has been half its amplitude below it, as `summary.json`
/// does. Long (the whole preset): `docs/validation.md` has its `lbrmt run`, its figures
/// and how long it takes.
#[test]
#[ignore]
fn the_turek_hron_fsi3_beam_swings_at_the_published_amplitude_and_frequency() {
    let resolved = preset("turek-hron-fsi3").unwrap().resolve().unwrap();
    let units = resolved.units;
    let mut sim = Simulation::new(resolved.config).unwrap();
    let at = |t: f64| (t / units.dt).round() as u64;
    sim.run(at(5.0));
    // The structure's force and the tip every 20 steps: some 1 900 samples a period.
    sim.log_history(20);
    sim.run(at(10.0) - sim.steps());
    let (mut time, mut uy, mut drag) = (Vec::new(), Vec::new(), Vec::new());
    for (step, values) in sim.history() {
        let [force, tip] = [values[0], values[1]];
        time.push(units.time_si(step as f64));
        uy.push(units.length_si(tip[1]));
        drag.push(units.force_per_length_si(force[0]));
    }
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    let extent = |v: &[f64]| {
        let finite = v.iter().copied().filter(|x| x.is_finite());
        let lo = finite.clone().fold(f64::INFINITY, f64::min);
        (lo, finite.fold(f64::NEG_INFINITY, f64::max))
    };
    let (lo, hi) = extent(&uy);
    let (mid, amplitude) = (0.5 * (hi + lo), 0.5 * (hi - lo));
    let mut ups = Vec::new();
    let mut armed = false;
    for n in 1..uy.len() {
        armed |= uy[n - 1] < mid - 0.5 * amplitude;
        if armed && uy[n - 1] < mid && uy[n] >= mid {
            let f = (mid - uy[n - 1]) / (uy[n] - uy[n - 1]);
            ups.push(time[n - 1] + f * (time[n] - time[n - 1]));
            armed = false;
        }
    }
    assert!(ups.len() > 20, "{} upward crossings in 5 s", ups.len());
    let frequency = (ups.len() - 1) as f64 / (ups[ups.len() - 1] - ups[0]);
    let (drag_lo, drag_hi) = extent(&drag);
    let drag_mean = 0.5 * (drag_lo + drag_hi);
    eprintln!(
        "u_y(A) {:.3} ± {:.3} mm at {frequency:.4} Hz; drag {drag_mean:.1} ± {:.1} N/m",
        mid * 1e3,
        amplitude * 1e3,
        0.5 * (drag_hi - drag_lo)
    );
    assert!(
        (amplitude / 34.38e-3 - 1.0).abs() < 0.10,
        "amplitude {amplitude} m"
    );
    assert!(
        (frequency / 5.3 - 1.0).abs() < 0.05,
        "frequency {frequency} Hz"
    );
    assert!(
        (drag_mean / 457.3 - 1.0).abs() < 0.05,
        "drag {drag_mean} N/m"
    );
}

/// A probe finds its material point however far the body has moved: a disc carried
/// rigidly by a uniform flow (u = 0.05) for 400 steps moves 20 nodes, farther than its
/// band reaches (5 layers), so that its reference point itself has no d any more; the
/// probe must read u t.
#[test]
fn a_probe_follows_its_point_farther_than_the_band_reaches() {
    let n = 64;
    let u = 0.05;
    let mut config = Config::new(n, n, 1.0);
    config.boundaries = Boundaries::periodic();
    config.initial = lbrmt::Initial::Uniform {
        rho: 1.0,
        u: [u, 0.0],
    };
    let mut disc = lbrmt::Body::whole_domain(0.01, 0.0);
    disc.shape = BodyShape::Disc {
        center: [20.0, 32.0],
        radius: 6.0,
    };
    config.bodies = vec![disc];
    config.probes = vec![lbrmt::Probe {
        body: 0,
        point: [20.0, 32.0],
    }];
    let mut sim = Simulation::new(config).unwrap();
    sim.run(400);
    let [dx, dy] = sim.probe_displacement(0).unwrap();
    assert!(
        (dx - 400.0 * u).abs() < 1e-9 && dy.abs() < 1e-9,
        "the probe reads ({dx}, {dy}) against ({}, 0)",
        400.0 * u
    );
}

/// A cylinder with a soft beam clamped behind it in a periodic box, the fluid at rest
/// and driven from t = 0 by a uniform force `g` along x (which, as everywhere, does not
/// act where the body is): the beam is loaded from rest, with mass-proportional
/// `damping` per step. On `threads` threads (two take the overlapped step, one the
/// plain one).
fn beam_driven_from_rest(g: f64, threads: usize, damping: f64) -> Simulation {
    let mut config = Config::new(160, 60, 0.8);
    config.boundaries = Boundaries::periodic();
    config.forcing = Forcing::Uniform([g, 0.0]);
    add_cylinder_and_beam(&mut config, [40.0, 30.0], [60.0, 30.5], (0.01, 0.05));
    config.bodies[0].damping = damping;
    config.threads = Some(threads);
    Simulation::new(config).unwrap()
}

/// Over the nodes outside the obstacles: Σ (1 − H) ρu (the fluid's momentum outside
/// the body), Σ H ρu (the body's) and Σ (1 − H) (where the driving force acts), with
/// H = H(φ) of SPEC §4 over the blur half-width 1.5.
fn momenta_outside_and_inside(sim: &Simulation) -> ([f64; 2], [f64; 2], f64) {
    let fields = sim.body_fields(0).unwrap();
    let (rho, ux, uy) = (sim.rho(), sim.ux(), sim.uy());
    let (mut outside, mut inside, mut driven) = ([0.0; 2], [0.0; 2], 0.0);
    for j in 0..sim.ny() {
        for i in 0..sim.nx() {
            if sim.in_obstacle(i, j) {
                continue;
            }
            let phi = fields.level_set[j * sim.nx() + i];
            let h = if phi.is_nan() {
                0.0
            } else {
                lbrmt_kernels::stress::smoothed_heaviside(phi, 1.5)
            };
            let p = [rho.at(i, j) * ux.at(i, j), rho.at(i, j) * uy.at(i, j)];
            for c in 0..2 {
                outside[c] += (1.0 - h) * p[c];
                inside[c] += h * p[c];
            }
            driven += 1.0 - h;
        }
    }
    (outside, inside, driven)
}

/// The force on a structure is the momentum the fluid around it loses to it (SPEC
/// §10). In a periodic box nothing else takes momentum, so step by step the force on
/// the cylinder and its clamped beam must be the driving force on the fluid outside
/// the beam less the change of that fluid's momentum, to round-off (1e-9 of the
/// largest force), while the beam gains momentum of its own, by steps a thousand
/// times that tolerance: the force the stress passes to the cylinder alone, or the
/// three parts paired over different steps, would miss by that much. The same holds
/// with the beam damped (`Body::damping`), whose force is the body's loss, not the
/// fluid's: counted as the fluid's, it would miss by the damping's force, which moves
/// the beam's momentum by a thousand times the tolerance too.
#[test]
fn the_force_on_a_clamped_beam_is_the_momentum_the_fluid_around_it_loses_step_by_step() {
    let mut beam_momentum = Vec::new();
    for (threads, damping) in [(1, 0.0), (2, 0.0), (1, 0.01), (2, 0.01)] {
        let g = 1e-5;
        let mut sim = beam_driven_from_rest(g, threads, damping);
        sim.run(1);
        assert!(sim.obstacle_force(0).unwrap().iter().all(|f| f.is_nan()));
        let (mut outside_before, mut inside_before, mut driven_before) =
            momenta_outside_and_inside(&sim);
        let (mut worst, mut largest, mut largest_gain) = (0.0_f64, 0.0_f64, 0.0_f64);
        for _ in 2..=2000 {
            sim.run(1);
            let (outside, inside, driven) = momenta_outside_and_inside(&sim);
            let f = sim.obstacle_force(0).unwrap();
            // The stored ρu holds half of each step's force: between two steps the
            // fluid gains the mean of their driving forces.
            let drive = [0.5 * g * (driven_before + driven), 0.0];
            for c in 0..2 {
                let expected = drive[c] - (outside[c] - outside_before[c]);
                worst = worst.max((f[c] - expected).abs());
                largest = largest.max(f[c].abs());
                largest_gain = largest_gain.max((inside[c] - inside_before[c]).abs());
            }
            (outside_before, inside_before, driven_before) = (outside, inside, driven);
        }
        assert!(sim.failure().is_none(), "{:?}", sim.failure());
        let tolerance = 1e-9 * largest;
        assert!(
            worst < tolerance,
            "{threads} threads: off by {worst:e}, largest force {largest:e}"
        );
        assert!(
            largest_gain > 1e3 * tolerance,
            "the beam's momentum changes by at most {largest_gain:e} a step"
        );
        beam_momentum.push((damping, inside_before[0], tolerance));
    }
    let (undamped, damped) = (beam_momentum[0], beam_momentum[2]);
    assert!(
        (undamped.1 - damped.1).abs() > 1e3 * undamped.2,
        "the damping changed the beam's momentum by {:e} only",
        undamped.1 - damped.1
    );
}

/// A beam twice as dense as the fluid, clamped to a cylinder in a periodic box of fluid
/// at rest, starts with its fluid at its rest density everywhere it holds fluid (SPEC
/// §9), so its density mismatch is 0: the nodes it shares with the cylinder, which
/// hold no fluid, do not count. It stays so while nothing moves (1 000 steps).
#[test]
fn a_clamped_dense_beam_at_rest_has_no_density_mismatch() {
    let mut config = Config::new(120, 48, 0.8);
    add_cylinder_and_beam(&mut config, [40.0, 24.0], [60.0, 24.0], (0.01, 0.05));
    config.bodies[0].density = 2.0;
    let mut sim = Simulation::new(config).unwrap();
    let at_start = sim.body_motion(0).unwrap().density_mismatch;
    assert!(at_start < 1e-14, "at the start: {at_start:e}");
    sim.run(1000);
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    let later = sim.body_motion(0).unwrap().density_mismatch;
    assert!(later < 1e-12, "after 1 000 steps: {later:e}");
}

/// The cantilever of `docs/cases/cantilever-weight.toml` as beam theory sees it: its
/// uniform load q = (ρ_s − ρ_f) g h, its free length L from the clamp's face to the
/// probe, and the tip `deflection(E', G)` = q L⁴/(8 E' I) + q L²/(2 k_s G h) of a
/// plane-strain Timoshenko cantilever with I the second moment of the blurred section
/// ∫ H y² dy (SPEC §4's H, w = 1.5) and k_s = 5/6.
struct Cantilever {
    load: f64,
    length: f64,
    thickness: f64,
    second_moment: f64,
}

impl Cantilever {
    fn of(config: &Config) -> Self {
        let beam = &config.bodies[0];
        let BodyShape::Rectangle { height: h, .. } = beam.shape else {
            panic!("the case's beam is a rectangle");
        };
        let BodyShape::Rectangle { center, width, .. } = config.obstacles[0].shape else {
            panic!("the case's clamp is a rectangle");
        };
        let n = 200_000;
        let dy = 2.0 * h / n as f64;
        let second_moment = (0..n)
            .map(|k| {
                let y = -h + (k as f64 + 0.5) * dy;
                smoothed_heaviside(y.abs() - h / 2.0, BLUR_HALF_WIDTH) * y * y * dy
            })
            .sum();
        Cantilever {
            load: (beam.density - 1.0) * (-config.gravity[1]) * h,
            length: config.probes[0].point[0] - (center[0] + width / 2.0),
            thickness: h,
            second_moment,
        }
    }

    fn deflection(&self, plane_strain: f64, shear: f64) -> f64 {
        let (q, l) = (self.load, self.length);
        q * l.powi(4) / (8.0 * plane_strain * self.second_moment)
            + q * l * l / (2.0 * 5.0 / 6.0 * shear * self.thickness)
    }
}

/// The plane-strain modulus 4κG/(κ + G).
fn plane_strain(kappa: f64, g: f64) -> f64 {
    4.0 * kappa * g / (kappa + g)
}

/// `docs/cases/cantilever-weight.toml`: a beam 8 nodes thick clamped to a rectangle
/// and free over L = 48 nodes, twice as dense as the fluid, loaded by its weight g in
/// a closed box of fluid at rest (G = 0.01, κ = 5G, the beam's own τ 1.5 over its
/// shell, τ_f = 0.53: near critical damping, at rest by 35 000 steps). Its tip
/// deflection is that of a plane-strain cantilever under the uniform load
/// q = (ρ_s − ρ_f) g h, q L⁴/(8 E' I) + q L²/(2 k_s G h), whose bulk modulus is the
/// solid's κ plus the compressibility of the fluid it carries, ρ_s c_s² (the fluid's
/// mass follows the map inside the body, so its pressure resists the area change too):
/// E' = 4 κ' G/(κ' + G) with κ' = κ + ρ_s/3, I the second moment of the blurred
/// section ∫ H y² dy (SPEC §4's H, w = 1.5), k_s = 5/6. With κ alone the tip would be
/// 17 % farther down. The clamp carries the whole weight.
#[test]
fn a_clamped_beam_bends_under_its_weight_as_a_cantilever_of_its_solid_and_fluid() {
    let case =
        lbrmt::scenario::Case::from_toml(include_str!("../docs/cases/cantilever-weight.toml"))
            .unwrap();
    let config = case.resolve().unwrap().config;
    let beam = &config.bodies[0];
    let (shear, bulk, density) = (
        beam.material.shear_modulus,
        beam.material.bulk_modulus,
        beam.density,
    );
    let cantilever = Cantilever::of(&config);
    let mut sim = Simulation::new(config).unwrap();
    sim.run(40_000);
    assert!(sim.failure().is_none(), "{:?}", sim.failure());

    let tip = |kappa: f64| cantilever.deflection(plane_strain(kappa, shear), shear);
    let (with_fluid, solid_alone) = (tip(bulk + density / 3.0), tip(bulk));
    let measured = -sim.probe_displacement(0).unwrap()[1];
    let weight = cantilever.load * cantilever.length;
    let held = -sim.obstacle_force(0).unwrap()[1];
    eprintln!(
        "tip {measured:.4} against {with_fluid:.4} (κ + ρ_s c_s²) and {solid_alone:.4} (κ); clamp {held:.4e} of weight {weight:.4e}"
    );
    assert!(
        solid_alone / with_fluid > 1.15,
        "{solid_alone} / {with_fluid}"
    );
    assert!(
        (measured / with_fluid - 1.0).abs() < 0.05,
        "tip {measured} against {with_fluid}"
    );
    assert!(
        (held / weight - 1.0).abs() < 0.02,
        "clamp {held} of weight {weight}"
    );
}

/// With `fluid_bulk_correction` the same cantilever bends as its material does: its G
/// and κ are scaled by one factor s so that, with the fluid's ρ_s c_s² added to κ,
/// the plane-strain modulus is the material's 4κG/(κ + G), so its tip is the
/// Timoshenko cantilever's of the material (bending with the material's E', shear
/// with the scaled G), where uncorrected it is some 15 % short of it.
#[test]
fn with_the_fluid_bulk_correction_a_clamped_beam_bends_as_its_material() {
    let text = include_str!("../docs/cases/cantilever-weight.toml");
    let case = lbrmt::scenario::Case::from_toml(text).unwrap();
    let material = case.resolve().unwrap().config.bodies[0].material;
    let mut corrected = case.clone();
    corrected.bodies[0].fluid_bulk_correction = true;
    let config = corrected.resolve().unwrap().config;
    let beam = &config.bodies[0];
    let (g, kappa, density) = (material.shear_modulus, material.bulk_modulus, beam.density);
    let (g_s, kappa_s) = (beam.material.shear_modulus, beam.material.bulk_modulus);
    // The scaled solid and its fluid: the material's plane-strain modulus, κ/G kept.
    let mixture = plane_strain(kappa_s + density / 3.0, g_s);
    assert!(
        (mixture / plane_strain(kappa, g) - 1.0).abs() < 1e-12,
        "{mixture} against {}",
        plane_strain(kappa, g)
    );
    assert!((kappa_s / g_s - kappa / g).abs() < 1e-12 && g_s < g);

    let cantilever = Cantilever::of(&config);
    let expected = cantilever.deflection(plane_strain(kappa, g), g_s);
    let uncorrected = cantilever.deflection(plane_strain(kappa + density / 3.0, g), g);
    let mut sim = Simulation::new(config).unwrap();
    sim.run(40_000);
    assert!(sim.failure().is_none(), "{:?}", sim.failure());
    let measured = -sim.probe_displacement(0).unwrap()[1];
    eprintln!(
        "s = {:.4}: tip {measured:.4} against {expected:.4} (the material's E'); uncorrected it would be {uncorrected:.4}",
        g_s / g
    );
    assert!(expected / uncorrected > 1.15, "{expected} / {uncorrected}");
    assert!(
        (measured / expected - 1.0).abs() < 0.05,
        "tip {measured} against {expected}"
    );
}

/// Mass-proportional damping (`Body::damping`) acts through ū, which vanishes wherever
/// the map is advected once the body is at rest, so it leaves a steady state as it
/// was, and takes out the ringing on the way there. `docs/cases/cantilever-weight.toml`
/// at τ_f = 0.53 comes to rest near critical damping by 36 000 steps; in a fluid three
/// times less viscous (τ_f = 0.51) the same beam rings, still 3 % or more from its rest
/// at step 36 000, but damped at 3e-3 per step it is within 0.5 % of it there. A
/// static rest does not depend on the fluid's viscosity.
#[test]
fn damping_brings_a_ringing_cantilever_to_the_same_rest_sooner() {
    let tip_at = |tau: f64, damping: f64| {
        let case =
            lbrmt::scenario::Case::from_toml(include_str!("../docs/cases/cantilever-weight.toml"))
                .unwrap();
        let mut config = case.resolve().unwrap().config;
        config.tau = tau;
        config.bodies[0].damping = damping;
        let mut sim = Simulation::new(config).unwrap();
        sim.run(36_000);
        assert!(sim.failure().is_none(), "{:?}", sim.failure());
        sim.probe_displacement(0).unwrap()[1]
    };
    let rest = tip_at(0.53, 0.0);
    let (ringing, damped) = (tip_at(0.51, 0.0), tip_at(0.51, 3e-3));
    eprintln!("tip at rest {rest:.5}; at τ_f = 0.51 {ringing:.5}, damped {damped:.5}");
    assert!(
        (damped / rest - 1.0).abs() < 5e-3,
        "{damped} against {rest}"
    );
    assert!(
        (ringing / rest - 1.0).abs() > 0.03,
        "{ringing} against {rest}"
    );
}
