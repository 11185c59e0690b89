//! `Multiphysics: 1` in a distributed run (docs/MPI.md, "Implicit and quasi-static solvers";
//! Peridigm `src/core/Peridigm.cpp`, `executeQuasiStatic` with `analysisHasMultiphysics`).
//!
//! The fluid pressure is the fourth unknown of every point. In QuasiStatic it lives, like the
//! displacement, whole in the solver world on every rank (`super::implicit`), and the ranks
//! evaluate the model for their owned points:
//!
//! * a model evaluation copies the solver world's pressures (U, Y and V) onto the rank's owned
//!   and ghost points with the kinematics ([`copy_fluid`]): an owned point's force reads the
//!   pressure of its own point and its flux the pressures of its family and of the owners of
//!   the bonds that point at it, all of which the rank holds; the owned points' flux densities
//!   are all-gathered into the solver world with their forces ([`gather_flux`]);
//! * the 4-unknown tangent (`systems::solver::multiphysics_tangent`) is assembled by each rank
//!   for its owned rows, on its own world, and all-gathered into the matrix of all rows
//!   ([`assemble`]): the multiphysics Newton step is a sparse LU, which needs every row, on
//!   every rank (so the 16 values of a block cross the ranks once per linearisation);
//! * before a QuasiStatic solver the solver world takes the ranks' pressures
//!   ([`gather_fluid`]), and after it the ranks take the solver world's (the `copy_fluid` of
//!   the final state), so a Verlet solver before or after (which, as Peridigm's
//!   `executeExplicit`, leaves the pressure alone) runs on the pressures the serial run has.
//!
//! Every owned row and flux is the serial one bit for bit (the rank's points are numbered in
//! global order and every sum runs in the serial order), so every rank solves the serial
//! system and the run writes the serial bits.
use std::sync::Arc;

use bevy_ecs::prelude::*;
use systems::material::multiphysics_elastic::FluidPressure;
use systems::solver::multiphysics_tangent::{self, Block4, Matrix4};
use systems::solver::sparse::BlockPattern;
use systems::solver::tangent;

use super::all_gather_owned;
use super::implicit::RanksModel;
use crate::parallel::comm::Communicator;

/// Whether `world` solves for the fluid pressure.
fn active(world: &World) -> bool {
    systems::solver::multiphysics_quasi_static::active(world)
}

/// The solver world's U, Y and V on the rank's points (`global`: the global index of every
/// local point).
pub(super) fn copy_fluid(solver: &World, local: &mut World, global: &[u32]) {
    if !active(solver) {
        return;
    }
    let from = solver.resource::<FluidPressure>();
    let mut to = local.resource_mut::<FluidPressure>();
    let to = &mut *to;
    for (l, &g) in global.iter().enumerate() {
        let g = g as usize;
        to.u[l] = from.u[g];
        to.y[l] = from.y[g];
        to.v[l] = from.v[g];
    }
}

/// After a model evaluation on the ranks: the owned points' flux densities, all-gathered into
/// the solver world.
pub(super) fn gather_flux(ranks: &RanksModel, solver: &mut World) {
    if !active(solver) {
        return;
    }
    let mine = &ranks.local.resource::<FluidPressure>().flux_density;
    let mut fluid = solver.resource_mut::<FluidPressure>();
    let flux = &mut fluid.flux_density;
    all_gather_owned(
        &*ranks.comm,
        &ranks.owned,
        &ranks.owned_of,
        1,
        |l| [mine[l], 0.0, 0.0],
        |g, v| flux[g] = v[0],
    );
}

/// The ranks' U, Y and V of their owned points (local indices `owned` of `local`), on every
/// rank, into the solver world.
pub(super) fn gather_fluid(
    comm: &dyn Communicator,
    owned: &[u32],
    owned_of: &[Vec<u32>],
    local: &World,
    solver: &mut World,
) {
    if !active(solver) {
        return;
    }
    let from = local.resource::<FluidPressure>();
    let mut to = solver.resource_mut::<FluidPressure>();
    let to = &mut *to;
    all_gather_owned(
        comm,
        owned,
        owned_of,
        3,
        |l| [from.u[l], from.y[l], from.v[l]],
        |g, v| {
            to.u[g] = v[0];
            to.y[g] = v[1];
            to.v[g] = v[2];
        },
    );
}

/// The rank's tangent pattern and where its owned rows' blocks go in the solver world's
/// (a resource of the rank's world, set up at the first assembly).
#[derive(Resource)]
struct RankPattern {
    pattern: Arc<BlockPattern>,
    /// Per owned point (ascending): each block of its local row's place in its global row.
    places: Vec<Vec<u32>>,
    /// Values each rank sends: 16 per block of its owned points' global rows.
    counts: Vec<usize>,
}

/// The multiphysics tangent on the solver world's `pattern` at the state last evaluated (the
/// rank's world holds it): each rank assembles its owned rows, and every rank gets all rows.
pub(super) fn assemble(ranks: &mut RanksModel, pattern: &Arc<BlockPattern>) -> Matrix4 {
    if !ranks.local.contains_resource::<RankPattern>() {
        let local = Arc::new(tangent::pattern_of(&ranks.local));
        let places = ranks.places(&local, pattern);
        let counts = ranks
            .owned_of
            .iter()
            .map(|owned| {
                owned
                    .iter()
                    .map(|&g| 16 * (pattern.offsets[g as usize + 1] - pattern.offsets[g as usize]))
                    .sum()
            })
            .collect();
        ranks.local.insert_resource(RankPattern {
            pattern: local,
            places,
            counts,
        });
    }
    let share = ranks.local.resource::<RankPattern>();
    let local = multiphysics_tangent::assemble(&ranks.local, &share.pattern);
    // The owned rows in the solver world's layout, row after row, 16 values a block.
    let mut send = Vec::with_capacity(share.counts[ranks.comm.rank() as usize]);
    for (row, &l) in ranks.owned.iter().enumerate() {
        let g = ranks.global[l as usize] as usize;
        let mut blocks: Vec<Block4> =
            vec![[[0.0; 4]; 4]; pattern.offsets[g + 1] - pattern.offsets[g]];
        let first = local.pattern.offsets[l as usize];
        for (b, &place) in share.places[row].iter().enumerate() {
            blocks[place as usize] = local.values[first + b];
        }
        send.extend(blocks.iter().flatten().flatten());
    }
    let all = ranks.comm.all_gather_varcount(&send, &share.counts);
    let mut values = vec![[[0.0; 4]; 4]; pattern.n_blocks()];
    let mut at = 0;
    for &g in ranks.owned_of.iter().flatten() {
        let g = g as usize;
        for block in &mut values[pattern.offsets[g]..pattern.offsets[g + 1]] {
            for (r, row) in block.iter_mut().enumerate() {
                row.copy_from_slice(&all[at + 4 * r..at + 4 * r + 4]);
            }
            at += 16;
        }
    }
    Matrix4 {
        pattern: Arc::clone(pattern),
        values,
    }
}
