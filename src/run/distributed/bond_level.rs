//! Distributed runs of the bond-level correspondence models (the bond-associated and the
//! hypoelastic ones, every model `world::bond_associated_params::bond_level_list` names;
//! docs/MPI.md, "Bond-level correspondence models").
//!
//! Their force at an owned point i reads the force states T_b of the bonds of i and of i's
//! neighbours k (f_i −= T_ki V_k), and T_ki reads the point gradients (F, Ḟ or L) and the
//! weighted volumes of every point of k's family (the bond gradient averages F_k and F_j; the
//! stress or non-homogeneity integral S_k sums over k's bonds with ½/w_k + ½/w_j). Those are
//! computed from the families of the neighbours' neighbours (Peridigm
//! `Peridigm_BondAssociatedCorrespondenceMaterial.cpp`, `Peridigm_HypoelasticCorrespondenceMaterial.cpp`,
//! `correspondence.cxx`: `computeForce` loops over the neighbours' gradients). So the ranks
//! hold one more ghost layer with families than the other models (`ghosts::layered_points`:
//! the points two hops from an owned point keep their families, those three hops away are
//! held for their positions and velocities), and every ghost within two hops evaluates its
//! gradients, bond states and weighted volumes redundantly, exactly as its owner does.
//!
//! What the outermost layer (three hops, no family) cannot compute is exchanged from the
//! owners:
//! * the hypoelastic J_n of every ghost, after every drift and before every implicit
//!   evaluation: the current volumes J_j V_j of the three-hop points enter the two-hop
//!   points' gradient weights, velocity gradients and weighted volumes, and J evolves from the
//!   point's own velocity gradient (J_{n+1} = J_n (1 + tr L Δt)), which a point without its
//!   family does not have;
//! * the bond-associated weighted volume w (computed once, at initialisation, as Peridigm
//!   does), once: the two-hop points' stress integrals read it at the three-hop points.
//!
//! The ghosts' force densities are then cleared after every model evaluation: they are not
//! the run's (the owners compute them; the owned force reads none of them), and at the edge
//! of the held layers they read incomplete families (a hypoelastic point without its family
//! has w = 0, so its neighbours' ½/w is infinite), which the non-finite check of the step
//! would take for the run's.
use bevy_ecs::prelude::*;
use components::point::Kinematics;
use systems::material::bond_associated_kinematics::BondAssociatedState;
use systems::material::hypoelastic::{HypoelasticState, N};
use systems::material::{BlockMaterials, MaterialModel};
use systems::schedule::{ModelEvaluation, ModelEvaluationSystems, VerletStep, VerletSystems};

use super::{GhostPositions, exchange_ghost_positions_and_velocities, timed_exchange};
use crate::deck::{DeckError, ParamList};
use crate::parallel::comm::exchange_scalars;

/// The ghost layers with families a run with a bond-level model needs beyond the other
/// models' one: 1 when the deck has one (its force reads a second ring of families), else 0.
///
/// # Errors
/// A malformed `Materials` list.
pub(super) fn extra_family_layers(deck: &ParamList) -> Result<usize, DeckError> {
    Ok(usize::from(
        crate::world::bond_associated_params::bond_level_list(deck)?.is_some(),
    ))
}

/// Which of the bond-level states a run exchanges, decided on the global model so that every
/// rank takes part in every exchange (a rank without such points sends and receives too).
#[derive(Resource, Debug, Clone, Copy)]
struct BondLevelRun {
    /// Some block is hypoelastic.
    hypoelastic: bool,
    /// Some block is bond-associated.
    bond_associated: bool,
}

/// The ghosts' values of one per-point field of state `R` from their owners, where
/// `wanted` says the run has the model. A rank without such points (whose state is empty)
/// takes part with a stand-in of `fill` per local point: what it sends is then no point of
/// the model's, and what it receives is dropped.
fn exchange_point_field<R: Resource<Mutability = bevy_ecs::component::Mutable>>(
    world: &mut World,
    wanted: fn(&BondLevelRun) -> bool,
    field: fn(&mut R) -> &mut Vec<f64>,
    fill: f64,
) {
    if !world.get_resource::<BondLevelRun>().is_some_and(wanted) {
        return;
    }
    let n = world.resource::<Kinematics>().current.len();
    timed_exchange(world, |comm, plan, world| {
        let mut state = world.resource_mut::<R>();
        let values = field(&mut state);
        let mut stand_in = (values.len() != n).then(|| vec![fill; n]);
        let values = stand_in.as_mut().unwrap_or(values);
        exchange_scalars(comm, plan, &mut [&mut values[..]]);
    });
}

/// The ghosts' hypoelastic J_n from their owners (in runs with hypoelastic blocks; J is 1
/// on the points of other materials).
pub(super) fn exchange_ghost_jacobian(world: &mut World) {
    exchange_point_field::<HypoelasticState>(world, |r| r.hypoelastic, |s| &mut s.jacobian[N], 1.0);
}

/// The ghosts' bond-associated weighted volumes from their owners (in runs with
/// bond-associated blocks); once, after initialisation.
fn exchange_ghost_weighted_volume(world: &mut World) {
    exchange_point_field::<BondAssociatedState>(
        world,
        |r| r.bond_associated,
        |s| &mut s.weighted_volume,
        0.0,
    );
}

/// Zeroes the ghosts' force densities (every ghost is received from its owner once, so the
/// plan's receive lists are the ghosts).
fn clear_ghost_forces(world: &mut World) {
    let Some(g) = world.get_non_send::<GhostPositions>() else {
        return;
    };
    let plan = std::rc::Rc::clone(&g.plan);
    let mut kin = world.resource_mut::<Kinematics>();
    for (_, ghosts) in &plan.receives {
        for &l in ghosts {
            kin.force_density[l as usize] = components::DVec3::ZERO;
        }
    }
}

/// Sets up a rank's world (with its `GhostPositions`) for the bond-level models: the
/// weighted volumes now, J with every ghost exchange, the ghost forces cleared after every
/// evaluation.
pub(super) fn prepare(world: &mut World, materials: &BlockMaterials) {
    let has = |f: fn(&MaterialModel) -> bool| materials.0.iter().any(f);
    world.insert_resource(BondLevelRun {
        hypoelastic: has(|m| matches!(m, MaterialModel::Hypoelastic(_))),
        bond_associated: has(|m| matches!(m, MaterialModel::BondAssociatedCorrespondence(_))),
    });
    exchange_ghost_weighted_volume(world);
    world.schedule_scope(VerletStep, |_, schedule| {
        schedule.add_systems(
            exchange_ghost_jacobian
                .after(exchange_ghost_positions_and_velocities)
                .before(super::contact::exchange_contact_ghosts)
                .before(VerletSystems::Evaluate),
        );
    });
    world.schedule_scope(ModelEvaluation, |_, schedule| {
        schedule.add_systems(clear_ghost_forces.after(ModelEvaluationSystems::Contact));
    });
}
