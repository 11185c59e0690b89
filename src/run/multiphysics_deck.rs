//! Which solvers a `Multiphysics: 1` deck runs with (`crate::world::multiphysics`).
//!
//! Peridigm's `executeQuasiStatic` solves for the displacement and the fluid pressure
//! (`systems::solver::multiphysics_quasi_static`); its `executeExplicit` never touches the
//! pressure, so Verlet runs the coupled force at the pressure the run holds (the initial one,
//! or where a QuasiStatic solver left it). `NOXQuasiStatic` and `Implicit` have multiphysics
//! branches of their own (NOX's residual callbacks, a backward-Euler fluid step in the Newmark
//! loop) that this build does not implement: exit 3.
use crate::deck::{DeckError, ParamList};
use crate::world::Model;

use super::solvers::{SolverKind, SolverSpec};

/// Exit 3 for a solver list of a multiphysics run that is neither QuasiStatic nor Verlet.
///
/// # Errors
/// See the module docs.
pub fn check_solver(model: &Model, list: &ParamList, spec: &SolverSpec) -> Result<(), DeckError> {
    if !model.multiphysics() {
        return Ok(());
    }
    let name = match spec.kind {
        SolverKind::QuasiStatic(_) | SolverKind::Verlet { .. } => return Ok(()),
        SolverKind::NoxQuasiStatic(_) => "NOXQuasiStatic",
        SolverKind::Implicit(_) => "Implicit",
        SolverKind::ImplicitDiffusion(_) => "ImplicitDiffusion",
    };
    Err(DeckError::unsupported(
        list.span_of(name),
        &format!("Multiphysics with {name}"),
        "not implemented: this build solves a multiphysics deck with QuasiStatic (displacement \
         and fluid pressure) or runs it with Verlet (which, as in Peridigm, leaves the fluid \
         pressure alone)",
    ))
}
