//! `Implicit` of a `Multiphysics: 1` run: Newmark-β for the displacement (as
//! `super::implicit`) and backward Euler for the fluid pressure, solved together by Newton over
//! four unknowns per point (Peridigm `src/core/Peridigm.cpp`, `executeImplicit` with
//! `analysisHasMultiphysics`).
//!
//! Step n → n+1 with Δt = `Fixed dt`: the displacement predictor ũ, ṽ and the mechanical
//! residual r_u = βΔt²(ρa − f − b) per unit volume are those of `super::implicit`; the pressure
//! starts from upstream's predictor U = Uₙ + Δt Vₙ, and its residual row is the backward-Euler
//! step of the mass balance ρ_f c_f ∂U/∂t = F (Katiyar, Foster & Sharma, eq. 34, which
//! upstream's comments cite),
//!
//!   r_U = (U − Uₙ)/Δt − F/(ρ_f c_f),
//!
//! F the `Flux_Density` of `Multiphysics Elastic` at (y, U), ρ_f = `Fluid density`,
//! c_f = `Fluid compressibility` of the point's block. Prescribed rows (displacement and
//! `Prescribed Fluid Pressure U`, whose U is Uₙ + ΔU_BC) are zero. Newton with the Jacobian
//!
//!   ∂r_u/∂(y, U) = ρI − βΔt² J_u,   ∂r_U/∂U = I/Δt − J_UU/(V ρ_f c_f),   ∂r_U/∂y = −J_Uy/(V ρ_f c_f),
//!
//! J = ∂((f V), (F V))/∂(y, U) the analytic 4×4-block tangent of `super::multiphysics_tangent`
//! (its mechanical rows carry the row volume as `super::implicit`'s K does, so a run whose
//! fluid is at rest takes that solver's iterates), solved by sparse LU, while
//! ‖r‖₂ > `Absolute Tolerance` and at most `Maximum Solver Iterations` + 1 solves. At the end
//! of the step V = (U − Uₙ)/Δt.
//!
//! Upstream's branch is unfinished, and this module does not copy it: its first residual has
//! r_U = (U − Uₙ)/Δt − F/(ρ_f c_f) but the one inside the Newton loop drops the division
//! ("TODO: Values for fluid density and compressibility other than 1.0 and 1.0 need to be
//! added"), which subtracts a mass rate from a pressure rate (F carries ρ_f/μ, see
//! `multiphysics_elastic`) and changes the equation between iterations; and it never updates
//! `Fluid_Pressure_V`, so its predictor Uₙ + ΔtVₙ stays that of the run's start (it prints
//! "This happens and may not supposed to." every step).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};

use super::implicit::{
    ImplicitError, ImplicitParams, StepReport, check_converged, finish_step, newmark_predictor,
    set_newmark_kinematics,
};
use super::iteration_observer::Stepping::Time;
use super::multiphysics_quasi_static::pressure_increments;
use super::newton;
use super::sparse;
use crate::bc::BoundaryConditions;
use crate::bc::fluid_pressure;
use crate::material::BlockMaterials;
use crate::material::multiphysics_elastic::{FluidPressure, params_of};

/// ρ_f c_f of every point (0 where the block is not `Multiphysics Elastic`, which the deck
/// checks rule out).
fn storage(world: &World) -> Vec<f64> {
    let points = world.resource::<PointData>();
    let mats = world.resource::<BlockMaterials>();
    (0..points.len())
        .map(|i| {
            params_of(mats, points.block[i])
                .map_or(0.0, |p| p.fluid_density * p.fluid_compressibility)
        })
        .collect()
}

/// The multiphysics counterpart of `implicit::run` (same arguments and outcomes; see the
/// module docs).
///
/// # Errors
/// As `implicit::run`.
pub fn run<E>(
    world: &mut World,
    params: &ImplicitParams,
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), E>,
    on_warning: &mut dyn FnMut(String),
) -> Result<u64, ImplicitError<E>> {
    let dt = params.dt;
    let bdt2 = params.beta * dt * dt;
    let density = world.resource::<PointData>().density.clone();
    let volume = world.resource::<PointData>().volume.clone();
    let n = density.len();
    let rho_c = storage(world);
    let displacement_mask = newton::prescribed_mask(world);
    let pressure_mask = fluid_pressure::prescribed_mask(world.resource::<BoundaryConditions>(), n);
    let prescribed: Vec<bool> = (0..4 * n)
        .map(|k| match k % 4 {
            3 => pressure_mask[k / 4],
            c => displacement_mask[3 * (k / 4) + c],
        })
        .collect();
    let pattern = std::sync::Arc::new(super::tangent::pattern_of(world));
    // The diagonal the Jacobian adds to −(scaled J): ρ on the force rows, 1/Δt on the pressure's.
    let shift: Vec<f64> = (0..4 * n)
        .map(|k| if k % 4 == 3 { 1.0 / dt } else { density[k / 4] })
        .collect();
    let mut r = vec![0.0; 4 * n];
    let residual = |world: &World, p_n: &[f64], r: &mut [f64]| {
        let kin = world.resource::<Kinematics>();
        let fluid = world.resource::<FluidPressure>();
        for i in 0..n {
            let v = bdt2
                * (density[i] * kin.acceleration[i]
                    - kin.force_density[i]
                    - kin.external_force_density[i]);
            let q = (fluid.y[i] - p_n[i]) / dt - fluid.flux_density[i] / rho_c[i];
            for (c, value) in [v.x, v.y, v.z, q].into_iter().enumerate() {
                r[4 * i + c] = if prescribed[4 * i + c] { 0.0 } else { value };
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
        let dp_bc = pressure_increments(world, t, t_prev);
        let (u_tilde, v_tilde) = newmark_predictor(world, params);
        let mut u = u_tilde.clone();
        let (p_n, mut p) = {
            let kin = world.resource::<Kinematics>();
            let fluid = world.resource::<FluidPressure>();
            for i in 0..n {
                for c in 0..3 {
                    if displacement_mask[3 * i + c] {
                        u[i][c] = kin.displacement[i][c] + du_bc[i][c];
                    }
                }
            }
            let p: Vec<f64> = (0..n)
                .map(|i| {
                    if pressure_mask[i] {
                        fluid.u[i] + dp_bc[i]
                    } else {
                        fluid.u[i] + dt * fluid.v[i]
                    }
                })
                .collect();
            (fluid.u.clone(), p)
        };
        let set_state = |world: &mut World, u: &[DVec3], p: &[f64]| {
            set_newmark_kinematics(world, params, u, (&u_tilde, &v_tilde));
            {
                let mut fluid = world.resource_mut::<FluidPressure>();
                let fluid = &mut *fluid;
                for i in 0..n {
                    fluid.y[i] = p[i];
                    fluid.v[i] = (p[i] - p_n[i]) / dt;
                }
            }
            super::model_host::evaluate_model(world);
        };
        set_state(world, &u, &p);
        let mut norm = residual(world, &p_n, &mut r);
        let mut iteration = 0;
        let mut detail = None;
        super::iteration_observer::report(Time, step, 0, norm, params.tolerance);
        while norm > params.tolerance && iteration <= params.max_iterations {
            let mut j = super::model_host::assemble_multiphysics(world, &pattern);
            // Rows scaled so that −J + shift is ∂r/∂(y, U) (module docs).
            let pat = &*pattern;
            for i in 0..n {
                let fluid_scale = 1.0 / (volume[i] * rho_c[i]);
                for blk in &mut j.values[pat.offsets[i]..pat.offsets[i + 1]] {
                    for (row, values) in blk.iter_mut().enumerate() {
                        let s = if row == 3 { fluid_scale } else { bdt2 };
                        for v in values.iter_mut() {
                            *v *= s;
                        }
                    }
                }
            }
            let rhs: Vec<f64> = r.iter().map(|v| -v).collect();
            let solved = {
                let _timed = crate::timing::Phase::LinearSolve.start();
                j.solve_negated(&prescribed, &shift, &rhs)
            };
            match solved {
                Ok(d) => {
                    for i in 0..n {
                        u[i] += DVec3::new(d[4 * i], d[4 * i + 1], d[4 * i + 2]);
                        p[i] += d[4 * i + 3];
                    }
                }
                Err(e) => {
                    detail = Some(e.to_string());
                    break;
                }
            }
            set_state(world, &u, &p);
            norm = residual(world, &p_n, &mut r);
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
        {
            // U_{n+1} and V = (U_{n+1} − Uₙ)/Δt (set by the last evaluation).
            let mut fluid = world.resource_mut::<FluidPressure>();
            let fluid = &mut *fluid;
            fluid.u.copy_from_slice(&p);
        }
        finish_step(world, &report, on_step)?;
    }
    Ok(params.steps)
}
