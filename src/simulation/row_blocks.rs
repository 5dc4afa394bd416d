//! Grid passes of the many-body step shared among the team by blocks of whole grid
//! rows: each member writes only the rows of the blocks it takes, and within a block
//! the pass goes in the order it would on one thread. So a pass whose writes to a node
//! come from a fixed sequence of sources (the bodies in order, say) gives the same bits
//! on any number of threads.

use crate::team::Team;
use std::ops::Range;

/// Runs `job(block, parts)` for blocks of whole rows of `rows` (grid rows of `stride`
/// nodes, halo rows included) of the grid arrays `arrays`, on the team's members:
/// `block` is the block's range of grid indices and `parts[o]` is array `o` over it
/// (`parts[o][0]` is node `block.start`). Two blocks a member, as the solid's row passes
/// take, to even out the members' speeds; one block on one thread.
///
/// # Panics
/// If `rows` reaches beyond an array (a caller's bug, not data).
pub(super) fn for_row_blocks<const N: usize>(
    team: &Team,
    stride: usize,
    rows: Range<usize>,
    arrays: [&mut [f64]; N],
    job: impl Fn(Range<usize>, &mut [&mut [f64]; N]) + Sync,
) {
    if rows.is_empty() {
        return;
    }
    let blocks = if team.members() == 1 {
        1
    } else {
        2 * team.members()
    };
    let rows_per_block = rows.len().div_ceil(blocks);
    let mut rests: [&mut [f64]; N] = arrays.map(|a| &mut a[rows.start * stride..rows.end * stride]);
    let mut parts = Vec::with_capacity(blocks);
    let mut first = rows.start;
    while first < rows.end {
        let end = (first + rows_per_block).min(rows.end);
        let n = (end - first) * stride;
        let block: [&mut [f64]; N] = std::array::from_fn(|o| {
            let (part, rest) = std::mem::take(&mut rests[o]).split_at_mut(n);
            rests[o] = rest;
            part
        });
        parts.push((first * stride..end * stride, block));
        first = end;
    }
    team.map_each(parts, |(block, mut parts)| job(block, &mut parts));
}

/// The part `(from, to)` of the run of `len` grid nodes from `g` that lies in `block`,
/// if any.
pub(crate) fn within(block: &Range<usize>, g: usize, len: usize) -> Option<(usize, usize)> {
    let (from, to) = (g.max(block.start), (g + len).min(block.end));
    (from < to).then_some((from, to))
}

/// The grid rows (of `stride` nodes) that the grid index ranges `ranges` touch, widened
/// by `reach` rows either way and kept within `0..total` rows.
pub(super) fn rows_touched(
    ranges: impl Iterator<Item = Range<usize>>,
    stride: usize,
    reach: usize,
    total: usize,
) -> Range<usize> {
    let (mut lo, mut hi) = (usize::MAX, 0);
    for r in ranges.filter(|r| !r.is_empty()) {
        lo = lo.min(r.start / stride);
        hi = hi.max((r.end - 1) / stride + 1);
    }
    if lo >= hi {
        return 0..0;
    }
    lo.saturating_sub(reach)..(hi + reach).min(total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tiles::Workers;

    /// Every node of the rows is handed to exactly one block, as the slice of its own
    /// index, on one thread and on three.
    #[test]
    fn every_node_of_the_rows_goes_to_one_block_at_its_own_index() {
        let (stride, total) = (7, 23);
        for threads in [1, 3] {
            for rows in [0..0, 0..total, 3..4, 5..19] {
                let mut a = vec![0.0; stride * total];
                let mut b = vec![0.0; stride * total];
                let workers = Workers::new(threads, false).unwrap();
                workers.with_team(|team| {
                    for_row_blocks(
                        team,
                        stride,
                        rows.clone(),
                        [&mut a, &mut b],
                        |block, parts| {
                            assert_eq!(block.start % stride, 0);
                            for (k, g) in block.enumerate() {
                                parts[0][k] += g as f64;
                                parts[1][k] += 1.0;
                            }
                        },
                    )
                });
                for g in 0..stride * total {
                    let inside = rows.contains(&(g / stride));
                    assert_eq!(
                        a[g],
                        if inside { g as f64 } else { 0.0 },
                        "{rows:?} node {g}"
                    );
                    assert_eq!(b[g], if inside { 1.0 } else { 0.0 }, "{rows:?} node {g}");
                }
            }
        }
    }

    #[test]
    fn the_rows_touched_cover_every_range_and_their_reach() {
        let ranges = [10..12, 40..41, 30..30];
        assert_eq!(rows_touched(ranges.iter().cloned(), 10, 0, 100), 1..5);
        assert_eq!(rows_touched(ranges.iter().cloned(), 10, 1, 100), 0..6);
        assert_eq!(rows_touched(ranges.iter().cloned(), 10, 2, 5), 0..5);
        assert_eq!(rows_touched(std::iter::once(5..5), 10, 1, 100), 0..0);
    }
}
