//! The pair-force path for the `Verlet` solvers of a solver sequence (issue 27).
//!
//! A run whose solvers are all `Verlet` takes the path for the whole run when its model allows
//! (`systems::material::pair_force`, "When it applies"). A sequence with `QuasiStatic`,
//! `Implicit` or NOX solvers (`twist_and_pull`: a QuasiStatic twist, then a Verlet pull) runs
//! those in Peridigm's order, whose tangents read the stored force states t_ij, and takes the
//! path during each `Verlet` solver: [`enter_verlet`] before the solver's first evaluation
//! (`initialize_verlet`), [`leave_verlet`] after it where a later solver is implicit.
//!
//! What the solvers hand each other is per point (positions, velocities, θ, m, the force
//! density) or the bond damage, which both evaluations keep in `BondDamage` (the compact
//! layout's in-place damage is expanded back into d^N = d^NP1, equal between steps). The
//! implicit solvers evaluate the force states afresh at their first residual, so the released
//! `BondForces` array comes back zeroed, as `Simulation::use_peridigm_order` restores it.
use bevy_ecs::prelude::*;
use components::bonds::{BondFamily, BondForces};
use systems::material::pair_force::{PairForceEvaluation, PairForcePlan, compact};

use super::{SolverKind, SolverSpec, all_explicit};

/// Present while the `Verlet` solvers of a sequence may take the pair-force path (not with
/// `--peridigm-order`, which removes it).
#[derive(Resource, Debug, Clone, Copy, Default)]
pub struct PairForcesPerSolver;

/// Marks a sequence (some solver is not `Verlet`, some is) whose Verlet solvers may take the
/// path; the plan itself is decided at each solver's start, on the state it starts from.
pub(crate) fn allow(world: &mut World, solvers: &[SolverSpec]) {
    if !all_explicit(solvers)
        && solvers
            .iter()
            .any(|s| matches!(s.kind, SolverKind::Verlet { .. }))
    {
        world.insert_resource(PairForcesPerSolver);
    }
}

/// Before a `Verlet` solver of a marked sequence: takes the path if the model, as it stands,
/// allows it (see the module docs); otherwise the solver runs in Peridigm's order.
pub(crate) fn enter_verlet(world: &mut World) {
    if !world.contains_resource::<PairForcesPerSolver>()
        || world
            .get_resource::<PairForceEvaluation>()
            .is_some_and(|p| p.0.is_some())
    {
        return;
    }
    if let Ok(plan) = PairForcePlan::of(world) {
        super::take_pair_force_path(world, plan);
    }
}

/// After a `Verlet` solver of a marked sequence: back to Peridigm's order, every per-bond
/// array restored, when one of the `later` solvers is not `Verlet`.
pub(crate) fn leave_verlet(world: &mut World, later: &[SolverSpec]) {
    if !world.contains_resource::<PairForcesPerSolver>() || all_explicit(later) {
        return;
    }
    compact::expand(world);
    if world.remove_resource::<PairForceEvaluation>().is_some() {
        let n_bonds = world.resource::<BondFamily>().n_bonds();
        world.resource_mut::<BondForces>().t = vec![0.0; n_bonds];
    }
}
