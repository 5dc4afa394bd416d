//! The grid cut into tiles of whole rows, and the threads that run them.
//!
//! A tile is a block of whole rows, sized from the row length so that its working set
//! stays within L2. Tiles never depend on the thread count: every row is computed by the
//! same code whichever thread runs it, so results are bit-identical for any number of
//! threads. Each worker takes one fixed, contiguous run of tiles every step, so that it
//! finds its rows in its own L2 from the step before (work stealing would scatter them).

use crate::error::{Error, Result};
use crate::lattice::Shape;
use crate::team::{Dismiss, Team};
use lbrmt_kernels::d2q9::Q;
use std::ops::Range;
use std::sync::Mutex;

/// Bytes of one tile's working set the default height aims at: well inside a 1–2 MiB L2,
/// leaving room for the source rows above and below and for the other buffer.
const TILE_BYTES: usize = 512 * 1024;
/// Bytes touched per node in a step: 9 populations read and written, ρ, u written.
const BYTES_PER_NODE: usize = 2 * Q * 8 + 3 * 8;

/// The default tile height for rows of `nx` nodes: about `TILE_BYTES` per tile, at
/// least 1 row.
pub fn default_tile_height(nx: usize) -> usize {
    (TILE_BYTES / (nx.max(1) * BYTES_PER_NODE)).max(1)
}

/// Rows `0..ny` cut into tiles of `height` rows (the last may be shorter).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tiling {
    height: usize,
    ny: usize,
}

impl Tiling {
    /// Tiles of `height` rows over `ny` rows; `height` is clamped to `1..=ny`.
    pub fn new(height: usize, ny: usize) -> Self {
        Tiling {
            height: height.clamp(1, ny.max(1)),
            ny,
        }
    }

    /// Rows per tile.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The row ranges of the tiles, bottom to top.
    pub fn tiles(&self) -> impl Iterator<Item = Range<usize>> + '_ {
        (0..self.ny)
            .step_by(self.height)
            .map(|j0| j0..(j0 + self.height).min(self.ny))
    }

    /// Number of tiles.
    pub fn count(&self) -> usize {
        self.ny.div_ceil(self.height)
    }
}

/// The thread pool a simulation owns.
#[derive(Debug)]
pub struct Workers {
    pool: rayon::ThreadPool,
    threads: usize,
}

impl Workers {
    /// A pool of `threads` workers, each pinned to its own core if `pin` (and if the
    /// platform reports its cores; otherwise they float).
    pub fn new(threads: usize, pin: bool) -> Result<Self> {
        if threads == 0 {
            return Err(Error::out_of_range("threads", 0, "must be at least 1"));
        }
        let cores = if pin {
            core_affinity::get_core_ids().unwrap_or_default()
        } else {
            Vec::new()
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("lbrmt-worker-{i}"))
            .start_handler(move |i| {
                if let Some(core) = cores.get(i % cores.len().max(1)) {
                    core_affinity::set_for_current(*core);
                }
            })
            .build()
            .map_err(|e| Error::Threads(format!("cannot start {threads} worker threads: {e}")))?;
        Ok(Workers { pool, threads })
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs `f` with a team of all the workers spinning for it (see [`Team`]); `f` runs
    /// on a worker of the pool as the team's leader.
    pub fn with_team<R: Send>(&self, f: impl FnOnce(&Team) -> R + Send) -> R {
        let team = Team::new(self.threads);
        if self.threads == 1 {
            return f(&team);
        }
        let team = &team;
        self.pool.scope(|s| {
            for k in 1..self.threads {
                s.spawn(move |_| team.serve(k));
            }
            let _dismiss = Dismiss(team);
            f(team)
        })
    }
}

/// What one tile writes: its rows of the nine population arrays (of the destination
/// buffer, or of the single buffer of an in-place step) and of ρ, u. Each slice starts
/// at the first halo node of row `rows.start` (shifted by the array's row shift) and
/// spans whole padded rows.
pub(crate) struct TileRows<'a> {
    pub rows: Range<usize>,
    pub arrays: [&'a mut [f64]; Q],
    pub rho: &'a mut [f64],
    pub ux: &'a mut [f64],
    pub uy: &'a mut [f64],
}

impl TileRows<'_> {
    /// Start, within this tile's slices, of the padded row `j` (its first halo node).
    pub fn padded_row_start(&self, shape: Shape, j: usize) -> usize {
        (j - self.rows.start) * shape.stride
    }
}

/// What is left of `array` (a whole lattice array) from the first halo node of row
/// `row_shift` (−1, 0 or 1: the in-place streaming step reaches one row up or down, the
/// halo row included): tiles' slices are cut from its front in order.
fn from_row(array: &mut [f64], shape: Shape, row_shift: isize) -> &mut [f64] {
    let start = shape.idx(-(crate::lattice::HALO as isize), row_shift);
    &mut array[start..]
}

/// The grid rows `0..ny` of a field (whole-lattice layout), each from its first halo
/// node, `shape.stride` long: laid out as a one-row tile's fields.
pub(crate) fn field_rows(field: &mut [f64], shape: Shape) -> Vec<&mut [f64]> {
    let mut rest = from_row(field, shape, 0);
    (0..shape.ny)
        .map(|_| cut(&mut rest, shape.stride))
        .collect()
}

/// The first `len` values of `rest`, which keeps the others.
fn cut<'a>(rest: &mut &'a mut [f64], len: usize) -> &'a mut [f64] {
    let (front, back) = std::mem::take(rest).split_at_mut(len);
    *rest = back;
    front
}

/// The per-tile slices of the nine population arrays, array `a` shifted by
/// `row_shifts[a]` rows, and of the fields.
pub(crate) fn tile_rows<'a>(
    arrays: [&'a mut [f64]; Q],
    row_shifts: [isize; Q],
    (rho, ux, uy): (&'a mut [f64], &'a mut [f64], &'a mut [f64]),
    shape: Shape,
    tiling: &Tiling,
) -> Vec<TileRows<'a>> {
    let mut shifts = row_shifts.into_iter();
    let mut arrays: [&mut [f64]; Q] = arrays.map(|a| {
        let shift = shifts.next().expect("one shift per array");
        from_row(a, shape, shift)
    });
    let mut fields = [rho, ux, uy].map(|f| from_row(f, shape, 0));
    let mut out = Vec::with_capacity(tiling.count());
    for rows in tiling.tiles() {
        let len = rows.len() * shape.stride;
        let [rho, ux, uy] = fields.each_mut().map(|f| cut(f, len));
        out.push(TileRows {
            rows,
            arrays: arrays.each_mut().map(|a| cut(a, len)),
            rho,
            ux,
            uy,
        });
    }
    out
}

/// Runs `work` on every tile, the team's members each taking a contiguous run of tiles
/// with balanced row counts.
pub(crate) fn for_each_tile(
    tiles: Vec<TileRows<'_>>,
    ny: usize,
    team: &Team,
    work: impl Fn(TileRows<'_>) + Sync,
) {
    let threads = team.members().min(tiles.len()).max(1);
    let groups: Vec<Mutex<Vec<TileRows<'_>>>> = (0..team.members())
        .map(|_| Mutex::new(Vec::new()))
        .collect();
    for tile in tiles {
        let g = (tile.rows.start * threads) / ny.max(1);
        groups[g].lock().expect("not shared yet").push(tile);
    }
    team.run(&|k| {
        let mine = std::mem::take(&mut *groups[k].lock().expect("a worker panicked"));
        for tile in mine {
            work(tile);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_every_row_once() {
        for (height, ny) in [(1, 5), (3, 10), (4, 4), (7, 3), (0, 6)] {
            let t = Tiling::new(height, ny);
            let rows: Vec<usize> = t.tiles().flatten().collect();
            assert_eq!(
                rows,
                (0..ny).collect::<Vec<_>>(),
                "height {height}, ny {ny}"
            );
            assert_eq!(t.tiles().count(), t.count());
        }
    }

    #[test]
    fn default_height_follows_the_row_length_only() {
        assert!(default_tile_height(300) > default_tile_height(4096));
        assert_eq!(default_tile_height(1 << 20), 1);
        let rows = default_tile_height(300);
        assert!(rows * 300 * BYTES_PER_NODE <= TILE_BYTES);
    }

    #[test]
    fn zero_threads_are_refused() {
        let err = Workers::new(0, false).unwrap_err().to_string();
        assert!(err.contains("threads = 0"), "{err}");
    }
}
