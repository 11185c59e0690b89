//! `QuasiStatic` of a `Multiphysics: 1` run: Peridigm's load-stepped Newton over four unknowns
//! per point, the displacement u and the fluid pressure U (`src/core/Peridigm.cpp`,
//! `executeQuasiStatic` with `analysisHasMultiphysics`, `computeQuasiStaticResidual`,
//! `quasiStaticsLineSearch`).
//!
//! The steps are those of `super::quasi_static` with the pressure carried along:
//! 1. ΔU = the `Prescribed Fluid Pressure U` increments (and Δu the displacement ones), body
//!    force b(t_k); y = X + u + Δu, v = Δu/Δt, Y = U + ΔU, V = ΔU/Δt.
//! 2. R = ((f + b)V, F V) per point, F the `Flux_Density` of `Multiphysics Elastic`, with the
//!    prescribed rows (displacement and pressure) zeroed; measure ‖R‖₂ + 20‖R‖∞ over all four.
//! 3. Newton directions from (−J)p = R with the analytic tangent
//!    (`super::multiphysics_tangent`; Peridigm's is Sacado's AD of the same residual), the
//!    previous step's rates (v, V)·Δt on the first iteration of every step after the first,
//!    and Peridigm's line search with its multiphysics first pass
//!    (`quasi_static::line_search_length`).
//! 4. On acceptance u += Δu, U += ΔU; (v, V) is the next step's predictor.
//!
//! A relative tolerance is scaled by the reaction ‖R‖₂ over the prescribed rows (force and
//! flux at the start of the step). Peridigm's code takes that reaction from its combined
//! `unknownsForce` vector, which its residual never fills, so its relative tolerance is 0 and
//! only `Absolute Tolerance` converges there (upstream's deck uses it).
//!
//! The linear solves are sparse LU (Peridigm: Belos CG to 10⁻⁴), so Newton converges at least
//! as tightly. `Adaptive Load-Stepping` halves failed steps as in the plain solver; its
//! `Switch to Verlet` hands over with the pressure where the last converged step left it
//! (Peridigm's Verlet never updates the fluid pressure).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};

use super::iteration_observer::Stepping::Load;
use super::multiphysics_tangent::Matrix4;
use super::newton;
use super::quasi_static::{
    Attempt, Finish, LoadSteps, QuasiStaticError, QuasiStaticParams, StepReport, Tolerance,
    direction_with_retry, line_search_length, measure, verdict,
};
use super::sparse::{BlockPattern, dot};
use crate::bc::BoundaryConditions;
use crate::bc::fluid_pressure;
use crate::material::multiphysics_elastic::FluidPressure;
use crate::status::RunStatus;

/// Whether the world solves for the fluid pressure (`Multiphysics: 1`).
pub fn active(world: &World) -> bool {
    world
        .get_resource::<FluidPressure>()
        .is_some_and(|f| f.active)
}

/// The increments of one load step: Δu per point and ΔU per point.
#[derive(Clone)]
struct Increment {
    du: Vec<DVec3>,
    dp: Vec<f64>,
}

impl Increment {
    /// self + α p, p in the 4-unknown layout.
    fn plus(&self, p: &[f64], alpha: f64) -> Self {
        let mut next = self.clone();
        next.add(p, alpha);
        next
    }

    fn add(&mut self, p: &[f64], alpha: f64) {
        for (i, (d, q)) in self.du.iter_mut().zip(&mut self.dp).enumerate() {
            *d += alpha * DVec3::new(p[4 * i], p[4 * i + 1], p[4 * i + 2]);
            *q += alpha * p[4 * i + 3];
        }
    }
}

struct Stepper<'a> {
    params: &'a QuasiStaticParams,
    /// Displacement unknowns with a `Prescribed Displacement` (3 per point).
    bc_mask: Vec<bool>,
    /// Those and the points `Interface Aware` disconnected (3 per point).
    constrained: Vec<bool>,
    /// Points with a `Prescribed Fluid Pressure U`.
    pressure_mask: Vec<bool>,
    /// The 4-unknown mask of the residual's zeroed rows.
    prescribed: Vec<bool>,
    pattern: std::sync::Arc<BlockPattern>,
    predictor: Vec<f64>,
    r: Vec<f64>,
    on_warning: &'a mut dyn FnMut(String),
    assembly_time: std::time::Duration,
    solve_time: std::time::Duration,
    evaluations: u32,
}

impl Stepper<'_> {
    /// Evaluates the model at `inc` and fills R; returns its measure (∞ if not finite).
    fn norm_at(&mut self, world: &mut World, inc: &Increment, dt: f64) -> f64 {
        self.evaluations += 1;
        {
            let mut fluid = world.resource_mut::<FluidPressure>();
            let fluid = &mut *fluid;
            for (i, &d) in inc.dp.iter().enumerate() {
                fluid.y[i] = fluid.u[i] + d;
                fluid.v[i] = if dt > 0.0 { d / dt } else { 0.0 };
            }
        }
        newton::evaluate_at(world, &inc.du, dt);
        newton::constrained_mask(world, &self.bc_mask, &mut self.constrained);
        for i in 0..self.pressure_mask.len() {
            self.prescribed[4 * i..4 * i + 3].copy_from_slice(&self.constrained[3 * i..3 * i + 3]);
            self.prescribed[4 * i + 3] = self.pressure_mask[i];
        }
        residual(world, &self.prescribed, &mut self.r);
        let m = measure(&self.r);
        if m.is_finite() { m } else { f64::INFINITY }
    }

    /// (−J)p = R at the evaluated state, the diagonal damped first if `damped`.
    fn direction(&mut self, world: &mut World, damped: bool) -> Result<Vec<f64>, String> {
        let start = std::time::Instant::now();
        // A distributed run's ranks assemble their rows (`model_host`).
        let j = super::model_host::assemble_multiphysics(world, &self.pattern);
        let shift = if damped {
            self.damping(&j)
        } else {
            vec![0.0; self.r.len()]
        };
        let assembled = std::time::Instant::now();
        self.assembly_time += assembled - start;
        let p = j
            .solve_negated(&self.prescribed, &shift, &self.r)
            .map_err(|e| e.to_string());
        self.solve_time += assembled.elapsed();
        p
    }

    /// What `quasiStaticsDampTangent` adds to the diagonal of −J (prescribed rows aside):
    /// (s₁ − 1) diag + s₂ ‖s₁ diag‖∞.
    fn damping(&self, j: &Matrix4) -> Vec<f64> {
        let s1 = self.params.damped_scale;
        let d: Vec<f64> = j
            .diagonal()
            .iter()
            .zip(&self.prescribed)
            .map(|(&v, &fixed)| if fixed { 0.0 } else { -v })
            .collect();
        let inf = d.iter().fold(0.0_f64, |m, v| m.max((s1 * v).abs()));
        d.iter()
            .map(|v| (s1 - 1.0) * v + self.params.damped_shift * inf)
            .collect()
    }

    fn attempt(&mut self, world: &mut World, step: u64, t: f64, t_prev: f64) -> Attempt {
        let dt = t - t_prev;
        self.assembly_time = std::time::Duration::ZERO;
        self.solve_time = std::time::Duration::ZERO;
        self.evaluations = 0;
        newton::set_time(world, t, t_prev, step);
        let du = newton::prescribed_increments(world, t, t_prev);
        let (dp, bad) = fluid_pressure::prescribed_increments(
            world.resource::<BoundaryConditions>(),
            world.resource::<PointData>(),
            &world.resource::<FluidPressure>().u,
            t,
            t_prev,
        );
        {
            let mut status = world.resource_mut::<RunStatus>();
            if status.bad_condition.is_none() {
                status.bad_condition = bad;
            }
        }
        newton::apply_body_force(world, t);
        newton::apply_prescribed_temperature(world, t, t_prev);
        let mut inc = Increment { du, dp };
        let mut norm = self.norm_at(world, &inc, dt);
        let tolerance = match self.params.tolerance {
            Tolerance::Absolute(tol) => tol,
            Tolerance::Relative(tol) => tol * reaction_norm(world, &self.prescribed),
        };
        let use_predictor =
            (step > 1 || self.params.initialize_predictor) && !self.params.disable_heuristics;
        let mut iteration = 1;
        let mut detail = None;
        super::iteration_observer::report(Load, step, 0, norm, tolerance);
        while norm > tolerance && iteration <= self.params.max_iterations {
            let p: Vec<f64> = if iteration == 1 && use_predictor {
                self.predictor
                    .iter()
                    .zip(&self.prescribed)
                    .map(|(&v, &fixed)| if fixed { 0.0 } else { v * dt })
                    .collect()
            } else {
                let heuristics = !self.params.disable_heuristics;
                let solved = direction_with_retry(iteration > 50, heuristics, &mut |damped, _| {
                    self.direction(world, damped)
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
                let base = inc.clone();
                line_search_length(norm, true, &mut |a| {
                    let n = self.norm_at(world, &base.plus(&p, a), dt);
                    (n, dot(&p, &self.r))
                })
            };
            inc.add(&p, alpha);
            norm = self.norm_at(world, &inc, dt);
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
        // Accept: u += Δu, U += ΔU, predictor = (Δu, ΔU)/Δt.
        let rate = |d: f64| if dt > 0.0 { d / dt } else { 0.0 };
        {
            let mut kin = world.resource_mut::<Kinematics>();
            for (i, d) in inc.du.iter().enumerate() {
                kin.displacement[i] += *d;
                for c in 0..3 {
                    self.predictor[4 * i + c] = rate(d[c]);
                }
            }
        }
        let mut fluid = world.resource_mut::<FluidPressure>();
        for (i, &d) in inc.dp.iter().enumerate() {
            fluid.u[i] += d;
            self.predictor[4 * i + 3] = rate(d);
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
            evaluation_time: Default::default(),
            linear: Default::default(),
        })
    }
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

/// R = ((f + b) V, F V) per point, zero on the `prescribed` rows.
fn residual(world: &World, prescribed: &[bool], r: &mut Vec<f64>) {
    let points = world.resource::<PointData>();
    let kin = world.resource::<Kinematics>();
    let fluid = world.resource::<FluidPressure>();
    r.clear();
    for i in 0..points.len() {
        let v = points.volume[i];
        let f = (kin.force_density[i] + kin.external_force_density[i]) * v;
        for (c, value) in [f.x, f.y, f.z, fluid.flux_density[i] * v]
            .into_iter()
            .enumerate()
        {
            r.push(if prescribed[4 * i + c] { 0.0 } else { value });
        }
    }
}

/// ‖(f V, F V)‖₂ over the prescribed rows: the reaction a relative tolerance scales.
fn reaction_norm(world: &World, prescribed: &[bool]) -> f64 {
    let points = world.resource::<PointData>();
    let kin = world.resource::<Kinematics>();
    let fluid = world.resource::<FluidPressure>();
    let mut s = 0.0;
    for i in 0..points.len() {
        let v = points.volume[i];
        let f = kin.force_density[i] * v;
        for (c, value) in [f.x, f.y, f.z, fluid.flux_density[i] * v]
            .into_iter()
            .enumerate()
        {
            if prescribed[4 * i + c] {
                s += value * value;
            }
        }
    }
    s.sqrt()
}

/// The multiphysics counterpart of `quasi_static::run` (same arguments and outcomes; see the
/// module docs).
///
/// # Errors
/// As `quasi_static::run`.
pub fn run<E>(
    world: &mut World,
    params: &QuasiStaticParams,
    previous_velocity: &[DVec3],
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
    on_reduction: &mut dyn FnMut(&mut World),
    on_warning: &mut dyn FnMut(String),
) -> Result<Finish, QuasiStaticError<E>> {
    let n = world.resource::<PointData>().len();
    let mut predictor = vec![0.0; 4 * n];
    if params.initialize_predictor && previous_velocity.len() == n {
        for (i, v) in previous_velocity.iter().enumerate() {
            predictor[4 * i..4 * i + 3].copy_from_slice(&v.to_array());
        }
    }
    let bc_mask = newton::prescribed_mask(world);
    let pressure_mask = fluid_pressure::prescribed_mask(world.resource::<BoundaryConditions>(), n);
    let mut s = Stepper {
        params,
        constrained: bc_mask.clone(),
        bc_mask,
        pressure_mask,
        prescribed: vec![false; 4 * n],
        pattern: std::sync::Arc::new(super::tangent::pattern_of(world)),
        predictor,
        r: Vec::with_capacity(4 * n),
        on_warning,
        assembly_time: std::time::Duration::ZERO,
        solve_time: std::time::Duration::ZERO,
        evaluations: 0,
    };
    super::quasi_static::drive(world, params, &mut s, on_step, on_reduction)
}

/// y = X + u, v = the last accepted step's rate, Y = U: the converged state Peridigm hands to
/// `executeExplicit` after a `Switch to Verlet`.
fn restore_converged(world: &mut World, predictor: &[f64]) {
    world.resource_scope(|world, mut kin: Mut<Kinematics>| {
        let points = world.resource::<PointData>();
        for i in 0..points.len() {
            kin.current[i] = points.reference[i] + kin.displacement[i];
            kin.velocity[i] =
                DVec3::new(predictor[4 * i], predictor[4 * i + 1], predictor[4 * i + 2]);
        }
    });
    let mut fluid = world.resource_mut::<FluidPressure>();
    let fluid = &mut *fluid;
    fluid.y.clone_from(&fluid.u);
}
