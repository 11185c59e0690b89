//! `NOXQuasiStatic` of a `Multiphysics: 1` run: NOX's load-stepped solve over four unknowns per
//! point, the displacement and the fluid pressure (Peridigm `src/core/Peridigm.cpp`,
//! `executeNOXQuasiStatic` and `evaluateNOX` with `analysisHasMultiphysics`).
//!
//! Per load step the unknown is the increment x = (Δu, ΔU) beyond the prescribed increments,
//! which are added to (u, U) first (v_BC = Δu_BC/Δt, V_BC = ΔU_BC/Δt, upstream's
//! `noxVelocityAtDOFWithKinematicBC` / `noxPressureVAtDOFWithKinematicBC`); the initial guess is
//! the previous step's rates times Δt. F(x) = ((f + b)V, Flux_Density·V) at y = X + u + Δu,
//! Y = U + ΔU, v = Δu/Δt + v_BC, V = ΔU/Δt + V_BC, with the prescribed rows (displacement and
//! pressure) zeroed: the residual of the multiphysics QuasiStatic
//! (`super::multiphysics_quasi_static::residual`), evaluated afresh every time.
//!
//! Upstream's multiphysics `evaluateNOX` differs in two ways that this module does not copy:
//! it adds each block's force and flux into the `force` and `fluidFlow` vectors
//! (`force->Update(1.0, *scratch, 1.0)`, `fluidFlow->Update(1.0, *scalarScratch, 1.0)`) without
//! zeroing them first (only `unknownsForce` is zeroed), so every evaluation adds the previous
//! one's totals and F is not a function of x; and it leaves the body force out of the residual
//! (`(*residual)[i] = (*unknownsForce)[i]*(*volume)[...]`), which its plain branch includes.
//!
//! The Jacobian is the analytic 4×4-block tangent (`super::multiphysics_tangent`; Peridigm's
//! is Sacado's AD of the same residual) with the prescribed rows and columns replaced by the
//! identity. The directions and line searches are NOX's, as for the plain solve
//! (`super::nox_quasi_static`, sharing `super::nox_directions`):
//! - `Newton` on the assembled tangent: J d = −F by sparse LU (NOX: GMRES to `Tolerance`,
//!   preconditioned by that tangent, so `Peridigm Preconditioner` does not change it);
//! - `Newton` with `Jacobian Operator: Matrix-Free`: GMRES to `Tolerance` on directional
//!   differences of F, preconditioned by the tangent's LU (`Full Tangent`), by the inverses of
//!   every point's 4×4 diagonal block (`Block 3x3`: the point's block of the 4-unknown layout,
//!   u and U together) or not at all (`None`), rebuilt after `Max Age Of Prec` directions;
//! - `Steepest Descent`: −s JᵀF, every `Scaling Type`;
//! - `NonlinearCG`: Fletcher–Reeves or Polak–Ribière on M⁻¹F, M the tangent (its LU, or
//!   `AztecOO Preconditioner Iterations` GMRES steps with the 4×4 block Jacobi inside, as
//!   `Preconditioner: AztecOO`), reassembled every `Update Jacobian` iterations of a step;
//! - step lengths `Full Step`, `Backtrack`, `Polynomial` (`nox_quasi_static::step_length`) or
//!   the one-step `NonlinearCG` search; or `Nonlinear Solver: "Inexact Trust Region Based"`,
//!   NOX's dogleg (`super::trust_region`) on the assembled tangent.
//!
//! Converged when ‖F‖₂ ≤ tolerance, a relative tolerance scaled by the reaction ‖(fV, FV)‖₂
//! over the prescribed rows at x = 0; otherwise the run fails, as in Peridigm.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};

use super::iteration_observer::Stepping::Load;
use super::multiphysics_quasi_static::{pressure_increments, reaction_norm, residual};
use super::multiphysics_tangent::{Block4, Matrix4, NegatedFactors};
use super::newton;
use super::nonlinear_cg::NonlinearCg;
use super::nox_directions;
use super::nox_quasi_static::{
    Direction, JacobianOperator, LineSearch, NonlinearSolver, NoxError, NoxParams, Preconditioner,
    StepReport, check_converged, step_length,
};
use super::quasi_static::Tolerance;
use super::sparse::{self, BlockPattern};
use super::trust_region::{InexactTrustRegion, NonlinearProblem, TrustRegionError};
use crate::bc::BoundaryConditions;
use crate::bc::fluid_pressure;
use crate::material::multiphysics_elastic::FluidPressure;

/// The load step's F(x) = 0 over the 4-unknown layout (4i + c: u_x, u_y, u_z, U of point i).
struct Problem<'a> {
    prescribed: &'a [bool],
    /// (v_BC, V_BC) in the 4-unknown layout.
    base_rate: &'a [f64],
    dt: f64,
    r: Vec<f64>,
}

impl Problem<'_> {
    /// F(x) into `self.r`; returns ‖F‖₂ (∞ if not finite).
    fn eval(&mut self, world: &mut World, x: &[f64]) -> f64 {
        let dt = self.dt;
        let rate = |i: usize| self.base_rate[i] + if dt > 0.0 { x[i] / dt } else { 0.0 };
        world.resource_scope(|world, mut kin: Mut<Kinematics>| {
            let points = world.resource::<PointData>();
            for i in 0..points.len() {
                let dx = DVec3::new(x[4 * i], x[4 * i + 1], x[4 * i + 2]);
                kin.current[i] = points.reference[i] + kin.displacement[i] + dx;
                kin.velocity[i] = DVec3::new(rate(4 * i), rate(4 * i + 1), rate(4 * i + 2));
            }
        });
        {
            let mut fluid = world.resource_mut::<FluidPressure>();
            let fluid = &mut *fluid;
            for i in 0..fluid.u.len() {
                fluid.y[i] = fluid.u[i] + x[4 * i + 3];
                fluid.v[i] = rate(4 * i + 3);
            }
        }
        super::model_host::evaluate_model(world);
        residual(world, self.prescribed, &mut self.r);
        let n = sparse::norm2(&self.r);
        if n.is_finite() { n } else { f64::INFINITY }
    }
}

/// J d = −F by sparse LU at the state last evaluated.
fn newton_direction(
    world: &mut World,
    pattern: &std::sync::Arc<BlockPattern>,
    prescribed: &[bool],
    f: &[f64],
) -> Result<Vec<f64>, String> {
    let j = super::model_host::assemble_multiphysics(world, pattern);
    let _timed = crate::timing::Phase::LinearSolve.start();
    // (−J) d = F.
    j.solve_negated(prescribed, &vec![0.0; f.len()], f)
        .map_err(|e| e.to_string())
}

/// A preconditioner built from the assembled tangent, z ≈ J⁻¹ r.
enum Prec4 {
    /// `Block 3x3`: the inverses of every point's 4×4 diagonal block.
    Block(Vec<Block4>),
    /// `Full Tangent`: the tangent's sparse LU (of −J).
    Lu(Box<NegatedFactors>),
}

impl Prec4 {
    /// `None` for `Preconditioner::None`.
    fn new(j: &Matrix4, prescribed: &[bool], kind: Preconditioner) -> Result<Option<Self>, String> {
        Ok(match kind {
            Preconditioner::None => None,
            Preconditioner::Block3x3 => Some(Prec4::Block(j.diagonal_block_inverses(prescribed))),
            Preconditioner::FullTangent => Some(Prec4::Lu(Box::new(
                j.factor_negated(prescribed, &vec![0.0; prescribed.len()])
                    .map_err(|e| format!("the preconditioner's factorisation failed: {e}"))?,
            ))),
        })
    }

    fn apply(&self, r: &[f64], z: &mut [f64]) {
        match self {
            Prec4::Block(inverses) => {
                for (i, m) in inverses.iter().enumerate() {
                    let ri = &r[4 * i..4 * i + 4];
                    for (row, zr) in z[4 * i..4 * i + 4].iter_mut().enumerate() {
                        *zr = (0..4).map(|c| m[row][c] * ri[c]).sum();
                    }
                }
            }
            // J z = r as (−J) z = −r; a failed solve leaves NaN for GMRES to report.
            Prec4::Lu(lu) => {
                let neg: Vec<f64> = r.iter().map(|v| -v).collect();
                match lu.solve(&neg) {
                    Ok(sol) => z.copy_from_slice(&sol),
                    Err(_) => z.fill(f64::NAN),
                }
            }
        }
    }
}

/// z ≈ J⁻¹ r with `prec`, the identity without one.
fn precondition(prec: Option<&Prec4>, r: &[f64], z: &mut [f64]) {
    match prec {
        Some(p) => p.apply(r, z),
        None => z.copy_from_slice(r),
    }
}

/// What a load step's line-search iterations keep from one iteration to the next.
struct Directions {
    /// The matrix-free Newton direction's preconditioner and its age (over the whole run,
    /// as NOX's `Max Age Of Prec` reuse).
    prec: Option<Prec4>,
    prec_age: u32,
    /// The NonlinearCG direction's previous directions (this load step's).
    nlcg: Option<NonlinearCg>,
    /// The NonlinearCG direction's tangent and preconditioner, kept for `Update Jacobian`
    /// iterations.
    nlcg_tangent: Option<(Matrix4, Option<Prec4>)>,
    work: Vec<f64>,
}

/// The direction of `params.direction` at x (the world evaluated there, F(x) = `f0`).
fn direction(
    world: &mut World,
    pb: &mut Problem<'_>,
    pattern: &std::sync::Arc<BlockPattern>,
    params: &NoxParams,
    state: &mut Directions,
    (iteration, x, f0): (u32, &[f64], &[f64]),
) -> Result<Vec<f64>, String> {
    let prescribed = pb.prescribed;
    match params.direction {
        Direction::Newton if params.jacobian == JacobianOperator::Assembled => {
            newton_direction(world, pattern, prescribed, f0)
        }
        Direction::Newton => {
            if params.preconditioner != Preconditioner::None
                && (state.prec.is_none() || state.prec_age >= params.max_age_of_prec)
            {
                let j = super::model_host::assemble_multiphysics(world, pattern);
                state.prec = Prec4::new(&j, prescribed, params.preconditioner)?;
                state.prec_age = 0;
            }
            state.prec_age += 1;
            let x_norm = sparse::norm2(x);
            let rhs: Vec<f64> = f0.iter().map(|v| -v).collect();
            let mut d = vec![0.0; f0.len()];
            let prec = state.prec.as_ref();
            let solved = sparse::gmres(
                &mut |v, o| {
                    nox_directions::matrix_free_product(v, x_norm, f0, o, &mut |delta, out| {
                        let xp: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + delta * b).collect();
                        pb.eval(world, &xp);
                        out.copy_from_slice(&pb.r);
                    });
                },
                &|r, z| precondition(prec, r, z),
                &rhs,
                &mut d,
                params.linear_tolerance,
                params.krylov_size,
                params.linear_max_iterations,
                &mut state.work,
            );
            nox_directions::newton_solve_outcome(solved, params.rescue_bad_newton_solve)?;
            Ok(d)
        }
        Direction::SteepestDescent(scaling) => {
            let j = super::model_host::assemble_multiphysics(world, pattern);
            Ok(nox_directions::steepest_descent(
                scaling,
                f0,
                &|v, o| j.multiply(prescribed, v, o, false),
                &|v, o| j.multiply(prescribed, v, o, true),
            ))
        }
        Direction::NonlinearCg(p) => {
            let mut z = f0.to_vec();
            if p.precondition {
                // Reassembled on every `Update Jacobian`-th iteration of the load step, as
                // Peridigm's `m_noxTriggerJacobianUpdate`.
                if state.nlcg_tangent.is_none()
                    || iteration.is_multiple_of(p.update_jacobian.max(1))
                {
                    let j = super::model_host::assemble_multiphysics(world, pattern);
                    let prec = Prec4::new(&j, prescribed, params.preconditioner)?;
                    state.nlcg_tangent = Some((j, prec));
                }
                let (j, prec) = state
                    .nlcg_tangent
                    .as_ref()
                    .expect("invariant: assembled just above when absent");
                match params.preconditioner {
                    Preconditioner::None => {}
                    // `AztecOO`: GMRES steps on J z = F with the block Jacobi inside.
                    Preconditioner::Block3x3 => {
                        z = nox_directions::aztec_operator(
                            &mut |v, o| j.multiply(prescribed, v, o, false),
                            &|r, o| precondition(prec.as_ref(), r, o),
                            f0,
                            params.krylov_size,
                            p.preconditioner_iterations,
                            &mut state.work,
                        )?;
                    }
                    Preconditioner::FullTangent => precondition(prec.as_ref(), f0, &mut z),
                }
            }
            Ok(state
                .nlcg
                .get_or_insert_with(|| NonlinearCg::new(p))
                .direction(iteration, f0, &z))
        }
    }
}

/// The load step as [`NonlinearProblem`] for the trust-region method.
struct WorldProblem<'a, 'b> {
    world: &'a mut World,
    pb: &'a mut Problem<'b>,
    pattern: &'a std::sync::Arc<BlockPattern>,
    tangent: Option<Matrix4>,
}

impl WorldProblem<'_, '_> {
    fn tangent(&self) -> &Matrix4 {
        self.tangent
            .as_ref()
            .expect("invariant: linearize comes before every Jacobian product")
    }
}

impl NonlinearProblem for WorldProblem<'_, '_> {
    fn residual(&mut self, x: &[f64], f: &mut [f64]) -> f64 {
        let norm = self.pb.eval(self.world, x);
        f.copy_from_slice(&self.pb.r);
        norm
    }

    fn linearize(&mut self, _x: &[f64]) -> Result<(), TrustRegionError> {
        // The world was last evaluated at x (the trust-region method's invariant).
        self.tangent = Some(super::model_host::assemble_multiphysics(
            self.world,
            self.pattern,
        ));
        Ok(())
    }

    fn apply_jacobian(&mut self, v: &[f64], out: &mut [f64]) {
        self.tangent().multiply(self.pb.prescribed, v, out, false);
    }

    fn apply_jacobian_transpose(&mut self, v: &[f64], out: &mut [f64]) {
        self.tangent().multiply(self.pb.prescribed, v, out, true);
    }

    fn solve(
        &mut self,
        rhs: &[f64],
        _tolerance: f64,
        d: &mut [f64],
    ) -> Result<(), TrustRegionError> {
        // J d = rhs as (−J) d = −rhs, solved exactly (tighter than any forcing term).
        let neg: Vec<f64> = rhs.iter().map(|v| -v).collect();
        let _timed = crate::timing::Phase::LinearSolve.start();
        let sol = self
            .tangent()
            .solve_negated(self.pb.prescribed, &vec![0.0; rhs.len()], &neg)
            .map_err(|e| TrustRegionError::Linear(e.to_string()))?;
        d.copy_from_slice(&sol);
        Ok(())
    }
}

/// The multiphysics counterpart of `nox_quasi_static::run` (same arguments and outcomes; see
/// the module docs).
///
/// # Errors
/// As `nox_quasi_static::run`.
pub fn run<E>(
    world: &mut World,
    params: &NoxParams,
    previous_velocity: &[DVec3],
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
) -> Result<u64, NoxError<E>> {
    let n = world.resource::<PointData>().len();
    let displacement_mask = newton::prescribed_mask(world);
    let pressure_mask = fluid_pressure::prescribed_mask(world.resource::<BoundaryConditions>(), n);
    let prescribed: Vec<bool> = (0..4 * n)
        .map(|k| {
            let (i, c) = (k / 4, k % 4);
            if c == 3 {
                pressure_mask[i]
            } else {
                displacement_mask[3 * i + c]
            }
        })
        .collect();
    let pattern = std::sync::Arc::new(super::tangent::pattern_of(world));
    // The previous step's rates (v, V), the next step's initial guess times Δt.
    let mut predictor = vec![0.0; 4 * n];
    if params.initialize_predictor && previous_velocity.len() == n {
        for (i, v) in previous_velocity.iter().enumerate() {
            predictor[4 * i..4 * i + 3].copy_from_slice(&v.to_array());
        }
    }
    let mut directions = Directions {
        prec: None,
        prec_age: 0,
        nlcg: None,
        nlcg_tangent: None,
        work: Vec::new(),
    };
    for (k, w) in params.times.windows(2).enumerate() {
        let step = k as u64 + 1;
        let (t_prev, t) = (w[0], w[1]);
        let dt = t - t_prev;
        let rate = |d: f64| if dt > 0.0 { d / dt } else { 0.0 };
        newton::set_time(world, t, t_prev, step);
        let du_bc = newton::prescribed_increments(world, t, t_prev);
        let dp_bc = pressure_increments(world, t, t_prev);
        newton::apply_body_force(world, t);
        newton::apply_prescribed_temperature(world, t, t_prev);
        let mut base_rate = vec![0.0; 4 * n];
        {
            let mut kin = world.resource_mut::<Kinematics>();
            for (i, d) in du_bc.iter().enumerate() {
                kin.displacement[i] += *d;
                for c in 0..3 {
                    base_rate[4 * i + c] = rate(d[c]);
                }
            }
        }
        {
            let mut fluid = world.resource_mut::<FluidPressure>();
            for (i, d) in dp_bc.iter().enumerate() {
                fluid.u[i] += d;
                base_rate[4 * i + 3] = rate(*d);
            }
        }
        let mut pb = Problem {
            prescribed: &prescribed,
            base_rate: &base_rate,
            dt,
            r: Vec::with_capacity(4 * n),
        };
        pb.eval(world, &vec![0.0; 4 * n]);
        let tolerance = match params.tolerance {
            Tolerance::Absolute(a) => a,
            Tolerance::Relative(r) => r * reaction_norm(world, &prescribed),
        };
        let mut x: Vec<f64> = predictor
            .iter()
            .zip(&prescribed)
            .map(|(&v, &fixed)| if fixed { 0.0 } else { v * dt })
            .collect();
        let mut norm = pb.eval(world, &x);
        let mut iteration = 0;
        let mut detail = None;
        super::iteration_observer::report(Load, step, 0, norm, tolerance);
        match params.nonlinear_solver {
            NonlinearSolver::InexactTrustRegion(tr_params) => {
                let mut tr = InexactTrustRegion::new(tr_params, params.linear_tolerance);
                let mut f = pb.r.clone();
                let mut problem = WorldProblem {
                    world: &mut *world,
                    pb: &mut pb,
                    pattern: &pattern,
                    tangent: None,
                };
                while norm > tolerance && iteration < params.max_iterations {
                    match tr.iterate(&mut problem, &mut x, &mut f) {
                        Ok(outer) => norm = outer.norm,
                        Err(e) => {
                            detail = Some(e.to_string());
                            break;
                        }
                    }
                    iteration += 1;
                    super::iteration_observer::report(Load, step, iteration, norm, tolerance);
                }
            }
            NonlinearSolver::LineSearchBased => {
                // NonlinearCG's history is this load step's (NOX builds a solver per step).
                directions.nlcg = None;
                directions.nlcg_tangent = None;
                while norm > tolerance && iteration < params.max_iterations {
                    let f0 = pb.r.clone();
                    let d = match direction(
                        world,
                        &mut pb,
                        &pattern,
                        params,
                        &mut directions,
                        (iteration, &x, &f0),
                    ) {
                        Ok(d) => d,
                        Err(why) => {
                            detail = Some(why);
                            break;
                        }
                    };
                    let alpha = if params.line_search == LineSearch::NonlinearCg {
                        let x_norm = sparse::norm2(&x);
                        nox_directions::nonlinear_cg_step(x_norm, &f0, &d, &mut |eta, out| {
                            let xp: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + eta * b).collect();
                            pb.eval(world, &xp);
                            out.copy_from_slice(&pb.r);
                        })
                    } else {
                        step_length(&params.line_search, norm, &mut |alpha| {
                            let xn: Vec<f64> =
                                x.iter().zip(&d).map(|(a, b)| a + alpha * b).collect();
                            pb.eval(world, &xn)
                        })
                    };
                    for (a, b) in x.iter_mut().zip(&d) {
                        *a += alpha * b;
                    }
                    norm = pb.eval(world, &x);
                    iteration += 1;
                    super::iteration_observer::report(Load, step, iteration, norm, tolerance);
                }
            }
        }
        let report = StepReport {
            step,
            time: t,
            iterations: iteration,
            residual: norm,
            tolerance,
        };
        check_converged(world, &report, detail)?;
        // Accept: (u, U) += x, the rates (x/Δt + the prescribed rates) the next guess.
        for (k, p) in predictor.iter_mut().enumerate() {
            *p = rate(x[k]) + base_rate[k];
        }
        {
            let mut kin = world.resource_mut::<Kinematics>();
            for i in 0..n {
                kin.displacement[i] += DVec3::new(x[4 * i], x[4 * i + 1], x[4 * i + 2]);
                kin.velocity[i] =
                    DVec3::new(predictor[4 * i], predictor[4 * i + 1], predictor[4 * i + 2]);
            }
        }
        {
            let mut fluid = world.resource_mut::<FluidPressure>();
            let fluid = &mut *fluid;
            for i in 0..n {
                fluid.u[i] += x[4 * i + 3];
                fluid.y[i] = fluid.u[i];
                fluid.v[i] = predictor[4 * i + 3];
            }
        }
        on_step(world, &report).map_err(NoxError::Callback)?;
        super::model_host::accept_step(world);
    }
    Ok(params.times.len().saturating_sub(1) as u64)
}
