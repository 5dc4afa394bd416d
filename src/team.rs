//! A team of spinning workers for the duration of a run.
//!
//! A step of a cache-resident grid takes tens of microseconds; waking a sleeping thread
//! through the kernel costs about as much on these VMs (measured with
//! `cargo run --release --example sync_probe`: 30–50 µs per `broadcast`, 0.1–6 µs per
//! `join` depending on whether the other worker had fallen asleep). So for a run of many
//! steps the pool's workers each enter a loop that spins on an epoch counter, and the
//! leader hands them one job per phase: the synchronisation then costs a few cache-line
//! transfers instead of system calls.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// Spins before yielding the core, in case there are more threads than cores: about
/// 0.1 ms at ~140 cycles per `pause`, far longer than the waits between two phases.
const SPINS_BEFORE_YIELD: u32 = 1 << 11;

type Job = dyn Fn(usize) + Sync;

/// The shared state of a team: the current job, its epoch, and who has finished it.
pub struct Team {
    members: usize,
    epoch: AtomicU64,
    done: AtomicUsize,
    quit: AtomicBool,
    job: Mutex<Option<&'static Job>>,
    /// A helper's panic, re-raised by the leader so that it is not lost (or a hang).
    panic: Mutex<Option<Box<dyn std::any::Any + Send>>>,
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
        // SAFETY: the reference is only read by members between the epoch increment below
        // and their increment of `done`; this function does not return until `done`
        // counts every helper, and it clears the slot before returning, so no member can
        // reach `job` after its real lifetime ends.
        let erased: &'static Job =
            unsafe { std::mem::transmute::<&'a (dyn Fn(usize) + Sync + 'a), &'static Job>(job) };
        *self.job.lock().expect("a team member panicked") = Some(erased);
        self.done.store(0, Ordering::Relaxed);
        self.epoch.fetch_add(1, Ordering::Release);
        job(0);
        wait_until(|| self.done.load(Ordering::Acquire) == self.members - 1);
        *self.job.lock().expect("a team member panicked") = None;
        if let Some(payload) = self.panic.lock().expect("panics are stored whole").take() {
            std::panic::resume_unwind(payload);
        }
    }

    /// The loop of helper `k` (1 ≤ k < members): run each new job until told to quit.
    pub(crate) fn serve(&self, k: usize) {
        let mut seen = 0;
        loop {
            wait_until(|| {
                self.epoch.load(Ordering::Acquire) != seen || self.quit.load(Ordering::Acquire)
            });
            if self.quit.load(Ordering::Acquire) {
                return;
            }
            seen = self.epoch.load(Ordering::Acquire);
            let job = *self.job.lock().expect("the team leader panicked");
            if let Some(job) = job {
                // A panic must still count as done, or the leader would wait forever.
                if let Err(payload) =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(k)))
                {
                    *self.panic.lock().expect("panics are stored whole") = Some(payload);
                }
            }
            self.done.fetch_add(1, Ordering::Release);
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_helper_reaches_the_leader_instead_of_hanging_it() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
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
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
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
}
