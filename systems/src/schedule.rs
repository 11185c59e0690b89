//! The only place where the order of systems is written.
//!
//! [`ModelEvaluation`] mirrors Peridigm's model evaluator (`src/core/Peridigm_ModelEvaluator.cpp`,
//! `evalModel`; spec §7.1): damage, precompute, synchronise, internal force, contact. The force
//! phase is split in two here: materials write per-bond force states, then one system gathers
//! them into force densities (see `material`). [`VerletStep`] follows the numbered steps of spec
//! §6.2. Parallelism lives inside the kernels (rayon over points), not between systems, so every
//! schedule runs on the single-threaded executor and every set is chained.
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{
    LogLevel, ScheduleBuildSettings, ScheduleConfigs, ScheduleLabel, SingleThreadedExecutor,
};
use bevy_ecs::system::ScheduleSystem;

use crate::bc::body_force::apply_body_force;
use crate::bc::prescribed_displacement::apply_prescribed_displacement_velocity;
use crate::bc::temperature::apply_prescribed_temperature;
use crate::contact::search::{check_contact_margin, search_contact_pairs};
use crate::contact::short_range_force::compute_contact_force;
use crate::damage::critical_energy::break_bonds_critical_energy;
use crate::damage::critical_stretch::break_bonds_critical_stretch;
use crate::damage::interface_aware::{
    break_bonds_interface_aware, disconnect_rank_deficient_points, hold_rank_deficient_points,
};
use crate::damage::{begin_damage, point_damage};
use crate::material::assemble_force_density;
use crate::material::bond_associated_kinematics::{
    BondAssociatedState, assemble_bond_associated_force, compute_force_bond_associated,
    initialize_bond_associated,
};
use crate::material::correspondence::{
    CorrespondenceState, assemble_correspondence_force, compute_force_correspondence,
    initialize_correspondence,
};
use crate::material::elastic::{compute_force_elastic, initialize_elastic};
use crate::material::elastic_bond_based::compute_force_elastic_bond_based;
use crate::material::elastic_partial_volume::{
    compute_force_elastic_partial_volume, initialize_elastic_partial_volume,
};
use crate::material::elastic_plastic::{compute_force_elastic_plastic, initialize_elastic_plastic};
use crate::material::elastic_plastic_hardening::{
    compute_force_elastic_plastic_hardening, initialize_elastic_plastic_hardening,
};
use crate::material::linear_lps_partial_volume::{
    compute_force_linear_lps_partial_volume, initialize_linear_lps_partial_volume,
};
use crate::material::pair_force::{
    evaluate_pair_forces, pair_force_dilatation, pair_forces_on, peridigm_order,
};
use crate::material::pals::{compute_force_pals, initialize_pals};
use crate::material::partial_volume::{PartialVolumeForces, assemble_partial_volume_force};
use crate::material::reserve_assembly_scratch;
use crate::material::viscoelastic::{compute_force_viscoelastic, initialize_viscoelastic};
use crate::solver::verlet::{
    accept_step, apply_numerical_damping, check_finite, drift, half_kick, update_acceleration,
};

/// Material and damage initialisation (Peridigm `Material::initialize`, `DamageModel::initialize`).
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Initialize;

/// One model evaluation on the current (NP1) positions.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct ModelEvaluation;

/// The material force states alone at the current positions (no damage, no assembly, no
/// contact): what the finite-difference tangent probes (`solver::tangent`).
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct InternalForceProbe;

/// One velocity-Verlet step n → n+1.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct VerletStep;

/// Phases of [`ModelEvaluation`], in run order (spec §7.1).
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ModelEvaluationSystems {
    /// `computeDamage` of every block.
    Damage,
    /// Material precompute (nothing yet: correspondence models).
    Precompute,
    /// Field synchronisation after precompute (nothing in a single process).
    Synchronize,
    /// Materials write the force state of every bond of their points.
    InternalForce,
    /// Per-point gather of the bond force states into force densities.
    Assemble,
    /// The pair-force path (`material::pair_force`): damage, force densities and point damage
    /// in place of `Damage`, `InternalForce` and `Assemble`, which it skips.
    PairForce,
    /// Contact forces, added to the force density.
    Contact,
}

/// Phases of [`VerletStep`], in run order (spec §6.2).
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VerletSystems {
    /// Step 2: contact re-search every `Search Frequency` steps.
    ContactSearch,
    /// Step 3: v += Δt/2 a.
    FirstHalfKick,
    /// Step 4: prescribed displacements (and `RANK_DEFICIENT_NODES`) through the velocity.
    KinematicBcs,
    /// Step 5: body forces b(t).
    BodyForce,
    /// Step 6: numerical damping (DLR fork).
    NumericalDamping,
    /// Step 7: y = X + u + Δt v, u += Δt v.
    Drift,
    /// Step 9: model evaluation.
    Evaluate,
    /// The DLR fork's `Adapt dt`: `Bond_Damage_Diff` and its scan, which may abandon the step
    /// before the sets below (`solver::adaptive_time_step`).
    AdaptiveTimeStep,
    /// Step 10: abort on NaN/Inf.
    CheckFinite,
    /// Step 11: a = (f + b)/ρ.
    Acceleration,
    /// Step 12: v += Δt/2 a.
    SecondHalfKick,
    /// Step 14: state N ← NP1.
    AcceptStep,
}

/// Runs [`ModelEvaluation`] as one exclusive system.
pub fn evaluate_model(world: &mut World) {
    let _timed = crate::timing::Phase::ModelEvaluation.start();
    world.run_schedule(ModelEvaluation);
}

fn new_schedule(label: impl ScheduleLabel) -> Schedule {
    let mut schedule = Schedule::new(label);
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
    schedule
}

/// The initialisation schedule.
pub fn initialize_schedule() -> Schedule {
    let mut s = new_schedule(Initialize);
    s.add_systems(
        (
            reserve_assembly_scratch,
            initialize_elastic,
            initialize_elastic_plastic,
            initialize_elastic_plastic_hardening,
            initialize_viscoelastic,
            initialize_pals,
            initialize_correspondence,
            crate::material::user_correspondence::initialize_user_correspondence,
            initialize_bond_associated,
            crate::material::hypoelastic::initialize_hypoelastic,
            initialize_elastic_partial_volume,
            initialize_linear_lps_partial_volume,
            crate::damage::bond_level::initialize_bond_level_damage,
            crate::damage::critical_energy_correspondence::initialize_critical_energy_correspondence,
            search_contact_pairs,
        )
            .chain(),
    );
    s
}

/// The material systems, in the order both [`ModelEvaluation`] and [`InternalForceProbe`]
/// run them. Materials write disjoint bonds (each its own blocks' points) of one table;
/// chained so the executor never has to decide between them.
fn internal_force_systems() -> ScheduleConfigs<ScheduleSystem> {
    (
        compute_force_elastic,
        compute_force_elastic_bond_based,
        compute_force_elastic_plastic,
        compute_force_elastic_plastic_hardening,
        compute_force_viscoelastic,
        compute_force_pals,
        compute_force_correspondence,
        crate::material::user_correspondence::compute_stress_user_correspondence,
        compute_force_bond_associated,
        crate::material::hypoelastic::compute_force_hypoelastic,
        compute_force_elastic_partial_volume,
        compute_force_linear_lps_partial_volume,
        crate::material::multiphysics_elastic::compute_force_multiphysics_elastic,
    )
        .chain()
        .into_configs()
}

/// The finite-difference probe schedule: the materials only.
pub fn internal_force_probe_schedule() -> Schedule {
    let mut s = new_schedule(InternalForceProbe);
    s.add_systems(internal_force_systems());
    s
}

/// The model-evaluation schedule.
pub fn model_evaluation_schedule() -> Schedule {
    use ModelEvaluationSystems as M;
    let mut s = new_schedule(ModelEvaluation);
    s.configure_sets(
        (
            M::Damage,
            M::Precompute,
            M::Synchronize,
            M::InternalForce,
            M::Assemble,
            M::PairForce,
            M::Contact,
        )
            .chain(),
    );
    s.configure_sets((
        M::Damage.run_if(peridigm_order),
        M::InternalForce.run_if(peridigm_order),
        M::Assemble.run_if(peridigm_order),
        M::PairForce.run_if(pair_forces_on),
    ));
    // Each model breaks bonds of its own blocks' points; rank deficiency is judged once every
    // model has broken what it breaks, and point damage last.
    s.add_systems(
        (
            begin_damage,
            break_bonds_critical_stretch,
            break_bonds_interface_aware,
            break_bonds_critical_energy,
            crate::damage::critical_energy_correspondence::break_bonds_critical_energy_correspondence,
            crate::damage::von_mises_stress::break_bonds_von_mises_stress,
            crate::damage::johnson_cook::break_bonds_johnson_cook,
            disconnect_rank_deficient_points,
            point_damage,
            crate::damage::johnson_cook::johnson_cook_point_damage,
        )
            .chain()
            .in_set(M::Damage),
    );
    // Materials write disjoint bonds (each its own blocks' points) of one table; chained so
    // the executor never has to decide between them.
    s.add_systems(internal_force_systems().in_set(M::InternalForce));
    // Scalar force states first, then the correspondence and partial-volume force vectors,
    // which add to them.
    s.add_systems(
        (
            assemble_force_density,
            assemble_correspondence_force,
            assemble_bond_associated_force,
            crate::material::hypoelastic::assemble_hypoelastic_force,
            assemble_partial_volume_force,
        )
            .chain()
            .in_set(M::Assemble),
    );
    s.add_systems(
        (pair_force_dilatation, evaluate_pair_forces, point_damage)
            .chain()
            .in_set(M::PairForce),
    );
    s.add_systems(compute_contact_force.in_set(M::Contact));
    // RKPM kernels replace the force phases by one evaluation per block view (`rkpm`).
    s.configure_sets((
        M::InternalForce.run_if(crate::rkpm::rkpm_off),
        M::Assemble.run_if(crate::rkpm::rkpm_off),
    ));
    s.add_systems(
        crate::rkpm::rkpm_internal_force
            .run_if(crate::rkpm::rkpm_on)
            .after(M::Assemble)
            .before(M::PairForce),
    );
    s
}

/// One block view of [`crate::rkpm::rkpm_internal_force`]: the materials, the force states of
/// that block's bonds only, their assembly.
pub fn rkpm_block_force_schedule() -> Schedule {
    let mut s = new_schedule(crate::rkpm::RkpmBlockForce);
    s.add_systems(
        (
            internal_force_systems(),
            crate::rkpm::keep_block_bonds,
            assemble_force_density,
        )
            .chain(),
    );
    s
}

/// The velocity-Verlet step schedule.
pub fn verlet_step_schedule() -> Schedule {
    use VerletSystems as V;
    let mut s = new_schedule(VerletStep);
    s.configure_sets(
        (
            V::ContactSearch,
            V::FirstHalfKick,
            V::KinematicBcs,
            V::BodyForce,
            V::NumericalDamping,
            V::Drift,
            V::Evaluate,
            V::AdaptiveTimeStep,
            V::CheckFinite,
            V::Acceleration,
            V::SecondHalfKick,
            V::AcceptStep,
        )
            .chain(),
    );
    s.add_systems((
        search_contact_pairs.in_set(V::ContactSearch),
        half_kick.in_set(V::FirstHalfKick),
        (
            apply_prescribed_displacement_velocity,
            hold_rank_deficient_points,
            apply_prescribed_temperature,
        )
            .chain()
            .in_set(V::KinematicBcs),
        apply_body_force.in_set(V::BodyForce),
        apply_numerical_damping.in_set(V::NumericalDamping),
        (drift, check_contact_margin).chain().in_set(V::Drift),
        evaluate_model.in_set(V::Evaluate),
        check_finite.in_set(V::CheckFinite),
        update_acceleration.in_set(V::Acceleration),
        half_kick.in_set(V::SecondHalfKick),
        accept_step.in_set(V::AcceptStep),
    ));
    adaptive_time_step_hooks(&mut s);
    s
}

/// The DLR fork's `Adapt dt` in the Verlet step (`solver::adaptive_time_step`): after the
/// evaluation the count and scan of `Bond_Damage_Diff`; an abandoned step skips the rest; a
/// retry's acceleration takes the last kept step's force.
fn adaptive_time_step_hooks(s: &mut Schedule) {
    use crate::solver::adaptive_time_step as a;
    use VerletSystems as V;
    s.configure_sets(
        (
            V::CheckFinite,
            V::Acceleration,
            V::SecondHalfKick,
            V::AcceptStep,
        )
            .run_if(a::step_kept),
    );
    s.add_systems((
        (a::count_broken_bonds, a::scan_bond_damage_diff)
            .chain()
            .run_if(a::adaptive)
            .in_set(V::AdaptiveTimeStep),
        a::retry_acceleration
            .run_if(a::adaptive)
            .after(update_acceleration)
            .in_set(V::Acceleration),
        a::accept_bond_damage_diff
            .run_if(a::adaptive)
            .in_set(V::AcceptStep),
    ));
}

/// Adds every schedule to the world.
pub fn add_schedules(world: &mut World) {
    world.init_resource::<CorrespondenceState>();
    world.init_resource::<crate::material::user_correspondence::UserCorrespondencePoints>();
    world.init_resource::<BondAssociatedState>();
    world.init_resource::<crate::material::hypoelastic::HypoelasticState>();
    world.init_resource::<PartialVolumeForces>();
    world.add_schedule(initialize_schedule());
    world.add_schedule(model_evaluation_schedule());
    world.add_schedule(verlet_step_schedule());
    world.add_schedule(internal_force_probe_schedule());
    world.add_schedule(rkpm_block_force_schedule());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedules_build_without_ambiguities() {
        let mut world = World::new();
        for mut s in [
            initialize_schedule(),
            model_evaluation_schedule(),
            verlet_step_schedule(),
            internal_force_probe_schedule(),
            rkpm_block_force_schedule(),
        ] {
            s.initialize(&mut world)
                .expect("schedule builds with ambiguity detection on");
        }
    }
}
