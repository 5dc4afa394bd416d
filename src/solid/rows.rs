//! Solid work shared among the run's team: a window's rows, split into one contiguous
//! share per member. Each member writes only its share of the outputs, handed to it as
//! its own slices, so no two members touch the same memory.

use crate::team::Team;
use std::ops::Range;
use std::sync::Mutex;

/// `0..n` in `members` contiguous shares, as even as they can be.
pub(crate) fn shares(n: usize, members: usize) -> Vec<Range<usize>> {
    let members = members.max(1);
    (0..members)
        .map(|m| (m * n / members)..((m + 1) * n / members))
        .collect()
}

/// Runs `job(rows, parts)` on every member for its share of the `h` rows of a window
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

/// A member's parts of a pass's outputs.
type Share<'a, const N: usize, U> = ([&'a mut [f64]; N], &'a mut [U]);

/// [`for_rows`] with one more output of another type, `extra` (`w` per row, or empty:
/// then every member gets an empty part).
pub(crate) fn for_rows_with<const N: usize, U: Send>(
    team: &Team,
    w: usize,
    h: usize,
    outs: [&mut [f64]; N],
    extra: &mut [U],
    job: impl Fn(Range<usize>, [&mut [f64]; N], &mut [U]) + Sync,
) {
    let ranges = shares(h, team.members());
    let mut split: Vec<Vec<&mut [f64]>> = ranges.iter().map(|_| Vec::with_capacity(N)).collect();
    for out in outs {
        let mut rest = &mut out[..w * h];
        for (m, r) in ranges.iter().enumerate() {
            let (mine, after) = rest.split_at_mut(r.len() * w);
            split[m].push(mine);
            rest = after;
        }
    }
    let per_row = if extra.is_empty() { 0 } else { w };
    let mut rest = &mut extra[..per_row * h];
    let parts: Vec<Mutex<Option<Share<N, U>>>> = split
        .into_iter()
        .zip(&ranges)
        .map(|(v, r)| {
            let (mine, after) = std::mem::take(&mut rest).split_at_mut(r.len() * per_row);
            rest = after;
            Mutex::new(v.try_into().ok().map(|v| (v, mine)))
        })
        .collect();
    team.run(&|m| {
        let mine = parts[m]
            .lock()
            .expect("a member's share is taken once")
            .take();
        if let Some((mine, extra)) = mine {
            job(ranges[m].clone(), mine, extra);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_cover_every_index_once_in_order() {
        for n in [0, 1, 7, 100] {
            for members in 1..5 {
                let s = shares(n, members);
                assert_eq!(s.len(), members);
                assert_eq!(s[0].start, 0);
                assert_eq!(s[members - 1].end, n);
                for pair in s.windows(2) {
                    assert_eq!(pair[0].end, pair[1].start);
                }
            }
        }
    }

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
