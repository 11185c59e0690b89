//! The `ImplicitDiffusion` solver list (Peridigm `src/core/Peridigm.cpp`,
//! `executeImplicitDiffusion`; spec §6.8) and the rules that tie it to `Diffusion` blocks and
//! to the degrees of freedom of the sequence.
use systems::material::MaterialModel;
use systems::solver::implicit_diffusion::ImplicitDiffusionParams;

use super::solvers::{SolverKind, SolverSpec};
use crate::deck::{DeckError, ParamList};
use crate::world::Model;

const KEYS: &[&str] = &[
    "Number of Load Steps",
    "Time Steps",
    "Maximum Solver Iterations",
    "Relative Tolerance",
    "Absolute Tolerance",
    "Belos Linear Solver",
    "Belos Maximum Iterations",
    "Belos Relative Tolerance",
    "Belos Print Status",
];

/// The settings of one `ImplicitDiffusion` list with its load-step `times` (read as
/// QuasiStatic's, `implicit::load_step_times`). Defaults are upstream's: 10 iterations,
/// relative tolerance 1e-6 (`Absolute Tolerance` replaces it when given), Belos tolerance
/// 1e-4. `Belos Linear Solver` names BlockCG (default) or BlockGMRES; the matrix is symmetric
/// positive definite, so this build solves with conjugate gradients either way, to the same
/// tolerance. `Belos Print Status` only prints upstream.
///
/// # Errors
/// Unknown keys, non-positive tolerances or iteration counts.
pub fn params(list: &ParamList, times: Vec<f64>) -> Result<ImplicitDiffusionParams, DeckError> {
    list.check_keys(KEYS)?;
    let positive = |key: &str, default: f64| -> Result<f64, DeckError> {
        let v = list.f64(key)?.unwrap_or(default);
        if !(v.is_finite() && v > 0.0) {
            return Err(DeckError::invalid(
                list.span_of(key),
                key,
                format!("must be positive, found {v}"),
            ));
        }
        Ok(v)
    };
    let count = |key: &str| -> Result<Option<i64>, DeckError> {
        let v = list.i64(key)?;
        if let Some(v) = v
            && !(0..=i32::MAX as i64).contains(&v)
        {
            return Err(DeckError::invalid(
                list.span_of(key),
                key,
                format!("must be a whole number ≥ 0, found {v}"),
            ));
        }
        Ok(v)
    };
    let absolute = list.contains("Absolute Tolerance");
    let tolerance = if absolute {
        positive("Absolute Tolerance", 0.0)?
    } else {
        positive("Relative Tolerance", 1.0e-6)?
    };
    list.str("Belos Linear Solver")?;
    list.bool("Belos Print Status")?;
    Ok(ImplicitDiffusionParams {
        times,
        max_iterations: count("Maximum Solver Iterations")?.unwrap_or(10) as u32,
        tolerance,
        absolute,
        linear_tolerance: positive("Belos Relative Tolerance", 1.0e-4)?,
        linear_max_iterations: count("Belos Maximum Iterations")?.map(|v| v as usize),
    })
}

/// Peridigm takes the degrees of freedom from the first solver list (`Solve For Displacement`,
/// default true, and `Solve For Temperature`, default false;
/// `Peridigm_DegreesOfFreedomManager.cpp`). `ImplicitDiffusion` solves for the temperature
/// only, so a sequence with one needs a first list with `Solve For Temperature: true` and
/// `Solve For Displacement: false`, every solver of it an ImplicitDiffusion one and every block
/// a `Diffusion` block; a `Diffusion` block needs ImplicitDiffusion solvers (its material has
/// no force, and Peridigm's other solvers never read the flux divergence).
///
/// # Errors
/// Any other combination is unsupported (exit 3), naming the list or block.
pub fn check_sequence(
    lists: &[&ParamList],
    specs: &[SolverSpec],
    model: &Model,
) -> Result<(), DeckError> {
    let diffusion = |s: &SolverSpec| matches!(s.kind, SolverKind::ImplicitDiffusion(_));
    let diffusion_block = model
        .materials
        .0
        .iter()
        .position(|m| matches!(m, MaterialModel::Diffusion(_)));
    let Some(first_diffusion) = specs.iter().position(diffusion) else {
        if let Some(b) = diffusion_block {
            return Err(DeckError::unsupported(
                &lists[0].span,
                "Material Model: Diffusion",
                format!(
                    "block {} is a Diffusion block, which only the ImplicitDiffusion solver \
                     evaluates (it has no force); use an ImplicitDiffusion solver",
                    model.blocks.0[b].name
                ),
            ));
        }
        return Ok(());
    };
    let first = lists[0];
    let displacement = first.bool("Solve For Displacement")?.unwrap_or(true);
    let temperature = first.bool("Solve For Temperature")?.unwrap_or(false);
    if displacement || !temperature {
        return Err(DeckError::unsupported(
            &lists[first_diffusion].span,
            "ImplicitDiffusion",
            format!(
                "ImplicitDiffusion solves for the temperature alone: the first solver list `{}` \
                 (which sets the degrees of freedom in Peridigm) needs \"Solve For Temperature\": \
                 true and \"Solve For Displacement\": false",
                first.name
            ),
        ));
    }
    if let Some(k) = specs.iter().position(|s| !diffusion(s)) {
        return Err(DeckError::unsupported(
            &lists[k].span,
            &format!("{} in a sequence with ImplicitDiffusion", specs[k].name),
            "the sequence solves for the temperature only, which the mechanical solvers do not",
        ));
    }
    if let Some(b) = model
        .materials
        .0
        .iter()
        .position(|m| !matches!(m, MaterialModel::Diffusion(_)))
    {
        return Err(DeckError::unsupported(
            &lists[first_diffusion].span,
            "ImplicitDiffusion with a mechanical material",
            format!(
                "block {} is not a Diffusion block; ImplicitDiffusion evaluates the flux \
                 divergence of Diffusion blocks only (Peridigm's mechanical materials have none, \
                 so their temperatures would be singular unknowns)",
                model.blocks.0[b].name
            ),
        ));
    }
    Ok(())
}

/// The start of an ImplicitDiffusion solver, as `executeImplicitDiffusion` orders it: the
/// prescribed temperatures and body forces at t₀, then the initial conditions again (so an
/// `Initial Temperature` overrides a prescribed one at t₀, and a later solver of a sequence
/// starts from the initial temperatures, as upstream), before the initial frame.
pub fn start(world: &mut bevy_ecs::world::World, t0: f64) {
    systems::solver::newton::apply_start_conditions(world, t0);
    world.resource_scope(
        |world, mut temps: bevy_ecs::change_detection::Mut<components::thermal::Temperatures>| {
            let bad = systems::bc::temperature::apply_initial_temperatures(
                world.resource::<systems::bc::BoundaryConditions>(),
                world.resource::<components::point::PointData>(),
                &mut temps,
            );
            let mut status = world.resource_mut::<systems::status::RunStatus>();
            if status.bad_condition.is_none() {
                status.bad_condition = bad;
            }
        },
    );
}

/// The run's error for a failed ImplicitDiffusion solver (`crate::error::Error::DiffusionFailed`,
/// exit 1), naming the step and what to change; the callback's own error passes through.
pub fn outcome<T>(
    world: &bevy_ecs::world::World,
    spec: &SolverSpec,
    result: Result<T, systems::solver::SolveError<crate::error::Error>>,
) -> Result<(), crate::error::Error> {
    use systems::solver::SolveError;
    let time = world.resource::<components::time::SimTime>();
    let (step, t) = (time.step, time.t);
    let reason = match result {
        Ok(_) => return Ok(()),
        Err(SolveError::Callback(e)) => return Err(e),
        Err(SolveError::NonFinite) => {
            let points = world.resource::<components::point::PointData>();
            let q = &world
                .resource::<systems::material::diffusion::FluxDivergence>()
                .0;
            let point = q.iter().position(|v| !v.is_finite()).unwrap_or(0);
            format!(
                "Flux_Divergence of point {} is not finite (NaN or infinite: the Coefficient \
                 over δ⁴|ξ| overflows, or a temperature is not finite); Peridigm stops here too (\"NaN detected in \
                 DiffusionMaterial::computeFluxDivergence()\")",
                points.global_id.get(point).copied().unwrap_or(0) + 1
            )
        }
        Err(SolveError::NotConverged {
            iteration,
            residual,
            tolerance,
            detail,
            ..
        }) => format!(
            "residual {residual:e} after {iteration} iterations, more than 100 times the \
             tolerance {tolerance:e}{}; Peridigm aborts the analysis here. Use more load steps, \
             a larger \"Maximum Solver Iterations\" or a smaller \"Belos Relative Tolerance\"",
            detail.map(|d| format!(" ({d})")).unwrap_or_default()
        ),
    };
    Err(crate::error::Error::DiffusionFailed {
        solver: spec.name.clone(),
        step,
        time: t,
        reason,
    })
}
