//! `ImplicitDiffusion` in a distributed run (docs/MPI.md, "Implicit and quasi-static
//! solvers"; Peridigm `src/core/Peridigm.cpp`, `executeImplicitDiffusion`).
//!
//! As for the mechanical solvers (`super::implicit`), every rank runs the solver
//! (`systems::solver::implicit_diffusion`) unchanged on the solver world of all the points,
//! with the temperature and conjugate-gradient vectors whole on every rank. The scalar
//! unknown's model is split by owner ([`RankDiffusion`], the solve's
//! `systems::solver::diffusion_host::DiffusionHost`): each rank evaluates the flux divergence
//! q of its owned points on its own world, at the solver world's temperatures copied onto its
//! owned and ghost points (an owned point's q and Jacobian row read its family only, which the
//! rank holds), and all-gathers q; it assembles the Jacobian rows of its owned free points, and
//! every product of the Jacobian (and its diagonal, for the Jacobi preconditioner) is computed
//! for those rows and all-gathered. Each row is the serial row, summed in the same order (the
//! rank's points are numbered in global order), so every rank sees the serial residuals and
//! CG iterates and the run writes the serial bits.
use std::any::Any;
use std::rc::Rc;

use bevy_ecs::prelude::*;
use components::bonds::BondFamily;
use components::point::PointData;
use systems::material::BlockMaterials;
use systems::material::diffusion::{FluxDivergence, flux_divergence, jacobian_row};
use systems::solver::SolveError;
use systems::solver::diffusion_host::DiffusionHost;
use systems::solver::implicit_diffusion::{self, ImplicitDiffusionParams, StepReport};
use systems::solver::model_host::HostedModel;

use super::all_gather_owned;
use super::implicit::RanksModel;
use crate::Error;
use crate::parallel::comm::Communicator;

/// The ranks as the processes of a distributed `ImplicitDiffusion` solve. The rank's world is
/// the solver world's [`HostedModel`], reached through the world each call hands in, so that
/// the solver's step callback (which writes frames from it) can reach it too.
struct RankDiffusion {
    comm: Rc<dyn Communicator>,
    owned_of: Rc<Vec<Vec<u32>>>,
}

/// The solver world's ranks.
fn ranks_of(solver: &World) -> &RanksModel {
    let host = solver
        .get_non_send::<HostedModel>()
        .expect("invariant: the solver world holds its model");
    (&*host.0 as &dyn Any)
        .downcast_ref::<RanksModel>()
        .expect("invariant: a distributed run's model is its ranks")
}

impl DiffusionHost for RankDiffusion {
    fn points_of(&self) -> &[Vec<u32>] {
        &self.owned_of
    }

    fn process(&self) -> usize {
        self.comm.rank() as usize
    }

    fn flux_divergence(&mut self, solver: &mut World, q: &mut [f64]) {
        let mut host = solver
            .remove_non_send::<HostedModel>()
            .expect("invariant: the solver world holds its model");
        let ranks = (&mut *host.0 as &mut dyn Any)
            .downcast_mut::<RanksModel>()
            .expect("invariant: a distributed run's model is its ranks");
        ranks.copy_state(solver);
        let local = &mut ranks.local;
        let n = local.resource::<PointData>().len();
        if !local.contains_resource::<FluxDivergence>() {
            local.insert_resource(FluxDivergence(vec![0.0; n]));
        }
        local.resource_scope(|local, mut mine: Mut<FluxDivergence>| {
            mine.0.resize(n, 0.0);
            flux_divergence(
                local.resource::<PointData>(),
                local.resource::<BondFamily>(),
                local.resource::<BlockMaterials>(),
                &local
                    .resource::<components::thermal::Temperatures>()
                    .temperature,
                &mut mine.0,
            );
        });
        let mine = &local.resource::<FluxDivergence>().0;
        all_gather_owned(
            &*ranks.comm,
            &ranks.owned,
            &ranks.owned_of,
            1,
            |l| [mine[l], 0.0, 0.0],
            |g, v| q[g] = v[0],
        );
        solver.insert_non_send(host);
    }

    fn jacobian_row(&self, solver: &World, i: usize, row: &mut Vec<(usize, f64)>) {
        let ranks = ranks_of(solver);
        let l = ranks
            .global
            .binary_search(&(i as u32))
            .expect("invariant: a rank assembles the rows of its own points");
        let local = &ranks.local;
        jacobian_row(
            local.resource::<PointData>(),
            local.resource::<BondFamily>(),
            local.resource::<BlockMaterials>(),
            l,
            row,
        );
        for entry in row.iter_mut() {
            entry.0 = ranks.global[entry.0] as usize;
        }
    }

    fn all_gather(&self, mine: &[f64], counts: &[usize]) -> Vec<f64> {
        self.comm.all_gather_varcount(mine, counts)
    }
}

/// The load steps of one ImplicitDiffusion solver on the solver world `solver` (whose model
/// is the rank's [`RanksModel`]), as `implicit_diffusion::run` takes them.
pub(super) fn run(
    solver: &mut World,
    params: &ImplicitDiffusionParams,
    on_step: &mut dyn FnMut(&mut World, &StepReport) -> Result<(), Error>,
    warn: &mut dyn FnMut(String),
) -> Result<u64, SolveError<Error>> {
    let ranks = ranks_of(solver);
    let mut host = RankDiffusion {
        comm: Rc::clone(&ranks.comm),
        owned_of: Rc::clone(&ranks.owned_of),
    };
    implicit_diffusion::run_hosted(solver, params, Some(&mut host), on_step, warn)
}
