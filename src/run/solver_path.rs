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
//! `BondForces` array comes back zeroed (`super::leave_pair_force_path`).
//!
//! Under `mpirun` each rank's world switches the same way, at the same solvers (docs/MPI.md
//! "Solver sequences"), with the plan decided on the global model at the setup and restricted
//! to the rank's points (a rank's world lacks the families of its outer ghosts, so it cannot
//! decide for itself). The rank world keeps Peridigm's ghost layers, of which the path reads
//! one. Serially the plan is decided at each solver's start on the state it starts from; both
//! decide alike, since what the solvers before change (positions, velocities, bond damage by a
//! critical stretch, equal at a bond's two copies where no per-point stretch differs) is
//! nothing the plan reads. A model whose bonds join points of different critical stretches (the
//! serial path reads d_ji from the far end's family) is left in Peridigm's order on the ranks,
//! as in an all-Verlet run.
use bevy_ecs::prelude::*;
use systems::material::pair_force::{PairForcePlan, takes_pair_forces};

use super::{SolverKind, SolverSpec, all_explicit};

/// Present while the `Verlet` solvers of a sequence may take the pair-force path (not with
/// `--peridigm-order`, which removes it): a rank's plan, or `None` in a serial run, which
/// decides at each solver's start.
#[derive(Resource, Debug, Clone, Default)]
pub struct PairForcesPerSolver(Option<PairForcePlan>);

/// Whether `solvers` is a sequence (some solver is not `Verlet`, some is) whose Verlet solvers
/// may take the path.
pub(crate) fn is_mixed_sequence(solvers: &[SolverSpec]) -> bool {
    !all_explicit(solvers)
        && solvers
            .iter()
            .any(|s| matches!(s.kind, SolverKind::Verlet { .. }))
}

/// Marks a sequence whose Verlet solvers may take the path: serially (`rank_plan` `None`)
/// the plan is decided at each solver's start, on the state it starts from; a rank takes
/// `rank_plan`.
pub(crate) fn allow(world: &mut World, solvers: &[SolverSpec], rank_plan: Option<PairForcePlan>) {
    if is_mixed_sequence(solvers) {
        world.insert_resource(PairForcesPerSolver(rank_plan));
    }
}

/// Before a `Verlet` solver of a marked sequence: takes the path if the model, as it stands,
/// allows it (see the module docs); otherwise the solver runs in Peridigm's order.
pub(crate) fn enter_verlet(world: &mut World) {
    let Some(PairForcesPerSolver(rank_plan)) = world.get_resource::<PairForcesPerSolver>() else {
        return;
    };
    if takes_pair_forces(world) {
        return;
    }
    let plan = match rank_plan {
        Some(plan) => Ok(plan.clone()),
        None => PairForcePlan::of(world),
    };
    if let Ok(plan) = plan {
        super::take_pair_force_path(world, plan);
    }
}

/// After a `Verlet` solver of a marked sequence: back to Peridigm's order, every per-bond
/// array restored, when one of the `later` solvers is not `Verlet`.
pub(crate) fn leave_verlet(world: &mut World, later: &[SolverSpec]) {
    if !world.contains_resource::<PairForcesPerSolver>() || all_explicit(later) {
        return;
    }
    super::leave_pair_force_path(world);
}
