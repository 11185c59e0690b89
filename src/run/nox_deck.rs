//! Deck settings of the `NOXQuasiStatic` list (spec §6.7). Peridigm reads its own keys
//! (`src/core/Peridigm.cpp`, `executeNOXQuasiStatic`) and hands the whole list to
//! `NOX::Solver::buildSolver`, so every list NOX documents is accepted: those that change the
//! iteration (`Nonlinear Solver`, `Direction`, `Line Search`, `Trust Region`, the linear
//! solver) are implemented or exit 3 naming the method; those that only shape NOX's console
//! output (`Printing`, `Solver Options: Status Test Check Type`, the AztecOO output switches)
//! are accepted with no effect. `Status Tests` is accepted with a warning: Peridigm builds its
//! own tests (finite F, ‖F‖₂ ≤ tolerance, `Max Solver Iterations`) and never reads it.
use systems::solver::nonlinear_cg::{NonlinearCgParams, Orthogonalize};
use systems::solver::nox_quasi_static::{
    BacktrackParams, Direction, JacobianOperator, LineSearch, NonlinearSolver, NoxParams,
    PolynomialParams, Preconditioner, SteepestDescentScaling,
};
use systems::solver::trust_region::TrustRegionParams;

use super::implicit::{SolverSwitches, positive_int};
use crate::deck::{DeckError, ParamList};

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
    "Printing",
    "Solver Options",
    "Status Tests",
    "Verbose",
];

/// NOX solvers that exist but are not implemented here (exit 3).
const OTHER_NOX_SOLVERS: &[&str] = &[
    "Trust Region Based",
    "Tensor Based",
    "Anderson Accelerated Fixed-Point",
    "Single Step",
    "Pseudo-Transient",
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
        cauchy.check_keys_strict(&["Method", "Steepest Descent"])?;
        cauchy.choice("Method", "Cauchy direction", &["Steepest Descent"])?;
        if let Some(sd) = cauchy.sublist("Steepest Descent")? {
            sd.check_keys_strict(&["Scaling Type"])?;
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
    tr.check_keys_strict(TRUST_REGION_KEYS)?;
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
    // Read for the AztecOO preconditioner of a NonlinearCG direction.
    "AztecOO Preconditioner Iterations",
    // AztecOO's own preconditioner and Krylov details: not reproduced (block Jacobi and
    // modified Gram–Schmidt GMRES here), accepted.
    "Aztec Preconditioner",
    "Preconditioner Operator",
    "Preconditioner Reuse Policy",
    "Max Age Of Prec",
    "Orthogonalization",
    "Convergence Test",
    "Zero Initial Guess",
    "Compute Scaling Manually",
    "Throw Error on Prec Failure",
    "Overlap",
    "Graph Fill",
    "Drop Tolerance",
    "Fill Factor",
    "Ill-Conditioning Threshold",
    "RCM Reordering",
    "Polynomial Order",
    // Console output only.
    "Output Frequency",
    "Output Solver Details",
];

/// What a `Linear Solver` list sets.
struct LinearSolver {
    jacobian: JacobianOperator,
    /// `Preconditioner` as written (`None` when absent).
    preconditioner: Option<&'static str>,
    tolerance: f64,
    max_iterations: usize,
    krylov_size: usize,
    aztec_iterations: usize,
}

fn linear_solver(ls: Option<&ParamList>) -> Result<LinearSolver, DeckError> {
    let mut out = LinearSolver {
        jacobian: JacobianOperator::Assembled,
        preconditioner: None,
        tolerance: 1.0e-4,
        max_iterations: 400,
        krylov_size: 300,
        aztec_iterations: 1,
    };
    let Some(ls) = ls else {
        return Ok(out);
    };
    ls.check_keys_strict(LINEAR_SOLVER_KEYS)?;
    if ls.choice(
        "Jacobian Operator",
        "Jacobian operator",
        &["Matrix-Free", "Have Jacobian"],
    )? == Some("Matrix-Free")
    {
        out.jacobian = JacobianOperator::MatrixFree;
    }
    ls.choice("Aztec Solver", "Aztec solver", &["GMRES"])?;
    out.preconditioner = ls.choice(
        "Preconditioner",
        "preconditioner",
        &[
            "None",
            "AztecOO",
            "User Defined",
            "Ifpack",
            "New Ifpack",
            "ML",
        ],
    )?;
    if let Some(p @ ("Ifpack" | "New Ifpack" | "ML")) = out.preconditioner {
        return Err(DeckError::unsupported(
            ls.span_of("Preconditioner"),
            p,
            "not implemented; use \"AztecOO\", \"User Defined\" or \"None\"",
        ));
    }
    if let Some(t) = ls.positive_f64("Tolerance")? {
        out.tolerance = t;
    }
    if let Some(m) = ls.i64("Max Iterations")? {
        out.max_iterations = m.max(1) as usize;
    }
    if let Some(m) = ls.i64("Size of Krylov Subspace")? {
        out.krylov_size = m.max(1) as usize;
    }
    if ls.contains("AztecOO Preconditioner Iterations") {
        out.aztec_iterations = positive_int(ls, "AztecOO Preconditioner Iterations", 1)? as usize;
    }
    // Type checks of the accepted AztecOO details (NOX reads them with these types).
    ls.choice(
        "Preconditioner Reuse Policy",
        "preconditioner reuse policy",
        &["Rebuild", "Reuse", "Recompute"],
    )?;
    ls.choice(
        "Preconditioner Operator",
        "preconditioner operator",
        &["Use Jacobian", "Use Preconditioner"],
    )?;
    ls.choice(
        "Aztec Preconditioner",
        "Aztec preconditioner",
        &[
            "ilu",
            "ilut",
            "Jacobi",
            "Symmetric Gauss-Seidel",
            "Polynomial",
            "Least-squares Polynomial",
        ],
    )?;
    ls.choice(
        "Orthogonalization",
        "orthogonalization",
        &["Classical", "Modified"],
    )?;
    ls.choice(
        "Convergence Test",
        "convergence test",
        &["r0", "rhs", "Anorm", "no scaling", "sol"],
    )?;
    ls.choice("RCM Reordering", "RCM reordering", &["Enabled", "Disabled"])?;
    for key in [
        "Zero Initial Guess",
        "Compute Scaling Manually",
        "Throw Error on Prec Failure",
        "Output Solver Details",
    ] {
        ls.bool(key)?;
    }
    for key in [
        "Max Age Of Prec",
        "Overlap",
        "Graph Fill",
        "Output Frequency",
        "Polynomial Order",
    ] {
        if let Some(p) = ls.get(key)
            && !matches!(
                p.value,
                crate::deck::Value::Int(_) | crate::deck::Value::Bool(_)
            )
        {
            ls.i64(key)?;
        }
    }
    for key in [
        "Drop Tolerance",
        "Fill Factor",
        "Ill-Conditioning Threshold",
    ] {
        ls.f64(key)?;
    }
    Ok(out)
}

/// `Printing` (NOX::Utils): console output only.
fn printing(list: &ParamList) -> Result<(), DeckError> {
    let Some(p) = list.sublist("Printing")? else {
        return Ok(());
    };
    p.check_keys_strict(&[
        "Output Information",
        "Output Precision",
        "Output Processor",
        "MyPID",
    ])?;
    for key in ["Output Precision", "Output Processor", "MyPID"] {
        p.i64(key)?;
    }
    // `Output Information` is a bit mask (int) or a list of named bools.
    if let Some(info) = p.get("Output Information")
        && let Some(sub) = info.value.as_list()
    {
        for e in sub.entries() {
            sub.bool(&e.name)?;
        }
    } else if p.contains("Output Information") {
        p.i64("Output Information")?;
    }
    Ok(())
}

/// The `Line Search` list of a `Line Search Based` solver.
fn line_search(list: &ParamList) -> Result<LineSearch, DeckError> {
    let Some(l) = list.sublist("Line Search")? else {
        return Ok(LineSearch::FullStep(1.0));
    };
    l.check_keys_strict(&[
        "Method",
        "Full Step",
        "Backtrack",
        "Polynomial",
        "More'-Thuente",
        "NonlinearCG",
        "Safeguarded Step",
    ])?;
    let method = l.choice(
        "Method",
        "line search",
        &[
            "Full Step",
            "Backtrack",
            "Polynomial",
            "NonlinearCG",
            "More'-Thuente",
            "Safeguarded Step",
            "User Defined",
        ],
    )?;
    let real = |sub: &ParamList, key: &str, v: &mut f64| -> Result<(), DeckError> {
        if let Some(x) = sub.positive_f64(key)? {
            *v = x;
        }
        Ok(())
    };
    let count = |sub: &ParamList, key: &str, v: &mut u32| -> Result<(), DeckError> {
        if sub.contains(key) {
            *v = positive_int(sub, key, 1)?;
        }
        Ok(())
    };
    // Every method's sublist is checked, used or not (NOX reads only the chosen one's).
    let mut full = 1.0;
    if let Some(f) = l.sublist("Full Step")? {
        f.check_keys_strict(&["Full Step"])?;
        if let Some(x) = f.f64("Full Step")? {
            full = x;
        }
    }
    let mut backtrack = BacktrackParams::default();
    if let Some(b) = l.sublist("Backtrack")? {
        b.check_keys_strict(&[
            "Default Step",
            "Minimum Step",
            "Recovery Step",
            "Max Iters",
            "Reduction Factor",
        ])?;
        real(b, "Default Step", &mut backtrack.default_step)?;
        backtrack.recovery_step = backtrack.default_step;
        real(b, "Minimum Step", &mut backtrack.minimum_step)?;
        real(b, "Recovery Step", &mut backtrack.recovery_step)?;
        count(b, "Max Iters", &mut backtrack.max_iters)?;
        real(b, "Reduction Factor", &mut backtrack.reduction_factor)?;
        if backtrack.reduction_factor >= 1.0 {
            return Err(DeckError::invalid(
                b.span_of("Reduction Factor"),
                "Reduction Factor",
                "must lie in (0, 1): a larger factor never shortens the step",
            ));
        }
    }
    let mut poly = PolynomialParams::default();
    if let Some(p) = l.sublist("Polynomial")? {
        p.check_keys_strict(&[
            "Default Step",
            "Minimum Step",
            "Max Iters",
            "Alpha Factor",
            "Min Bounds Factor",
            "Max Bounds Factor",
            "Interpolation Type",
            "Sufficient Decrease Condition",
            "Force Interpolation",
            "Use Counters",
            "Maximum Iteration for Increase",
            "Allowed Relative Increase",
            "Recovery Step",
            "Recovery Step Type",
        ])?;
        real(p, "Default Step", &mut poly.default_step)?;
        real(p, "Minimum Step", &mut poly.minimum_step)?;
        count(p, "Max Iters", &mut poly.max_iters)?;
        real(p, "Alpha Factor", &mut poly.alpha_factor)?;
        real(p, "Min Bounds Factor", &mut poly.min_bounds_factor)?;
        real(p, "Max Bounds Factor", &mut poly.max_bounds_factor)?;
        if poly.min_bounds_factor > poly.max_bounds_factor || poly.max_bounds_factor >= 1.0 {
            return Err(DeckError::invalid(
                p.span_of("Max Bounds Factor"),
                "Max Bounds Factor",
                "the bounds must satisfy 0 < Min Bounds Factor ≤ Max Bounds Factor < 1",
            ));
        }
        p.bool("Use Counters")?;
        p.f64("Allowed Relative Increase")?;
        p.f64("Recovery Step")?;
        p.choice(
            "Recovery Step Type",
            "recovery step type",
            &["Constant", "Last Computed Step"],
        )?;
        // Settings whose other values change the search: NOX's defaults only.
        let unsupported = |key: &str, why: &str| -> Result<(), DeckError> {
            Err(DeckError::unsupported(p.span_of(key), key, why))
        };
        if let Some(t) = p.choice(
            "Interpolation Type",
            "interpolation type",
            &["Cubic", "Quadratic", "Quadratic3"],
        )? && t == "Quadratic3"
        {
            unsupported("Interpolation Type", "\"Quadratic3\" is not implemented")?;
        }
        if let Some(c) = p.choice(
            "Sufficient Decrease Condition",
            "sufficient decrease condition",
            &["Armijo-Goldstein", "Ared/Pred", "None"],
        )? && c != "Armijo-Goldstein"
        {
            unsupported(
                "Sufficient Decrease Condition",
                "only \"Armijo-Goldstein\" (NOX's default) is implemented",
            )?;
        }
        if p.bool("Force Interpolation")? == Some(true) {
            unsupported("Force Interpolation", "not implemented")?;
        }
        if p.i64("Maximum Iteration for Increase")?
            .is_some_and(|n| n != 0)
        {
            unsupported(
                "Maximum Iteration for Increase",
                "the non-monotone search is not implemented (0, NOX's default, only)",
            )?;
        }
    }
    if let Some(m) = l.sublist("More'-Thuente")? {
        m.check_keys_strict(&[
            "Sufficient Decrease",
            "Curvature Condition",
            "Interval Width",
            "Minimum Step",
            "Maximum Step",
            "Max Iters",
            "Default Step",
            "Recovery Step Type",
            "Recovery Step",
            "Sufficient Decrease Condition",
            "Optimization Mode",
            "Use Counters",
        ])?;
        for key in [
            "Sufficient Decrease",
            "Curvature Condition",
            "Interval Width",
            "Minimum Step",
            "Maximum Step",
            "Default Step",
            "Recovery Step",
        ] {
            m.f64(key)?;
        }
        m.i64("Max Iters")?;
        m.bool("Use Counters")?;
    }
    if let Some(n) = l.sublist("NonlinearCG")? {
        // NOX's NonlinearCG line search reads no settings.
        n.check_keys_strict(&[])?;
    }
    Ok(match method {
        None | Some("Full Step") => LineSearch::FullStep(full),
        Some("Backtrack") => LineSearch::Backtrack(backtrack),
        Some("Polynomial") => LineSearch::Polynomial(poly),
        Some("NonlinearCG") => LineSearch::NonlinearCg,
        Some("User Defined") => {
            return Err(DeckError::invalid(
                l.span_of("Method"),
                "Method",
                "\"User Defined\" needs a C++ line-search factory object, which a deck cannot \
                 give (NOX rejects it without one)",
            ));
        }
        Some(other) => {
            return Err(DeckError::unsupported(
                l.span_of("Method"),
                other,
                "line search not implemented; this build has \"Full Step\", \"Backtrack\", \
                 \"Polynomial\" and \"NonlinearCG\"",
            ));
        }
    })
}

/// Reads a `NOXQuasiStatic` list with its load-step `times` (`implicit::load_step_times`);
/// `peridigm_preconditioner` is the solver-level `Peridigm Preconditioner` (`Full Tangent`
/// by default). Warnings go to `notes`.
pub fn nox_quasi_static(
    list: &ParamList,
    times: Vec<f64>,
    switches: SolverSwitches,
    peridigm_preconditioner: Option<&'static str>,
    notes: &mut Vec<String>,
) -> Result<NoxParams, DeckError> {
    list.check_keys_strict(NOX_KEYS)?;
    list.bool("Verbose")?;
    if let Some(p) = list.get("Nonlinear Solver")
        && let crate::deck::Value::Str(name) = &p.value
        && let Some(other) = OTHER_NOX_SOLVERS
            .iter()
            .find(|o| o.eq_ignore_ascii_case(name))
    {
        return Err(DeckError::unsupported(
            &p.span,
            other,
            "NOX solver not implemented; this build has \"Line Search Based\" and \
             \"Inexact Trust Region Based\"",
        ));
    }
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
    list.choice(
        "Preconditioner Reuse Policy",
        "preconditioner reuse policy",
        &["Reuse"],
    )?;
    printing(list)?;
    if let Some(o) = list.sublist("Solver Options")? {
        o.check_keys_strict(&["Status Test Check Type"])?;
        // Complete, Minimal or None only decide how many of the OR-combined tests are
        // evaluated once one has decided; the outcome is the same.
        o.choice(
            "Status Test Check Type",
            "status test check type",
            &["Complete", "Minimal", "None"],
        )?;
    }
    if list.contains("Status Tests") {
        list.sublist("Status Tests")?;
        notes.push(format!(
            "warning: {}: \"Status Tests\" has no effect: Peridigm builds its own status tests \
             (finite F, ‖F‖₂ ≤ the tolerance, \"Max Solver Iterations\") and never reads \
             this list",
            list.span_of("Status Tests")
        ));
    }
    let tolerance = super::implicit::tolerance(list)?;
    let direction_list = list.req_sublist("Direction")?;
    direction_list.check_keys_strict(&[
        "Method",
        "Newton",
        "Steepest Descent",
        "Nonlinear CG",
        "Broyden",
        "Modified-Newton",
        "Quasi-Newton",
    ])?;
    let method = direction_list.choice(
        "Method",
        "direction",
        &[
            "Newton",
            "Steepest Descent",
            "NonlinearCG",
            "Broyden",
            "Modified-Newton",
            "Quasi-Newton",
            "Tensor",
            "User Defined",
        ],
    )?;
    let Some(method) = method else {
        return Err(DeckError::MissingKey {
            span: direction_list.span.clone(),
            key: "Method".into(),
            list_path: direction_list.path.clone(),
        });
    };
    // Peridigm takes the linear solver list from the chosen direction's sublist
    // (`executeNOXQuasiStatic`) and reads `Nonlinear CG → Update Jacobian` for any direction.
    let mut rescue_bad_newton_solve = true;
    let mut linear = linear_solver(None)?;
    let mut nlcg = NonlinearCgParams::default();
    let mut scaling = SteepestDescentScaling::TwoNorm;
    if let Some(newton) = direction_list.sublist("Newton")? {
        newton.check_keys_strict(&[
            "Linear Solver",
            "Forcing Term Method",
            "Forcing Term Initial Tolerance",
            "Forcing Term Minimum Tolerance",
            "Forcing Term Maximum Tolerance",
            "Forcing Term Alpha",
            "Forcing Term Gamma",
            "Rescue Bad Newton Solve",
        ])?;
        if let Some(f) = newton.choice(
            "Forcing Term Method",
            "forcing term method",
            &["Constant", "Type 1", "Type 2"],
        )? && f != "Constant"
        {
            return Err(DeckError::unsupported(
                newton.span_of("Forcing Term Method"),
                f,
                "the linear tolerance is the constant \"Tolerance\" (\"Constant\", NOX's default)",
            ));
        }
        for key in [
            "Forcing Term Initial Tolerance",
            "Forcing Term Minimum Tolerance",
            "Forcing Term Maximum Tolerance",
            "Forcing Term Alpha",
            "Forcing Term Gamma",
        ] {
            newton.f64(key)?;
        }
        rescue_bad_newton_solve = newton.bool("Rescue Bad Newton Solve")?.unwrap_or(true);
        if method == "Newton" {
            linear = linear_solver(newton.sublist("Linear Solver")?)?;
        } else {
            linear_solver(newton.sublist("Linear Solver")?)?;
        }
    }
    if let Some(sd) = direction_list.sublist("Steepest Descent")? {
        sd.check_keys_strict(&["Scaling Type"])?;
        scaling = match sd.choice(
            "Scaling Type",
            "steepest-descent scaling",
            &["2-Norm", "F 2-Norm", "Quadratic Model Min", "None"],
        )? {
            Some("F 2-Norm") => SteepestDescentScaling::FTwoNorm,
            Some("Quadratic Model Min") => SteepestDescentScaling::QuadraticModelMin,
            Some("None") => SteepestDescentScaling::None,
            _ => SteepestDescentScaling::TwoNorm,
        };
    }
    if let Some(cg) = direction_list.sublist("Nonlinear CG")? {
        cg.check_keys_strict(&[
            "Restart Frequency",
            "Precondition",
            "Orthogonalize",
            "Update Jacobian",
            "Linear Solver",
        ])?;
        nlcg.restart_frequency = positive_int(cg, "Restart Frequency", 10)?;
        nlcg.update_jacobian = positive_int(cg, "Update Jacobian", 1)?;
        nlcg.precondition =
            cg.choice("Precondition", "precondition switch", &["On", "Off"])? == Some("On");
        if cg.choice(
            "Orthogonalize",
            "orthogonalization",
            &["Fletcher-Reeves", "Polak-Ribiere"],
        )? == Some("Polak-Ribiere")
        {
            nlcg.orthogonalize = Orthogonalize::PolakRibiere;
        }
        let l = linear_solver(cg.sublist("Linear Solver")?)?;
        nlcg.preconditioner_iterations = l.aztec_iterations;
        if method == "NonlinearCG" {
            linear = l;
        }
    }
    let direction = match method {
        "Newton" => Direction::Newton,
        "Steepest Descent" => Direction::SteepestDescent(scaling),
        "NonlinearCG" => Direction::NonlinearCg(nlcg),
        "User Defined" => {
            return Err(DeckError::invalid(
                direction_list.span_of("Method"),
                "Method",
                "\"User Defined\" needs a C++ direction factory object, which a deck cannot give \
                 (NOX rejects it without one)",
            ));
        }
        other => {
            return Err(DeckError::unsupported(
                direction_list.span_of("Method"),
                other,
                "direction not implemented; this build has \"Newton\", \"Steepest Descent\" and \
                 \"NonlinearCG\"",
            ));
        }
    };
    let jacobian = linear.jacobian;
    let preconditioner = match (method, linear.preconditioner, jacobian) {
        (_, None | Some("None"), _) => Preconditioner::None,
        ("NonlinearCG", Some("AztecOO"), JacobianOperator::Assembled) => Preconditioner::Block3x3,
        ("NonlinearCG", Some(p), _) | ("Steepest Descent", Some(p), _) => {
            return Err(DeckError::unsupported(
                direction_list.span_of("Method"),
                &format!("{method} with Preconditioner: {p}"),
                "with the NonlinearCG direction the preconditioner is \"AztecOO\" on the \
                 assembled Jacobian or \"None\"; Steepest Descent takes none",
            ));
        }
        (_, Some("AztecOO"), JacobianOperator::Assembled) => Preconditioner::Block3x3,
        (_, Some("User Defined" | "AztecOO"), JacobianOperator::MatrixFree) => {
            match peridigm_preconditioner {
                Some("Block 3x3") => Preconditioner::Block3x3,
                Some("None") => Preconditioner::None,
                _ => Preconditioner::FullTangent,
            }
        }
        (_, Some(p), _) => {
            return Err(DeckError::invalid(
                direction_list.span_of("Method"),
                "Preconditioner",
                format!(
                    "\"{p}\" does not go with this Jacobian operator: use \"AztecOO\" with \
                     an assembled Jacobian, \"User Defined\" with \"Matrix-Free\" (the \
                     Peridigm Preconditioner), or \"None\""
                ),
            ));
        }
    };
    if jacobian == JacobianOperator::MatrixFree && method != "Newton" {
        return Err(DeckError::unsupported(
            direction_list.span_of("Method"),
            &format!("{method} with Jacobian Operator: Matrix-Free"),
            "only the Newton direction runs matrix-free",
        ));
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
    if trust_region_based && method != "Newton" {
        return Err(DeckError::unsupported(
            direction_list.span_of("Method"),
            &format!("Inexact Trust Region Based with Direction: {method}"),
            "the trust-region solver's inner direction is Newton",
        ));
    }
    let line_search = line_search(list)?;
    Ok(NoxParams {
        times,
        nonlinear_solver,
        max_iterations: positive_int(list, "Max Solver Iterations", 50)?,
        tolerance,
        jacobian,
        preconditioner,
        line_search,
        direction,
        rescue_bad_newton_solve,
        linear_tolerance: linear.tolerance,
        linear_max_iterations: linear.max_iterations,
        krylov_size: linear.krylov_size,
        max_age_of_prec: positive_int(list, "Max Age Of Prec", 200)?,
        initialize_predictor: switches.initialize_predictor,
    })
}
