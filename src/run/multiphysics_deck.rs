//! Which solvers a `Multiphysics: 1` deck runs with (`crate::world::multiphysics`).
//!
//! Peridigm's `executeQuasiStatic`, `executeNOXQuasiStatic` and `executeImplicit` solve for the
//! displacement and the fluid pressure (`systems::solver::multiphysics_quasi_static`,
//! `…::multiphysics_nox`, `…::multiphysics_implicit`); its `executeExplicit` never touches the
//! pressure, so Verlet runs the coupled force at the pressure the run holds (the initial one,
//! or where another solver left it). `ImplicitDiffusion` has no multiphysics branch upstream
//! (it solves the temperature): exit 3. Every NOX choice the plain solve takes, the multiphysics
//! solve takes too.
use crate::deck::{DeckError, ParamList};
use crate::world::Model;

use super::solvers::{SolverKind, SolverSpec};

/// Exit 3 for a solver (or a NOX option) a multiphysics run does not implement.
///
/// # Errors
/// See the module docs.
pub fn check_solver(model: &Model, list: &ParamList, spec: &SolverSpec) -> Result<(), DeckError> {
    if !model.multiphysics() {
        return Ok(());
    }
    let name = match &spec.kind {
        SolverKind::Implicit(_) => return storage_is_positive(model, list),
        SolverKind::QuasiStatic(_) | SolverKind::Verlet { .. } | SolverKind::NoxQuasiStatic(_) => {
            return Ok(());
        }
        SolverKind::ImplicitDiffusion(_) => "ImplicitDiffusion",
    };
    Err(DeckError::unsupported(
        list.span_of(name),
        &format!("Multiphysics with {name}"),
        "not implemented: this build solves a multiphysics deck with QuasiStatic, \
         NOXQuasiStatic or Implicit (displacement and fluid pressure) or runs it with Verlet \
         (which, as in Peridigm, leaves the fluid pressure alone)",
    ))
}

/// Exit 2 unless every block's ρ_f c_f (`Fluid density` × `Fluid compressibility`) is
/// positive: the Implicit pressure row divides the flux by it (`multiphysics_implicit`; so does
/// upstream's first residual), and a zero or negative one gives infinite pressures or a
/// diffusion that runs backwards in time.
fn storage_is_positive(model: &Model, list: &ParamList) -> Result<(), DeckError> {
    for m in &model.materials.0 {
        if let systems::material::MaterialModel::MultiphysicsElastic(p) = m {
            let storage = p.fluid_density * p.fluid_compressibility;
            // Both are finite (`multiphysics_params`), so the product is never NaN.
            if storage <= 0.0 {
                return Err(DeckError::invalid(
                    list.span_of("Implicit"),
                    "Implicit",
                    format!(
                        "with Multiphysics the fluid pressure's time derivative is the flux over \
                         Fluid density × Fluid compressibility, which must be positive; found \
                         {} × {} = {storage}",
                        p.fluid_density, p.fluid_compressibility
                    ),
                ));
            }
        }
    }
    Ok(())
}
