//! What the plain (`nox_quasi_static`) and the multiphysics (`multiphysics_nox`)
//! `NOXQuasiStatic` solves share of NOX's directions and line searches, whatever their unknowns
//! (three or four per point) and their tangent's blocks:
//! - the matrix-free Jacobian product (`NOX_Epetra_MatrixFree.C`),
//! - the end of a Newton direction's linear solve (`NOX_Direction_Newton.C`),
//! - the `Steepest Descent` direction (`NOX_Direction_SteepestDescent.C`),
//! - the `AztecOO` preconditioner of a `NonlinearCG` direction (NOX's `AztecOO_Operator`),
//! - the `NonlinearCG` line search's one step (`NOX_LineSearch_NonlinearCG.C`).
use super::nonlinear_cg;
use super::nox_quasi_static::SteepestDescentScaling;
use super::sparse::{self, LinearSolveError};

/// out = J v ≈ (F(x + δv) − F(x))/δ with NOX's δ = λ(λ + ‖x‖/‖v‖), λ = 10⁻⁶, but never a
/// perturbation ‖δv‖ below λ² (NOX's own size for x = 0 and a unit v): a preconditioned v can
/// be tiny, and then NOX's δv vanishes in rounding. `f0` is F(x); `residual_at(δ, out)` writes
/// F(x + δv) into `out`.
pub(super) fn matrix_free_product(
    v: &[f64],
    x_norm: f64,
    f0: &[f64],
    out: &mut [f64],
    residual_at: &mut dyn FnMut(f64, &mut [f64]),
) {
    let vn = sparse::norm2(v);
    if vn == 0.0 {
        out.fill(0.0);
        return;
    }
    let lambda = 1.0e-6;
    let delta = (lambda * (lambda + x_norm / vn)).max(lambda * lambda / vn);
    residual_at(delta, out);
    for (o, f) in out.iter_mut().zip(f0) {
        *o = (*o - f) / delta;
    }
}

/// Whether a Newton direction's GMRES outcome ends the nonlinear iteration: a non-finite value
/// always does; a solve that stopped short of its tolerance only with `Rescue Bad Newton
/// Solve: false` (by default NOX goes on with the iterate GMRES reached).
///
/// # Errors
/// The reason the direction fails.
pub(super) fn newton_solve_outcome(
    solved: Result<usize, LinearSolveError>,
    rescue_bad_newton_solve: bool,
) -> Result<(), String> {
    match solved {
        Err(LinearSolveError::NonFinite) => {
            Err("the linear solve produced a non-finite value".to_string())
        }
        Err(e) if !rescue_bad_newton_solve => Err(format!(
            "the Newton linear solve did not converge and \"Rescue Bad Newton Solve\" is false: {e}"
        )),
        _ => Ok(()),
    }
}

/// NOX's steepest-descent direction −s g with g = Jᵀ F, the gradient of ½‖F‖² (NOX
/// `computeGradient`), and s from `Scaling Type`: 1/‖g‖, 1/‖F‖, g·g/‖J g‖² or 1.
pub(super) fn steepest_descent(
    scaling: SteepestDescentScaling,
    f: &[f64],
    mul: &dyn Fn(&[f64], &mut [f64]),
    mul_transposed: &dyn Fn(&[f64], &mut [f64]),
) -> Vec<f64> {
    let mut d = vec![0.0; f.len()];
    mul_transposed(f, &mut d);
    let scale = match scaling {
        SteepestDescentScaling::TwoNorm => 1.0 / sparse::norm2(&d),
        SteepestDescentScaling::FTwoNorm => 1.0 / sparse::norm2(f),
        SteepestDescentScaling::QuadraticModelMin => {
            let mut jg = vec![0.0; f.len()];
            mul(&d, &mut jg);
            sparse::dot(&d, &d) / sparse::dot(&jg, &jg)
        }
        SteepestDescentScaling::None => 1.0,
    };
    for v in &mut d {
        *v *= -scale;
    }
    d
}

/// A `NonlinearCG` direction's `Preconditioner: AztecOO`: `iterations` GMRES steps on J z = F
/// from zero with tolerance 0 (NOX's `AztecOO_Operator`), `inner` the block-Jacobi
/// preconditioner inside.
///
/// # Errors
/// A non-finite value.
pub(super) fn aztec_operator(
    mul: &mut dyn FnMut(&[f64], &mut [f64]),
    inner: &dyn Fn(&[f64], &mut [f64]),
    f: &[f64],
    krylov_size: usize,
    iterations: usize,
    work: &mut Vec<f64>,
) -> Result<Vec<f64>, String> {
    let mut z = vec![0.0; f.len()];
    match sparse::gmres(mul, inner, f, &mut z, 0.0, krylov_size, iterations, work) {
        Err(LinearSolveError::NonFinite) => {
            Err("the preconditioner produced a non-finite value".into())
        }
        _ => Ok(z),
    }
}

/// The `NonlinearCG` line search's step α = −(F·d)/((J d)·d), J d the forward difference
/// (F(x + ηd) − F(x))/η with NOX's η (`nonlinear_cg::perturbation`); `residual_at(η, out)`
/// writes F(x + ηd) into `out`.
pub(super) fn nonlinear_cg_step(
    x_norm: f64,
    f0: &[f64],
    d: &[f64],
    residual_at: &mut dyn FnMut(f64, &mut [f64]),
) -> f64 {
    let eta = nonlinear_cg::perturbation(x_norm, sparse::norm2(d));
    let mut jd = vec![0.0; f0.len()];
    residual_at(eta, &mut jd);
    for (j, f) in jd.iter_mut().zip(f0) {
        *j = (*j - f) / eta;
    }
    nonlinear_cg::step_length(f0, d, &jd)
}
