//! `NOXQuasiStatic`: load-stepped, line-search-based inexact Newton for static equilibrium, in
//! the way Peridigm drives Trilinos NOX (`src/core/Peridigm.cpp`, `executeNOXQuasiStatic`,
//! `evaluateNOX`, `computePreconditioner`; spec §6.7).
//!
//! Per load step the unknown is the increment x = Δu, zero on prescribed unknowns: the
//! prescribed increments are added to u first (with v_BC = Δu_BC/Δt), the initial guess is the
//! previous step's velocity times Δt. F(x) = (f + b)V at y = X + u + x, v = x/Δt + v_BC, with
//! prescribed rows zeroed; the Jacobian is the tangent K (spec §6.9, not negated). Newton
//! directions solve J d = −F by GMRES to relative residual `Tolerance` (NOX's 10⁻⁴), with J
//! the assembled tangent or, `Matrix-Free`, the directional difference
//! (F(x + δv) − F(x))/δ, δ = λ(λ + ‖x‖/‖v‖), λ = 10⁻⁶ (NOX `Epetra::MatrixFree`), with
//! ‖δv‖ ≥ λ² so that preconditioned (small) vectors still probe above rounding. The step
//! length is full (`Full Step`), halved (`Backtrack`), or from the `Polynomial` line search
//! (Armijo sufficient decrease with quadratic interpolation, clamped to [0.1, 0.5] of the
//! previous length; NOX's defaults). Converged when ‖F‖₂ ≤ tolerance, relative tolerances
//! multiplied by the reaction ‖fV‖₂ at y = X + u; otherwise the run fails (as in Peridigm).
//! `Nonlinear Solver: "Inexact Trust Region Based"` replaces the line search by NOX's inexact
//! trust-region dogleg (`trust_region`) on the assembled tangent, one outer iteration per
//! nonlinear iteration. Newton directions carry no rigid motion that the prescribed
//! displacements leave free (`rigid_modes`), as Peridigm's Krylov solves from zero do not.
//!
//! Preconditioners: `Peridigm Preconditioner: "Full Tangent"` (default) preconditions with the
//! assembled tangent (its sparse LU; an inner block-Jacobi CG solve above
//! `sparse::DIRECT_LIMIT` unknowns), `"Block 3x3"` with the inverses of its
//! 3×3 diagonal blocks, `"None"` not at all; the `AztecOO` preconditioner of an assembled
//! Newton solve is block Jacobi here (AztecOO's incomplete factorisations are not reproduced).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::Kinematics;

use super::NonlinearSolverIterations;
use super::iteration_observer::Stepping::Load;
use super::newton::{self, TangentCache};
use super::nonlinear_cg::{NonlinearCg, NonlinearCgParams};
use super::nox_directions;
use super::quasi_static::Tolerance;
use super::rigid_modes::FreeRigidModes;
use super::sparse::{self, BlockJacobi, BlockMatrix, LuFactors};
use super::trust_region::{
    InexactTrustRegion, NonlinearProblem, TrustRegionError, TrustRegionParams,
};
use crate::status::RunStatus;

/// How the Newton direction's linear system is formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JacobianOperator {
    /// The assembled tangent.
    Assembled,
    /// Jacobian-free directional differences of F.
    MatrixFree,
}

/// The preconditioner of the GMRES solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preconditioner {
    /// None.
    None,
    /// Inverses of the 3×3 diagonal blocks of the tangent.
    Block3x3,
    /// The full tangent (solved by inner CG).
    FullTangent,
}

/// Step-length rules (NOX's `Line Search` list, `NOX_LineSearch_*.C`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineSearch {
    /// α = the `Full Step` sublist's `Full Step` (1).
    FullStep(f64),
    /// From `Default Step`, multiplied by `Reduction Factor` until ‖F‖ decreases
    /// (`NOX_LineSearch_Backtrack.C`).
    Backtrack(BacktrackParams),
    /// Armijo with quadratic interpolation.
    Polynomial(PolynomialParams),
    /// NOX's single-step NonlinearCG line search (`nonlinear_cg::step_length`).
    NonlinearCg,
}

/// The `Backtrack` sublist, NOX's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BacktrackParams {
    /// `Default Step` (1).
    pub default_step: f64,
    /// `Minimum Step` (10⁻¹²).
    pub minimum_step: f64,
    /// `Recovery Step` (the default step): taken when the search fails.
    pub recovery_step: f64,
    /// `Max Iters` (100).
    pub max_iters: u32,
    /// `Reduction Factor` (0.5).
    pub reduction_factor: f64,
}

impl Default for BacktrackParams {
    fn default() -> Self {
        Self {
            default_step: 1.0,
            minimum_step: 1.0e-12,
            recovery_step: 1.0,
            max_iters: 100,
            reduction_factor: 0.5,
        }
    }
}

/// The `Polynomial` sublist's settings that this search reads, NOX's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolynomialParams {
    /// `Default Step` (1).
    pub default_step: f64,
    /// `Minimum Step` (10⁻¹²).
    pub minimum_step: f64,
    /// `Max Iters` (100).
    pub max_iters: u32,
    /// `Alpha Factor` (10⁻⁴): the Armijo constant.
    pub alpha_factor: f64,
    /// `Min Bounds Factor` (0.1).
    pub min_bounds_factor: f64,
    /// `Max Bounds Factor` (0.5).
    pub max_bounds_factor: f64,
}

impl Default for PolynomialParams {
    fn default() -> Self {
        Self {
            default_step: 1.0,
            minimum_step: 1.0e-12,
            max_iters: 100,
            alpha_factor: 1.0e-4,
            min_bounds_factor: 0.1,
            max_bounds_factor: 0.5,
        }
    }
}

/// `Scaling Type` of NOX's `Steepest Descent` direction (`NOX_Direction_SteepestDescent.C`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SteepestDescentScaling {
    /// `2-Norm` (NOX's default): −g/‖g‖.
    TwoNorm,
    /// `F 2-Norm`: −g/‖F‖.
    FTwoNorm,
    /// `Quadratic Model Min`: −(g·g/‖Jg‖²) g.
    QuadraticModelMin,
    /// `None`: −g.
    None,
}

/// NOX's `Direction` `Method`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Direction {
    /// `Newton`: J d = −F by GMRES.
    Newton,
    /// `Steepest Descent`: the gradient g = JᵀF of ½‖F‖², scaled.
    SteepestDescent(SteepestDescentScaling),
    /// `NonlinearCG` (`nonlinear_cg`).
    NonlinearCg(NonlinearCgParams),
}

/// NOX's `Nonlinear Solver`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NonlinearSolver {
    /// `Line Search Based`: Newton directions and the `Line Search` step length.
    LineSearchBased,
    /// `Inexact Trust Region Based` (`trust_region`), with its `Trust Region` settings;
    /// needs the assembled Jacobian (its Cauchy step uses Jᵀ).
    InexactTrustRegion(TrustRegionParams),
}

/// Settings of a `NOXQuasiStatic` list.
#[derive(Debug, Clone, PartialEq)]
pub struct NoxParams {
    /// t₀ … t_N.
    pub times: Vec<f64>,
    /// `Nonlinear Solver` (`Line Search Based`).
    pub nonlinear_solver: NonlinearSolver,
    /// `Max Solver Iterations` (50).
    pub max_iterations: u32,
    /// `Relative Tolerance` (10⁻⁶) or `Absolute Tolerance`.
    pub tolerance: Tolerance,
    /// The Jacobian operator.
    pub jacobian: JacobianOperator,
    /// The preconditioner.
    pub preconditioner: Preconditioner,
    /// The line search.
    pub line_search: LineSearch,
    /// The direction (`Line Search Based` only).
    pub direction: Direction,
    /// `Rescue Bad Newton Solve` (true): go on with a Newton direction whose linear solve
    /// stopped short of its tolerance; false ends the solve there.
    pub rescue_bad_newton_solve: bool,
    /// GMRES relative tolerance (`Tolerance`, 10⁻⁴).
    pub linear_tolerance: f64,
    /// GMRES iterations (`Max Iterations`, 400).
    pub linear_max_iterations: usize,
    /// GMRES restart (`Size of Krylov Subspace`, 300).
    pub krylov_size: usize,
    /// `Max Age Of Prec` (200): Newton iterations a preconditioner is reused for.
    pub max_age_of_prec: u32,
    /// Solver-level `Initialize Predictor From Previous Solver`.
    pub initialize_predictor: bool,
}

/// One accepted load step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Load step number (1-based).
    pub step: u64,
    /// t_k.
    pub time: f64,
    /// Nonlinear iterations.
    pub iterations: u32,
    /// Final ‖F‖₂.
    pub residual: f64,
    /// Tolerance.
    pub tolerance: f64,
}

/// Why a NOXQuasiStatic run stopped (`residual` is ‖F‖₂; fatal in Peridigm too).
pub type NoxError<E> = super::SolveError<E>;

/// A preconditioner built from the tangent K.
enum Prec {
    /// Inverses of K's 3×3 diagonal blocks.
    Block(BlockJacobi),
    /// K itself, factorised.
    Lu(Box<LuFactors>),
    /// K itself, applied by CG on −K (above the direct-solve size), with block Jacobi as
    /// the fallback.
    Cg(BlockMatrix, BlockJacobi, BlockJacobi),
}

impl Prec {
    fn new(k: BlockMatrix, kind: Preconditioner) -> Self {
        if kind == Preconditioner::FullTangent {
            if k.dim() <= sparse::DIRECT_LIMIT
                && let Ok(lu) = LuFactors::new(&k)
            {
                return Prec::Lu(Box::new(lu));
            }
            let bj = BlockJacobi::new(&k);
            let mut neg = k;
            neg.scale(-1.0);
            let neg_bj = BlockJacobi::new(&neg);
            return Prec::Cg(neg, neg_bj, bj);
        }
        Prec::Block(BlockJacobi::new(&k))
    }

    fn apply(&self, r: &[f64], z: &mut [f64]) {
        match self {
            Prec::Block(bj) => bj.apply(r, z),
            Prec::Lu(lu) => lu.solve(r, z),
            Prec::Cg(neg, neg_bj, bj) => {
                // Solve K z = r as (−K) z = −r.
                let rhs: Vec<f64> = r.iter().map(|v| -v).collect();
                z.fill(0.0);
                if sparse::conjugate_gradient(
                    |v, o| neg.mul_vec(v, o),
                    |a, b| neg_bj.apply(a, b),
                    &rhs,
                    z,
                    1.0e-8,
                    10 * r.len(),
                )
                .is_err()
                {
                    bj.apply(r, z);
                }
            }
        }
    }
}

struct Problem<'a> {
    prescribed: &'a [bool],
    base_velocity: &'a [DVec3],
    dt: f64,
    r: Vec<f64>,
}

impl Problem<'_> {
    /// F(x) into `self.r`; returns ‖F‖₂ (∞ if not finite).
    fn eval(&mut self, world: &mut World, x: &[DVec3]) -> f64 {
        let dt = self.dt;
        world.resource_scope(|world, mut kin: Mut<Kinematics>| {
            let points = world.resource::<components::point::PointData>();
            let kin = &mut *kin;
            for (i, xi) in x.iter().enumerate() {
                kin.current[i] = points.reference[i] + kin.displacement[i] + *xi;
                kin.velocity[i] =
                    self.base_velocity[i] + if dt > 0.0 { x[i] / dt } else { DVec3::ZERO };
            }
        });
        super::model_host::evaluate_model(world);
        newton::residual(world, self.prescribed, &mut self.r);
        let n = sparse::norm2(&self.r);
        if n.is_finite() { n } else { f64::INFINITY }
    }
}

/// The load step's F(x) = 0 as [`NonlinearProblem`] for the trust-region method: F from
/// [`Problem::eval`], J the assembled tangent with the kinematic rows and columns replaced,
/// Newton solves by GMRES with the chosen preconditioner (rebuilt after `Max Age Of Prec`
/// linearisations, as for line search), free rigid modes projected out of the solution.
struct WorldProblem<'a, 'b> {
    world: &'a mut World,
    pb: &'a mut Problem<'b>,
    cache: &'a TangentCache,
    params: &'a NoxParams,
    modes: &'a FreeRigidModes,
    tangent: Option<BlockMatrix>,
    prec: &'a mut Option<Prec>,
    prec_age: &'a mut u32,
    work: &'a mut Vec<f64>,
}

impl WorldProblem<'_, '_> {
    fn tangent(&self) -> &BlockMatrix {
        self.tangent
            .as_ref()
            .expect("invariant: linearize comes before every Jacobian product")
    }
}

impl NonlinearProblem for WorldProblem<'_, '_> {
    fn residual(&mut self, x: &[f64], f: &mut [f64]) -> f64 {
        let xv: Vec<DVec3> = x
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect();
        let norm = self.pb.eval(self.world, &xv);
        f.copy_from_slice(&self.pb.r);
        norm
    }

    fn linearize(&mut self, _x: &[f64]) -> Result<(), TrustRegionError> {
        // The world was last evaluated at x (the trust-region method's invariant).
        let mut kt = self.cache.assemble(self.world, self.pb.dt);
        kt.apply_kinematic_bcs(self.pb.prescribed);
        if self.params.preconditioner != Preconditioner::None
            && (self.prec.is_none() || *self.prec_age >= self.params.max_age_of_prec)
        {
            *self.prec = Some(Prec::new(kt.clone(), self.params.preconditioner));
            *self.prec_age = 0;
        }
        *self.prec_age += 1;
        self.tangent = Some(kt);
        Ok(())
    }

    fn apply_jacobian(&mut self, v: &[f64], out: &mut [f64]) {
        self.tangent().mul_vec(v, out);
    }

    fn apply_jacobian_transpose(&mut self, v: &[f64], out: &mut [f64]) {
        self.tangent().mul_vec_transposed(v, out);
    }

    fn solve(
        &mut self,
        rhs: &[f64],
        tolerance: f64,
        d: &mut [f64],
    ) -> Result<(), TrustRegionError> {
        let kt = self
            .tangent
            .as_ref()
            .expect("invariant: linearize comes before the Newton solve");
        let prec = &*self.prec;
        let kind = self.params.preconditioner;
        let precondition = |r: &[f64], z: &mut [f64]| match prec {
            Some(p) if kind != Preconditioner::None => p.apply(r, z),
            _ => z.copy_from_slice(r),
        };
        // NOX goes on with the iterate GMRES reached when it stops short.
        if let Err(sparse::LinearSolveError::NonFinite) = sparse::gmres(
            &mut |v, o| kt.mul_vec(v, o),
            &precondition,
            rhs,
            d,
            tolerance,
            self.params.krylov_size,
            self.params.linear_max_iterations,
            self.work,
        ) {
            return Err(TrustRegionError::Linear(
                "the linear solve produced a non-finite value".into(),
            ));
        }
        self.modes.project_out(d);
        for (v, p) in d.iter_mut().zip(self.pb.prescribed) {
            if *p {
                *v = 0.0;
            }
        }
        Ok(())
    }
}

/// The Newton direction J d = −F at `x` by GMRES into `d` (zero on entry): J the assembled
/// tangent or, `Matrix-Free`, directional differences of F; the preconditioner rebuilt from
/// the tangent after `Max Age Of Prec` uses. Err with the reason when the solve must end the
/// nonlinear iteration.
#[expect(
    clippy::too_many_arguments,
    reason = "the load step's state, passed apart to keep the borrows disjoint"
)]
fn newton_direction(
    world: &mut World,
    pb: &mut Problem<'_>,
    cache: &TangentCache,
    params: &NoxParams,
    prescribed: &[bool],
    (prec, prec_age): (&mut Option<Prec>, &mut u32),
    x: &[DVec3],
    x_norm: f64,
    d: &mut [f64],
    work: &mut Vec<f64>,
) -> Result<(), String> {
    let dt = pb.dt;
    // The tangent at the current iterate (Newton) or the preconditioner (matrix-free,
    // refreshed after `Max Age Of Prec` iterations).
    let assembled = match params.jacobian {
        JacobianOperator::Assembled => {
            let mut kt = cache.assemble(world, dt);
            kt.apply_kinematic_bcs(prescribed);
            Some(kt)
        }
        JacobianOperator::MatrixFree => None,
    };
    if params.preconditioner != Preconditioner::None
        && (prec.is_none() || *prec_age >= params.max_age_of_prec)
    {
        let kt = match &assembled {
            Some(kt) => kt.clone(),
            None => {
                let mut kt = cache.assemble(world, dt);
                kt.apply_kinematic_bcs(prescribed);
                kt
            }
        };
        *prec = Some(Prec::new(kt, params.preconditioner));
        *prec_age = 0;
    }
    *prec_age += 1;
    let f0 = pb.r.clone();
    let rhs: Vec<f64> = f0.iter().map(|v| -v).collect();
    let prec = &*prec;
    let precondition = |r: &[f64], z: &mut [f64]| match prec {
        Some(p) if params.preconditioner != Preconditioner::None => p.apply(r, z),
        _ => z.copy_from_slice(r),
    };
    let solved = match (&params.jacobian, &assembled) {
        (JacobianOperator::Assembled, Some(kt)) => sparse::gmres(
            &mut |v, o| kt.mul_vec(v, o),
            &precondition,
            &rhs,
            d,
            params.linear_tolerance,
            params.krylov_size,
            params.linear_max_iterations,
            work,
        ),
        _ => {
            let mut jv = |v: &[f64], o: &mut [f64]| {
                nox_directions::matrix_free_product(v, x_norm, &f0, o, &mut |delta, out| {
                    let mut xp = x.to_vec();
                    newton::add_scaled(&mut xp, v, delta);
                    pb.eval(world, &xp);
                    out.copy_from_slice(&pb.r);
                });
            };
            sparse::gmres(
                &mut jv,
                &precondition,
                &rhs,
                d,
                params.linear_tolerance,
                params.krylov_size,
                params.linear_max_iterations,
                work,
            )
        }
    };
    nox_directions::newton_solve_outcome(solved, params.rescue_bad_newton_solve)
}

/// The step length of a `FullStep`, `Backtrack` or `Polynomial` search from an iterate with
/// ‖F‖₂ = `f0_norm` along a direction d, `norm_at(α)` evaluating ‖F(x + αd)‖₂ (the world is
/// left at the last trial). Shared by the plain and the multiphysics NOX solve
/// (`super::multiphysics_nox`); the `NonlinearCg` search needs J d and stays with its caller.
pub(super) fn step_length(
    search: &LineSearch,
    f0_norm: f64,
    norm_at: &mut dyn FnMut(f64) -> f64,
) -> f64 {
    match *search {
        LineSearch::FullStep(step) => step,
        LineSearch::Backtrack(b) => {
            // NOX_LineSearch_Backtrack.C: reduce while ‖F‖ does not decrease or is
            // not finite; on failure take the recovery step.
            let mut alpha = b.default_step;
            let mut nn = norm_at(alpha);
            let mut tries = 1;
            let mut failed = false;
            while nn >= f0_norm || !nn.is_finite() {
                if tries > b.max_iters {
                    failed = true;
                    break;
                }
                alpha *= b.reduction_factor;
                if alpha < b.minimum_step {
                    failed = true;
                    break;
                }
                nn = norm_at(alpha);
                tries += 1;
            }
            if failed { b.recovery_step } else { alpha }
        }
        LineSearch::Polynomial(pp) => {
            // φ(α) = ½‖F(x + αd)‖², φ'(0) ≈ −‖F‖² (the Newton slope).
            let phi0 = 0.5 * f0_norm * f0_norm;
            let slope = -f0_norm * f0_norm;
            let mut alpha = pp.default_step;
            let mut tries = 0;
            loop {
                let nn = norm_at(alpha);
                let phi = 0.5 * nn * nn;
                tries += 1;
                if phi <= phi0 + pp.alpha_factor * alpha * slope
                    || tries >= pp.max_iters
                    || alpha < pp.minimum_step
                {
                    break alpha;
                }
                let q = -slope * alpha * alpha / (2.0 * (phi - phi0 - slope * alpha));
                alpha = if q.is_finite() {
                    q.clamp(pp.min_bounds_factor * alpha, pp.max_bounds_factor * alpha)
                } else {
                    0.5 * alpha
                };
            }
        }
        LineSearch::NonlinearCg => {
            unreachable!("invariant: the NonlinearCG search is its caller's")
        }
    }
}

fn flat(v: &[DVec3]) -> Vec<f64> {
    v.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

/// Runs the load steps, calling `on_step` after each (before the state swap);
/// `previous_velocity` is the velocity the previous solver left (`newton::take_velocity`), the
/// first step's initial guess (times Δt) with `initialize_predictor`.
///
/// # Errors
/// See [`NoxError`].
pub fn run<E>(
    world: &mut World,
    params: &NoxParams,
    previous_velocity: &[DVec3],
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
) -> Result<u64, NoxError<E>> {
    if super::multiphysics_quasi_static::active(world) {
        return super::multiphysics_nox::run(world, params, previous_velocity, on_step);
    }
    let n = world.resource::<components::point::PointData>().len();
    let prescribed = newton::prescribed_mask(world);
    let cache = TangentCache::new(world);
    let mut predictor = if params.initialize_predictor && previous_velocity.len() == n {
        previous_velocity.to_vec()
    } else {
        vec![DVec3::ZERO; n]
    };
    let mut prec: Option<Prec> = None;
    let mut prec_age = 0;
    let mut work = Vec::new();
    for (k, w) in params.times.windows(2).enumerate() {
        let step = k as u64 + 1;
        let (t_prev, t) = (w[0], w[1]);
        let dt = t - t_prev;
        newton::set_time(world, t, t_prev, step);
        let du_bc = newton::prescribed_increments(world, t, t_prev);
        newton::apply_body_force(world, t);
        newton::apply_prescribed_temperature(world, t, t_prev);
        let v_bc: Vec<DVec3> = du_bc
            .iter()
            .map(|d| if dt > 0.0 { *d / dt } else { DVec3::ZERO })
            .collect();
        {
            let mut kin = world.resource_mut::<Kinematics>();
            for (u, d) in kin.displacement.iter_mut().zip(&du_bc) {
                *u += *d;
            }
        }
        let mut pb = Problem {
            prescribed: &prescribed,
            base_velocity: &v_bc,
            dt,
            r: Vec::with_capacity(3 * n),
        };
        let zero = vec![DVec3::ZERO; n];
        pb.eval(world, &zero);
        let tolerance = match params.tolerance {
            Tolerance::Absolute(a) => a,
            Tolerance::Relative(r) => r * newton::reaction_norm(world, &prescribed),
        };
        let mut x: Vec<DVec3> = (0..n)
            .map(|i| {
                let mut v = predictor[i] * dt;
                for c in 0..3 {
                    if prescribed[3 * i + c] {
                        v[c] = 0.0;
                    }
                }
                v
            })
            .collect();
        let mut norm = pb.eval(world, &x);
        let mut iteration = 0;
        let mut detail = None;
        super::iteration_observer::report(Load, step, 0, norm, tolerance);
        let modes = FreeRigidModes::new(
            &world.resource::<components::point::PointData>().reference,
            &prescribed,
        );
        if let NonlinearSolver::InexactTrustRegion(tr_params) = params.nonlinear_solver {
            let mut tr = InexactTrustRegion::new(tr_params, params.linear_tolerance);
            let mut problem = WorldProblem {
                world: &mut *world,
                pb: &mut pb,
                cache: &cache,
                params,
                modes: &modes,
                tangent: None,
                prec: &mut prec,
                prec_age: &mut prec_age,
                work: &mut work,
            };
            let mut xf = flat(&x);
            let mut f = problem.pb.r.clone();
            while norm > tolerance && iteration < params.max_iterations {
                match tr.iterate(&mut problem, &mut xf, &mut f) {
                    Ok(outer) => norm = outer.norm,
                    Err(e) => {
                        detail = Some(e.to_string());
                        break;
                    }
                }
                iteration += 1;
                super::iteration_observer::report(Load, step, iteration, norm, tolerance);
            }
            for (xi, c) in x.iter_mut().zip(xf.chunks_exact(3)) {
                *xi = DVec3::new(c[0], c[1], c[2]);
            }
        }
        // NonlinearCG keeps its previous directions, and its tangent for `Update Jacobian`
        // requests, over the iterations of this load step only (NOX builds a solver and
        // Peridigm resets its Jacobian counter for each load step).
        let mut nlcg = match params.direction {
            Direction::NonlinearCg(p) => Some(NonlinearCg::new(p)),
            _ => None,
        };
        let mut nlcg_tangent: Option<(BlockMatrix, BlockJacobi)> = None;
        while matches!(params.nonlinear_solver, NonlinearSolver::LineSearchBased)
            && norm > tolerance
            && iteration < params.max_iterations
        {
            let f0 = pb.r.clone();
            let xf = flat(&x);
            let x_norm = sparse::norm2(&xf);
            let mut d = vec![0.0; 3 * n];
            match params.direction {
                Direction::Newton => {
                    if let Err(why) = newton_direction(
                        world,
                        &mut pb,
                        &cache,
                        params,
                        &prescribed,
                        (&mut prec, &mut prec_age),
                        &x,
                        x_norm,
                        &mut d,
                        &mut work,
                    ) {
                        detail = Some(why);
                        break;
                    }
                }
                Direction::SteepestDescent(scaling) => {
                    let mut kt = cache.assemble(world, dt);
                    kt.apply_kinematic_bcs(&prescribed);
                    d = nox_directions::steepest_descent(
                        scaling,
                        &f0,
                        &|v, o| kt.mul_vec(v, o),
                        &|v, o| kt.mul_vec_transposed(v, o),
                    );
                }
                Direction::NonlinearCg(p) => {
                    let mut z = f0.clone();
                    if p.precondition {
                        // Peridigm reassembles the tangent on every `Update Jacobian`-th
                        // request of the load step and keeps it otherwise.
                        if nlcg_tangent.is_none()
                            || iteration.is_multiple_of(p.update_jacobian.max(1))
                        {
                            let mut kt = cache.assemble(world, dt);
                            kt.apply_kinematic_bcs(&prescribed);
                            let bj = BlockJacobi::new(&kt);
                            nlcg_tangent = Some((kt, bj));
                            if params.preconditioner == Preconditioner::FullTangent {
                                prec = nlcg_tangent
                                    .as_ref()
                                    .map(|(kt, _)| Prec::new(kt.clone(), params.preconditioner));
                            }
                        }
                        let (kt, bj) = nlcg_tangent
                            .as_ref()
                            .expect("invariant: assembled just above when absent");
                        match params.preconditioner {
                            Preconditioner::None => {}
                            // `AztecOO`: `AztecOO Preconditioner Iterations` GMRES steps on
                            // J z = F from zero, tolerance 0 (NOX's `AztecOO_Operator`), with
                            // block Jacobi inside.
                            Preconditioner::Block3x3 => {
                                match nox_directions::aztec_operator(
                                    &mut |v, o| kt.mul_vec(v, o),
                                    &|r, o| bj.apply(r, o),
                                    &f0,
                                    params.krylov_size,
                                    p.preconditioner_iterations,
                                    &mut work,
                                ) {
                                    Ok(v) => z = v,
                                    Err(why) => {
                                        detail = Some(why);
                                        break;
                                    }
                                }
                            }
                            Preconditioner::FullTangent => {
                                if let Some(pc) = &prec {
                                    pc.apply(&f0, &mut z);
                                }
                            }
                        }
                    }
                    d = nlcg
                        .as_mut()
                        .expect("invariant: built for the NonlinearCG direction")
                        .direction(iteration, &f0, &z);
                }
            }
            // No rigid motion that the constraints leave free (see `rigid_modes`).
            modes.project_out(&mut d);
            let f0_norm = sparse::norm2(&f0);
            let alpha = match params.line_search {
                LineSearch::FullStep(_) | LineSearch::Backtrack(_) | LineSearch::Polynomial(_) => {
                    step_length(&params.line_search, f0_norm, &mut |alpha| {
                        let mut xn = x.clone();
                        newton::add_scaled(&mut xn, &d, alpha);
                        pb.eval(world, &xn)
                    })
                }
                LineSearch::NonlinearCg => {
                    nox_directions::nonlinear_cg_step(x_norm, &f0, &d, &mut |eta, out| {
                        let mut xp = x.clone();
                        newton::add_scaled(&mut xp, &d, eta);
                        pb.eval(world, &xp);
                        out.copy_from_slice(&pb.r);
                    })
                }
            };
            newton::add_scaled(&mut x, &d, alpha);
            norm = pb.eval(world, &x);
            iteration += 1;
            super::iteration_observer::report(Load, step, iteration, norm, tolerance);
        }
        let report = StepReport {
            step,
            time: t,
            iterations: iteration,
            residual: norm,
            tolerance,
        };
        check_converged(world, &report, detail)?;
        {
            let mut kin = world.resource_mut::<Kinematics>();
            for i in 0..n {
                kin.displacement[i] += x[i];
                predictor[i] = if dt > 0.0 { x[i] / dt } else { DVec3::ZERO } + v_bc[i];
                kin.velocity[i] = predictor[i];
            }
        }
        on_step(world, &report).map_err(NoxError::Callback)?;
        super::model_host::accept_step(world);
    }
    Ok(params.times.len().saturating_sub(1) as u64)
}

/// The end of a load step's nonlinear iterations: a force or condition that is not finite,
/// or ‖F‖₂ above the tolerance, ends the run (as in Peridigm); the iterations are the
/// `Nonlinear_Solver_Iterations` output.
///
/// # Errors
/// `NonFinite` or `NotConverged`.
pub(super) fn check_converged<E>(
    world: &mut World,
    report: &StepReport,
    detail: Option<String>,
) -> Result<(), NoxError<E>> {
    if world.resource::<RunStatus>().bad_condition.is_some() || !newton::forces_finite(world) {
        return Err(NoxError::NonFinite);
    }
    world.resource_mut::<NonlinearSolverIterations>().0 = report.iterations;
    if report.residual > report.tolerance {
        return Err(NoxError::NotConverged {
            step: report.step,
            time: report.time,
            iteration: report.iterations,
            residual: report.residual,
            tolerance: report.tolerance,
            detail,
        });
    }
    Ok(())
}
