//! `QuasiStatic`: load-stepped Newton–Raphson for static equilibrium f + b = 0 (Peridigm
//! `src/core/Peridigm.cpp`, `executeQuasiStatic`, `computeQuasiStaticResidual`,
//! `quasiStaticsLineSearch`, `quasiStaticsDampTangent`; spec §6.6).
//!
//! Load step k, t_{k−1} → t_k, Δt = t_k − t_{k−1}:
//! 1. Δu = 0 except the prescribed increments; body force b(t_k); y = X + u + Δu, v = Δu/Δt.
//! 2. R = (f + b)V with prescribed rows zeroed; the convergence measure is Peridigm's
//!    ‖R‖₂ + 20‖R‖∞; a relative tolerance is scaled by the reaction ‖fV‖₂ on the prescribed
//!    unknowns at that first state.
//! 3. While the measure exceeds the tolerance and at most `Maximum Solver Iterations` times:
//!    a direction p — the previous step's converged velocity times Δt on the first iteration
//!    of every step after the first (no solve; "heuristics"), else the solution of
//!    (−K)p = R with K the tangent, prescribed rows and columns replaced (spec §6.9) — then a
//!    step length from Peridigm's line search, Δu += αp.
//! 4. A measure under 100 × tolerance is accepted with a warning; above, the step fails.
//!
//! Differences from Peridigm: the linear solve is block-Jacobi CG to relative residual 10⁻¹²
//! (Belos CG without preconditioner to 10⁻⁴ in Peridigm), so Newton converges in fewer
//! iterations and the result is converged at least as tightly. Where the prescribed
//! displacements leave rigid motions free (`rigid_modes`), the CG runs in their orthogonal
//! complement: Peridigm's unpreconditioned CG from zero never leaves it, while a
//! preconditioned CG would stall on the singular direction and the LU fallback return an
//! arbitrary rigid motion (PredictorFromPreviousSolver: 10⁻⁶ of x-translation before). A step
//! that fails ends the run with an error naming the step, iteration and residual (Peridigm
//! prints "Aborting analysis" and returns normally), unless `Adaptive Load-Stepping` halves it
//! (the schedule: `super::adaptive_load_stepping`) or its `Switch to Verlet` hands the rest of
//! the time to the explicit solver ([`Finish::SwitchToVerlet`]).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::Kinematics;

pub use super::adaptive_load_stepping::{AdaptiveLoadStepping, SwitchToVerlet};
use super::adaptive_load_stepping::{OnFailure, Schedule};
use super::iteration_observer::Stepping::Load;
use super::newton::{self, TangentCache};
use super::rigid_modes::FreeRigidModes;
use super::sparse::{self, BlockMatrix};
use crate::status::RunStatus;

/// A relative or absolute convergence tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// Multiplied by the reaction norm of each step.
    Relative(f64),
    /// Used as it is.
    Absolute(f64),
}

/// Settings of a `QuasiStatic` list.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiStaticParams {
    /// t₀, t₁, …, t_N.
    pub times: Vec<f64>,
    /// `Maximum Solver Iterations` (10).
    pub max_iterations: u32,
    /// `Relative Tolerance` (10⁻⁶) or `Absolute Tolerance`.
    pub tolerance: Tolerance,
    /// `Damped Newton Diagonal Scale Factor` s₁ (1.0001).
    pub damped_scale: f64,
    /// `Damped Newton Diagonal Shift Factor` s₂ (10⁻⁵).
    pub damped_shift: f64,
    /// Solver-level `Disable Heuristics`: no predictor, no line search, no damped retry.
    pub disable_heuristics: bool,
    /// Solver-level `Initialize Predictor From Previous Solver`.
    pub initialize_predictor: bool,
    /// `Adaptive Load-Stepping`, if asked for.
    pub adaptive: Option<AdaptiveLoadStepping>,
    /// `Belos Relative Tolerance` (10⁻⁴, Peridigm's): the relative residual at which the
    /// conjugate-gradient solves of the Newton directions stop (`block_sgs`); the sparse
    /// Cholesky solves (`sparse_direct`) are exact whatever it is.
    pub linear_tolerance: f64,
}

/// One accepted load step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Load step number within this solver (1-based).
    pub step: u64,
    /// t_k.
    pub time: f64,
    /// Newton iterations done.
    pub iterations: u32,
    /// Final convergence measure ‖R‖₂ + 20‖R‖∞.
    pub residual: f64,
    /// The tolerance it was compared with.
    pub tolerance: f64,
    /// Time spent assembling tangents in this step.
    pub assembly_time: std::time::Duration,
    /// Time spent in linear solves in this step.
    pub solve_time: std::time::Duration,
    /// Model evaluations in this step (line-search trials included).
    pub evaluations: u32,
    /// Time spent in those model evaluations.
    pub evaluation_time: std::time::Duration,
    /// The linear solves of this step (within `solve_time`).
    pub linear: super::block_sgs::LinearWork,
}

/// How a quasi-static solver ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Finish {
    /// Every load step was accepted (their number).
    Completed(u64),
    /// `Switch to Verlet`: a step failed past the reduction limits after `steps` accepted
    /// ones. The world is back at the last converged state, y = X + u and v = the last
    /// accepted step's velocity Δu/Δt (Peridigm restores `y` and sets `v` from the predictor
    /// before `executeExplicit`); the explicit run goes from `time` to `final_time`.
    SwitchToVerlet {
        /// Accepted load steps.
        steps: u64,
        /// The last converged time (Peridigm's `timePrevious`).
        time: f64,
        /// The last time of the original load-step list (`timeFinal`).
        final_time: f64,
        /// The explicit solver's settings.
        settings: SwitchToVerlet,
    },
}

/// Why a quasi-static run stopped (`residual` is Peridigm's measure ‖R‖₂ + 20‖R‖∞).
pub type QuasiStaticError<E> = super::SolveError<E>;

/// Peridigm's convergence measure ‖R‖₂ + 20‖R‖∞.
pub fn measure(r: &[f64]) -> f64 {
    sparse::norm2(r) + 20.0 * r.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// State carried between the load steps of one solver.
struct Stepper<'a> {
    params: &'a QuasiStaticParams,
    /// Unknowns with a `Prescribed Displacement`.
    bc_mask: Vec<bool>,
    /// Those and the unknowns of points disconnected in the state last evaluated.
    prescribed: Vec<bool>,
    cache: TangentCache,
    predictor: Vec<DVec3>,
    r: Vec<f64>,
    on_warning: &'a mut dyn FnMut(String),
    assembly_time: std::time::Duration,
    solve_time: std::time::Duration,
    evaluations: u32,
    evaluation_time: std::time::Duration,
    linear: super::block_sgs::LinearWork,
    direct: super::sparse_direct::DirectCache,
}

/// The result of one attempted step.
pub(super) enum Attempt {
    /// Accepted (u and the predictor are updated).
    Converged(StepReport),
    /// Above 100 × tolerance, or a failed linear solve.
    Failed {
        /// Iterations done.
        iteration: u32,
        /// The final measure.
        residual: f64,
        /// The tolerance it was compared with.
        tolerance: f64,
        /// What else went wrong, if anything.
        detail: Option<String>,
    },
}

/// What the load-step loop ([`drive`]) needs of a solver: the plain one here and the
/// multiphysics one (`super::multiphysics_quasi_static`).
pub(super) trait LoadSteps {
    /// One load step t_prev → t (step number `step`).
    fn attempt(&mut self, world: &mut World, step: u64, t: f64, t_prev: f64) -> Attempt;
    /// Passes a message to the user.
    fn warn(&mut self, message: String);
    /// Puts the world back at the last converged state before a `Switch to Verlet`.
    fn restore_converged(&self, world: &mut World);
}

impl LoadSteps for Stepper<'_> {
    fn attempt(&mut self, world: &mut World, step: u64, t: f64, t_prev: f64) -> Attempt {
        Stepper::attempt(self, world, step, t, t_prev)
    }

    fn warn(&mut self, message: String) {
        (self.on_warning)(message);
    }

    fn restore_converged(&self, world: &mut World) {
        restore_converged(world, &self.predictor);
    }
}

impl Stepper<'_> {
    fn norm_at(&mut self, world: &mut World, du: &[DVec3], dt: f64) -> f64 {
        self.evaluations += 1;
        let start = std::time::Instant::now();
        newton::evaluate_at(world, du, dt);
        self.evaluation_time += start.elapsed();
        newton::constrained_mask(world, &self.bc_mask, &mut self.prescribed);
        newton::residual(world, &self.prescribed, &mut self.r);
        let m = measure(&self.r);
        if m.is_finite() { m } else { f64::INFINITY }
    }

    /// Peridigm's `quasiStaticsLineSearch` (spec §6.6): leaves the world evaluated at
    /// neither trial; the caller re-evaluates at the chosen length.
    fn line_search(
        &mut self,
        world: &mut World,
        du: &[DVec3],
        p: &[f64],
        dt: f64,
        norm0: f64,
    ) -> f64 {
        line_search_length(norm0, false, &mut |alpha| {
            let mut d = du.to_vec();
            newton::add_scaled(&mut d, p, alpha);
            let n = self.norm_at(world, &d, dt);
            (n, sparse::dot(p, &self.r))
        })
    }

    /// Solves (−K)p = R, damping the diagonal first if `damped`.
    fn direction(
        &mut self,
        world: &mut World,
        dt: f64,
        damped: bool,
    ) -> Result<Vec<f64>, sparse::LinearSolveError> {
        let start = std::time::Instant::now();
        let mut k = self.cache.assemble(world, dt);
        k.apply_kinematic_bcs(&self.prescribed);
        k.scale(-1.0);
        if damped {
            self.damp(&mut k);
        }
        let assembled = std::time::Instant::now();
        self.assembly_time += assembled - start;
        // No rigid motion that the constraints leave free (see `rigid_modes`).
        let points = world.resource::<components::point::PointData>();
        let modes = FreeRigidModes::new(&points.reference, &self.prescribed);
        let project = |v: &mut [f64]| modes.project_out(v);
        // The sparse Cholesky where it fits (`sparse_direct`), else block Gauss–Seidel CG.
        let solved = match self.direct.solve(&k, &self.r, 1.0e-12, !modes.is_empty()) {
            Ok(solved) => Ok(solved),
            Err(declined) => {
                self.linear.declined = Some(declined);
                super::block_sgs::solve(
                    &k,
                    &self.r,
                    self.params.linear_tolerance,
                    (!modes.is_empty()).then_some(&project as &dyn Fn(&mut [f64])),
                )
            }
        };
        self.solve_time += assembled.elapsed();
        let (p, stats) = solved?;
        self.linear.add(&stats);
        Ok(p)
    }

    /// diag ← s₁ diag + s₂ ‖s₁ diag‖∞ (`quasiStaticsDampTangent`).
    fn damp(&self, k: &mut BlockMatrix) {
        let d = k.diagonal();
        let s1 = self.params.damped_scale;
        let inf = d.iter().fold(0.0_f64, |m, v| m.max((s1 * v).abs()));
        let add: Vec<f64> = d
            .iter()
            .map(|v| (s1 - 1.0) * v + self.params.damped_shift * inf)
            .collect();
        k.add_to_diagonal(&add);
    }

    /// One load step t_prev → t (step number `step`); on success u and the predictor are
    /// updated (the caller outputs and accepts the state).
    fn attempt(&mut self, world: &mut World, step: u64, t: f64, t_prev: f64) -> Attempt {
        let dt = t - t_prev;
        self.assembly_time = std::time::Duration::ZERO;
        self.solve_time = std::time::Duration::ZERO;
        self.evaluations = 0;
        self.evaluation_time = std::time::Duration::ZERO;
        self.linear = Default::default();
        newton::set_time(world, t, t_prev, step);
        let mut du = newton::prescribed_increments(world, t, t_prev);
        newton::apply_body_force(world, t);
        newton::apply_prescribed_temperature(world, t, t_prev);
        let mut norm = self.norm_at(world, &du, dt);
        let tolerance = match self.params.tolerance {
            Tolerance::Absolute(tol) => tol,
            Tolerance::Relative(tol) => tol * newton::reaction_norm(world, &self.prescribed),
        };
        let use_predictor =
            (step > 1 || self.params.initialize_predictor) && !self.params.disable_heuristics;
        let mut iteration = 1;
        let mut detail = None;
        super::iteration_observer::report(Load, step, 0, norm, tolerance);
        while norm > tolerance && iteration <= self.params.max_iterations {
            let p: Vec<f64> = if iteration == 1 && use_predictor {
                let mut p = Vec::with_capacity(self.r.len());
                for (i, v) in self.predictor.iter().enumerate() {
                    for c in 0..3 {
                        p.push(if self.prescribed[3 * i + c] {
                            0.0
                        } else {
                            v[c] * dt
                        });
                    }
                }
                p
            } else {
                // Damped Newton only after 50 iterations, or as the retry of a failed solve.
                let heuristics = !self.params.disable_heuristics;
                let solved =
                    direction_with_retry(iteration > 50, heuristics, &mut |damped, retry| {
                        if retry {
                            newton::evaluate_at(world, &du, dt);
                            newton::constrained_mask(world, &self.bc_mask, &mut self.prescribed);
                            newton::residual(world, &self.prescribed, &mut self.r);
                        }
                        self.direction(world, dt, damped).map_err(|e| e.to_string())
                    });
                match solved {
                    Ok(p) => p,
                    Err(e) => {
                        detail = Some(e);
                        norm = 1.0e50;
                        break;
                    }
                }
            };
            let alpha = if self.params.disable_heuristics {
                1.0
            } else {
                self.line_search(world, &du, &p, dt, norm)
            };
            newton::add_scaled(&mut du, &p, alpha);
            norm = self.norm_at(world, &du, dt);
            iteration += 1;
            super::iteration_observer::report(Load, step, iteration - 1, norm, tolerance);
        }
        let iterations = iteration - 1;
        if let Some(failed) = verdict(
            (step, t),
            (norm, tolerance),
            iterations,
            detail,
            &mut *self.on_warning,
        ) {
            return failed;
        }
        // Accept: u += Δu, y = X + u, predictor = v = Δu/Δt.
        let mut kin = world.resource_mut::<Kinematics>();
        for (i, d) in du.iter().enumerate() {
            kin.displacement[i] += *d;
            self.predictor[i] = if dt > 0.0 { *d / dt } else { DVec3::ZERO };
        }
        Attempt::Converged(StepReport {
            step,
            time: t,
            iterations,
            residual: norm,
            tolerance,
            assembly_time: self.assembly_time,
            solve_time: self.solve_time,
            evaluations: self.evaluations,
            evaluation_time: self.evaluation_time,
            linear: self.linear,
        })
    }
}

/// A Newton direction with Peridigm's fallback: `solve(damped, retry)` solves with the
/// tangent damped or not; where the first solve fails (undamped, with heuristics on) it is
/// retried damped, with `retry` set so the solver can restore its evaluated state first.
/// `Err` says what went wrong.
pub(super) fn direction_with_retry(
    damped: bool,
    heuristics: bool,
    solve: &mut dyn FnMut(bool, bool) -> Result<Vec<f64>, String>,
) -> Result<Vec<f64>, String> {
    match solve(damped, false) {
        Ok(p) => Ok(p),
        Err(e) if heuristics && !damped => {
            solve(true, true).map_err(|e2| format!("{e}; damped retry: {e2}"))
        }
        Err(e) => Err(e),
    }
}

/// Peridigm's verdict on load step `step` (at t) that ended at the measure `norm`: accepted
/// under the tolerance, accepted with a warning under 100 × tolerance, else failed (the
/// returned attempt).
pub(super) fn verdict(
    (step, t): (u64, f64),
    (norm, tolerance): (f64, f64),
    iterations: u32,
    detail: Option<String>,
    warn: &mut dyn FnMut(String),
) -> Option<Attempt> {
    if norm <= tolerance {
        return None;
    }
    if norm < 100.0 * tolerance {
        warn(format!(
            "load step {step} (t = {t:e}): residual {norm:e} above the tolerance \
             {tolerance:e} after {iterations} iterations, but within 100 × tolerance: accepted"
        ));
        return None;
    }
    Some(Attempt::Failed {
        iteration: iterations,
        residual: norm,
        tolerance,
        detail,
    })
}

/// The step length of Peridigm's `quasiStaticsLineSearch` (spec §6.6). `trial(α)` evaluates
/// the model at Δu + αp and returns the convergence measure there (∞ where it is not finite)
/// and p·R; `norm0` is the measure at α = 0.
///
/// With `multiphysics`, the first pass is Peridigm's multiphysics branch as its code has it:
/// that loop adds ε p instead of α p for every candidate, so all of them see the residual at
/// Δu + εp and the first candidate is the best of the pass (`Peridigm.cpp`,
/// `quasiStaticsLineSearch`, `if(analysisHasMultiphysics)`); the second pass is the plain one.
pub(super) fn line_search_length(
    norm0: f64,
    multiphysics: bool,
    trial: &mut dyn FnMut(f64) -> (f64, f64),
) -> f64 {
    if norm0 == 0.0 {
        return 0.0;
    }
    // Secant estimate of the zero of p·R(Δu + αp).
    let eps = 1.0e-4;
    let (_, s0) = trial(0.0);
    let (n_eps, s1) = trial(eps);
    let mut candidates = Vec::with_capacity(8);
    let secant = -eps * s0 / (s1 - s0);
    if secant.is_finite() && secant > -0.1 && secant < 10.0 {
        candidates.push(secant);
    }
    candidates.extend_from_slice(&[0.1, 0.2, 0.3, 0.5, 0.75, 1.0]);
    let mut best = (f64::INFINITY, 1.0);
    let mut tried: Vec<(f64, f64)> = Vec::new();
    for &a in &candidates {
        let n = if multiphysics { n_eps } else { trial(a).0 };
        tried.push((a, n));
        if n < best.0 {
            best = (n, a);
        }
    }
    if best.0 < 0.98 * norm0 {
        return best.1;
    }
    let mut second: Vec<f64> = (1..=25).map(|k| 0.002 * k as f64).collect();
    second.extend((6..=20).map(|k| 0.01 * k as f64));
    second.extend([0.25, 0.30, 0.35, 0.40, 0.45, 0.50]);
    second.extend([0.75, 1.0, 1.5, 2.0, 5.0, 10.0]);
    for &a in &second {
        let n = trial(a).0;
        tried.push((a, n));
        if n < best.0 {
            best = (n, a);
        }
    }
    if best.0 < 0.9999 * norm0 {
        return best.1;
    }
    // Nothing reduces the residual: take the length whose increase is closest to +10 %.
    tried
        .iter()
        .filter(|(_, n)| n.is_finite())
        .min_by(|x, y| {
            let dx = (x.1 / norm0 - 1.1).abs();
            let dy = (y.1 / norm0 - 1.1).abs();
            dx.total_cmp(&dy)
        })
        .map_or(1.0, |&(a, _)| a)
}

/// Runs the load steps of `params` on `world`, calling `on_step` after every accepted step
/// (before the state N ← NP1 swap, as Peridigm writes output there), `on_reduction` after
/// every halving of a failed step (where Peridigm multiplies the output frequencies with
/// `Adaptive output frequency`) and `on_warning` with messages for the user.
/// `previous_velocity` is the velocity the previous solver left (`newton::take_velocity`): the
/// first step's predictor with `initialize_predictor`, unused otherwise.
///
/// # Errors
/// A step that does not converge (after the halvings `Adaptive Load-Stepping` allows, and
/// without `Switch to Verlet`), a non-finite force, or an error from `on_step`.
pub fn run<E>(
    world: &mut World,
    params: &QuasiStaticParams,
    previous_velocity: &[DVec3],
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
    on_reduction: &mut dyn FnMut(&mut World),
    on_warning: &mut dyn FnMut(String),
) -> Result<Finish, QuasiStaticError<E>> {
    if super::multiphysics_quasi_static::active(world) {
        return super::multiphysics_quasi_static::run(
            world,
            params,
            previous_velocity,
            on_step,
            on_reduction,
            on_warning,
        );
    }
    let n = world.resource::<components::point::PointData>().len();
    let predictor = if params.initialize_predictor && previous_velocity.len() == n {
        previous_velocity.to_vec()
    } else {
        vec![DVec3::ZERO; n]
    };
    let mut s = Stepper {
        params,
        bc_mask: newton::prescribed_mask(world),
        prescribed: newton::prescribed_mask(world),
        cache: TangentCache::new(world),
        predictor,
        r: Vec::with_capacity(3 * n),
        on_warning,
        assembly_time: std::time::Duration::ZERO,
        solve_time: std::time::Duration::ZERO,
        evaluations: 0,
        evaluation_time: std::time::Duration::ZERO,
        linear: Default::default(),
        direct: super::sparse_direct::DirectCache::of_world(world),
    };
    drive(world, params, &mut s, on_step, on_reduction)
}

/// The load-step loop shared by the plain and the multiphysics QuasiStatic: every time of the
/// (adaptive) schedule is attempted, an accepted step is passed to `on_step` and accepted in the
/// world, a failed one halved or given up (see [`run`]).
///
/// # Errors
/// As [`run`].
pub(super) fn drive<E>(
    world: &mut World,
    params: &QuasiStaticParams,
    s: &mut dyn LoadSteps,
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
    on_reduction: &mut dyn FnMut(&mut World),
) -> Result<Finish, QuasiStaticError<E>> {
    let Some(&t0) = params.times.first() else {
        return Ok(Finish::Completed(0));
    };
    let mut schedule = Schedule::new(&params.times, params.adaptive);
    let mut t_prev = t0;
    let mut step = 0;
    while let Some(t) = schedule.next() {
        let number = step + 1;
        match s.attempt(world, number, t, t_prev) {
            Attempt::Converged(report) => {
                if !newton::forces_finite(world)
                    || world.resource::<RunStatus>().bad_condition.is_some()
                {
                    return Err(QuasiStaticError::NonFinite);
                }
                on_step(world, &report).map_err(QuasiStaticError::Callback)?;
                super::model_host::accept_step(world);
                schedule.accepted(t_prev);
                t_prev = t;
                step = number;
            }
            Attempt::Failed {
                iteration,
                residual,
                tolerance,
                detail,
            } => {
                if world.resource::<RunStatus>().bad_condition.is_some() {
                    return Err(QuasiStaticError::NonFinite);
                }
                match schedule.failed(t_prev) {
                    OnFailure::Halve(mid) => {
                        s.warn(format!(
                            "load step {number} (t = {t:e}) did not converge (residual \
                             {residual:e}, tolerance {tolerance:e}); halving it: next step to \
                             t = {mid:e}"
                        ));
                        on_reduction(world);
                    }
                    OnFailure::GiveUp => {
                        if let Some(settings) = params.adaptive.and_then(|a| a.switch_to_verlet) {
                            s.warn(format!(
                                "load step {number} (t = {t:e}) did not converge (residual \
                                 {residual:e}, tolerance {tolerance:e}) and the load-step \
                                 reduction limits are reached ({} failed steps in all): \
                                 switching to explicit time stepping (Verlet) from t = \
                                 {t_prev:e} to t = {:e}",
                                schedule.failures(),
                                schedule.final_time()
                            ));
                            s.restore_converged(world);
                            return Ok(Finish::SwitchToVerlet {
                                steps: step,
                                time: t_prev,
                                final_time: schedule.final_time(),
                                settings,
                            });
                        }
                        return Err(QuasiStaticError::NotConverged {
                            step: number,
                            time: t,
                            iteration,
                            residual,
                            tolerance,
                            detail,
                        });
                    }
                }
            }
        }
    }
    // Leave the world at the accepted state: y = X + u, forces evaluated there.
    Ok(Finish::Completed(step))
}

/// y = X + u and v = the predictor (the last accepted step's velocity): the state Peridigm
/// hands to `executeExplicit` after a `Switch to Verlet`.
fn restore_converged(world: &mut World, predictor: &[DVec3]) {
    world.resource_scope(|world, mut kin: Mut<Kinematics>| {
        let points = world.resource::<components::point::PointData>();
        let kin = &mut *kin;
        for (i, v) in predictor.iter().enumerate().take(points.len()) {
            kin.current[i] = points.reference[i] + kin.displacement[i];
            kin.velocity[i] = *v;
        }
    });
}
