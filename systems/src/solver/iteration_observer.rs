//! Every Newton iteration of the implicit and quasi-static solvers, as it happens (issue 27,
//! item 4): the one seam through which the solvers tell the command what they are doing, so
//! that a long implicit run shows its load step, iteration, residual against tolerance and
//! linear-solver iterations live, as Peridigm prints them on rank 0 (`executeQuasiStatic`:
//! "Load step k, current time = …" then "  residual = …" before every solve;
//! `executeImplicit`: "Time step k, Newton iteration = i, norm(residual) = …";
//! `src/core/Peridigm.cpp`). Nothing here prints: the command installs an observer
//! ([`observe`]) and decides what to show.
//!
//! A solver calls [`report`] once per residual it iterates on (iteration 0 is the residual of
//! the predictor, before any solve). The linear-solver iterations and whether the tangent was
//! assembled anew are read from [`crate::timing`]'s counters since the previous report, so
//! the solvers pass only what they know. The observer is per thread, like those counters: the
//! thread that runs the solver is the one that reports, and in a distributed run every rank
//! has its own (rank 0's prints).
use std::cell::RefCell;

use crate::timing::{self, Phase};

/// What a solver steps through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stepping {
    /// Load steps (`QuasiStatic`, `NOXQuasiStatic`).
    Load,
    /// Time steps (`Implicit`, `ImplicitDiffusion`).
    Time,
}

/// One Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iteration {
    /// Load or time steps.
    pub stepping: Stepping,
    /// The step within its solver (1-based).
    pub step: u64,
    /// Solves done in this step (0: the residual before the first).
    pub iteration: u32,
    /// The residual in the solver's own measure.
    pub residual: f64,
    /// The tolerance it is compared with.
    pub tolerance: f64,
    /// CG or GMRES iterations since the previous report (0 for a direct solve or none).
    pub linear_iterations: u64,
    /// Whether this iteration solved with a tangent assembled before it (a linear solve and no
    /// assembly since the previous report: NOX's reused Jacobian or preconditioner); `false`
    /// for iteration 0 and for a step that solved nothing (QuasiStatic's predictor).
    pub tangent_reused: bool,
}

type Observer = Box<dyn FnMut(&Iteration)>;

thread_local! {
    static OBSERVER: RefCell<Option<(Observer, timing::PhaseTimes)>> = const { RefCell::new(None) };
}

/// Installs `observer` for this thread's solvers (replacing any earlier one).
pub fn observe(observer: impl FnMut(&Iteration) + 'static) {
    OBSERVER.with(|o| *o.borrow_mut() = Some((Box::new(observer), timing::snapshot())));
}

/// Removes this thread's observer.
pub fn stop_observing() {
    OBSERVER.with(|o| *o.borrow_mut() = None);
}

/// Reports one iteration to this thread's observer, if any.
pub fn report(stepping: Stepping, step: u64, iteration: u32, residual: f64, tolerance: f64) {
    OBSERVER.with(|o| {
        // An observer that itself runs a solver does not hear of it.
        let Ok(mut slot) = o.try_borrow_mut() else {
            return;
        };
        let Some((observer, last)) = slot.as_mut() else {
            return;
        };
        let now = timing::snapshot();
        let assembled = now.calls(Phase::TangentAssembly) > last.calls(Phase::TangentAssembly);
        let solved = now.calls(Phase::LinearSolve) > last.calls(Phase::LinearSolve);
        let it = Iteration {
            stepping,
            step,
            iteration,
            residual,
            tolerance,
            linear_iterations: now.linear_iterations - last.linear_iterations,
            tangent_reused: iteration > 0 && solved && !assembled,
        };
        *last = now;
        observer(&it);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::rc::Rc;

    #[test]
    fn reports_reach_the_observer_with_the_work_since_the_last_one() {
        let seen = Rc::new(RefCell::new(Vec::new()));
        let sink = Rc::clone(&seen);
        observe(move |it| sink.borrow_mut().push(*it));
        report(Stepping::Load, 1, 0, 10.0, 1.0);
        {
            let _k = Phase::TangentAssembly.start();
        }
        timing::add_linear_iterations(12);
        report(Stepping::Load, 1, 1, 2.0, 1.0);
        timing::add_linear_iterations(3);
        drop(Phase::LinearSolve.start());
        report(Stepping::Load, 1, 2, 0.5, 1.0);
        report(Stepping::Load, 2, 1, 0.4, 1.0);
        stop_observing();
        report(Stepping::Load, 1, 3, 0.1, 1.0);
        let seen = seen.borrow();
        assert_eq!(seen.len(), 4);
        assert_eq!(
            seen.iter().map(|i| i.linear_iterations).collect::<Vec<_>>(),
            [0, 12, 3, 0]
        );
        // The last one solved nothing (a predictor step): no tangent was reused.
        assert_eq!(
            seen.iter().map(|i| i.tangent_reused).collect::<Vec<_>>(),
            [false, false, true, false]
        );
        assert_eq!(seen[2].residual, 0.5);
    }
}
