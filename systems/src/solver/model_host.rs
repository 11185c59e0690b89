//! The model evaluated outside the world an implicit solver runs on.
//!
//! A distributed run (issue 13, `docs/MPI.md`) runs the implicit and quasi-static solvers on
//! every rank on a world of all the points, so every rank takes the same Newton, line-search
//! and Krylov steps on the same vectors, while the model (damage, materials, their state and
//! the tangent's rows) is evaluated by each rank for the points it owns, on its own world of
//! owned and ghost points. A [`ModelHost`] in the solver's world (a non-send resource) stands
//! in for that world's own schedules: every place a solver evaluates the model, assembles the
//! tangent or accepts a step goes through [`evaluate_model`], `TangentCache::assemble` and
//! [`accept_step`], which hand the work to the host when there is one.
use bevy_ecs::prelude::*;

use std::sync::Arc;

use super::multiphysics_tangent::Matrix4;
use super::newton::TangentCache;
use super::sparse::{BlockMatrix, BlockPattern};
use crate::schedule::ModelEvaluation;

/// Evaluates the model of a solver's world elsewhere.
pub trait ModelHost: std::any::Any {
    /// One model evaluation at the world's kinematics (y, v, u, a), time, temperatures and
    /// body force: afterwards the world's force density holds f of every point, and its
    /// `RankDeficientNodes` the disconnected points, as a model evaluation of its own leaves
    /// them.
    fn evaluate(&mut self, world: &mut World);
    /// The tangent `cache.assemble` gives at the state last evaluated, on the world's pattern.
    fn assemble(&mut self, world: &mut World, cache: &TangentCache, dt: f64) -> BlockMatrix;
    /// State N ← NP1 of the model after an accepted step.
    fn accept_step(&mut self, world: &mut World);
    /// The 4-unknown tangent of a `Multiphysics: 1` solve that
    /// `super::multiphysics_tangent::assemble` gives at the state last evaluated, on the
    /// world's `pattern`.
    fn assemble_multiphysics(&mut self, world: &mut World, pattern: &Arc<BlockPattern>) -> Matrix4;
}

/// The [`ModelHost`] of a world whose model is evaluated elsewhere (a non-send resource).
pub struct HostedModel(pub Box<dyn ModelHost>);

/// Runs `f` with the world's host, if it has one (taken out of the world meanwhile).
pub(crate) fn with_host<T>(
    world: &mut World,
    f: impl FnOnce(&mut dyn ModelHost, &mut World) -> T,
) -> Option<T> {
    let mut host = world.remove_non_send::<HostedModel>()?;
    let out = f(&mut *host.0, world);
    world.insert_non_send(host);
    Some(out)
}

/// One model evaluation: the world's own `ModelEvaluation` schedule, or its host's.
pub fn evaluate_model(world: &mut World) {
    let _timed = crate::timing::Phase::ModelEvaluation.start();
    if with_host(world, |host, world| host.evaluate(world)).is_none() {
        world.run_schedule(ModelEvaluation);
    }
}

/// The multiphysics tangent at the state last evaluated: the world's own, or its host's.
pub fn assemble_multiphysics(world: &mut World, pattern: &Arc<BlockPattern>) -> Matrix4 {
    let _timed = crate::timing::Phase::TangentAssembly.start();
    with_host(world, |host, world| {
        host.assemble_multiphysics(world, pattern)
    })
    .unwrap_or_else(|| super::multiphysics_tangent::assemble(world, pattern))
}

/// After an accepted implicit step (and its output, as in Peridigm): bond damage and every
/// material's state N ← NP1 (spec §7.2), on the world or its host.
pub fn accept_step(world: &mut World) {
    if with_host(world, |host, world| host.accept_step(world)).is_some() {
        return;
    }
    world
        .resource_mut::<components::bonds::BondDamage>()
        .accept_step();
    world
        .resource_mut::<crate::material::state::MaterialState>()
        .accept_step();
    // Output came before acceptance here, as in Peridigm: swap (see swap_step).
    world
        .resource_mut::<crate::material::correspondence::CorrespondenceState>()
        .swap_step();
    world
        .resource_mut::<crate::material::hypoelastic::HypoelasticState>()
        .swap_step();
}
