//! `lbrmt run` and `lbrmt cases`: a case from a preset or a TOML file, overridden by
//! `--set`, run with a progress bar, its outputs written every `--every` steps; Ctrl-C
//! stops after the current step and writes the last frame.

use indicatif::{ProgressBar, ProgressStyle};
use lbrmt::output::RunOutput;
use lbrmt::scenario::{self, Case};
use lbrmt::{Simulation, Variant};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// What `lbrmt run` was asked.
pub struct RunArgs {
    pub case: String,
    pub steps: Option<u64>,
    pub out: Option<PathBuf>,
    pub force: bool,
    pub threads: Option<usize>,
    pub kernel: Option<String>,
    pub every: Option<u64>,
    pub set: Vec<String>,
}

/// A preset by name, or a case file by path.
pub fn load_case(name: &str) -> Result<Case, String> {
    let path = Path::new(name);
    if name.ends_with(".toml") || path.is_file() {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
        Case::from_toml(&text).map_err(|e| format!("{name}: {e}"))
    } else {
        scenario::preset(name).map_err(|e| e.to_string())
    }
}

/// Applies `key=value` (a dotted path into the case's TOML, array elements by index,
/// the value in TOML syntax) to `case`.
pub fn apply_set(case: &Case, assignment: &str) -> Result<Case, String> {
    let bad = |why: &str| format!("--set {assignment}: {why}");
    let (key, value) = assignment
        .split_once('=')
        .ok_or_else(|| bad("expected key=value, e.g. fluid.tau=0.9"))?;
    let parsed: toml::Table = toml::from_str(&format!("v = {}", value.trim()))
        .map_err(|e| bad(&format!("the value is not TOML: {}", e.message())))?;
    let new = parsed["v"].clone();
    let mut root = toml::Value::try_from(case).map_err(|e| bad(&e.to_string()))?;
    let mut at = &mut root;
    for part in key.trim().split('.') {
        at = match at {
            toml::Value::Table(t) => {
                if !t.contains_key(part) {
                    // Optional fields are left out of the TOML when unset.
                    t.insert(part.to_string(), new.clone());
                }
                t.get_mut(part).expect("just inserted")
            }
            toml::Value::Array(a) => {
                let k: usize = part
                    .parse()
                    .map_err(|_| bad(&format!("`{part}` indexes an array: give a number")))?;
                let len = a.len();
                a.get_mut(k)
                    .ok_or_else(|| bad(&format!("index {k} is out of range: there are {len}")))?
            }
            _ => return Err(bad(&format!("`{part}` goes below a value"))),
        };
    }
    *at = new;
    let text = toml::to_string(&root).map_err(|e| bad(&e.to_string()))?;
    Case::from_toml(&text).map_err(|e| bad(&e.to_string()))
}

/// `YYYYmmdd-HHMMSS` in UTC.
fn timestamp() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rest) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        rest / 3600,
        rest % 3600 / 60,
        rest % 60
    )
}

/// Runs the case; returns the run directory.
pub fn run(args: RunArgs) -> Result<PathBuf, String> {
    let mut case = load_case(&args.case)?;
    for s in &args.set {
        case = apply_set(&case, s)?;
    }
    if let Some(steps) = args.steps {
        case.run.steps = steps;
    }
    if let Some(every) = args.every {
        case.run.every = every;
    }
    let resolved = case.resolve().map_err(|e| e.to_string())?;
    let mut config = resolved.config.clone();
    config.threads = args.threads;
    if let Some(k) = &args.kernel {
        config.kernel = Some(k.parse::<Variant>().map_err(|e| e.to_string())?);
    }
    eprintln!(
        "case {}: {} × {} nodes, {} steps",
        case.name, config.nx, config.ny, resolved.steps
    );
    eprintln!("{}", resolved.lattice.describe());
    for w in resolved.lattice.warnings() {
        eprintln!("warning: {w}");
    }
    let mut sim = Simulation::new(config).map_err(|e| e.to_string())?;
    let dir = args
        .out
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-{}", case.name, timestamp())));
    // Reference-map grid lines every 10 nodes.
    let mut out = RunOutput::create(
        &dir,
        args.force,
        &case.to_toml(),
        resolved.units,
        sim.body_count(),
        10.0 * resolved.units.dx,
    )
    .map_err(|e| e.to_string())?;
    eprintln!("writing to {}", dir.display());

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        // A second handler cannot be installed in one process; a library user calling
        // this twice keeps the first.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(resolved.steps);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {per_sec}  {msg}  ETA {eta}")
                .expect("a valid template"),
        );
        Some(bar)
    } else {
        None
    };
    let nodes = (sim.nx() * sim.ny()) as f64;
    let start = Instant::now();
    let mut stepping = std::time::Duration::ZERO;
    out.frame(&sim).map_err(|e| e.to_string())?;
    let mut failure = None;
    // Small chunks, so that Ctrl-C is answered within a few steps.
    let chunk = resolved.every.clamp(1, 50);
    while sim.steps() < resolved.steps && !stop.load(Ordering::SeqCst) {
        let next_frame = (sim.steps() / resolved.every + 1) * resolved.every;
        let n = chunk
            .min(next_frame - sim.steps())
            .min(resolved.steps - sim.steps());
        let t = Instant::now();
        let result = sim.try_run(n);
        stepping += t.elapsed();
        if let Err(e) = result {
            failure = Some(e.to_string());
            break;
        }
        let mlups = nodes * sim.steps() as f64 / stepping.as_secs_f64() / 1e6;
        if sim.steps() % resolved.every == 0 || sim.steps() == resolved.steps {
            out.frame(&sim).map_err(|e| e.to_string())?;
            if bar.is_none() {
                eprintln!(
                    "step {}/{}: {:.1} MLUPS, {:.1} s",
                    sim.steps(),
                    resolved.steps,
                    mlups,
                    start.elapsed().as_secs_f64()
                );
            }
        }
        if let Some(bar) = &bar {
            bar.set_position(sim.steps());
            bar.set_message(format!("{mlups:.1} MLUPS"));
        }
    }
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let stopped = stop.load(Ordering::SeqCst) || failure.is_some();
    if stopped && sim.steps() % resolved.every != 0 {
        out.frame(&sim).map_err(|e| e.to_string())?;
    }
    let wall = start.elapsed().as_secs_f64();
    let mlups = nodes * sim.steps() as f64 / stepping.as_secs_f64().max(1e-9) / 1e6;
    let summary = serde_json::json!({
        "case": case.name,
        "steps": sim.steps(),
        "steps_asked": resolved.steps,
        "stopped_early": stopped,
        "failure": failure,
        "wall_time_s": wall,
        "stepping_time_s": stepping.as_secs_f64(),
        "mlups": mlups,
        "kernel": sim.kernel().name(),
        "threads": sim.threads(),
        "nodes": [sim.nx(), sim.ny()],
        "lattice": resolved.lattice,
        "units": resolved.units,
        "build": {
            "version": env!("CARGO_PKG_VERSION"),
            "vector_features": lbrmt::info::vector_features(),
        },
    });
    out.finish(&summary).map_err(|e| e.to_string())?;
    eprintln!(
        "{} steps in {wall:.1} s ({mlups:.1} MLUPS while stepping); outputs in {}",
        sim.steps(),
        dir.display()
    );
    if let Some(f) = failure {
        return Err(format!("the run stopped at step {}: {f}", sim.steps()));
    }
    if stop.load(Ordering::SeqCst) {
        return Err(format!(
            "interrupted at step {}; the last frame is written",
            sim.steps()
        ));
    }
    Ok(dir)
}
