//! Solid work shared among the run's team: a window's rows, in contiguous chunks the
//! members take as they come. Each member writes only its chunks of the outputs, handed
//! to it as its own slices, so no two members touch the same memory.

use crate::team::{Join, Team};
use std::ops::Range;
use std::sync::Mutex;

/// The window size (nodes) from which a pass's rows are shared with a helper that still
/// has background work ([`Join::Now`]); below it the helper joins once the background
/// is done. The threshold lies between the windows of the two coupled bench cases:
/// `sheet`'s 40 × 50 window was faster not shared, `cavity-disc`'s 100 × 100 shared.
const SHARED_PASS_NODES: usize = 4096;

/// Runs `job(rows, parts)` on every member for each chunk it takes of the `h` rows of a window
/// `w` wide; `parts[o]` is the member's part of output `o` (row-major, `w` per row),
/// starting at row `rows.start`.
pub(crate) fn for_rows<const N: usize>(
    team: &Team,
    w: usize,
    h: usize,
    outs: [&mut [f64]; N],
    job: impl Fn(Range<usize>, [&mut [f64]; N]) + Sync,
) {
    for_rows_with(team, w, h, outs, &mut [] as &mut [u8], |rows, parts, _| {
        job(rows, parts)
    });
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Runs `f` on `n` doubles of this thread's scratch, kept from one chunk of rows to the
/// next (allocating it per chunk cost a pass on two threads more than some chunks'
/// work). Its values are whatever the last user left: `f` must write before it reads.
/// Not reentrant: `f` must not call it again.
pub(crate) fn with_scratch<R>(n: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    SCRATCH.with_borrow_mut(|scratch| {
        if scratch.len() < n {
            scratch.resize(n, 0.0);
        }
        f(&mut scratch[..n])
    })
}

/// A member's parts of a pass's outputs.
type Share<'a, const N: usize, U> = ([&'a mut [f64]; N], &'a mut [U]);

/// [`for_rows`] with one more output of another type, `extra` (`w` per row, or empty:
/// then every member gets an empty part).
///
/// The rows go out in chunks, the leader taking them from the bottom and the helpers
/// from the top until they meet, so a member slowed down (its cache filled by the
/// background fluid rows, or a late start behind a unit of them) takes fewer rows
/// instead of keeping the others waiting; each member's rows stay one block.
pub(crate) fn for_rows_with<const N: usize, U: Send>(
    team: &Team,
    w: usize,
    h: usize,
    outs: [&mut [f64]; N],
    extra: &mut [U],
    job: impl Fn(Range<usize>, [&mut [f64]; N], &mut [U]) + Sync,
) {
    let members = team.members();
    // Two chunks per member, one for a lone member: enough to even the members out,
    // and each chunk's rows stay together (more chunks cost more than they evened out).
    let chunk = if members == 1 {
        h.max(1)
    } else {
        h.div_ceil(2 * members).max(1)
    };
    let ranges: Vec<Range<usize>> = (0..h)
        .step_by(chunk)
        .map(|r| r..(r + chunk).min(h))
        .collect();
    // Each chunk's parts cut off the front of what is left of every output: two
    // allocations a pass, not one per chunk and output.
    let mut rests: [&mut [f64]; N] = outs.map(|out| &mut out[..w * h]);
    let per_row = if extra.is_empty() { 0 } else { w };
    let mut rest = &mut extra[..per_row * h];
    let parts: Vec<Mutex<Option<Share<N, U>>>> = ranges
        .iter()
        .map(|r| {
            let mine: [&mut [f64]; N] = std::array::from_fn(|o| {
                let (mine, after) = std::mem::take(&mut rests[o]).split_at_mut(r.len() * w);
                rests[o] = after;
                mine
            });
            let (extra, after) = std::mem::take(&mut rest).split_at_mut(r.len() * per_row);
            rest = after;
            Mutex::new(Some((mine, extra)))
        })
        .collect();
    // A small window's pass is done about as fast by the leader alone: lines written by
    // the leader's last pass cross to the helper, which then lacks time for the fluid
    // rows left for after the solid step.
    let join = if w * h < SHARED_PASS_NODES {
        Join::AfterBackground
    } else {
        Join::Now
    };
    team.run_from_both_ends(ranges.len(), join, |c| {
        let mine = parts[c].lock().expect("a chunk is taken once").take();
        if let Some((mine, extra)) = mine {
            job(ranges[c].clone(), mine, extra);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_is_written_by_its_member_at_its_place() {
        let team = Team::new(1);
        let (w, h) = (3, 5);
        let mut out = vec![0.0; w * h];
        for_rows(&team, w, h, [&mut out], |rows, [part]| {
            for b in rows.clone() {
                for a in 0..w {
                    part[(b - rows.start) * w + a] = (b * w + a) as f64;
                }
            }
        });
        assert!(out.iter().enumerate().all(|(k, &v)| v == k as f64));
    }
}
