//! `Implicit`: Newmark-β time integration with Newton iterations (Peridigm
//! `src/core/Peridigm.cpp`, `executeImplicit`, `computeImplicitJacobian`; spec §6.5).
//!
//! Step n → n+1 with Δt = `Fixed dt`: body force b(t_n) (the start-of-step time, as Peridigm);
//! predictor ũ = u + Δt v + ½Δt²(1 − 2β) a, ṽ = v + Δt(1 − γ) a; start from u = ũ, then
//! a = (u − ũ)/(βΔt²), v = ṽ + γΔt a, y = X + u. Residual r = βΔt²(ρa − f − b) per unit
//! volume, zero on prescribed rows; Newton with J = ρI − βΔt²K (K = ∂(fV)/∂y of spec §6.9,
//! which carries the row volume although r does not — Peridigm's matrix, kept so the
//! iterates are Peridigm's), while ‖r‖₂ > `Absolute Tolerance` and at most
//! `Maximum Solver Iterations` + 1 solves.
//!
//! Difference from Peridigm: the prescribed displacements are imposed at every step
//! (u_{n+1} = u_n + Δu_BC on their unknowns, with a and v from the Newmark relations), where
//! Peridigm applies them once at t₀ and then lets those unknowns follow the predictor.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};

use super::iteration_observer::Stepping::Time;
use super::newton::{self, TangentCache};
use super::sparse;
use crate::status::RunStatus;

/// Settings of an `Implicit` list.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitParams {
    /// t₀.
    pub initial_time: f64,
    /// `Fixed dt`.
    pub dt: f64,
    /// Number of steps ⌊(t_f − t₀)/Δt⌋.
    pub steps: u64,
    /// `Beta` (0.25).
    pub beta: f64,
    /// `Gamma` (0.5).
    pub gamma: f64,
    /// `Absolute Tolerance` (10⁻⁶).
    pub tolerance: f64,
    /// `Maximum Solver Iterations` (10).
    pub max_iterations: u32,
}

/// One finished step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Step number (1-based).
    pub step: u64,
    /// t_{n+1}.
    pub time: f64,
    /// Newton solves done.
    pub iterations: u32,
    /// Final ‖r‖₂.
    pub residual: f64,
}

/// Why an Implicit run stopped (`iteration` counts solves, `residual` is ‖r‖₂).
pub type ImplicitError<E> = super::SolveError<E>;

/// Runs the steps, calling `on_step` after each (before the state swap).
///
/// # Errors
/// See [`ImplicitError`].
pub fn run<E>(
    world: &mut World,
    params: &ImplicitParams,
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
    on_warning: &mut dyn FnMut(String),
) -> Result<u64, ImplicitError<E>> {
    if super::multiphysics_quasi_static::active(world) {
        return super::multiphysics_implicit::run(world, params, on_step, on_warning);
    }
    let prescribed = newton::prescribed_mask(world);
    let cache = TangentCache::new(world);
    let mut direct = super::sparse_direct::DirectCache::of_world(world);
    let (dt, beta, gamma) = (params.dt, params.beta, params.gamma);
    let bdt2 = beta * dt * dt;
    let density = world.resource::<PointData>().density.clone();
    let n = density.len();
    let mut r = vec![0.0; 3 * n];
    let residual = |world: &World, r: &mut [f64]| {
        let points = world.resource::<PointData>();
        let kin = world.resource::<Kinematics>();
        for i in 0..points.len() {
            let v = bdt2
                * (points.density[i] * kin.acceleration[i]
                    - kin.force_density[i]
                    - kin.external_force_density[i]);
            for c in 0..3 {
                r[3 * i + c] = if prescribed[3 * i + c] { 0.0 } else { v[c] };
            }
        }
        sparse::norm2(r)
    };
    for step in 1..=params.steps {
        let t_prev = params.initial_time + (step - 1) as f64 * dt;
        let t = params.initial_time + step as f64 * dt;
        newton::set_time(world, t, t_prev, step);
        newton::apply_body_force(world, t_prev);
        newton::apply_prescribed_temperature(world, t, t_prev);
        let du_bc = newton::prescribed_increments(world, t, t_prev);
        let (u_tilde, v_tilde) = newmark_predictor(world, params);
        let mut u = u_tilde.clone();
        {
            let kin = world.resource::<Kinematics>();
            for i in 0..n {
                for c in 0..3 {
                    if prescribed[3 * i + c] {
                        u[i][c] = kin.displacement[i][c] + du_bc[i][c];
                    }
                }
            }
        }
        let set_state = |world: &mut World, u: &[DVec3]| {
            set_newmark_kinematics(world, params, u, (&u_tilde, &v_tilde));
            super::model_host::evaluate_model(world);
        };
        set_state(world, &u);
        let mut norm = residual(world, &mut r);
        let mut iteration = 0;
        let mut detail = None;
        super::iteration_observer::report(Time, step, 0, norm, params.tolerance);
        while norm > params.tolerance && iteration <= params.max_iterations {
            // The rate models (correspondence) see v = ṽ + γΔt a = ṽ + γ/(βΔt)(u − ũ): probe
            // velocities with γε/(βΔt), so the finite-difference tangent is that of the
            // Newmark update (with ε/Δt the rate part is off by γ/β and Newton stalls).
            let mut j = cache.assemble(world, beta * dt / gamma);
            j.apply_kinematic_bcs(&prescribed);
            j.scale(-bdt2);
            let rho: Vec<f64> = (0..3 * n).map(|k| density[k / 3]).collect();
            j.add_to_diagonal(&rho);
            let rhs: Vec<f64> = r.iter().map(|v| -v).collect();
            // The sparse Cholesky where it fits (ρ + βΔt²(−K) is positive definite even
            // with free rigid modes), else block-Jacobi CG (`sparse_direct`).
            let solved = direct
                .solve(&j, &rhs, 1.0e-12, false)
                .map(|(d, _)| d)
                .or_else(|_| sparse::solve(&j, &rhs, 1.0e-12));
            match solved {
                Ok(d) => newton::add_scaled(&mut u, &d, 1.0),
                Err(e) => {
                    detail = Some(e.to_string());
                    break;
                }
            }
            set_state(world, &u);
            norm = residual(world, &mut r);
            iteration += 1;
            super::iteration_observer::report(Time, step, iteration, norm, params.tolerance);
            if !norm.is_finite() {
                break;
            }
        }
        let report = StepReport {
            step,
            time: t,
            iterations: iteration,
            residual: norm,
        };
        check_converged(world, &report, params.tolerance, detail, on_warning)?;
        finish_step(world, &report, on_step)?;
    }
    Ok(params.steps)
}

/// The Newmark predictor of every point: ũ = u + Δt v + ½Δt²(1 − 2β) a, ṽ = v + Δt(1 − γ) a.
pub(super) fn newmark_predictor(
    world: &World,
    params: &ImplicitParams,
) -> (Vec<DVec3>, Vec<DVec3>) {
    let (dt, beta, gamma) = (params.dt, params.beta, params.gamma);
    let kin = world.resource::<Kinematics>();
    let n = kin.displacement.len();
    let u: Vec<DVec3> = (0..n)
        .map(|i| {
            kin.displacement[i]
                + dt * kin.velocity[i]
                + 0.5 * dt * dt * (1.0 - 2.0 * beta) * kin.acceleration[i]
        })
        .collect();
    let v: Vec<DVec3> = (0..n)
        .map(|i| kin.velocity[i] + dt * (1.0 - gamma) * kin.acceleration[i])
        .collect();
    (u, v)
}

/// The kinematics of the trial displacement `u`: a = (u − ũ)/(βΔt²), v = ṽ + γΔt a, y = X + u.
pub(super) fn set_newmark_kinematics(
    world: &mut World,
    params: &ImplicitParams,
    u: &[DVec3],
    (u_tilde, v_tilde): (&[DVec3], &[DVec3]),
) {
    let (dt, gamma) = (params.dt, params.gamma);
    let bdt2 = params.beta * dt * dt;
    world.resource_scope(|world, mut kin: Mut<Kinematics>| {
        let points = world.resource::<PointData>();
        for i in 0..u.len() {
            let a = (u[i] - u_tilde[i]) / bdt2;
            kin.acceleration[i] = a;
            kin.velocity[i] = v_tilde[i] + gamma * dt * a;
            kin.displacement[i] = u[i];
            kin.current[i] = points.reference[i] + u[i];
        }
    });
}

/// After a converged step: `on_step` (output), then the model's state N ← NP1.
///
/// # Errors
/// The callback's.
pub(super) fn finish_step<E>(
    world: &mut World,
    report: &StepReport,
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
) -> Result<(), ImplicitError<E>> {
    on_step(world, report).map_err(ImplicitError::Callback)?;
    super::model_host::accept_step(world);
    Ok(())
}

/// The end of a step's Newton loop: a force or condition that is not finite, converged, within
/// 100 × `tolerance` after its solves (accepted with a warning), or not converged.
///
/// # Errors
/// `NonFinite`, or `NotConverged` with the step's numbers.
pub(super) fn check_converged<E>(
    world: &World,
    report: &StepReport,
    tolerance: f64,
    detail: Option<String>,
    on_warning: &mut dyn FnMut(String),
) -> Result<(), ImplicitError<E>> {
    if !newton::forces_finite(world) || world.resource::<RunStatus>().bad_condition.is_some() {
        return Err(ImplicitError::NonFinite);
    }
    let StepReport {
        step,
        time: t,
        iterations: iteration,
        residual: norm,
    } = *report;
    if norm <= tolerance {
        return Ok(());
    }
    if norm < 100.0 * tolerance && detail.is_none() {
        on_warning(format!(
            "step {step} (t = {t:e}): residual {norm:e} above the tolerance {tolerance:e} after \
             {iteration} Newton solves, but within 100 × tolerance: accepted"
        ));
        Ok(())
    } else {
        Err(ImplicitError::NotConverged {
            step,
            time: t,
            iteration,
            residual: norm,
            tolerance,
            detail,
        })
    }
}
