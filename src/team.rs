//! A team of spinning workers for the duration of a run.
//!
//! A step of a cache-resident grid takes tens of microseconds; waking a sleeping thread
//! through the kernel costs about as much on a VM. So for a run of many
//! steps the pool's workers each enter a loop that spins on an epoch counter, and the
//! leader hands them one job per phase: the synchronisation then costs a few cache-line
//! transfers instead of system calls.
//!
//! A team can also be given background work ([`Team::with_background`]): small units
//! that the helpers take while they would otherwise wait for the leader's next job.
//! The coupled step gives it the fluid rows away from every body, whose LB update does
//! not depend on the solid step, so that the solid's serial parts no longer leave a
//! core idle. The solid's passes are open jobs (`Team::run_open`): a helper inside a
//! unit of background work when one starts joins it late or not at all, and the leader
//! does not wait for it.
//!
//! The file is long for one reason: its tests, a third of it, exercise every way a
//! member can join, miss or leave a job.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// Spins before yielding the core, in case there are more threads than cores: about
/// 0.1 ms at ~140 cycles per `pause`, far longer than the waits between two phases.
const SPINS_BEFORE_YIELD: u32 = 1 << 11;

type Job = dyn Fn(usize) + Sync;

/// A unit of background work: does one and returns `true`, or returns `false` if there
/// is none left.
type Background = dyn Fn() -> bool + Sync;

/// The shared state of a team: the current job, its epoch, and who has finished it.
pub struct Team {
    members: usize,
    epoch: AtomicU64,
    done: AtomicUsize,
    quit: AtomicBool,
    /// The current job and the epoch that posted it: a helper that has missed open jobs
    /// (it was busy with background work) must not take a later one for them.
    job: Mutex<Option<(u64, &'static Job)>>,
    /// The current open job ([`Team::run_open`]), which helpers join only if they come
    /// before the leader has finished it alone.
    open: Mutex<OpenJob>,
    /// Helpers that have left the current open job.
    left_open: AtomicUsize,
    /// The epoch of the latest open job that yields to the background work.
    yielding_epoch: AtomicU64,
    background: Mutex<Option<&'static Background>>,
    /// Bumped whenever background work is set: a member that found the last one
    /// exhausted tries again only after it changes.
    background_generation: AtomicU64,
    /// Members inside a unit of background work.
    in_background: AtomicUsize,
    /// A helper's panic, re-raised by the leader so that it is not lost (or a hang).
    panic: Mutex<Option<Box<dyn std::any::Any + Send>>>,
}

/// When a helper with background work left joins an open job ([`Team::run_open`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Join {
    /// After the unit of background work it is in.
    Now,
    /// Once no background work is left: for a job that the leader does about as fast
    /// alone, so that the helper's part of it is better spent on the background.
    AfterBackground,
}

/// The slot of an open job: the job while the leader has not closed it, which epoch
/// posted it, and how many helpers joined it.
#[derive(Default)]
struct OpenJob {
    job: Option<&'static Job>,
    epoch: u64,
    joined: usize,
}

fn wait_until(mut ready: impl FnMut() -> bool) {
    let mut spins = 0u32;
    while !ready() {
        if spins < SPINS_BEFORE_YIELD {
            std::hint::spin_loop();
            spins += 1;
        } else {
            std::thread::yield_now();
        }
    }
}

impl Team {
    /// A team of `members` (the leader is member 0).
    pub(crate) fn new(members: usize) -> Self {
        Team {
            members: members.max(1),
            epoch: AtomicU64::new(0),
            done: AtomicUsize::new(0),
            quit: AtomicBool::new(false),
            job: Mutex::new(None),
            open: Mutex::new(OpenJob::default()),
            left_open: AtomicUsize::new(0),
            yielding_epoch: AtomicU64::new(0),
            background: Mutex::new(None),
            background_generation: AtomicU64::new(0),
            in_background: AtomicUsize::new(0),
            panic: Mutex::new(None),
        }
    }

    /// Members, the leader included.
    pub fn members(&self) -> usize {
        self.members
    }

    /// Runs `job(k)` on every member `k` (the caller, the leader, runs `job(0)`) and
    /// returns when all have finished.
    pub fn run<'a>(&self, job: &'a (dyn Fn(usize) + Sync + 'a)) {
        if self.members == 1 {
            job(0);
            return;
        }
        // SAFETY: the reference is only read by members between the epoch store below
        // and their increment of `done`; the guard below waits until `done` counts every
        // helper and then clears the slot, on return and on unwinding from `job(0)`
        // alike, so no member can reach `job` after its real lifetime ends.
        let erased: &'static Job =
            unsafe { std::mem::transmute::<&'a (dyn Fn(usize) + Sync + 'a), &'static Job>(job) };
        struct Finish<'t>(&'t Team);
        impl Drop for Finish<'_> {
            fn drop(&mut self) {
                let team = self.0;
                wait_clock::timed(wait_clock::Role::Leader, || {
                    wait_until(|| team.done.load(Ordering::Acquire) == team.members - 1)
                });
                // A poisoned lock still guards the slot: its data is whole.
                *team.job.lock().unwrap_or_else(|e| e.into_inner()) = None;
            }
        }
        self.done.store(0, Ordering::Relaxed);
        // Only the leader moves the epoch.
        let epoch = self.epoch.load(Ordering::Relaxed) + 1;
        *self.job.lock().expect("a team member panicked") = Some((epoch, erased));
        self.epoch.store(epoch, Ordering::Release);
        {
            let _finish = Finish(self);
            job(0);
        }
        if let Some(payload) = self.panic.lock().expect("panics are stored whole").take() {
            std::panic::resume_unwind(payload);
        }
    }

    /// `work(i)` for every i in 0..n, the members taking the next i left, the results in
    /// the order of i: for the part of a pass that reads shared data and writes only its
    /// own result, which the caller then applies in order, so that the bits do not
    /// depend on the threads. On one member, or for n ≤ 1, the caller does it all.
    pub(crate) fn map<T: Send>(&self, n: usize, work: impl Fn(usize) -> T + Sync) -> Vec<T> {
        self.map_each((0..n).collect(), work)
    }

    /// [`Team::map`] over `items`, each handed to `work` by value (a body's `&mut`, a
    /// block's rows of the grid), the results in the items' order.
    pub(crate) fn map_each<I: Send, T: Send>(
        &self,
        items: Vec<I>,
        work: impl Fn(I) -> T + Sync,
    ) -> Vec<T> {
        if self.members == 1 || items.len() <= 1 {
            return items.into_iter().map(work).collect();
        }
        let cells: Vec<Mutex<(Option<I>, Option<T>)>> = items
            .into_iter()
            .map(|i| Mutex::new((Some(i), None)))
            .collect();
        let next = AtomicUsize::new(0);
        self.run(&|_| {
            while let Some(cell) = cells.get(next.fetch_add(1, Ordering::Relaxed)) {
                // Each cell is taken by one member only; a poisoned lock still holds it
                // whole.
                let mut cell = cell.lock().unwrap_or_else(|e| e.into_inner());
                if let Some(item) = cell.0.take() {
                    cell.1 = Some(work(item));
                }
            }
        });
        cells
            .into_iter()
            .map(|cell| {
                // `run` returns once every member has left the loop, which each leaves
                // only when no cell is left: every cell has its result.
                cell.into_inner()
                    .unwrap_or_else(|e| e.into_inner())
                    .1
                    .expect("every result is in when the team's job ends")
            })
            .collect()
    }

    /// The loop of helper `k` (1 ≤ k < members): run each new job until told to quit.
    pub(crate) fn serve(&self, k: usize) {
        let mut seen = 0;
        loop {
            wait_clock::timed(wait_clock::Role::Helper, || {
                // A job that yields to the background is joined only once the
                // background work is done: until then the leader does it alone.
                self.wait_doing_background(|exhausted| {
                    let epoch = self.epoch.load(Ordering::Acquire);
                    let yields = epoch == self.yielding_epoch.load(Ordering::Acquire);
                    (epoch != seen && (exhausted || !yields)) || self.quit.load(Ordering::Acquire)
                })
            });
            if self.quit.load(Ordering::Acquire) {
                return;
            }
            seen = self.epoch.load(Ordering::Acquire);
            if let Some(job) = self.join_open(seen) {
                if let Err(payload) =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(k)))
                {
                    *self.panic.lock().expect("panics are stored whole") = Some(payload);
                }
                self.left_open.fetch_add(1, Ordering::Release);
                continue;
            }
            let job = *self.job.lock().expect("the team leader panicked");
            let Some((epoch, job)) = job else { continue };
            if epoch != seen {
                continue;
            }
            // A panic must still count as done, or the leader would wait forever.
            if let Err(payload) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(k)))
            {
                *self.panic.lock().expect("panics are stored whole") = Some(payload);
            }
            self.done.fetch_add(1, Ordering::Release);
        }
    }

    /// The open job posted at `epoch`, joined, if the leader has not closed it yet.
    fn join_open(&self, epoch: u64) -> Option<&'static Job> {
        let mut open = self.open.lock().expect("the team leader panicked");
        if open.epoch != epoch {
            return None;
        }
        let job = open.job?;
        open.joined += 1;
        Some(job)
    }

    /// Runs `job(m)` on the leader (m = 0) and on each helper m that comes for it before
    /// the leader has returned from its own call; so `job` must be able to do all the
    /// work alone. A helper busy with a unit of background work then goes on with the
    /// background instead of keeping the leader waiting for it (on `sheet`, a pass of
    /// the solid step is about as long as ten such units); with
    /// [`Join::AfterBackground`] it joins only once the background work is all taken.
    pub(crate) fn run_open<'a>(&self, join: Join, job: &'a (dyn Fn(usize) + Sync + 'a)) {
        if self.members == 1 {
            job(0);
            return;
        }
        // SAFETY: helpers take the reference only under the slot's lock while it is set,
        // counting themselves in `joined`, and count themselves out in `left_open` after
        // their last use of it; the guard below clears the slot under the lock and waits
        // until `left_open` reaches `joined`, on return and on unwinding from `job(0)`
        // alike, so no member can reach `job` after its real lifetime ends.
        let erased: &'static Job =
            unsafe { std::mem::transmute::<&'a (dyn Fn(usize) + Sync + 'a), &'static Job>(job) };
        {
            let mut open = self.open.lock().expect("a team member panicked");
            self.left_open.store(0, Ordering::Relaxed);
            let epoch = self.epoch.load(Ordering::Relaxed) + 1;
            *open = OpenJob {
                job: Some(erased),
                epoch,
                joined: 0,
            };
            if join == Join::AfterBackground {
                self.yielding_epoch.store(epoch, Ordering::Release);
            }
            self.epoch.store(epoch, Ordering::Release);
        }
        struct Close<'t>(&'t Team);
        impl Drop for Close<'_> {
            fn drop(&mut self) {
                let team = self.0;
                // A poisoned lock still guards the slot: its data is whole.
                let joined = {
                    let mut open = team.open.lock().unwrap_or_else(|e| e.into_inner());
                    open.job = None;
                    open.joined
                };
                wait_clock::timed(wait_clock::Role::Leader, || {
                    wait_until(|| team.left_open.load(Ordering::Acquire) == joined)
                });
            }
        }
        {
            let _close = Close(self);
            job(0);
        }
        if let Some(payload) = self.panic.lock().expect("panics are stored whole").take() {
            std::panic::resume_unwind(payload);
        }
    }

    /// Runs `work(k)` once for every `k` in `0..n`, the leader taking them from 0 up and
    /// the helpers from `n − 1` down until they meet: the split adapts to who is free
    /// first, and each member's items stay one block (near those it had the last time).
    /// A helper that comes after the leader has taken the last item is not waited for
    /// ([`Team::run_open`]).
    pub(crate) fn run_from_both_ends(&self, n: usize, join: Join, work: impl Fn(usize) + Sync) {
        let ends = Mutex::new(0..n);
        self.run_open(join, &|m| {
            loop {
                let k = {
                    let mut ends = ends.lock().expect("items are taken whole");
                    if m == 0 {
                        ends.next()
                    } else {
                        ends.next_back()
                    }
                };
                let Some(k) = k else { break };
                work(k);
            }
        });
    }

    /// Waits until `ready`, taking units of background work meanwhile.
    fn wait_doing_background(&self, mut ready: impl FnMut(bool) -> bool) {
        let mut exhausted = None;
        let mut spins = 0u32;
        while !ready(exhausted == Some(self.background_generation.load(Ordering::Acquire))) {
            let generation = self.background_generation.load(Ordering::Acquire);
            if exhausted != Some(generation) {
                if wait_clock::untimed(|| self.background_unit()) {
                    spins = 0;
                    continue;
                }
                exhausted = Some(generation);
            }
            if spins < SPINS_BEFORE_YIELD {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
    }

    /// Runs one unit of the background work, if there is any; whether it did.
    fn background_unit(&self) -> bool {
        let unit = {
            let slot = self
                .background
                .lock()
                .expect("the background is stored whole");
            let Some(unit) = *slot else {
                return false;
            };
            // Counted under the lock, so that whoever clears the slot and then waits for
            // the count to reach 0 also waits for this unit.
            self.in_background.fetch_add(1, Ordering::AcqRel);
            unit
        };
        let did = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(unit)) {
            Ok(did) => did,
            Err(payload) => {
                self.panic
                    .lock()
                    .expect("panics are stored whole")
                    .get_or_insert(payload);
                false
            }
        };
        self.in_background.fetch_sub(1, Ordering::Release);
        did
    }

    /// Runs `f` on the leader while the helpers take units of `background` whenever they
    /// wait for its next job; returns when `f` has and no unit is still running. Units
    /// left over are the caller's to finish. The leader takes none: whatever it leaves
    /// to the helpers stays in their caches from one call to the next. With one member,
    /// `background` is never called.
    pub fn with_background<R>(
        &self,
        background: &(dyn Fn() -> bool + Sync),
        f: impl FnOnce() -> R,
    ) -> R {
        if self.members == 1 {
            return f();
        }
        // SAFETY: members call the unit only between taking it from the slot (under its
        // lock, counting themselves in `in_background`) and uncounting themselves; the
        // guard below clears the slot under the same lock and then waits for the count to
        // reach 0, on return and on unwinding alike, so no member can reach `background`
        // after its real lifetime ends.
        let erased: &'static Background = unsafe {
            std::mem::transmute::<&(dyn Fn() -> bool + Sync), &'static Background>(background)
        };
        struct Clear<'t>(&'t Team);
        impl Drop for Clear<'_> {
            fn drop(&mut self) {
                *self
                    .0
                    .background
                    .lock()
                    .expect("the background is stored whole") = None;
                wait_until(|| self.0.in_background.load(Ordering::Acquire) == 0);
            }
        }
        *self
            .background
            .lock()
            .expect("the background is stored whole") = Some(erased);
        self.background_generation.fetch_add(1, Ordering::Release);
        let result = {
            let _clear = Clear(self);
            f()
        };
        if let Some(payload) = self.panic.lock().expect("panics are stored whole").take() {
            std::panic::resume_unwind(payload);
        }
        result
    }

    /// Releases the helpers from their loops.
    pub(crate) fn dismiss(&self) {
        self.quit.store(true, Ordering::Release);
    }
}

/// Dismisses the team when dropped, so that a panicking leader does not leave its
/// helpers spinning (and the pool's scope waiting for them) forever.
pub(crate) struct Dismiss<'a>(pub &'a Team);

impl Drop for Dismiss<'_> {
    fn drop(&mut self) {
        self.0.dismiss();
    }
}

/// The time members spend waiting, per role, summed over every team of the process:
/// kept only with the `phase-timers` feature (a profiling aid), a call that costs
/// nothing otherwise.
pub(crate) mod wait_clock {
    /// Who waits.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub(crate) enum Role {
        /// The leader, for the helpers at the end of its jobs.
        Leader,
        /// The helpers, for the leader's next job (less the background work they take).
        Helper,
    }

    #[cfg(feature = "phase-timers")]
    static NANOS: [std::sync::atomic::AtomicU64; 2] =
        [const { std::sync::atomic::AtomicU64::new(0) }; 2];

    /// Runs `f`, adding its wall time to `role`'s waits when the clock is built.
    #[inline(always)]
    pub(crate) fn timed<T>(role: Role, f: impl FnOnce() -> T) -> T {
        #[cfg(feature = "phase-timers")]
        {
            let start = std::time::Instant::now();
            let out = f();
            let nanos = start.elapsed().as_nanos() as u64;
            NANOS[role as usize].fetch_add(nanos, std::sync::atomic::Ordering::Relaxed);
            out
        }
        #[cfg(not(feature = "phase-timers"))]
        {
            let _ = role;
            f()
        }
    }

    /// Runs `f` (work a helper takes while waiting), leaving its time out of the
    /// helpers' waits.
    #[inline(always)]
    pub(crate) fn untimed<T>(f: impl FnOnce() -> T) -> T {
        #[cfg(feature = "phase-timers")]
        {
            let start = std::time::Instant::now();
            let out = f();
            let nanos = start.elapsed().as_nanos() as u64;
            NANOS[Role::Helper as usize].fetch_sub(nanos, std::sync::atomic::Ordering::Relaxed);
            out
        }
        #[cfg(not(feature = "phase-timers"))]
        {
            f()
        }
    }

    /// The waits of `role` so far, or `None` when the clock is not built.
    pub(crate) fn total(role: Role) -> Option<std::time::Duration> {
        #[cfg(feature = "phase-timers")]
        {
            let nanos = NANOS[role as usize].load(std::sync::atomic::Ordering::Relaxed);
            Some(std::time::Duration::from_nanos(nanos))
        }
        #[cfg(not(feature = "phase-timers"))]
        {
            let _ = role;
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    #[test]
    fn a_panicking_helper_reaches_the_leader_instead_of_hanging_it() {
        let pool = pool(2);
        let team = Team::new(2);
        let team = &team;
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.scope(|s| {
                s.spawn(move |_| team.serve(1));
                let _dismiss = Dismiss(team);
                team.run(&|k| assert!(k == 0, "helper {k} fails"));
            })
        }));
        let message = result.unwrap_err();
        let text = message
            .downcast_ref::<String>()
            .cloned()
            .unwrap_or_default();
        assert!(text.contains("helper 1 fails"), "{text:?}");
    }

    #[test]
    fn every_member_runs_every_job_once() {
        let pool = pool(3);
        let counts: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
        let team = Team::new(3);
        let team = &team;
        pool.scope(|s| {
            for k in 1..3 {
                s.spawn(move |_| team.serve(k));
            }
            for _ in 0..1000 {
                team.run(&|k| {
                    counts[k].fetch_add(1, Ordering::Relaxed);
                });
            }
            team.dismiss();
        });
        for c in &counts {
            assert_eq!(c.load(Ordering::Relaxed), 1000);
        }
    }

    #[test]
    fn map_computes_each_item_once_and_returns_them_in_order() {
        let pool = pool(3);
        let team = Team::new(3);
        let team = &team;
        pool.scope(|s| {
            for k in 1..3 {
                s.spawn(move |_| team.serve(k));
            }
            for n in [0, 1, 2, 7, 300] {
                let calls: Vec<AtomicUsize> = (0..n).map(|_| AtomicUsize::new(0)).collect();
                let squares = team.map(n, |i| {
                    calls[i].fetch_add(1, Ordering::Relaxed);
                    i * i
                });
                assert_eq!(squares, (0..n).map(|i| i * i).collect::<Vec<_>>());
                assert!(calls.iter().all(|c| c.load(Ordering::Relaxed) == 1));
            }
            team.dismiss();
        });
    }

    #[test]
    fn background_units_run_while_the_leader_works_and_each_runs_once() {
        let pool = pool(2);
        let units = 10_000;
        let next = AtomicUsize::new(0);
        let runs: Vec<AtomicUsize> = (0..units).map(|_| AtomicUsize::new(0)).collect();
        let team = Team::new(2);
        let team = &team;
        let background = || {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= units {
                return false;
            }
            runs[k].fetch_add(1, Ordering::Relaxed);
            true
        };
        let taken_while_busy = pool.scope(|s| {
            s.spawn(move |_| team.serve(1));
            let _dismiss = Dismiss(team);
            team.with_background(&background, || {
                // The leader's own serial work: the helper must be taking units meanwhile.
                let start = std::time::Instant::now();
                while next.load(Ordering::Relaxed) == 0
                    && start.elapsed() < std::time::Duration::from_secs(5)
                {
                    std::hint::spin_loop();
                }
                let taken = next.load(Ordering::Relaxed);
                // Jobs in between still reach the helper.
                let jobs = AtomicUsize::new(0);
                team.run(&|_| {
                    jobs.fetch_add(1, Ordering::Relaxed);
                });
                assert_eq!(jobs.load(Ordering::Relaxed), 2);
                taken
            })
        });
        assert!(taken_while_busy > 0, "no unit ran while the leader worked");
        // The units the helper did not take are the caller's to finish.
        while background() {}
        assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1));
    }

    #[test]
    fn open_jobs_do_every_item_once_and_later_jobs_still_reach_every_member() {
        // The helper is often inside a unit of background work when an open job starts,
        // and so misses some: the leader must do their items alone, and the plain jobs
        // between must reach the helper once each, not once per missed open job.
        let pool = pool(2);
        let team = Team::new(2);
        let team = &team;
        let units = AtomicUsize::new(0);
        let background = || {
            if units.fetch_add(1, Ordering::Relaxed) >= 100_000 {
                return false;
            }
            let start = std::time::Instant::now();
            while start.elapsed() < std::time::Duration::from_micros(5) {
                std::hint::spin_loop();
            }
            true
        };
        let (rounds, items) = (3_000, 6);
        let item_runs: Vec<AtomicUsize> =
            (0..rounds * items).map(|_| AtomicUsize::new(0)).collect();
        let member_runs: Vec<AtomicUsize> = (0..2).map(|_| AtomicUsize::new(0)).collect();
        let by_helper = AtomicUsize::new(0);
        pool.scope(|s| {
            s.spawn(move |_| team.serve(1));
            let _dismiss = Dismiss(team);
            team.with_background(&background, || {
                for round in 0..rounds {
                    let join = if round % 2 == 0 {
                        Join::Now
                    } else {
                        Join::AfterBackground
                    };
                    team.run_from_both_ends(items, join, |k| {
                        item_runs[round * items + k].fetch_add(1, Ordering::Relaxed);
                    });
                    if round % 3 == 0 {
                        team.run(&|m| {
                            member_runs[m].fetch_add(1, Ordering::Relaxed);
                            if m == 1 {
                                by_helper.fetch_add(1, Ordering::Relaxed);
                            }
                        });
                    }
                }
            });
        });
        assert!(item_runs.iter().all(|r| r.load(Ordering::Relaxed) == 1));
        let plain = rounds.div_ceil(3);
        for m in &member_runs {
            assert_eq!(m.load(Ordering::Relaxed), plain);
        }
        assert_eq!(by_helper.load(Ordering::Relaxed), plain);
    }

    #[test]
    fn a_leader_panicking_in_a_job_first_waits_for_the_helper_to_leave_it() {
        // The job borrows the leader's stack: unwinding past it while the helper still
        // runs it would free what the helper reads.
        let pool = pool(2);
        let team = Team::new(2);
        let team = &team;
        for open in [false, true] {
            let (entered, left) = (AtomicBool::new(false), AtomicBool::new(false));
            let job = |m: usize| {
                if m == 0 {
                    let start = std::time::Instant::now();
                    while !entered.load(Ordering::Acquire)
                        && start.elapsed() < std::time::Duration::from_secs(5)
                    {
                        std::hint::spin_loop();
                    }
                    panic!("the leader fails");
                }
                entered.store(true, Ordering::Release);
                std::thread::sleep(std::time::Duration::from_millis(200));
                left.store(true, Ordering::Release);
            };
            // Read as soon as the leader's call unwinds, inside the scope (which would
            // otherwise wait for the helper anyway).
            let (result, left_by_then) = pool.scope(|s| {
                s.spawn(move |_| team.serve(1));
                let _dismiss = Dismiss(team);
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    if open {
                        team.run_open(Join::Now, &job);
                    } else {
                        team.run(&job);
                    }
                }));
                (result, left.load(Ordering::Acquire))
            });
            assert!(result.is_err(), "the leader's panic reaches the caller");
            assert!(
                entered.load(Ordering::Acquire),
                "the helper joined (open: {open})"
            );
            assert!(
                left_by_then,
                "the leader unwound while the helper was in the job (open: {open})"
            );
            team.quit.store(false, Ordering::Release);
        }
    }
}
