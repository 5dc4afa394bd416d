//! Wall time per phase of the coupled step on its leader, for profiling: built only with the
//! `phase-timers` feature (`cargo run --release --features phase-timers --example
//! fsi_steps cavity-disc`), a call that costs nothing otherwise. Sampling profilers
//! blur these phases together, since most of them are inlined into one another.

/// The phases of a windowed body's step, in their order, then the other parts of an
/// overlapped coupled step (those the leader spends outside the solid).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The filtered mid-step velocity.
    AdvectionVelocity,
    /// Heun's first stage.
    FirstStage,
    /// Heun's second stage, and φ from the advected d.
    SecondStage,
    /// Layers and least-squares fits.
    Band,
    /// The band's φ as a distance, and the outer layer's check.
    BandDistance,
    /// The window following the body.
    Follow,
    /// Stencil flags.
    Flags,
    /// The H-weighted face stress and its divergence, the anchor and the driving
    /// force's removal (one pass).
    FaceStress,
    /// The force written to the grid.
    Scatter,
    /// The force set back to the driving force where the bodies set it last step.
    ForceReset,
    /// The lattice cut into rows, and the rows no window covers set aside.
    RowSplit,
    /// The bodies' own τ given to their nodes.
    Relabel,
    /// The LB update of the rows not done during the solid step.
    RemainingRows,
    /// The boundaries after the LB update (folding, ghosts).
    Boundaries,
    /// The leader waiting for the helpers at the end of its jobs (over the whole step:
    /// it is inside the other phases' times too).
    LeaderWaits,
    /// The helpers waiting for the leader's next job, but for the background work they
    /// take meanwhile (summed over the helpers).
    HelperWaits,
}

impl Phase {
    /// Every phase.
    pub const ALL: [Phase; 16] = [
        Phase::AdvectionVelocity,
        Phase::FirstStage,
        Phase::SecondStage,
        Phase::Band,
        Phase::BandDistance,
        Phase::Follow,
        Phase::Flags,
        Phase::FaceStress,
        Phase::Scatter,
        Phase::ForceReset,
        Phase::RowSplit,
        Phase::Relabel,
        Phase::RemainingRows,
        Phase::Boundaries,
        Phase::LeaderWaits,
        Phase::HelperWaits,
    ];

    /// Whether the phase is part of a body's step (the others are the coupled step's).
    pub fn is_solid(self) -> bool {
        (self as usize) <= Phase::Scatter as usize
    }
}

#[cfg(feature = "phase-timers")]
mod timers {
    use super::Phase;
    use std::sync::atomic::{AtomicU64, Ordering};

    static NANOS: [AtomicU64; Phase::ALL.len()] = [const { AtomicU64::new(0) }; Phase::ALL.len()];

    pub fn add(phase: Phase, nanos: u64) {
        NANOS[phase as usize].fetch_add(nanos, Ordering::Relaxed);
    }

    pub fn subtract(phase: Phase, nanos: u64) {
        NANOS[phase as usize].fetch_sub(nanos, Ordering::Relaxed);
    }

    pub fn total(phase: Phase) -> std::time::Duration {
        std::time::Duration::from_nanos(NANOS[phase as usize].load(Ordering::Relaxed))
    }
}

/// Runs `f`, adding its wall time to `phase` when the timers are built.
#[inline(always)]
pub(crate) fn timed<T>(phase: Phase, f: impl FnOnce() -> T) -> T {
    #[cfg(feature = "phase-timers")]
    {
        let start = std::time::Instant::now();
        let out = f();
        timers::add(phase, start.elapsed().as_nanos() as u64);
        out
    }
    #[cfg(not(feature = "phase-timers"))]
    {
        let _ = phase;
        f()
    }
}

/// Runs `f`, leaving its wall time out of the phase timed around it (only
/// [`Phase::HelperWaits`] has anything inside it to leave out).
#[inline(always)]
pub(crate) fn untimed<T>(f: impl FnOnce() -> T) -> T {
    #[cfg(feature = "phase-timers")]
    {
        let start = std::time::Instant::now();
        let out = f();
        timers::subtract(Phase::HelperWaits, start.elapsed().as_nanos() as u64);
        out
    }
    #[cfg(not(feature = "phase-timers"))]
    {
        f()
    }
}

/// The wall time spent in `phase` so far by every body of the process, or `None` when
/// the timers are not built.
pub fn total(phase: Phase) -> Option<std::time::Duration> {
    #[cfg(feature = "phase-timers")]
    {
        Some(timers::total(phase))
    }
    #[cfg(not(feature = "phase-timers"))]
    {
        let _ = phase;
        None
    }
}
