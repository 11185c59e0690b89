//! What `Verbose` adds to a run's report (issue 27): a line per Newton iteration as the
//! implicit solvers go, and at the end where the run's time went, phase by phase, from the
//! clocks of `systems::timing`. The command (`src/main.rs`) prints these lines; this module
//! only words them, so that tests read the same text.
//!
//! Peridigm prints the iterations on rank 0 whatever `Verbose` says (`executeQuasiStatic`:
//! "Load step k, …" and "  residual = …"; `executeImplicit`: "Time step k, Newton iteration =
//! i, norm(residual) = …"; `src/core/Peridigm.cpp`) and its timing table at the end of every run
//! (`PeridigmNS::Timer::printTimingData`); here both wait for a solver list's `Verbose: true`,
//! so that runs without it (tests, logs) keep their one summary line.
use std::time::Duration;

use systems::solver::iteration_observer::{Iteration, Stepping};
use systems::timing::{Phase, PhaseTimes};

use super::Simulation;

impl Simulation {
    /// Whether a solver list asks for `Verbose` output.
    pub fn verbose(&self) -> bool {
        self.solvers.iter().any(|s| s.verbose)
    }
}

/// One Newton iteration as a line, in Peridigm's words: `Load step 2, iteration 1, residual =
/// 3.2e1 (tolerance 1e0), 37 linear-solver iterations`.
pub fn iteration_line(it: &Iteration) -> String {
    let step = match it.stepping {
        Stepping::Load => "Load step",
        Stepping::Time => "Time step",
    };
    let mut line = format!(
        "{step} {}, iteration {}, residual = {:e} (tolerance {:e})",
        it.step, it.iteration, it.residual, it.tolerance
    );
    if it.iteration > 0 {
        line.push_str(&format!(
            ", {} linear-solver iteration{}",
            it.linear_iterations,
            if it.linear_iterations == 1 { "" } else { "s" }
        ));
    }
    if it.tangent_reused {
        line.push_str(", tangent reused");
    }
    line
}

/// The progress bar's message while an iteration is under way (short: one terminal line).
pub fn iteration_message(it: &Iteration) -> String {
    let step = match it.stepping {
        Stepping::Load => "load step",
        Stepping::Time => "step",
    };
    format!(
        "{step} {}, iteration {}: residual {:.3e} / tolerance {:.1e}, {} linear its{}",
        it.step,
        it.iteration,
        it.residual,
        it.tolerance,
        it.linear_iterations,
        if it.tangent_reused {
            " (tangent reused)"
        } else {
            ""
        }
    )
}

/// Where a run's time went: one line per phase that took any (time, share of the run, calls),
/// then what no phase holds (time integration, boundary conditions, the Newton vector work).
/// Phases nest as `systems::timing` says: the contact force is within the model evaluations
/// and the preconditioner set-up within the linear solves, so those two are indented and not
/// added again.
pub fn breakdown_lines(t: &PhaseTimes, run: Duration, setup: Duration) -> Vec<String> {
    let share = |d: Duration| {
        if run.is_zero() {
            0.0
        } else {
            100.0 * d.as_secs_f64() / run.as_secs_f64()
        }
    };
    let mut lines = vec![format!(
        "time: {:.3} s run after a {:.3} s setup (reading the deck and mesh, bond families, layout)",
        run.as_secs_f64(),
        setup.as_secs_f64()
    )];
    let rows: [(Phase, &str, &str, bool); 7] = [
        (
            Phase::ModelEvaluation,
            "model evaluation",
            "evaluations",
            false,
        ),
        (Phase::ContactForce, "contact force", "evaluations", true),
        (Phase::ContactSearch, "contact search", "searches", false),
        (
            Phase::TangentAssembly,
            "tangent assembly",
            "tangents",
            false,
        ),
        (Phase::LinearSolve, "linear solves", "solves", false),
        (
            Phase::Preconditioner,
            "preconditioner / LU set-up",
            "set-ups",
            true,
        ),
        (Phase::Output, "output", "calls", false),
    ];
    let mut counted = Duration::ZERO;
    for (phase, name, unit, nested) in rows {
        let (d, calls) = (t.time(phase), t.calls(phase));
        if calls == 0 {
            continue;
        }
        if !nested {
            counted += d;
        }
        let mut line = format!(
            "time: {}{name:<28} {:>10.3} s {:>5.1} %  {calls} {unit}",
            if nested { "    " } else { "  " },
            d.as_secs_f64(),
            share(d)
        );
        if phase == Phase::LinearSolve && t.linear_iterations > 0 {
            line.push_str(&format!(
                ", {} CG/GMRES iterations ({:.1} per solve)",
                t.linear_iterations,
                t.linear_iterations as f64 / calls as f64
            ));
        }
        lines.push(line);
    }
    let other = run.saturating_sub(counted);
    lines.push(format!(
        "time:   {:<28} {:>10.3} s {:>5.1} %  (time integration, conditions, Newton vector work)",
        "other",
        other.as_secs_f64(),
        share(other)
    ));
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iteration_lines_name_the_step_the_residual_and_the_linear_work() {
        let it = Iteration {
            stepping: Stepping::Load,
            step: 2,
            iteration: 1,
            residual: 32.0,
            tolerance: 1.0,
            linear_iterations: 37,
            tangent_reused: false,
        };
        assert_eq!(
            iteration_line(&it),
            "Load step 2, iteration 1, residual = 3.2e1 (tolerance 1e0), 37 linear-solver iterations"
        );
        let first = Iteration {
            iteration: 0,
            stepping: Stepping::Time,
            ..it
        };
        assert_eq!(
            iteration_line(&first),
            "Time step 2, iteration 0, residual = 3.2e1 (tolerance 1e0)"
        );
        let reused = Iteration {
            tangent_reused: true,
            linear_iterations: 1,
            ..it
        };
        assert!(iteration_line(&reused).ends_with("1 linear-solver iteration, tangent reused"));
    }

    #[test]
    fn the_breakdown_adds_the_outer_phases_and_leaves_the_rest_to_other() {
        let mut t = PhaseTimes::default();
        t.time[Phase::ModelEvaluation as usize] = Duration::from_secs(4);
        t.calls[Phase::ModelEvaluation as usize] = 10;
        t.time[Phase::ContactForce as usize] = Duration::from_secs(1);
        t.calls[Phase::ContactForce as usize] = 10;
        t.time[Phase::LinearSolve as usize] = Duration::from_secs(3);
        t.calls[Phase::LinearSolve as usize] = 2;
        t.time[Phase::Preconditioner as usize] = Duration::from_secs(1);
        t.calls[Phase::Preconditioner as usize] = 2;
        t.linear_iterations = 50;
        let lines = breakdown_lines(&t, Duration::from_secs(10), Duration::from_secs(1));
        assert_eq!(lines.len(), 6, "{lines:#?}");
        assert!(lines[1].contains("model evaluation") && lines[1].contains("40.0 %"));
        assert!(lines[2].starts_with("time:     contact force"));
        assert!(lines[3].contains("50 CG/GMRES iterations (25.0 per solve)"));
        // 10 s − 4 s − 3 s: the nested phases are not subtracted again.
        assert!(
            lines[5].contains("other") && lines[5].contains("3.000 s"),
            "{}",
            lines[5]
        );
    }
}
