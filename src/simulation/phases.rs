//! Wall time per phase of the coupled step on its leader, for profiling: kept only with
//! the `phase-timers` feature (`cargo run --release --features phase-timers --example
//! profile_coupled_step cavity-disc`), a call that costs nothing otherwise. Sampling
//! profilers blur these phases together, since most of them are inlined into one
//! another.

/// The phases of a windowed body's step, in their order, then the other parts of an
/// overlapped coupled step (those the leader spends outside the solid).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Phase {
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
}

impl Phase {
    /// Every phase.
    const ALL: [Phase; 14] = [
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
    ];

    fn name(self) -> &'static str {
        match self {
            Phase::AdvectionVelocity => "AdvectionVelocity",
            Phase::FirstStage => "FirstStage",
            Phase::SecondStage => "SecondStage",
            Phase::Band => "Band",
            Phase::BandDistance => "BandDistance",
            Phase::Follow => "Follow",
            Phase::Flags => "Flags",
            Phase::FaceStress => "FaceStress",
            Phase::Scatter => "Scatter",
            Phase::ForceReset => "ForceReset",
            Phase::RowSplit => "RowSplit",
            Phase::Relabel => "Relabel",
            Phase::RemainingRows => "RemainingRows",
            Phase::Boundaries => "Boundaries",
        }
    }

    /// Whether the phase is part of a body's step (the others are the coupled step's).
    fn is_solid(self) -> bool {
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

fn total(phase: Phase) -> Option<std::time::Duration> {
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

/// The wall time of one phase of the coupled step, summed over every simulation of the
/// process.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseTime {
    /// The phase's name (e.g. `FaceStress`).
    pub name: &'static str,
    /// Whether it is part of a body's step; the others are the coupled step's own
    /// (fluid rows, boundaries) or the team's waits.
    pub solid: bool,
    /// Whether it is a wait of the team, whose time lies inside the other phases' too.
    pub wait: bool,
    /// The wall time so far.
    pub total: std::time::Duration,
}

/// The time per phase of the coupled step so far, in the step's order, then the team's
/// waits (the leader's for its helpers, the helpers' for the leader); `None` unless the
/// crate is built with the `phase-timers` feature.
pub fn phase_times() -> Option<Vec<PhaseTime>> {
    use crate::team::wait_clock::{Role, total as waited};
    let mut out = Vec::new();
    for phase in Phase::ALL {
        out.push(PhaseTime {
            name: phase.name(),
            solid: phase.is_solid(),
            wait: false,
            total: total(phase)?,
        });
    }
    for (name, role) in [("LeaderWaits", Role::Leader), ("HelperWaits", Role::Helper)] {
        out.push(PhaseTime {
            name,
            solid: false,
            wait: true,
            total: waited(role)?,
        });
    }
    Some(out)
}
