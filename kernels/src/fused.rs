//! Fused pull stream → moments (half force) → equilibrium → Guo source → BGK collision →
//! write, for one row of nodes, writing ρ and u as it goes where the caller asks for them
//! (SPEC §2).
//!
//! The collision is written per pair of opposite velocities (q, q̄): the equilibrium and
//! the Guo source split into a part that is even in c and one that is odd, so each pair
//! costs one even and one odd term instead of two full expressions, and the arithmetic is
//! regrouped around the momentum and 1/ρ (`node_pack`; `docs/method.md` §2), except in
//! the shifted kernels of bodies with their own density, which keep the reference's
//! order. Mathematically it is the reference's `f − ω(f − f^eq) + S`; the rounding
//! differs by a few ulps, which the agreement tests bound by [`REORDERED_ULPS`] (SPEC §8).

use crate::d2q9::{OPP, Q};
use crate::isa::{Isa, Kernel, Level, dispatch};
use crate::lanes::Lanes;
use crate::reference::{Force, Relaxation};

/// How far, in ulps (the measure of SPEC §8), a fused kernel may lie from the
/// reference after one step: SPEC §8's bound for a variant whose arithmetic is reordered
/// for a measured gain (the tree sums and the momentum form of the unshifted fused
/// kernels), where a variant that keeps the reference's order is held to 4.
pub const REORDERED_ULPS: f64 = 16.0;

/// Vector width of a fused kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Width {
    /// One node at a time, plain `f64`.
    Scalar,
    /// Four nodes at a time.
    X4,
    /// Eight nodes at a time.
    X8,
}

/// How populations are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stores {
    /// Ordinary stores (the line is read for ownership first).
    Cached,
    /// Non-temporal stores of whole 64-byte lines, bypassing the caches and the read
    /// for ownership: for grids much larger than the last-level cache. The caller issues
    /// [`store_fence`] before another thread reads what was written.
    Streaming,
    /// One buffer, updated in place by alternating steps (the AA pattern, see
    /// [`fused_row_in_place`]): half the memory footprint, so twice the grid fits in a
    /// cache. Through [`fused_row`] it behaves as [`Stores::Cached`].
    InPlace,
}

/// One row of work: the nine source rows already shifted by `−c_q` (pull), the nine
/// destination rows, whose length is the row's `n`, and where to write the row's ρ, uₓ,
/// u_y, if anywhere.
pub struct Row<'a> {
    /// Source row of each population, starting at node `(i₀ − c_qx, j − c_qy)`, at
    /// least `n` long.
    pub src: [&'a [f64]; Q],
    /// Destination row of each population, `n` long.
    pub dst: [&'a mut [f64]; Q],
    /// The row's moments, written if given.
    pub moments: Option<Moments<'a>>,
}

/// Where a kernel writes a row's moments, each slice of the row's length. A step whose
/// moments nothing reads passes none: beyond the caches their stores and the reads of
/// their lines are a quarter of an in-place node's memory traffic.
pub struct Moments<'a> {
    /// Density.
    pub rho: &'a mut [f64],
    /// Velocity x, (Σ f c + F/2)/ρ.
    pub ux: &'a mut [f64],
    /// Velocity y.
    pub uy: &'a mut [f64],
}

/// Calls `$call` with the force and relaxation resolved to the concrete types that the
/// row loop is compiled for (one monomorphised loop per combination).
macro_rules! with_coefficients {
    ($force:expr, $relaxation:expr, |$f:ident, $r:ident| $call:expr) => {
        match ($force, $relaxation) {
            (Force::Uniform { fx, fy }, Relaxation::Uniform(omega)) => {
                let ($f, $r) = (UniformForce(fx, fy), UniformOmega(omega));
                $call
            }
            (Force::Uniform { fx, fy }, Relaxation::ByLabel { labels, omega }) => {
                let ($f, $r) = (UniformForce(fx, fy), LabelOmega { labels, omega });
                $call
            }
            (Force::Field { fx, fy }, Relaxation::Uniform(omega)) => {
                let ($f, $r) = (FieldForce(fx, fy), UniformOmega(omega));
                $call
            }
            (Force::Field { fx, fy }, Relaxation::ByLabel { labels, omega }) => {
                let ($f, $r) = (FieldForce(fx, fy), LabelOmega { labels, omega });
                $call
            }
            (
                Force::Shifted {
                    fx,
                    fy,
                    excess,
                    correction,
                },
                Relaxation::Uniform(omega),
            ) => {
                let ($f, $r) = (
                    ShiftedForce(fx, fy, excess, correction),
                    UniformOmega(omega),
                );
                $call
            }
            (
                Force::Shifted {
                    fx,
                    fy,
                    excess,
                    correction,
                },
                Relaxation::ByLabel { labels, omega },
            ) => {
                let ($f, $r) = (
                    ShiftedForce(fx, fy, excess, correction),
                    LabelOmega { labels, omega },
                );
                $call
            }
        }
    };
}

/// Whether streaming stores are available in this build (on x86-64 at every level).
pub const STREAMING_AVAILABLE: bool = cfg!(target_arch = "x86_64");

/// Runs the fused step on one row at `level`.
///
/// # Panics
/// If the slices are shorter than the destination row, or, for streaming stores, if the
/// destination rows are not 64-byte aligned (the lattice guarantees both).
pub fn fused_row(
    level: Level,
    width: Width,
    stores: Stores,
    row: Row<'_>,
    force: Force<'_>,
    relaxation: Relaxation<'_>,
) {
    with_coefficients!(force, relaxation, |f, r| dispatch(
        level,
        FusedRow {
            width,
            stores,
            row,
            force: f,
            relax: r,
        }
    ));
}

/// Copies `src` into `dst` (equal lengths, `dst` 64-byte aligned) with streaming stores
/// and fences at `level`: the memory-bandwidth yardstick of `lbrmt bench`.
pub fn stream_copy(level: Level, src: &[f64], dst: &mut [f64]) {
    dispatch(level, StreamCopy { src, dst });
    store_fence();
}

struct StreamCopy<'a> {
    src: &'a [f64],
    dst: &'a mut [f64],
}

impl Kernel for StreamCopy<'_> {
    type Output = ();
    #[inline(always)]
    fn run<I: Isa>(self) {
        let StreamCopy { src, dst } = self;
        let n = dst.len();
        let src = &src[..n];
        let main = n - n % 8;
        for k in (0..main).step_by(8) {
            I::X8::load(src, k).store_streaming(dst, k);
        }
        dst[main..].copy_from_slice(&src[main..]);
    }
}

/// Makes this thread's streaming stores visible before others read them.
#[inline]
pub fn store_fence() {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: `sfence` has no preconditions; SSE is part of the x86_64 baseline.
        unsafe { std::arch::x86_64::_mm_sfence() }
    }
}

/// The coefficients are held by value, not by reference: a reference inside a struct
/// carries no no-alias guarantee, so the loop would reload a uniform force or rate after
/// every store instead of keeping it in a register.
struct FusedRow<'a, F, R> {
    width: Width,
    stores: Stores,
    row: Row<'a>,
    force: F,
    relax: R,
}

impl<F: ForceAt, R: OmegaAt> Kernel for FusedRow<'_, F, R> {
    type Output = ();
    #[inline(always)]
    fn run<I: Isa>(self) {
        let FusedRow {
            width,
            stores,
            row,
            force,
            relax,
        } = self;
        by_width::<I, F, R>(width, stores, row, &force, &relax);
    }
}

#[inline(always)]
fn by_width<I: Isa, F: ForceAt, R: OmegaAt>(
    width: Width,
    stores: Stores,
    row: Row<'_>,
    force: &F,
    relax: &R,
) {
    let Row {
        src,
        mut dst,
        moments,
    } = row;
    let n = dst[0].len();
    assert!(
        dst.iter().all(|d| d.len() == n),
        "the destination rows must have one length"
    );
    let src: [&[f64]; Q] = src.map(|s| &s[..n]);
    let mut io = TwoBuffers {
        src: &src,
        dst: &mut dst,
    };
    let out = (n, moments);
    match (width, stores) {
        (Width::Scalar, _) => run_row::<I::X1, I::X1, false, _, _, _>(&mut io, out, force, relax),
        (Width::X4, _) => run_row::<I::X4, I::X1, false, _, _, _>(&mut io, out, force, relax),
        (Width::X8, Stores::Streaming) => {
            run_row::<I::X8, I::X1, true, _, _, _>(&mut io, out, force, relax)
        }
        (Width::X8, _) => run_row::<I::X8, I::X1, false, _, _, _>(&mut io, out, force, relax),
    }
}

/// One row of an in-place (AA) step: the nine arrays of the single buffer, each already
/// positioned for this row, and which array each population is read from and written
/// to. Each node reads and writes the same nine locations, so the update is in place.
pub struct InPlaceRow<'a> {
    /// The buffer's arrays, each starting at the location node 0 of the row reads, all
    /// of the row's length `n`.
    pub arrays: [&'a mut [f64]; Q],
    /// Population q is read from `arrays[read[q]]`.
    pub read: [usize; Q],
    /// Population q is written to `arrays[write[q]]`.
    pub write: [usize; Q],
    /// The row's moments, written if given.
    pub moments: Option<Moments<'a>>,
}

/// Runs the fused step in place on one row (AA pattern), with the same arithmetic as
/// [`fused_row`], so both give the same bits from the same populations.
///
/// Two kinds of step alternate. The streaming step reads population q at `x − c_q`
/// and writes it, collided, at `x + c_q` to the array of q̄; the local step reads and
/// writes at `x`, back to the array of q. The caller positions the arrays and chooses
/// `read` and `write`; every location is read before it is written within a pack.
pub fn fused_row_in_place(
    level: Level,
    width: Width,
    row: InPlaceRow<'_>,
    force: Force<'_>,
    relaxation: Relaxation<'_>,
) {
    with_coefficients!(force, relaxation, |f, r| dispatch(
        level,
        FusedRowInPlace {
            width,
            row,
            force: f,
            relax: r,
        }
    ));
}

/// Coefficients by value, as in [`FusedRow`].
struct FusedRowInPlace<'a, F, R> {
    width: Width,
    row: InPlaceRow<'a>,
    force: F,
    relax: R,
}

impl<F: ForceAt, R: OmegaAt> Kernel for FusedRowInPlace<'_, F, R> {
    type Output = ();
    #[inline(always)]
    fn run<I: Isa>(self) {
        let FusedRowInPlace {
            width,
            row,
            force,
            relax,
        } = self;
        in_place_by_width::<I, F, R>(width, row, &force, &relax);
    }
}

#[inline(always)]
fn in_place_by_width<I: Isa, F: ForceAt, R: OmegaAt>(
    width: Width,
    row: InPlaceRow<'_>,
    force: &F,
    relax: &R,
) {
    let InPlaceRow {
        arrays,
        read,
        write,
        moments,
    } = row;
    let n = arrays[0].len();
    let mut arrays = arrays;
    assert!(
        arrays.iter().all(|a| a.len() == n),
        "the in-place rows must have one length"
    );
    assert!(
        read.iter().chain(&write).all(|&a| a < Q),
        "read and write must name arrays 0..9"
    );
    let out = (n, moments);
    // Both kinds of AA step write q where they read q̄ (write = read ∘ OPP), so with the
    // arrays in the order read names them every load and store reaches a fixed array:
    // nine slices the loop keeps in registers, where a permutation known only at run
    // time has it look each array up in memory at every access.
    if is_permutation(&read) && (0..Q).all(|q| write[q] == read[OPP[q]]) {
        // A loop rather than `from_fn`: a closure is not inlined into the level's
        // `#[target_feature]` function (see `node_pack`).
        let mut by_read: [&mut [f64]; Q] = Default::default();
        for q in 0..Q {
            by_read[q] = std::mem::take(&mut arrays[read[q]]);
        }
        let mut io = ReadOrder(by_read);
        return run_in_place::<I, _, F, R>(width, &mut io, out, force, relax);
    }
    let mut io = InPlace {
        arrays: &mut arrays,
        read,
        write,
    };
    run_in_place::<I, _, F, R>(width, &mut io, out, force, relax);
}

/// The in-place row through `io` in packs of `width`.
#[inline(always)]
fn run_in_place<I: Isa, P: Populations, F: ForceAt, R: OmegaAt>(
    width: Width,
    io: &mut P,
    out: (usize, Option<Moments<'_>>),
    force: &F,
    relax: &R,
) {
    match width {
        Width::Scalar => run_row::<I::X1, I::X1, false, _, _, _>(io, out, force, relax),
        Width::X4 => run_row::<I::X4, I::X1, false, _, _, _>(io, out, force, relax),
        Width::X8 => run_row::<I::X8, I::X1, false, _, _, _>(io, out, force, relax),
    }
}

/// Whether `map` names each of the arrays 0..9 once.
fn is_permutation(map: &[usize; Q]) -> bool {
    let mut seen = [false; Q];
    for &a in map {
        if a >= Q || std::mem::replace(&mut seen[a], true) {
            return false;
        }
    }
    true
}

/// Where a pack's populations come from and go to.
///
/// # Safety
/// Implementations check at construction that every slice holds at least the row's `n`
/// nodes; callers of `load` and `store` guarantee `k + V::WIDTH <= n`.
trait Populations {
    unsafe fn load<V: Lanes>(&self, q: usize, k: usize) -> V;
    unsafe fn store<V: Lanes, const STREAM: bool>(&mut self, q: usize, k: usize, v: V);
}

/// Pull from one buffer, write the other.
struct TwoBuffers<'r, 's, 'd> {
    src: &'r [&'s [f64]; Q],
    dst: &'r mut [&'d mut [f64]; Q],
}

impl Populations for TwoBuffers<'_, '_, '_> {
    #[inline(always)]
    unsafe fn load<V: Lanes>(&self, q: usize, k: usize) -> V {
        // SAFETY: `src[q]` holds n nodes (checked in `by_width`), k + WIDTH <= n.
        unsafe { V::load_unchecked(self.src[q], k) }
    }

    #[inline(always)]
    unsafe fn store<V: Lanes, const STREAM: bool>(&mut self, q: usize, k: usize, v: V) {
        if STREAM {
            v.store_streaming(self.dst[q], k);
        } else {
            // SAFETY: `dst[q]` holds n nodes (checked in `by_width`), k + WIDTH <= n.
            unsafe { v.store_unchecked(self.dst[q], k) }
        }
    }
}

/// Read and write one buffer through a permutation of its arrays.
struct InPlace<'r, 'a> {
    arrays: &'r mut [&'a mut [f64]; Q],
    read: [usize; Q],
    write: [usize; Q],
}

impl Populations for InPlace<'_, '_> {
    #[inline(always)]
    unsafe fn load<V: Lanes>(&self, q: usize, k: usize) -> V {
        // SAFETY: `read[q] < Q` and every array holds n nodes (both checked in
        // `in_place_by_width`), and k + WIDTH <= n.
        unsafe { V::load_unchecked(self.arrays.get_unchecked(*self.read.get_unchecked(q)), k) }
    }

    #[inline(always)]
    unsafe fn store<V: Lanes, const STREAM: bool>(&mut self, q: usize, k: usize, v: V) {
        // SAFETY: as for `load`, with `write[q] < Q`.
        unsafe {
            v.store_unchecked(
                self.arrays.get_unchecked_mut(*self.write.get_unchecked(q)),
                k,
            )
        }
    }
}

/// One buffer's arrays in the order the step reads them: population q is read from
/// `self.0[q]` and written, collided, to `self.0[OPP[q]]` (an AA step whose
/// `write = read ∘ OPP`).
struct ReadOrder<'a>([&'a mut [f64]; Q]);

impl Populations for ReadOrder<'_> {
    #[inline(always)]
    unsafe fn load<V: Lanes>(&self, q: usize, k: usize) -> V {
        // SAFETY: every array holds n nodes (checked in `in_place_by_width`), q < Q at
        // every call, and k + WIDTH <= n.
        unsafe { V::load_unchecked(self.0.get_unchecked(q), k) }
    }

    #[inline(always)]
    unsafe fn store<V: Lanes, const STREAM: bool>(&mut self, q: usize, k: usize, v: V) {
        // SAFETY: as for `load`; OPP[q] < Q.
        unsafe { v.store_unchecked(self.0.get_unchecked_mut(OPP[q]), k) }
    }
}

/// A 64-byte non-temporal store of eight portable lanes, in the build's own
/// instructions (the run-time levels have their own, in `isa`).
#[inline(always)]
pub(crate) fn stream_store(v: wide::f64x8, d: &mut [f64], k: usize) {
    let line: &mut [f64; 8] = (&mut d[k..k + 8]).try_into().expect("a full line");
    assert!(
        (line.as_ptr() as usize).is_multiple_of(64),
        "streaming stores need 64-byte aligned rows"
    );
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_loadu_pd, _mm_stream_pd};
        let lanes = v.to_array();
        for half in 0..4 {
            // SAFETY: `line` is 8 doubles, 64-byte aligned (asserted above), so each
            // 16-byte store at 2·half is in bounds and 16-byte aligned, and `lanes`
            // holds the 2 doubles read; SSE2 is part of the x86-64 baseline.
            unsafe {
                let pair = _mm_loadu_pd(lanes.as_ptr().add(2 * half));
                _mm_stream_pd(line.as_mut_ptr().add(2 * half), pair);
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        line.copy_from_slice(v.as_array());
    }
}

/// The force on a pack of nodes, and the excess density shifting its equilibrium.
trait ForceAt {
    /// Whether [`ForceAt::excess`] can be other than 0 (decided when compiling, so the
    /// other kernels carry no shift).
    const SHIFTED: bool = false;
    /// Panics unless the force covers `n` nodes.
    fn check(&self, n: usize);
    /// # Safety
    /// `k + V::WIDTH <= n` for the `n` given to `check`.
    unsafe fn at<V: Lanes>(&self, k: usize) -> (V, V);
    /// Δρ of the pack (SPEC §9).
    ///
    /// # Safety
    /// As [`ForceAt::at`].
    #[inline(always)]
    unsafe fn excess<V: Lanes>(&self, _k: usize) -> V {
        V::splat(0.0)
    }
    /// The correction's tensor [A_xx, A_xy, A_yy] of the pack
    /// ([`crate::d2q9::equilibrium_correction`]).
    ///
    /// # Safety
    /// As [`ForceAt::at`].
    #[inline(always)]
    unsafe fn correction<V: Lanes>(&self, _k: usize) -> [V; 3] {
        [V::splat(0.0); 3]
    }
}

struct UniformForce(f64, f64);

impl ForceAt for UniformForce {
    fn check(&self, _: usize) {}

    #[inline(always)]
    unsafe fn at<V: Lanes>(&self, _: usize) -> (V, V) {
        (V::splat(self.0), V::splat(self.1))
    }
}

struct FieldForce<'a>(&'a [f64], &'a [f64]);

impl ForceAt for FieldForce<'_> {
    fn check(&self, n: usize) {
        assert!(
            self.0.len() >= n && self.1.len() >= n,
            "the force field must cover the row"
        );
    }

    #[inline(always)]
    unsafe fn at<V: Lanes>(&self, k: usize) -> (V, V) {
        // SAFETY: both slices hold n nodes (`check`) and the caller keeps k + WIDTH <= n.
        unsafe { (V::load_unchecked(self.0, k), V::load_unchecked(self.1, k)) }
    }
}

struct ShiftedForce<'a>(&'a [f64], &'a [f64], &'a [f64], [&'a [f64]; 3]);

impl ForceAt for ShiftedForce<'_> {
    const SHIFTED: bool = true;

    fn check(&self, n: usize) {
        assert!(
            [self.0, self.1, self.2, self.3[0], self.3[1], self.3[2]]
                .iter()
                .all(|s| s.len() >= n),
            "the force, excess density and correction fields must cover the row"
        );
    }

    #[inline(always)]
    unsafe fn at<V: Lanes>(&self, k: usize) -> (V, V) {
        // SAFETY: the slices hold n nodes (`check`) and the caller keeps k + WIDTH <= n.
        unsafe { (V::load_unchecked(self.0, k), V::load_unchecked(self.1, k)) }
    }

    #[inline(always)]
    unsafe fn excess<V: Lanes>(&self, k: usize) -> V {
        // SAFETY: as for `at`.
        unsafe { V::load_unchecked(self.2, k) }
    }

    #[inline(always)]
    unsafe fn correction<V: Lanes>(&self, k: usize) -> [V; 3] {
        // Three loads rather than `map`: a closure is not inlined into the level's
        // `#[target_feature]` function (see `node_pack`), and the call it leaves in the
        // loop runs at the baseline level.
        // SAFETY: as for `at`.
        unsafe {
            [
                V::load_unchecked(self.3[0], k),
                V::load_unchecked(self.3[1], k),
                V::load_unchecked(self.3[2], k),
            ]
        }
    }
}

/// The relaxation rate of a pack of nodes.
trait OmegaAt {
    /// Panics unless the rates cover `n` nodes.
    fn check(&self, n: usize);
    /// # Safety
    /// `k + V::WIDTH <= n` for the `n` given to `check`.
    unsafe fn at<V: Lanes>(&self, k: usize) -> V;
}

struct UniformOmega(f64);

impl OmegaAt for UniformOmega {
    fn check(&self, _: usize) {}

    #[inline(always)]
    unsafe fn at<V: Lanes>(&self, _: usize) -> V {
        V::splat(self.0)
    }
}

struct LabelOmega<'a> {
    labels: &'a [u8],
    omega: &'a [f64],
}

impl OmegaAt for LabelOmega<'_> {
    fn check(&self, n: usize) {
        assert!(self.labels.len() >= n, "the labels must cover the row");
    }

    #[inline(always)]
    unsafe fn at<V: Lanes>(&self, k: usize) -> V {
        // The table look-up stays checked: a label is data, not a length we checked.
        // SAFETY: `labels` holds n nodes (`check`) and the caller keeps k + WIDTH <= n.
        V::from_fn(|l| self.omega[usize::from(unsafe { *self.labels.get_unchecked(k + l) })])
    }
}

/// The row of `n` nodes, writing its moments if given: one loop each way, so that a
/// row without them has no test in its loop.
#[inline(always)]
fn run_row<V: Lanes, S: Lanes, const STREAM: bool, P: Populations, F: ForceAt, R: OmegaAt>(
    io: &mut P,
    (n, moments): (usize, Option<Moments<'_>>),
    force: &F,
    relax: &R,
) {
    force.check(n);
    relax.check(n);
    match moments {
        Some(Moments { rho, ux, uy }) => {
            assert!(
                rho.len() == n && ux.len() == n && uy.len() == n,
                "the moments must have the row's length"
            );
            packs::<V, S, STREAM, true, P, F, R>(io, n, (rho, ux, uy), force, relax)
        }
        None => packs::<V, S, STREAM, false, P, F, R>(io, n, Default::default(), force, relax),
    }
}

/// The row in packs of `V`, the remainder one node at a time in `S` (the same
/// arithmetic: `S` is the level's scalar); the moments into `out` if `MOMENTS`, when
/// each of its slices holds `n` nodes.
#[inline(always)]
fn packs<
    V: Lanes,
    S: Lanes,
    const STREAM: bool,
    const MOMENTS: bool,
    P: Populations,
    F: ForceAt,
    R: OmegaAt,
>(
    io: &mut P,
    n: usize,
    (rho, ux, uy): (&mut [f64], &mut [f64], &mut [f64]),
    force: &F,
    relax: &R,
) {
    let mut k = 0;
    while k + V::WIDTH <= n {
        // SAFETY: every slice holds n nodes (checked by `run_row` and where `io` was
        // built), the moments too if `MOMENTS`, and k + WIDTH <= n.
        unsafe { node_pack::<V, STREAM, MOMENTS, P, F, R>(io, (rho, ux, uy), k, force, relax) };
        k += V::WIDTH;
    }
    while k < n {
        // SAFETY: as above, with a width of 1.
        unsafe { node_pack::<S, false, MOMENTS, P, F, R>(io, (rho, ux, uy), k, force, relax) };
        k += 1;
    }
}

const W0: f64 = crate::d2q9::W_REST;
const W1: f64 = 1.0 / 9.0;
const W2: f64 = 1.0 / 36.0;

/// The fused update of the `V::WIDTH` nodes starting at `k`.
///
/// The reference's order of operations puts a long chain of dependent operations in
/// every node: ρ summed one population after another, the division, then u², the
/// equilibrium bracket and the collision, each waiting for the last. On a core whose
/// out-of-order window holds about one node pack's work, that chain, not the number of
/// operations, sets the speed. So the arithmetic is regrouped around the momentum
/// j = Σ f c + F/2 and 1/ρ (SPEC §8 allows a reordering for a measured gain, held to
/// [`REORDERED_ULPS`]):
///
/// ```text
/// ρ     = (f0 + f2 + f4) + (east + west),   east = f1 + f5 + f8, west = f3 + f6 + f7
/// j     = (east − west, north − south) + F/2,  u = j / ρ
/// f^eq  = w ρ + w (4.5 (c·j)² − 1.5 |j|²) / ρ ± 3 w c·j   (= w ρ (E ± 3 c·u))
/// S     = (b w / ρ) (9 (c·j)(c·F) − 3 j·F) ± 3 b w c·F,   b = 1 − ω/2
/// f̂     = f + ω (f^eq − f) + S
/// ```
///
/// Everything but the one product by 1/ρ per term is computed while the division runs,
/// and the sums are trees. The collision keeps the form f + ω(f^eq − f): regrouped as
/// (1 − ω) f + ω f^eq it would lose up to an ulp more at small τ, where ω ≈ 2 amplifies
/// the rounding of each product. A shifted kernel (a body of its own density) takes
/// [`shifted_node_pack`] instead, in the reference's order.
///
/// # Safety
/// Every slice reached through `io`, `force` and `relax`, and if `MOMENTS` the three
/// outputs, holds at least `k + V::WIDTH` nodes.
#[inline(always)]
unsafe fn node_pack<
    V: Lanes,
    const STREAM: bool,
    const MOMENTS: bool,
    P: Populations,
    F: ForceAt,
    R: OmegaAt,
>(
    io: &mut P,
    (rho_out, ux_out, uy_out): (&mut [f64], &mut [f64], &mut [f64]),
    k: usize,
    force: &F,
    relax: &R,
) {
    // SAFETY (every unsafe block below): the caller guarantees that all slices hold
    // k + WIDTH nodes.
    // Written out rather than built by closures, as are the helpers below: a closure
    // is not inlined into a caller compiled for more instructions (a `#[target_feature]`
    // function), so a kernel dispatched at run time would call it.
    let f: [V; Q] = unsafe {
        [
            io.load::<V>(0, k),
            io.load::<V>(1, k),
            io.load::<V>(2, k),
            io.load::<V>(3, k),
            io.load::<V>(4, k),
            io.load::<V>(5, k),
            io.load::<V>(6, k),
            io.load::<V>(7, k),
            io.load::<V>(8, k),
        ]
    };
    if F::SHIFTED {
        // SAFETY: as above.
        unsafe {
            shifted_node_pack::<V, STREAM, MOMENTS, P, F, R>(
                io,
                (rho_out, ux_out, uy_out),
                k,
                force,
                relax,
                &f,
            )
        };
        return;
    }
    let east = (f[1] + f[5]) + f[8];
    let west = (f[3] + f[6]) + f[7];
    let north = (f[2] + f[5]) + f[6];
    let south = (f[4] + f[7]) + f[8];
    let rho = (f[0] + f[2] + f[4]) + (east + west);
    let (fx, fy) = unsafe { force.at::<V>(k) };
    let half = V::splat(0.5);
    let jx = half.mul_add(fx, east - west);
    let jy = half.mul_add(fy, north - south);
    let inv = V::splat(1.0) / rho;
    if MOMENTS {
        unsafe {
            rho.store_unchecked(rho_out, k);
            (jx * inv).store_unchecked(ux_out, k);
            (jy * inv).store_unchecked(uy_out, k);
        }
    }

    let omega = unsafe { relax.at::<V>(k) };
    let b = V::splat(1.0) - half * omega;
    // −1.5 |j|² and 3 j·F, ready before the division is.
    let j2 = V::splat(-1.5) * jx.mul_add(jx, jy * jy);
    let jf3 = V::splat(3.0) * jx.mul_add(fx, jy * fy);
    let feq0 = V::splat(W0) * j2.mul_add(inv, rho);
    let s0 = (V::splat(W0) * b) * -(jf3 * inv);
    let f0 = relax_to(omega, f[0], feq0, s0);
    unsafe { io.store::<V, STREAM>(0, k, f0) };
    let shared = (inv, jf3, omega);
    let (axes, diagonals) = (
        weight_class(W1, rho, j2, b, inv),
        weight_class(W2, rho, j2, b, inv),
    );
    unsafe {
        pair::<V, STREAM, P>(io, k, &f, shared, axes, (W1, jx, fx, 1, 3));
        pair::<V, STREAM, P>(io, k, &f, shared, axes, (W1, jy, fy, 2, 4));
        pair::<V, STREAM, P>(io, k, &f, shared, diagonals, (W2, jx + jy, fx + fy, 5, 7));
        pair::<V, STREAM, P>(io, k, &f, shared, diagonals, (W2, jy - jx, fy - fx, 6, 8));
    }
}

/// What the pairs of weight `w` share: w ρ, w (−1.5 |j|²), b w and b w / ρ.
#[inline(always)]
fn weight_class<V: Lanes>(w: f64, rho: V, j2: V, b: V, inv: V) -> (V, V, V, V) {
    let w = V::splat(w);
    let wb = w * b;
    (w * rho, w * j2, wb, wb * inv)
}

/// f + ω (f^eq − f) + s.
#[inline(always)]
fn relax_to<V: Lanes>(omega: V, fq: V, feq: V, s: V) -> V {
    omega.mul_add(feq - fq, fq) + s
}

/// The collision of one pair of opposite populations (q, q̄) of [`node_pack`], whose
/// velocities have weight `w`, c·j = `cj` and c·F = `cf`.
///
/// # Safety
/// As [`node_pack`].
#[inline(always)]
unsafe fn pair<V: Lanes, const STREAM: bool, P: Populations>(
    io: &mut P,
    k: usize,
    f: &[V; Q],
    (inv, jf3, omega): (V, V, V),
    (w_rho, w_j2, wb, wb_inv): (V, V, V, V),
    (w, cj, cf, q, qbar): (f64, V, V, usize, usize),
) {
    let even = (V::splat(4.5 * w) * cj)
        .mul_add(cj, w_j2)
        .mul_add(inv, w_rho);
    let odd = V::splat(3.0 * w) * cj;
    let s_even = wb_inv * cj.mul_add(V::splat(9.0) * cf, -jf3);
    let s_odd = V::splat(3.0) * wb * cf;
    // SAFETY: the caller guarantees that all slices hold k + WIDTH nodes.
    unsafe {
        let fq = relax_to(omega, f[q], even + odd, s_even + s_odd);
        io.store::<V, STREAM>(q, k, fq);
        let fqbar = relax_to(omega, f[qbar], even - odd, s_even - s_odd);
        io.store::<V, STREAM>(qbar, k, fqbar);
    }
}

/// The update of [`node_pack`] in a shifted kernel (a body of its own density, SPEC §9),
/// in the reference's order of operations:
///
/// ```text
/// d  = w ρ (E ± 3 c·u) − f + (−Δρ (w − δ_q0) + w e_q)
///      E = 1 − 1.5 u² + 4.5 (c·u)², one FMA; w e_q the correction for A
/// f̂  = f + ω d + S,   S = b w (9 (c·u)(c·F) − 3 u·F) ± 3 b w c·F
/// ```
///
/// (e_q as in [`crate::d2q9::equilibrium_correction`], even in c, so shared by q and q̄.)
///
/// The momentum form of [`node_pack`] is not used here: with it a free rectangle five
/// times as dense as the fluid, at rest, grew from round-off a hundredfold every 10 000
/// steps, where in this order it stays at round-off (docs/method.md, §4, "A body's own
/// density").
///
/// # Safety
/// As [`node_pack`].
#[inline(always)]
unsafe fn shifted_node_pack<
    V: Lanes,
    const STREAM: bool,
    const MOMENTS: bool,
    P: Populations,
    F: ForceAt,
    R: OmegaAt,
>(
    io: &mut P,
    (rho_out, ux_out, uy_out): (&mut [f64], &mut [f64], &mut [f64]),
    k: usize,
    force: &F,
    relax: &R,
    f: &[V; Q],
) {
    // SAFETY (every unsafe block below): the caller guarantees that all slices hold
    // k + WIDTH nodes.
    let rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
    let mx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
    let my = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
    let (fx, fy) = unsafe { force.at::<V>(k) };
    let half = V::splat(0.5);
    let ux = (mx + half * fx) / rho;
    let uy = (my + half * fy) / rho;
    if MOMENTS {
        unsafe {
            rho.store_unchecked(rho_out, k);
            ux.store_unchecked(ux_out, k);
            uy.store_unchecked(uy_out, k);
        }
    }

    let omega = unsafe { relax.at::<V>(k) };
    let one = V::splat(1.0);
    let base = one - V::splat(1.5) * ux.mul_add(ux, uy * uy);
    let b = one - half * omega;
    let uf3 = V::splat(3.0) * ux.mul_add(fx, uy * fy);
    let s0 = (V::splat(W0) * b) * -uf3;
    // The equilibrium's shift −Δρ (w − δ_q0) (SPEC §9) and its correction w e, with e
    // as in `d2q9::equilibrium_correction`, in its order of operations.
    let excess = unsafe { force.excess::<V>(k) };
    let [xx, xy, yy] = unsafe { force.correction::<V>(k) };
    let (c1, c3) = (V::splat(1.5), V::splat(3.0));
    let along = c3 * (xx + yy);
    let cross = V::splat(9.0) * xy;
    let e0 = V::splat(-1.5) * (xx + yy);
    let shift0 = shift_of(excess, W0 - 1.0) + V::splat(W0) * e0;
    let f0 = shifted_relax_to(omega, f[0], V::splat(W0) * rho, base, s0, shift0);
    unsafe { io.store::<V, STREAM>(0, k, f0) };
    let shared = (rho, b, base, uf3, omega, excess);
    let (ex, ey) = (c3 * xx - c1 * yy, c3 * yy - c1 * xx);
    unsafe {
        shifted_pair::<V, STREAM, P>(io, k, f, shared, (W1, ux, fx, 1, 3), ex);
        shifted_pair::<V, STREAM, P>(io, k, f, shared, (W1, uy, fy, 2, 4), ey);
        let (cu, cf) = (ux + uy, fx + fy);
        shifted_pair::<V, STREAM, P>(io, k, f, shared, (W2, cu, cf, 5, 7), along + cross);
        let (cu, cf) = (uy - ux, fy - fx);
        shifted_pair::<V, STREAM, P>(io, k, f, shared, (W2, cu, cf, 6, 8), along - cross);
    }
}

/// −Δρ w, the equilibrium's shift for weight `w` (w − 1 for q = 0).
#[inline(always)]
fn shift_of<V: Lanes>(excess: V, w: f64) -> V {
    -(excess * V::splat(w))
}

/// f − ω (f − (w ρ bracket + shift)) + s, in the reference's form.
#[inline(always)]
fn shifted_relax_to<V: Lanes>(omega: V, fq: V, wr: V, bracket: V, s: V, shift: V) -> V {
    omega.mul_add(wr.mul_add(bracket, -fq) + shift, fq) + s
}

/// The collision of one pair of opposite populations (q, q̄) of [`shifted_node_pack`].
///
/// # Safety
/// As [`node_pack`].
#[inline(always)]
unsafe fn shifted_pair<V: Lanes, const STREAM: bool, P: Populations>(
    io: &mut P,
    k: usize,
    f: &[V; Q],
    (rho, b, base, uf3, omega, excess): (V, V, V, V, V, V),
    (w, cu, cf, q, qbar): (f64, V, V, usize, usize),
    correction: V,
) {
    let (wr, wb) = (V::splat(w) * rho, V::splat(w) * b);
    let shift = shift_of(excess, w) + V::splat(w) * correction;
    let even = base + V::splat(4.5) * cu * cu;
    let odd = V::splat(3.0) * cu;
    let s_even = wb * cu.mul_add(V::splat(9.0) * cf, -uf3);
    let s_odd = V::splat(3.0) * wb * cf;
    // SAFETY: the caller guarantees that all slices hold k + WIDTH nodes.
    unsafe {
        let fq = shifted_relax_to(omega, f[q], wr, even + odd, s_even + s_odd, shift);
        io.store::<V, STREAM>(q, k, fq);
        let fqbar = shifted_relax_to(omega, f[qbar], wr, even - odd, s_even - s_odd, shift);
        io.store::<V, STREAM>(qbar, k, fqbar);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::d2q9::{W, equilibrium_shift};
    use crate::reference::{collide_row, moments_row};
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    /// A row of populations within 1 % of the shifted equilibrium at rest of a density
    /// 1 + Δρ (where a body's populations lie), with Δρ from −0.5 to 9 (bodies from
    /// half to ten times the fluid's density), a force and a rate per node.
    struct ShiftedRow {
        f: Vec<Vec<f64>>,
        fx: Vec<f64>,
        fy: Vec<f64>,
        excess: Vec<f64>,
        correction: [Vec<f64>; 3],
        labels: Vec<u8>,
    }

    fn shifted_row(n: usize, seed: u64) -> ShiftedRow {
        let mut rng: Xoshiro256PlusPlus = SeedableRng::seed_from_u64(seed);
        let excess: Vec<f64> = (0..n).map(|_| rng.random_range(-0.5..9.0)).collect();
        let f = (0..Q)
            .map(|q| {
                (0..n)
                    .map(|k| {
                        let at_rest = W[q] * (1.0 + excess[k]) + equilibrium_shift(q, excess[k]);
                        at_rest * rng.random_range(0.99..1.01)
                    })
                    .collect()
            })
            .collect();
        let mut within = |r: f64| (0..n).map(|_| rng.random_range(-r..r)).collect();
        // A: up to (1.3 − ½) c_s² times a speed of 0.1 and a jump of 9 over 3 nodes.
        let correction = [within(0.1), within(0.1), within(0.1)];
        ShiftedRow {
            f,
            fx: within(1e-4),
            fy: within(1e-4),
            excess,
            correction,
            labels: (0..n).map(|k| (k % 3) as u8).collect(),
        }
    }

    /// The largest distance in ulps of the equilibrium's unshifted part w_q ρ (or of the
    /// values, if larger). The shift cancels most of that part where a body is dense
    /// (f_q ≈ w_q (ρ − Δρ), a tenth of w_q ρ at ten times the fluid's density), so a
    /// rounding of it, in the reference as in the kernels, is an ulp of w_q ρ, not of
    /// f_q: measured per value, the same kernels differ by up to 12 ulps here.
    fn shifted_ulps(a: &[Vec<f64>], b: &[Vec<f64>], rho: &[f64]) -> f64 {
        let mut worst: f64 = 0.0;
        for q in 0..Q {
            for k in 0..rho.len() {
                let scale = (W[q] * rho[k]).max(a[q][k].abs()).max(b[q][k].abs());
                worst = worst.max((a[q][k] - b[q][k]).abs() / crate::agreement::ulp(scale));
            }
        }
        worst
    }

    #[test]
    fn shifted_kernels_agree_with_the_shifted_reference_at_every_level() {
        let omega = [1.0 / 0.8, 1.0 / 0.6, 1.0 / 1.3];
        let mut worst: f64 = 0.0;
        for n in [37, 8, 3] {
            let row = shifted_row(n, n as u64);
            let force = Force::Shifted {
                fx: &row.fx,
                fy: &row.fy,
                excess: &row.excess,
                correction: [&row.correction[0], &row.correction[1], &row.correction[2]],
            };
            for relaxation in [
                Relaxation::Uniform(omega[0]),
                Relaxation::ByLabel {
                    labels: &row.labels,
                    omega: &omega,
                },
            ] {
                let mut reference = row.f.clone();
                let (mut rho, mut ux, mut uy) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                let src: [&[f64]; Q] = std::array::from_fn(|q| row.f[q].as_slice());
                moments_row(src, force, &mut rho, &mut ux, &mut uy);
                let mut it = reference.iter_mut();
                let rows: [&mut [f64]; Q] =
                    std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
                collide_row(rows, &rho, &ux, &uy, force, relaxation);
                for level in Level::supported_levels() {
                    for width in [Width::Scalar, Width::X4, Width::X8] {
                        let mut out = vec![vec![0.0; n]; Q];
                        let mut fields = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
                        {
                            let mut it = out.iter_mut();
                            let dst: [&mut [f64]; Q] =
                                std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
                            let [r, x, y] = &mut fields;
                            let io = Row {
                                src,
                                dst,
                                moments: Some(Moments {
                                    rho: r,
                                    ux: x,
                                    uy: y,
                                }),
                            };
                            fused_row(level, width, Stores::Cached, io, force, relaxation);
                        }
                        let d = shifted_ulps(&out, &reference, &rho);
                        // The shifted kernels keep the reference's order: 4 ulps, and
                        // its ρ.
                        assert!(d <= 4.0, "{level} {width:?} n = {n}: {d} ulps");
                        assert_eq!(fields[0], rho, "{level} {width:?}: ρ");
                        worst = worst.max(d);
                        // In place (the local step: each node's own locations).
                        let mut inplace = row.f.clone();
                        let mut fields = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
                        {
                            let mut it = inplace.iter_mut();
                            let arrays: [&mut [f64]; Q] =
                                std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
                            let [r, x, y] = &mut fields;
                            let io = InPlaceRow {
                                arrays,
                                read: std::array::from_fn(|q| q),
                                write: std::array::from_fn(|q| q),
                                moments: Some(Moments {
                                    rho: r,
                                    ux: x,
                                    uy: y,
                                }),
                            };
                            fused_row_in_place(level, width, io, force, relaxation);
                        }
                        assert_eq!(inplace, out, "{level} {width:?}: in place differs");
                    }
                }
            }
        }
        eprintln!("shifted kernels vs reference: worst {worst} ulps");
    }

    /// `fields` as a row's moments (ρ, uₓ, u_y), if `on`.
    fn moments_into(fields: &mut [Vec<f64>; 3], on: bool) -> Option<Moments<'_>> {
        let [rho, ux, uy] = fields;
        on.then(|| Moments { rho, ux, uy })
    }

    /// A row run without its moments writes the populations of one run with them,
    /// bit for bit, in every kernel: the moments' stores are all that differs.
    #[test]
    fn a_row_without_its_moments_writes_the_same_populations() {
        let omega = [1.0 / 0.8, 1.0 / 0.6, 1.0 / 1.3];
        for n in [37, 8, 3] {
            let row = shifted_row(n, 7 * n as u64);
            let shifted = Force::Shifted {
                fx: &row.fx,
                fy: &row.fy,
                excess: &row.excess,
                correction: [&row.correction[0], &row.correction[1], &row.correction[2]],
            };
            let field = Force::Field {
                fx: &row.fx,
                fy: &row.fy,
            };
            let uniform = Force::Uniform {
                fx: 2e-5,
                fy: -1e-5,
            };
            let by_label = Relaxation::ByLabel {
                labels: &row.labels,
                omega: &omega,
            };
            let src: [&[f64]; Q] = std::array::from_fn(|q| row.f[q].as_slice());
            for (force, relaxation) in [
                (uniform, Relaxation::Uniform(omega[1])),
                (field, by_label),
                (shifted, by_label),
            ] {
                for level in Level::supported_levels() {
                    // (Streaming stores need aligned rows: the agreement suite runs
                    // them through the lattice.)
                    for width in [Width::Scalar, Width::X4, Width::X8] {
                        let two_buffer = |with_moments: bool| {
                            let mut out = vec![vec![0.0; n]; Q];
                            let mut fields = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
                            let mut it = out.iter_mut();
                            let dst: [&mut [f64]; Q] =
                                std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
                            let moments = moments_into(&mut fields, with_moments);
                            let io = Row { src, dst, moments };
                            fused_row(level, width, Stores::Cached, io, force, relaxation);
                            out
                        };
                        let in_place = |with_moments: bool| {
                            let mut arrays = row.f.clone();
                            let mut fields = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
                            let mut it = arrays.iter_mut();
                            let rows: [&mut [f64]; Q] =
                                std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
                            let moments = moments_into(&mut fields, with_moments);
                            let io = InPlaceRow {
                                arrays: rows,
                                read: std::array::from_fn(|q| OPP[q]),
                                write: std::array::from_fn(|q| q),
                                moments,
                            };
                            fused_row_in_place(level, width, io, force, relaxation);
                            arrays
                        };
                        let what = format!("{level} {width:?} n = {n}");
                        assert_eq!(two_buffer(false), two_buffer(true), "{what}");
                        assert_eq!(in_place(false), in_place(true), "{what} in place");
                    }
                }
            }
        }
    }

    #[test]
    fn a_zero_excess_agrees_with_the_unshifted_kernel() {
        let n = 21;
        let row = shifted_row(n, 5);
        let zero = vec![0.0; n];
        let src: [&[f64]; Q] = std::array::from_fn(|q| row.f[q].as_slice());
        let run = |force: Force<'_>| {
            let mut out = vec![vec![0.0; n]; Q];
            let (mut r, mut x, mut y) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let mut it = out.iter_mut();
            let dst: [&mut [f64]; Q] = std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
            let io = Row {
                src,
                dst,
                moments: Some(Moments {
                    rho: &mut r,
                    ux: &mut x,
                    uy: &mut y,
                }),
            };
            fused_row(
                Level::detected(),
                Width::X4,
                Stores::Cached,
                io,
                force,
                Relaxation::Uniform(1.2),
            );
            out
        };
        let shifted = run(Force::Shifted {
            fx: &row.fx,
            fy: &row.fy,
            excess: &zero,
            correction: [&zero, &zero, &zero],
        });
        let plain = run(Force::Field {
            fx: &row.fx,
            fy: &row.fy,
        });
        // The shifted kernel keeps the reference's order, the unshifted one does not
        // (see `shifted_node_pack`): the same values within the reordering's bound.
        let d = shifted
            .iter()
            .zip(&plain)
            .map(|(a, b)| crate::agreement::max_ulps(a, b))
            .fold(0.0, f64::max);
        assert!(d <= REORDERED_ULPS, "{d} ulps");
    }
}
