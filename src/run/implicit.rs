//! Deck settings of the `QuasiStatic`, `NOXQuasiStatic` and `Implicit` solver lists (spec
//! §6.5–6.7; Users Guide §3.9.3–3.9.6).
use systems::solver::implicit::ImplicitParams;
use systems::solver::nox_quasi_static::{
    JacobianOperator, LineSearch, NonlinearSolver, NoxParams, Preconditioner,
};
use systems::solver::quasi_static::{
    AdaptiveLoadStepping, QuasiStaticParams, SwitchToVerlet, Tolerance,
};
use systems::solver::trust_region::TrustRegionParams;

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

/// Load-step times t₀ … t_N from `Number of Load Steps` (t_k = t₀ + k(t_f − t₀)/N, in that
/// order, spec §6.6) or an explicit `Time Steps` list.
pub fn load_steps(list: &ParamList, t0: f64, tf: f64) -> Result<Vec<f64>, DeckError> {
    match (list.get("Number of Load Steps"), list.get("Time Steps")) {
        (Some(_), Some(_)) => Err(DeckError::invalid(
            list.span_of("Time Steps"),
            "Time Steps",
            "give either \"Number of Load Steps\" or \"Time Steps\", not both",
        )),
        (Some(_), None) => {
            let n = list.req_i64("Number of Load Steps")?;
            if !(1..=i32::MAX as i64).contains(&n) {
                return Err(DeckError::invalid(
                    list.span_of("Number of Load Steps"),
                    "Number of Load Steps",
                    format!("must be a positive whole number, found {n}"),
                ));
            }
            Ok((0..=n)
                .map(|k| t0 + (k as f64 * (tf - t0)) / n as f64)
                .collect())
        }
        (None, Some(_)) => {
            let text = list.req_str("Time Steps")?;
            let mut times = Vec::new();
            for word in text.split_whitespace() {
                let t: f64 = word.parse().map_err(|_| {
                    DeckError::invalid(
                        list.span_of("Time Steps"),
                        "Time Steps",
                        format!("`{word}` is not a number; give times separated by spaces"),
                    )
                })?;
                if !t.is_finite() || times.last().is_some_and(|&p| t <= p) {
                    return Err(DeckError::invalid(
                        list.span_of("Time Steps"),
                        "Time Steps",
                        "the times must be finite and increasing",
                    ));
                }
                times.push(t);
            }
            if times.len() < 2 {
                return Err(DeckError::invalid(
                    list.span_of("Time Steps"),
                    "Time Steps",
                    "needs the start time and at least one more time",
                ));
            }
            Ok(times)
        }
        (None, None) => Err(DeckError::MissingKey {
            span: list.span.clone(),
            key: "Number of Load Steps".into(),
            list_path: list.path.clone(),
        }),
    }
}

fn positive_int(list: &ParamList, key: &str, default: i64) -> Result<u32, DeckError> {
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
    t0: f64,
    tf: f64,
    switches: SolverSwitches,
) -> Result<(QuasiStaticParams, Vec<String>), DeckError> {
    list.check_keys(QUASI_STATIC_KEYS)?;
    list.bool("Verbose")?;
    let times = load_steps(list, t0, tf)?;
    let tolerance = match (
        list.positive_f64("Absolute Tolerance")?,
        list.positive_f64("Relative Tolerance")?,
    ) {
        (Some(_), Some(_)) => {
            return Err(DeckError::invalid(
                list.span_of("Absolute Tolerance"),
                "Absolute Tolerance",
                "give either \"Relative Tolerance\" or \"Absolute Tolerance\", not both",
            ));
        }
        (Some(a), None) => Tolerance::Absolute(a),
        (None, r) => Tolerance::Relative(r.unwrap_or(1.0e-6)),
    };
    let mut notes = Vec::new();
    list.choice(
        "Belos Linear Solver",
        "linear solver",
        &["BlockCG", "BlockGMRES"],
    )?;
    list.positive_f64("Belos Relative Tolerance")?;
    list.i64("Belos Maximum Iterations")?;
    list.bool("Belos Print Status")?;
    for key in &QUASI_STATIC_KEYS[7..11] {
        if list.contains(key) {
            notes.push(format!(
                "{}: \"{key}\" is accepted but has no effect: the linear solves are a sparse \
                 direct LU (conjugate gradients above {} unknowns)",
                list.span_of(key),
                systems::solver::sparse::DIRECT_LIMIT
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

const NOX_KEYS: &[&str] = &[
    "Nonlinear Solver",
    "Number of Load Steps",
    "Time Steps",
    "Max Solver Iterations",
    "Relative Tolerance",
    "Absolute Tolerance",
    "Max Age Of Prec",
    "Preconditioner Reuse Policy",
    "Direction",
    "Line Search",
    "Trust Region",
    "Cauchy Direction",
    "Verbose",
];

const TRUST_REGION_KEYS: &[&str] = &[
    "Inner Iteration Method",
    "Minimum Trust Region Radius",
    "Maximum Trust Region Radius",
    "Minimum Improvement Ratio",
    "Contraction Trigger Ratio",
    "Expansion Trigger Ratio",
    "Contraction Factor",
    "Expansion Factor",
    "Recovery Step",
    "Use Ared/Pred Ratio Calculation",
    "Use Dogleg Segment Minimization",
    "Use Cauchy in Newton Direction",
    "Use Counters",
    "Write Output Parameters",
];

/// The `Trust Region` and `Cauchy Direction` sublists of an `Inexact Trust Region Based`
/// solver, with NOX's defaults and checks (`NOX::Solver::InexactTrustRegionBased::init`).
fn trust_region(list: &ParamList) -> Result<TrustRegionParams, DeckError> {
    let mut p = TrustRegionParams::default();
    if let Some(cauchy) = list.sublist("Cauchy Direction")? {
        cauchy.check_keys(&["Method", "Steepest Descent"])?;
        cauchy.choice("Method", "Cauchy direction", &["Steepest Descent"])?;
        if let Some(sd) = cauchy.sublist("Steepest Descent")? {
            sd.check_keys(&["Scaling Type"])?;
            if let Some(t) = sd.choice(
                "Scaling Type",
                "steepest-descent scaling",
                &["Quadratic Model Min", "2-Norm", "F 2-Norm", "None"],
            )? && t != "Quadratic Model Min"
            {
                return Err(DeckError::unsupported(
                    sd.span_of("Scaling Type"),
                    t,
                    "the Cauchy step is scaled to the quadratic model's minimum (\"Quadratic \
                     Model Min\", NOX's default) only",
                ));
            }
        }
    }
    let Some(tr) = list.sublist("Trust Region")? else {
        return Ok(p);
    };
    tr.check_keys(TRUST_REGION_KEYS)?;
    if let Some(m) = tr.choice(
        "Inner Iteration Method",
        "inner iteration method",
        &["Inexact Trust Region", "Standard Trust Region"],
    )? && m != "Inexact Trust Region"
    {
        return Err(DeckError::unsupported(
            tr.span_of("Inner Iteration Method"),
            m,
            "only NOX's default inner iteration, \"Inexact Trust Region\", is implemented",
        ));
    }
    let real = |key: &str, v: &mut f64| -> Result<(), DeckError> {
        if let Some(x) = tr.f64(key)? {
            *v = x;
        }
        Ok(())
    };
    real("Minimum Trust Region Radius", &mut p.min_radius)?;
    real("Maximum Trust Region Radius", &mut p.max_radius)?;
    real("Minimum Improvement Ratio", &mut p.min_ratio)?;
    real("Contraction Trigger Ratio", &mut p.contract_trigger)?;
    real("Expansion Trigger Ratio", &mut p.expand_trigger)?;
    real("Contraction Factor", &mut p.contract_factor)?;
    real("Expansion Factor", &mut p.expand_factor)?;
    real("Recovery Step", &mut p.recovery_step)?;
    let flag = |key: &str, v: &mut bool| -> Result<(), DeckError> {
        if let Some(x) = tr.bool(key)? {
            *v = x;
        }
        Ok(())
    };
    flag("Use Ared/Pred Ratio Calculation", &mut p.ared_pred_ratio)?;
    flag(
        "Use Dogleg Segment Minimization",
        &mut p.dogleg_minimization,
    )?;
    flag("Use Cauchy in Newton Direction", &mut p.cauchy_in_newton)?;
    // Statistics switches: accepted, nothing to count into.
    tr.bool("Use Counters")?;
    tr.bool("Write Output Parameters")?;
    p.validate()
        .map_err(|(key, why)| DeckError::invalid(tr.span_of(key), key, why))?;
    Ok(p)
}

const LINEAR_SOLVER_KEYS: &[&str] = &[
    "Jacobian Operator",
    "Preconditioner",
    "Tolerance",
    "Max Iterations",
    "Size of Krylov Subspace",
    "Aztec Solver",
];

/// Reads a `NOXQuasiStatic` list; `peridigm_preconditioner` is the solver-level
/// `Peridigm Preconditioner` (`Full Tangent` by default).
pub fn nox_quasi_static(
    list: &ParamList,
    t0: f64,
    tf: f64,
    switches: SolverSwitches,
    peridigm_preconditioner: Option<&'static str>,
) -> Result<NoxParams, DeckError> {
    list.check_keys(NOX_KEYS)?;
    list.bool("Verbose")?;
    let trust_region_based = list.choice(
        "Nonlinear Solver",
        "nonlinear solver",
        &["Line Search Based", "Inexact Trust Region Based"],
    )? == Some("Inexact Trust Region Based");
    for key in ["Trust Region", "Cauchy Direction"] {
        if !trust_region_based && list.contains(key) {
            return Err(DeckError::invalid(
                list.span_of(key),
                key,
                "belongs to \"Nonlinear Solver: Inexact Trust Region Based\"",
            ));
        }
    }
    let nonlinear_solver = if trust_region_based {
        NonlinearSolver::InexactTrustRegion(trust_region(list)?)
    } else {
        NonlinearSolver::LineSearchBased
    };
    if let Some(p) = list.choice(
        "Preconditioner Reuse Policy",
        "preconditioner reuse policy",
        &["Reuse"],
    )? {
        let _ = p;
    }
    let times = load_steps(list, t0, tf)?;
    let tolerance = match (
        list.positive_f64("Absolute Tolerance")?,
        list.positive_f64("Relative Tolerance")?,
    ) {
        (Some(_), Some(_)) => {
            return Err(DeckError::invalid(
                list.span_of("Absolute Tolerance"),
                "Absolute Tolerance",
                "give either \"Relative Tolerance\" or \"Absolute Tolerance\", not both",
            ));
        }
        (Some(a), None) => Tolerance::Absolute(a),
        (None, r) => Tolerance::Relative(r.unwrap_or(1.0e-6)),
    };
    let direction = list.req_sublist("Direction")?;
    direction.check_keys(&["Method", "Newton", "Nonlinear CG"])?;
    let method = direction.req_str("Method")?;
    if !method.eq_ignore_ascii_case("Newton") {
        return Err(DeckError::unsupported(
            direction.span_of("Method"),
            method,
            "only the \"Newton\" direction is implemented",
        ));
    }
    let mut jacobian = JacobianOperator::Assembled;
    let mut preconditioner = Preconditioner::None;
    let (mut linear_tolerance, mut linear_max_iterations, mut krylov_size) = (1.0e-4, 400, 300);
    if let Some(newton) = direction.sublist("Newton")? {
        newton.check_keys(&["Linear Solver", "Forcing Term Method"])?;
        if newton.contains("Forcing Term Method") {
            return Err(DeckError::unsupported(
                newton.span_of("Forcing Term Method"),
                "Forcing Term Method",
                "the linear tolerance is the constant \"Tolerance\"",
            ));
        }
        if let Some(ls) = newton.sublist("Linear Solver")? {
            ls.check_keys(LINEAR_SOLVER_KEYS)?;
            if ls.choice(
                "Jacobian Operator",
                "Jacobian operator",
                &["Matrix-Free", "Have Jacobian"],
            )? == Some("Matrix-Free")
            {
                jacobian = JacobianOperator::MatrixFree;
            }
            ls.choice("Aztec Solver", "Aztec solver", &["GMRES"])?;
            let pre = ls.choice(
                "Preconditioner",
                "preconditioner",
                &["None", "AztecOO", "User Defined"],
            )?;
            preconditioner = match (pre, jacobian) {
                (None | Some("None"), _) => Preconditioner::None,
                (Some("AztecOO"), JacobianOperator::Assembled) => Preconditioner::Block3x3,
                (Some("User Defined" | "AztecOO"), JacobianOperator::MatrixFree) => {
                    match peridigm_preconditioner {
                        Some("Block 3x3") => Preconditioner::Block3x3,
                        Some("None") => Preconditioner::None,
                        _ => Preconditioner::FullTangent,
                    }
                }
                (Some(p), _) => {
                    return Err(DeckError::invalid(
                        ls.span_of("Preconditioner"),
                        "Preconditioner",
                        format!(
                            "\"{p}\" does not go with this Jacobian operator: use \"AztecOO\" with \
                             an assembled Jacobian, \"User Defined\" with \"Matrix-Free\" (the \
                             Peridigm Preconditioner), or \"None\""
                        ),
                    ));
                }
            };
            if let Some(t) = ls.positive_f64("Tolerance")? {
                linear_tolerance = t;
            }
            if let Some(m) = ls.i64("Max Iterations")? {
                linear_max_iterations = m.max(1) as usize;
            }
            if let Some(m) = ls.i64("Size of Krylov Subspace")? {
                krylov_size = m.max(1) as usize;
            }
        }
    }
    if trust_region_based && jacobian == JacobianOperator::MatrixFree {
        return Err(DeckError::unsupported(
            list.span_of("Nonlinear Solver"),
            "Inexact Trust Region Based",
            "with \"Jacobian Operator: Matrix-Free\": its Cauchy step needs the transpose of the \
             Jacobian, which a Jacobian-free operator does not have (NOX's MatrixFree operator \
             cannot apply it either); use the assembled Jacobian (\"Have Jacobian\")",
        ));
    }
    if trust_region_based && list.contains("Line Search") {
        return Err(DeckError::invalid(
            list.span_of("Line Search"),
            "Line Search",
            "a trust-region solver takes no line search",
        ));
    }
    let line_search = match list.sublist("Line Search")? {
        None => LineSearch::FullStep,
        Some(l) => {
            l.check_keys(&["Method"])?;
            match l.choice(
                "Method",
                "line search",
                &["Full Step", "Polynomial", "Backtrack"],
            )? {
                Some("Polynomial") => LineSearch::Polynomial,
                Some("Backtrack") => LineSearch::Backtrack,
                _ => LineSearch::FullStep,
            }
        }
    };
    Ok(NoxParams {
        times,
        nonlinear_solver,
        max_iterations: positive_int(list, "Max Solver Iterations", 50)?,
        tolerance,
        jacobian,
        preconditioner,
        line_search,
        linear_tolerance,
        linear_max_iterations,
        krylov_size,
        max_age_of_prec: positive_int(list, "Max Age Of Prec", 200)?,
        initialize_predictor: switches.initialize_predictor,
    })
}
