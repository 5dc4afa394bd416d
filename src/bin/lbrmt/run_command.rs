//! `lbrmt run` and `lbrmt cases`: a case from a preset or a TOML file, overridden by
//! `--set`, run with a progress bar, its outputs written every `--every` steps; Ctrl-C
//! stops after the current step and writes the last frame.

use indicatif::{ProgressBar, ProgressStyle};
use lbrmt::checkpoint::{RunCheckpoint, RunInfo, run_checkpoint};
use lbrmt::output::RunOutput;
use lbrmt::scenario::{self, Case};
use lbrmt::{Level, Simulation, Variant};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// What `lbrmt run` was asked.
pub struct RunArgs {
    pub case: String,
    pub steps: Option<u64>,
    pub refine: Option<u64>,
    pub out: Option<PathBuf>,
    pub force: bool,
    pub threads: Option<usize>,
    pub pin: bool,
    pub kernel: Option<String>,
    pub every: Option<u64>,
    pub checkpoint_every: Option<u64>,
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

/// The checkpoint's file name in a run directory (the one before it is kept as
/// `checkpoint.prev` until a new one is complete).
pub const CHECKPOINT: &str = "checkpoint.bin";

/// About this many rows of `history.csv` over a run: some 20 per shedding period of
/// `cylinder-re100` at its resolution, and a few MB.
const HISTORY_ROWS: u64 = 50_000;

/// How a run proceeds, saved in its checkpoints.
struct Plan {
    case: Case,
    resolved: scenario::Resolved,
    /// The step to stop at.
    end: u64,
    every: u64,
    checkpoint_every: u64,
}

/// Runs the case; returns the run directory.
pub fn run(args: RunArgs) -> Result<PathBuf, String> {
    let mut case = load_case(&args.case)?;
    for s in &args.set {
        case = apply_set(&case, s)?;
    }
    if let Some(factor) = args.refine {
        case = case.refined(factor).map_err(|e| e.to_string())?;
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
    config.pin_threads = args.pin;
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
    let dir = args
        .out
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-{}", case.name, timestamp())));
    // The outputs before the simulation: a run that cannot write fails before computing.
    let mut out = RunOutput::create(
        &dir,
        args.force,
        &case.to_toml(),
        &resolved,
        10.0 * resolved.units.dx,
    )
    .map_err(|e| e.to_string())?;
    let mut sim = Simulation::new(config).map_err(|e| e.to_string())?;
    eprintln!("writing to {}", dir.display());
    out.frame(&sim).map_err(|e| e.to_string())?;
    let plan = Plan {
        end: resolved.steps,
        every: resolved.every,
        checkpoint_every: args.checkpoint_every.unwrap_or(DEFAULT_CHECKPOINT_EVERY),
        case,
        resolved,
    };
    drive(&mut sim, &mut out, &plan)?;
    Ok(dir)
}

/// Checkpoints every this many steps unless told otherwise (and at the end, on Ctrl-C).
pub const DEFAULT_CHECKPOINT_EVERY: u64 = 5000;

/// What `lbrmt resume` was asked.
pub struct ResumeArgs {
    pub dir: PathBuf,
    pub steps: Option<u64>,
    pub threads: Option<usize>,
}

/// Reads a run directory's latest checkpoint (or, if that one is damaged, the one
/// before it).
fn read_checkpoint(dir: &Path) -> Result<(RunCheckpoint, PathBuf), String> {
    let latest = dir.join(CHECKPOINT);
    let read = |path: &Path| -> Result<RunCheckpoint, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        RunCheckpoint::from_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))
    };
    match read(&latest) {
        Ok(c) => Ok((c, latest)),
        Err(first) => {
            let previous = latest.with_extension("prev");
            match read(&previous) {
                Ok(c) => {
                    eprintln!("warning: {first}; resuming from {}", previous.display());
                    Ok((c, previous))
                }
                Err(_) => Err(first),
            }
        }
    }
}

fn restore_checkpoint(
    checkpoint: &RunCheckpoint,
    threads: Option<usize>,
) -> Result<(Simulation, Plan), String> {
    let info = &checkpoint.info;
    let case = Case::from_toml(&info.case).map_err(|e| format!("checkpoint: {e}"))?;
    let kernel: Variant = info
        .kernel
        .parse()
        .map_err(|e| format!("checkpoint: {e}"))?;
    let resolved = case.resolve().map_err(|e| format!("checkpoint: {e}"))?;
    let saved: Level = info.simd.parse().map_err(|e| format!("checkpoint: {e}"))?;
    let mut config = resolved.config.clone();
    config.kernel = Some(kernel);
    config.threads = threads;
    // The saved level continues the run bit for bit; on a CPU without it, the best this
    // one has continues it within the kernels' agreement instead.
    config.simd = Some(if saved.supported() {
        saved
    } else {
        let here = Level::detected();
        eprintln!(
            "warning: the run was at {saved}, which this CPU lacks; continuing at {here}, \
             not bit for bit what {saved} would compute"
        );
        here
    });
    let mut sim = Simulation::new(config).map_err(|e| e.to_string())?;
    checkpoint.restore(&mut sim).map_err(|e| e.to_string())?;
    let plan = Plan {
        end: resolved.steps,
        every: info.every.max(1),
        checkpoint_every: info.checkpoint_every.max(1),
        case,
        resolved,
    };
    Ok((sim, plan))
}

/// Continues a run from its latest checkpoint.
pub fn resume(args: ResumeArgs) -> Result<PathBuf, String> {
    let (checkpoint, path) = read_checkpoint(&args.dir)?;
    let (mut sim, mut plan) = restore_checkpoint(&checkpoint, args.threads)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    if let Some(n) = args.steps {
        plan.end = sim.steps() + n;
    }
    if plan.end <= sim.steps() {
        return Err(format!(
            "the run in {} is at step {}, its end: give --steps N to go further",
            args.dir.display(),
            sim.steps()
        ));
    }
    plan.case.run.steps = plan.end;
    eprintln!(
        "resuming {} at step {} to step {} from {}",
        plan.case.name,
        sim.steps(),
        plan.end,
        path.display()
    );
    let mut out = RunOutput::reopen(
        &args.dir,
        &plan.resolved,
        10.0 * plan.resolved.units.dx,
        sim.steps(),
    )
    .map_err(|e| e.to_string())?;
    let case_file = args.dir.join("case.toml");
    std::fs::write(&case_file, plan.case.to_toml())
        .map_err(|e| format!("{}: {e}", case_file.display()))?;
    drive(&mut sim, &mut out, &plan)?;
    Ok(args.dir)
}

/// The checkpoint file's bytes for `sim` under `plan`.
fn checkpoint_bytes(sim: &Simulation, plan: &Plan) -> Vec<u8> {
    let info = RunInfo {
        case: plan.case.to_toml(),
        kernel: sim.kernel().name(),
        simd: sim.level().name().into(),
        every: plan.every,
        checkpoint_every: plan.checkpoint_every,
    };
    run_checkpoint(sim, &info)
}

fn write_checkpoint(sim: &Simulation, plan: &Plan, dir: &Path) -> Result<(), String> {
    let path = dir.join(CHECKPOINT);
    lbrmt::checkpoint::write_atomically(&path, &checkpoint_bytes(sim, plan))
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// An error of the run, with a node's physical position where it names one.
fn describe(e: &lbrmt::Error, units: &lbrmt::units::Units) -> String {
    match e {
        lbrmt::Error::Health { i, j, .. } => format!(
            "{e} (x = {:.4} m, y = {:.4} m)",
            units.length_si(*i as f64 + 0.5),
            units.length_si(*j as f64 + 0.5)
        ),
        _ => e.to_string(),
    }
}

/// Steps `sim` to `plan.end` with outputs, health checks and checkpoints.
fn drive(sim: &mut Simulation, out: &mut RunOutput, plan: &Plan) -> Result<(), String> {
    let dir = out.dir().to_path_buf();
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        // A second handler cannot be installed in one process; a library user calling
        // this twice keeps the first.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let first = sim.steps();
    // `history.csv`: at most some 50 000 rows over the whole run, whatever its resumes.
    sim.log_history((plan.end / HISTORY_ROWS).max(1));
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(plan.end);
        bar.set_position(first);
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
    let mut failure: Option<String> = None;
    let next = |s: u64, every: u64| (s / every + 1) * every;
    while sim.steps() < plan.end && !stop.load(Ordering::SeqCst) {
        let s = sim.steps();
        // Small chunks, so that Ctrl-C is answered and health checked within 50 steps.
        let n = 50
            .min(next(s, plan.every) - s)
            .min(next(s, plan.checkpoint_every) - s)
            .min(plan.end - s);
        let t = Instant::now();
        let result = sim.try_run(n).and_then(|()| sim.health());
        stepping += t.elapsed();
        if let Err(e) = result {
            failure = Some(describe(&e, &plan.resolved.units));
            break;
        }
        let s = sim.steps();
        let mlups = nodes * (s - first) as f64 / stepping.as_secs_f64() / 1e6;
        if s.is_multiple_of(plan.every) || s == plan.end {
            out.frame(sim).map_err(|e| e.to_string())?;
            if bar.is_none() {
                eprintln!(
                    "step {s}/{}: {mlups:.1} MLUPS, {:.1} s",
                    plan.end,
                    start.elapsed().as_secs_f64()
                );
            }
        }
        if s.is_multiple_of(plan.checkpoint_every) && s != plan.end {
            write_checkpoint(sim, plan, &dir)?;
        }
        if let Some(bar) = &bar {
            bar.set_position(s);
            bar.set_message(format!("{mlups:.1} MLUPS"));
        }
    }
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let interrupted = stop.load(Ordering::SeqCst) && failure.is_none();
    let s = sim.steps();
    if (interrupted || failure.is_some()) && !s.is_multiple_of(plan.every) {
        // For inspection; a failed state gets no checkpoint, the last good one stays.
        out.frame(sim).map_err(|e| e.to_string())?;
    }
    if failure.is_none() {
        write_checkpoint(sim, plan, &dir)?;
    }
    let wall = start.elapsed().as_secs_f64();
    let mlups = nodes * (s - first) as f64 / stepping.as_secs_f64().max(1e-9) / 1e6;
    let units = &plan.resolved.units;
    let viscosity = plan.resolved.lattice.viscosity * units.dx * units.dx / units.dt;
    let record = lbrmt::output::record(
        &dir,
        viscosity,
        units.density,
        plan.resolved.config.gravity,
        (
            &plan.resolved.force_references,
            plan.resolved.config.probes.len(),
            units,
        ),
    )
    .map_err(|e| e.to_string())?;
    let summary = serde_json::json!({
        "case": plan.case.name,
        "steps": s,
        "steps_asked": plan.end,
        "stopped_early": interrupted || failure.is_some(),
        "failure": failure,
        "wall_time_s": wall,
        "stepping_time_s": stepping.as_secs_f64(),
        "mlups": mlups,
        "kernel": sim.kernel().name(),
        "simd": sim.level().name(),
        "threads": sim.threads(),
        "nodes": [sim.nx(), sim.ny()],
        "lattice": plan.resolved.lattice,
        "units": plan.resolved.units,
        "record": record,
        "build": {
            "version": env!("CARGO_PKG_VERSION"),
            "vector_features": crate::info::vector_features(),
        },
    });
    out.finish(&summary).map_err(|e| e.to_string())?;
    eprintln!(
        "{} steps in {wall:.1} s ({mlups:.1} MLUPS while stepping); outputs in {}",
        s - first,
        dir.display()
    );
    if let Some(f) = failure {
        return Err(format!(
            "the run stopped: {f}; the last good checkpoint is {}",
            dir.join(CHECKPOINT).display()
        ));
    }
    if interrupted {
        return Err(format!(
            "interrupted at step {s}; the last frame and a checkpoint are written (lbrmt resume {})",
            dir.display()
        ));
    }
    Ok(())
}
