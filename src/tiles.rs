//! The grid cut into tiles of whole rows, and the threads that run them.
//!
//! A tile is a block of whole rows, sized from the row length so that its working set
//! stays within L2. Tiles never depend on the thread count: every row is computed by the
//! same code whichever thread runs it, so results are bit-identical for any number of
//! threads. Each worker takes one fixed, contiguous run of tiles every step, so that it
//! finds its rows in its own L2 from the step before (work stealing would scatter them).

use crate::error::{Error, Result};
use crate::lattice::{InPlaceView, Shape, StepView};
use crate::team::{Dismiss, Team};
use lbrmt_kernels::d2q9::Q;
use std::ops::Range;
use std::sync::Mutex;

/// Bytes of one tile's working set the default height aims at: well inside a 1–2 MiB L2,
/// leaving room for the source rows above and below and for the other buffer.
const TILE_BYTES: usize = 512 * 1024;
/// Bytes touched per node in a step: 9 populations read and written, ρ, u written.
const BYTES_PER_NODE: usize = 2 * Q * 8 + 3 * 8;

/// The default tile height for rows of `nx` nodes: about [`TILE_BYTES`] per tile, at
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
    pinned: bool,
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
        let pinned = !cores.is_empty();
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
        Ok(Workers {
            pool,
            threads,
            pinned,
        })
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Whether the workers are pinned to cores.
    pub fn pinned(&self) -> bool {
        self.pinned
    }

    /// Copies `src` into `dst` with streaming stores, each worker taking one contiguous
    /// part (the roofline of `lbrmt bench`). `dst` must be 64-byte aligned.
    pub fn copy_streaming(&self, src: &[f64], dst: &mut [f64]) {
        let part = dst.len().div_ceil(self.threads).next_multiple_of(8).max(8);
        let parts: Vec<Mutex<(&[f64], &mut [f64])>> = src
            .chunks(part)
            .zip(dst.chunks_mut(part))
            .map(Mutex::new)
            .collect();
        self.with_team(|team| {
            team.run(&|k| {
                if let Some(p) = parts.get(k) {
                    let (s, d) = &mut *p.lock().expect("a worker panicked");
                    lbrmt_kernels::fused::stream_copy(s, d);
                }
            })
        });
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

/// What every tile reads: the source buffer and the per-node coefficients.
pub(crate) struct Shared<'a> {
    pub shape: Shape,
    pub src: [&'a [f64]; Q],
    pub fx: &'a [f64],
    pub fy: &'a [f64],
    pub labels: &'a [u8],
}

/// What one tile writes: its rows of the destination buffer and of ρ, u. Each slice
/// starts at the first halo node of row `rows.start` and spans whole padded rows.
pub(crate) struct TileRows<'a> {
    pub rows: Range<usize>,
    pub dst: [&'a mut [f64]; Q],
    pub rho: &'a mut [f64],
    pub ux: &'a mut [f64],
    pub uy: &'a mut [f64],
}

impl TileRows<'_> {
    /// Range of the interior nodes of row `j` within this tile's slices.
    pub fn local_row(&self, shape: Shape, j: usize) -> Range<usize> {
        let start = (j - self.rows.start) * shape.stride + crate::lattice::HALO;
        start..start + shape.nx
    }
}

/// Cuts `array` (a whole lattice array) into one slice per tile, each tile's slice
/// shifted by `row_shift` rows (−1, 0 or 1: the in-place streaming step reaches one row
/// up or down, the halo row included).
fn split_by_tiles<'a>(
    array: &'a mut [f64],
    shape: Shape,
    tiling: &Tiling,
    row_shift: isize,
) -> Vec<&'a mut [f64]> {
    let start = shape.idx(-(crate::lattice::HALO as isize), row_shift);
    let (_, mut rest) = array.split_at_mut(start);
    let mut out = Vec::with_capacity(tiling.count());
    for rows in tiling.tiles() {
        let (tile, tail) = std::mem::take(&mut rest).split_at_mut(rows.len() * shape.stride);
        out.push(tile);
        rest = tail;
    }
    out
}

/// Runs `work` on every tile of `view`, the team's members each taking a contiguous run
/// of tiles.
pub(crate) fn for_each_tile(
    view: StepView<'_>,
    tiling: &Tiling,
    team: &Team,
    work: impl Fn(&Shared<'_>, TileRows<'_>) + Sync,
) {
    let shape = view.shape;
    let shared = Shared {
        shape,
        src: view.src,
        fx: view.fx,
        fy: view.fy,
        labels: view.labels,
    };
    let mut dst: Vec<std::vec::IntoIter<&mut [f64]>> = view
        .dst
        .into_iter()
        .map(|a| split_by_tiles(a, shape, tiling, 0).into_iter())
        .collect();
    let (mut rho, mut ux, mut uy) = split_fields(view.rho, view.ux, view.uy, shape, tiling);
    let tiles: Vec<TileRows<'_>> = tiling
        .tiles()
        .map(|rows| TileRows {
            rows,
            dst: std::array::from_fn(|q| dst[q].next().expect("one slice per tile")),
            rho: rho.next().expect("one slice per tile"),
            ux: ux.next().expect("one slice per tile"),
            uy: uy.next().expect("one slice per tile"),
        })
        .collect();

    run_groups(
        tiles,
        |t| t.rows.start,
        shape.ny,
        team,
        |tile| work(&shared, tile),
    );
}

type FieldTiles<'a> = std::vec::IntoIter<&'a mut [f64]>;

fn split_fields<'a>(
    rho: &'a mut [f64],
    ux: &'a mut [f64],
    uy: &'a mut [f64],
    shape: Shape,
    tiling: &Tiling,
) -> (FieldTiles<'a>, FieldTiles<'a>, FieldTiles<'a>) {
    (
        split_by_tiles(rho, shape, tiling, 0).into_iter(),
        split_by_tiles(ux, shape, tiling, 0).into_iter(),
        split_by_tiles(uy, shape, tiling, 0).into_iter(),
    )
}

/// Hands each team member a contiguous run of `tiles` with balanced row counts.
fn run_groups<T: Send>(
    tiles: Vec<T>,
    first_row: impl Fn(&T) -> usize,
    ny: usize,
    team: &Team,
    work: impl Fn(T) + Sync,
) {
    let threads = team.members().min(tiles.len()).max(1);
    let groups: Vec<Mutex<Vec<T>>> = (0..team.members())
        .map(|_| Mutex::new(Vec::new()))
        .collect();
    for tile in tiles {
        let g = (first_row(&tile) * threads) / ny.max(1);
        groups[g].lock().expect("not shared yet").push(tile);
    }
    team.run(&|k| {
        let mine = std::mem::take(&mut *groups[k].lock().expect("a worker panicked"));
        for tile in mine {
            work(tile);
        }
    });
}

/// What one tile of an in-place step writes: array `a`'s slice starts at the first halo
/// node of row `rows.start + row_shifts[a]` and spans whole padded rows.
pub(crate) struct InPlaceTile<'a> {
    pub rows: Range<usize>,
    pub arrays: [&'a mut [f64]; Q],
    pub rho: &'a mut [f64],
    pub ux: &'a mut [f64],
    pub uy: &'a mut [f64],
}

/// What every tile of an in-place step reads.
pub(crate) struct InPlaceShared<'a> {
    pub shape: Shape,
    pub fx: &'a [f64],
    pub fy: &'a [f64],
    pub labels: &'a [u8],
}

/// Runs `work` on every tile of an in-place step; array `a` is split with the row shift
/// `row_shifts[a]` (the rows its populations are read from and written to).
pub(crate) fn for_each_tile_in_place(
    view: InPlaceView<'_>,
    row_shifts: [isize; Q],
    tiling: &Tiling,
    team: &Team,
    work: impl Fn(&InPlaceShared<'_>, InPlaceTile<'_>) + Sync,
) {
    let shape = view.shape;
    let shared = InPlaceShared {
        shape,
        fx: view.fx,
        fy: view.fy,
        labels: view.labels,
    };
    let mut arrays: Vec<std::vec::IntoIter<&mut [f64]>> = view
        .arrays
        .into_iter()
        .zip(row_shifts)
        .map(|(a, shift)| split_by_tiles(a, shape, tiling, shift).into_iter())
        .collect();
    let (mut rho, mut ux, mut uy) = split_fields(view.rho, view.ux, view.uy, shape, tiling);
    let tiles: Vec<InPlaceTile<'_>> = tiling
        .tiles()
        .map(|rows| InPlaceTile {
            rows,
            arrays: std::array::from_fn(|a| arrays[a].next().expect("one slice per tile")),
            rho: rho.next().expect("one slice per tile"),
            ux: ux.next().expect("one slice per tile"),
            uy: uy.next().expect("one slice per tile"),
        })
        .collect();
    run_groups(
        tiles,
        |t| t.rows.start,
        shape.ny,
        team,
        |tile| work(&shared, tile),
    );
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
