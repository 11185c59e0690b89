//! Where a run's time goes (issue 27): a clock around each phase — model evaluation, contact
//! search and force, tangent assembly, linear solves and their preconditioner or factorisation
//! set-up, output — summed per thread, read by the run summary when `Verbose` is on.
//!
//! Peridigm keeps the same kind of table (`PeridigmNS::Timer`, `src/core/Peridigm_Timer.cpp`:
//! "Model Evaluator", "Evaluate Jacobian", "Solve Linear System", "Output", "Contact", printed
//! at the end of every run). Here the table lives in a thread-local: the time loop, the
//! single-threaded bevy executor and the Newton solvers all run on the thread that calls
//! `Simulation::run` (a distributed rank measures its own share), so two runs on two threads
//! (the test harness) never mix their figures. The cost outside `Verbose` is two clock reads per
//! phase. Phases nest (a linear solve holds its preconditioner set-up, a model evaluation its
//! contact force); a phase entered again inside itself (a solve that falls back to LU) is timed
//! once, by its outermost entry.
use std::cell::Cell;
use std::time::{Duration, Instant};

/// A timed phase of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// One evaluation of the model (internal force, damage, contact force).
    ModelEvaluation,
    /// The contact force within a model evaluation.
    ContactForce,
    /// A contact pair search.
    ContactSearch,
    /// Assembly of a tangent (analytic or finite-difference).
    TangentAssembly,
    /// A linear solve (its preconditioner set-up included).
    LinearSolve,
    /// Preconditioner set-up or factorisation (block-Jacobi inverses, sparse LU).
    Preconditioner,
    /// Writing output frames (Exodus, CSV, rerun).
    Output,
}

/// Number of phases.
pub const PHASES: usize = 7;

impl Phase {
    /// Every phase, in the order of [`PhaseTimes`].
    pub const ALL: [Phase; PHASES] = [
        Phase::ModelEvaluation,
        Phase::ContactForce,
        Phase::ContactSearch,
        Phase::TangentAssembly,
        Phase::LinearSolve,
        Phase::Preconditioner,
        Phase::Output,
    ];

    /// Starts timing this phase until the returned guard is dropped.
    #[must_use = "the phase is timed until the guard is dropped"]
    pub fn start(self) -> PhaseTimer {
        let i = self as usize;
        let outermost = DEPTH.with(|d| {
            let depth = d.get();
            let mut next = depth;
            next[i] += 1;
            d.set(next);
            depth[i] == 0
        });
        PhaseTimer {
            phase: self,
            start: outermost.then(Instant::now),
        }
    }
}

/// Times a phase while it lives ([`Phase::start`]).
#[derive(Debug)]
pub struct PhaseTimer {
    phase: Phase,
    start: Option<Instant>,
}

impl Drop for PhaseTimer {
    fn drop(&mut self) {
        let i = self.phase as usize;
        DEPTH.with(|d| {
            let mut depth = d.get();
            depth[i] = depth[i].saturating_sub(1);
            d.set(depth);
        });
        if let Some(start) = self.start {
            let elapsed = start.elapsed();
            TIMES.with(|t| {
                let mut times = t.get();
                times.time[i] += elapsed;
                times.calls[i] += 1;
                t.set(times);
            });
        }
    }
}

/// The time and number of (outermost) entries of every phase, and the iterations of the
/// iterative linear solvers (CG, GMRES).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PhaseTimes {
    /// Time per phase, indexed by `Phase as usize`.
    pub time: [Duration; PHASES],
    /// Entries per phase.
    pub calls: [u64; PHASES],
    /// Iterations of every CG and GMRES solve.
    pub linear_iterations: u64,
}

impl PhaseTimes {
    /// The time of `phase`.
    pub fn time(&self, phase: Phase) -> Duration {
        self.time[phase as usize]
    }

    /// The entries of `phase`.
    pub fn calls(&self, phase: Phase) -> u64 {
        self.calls[phase as usize]
    }
}

thread_local! {
    static TIMES: Cell<PhaseTimes> = const {
        Cell::new(PhaseTimes {
            time: [Duration::ZERO; PHASES],
            calls: [0; PHASES],
            linear_iterations: 0,
        })
    };
    static DEPTH: Cell<[u32; PHASES]> = const { Cell::new([0; PHASES]) };
}

/// Counts the iterations of one CG or GMRES solve.
pub fn add_linear_iterations(n: usize) {
    TIMES.with(|t| {
        let mut times = t.get();
        times.linear_iterations += n as u64;
        t.set(times);
    });
}

/// The figures of this thread so far.
pub fn snapshot() -> PhaseTimes {
    TIMES.with(Cell::get)
}

/// Starts this thread's figures from zero (at the start of a run).
pub fn reset() {
    TIMES.with(|t| t.set(PhaseTimes::default()));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_entries_of_one_phase_are_timed_once_and_others_apart() {
        reset();
        {
            let _solve = Phase::LinearSolve.start();
            {
                let _again = Phase::LinearSolve.start();
                let _pre = Phase::Preconditioner.start();
                std::thread::sleep(Duration::from_millis(5));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        add_linear_iterations(7);
        let t = snapshot();
        assert_eq!(t.calls(Phase::LinearSolve), 1);
        assert_eq!(t.calls(Phase::Preconditioner), 1);
        assert_eq!(t.calls(Phase::Output), 0);
        assert!(t.time(Phase::LinearSolve) >= Duration::from_millis(10));
        assert!(t.time(Phase::Preconditioner) >= Duration::from_millis(5));
        assert!(t.time(Phase::LinearSolve) > t.time(Phase::Preconditioner));
        assert_eq!(t.linear_iterations, 7);
        // Another thread has its own figures.
        std::thread::spawn(|| assert_eq!(snapshot(), PhaseTimes::default()))
            .join()
            .unwrap();
        reset();
        assert_eq!(snapshot(), PhaseTimes::default());
    }
}
