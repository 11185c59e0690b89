//! Deck settings of the `QuasiStatic` and `Implicit` solver lists and the load-step times of
//! `QuasiStatic` and `NOXQuasiStatic` (`nox_deck` reads the rest of `NOXQuasiStatic`) (spec
//! §6.5–6.7; Users Guide §3.9.3–3.9.6).
use systems::solver::implicit::ImplicitParams;
use systems::solver::quasi_static::{
    AdaptiveLoadStepping, QuasiStaticParams, SwitchToVerlet, Tolerance,
};

use crate::deck::{DeckError, ParamList};

const QUASI_STATIC_KEYS: &[&str] = &[
    "Number of Load Steps",
    "Time Steps",
    "Maximum Solver Iterations",
    "Relative Tolerance",
    "Absolute Tolerance",
    "Damped Newton Diagonal Scale Factor",
    "Damped Newton Diagonal Shift Factor",
    "Belos Linear Solver",
    "Belos Maximum Iterations",
    "Belos Relative Tolerance",
    "Belos Print Status",
    "Adaptive Load-Stepping",
    "Verbose",
];

const ADAPTIVE_KEYS: &[&str] = &[
    "Maximum load step reductions in one step",
    "Maximum total load step reductions",
    "Reduce all remaining load steps",
    "Adaptive output frequency",
    "Switch to Verlet",
];

const SWITCH_TO_VERLET_KEYS: &[&str] = &[
    "Fixed dt",
    "Safety Factor",
    "Output Frequency",
    "Numerical Damping",
];

const IMPLICIT_KEYS: &[&str] = &[
    "Fixed dt",
    "Beta",
    "Gamma",
    "Absolute Tolerance",
    "Maximum Solver Iterations",
    "Verbose",
];

/// Solver-level switches of the implicit solvers (spec §6.1).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverSwitches {
    /// `Disable Heuristics`.
    pub disable_heuristics: bool,
    /// `Initialize Predictor From Previous Solver`.
    pub initialize_predictor: bool,
}

/// Load-step times t₀ … t_N of a `QuasiStatic` or `NOXQuasiStatic` list `inner` of the solver
/// list `solver`, as Peridigm chooses them (`executeQuasiStatic`, `executeNOXQuasiStatic`):
/// with the solver's `Final Time` and `Number of Load Steps`, t_k = t₀ + k(t_f − t₀)/N from
/// `Initial Time` t₀ (default 0), evaluated in that order (spec §6.6); otherwise the
/// space-separated `Time Steps`, whose first time is the start (the initial frame's time)
/// whatever `Initial Time` says. A key Peridigm ignores in the case it takes gets a warning
/// in `notes`; neither case given is Peridigm's "No valid time step data provided" (exit 2).
pub fn load_step_times(
    solver: &ParamList,
    inner: &ParamList,
    notes: &mut Vec<String>,
) -> Result<Vec<f64>, DeckError> {
    let final_time = solver.f64("Final Time")?;
    let initial_time = solver.f64("Initial Time")?;
    let warn = |notes: &mut Vec<String>, list: &ParamList, key: &str, why: &str| {
        notes.push(format!(
            "warning: {}: \"{key}\" is ignored: {why}",
            list.span_of(key)
        ));
    };
    if let (Some(tf), true) = (final_time, inner.contains("Number of Load Steps")) {
        let t0 = initial_time.unwrap_or(0.0);
        let n = inner.req_i64("Number of Load Steps")?;
        if !(1..=i32::MAX as i64).contains(&n) {
            return Err(DeckError::invalid(
                inner.span_of("Number of Load Steps"),
                "Number of Load Steps",
                format!("must be a positive whole number, found {n}"),
            ));
        }
        if inner.contains("Time Steps") {
            inner.req_str("Time Steps")?;
            warn(
                notes,
                inner,
                "Time Steps",
                "with \"Final Time\" and \"Number of Load Steps\" Peridigm takes those",
            );
        }
        return Ok((0..=n)
            .map(|k| t0 + (k as f64 * (tf - t0)) / n as f64)
            .collect());
    }
    if !inner.contains("Time Steps") {
        let (key, why) = if inner.contains("Number of Load Steps") {
            (
                "Final Time",
                "\"Number of Load Steps\" needs the solver's \"Final Time\"",
            )
        } else {
            (
                "Number of Load Steps",
                "give \"Final Time\" and \"Number of Load Steps\", or \"Time Steps\"",
            )
        };
        return Err(DeckError::invalid(
            &inner.span,
            key,
            format!("{why}; Peridigm also stops here (\"No valid time step data provided\")"),
        ));
    }
    let text = inner.req_str("Time Steps")?;
    let mut times = Vec::new();
    for word in text.split_whitespace() {
        let t: f64 = word.parse().map_err(|_| {
            DeckError::invalid(
                inner.span_of("Time Steps"),
                "Time Steps",
                format!("`{word}` is not a number; give times separated by spaces"),
            )
        })?;
        // Equal or decreasing times give Δt ≤ 0, and v = Δu/Δt infinite or reversed.
        if !t.is_finite() || times.last().is_some_and(|&p| t <= p) {
            return Err(DeckError::invalid(
                inner.span_of("Time Steps"),
                "Time Steps",
                "the times must be finite and increasing",
            ));
        }
        times.push(t);
    }
    if times.len() < 2 {
        return Err(DeckError::invalid(
            inner.span_of("Time Steps"),
            "Time Steps",
            "needs the start time and at least one more time",
        ));
    }
    if inner.contains("Number of Load Steps") {
        inner.req_i64("Number of Load Steps")?;
        warn(
            notes,
            inner,
            "Number of Load Steps",
            "without the solver's \"Final Time\" Peridigm takes \"Time Steps\"",
        );
    }
    if initial_time.is_some_and(|t0| t0 != times[0]) {
        warn(
            notes,
            solver,
            "Initial Time",
            &format!(
                "with \"Time Steps\" the run starts at their first time, {}",
                times[0]
            ),
        );
    }
    if final_time.is_some_and(|tf| tf != times[times.len() - 1]) {
        warn(
            notes,
            solver,
            "Final Time",
            &format!(
                "with \"Time Steps\" the run ends at their last time, {}",
                times[times.len() - 1]
            ),
        );
    }
    Ok(times)
}

pub(crate) fn positive_int(list: &ParamList, key: &str, default: i64) -> Result<u32, DeckError> {
    let v = list.i64(key)?.unwrap_or(default);
    if !(1..=u32::MAX as i64).contains(&v) {
        return Err(DeckError::invalid(
            list.span_of(key),
            key,
            format!("must be a positive whole number, found {v}"),
        ));
    }
    Ok(v as u32)
}

/// Reads a `QuasiStatic` list. Returns the parameters and notes for the user (Belos keys
/// that the direct solve makes moot).
pub fn quasi_static(
    list: &ParamList,
    times: Vec<f64>,
    switches: SolverSwitches,
) -> Result<(QuasiStaticParams, Vec<String>), DeckError> {
    list.check_keys(QUASI_STATIC_KEYS)?;
    list.bool("Verbose")?;
    let tolerance = tolerance(list)?;
    let mut notes = Vec::new();
    list.choice(
        "Belos Linear Solver",
        "linear solver",
        &["BlockCG", "BlockGMRES"],
    )?;
    let linear_tolerance = list
        .positive_f64("Belos Relative Tolerance")?
        .unwrap_or(1.0e-4);
    list.i64("Belos Maximum Iterations")?;
    list.bool("Belos Print Status")?;
    for key in [
        "Belos Linear Solver",
        "Belos Maximum Iterations",
        "Belos Print Status",
    ] {
        if list.contains(key) {
            notes.push(format!(
                "{}: \"{key}\" is accepted but has no effect: the linear solves are a sparse \
                 Cholesky factorisation where the factor holds at most {} values, else \
                 conjugate gradients with a block Gauss-Seidel preconditioner to \
                 \"Belos Relative Tolerance\"",
                list.span_of(key),
                systems::solver::sparse_direct::MAX_FACTOR_ENTRIES
            ));
        }
    }
    let adaptive = match list.sublist("Adaptive Load-Stepping")? {
        None => None,
        Some(a) => Some(adaptive_load_stepping(a, &mut notes)?),
    };
    Ok((
        QuasiStaticParams {
            times,
            max_iterations: positive_int(list, "Maximum Solver Iterations", 10)?,
            tolerance,
            damped_scale: list
                .positive_f64("Damped Newton Diagonal Scale Factor")?
                .unwrap_or(1.0001),
            damped_shift: list
                .f64("Damped Newton Diagonal Shift Factor")?
                .unwrap_or(1.0e-5),
            disable_heuristics: switches.disable_heuristics,
            initialize_predictor: switches.initialize_predictor,
            adaptive,
            linear_tolerance,
        },
        notes,
    ))
}

/// Reads the `Adaptive Load-Stepping` sublist of a `QuasiStatic` list (Peridigm
/// `executeQuasiStatic`: both limits are required ints, and a total below the per-step limit
/// stops Peridigm with an error).
fn adaptive_load_stepping(
    a: &ParamList,
    notes: &mut Vec<String>,
) -> Result<AdaptiveLoadStepping, DeckError> {
    a.check_keys(ADAPTIVE_KEYS)?;
    let count = |key: &str| -> Result<u32, DeckError> {
        let v = a.req_i64(key)?;
        u32::try_from(v).map_err(|_| {
            DeckError::invalid(
                a.span_of(key),
                key,
                format!("must be a whole number ≥ 0, found {v}"),
            )
        })
    };
    let max_in_one_step = count(ADAPTIVE_KEYS[0])?;
    let max_total = count(ADAPTIVE_KEYS[1])?;
    if max_total < max_in_one_step {
        return Err(DeckError::invalid(
            a.span_of(ADAPTIVE_KEYS[1]),
            ADAPTIVE_KEYS[1],
            format!(
                "{max_total} is smaller than \"{}\" ({max_in_one_step}); Peridigm stops with \
                 \"'Maximum total load step reductions' cannot be smaller than 'Maximum load \
                 step reductions in one step'\"",
                ADAPTIVE_KEYS[0]
            ),
        ));
    }
    let switch_to_verlet = match a.sublist("Switch to Verlet")? {
        None => None,
        Some(v) => {
            v.check_keys(SWITCH_TO_VERLET_KEYS)?;
            let fixed_dt = v.positive_f64("Fixed dt")?;
            let safety_factor = v.positive_f64("Safety Factor")?;
            if let (Some(_), Some(_)) = (fixed_dt, safety_factor) {
                notes.push(format!(
                    "{}: \"Safety Factor\" is ignored because \"Fixed dt\" is given: Peridigm \
                     passes only \"Fixed dt\" on to the explicit solver after the switch",
                    v.span_of("Safety Factor")
                ));
            }
            if v.contains("Numerical Damping") {
                v.f64("Numerical Damping")?;
                notes.push(format!(
                    "{}: \"Numerical Damping\" is accepted but has no effect: Peridigm's \
                     switch to Verlet passes only \"Fixed dt\" or \"Safety Factor\" on",
                    v.span_of("Numerical Damping")
                ));
            }
            let output_frequency = v.i64("Output Frequency")?;
            if let Some(f) = output_frequency
                && i32::try_from(f).is_err()
            {
                return Err(DeckError::invalid(
                    v.span_of("Output Frequency"),
                    "Output Frequency",
                    format!("must be a whole number that fits an int, found {f}"),
                ));
            }
            Some(SwitchToVerlet {
                fixed_dt,
                safety_factor: safety_factor.unwrap_or(1.0),
                output_frequency,
            })
        }
    };
    Ok(AdaptiveLoadStepping {
        max_in_one_step,
        max_total,
        reduce_all_remaining: a.bool(ADAPTIVE_KEYS[2])?.unwrap_or(false),
        adaptive_output_frequency: a.bool(ADAPTIVE_KEYS[3])?.unwrap_or(false),
        switch_to_verlet,
    })
}

/// Reads an `Implicit` list.
pub fn implicit(list: &ParamList, t0: f64, tf: f64) -> Result<ImplicitParams, DeckError> {
    list.check_keys(IMPLICIT_KEYS)?;
    list.bool("Verbose")?;
    let dt = list.req_positive_f64("Fixed dt")?;
    let steps = ((tf - t0) / dt).floor();
    if !(dt.is_finite() && steps <= i32::MAX as f64) {
        return Err(DeckError::invalid(
            list.span_of("Fixed dt"),
            "Fixed dt",
            format!("gives {steps:e} steps to reach {tf}"),
        ));
    }
    let beta = list.positive_f64("Beta")?.unwrap_or(0.25);
    let gamma = list.positive_f64("Gamma")?.unwrap_or(0.5);
    Ok(ImplicitParams {
        initial_time: t0,
        dt,
        steps: steps as u64,
        beta,
        gamma,
        tolerance: list.positive_f64("Absolute Tolerance")?.unwrap_or(1.0e-6),
        max_iterations: positive_int(list, "Maximum Solver Iterations", 10)?,
    })
}

/// The residual tolerance of a QuasiStatic or NOXQuasiStatic list: `Absolute Tolerance` or
/// `Relative Tolerance` (default relative 1e-6), not both.
pub(super) fn tolerance(list: &ParamList) -> Result<Tolerance, DeckError> {
    match (
        list.positive_f64("Absolute Tolerance")?,
        list.positive_f64("Relative Tolerance")?,
    ) {
        (Some(_), Some(_)) => Err(DeckError::invalid(
            list.span_of("Absolute Tolerance"),
            "Absolute Tolerance",
            "give either \"Relative Tolerance\" or \"Absolute Tolerance\", not both",
        )),
        (Some(a), None) => Ok(Tolerance::Absolute(a)),
        (None, r) => Ok(Tolerance::Relative(r.unwrap_or(1.0e-6))),
    }
}
