//! What `lbrmt run` writes, read back by parsers written here: the `.vti` frames hold
//! the simulation's fields, the `.pvd` lists every frame, the PNGs decode to their size;
//! and every preset builds and runs.

use lbrmt::scenario::{PRESETS, preset};
use lbrmt::{Simulation, output::Fields};
use std::path::Path;
use std::process::Command;

fn lbrmt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lbrmt"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The named point arrays of a `.vti` written with a raw appended block: (name,
/// components, values).
fn read_vti(path: &Path) -> (Vec<(String, usize, Vec<f64>)>, String) {
    let bytes = std::fs::read(path).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("an appended block");
    let header = String::from_utf8(bytes[..at].to_vec()).unwrap();
    let underscore = at + bytes[at..].iter().position(|&b| b == b'_').unwrap() + 1;
    let attr = |tag: &str, name: &str| -> String {
        let key = format!("{name}=\"");
        let start = tag.find(&key).unwrap() + key.len();
        tag[start..start + tag[start..].find('"').unwrap()].to_string()
    };
    let mut arrays = Vec::new();
    for tag in header.split("<DataArray").skip(1) {
        let tag = &tag[..tag.find("/>").unwrap()];
        assert_eq!(attr(tag, "type"), "Float64");
        assert_eq!(attr(tag, "format"), "appended");
        let offset: usize = attr(tag, "offset").parse().unwrap();
        let components: usize = attr(tag, "NumberOfComponents").parse().unwrap();
        let start = underscore + offset;
        let len = u64::from_le_bytes(bytes[start..start + 8].try_into().unwrap()) as usize;
        let values = bytes[start + 8..start + 8 + len]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        arrays.push((attr(tag, "Name"), components, values));
    }
    (arrays, header)
}

#[test]
fn a_run_writes_frames_its_series_images_and_diagnostics() {
    let dir = std::env::temp_dir().join(format!("lbrmt-run-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    let out = lbrmt(&[
        "run",
        "cavity-disc",
        "--steps",
        "20",
        "--every",
        "10",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("τ = 1") && stderr.contains("Mach 0.144"),
        "{stderr}"
    );
    assert!(
        stderr.contains("warning: lattice Mach number 0.144"),
        "{stderr}"
    );

    // The same case in this process, to the same step: the frame holds its fields.
    let resolved = preset("cavity-disc").unwrap().resolve().unwrap();
    let mut sim = Simulation::new(resolved.config.clone()).unwrap();
    sim.run(20);
    let fields = Fields::of(&sim, &resolved.units);
    let (arrays, header) = read_vti(&dir.join("frame_0000020.vti"));
    assert!(
        header.contains("WholeExtent=\"0 199 0 199 0 0\""),
        "{header}"
    );
    assert!(header.contains("Spacing=\"0.005 0.005 0.005\""), "{header}");
    let find = |name: &str| {
        arrays
            .iter()
            .find(|a| a.0 == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&find("density").2), bits(&fields.density));
    assert_eq!(bits(&find("vorticity").2), bits(&fields.vorticity));
    let velocity = find("velocity");
    assert_eq!(velocity.1, 3);
    for k in 0..200 * 200 {
        assert_eq!(
            velocity.2[3 * k].to_bits(),
            fields.velocity[2 * k].to_bits()
        );
        assert_eq!(
            velocity.2[3 * k + 1].to_bits(),
            fields.velocity[2 * k + 1].to_bits()
        );
        assert_eq!(velocity.2[3 * k + 2], 0.0);
    }
    // The lid moves at 1 m/s: the top row's speed is close to it, the density near 1.
    let top: f64 = (0..200)
        .map(|i| fields.velocity[2 * (199 * 200 + i)])
        .sum::<f64>()
        / 200.0;
    assert!(top > 0.3 && top < 1.0, "top row mean u {top}");
    let fraction = &find("solid_fraction").2;
    let area: f64 = fraction.iter().sum::<f64>() * 0.005 * 0.005;
    assert!(
        (area / (std::f64::consts::PI * 0.04) - 1.0).abs() < 0.01,
        "disc area {area}"
    );

    let pvd = std::fs::read_to_string(dir.join("frames.pvd")).unwrap();
    for step in [0, 10, 20] {
        let time = resolved.units.time_si(step as f64);
        assert!(
            pvd.contains(&format!(
                "timestep=\"{time:e}\" group=\"\" part=\"0\" file=\"frame_{step:07}.vti\""
            )),
            "{pvd}"
        );
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.join("vorticity_0000020.png")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    // The 200 × 200 nodes at a whole number of pixels each, with an 8-pixel margin
    // above and below, and the colour bar and its labels beside them.
    let (width, height) = (reader.info().width as usize, reader.info().height as usize);
    let scale = (height - 16) / 200;
    assert!(
        scale >= 1 && height == 200 * scale + 16,
        "{width} × {height}"
    );
    assert!(width > 200 * scale + 16, "{width} × {height}");
    let csv = std::fs::read_to_string(dir.join("diagnostics.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4, "{csv}");
    assert!(lines[0].starts_with("step,time_s,mass_kg_per_m"));
    let last: Vec<f64> = lines[3].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(last[0], 20.0);
    // Mass: ρ = 1 kg/m³ over 1 m², kept to round-off.
    assert!((last[2] - 1.0).abs() < 1e-12, "mass {}", last[2]);
    assert!(
        std::fs::read_to_string(dir.join("case.toml"))
            .unwrap()
            .contains("name = \"cavity-disc\"")
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 20);
    assert!(summary["mlups"].as_f64().unwrap() > 0.0);

    // The directory is not overwritten without --force.
    let again = lbrmt(&[
        "run",
        "cavity-disc",
        "--steps",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_preset_builds_and_runs_ten_steps() {
    for name in PRESETS {
        let resolved = preset(name)
            .unwrap()
            .resolve()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let b = resolved.config.boundaries;
        // Fluid enters and leaves through an inlet and an outlet.
        let closed = ![b.left, b.right, b.bottom, b.top]
            .iter()
            .any(|s| s.is_open());
        let mut sim = Simulation::new(resolved.config).unwrap_or_else(|e| panic!("{name}: {e}"));
        // Bodies of their own density start with ρ_f + Δρ where they are: the mass to
        // keep is the initial one.
        let initial = sim.total_mass();
        sim.try_run(10).unwrap_or_else(|e| panic!("{name}: {e}"));
        let drift = sim.total_mass() / initial - 1.0;
        assert!(
            !closed || drift.abs() < 1e-12,
            "{name}: relative mass change {drift:e}"
        );
        assert!(drift.is_finite(), "{name}: mass {}", sim.total_mass());
    }
}

#[test]
fn cases_lists_the_presets_and_shows_each_as_a_file_that_parses_back() {
    let list = String::from_utf8(lbrmt(&["cases"]).stdout).unwrap();
    for name in PRESETS {
        assert!(list.contains(name), "{list}");
        let shown = lbrmt(&["cases", "--show", name]);
        assert!(shown.status.success());
        let case =
            lbrmt::scenario::Case::from_toml(&String::from_utf8(shown.stdout).unwrap()).unwrap();
        assert_eq!(case, preset(name).unwrap());
    }
    let unknown = lbrmt(&["cases", "--show", "sheeet"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("case = sheeet"));
}

#[test]
fn set_overrides_a_field_and_refuses_an_unknown_one() {
    let dir = std::env::temp_dir().join(format!("lbrmt-set-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    let out = lbrmt(&[
        "run",
        "taylor-green",
        "--steps",
        "2",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "fluid.tau=0.9",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let case = std::fs::read_to_string(dir.join("case.toml")).unwrap();
    assert!(case.contains("tau = 0.9"), "{case}");
    std::fs::remove_dir_all(&dir).ok();
    let bad = lbrmt(&[
        "run",
        "taylor-green",
        "--steps",
        "2",
        "--set",
        "fluid.viscossity=1",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("viscossity"));
}

/// Ctrl-C (SIGINT) stops the run after the current steps: it exits with code 2, says
/// so, and leaves the last frame and a summary marked as stopped early.
#[test]
#[cfg(unix)]
fn an_interrupted_run_writes_its_last_frame() {
    let dir = std::env::temp_dir().join(format!("lbrmt-int-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    let child = Command::new(env!("CARGO_BIN_EXE_lbrmt"))
        .args([
            "run",
            "sheet",
            "--every",
            "100000",
            "--out",
            dir.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first frame (step 0), then interrupt.
    let first = dir.join("frame_0000000.vti");
    let start = std::time::Instant::now();
    while !first.exists() && start.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("interrupted at step"), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stopped_early"], true);
    let steps = summary["steps"].as_u64().unwrap();
    assert!(steps > 0 && steps < 25_000, "{steps}");
    assert!(dir.join(format!("frame_{steps:07}.vti")).exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_convergence_study_writes_its_table_and_plot() {
    let dir = std::env::temp_dir().join(format!("lbrmt-conv-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    let out = lbrmt(&[
        "convergence",
        "shear-wave",
        "--grids",
        "16,32",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("convergence.csv")).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some("n,dx,steps,e_xi,e_v,order_xi,order_v")
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.join("convergence.png")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (640, 480));
    std::fs::remove_dir_all(&dir).ok();
}
