//! The C ABI (declared in `src/ffi/lbrmt.h`): an opaque handle over a [`Simulation`]
//! built from a TOML case, stepped, and read field by field.
//!
//! Every function checks its pointers, catches any panic at the boundary and returns a
//! status code ([`LBRMT_OK`] and the others below); where it takes an `error` buffer of
//! `error_len` bytes it writes a NUL-terminated message there on failure (truncated to
//! fit). Fields are in lattice units, row-major from node (0, 0).

use crate::Simulation;
use crate::scenario::Case;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Success.
pub const LBRMT_OK: i32 = 0;
/// The call failed; the error buffer says why.
pub const LBRMT_ERROR: i32 = 1;
/// A required pointer was null.
pub const LBRMT_NULL: i32 = 2;
/// The caller's array is too small for the field.
pub const LBRMT_BUFFER_TOO_SMALL: i32 = 3;
/// No field has that name.
pub const LBRMT_UNKNOWN_FIELD: i32 = 4;
/// A panic was caught at the boundary (a bug in lbrmt: please report it).
pub const LBRMT_PANIC: i32 = 5;

/// The opaque handle C holds.
pub struct LbrmtSimulation {
    sim: Simulation,
}

/// Writes `message` into the caller's buffer, NUL-terminated and truncated to fit.
///
/// # Safety
/// `error` is null or points to `error_len` writable bytes.
unsafe fn report(error: *mut c_char, error_len: usize, message: &str) {
    if error.is_null() || error_len == 0 {
        return;
    }
    let bytes = message.as_bytes();
    let n = bytes.len().min(error_len - 1);
    // SAFETY: the caller guarantees `error_len` writable bytes at `error`; n + 1 of
    // them are written.
    unsafe {
        std::ptr::copy_nonoverlapping(bytes.as_ptr(), error.cast::<u8>(), n);
        *error.add(n) = 0;
    }
}

/// Runs `f`, turning a panic into [`LBRMT_PANIC`] and an `Err(message)` into `code`.
fn guarded(
    error: *mut c_char,
    error_len: usize,
    f: impl FnOnce() -> Result<(), (i32, String)>,
) -> i32 {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => LBRMT_OK,
        Ok(Err((code, message))) => {
            // SAFETY: passed through from the caller, who guarantees the buffer.
            unsafe { report(error, error_len, &message) };
            code
        }
        Err(_) => {
            // SAFETY: as above.
            unsafe {
                report(
                    error,
                    error_len,
                    "lbrmt panicked: this is a bug, please report it",
                )
            };
            LBRMT_PANIC
        }
    }
}

fn null(what: &str) -> (i32, String) {
    (LBRMT_NULL, format!("{what} is a null pointer"))
}

/// A string argument, checked.
///
/// # Safety
/// `s` is null or a NUL-terminated string.
unsafe fn text<'a>(s: *const c_char, what: &str) -> Result<&'a str, (i32, String)> {
    if s.is_null() {
        return Err(null(what));
    }
    // SAFETY: non-null, and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(s) }
        .to_str()
        .map_err(|_| (LBRMT_ERROR, format!("{what} is not UTF-8")))
}

/// A simulation from a TOML case (see `lbrmt cases --show NAME`), at step 0; null on
/// failure, with the reason in `error`.
///
/// # Safety
/// `case_toml` is null or NUL-terminated; `error` is null or has `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_create(
    case_toml: *const c_char,
    error: *mut c_char,
    error_len: usize,
) -> *mut LbrmtSimulation {
    let mut handle = std::ptr::null_mut();
    guarded(error, error_len, || {
        // SAFETY: the caller's contract above.
        let toml = unsafe { text(case_toml, "case_toml") }?;
        let case = Case::from_toml(toml).map_err(|e| (LBRMT_ERROR, e.to_string()))?;
        let sim = case
            .simulation()
            .map_err(|e| (LBRMT_ERROR, e.to_string()))?;
        handle = Box::into_raw(Box::new(LbrmtSimulation { sim }));
        Ok(())
    });
    handle
}

/// Frees a simulation; null is ignored.
///
/// # Safety
/// `sim` is null or came from [`lbrmt_create`] and is not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_destroy(sim: *mut LbrmtSimulation) {
    if !sim.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: from Box::into_raw in lbrmt_create, freed once by contract.
            drop(unsafe { Box::from_raw(sim) });
        }));
    }
}

/// # Safety
/// `sim` is null or a live handle.
unsafe fn handle<'a>(sim: *const LbrmtSimulation) -> Result<&'a LbrmtSimulation, (i32, String)> {
    // SAFETY: null-checked; live by the caller's contract.
    unsafe { sim.as_ref() }.ok_or_else(|| null("sim"))
}

/// # Safety
/// `sim` is null or a live handle not used elsewhere during the call.
unsafe fn handle_mut<'a>(
    sim: *mut LbrmtSimulation,
) -> Result<&'a mut LbrmtSimulation, (i32, String)> {
    // SAFETY: null-checked; live and unaliased by the caller's contract.
    unsafe { sim.as_mut() }.ok_or_else(|| null("sim"))
}

/// Advances `steps` steps; on a body's failure returns [`LBRMT_ERROR`] with the reason.
///
/// # Safety
/// `sim` is null or a live handle; `error` is null or has `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_step(
    sim: *mut LbrmtSimulation,
    steps: u64,
    error: *mut c_char,
    error_len: usize,
) -> i32 {
    guarded(error, error_len, || {
        // SAFETY: the caller's contract above.
        let h = unsafe { handle_mut(sim) }?;
        h.sim
            .try_run(steps)
            .map_err(|e| (LBRMT_ERROR, e.to_string()))
    })
}

/// The grid's interior nodes along x and y, and the steps taken so far.
///
/// # Safety
/// `sim` is null or a live handle; each out-pointer is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_dims(
    sim: *const LbrmtSimulation,
    nx: *mut usize,
    ny: *mut usize,
    steps: *mut u64,
) -> i32 {
    guarded(std::ptr::null_mut(), 0, || {
        // SAFETY: the caller's contract above.
        let h = unsafe { handle(sim) }?;
        if nx.is_null() || ny.is_null() || steps.is_null() {
            return Err(null("nx, ny or steps"));
        }
        // SAFETY: non-null and writable by contract.
        unsafe {
            *nx = h.sim.nx();
            *ny = h.sim.ny();
            *steps = h.sim.steps();
        }
        Ok(())
    })
}

/// The fields by name: the grid's own, borrowable; and the bodies', copied.
enum Named {
    Grid(fn(&Simulation) -> crate::simulation::Grid<'_>),
    Body { k: usize, which: BodyField },
}

#[derive(Clone, Copy)]
enum BodyField {
    LevelSet,
    ReferenceX,
    ReferenceY,
}

/// The names [`lbrmt_copy_field`] knows.
const NAMES: &str = "density, velocity_x, velocity_y, force_x, force_y, and per body k: body<k>_level_set, body<k>_xi_x, body<k>_xi_y";

fn named(name: &str) -> Option<Named> {
    Some(match name {
        "density" => Named::Grid(Simulation::rho),
        "velocity_x" => Named::Grid(Simulation::ux),
        "velocity_y" => Named::Grid(Simulation::uy),
        "force_x" => Named::Grid(|s| s.force()[0]),
        "force_y" => Named::Grid(|s| s.force()[1]),
        _ => {
            let rest = name.strip_prefix("body")?;
            let (k, which) = rest.split_once('_')?;
            let which = match which {
                "level_set" => BodyField::LevelSet,
                "xi_x" => BodyField::ReferenceX,
                "xi_y" => BodyField::ReferenceY,
                _ => return None,
            };
            Named::Body {
                k: k.parse().ok()?,
                which,
            }
        }
    })
}

fn unknown(name: &str) -> (i32, String) {
    (
        LBRMT_UNKNOWN_FIELD,
        format!("no field is named {name:?}: the names are {NAMES}"),
    )
}

/// Copies field `name` into `out` (`len` doubles, at least nx × ny), row-major.
///
/// # Safety
/// `sim` is null or a live handle; `name` null or NUL-terminated; `out` null or
/// `len` writable doubles; `error` null or `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_copy_field(
    sim: *const LbrmtSimulation,
    name: *const c_char,
    out: *mut f64,
    len: usize,
    error: *mut c_char,
    error_len: usize,
) -> i32 {
    guarded(error, error_len, || {
        // SAFETY: the caller's contract above.
        let (h, name) = unsafe { (handle(sim)?, text(name, "name")?) };
        if out.is_null() {
            return Err(null("out"));
        }
        let (nx, ny) = (h.sim.nx(), h.sim.ny());
        if len < nx * ny {
            return Err((
                LBRMT_BUFFER_TOO_SMALL,
                format!(
                    "out holds {len} doubles; the field has {nx} × {ny} = {}",
                    nx * ny
                ),
            ));
        }
        // SAFETY: non-null with `len ≥ nx ny` writable doubles by contract.
        let out = unsafe { std::slice::from_raw_parts_mut(out, nx * ny) };
        match named(name).ok_or_else(|| unknown(name))? {
            Named::Grid(f) => {
                for (j, row) in out.chunks_exact_mut(nx).enumerate() {
                    row.copy_from_slice(f(&h.sim).row(j));
                }
            }
            Named::Body { k, which } => {
                let fields = h.sim.body_fields(k).ok_or_else(|| {
                    (
                        LBRMT_UNKNOWN_FIELD,
                        format!("{name}: body {k} does not exist"),
                    )
                })?;
                for (n, o) in out.iter_mut().enumerate() {
                    let x = [(n % nx) as f64 + 0.5, (n / nx) as f64 + 0.5];
                    *o = match which {
                        BodyField::LevelSet => fields.level_set[n],
                        BodyField::ReferenceX => x[0] - fields.displacement[0][n],
                        BodyField::ReferenceY => x[1] - fields.displacement[1][n],
                    };
                }
            }
        }
        Ok(())
    })
}

/// Borrows grid field `name` without a copy: `*data` points at the whole array, node
/// (i, j) at `(*data)[*first + j * *stride + i]`. Valid until the next call that steps
/// or changes the simulation, or destroys it. Body fields cannot be borrowed (copy them).
///
/// # Safety
/// `sim` is null or a live handle; `name` null or NUL-terminated; the out-pointers null
/// or writable; `error` null or `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_borrow_field(
    sim: *const LbrmtSimulation,
    name: *const c_char,
    data: *mut *const f64,
    first: *mut usize,
    stride: *mut usize,
    error: *mut c_char,
    error_len: usize,
) -> i32 {
    guarded(error, error_len, || {
        // SAFETY: the caller's contract above.
        let (h, name) = unsafe { (handle(sim)?, text(name, "name")?) };
        if data.is_null() || first.is_null() || stride.is_null() {
            return Err(null("data, first or stride"));
        }
        let Some(Named::Grid(f)) = named(name) else {
            return Err(unknown(name));
        };
        let (slice, at, row) = f(&h.sim).raw();
        // SAFETY: non-null and writable by contract.
        unsafe {
            *data = slice.as_ptr();
            *first = at;
            *stride = row;
        }
        Ok(())
    })
}

/// The number of bodies.
///
/// # Safety
/// `sim` is null or a live handle; `count` null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_body_count(sim: *const LbrmtSimulation, count: *mut usize) -> i32 {
    guarded(std::ptr::null_mut(), 0, || {
        // SAFETY: the caller's contract above.
        let h = unsafe { handle(sim) }?;
        if count.is_null() {
            return Err(null("count"));
        }
        // SAFETY: non-null and writable by contract.
        unsafe { *count = h.sim.body_count() };
        Ok(())
    })
}

/// Body `body`'s area (Σ H, nodes²) and centroid (nodes, unwrapped across periodic
/// edges); [`LBRMT_ERROR`] for a body that does not exist.
///
/// # Safety
/// `sim` is null or a live handle; the out-pointers null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_body_area_centroid(
    sim: *const LbrmtSimulation,
    body: usize,
    area: *mut f64,
    cx: *mut f64,
    cy: *mut f64,
) -> i32 {
    guarded(std::ptr::null_mut(), 0, || {
        // SAFETY: the caller's contract above.
        let h = unsafe { handle(sim) }?;
        if area.is_null() || cx.is_null() || cy.is_null() {
            return Err(null("area, cx or cy"));
        }
        let (a, c) = h.sim.body_area_and_centroid(body).ok_or_else(|| {
            (
                LBRMT_ERROR,
                format!("body {body} has no shape or does not exist"),
            )
        })?;
        // SAFETY: non-null and writable by contract.
        unsafe {
            *area = a;
            *cx = c[0];
            *cy = c[1];
        }
        Ok(())
    })
}

/// Sets the uniform driving force per unit mass (lattice units) from the next step on.
///
/// # Safety
/// `sim` is null or a live handle; `error` null or `error_len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn lbrmt_set_body_force(
    sim: *mut LbrmtSimulation,
    fx: f64,
    fy: f64,
    error: *mut c_char,
    error_len: usize,
) -> i32 {
    guarded(error, error_len, || {
        // SAFETY: the caller's contract above.
        let h = unsafe { handle_mut(sim) }?;
        h.sim
            .set_forcing(&crate::Forcing::Uniform([fx, fy]))
            .map_err(|e| (LBRMT_ERROR, e.to_string()))
    })
}
