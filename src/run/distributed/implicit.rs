//! The implicit and quasi-static solvers in a distributed run (docs/MPI.md, "Implicit and
//! quasi-static solvers").
//!
//! Every rank runs the solver (QuasiStatic, NOXQuasiStatic with its line search or trust
//! region, Implicit) unchanged on a world of all the points, the *solver world*: the same
//! vectors, prescribed masks, rigid modes and Krylov iterations on every rank, so every rank
//! takes the same decisions and no step needs agreeing on. What the solver asks of the model
//! is done by the ranks, each for its owned points, on its own world of owned and ghost points
//! ([`RanksModel`], the solver world's `systems::solver::model_host::ModelHost`):
//!
//! * a model evaluation copies the solver world's kinematics, temperatures and time onto the
//!   rank's points (ghosts included, so no ghost exchange is needed but the hypoelastic J,
//!   `super::bond_level`), evaluates damage and
//!   materials there, and all-gathers the owned points' force densities into the solver world;
//! * a tangent assembly assembles the owned points' rows on the rank (the analytic tangent, the
//!   per-owner correspondence tangent, whose rows read the layer-1 ghosts' families and the
//!   layer-2 ghosts' positions, or finite differences with the serial run's colouring) with the
//!   serial run's function (`TangentCache::assemble`) and keeps them: the tangent is a
//!   row-distributed matrix (`sparse::RowSplit`), each rank holding its owned rows, whose
//!   products, diagonal and block-Jacobi inverses each rank computes for its rows and
//!   all-gathers ([`RankRows`]); only the direct LU (the `Full Tangent` preconditioner of a
//!   small system, the fallback where CG fails), the trust region's transposed product and
//!   QuasiStatic's Gauss–Seidel preconditioner (`systems::solver::block_sgs`, whose sweeps
//!   every rank runs in the serial order) gather the whole matrix;
//! * an accepted step accepts the model state (bond damage, material state) on the rank.
//!
//! `ImplicitDiffusion` (`super::implicit_diffusion`) and the fluid pressure of `Multiphysics: 1`
//! (`super::multiphysics`) run on the same solver world and ranks.
//!
//! Owned rows and forces are the serial run's bits (the rank's points are numbered in global
//! order and hold the families every owned row reads), so the solver world sees the serial
//! force vectors and tangents and the run gives the serial bits. What does not scale with the
//! ranks: the Krylov vectors are held whole on every rank (each product all-gathers 3N values)
//! and the vector updates and dot products of the Krylov and Newton iterations are repeated on
//! every rank.
use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::Kinematics;
use components::thermal::Temperatures;
use components::time::SimTime;
use systems::damage::interface_aware::RankDeficientNodes;
use systems::schedule::ModelEvaluation;
use systems::solver::implicit_diffusion::StepReport;
use systems::solver::model_host::{HostedModel, ModelHost};
use systems::solver::multiphysics_tangent::Matrix4;
use systems::solver::newton::{TangentCache, TangentKind};
use systems::solver::sparse::{BlockMatrix, BlockPattern, RowExchange, RowSplit};
use systems::solver::tangent;
use systems::solver::{implicit as implicit_solver, newton, nox_quasi_static, quasi_static};

use super::super::sinks::Sinks;
use super::super::{NewtonProgress, Progress, Simulation, SolverKind, SolverSpec};
use super::{all_gather_owned, gather_fields};
use crate::Error;
use crate::output::fields::{Field, FrameData, Values};
use crate::parallel::comm::{Communicator, agree};

#[cfg(test)]
mod tests;

/// A rank's world as the model of the solver world.
pub(super) struct RanksModel {
    /// The rank's owned and ghost points.
    pub(super) local: World,
    pub(super) comm: Rc<dyn Communicator>,
    /// Global index of every local point, ascending.
    pub(super) global: Vec<u32>,
    /// Local indices of the owned points, ascending.
    pub(super) owned: Vec<u32>,
    /// Per rank, the global indices of its owned points, ascending.
    pub(super) owned_of: Rc<Vec<Vec<u32>>>,
    /// Whether an `Interface Aware` model can disconnect points (their node set is gathered).
    interface_aware: bool,
    /// With `Bond_Damage` output: the global families' CSR offsets.
    bond_offsets: Option<Rc<Vec<usize>>>,
    /// Built at the first assembly.
    tangent: Option<LocalTangent>,
}

/// The rank's share of the tangent: its own pattern and colouring, and where its owned rows'
/// blocks go in the solver world's pattern.
struct LocalTangent {
    cache: TangentCache,
    /// Per owned point (ascending): for each block of its local row, the block's place in the
    /// solver world's row of that point.
    places: Vec<Vec<u32>>,
    /// The solver world's rows of the owned points, in owned order: the pattern of the
    /// rank's share of the distributed tangent.
    held: Arc<BlockPattern>,
    /// The owned rows among every rank's.
    split: Rc<RowSplit>,
}

/// The ranks as the processes of a row-distributed tangent: each holds its owned points'
/// rows, in the order of `owned_of`.
struct RankRows {
    comm: Rc<dyn Communicator>,
    owned_of: Rc<Vec<Vec<u32>>>,
    /// The solver world's pattern (all rows).
    global: Arc<BlockPattern>,
    /// Values each rank holds: 9 per block of its owned points' rows.
    matrix_counts: Vec<usize>,
}

impl RowExchange for RankRows {
    fn all_gather_rows(&self, mine: &[f64], width: usize, full: &mut [f64]) {
        let counts: Vec<usize> = self.owned_of.iter().map(|o| width * o.len()).collect();
        let all = self.comm.all_gather_varcount(mine, &counts);
        let mut at = 0;
        for &g in self.owned_of.iter().flatten() {
            let g = g as usize;
            full[width * g..width * (g + 1)].copy_from_slice(&all[at..at + width]);
            at += width;
        }
    }

    fn all_gather_matrix(&self, mine: &BlockMatrix) -> BlockMatrix {
        let send: Vec<f64> = mine.values.iter().flatten().copied().collect();
        let all = self.comm.all_gather_varcount(&send, &self.matrix_counts);
        let mut k = BlockMatrix::zeros(Arc::clone(&self.global));
        let mut at = 0;
        for &g in self.owned_of.iter().flatten() {
            let g = g as usize;
            for b in self.global.offsets[g]..self.global.offsets[g + 1] {
                k.values[b].copy_from_slice(&all[at..at + 9]);
                at += 9;
            }
        }
        k
    }
}

impl RanksModel {
    /// The rank's world `local` as the model of the solver world `solver`.
    pub(super) fn new(
        local: World,
        comm: Rc<dyn Communicator>,
        global: Vec<u32>,
        owned: Vec<u32>,
        owned_of: Rc<Vec<Vec<u32>>>,
        bond_offsets: Option<Rc<Vec<usize>>>,
    ) -> Self {
        let interface_aware = local
            .resource::<systems::damage::BlockDamageModels>()
            .0
            .iter()
            .any(|m| matches!(m, systems::damage::DamageModel::InterfaceAware(_)));
        RanksModel {
            local,
            comm,
            global,
            owned,
            owned_of,
            interface_aware,
            bond_offsets,
            tangent: None,
        }
    }

    /// The rank's world back.
    pub(super) fn into_local(self) -> World {
        self.local
    }

    /// The solver world's kinematics, temperatures, fluid pressure and time on the rank's
    /// points.
    pub(super) fn copy_state(&mut self, solver: &World) {
        let from = solver.resource::<Kinematics>();
        let global = &self.global;
        {
            let mut to = self.local.resource_mut::<Kinematics>();
            let to = &mut *to;
            for (l, &g) in global.iter().enumerate() {
                let g = g as usize;
                to.current[l] = from.current[g];
                to.displacement[l] = from.displacement[g];
                to.velocity[l] = from.velocity[g];
                to.acceleration[l] = from.acceleration[g];
                to.external_force_density[l] = from.external_force_density[g];
            }
        }
        let from = solver.resource::<Temperatures>();
        {
            let mut to = self.local.resource_mut::<Temperatures>();
            for (l, &g) in global.iter().enumerate() {
                to.temperature[l] = from.temperature[g as usize];
                to.change[l] = from.change[g as usize];
            }
        }
        super::multiphysics::copy_fluid(solver, &mut self.local, global);
        *self.local.resource_mut::<SimTime>() = *solver.resource::<SimTime>();
        if let Some(mut contact) = self
            .local
            .get_non_send_mut::<super::contact::DistributedContact>()
        {
            let from = solver.resource::<Kinematics>();
            contact.copy_ghosts_from(&from.current, &from.velocity);
        }
        // The hypoelastic ghosts' J_n, which a ghost without its family cannot evolve.
        super::bond_level::exchange_ghost_jacobian(&mut self.local);
    }

    /// Per owned point (ascending): for each block of its row in the rank's `pattern`, the
    /// block's place in the solver world's row of that point (`global_pattern`).
    pub(super) fn places(
        &self,
        pattern: &BlockPattern,
        global_pattern: &BlockPattern,
    ) -> Vec<Vec<u32>> {
        self.owned
            .iter()
            .map(|&l| {
                let l = l as usize;
                let g = self.global[l] as usize;
                let row =
                    &global_pattern.cols[global_pattern.offsets[g]..global_pattern.offsets[g + 1]];
                pattern.cols[pattern.offsets[l]..pattern.offsets[l + 1]]
                    .iter()
                    .map(|&p| {
                        let q = self.global[p as usize];
                        row.binary_search(&q).expect(
                            "invariant: an owned point's local row couples to points of its \
                             global row",
                        ) as u32
                    })
                    .collect()
            })
            .collect()
    }

    /// Sets up the rank's share of the tangent from the solver world's `cache`.
    fn local_tangent(&self, cache: &TangentCache) -> LocalTangent {
        let pattern = Arc::new(tangent::pattern_of(&self.local));
        let colours = match cache.kind {
            TangentKind::Analytic | TangentKind::CorrespondenceOwners => Vec::new(),
            TangentKind::ColouredFiniteDifference => self
                .global
                .iter()
                .map(|&g| cache.colours[g as usize])
                .collect(),
        };
        let global_pattern = &*cache.pattern;
        let places = self.places(&pattern, global_pattern);
        let row_length = |g: u32| {
            let g = g as usize;
            global_pattern.offsets[g + 1] - global_pattern.offsets[g]
        };
        let matrix_counts = self
            .owned_of
            .iter()
            .map(|owned| owned.iter().map(|&g| 9 * row_length(g)).sum())
            .collect();
        let mine = &self.owned_of[self.comm.rank() as usize];
        let mut held = BlockPattern {
            offsets: vec![0],
            cols: Vec::new(),
        };
        for &g in mine {
            let g = g as usize;
            held.cols.extend_from_slice(
                &global_pattern.cols[global_pattern.offsets[g]..global_pattern.offsets[g + 1]],
            );
            held.offsets.push(held.cols.len());
        }
        let split = Rc::new(RowSplit {
            rows: mine.clone(),
            n_points: global_pattern.n_points(),
            exchange: Rc::new(RankRows {
                comm: Rc::clone(&self.comm),
                owned_of: Rc::clone(&self.owned_of),
                global: Arc::clone(&cache.pattern),
                matrix_counts,
            }),
        });
        LocalTangent {
            cache: TangentCache {
                pattern,
                colours,
                n_colours: cache.n_colours,
                epsilon: cache.epsilon,
                kind: cache.kind,
            },
            places,
            held: Arc::new(held),
            split,
        }
    }

    /// The current state's output fields of the owned points, gathered on rank 0 in global
    /// order (`None` on the other ranks), after copying the solver world's state here; with
    /// `Bond_Damage` output, the bond damage too, into the solver world on rank 0.
    fn frame(&mut self, solver: &mut World, fields: &[Field]) -> Option<HashMap<Field, Values>> {
        self.copy_state(solver);
        let n = solver.resource::<components::point::PointData>().len();
        let gathered = gather_fields(
            &self.local,
            &*self.comm,
            &self.owned,
            &self.owned_of,
            fields,
            n,
        );
        if let Some(offsets) = &self.bond_offsets
            && let Some(damage) = super::gather_bond_damage(
                &self.local,
                &*self.comm,
                &self.owned,
                &self.owned_of,
                offsets,
            )
        {
            solver.resource_mut::<components::bonds::BondDamage>().np1 = damage;
        }
        gathered
    }
}

impl ModelHost for RanksModel {
    fn evaluate(&mut self, solver: &mut World) {
        self.copy_state(solver);
        self.local.run_schedule(ModelEvaluation);
        let local_kin = self.local.resource::<Kinematics>();
        let mut force = std::mem::take(&mut solver.resource_mut::<Kinematics>().force_density);
        all_gather_owned(
            &*self.comm,
            &self.owned,
            &self.owned_of,
            3,
            |l| local_kin.force_density[l].to_array(),
            |g, v| force[g] = DVec3::from_slice(v),
        );
        solver.resource_mut::<Kinematics>().force_density = force;
        super::multiphysics::gather_flux(self, solver);
        if self.interface_aware {
            let local = self.local.resource::<RankDeficientNodes>();
            let n = solver.resource::<components::point::PointData>().len();
            let mut mask = vec![false; n];
            all_gather_owned(
                &*self.comm,
                &self.owned,
                &self.owned_of,
                1,
                |l| {
                    [
                        f64::from(u8::from(local.mask.get(l) == Some(&true))),
                        0.0,
                        0.0,
                    ]
                },
                |g, v| mask[g] = v[0] != 0.0,
            );
            let mut deficient = solver.resource_mut::<RankDeficientNodes>();
            deficient.points = (0..n as u32).filter(|&i| mask[i as usize]).collect();
            deficient.mask = mask;
        }
    }

    fn assemble(&mut self, solver: &mut World, cache: &TangentCache, dt: f64) -> BlockMatrix {
        self.copy_state(solver);
        if self.tangent.is_none() {
            self.tangent = Some(self.local_tangent(cache));
        }
        let share = self.tangent.as_ref().expect("invariant: set just above");
        let local = share.cache.assemble(&mut self.local, dt);
        // Each owned row in the solver world's layout: its blocks at their places there, the
        // blocks the rank's row does not couple to zero.
        let mut k = BlockMatrix::zeros_split(Arc::clone(&share.held), Rc::clone(&share.split));
        for (row, &l) in self.owned.iter().enumerate() {
            let first = local.pattern.offsets[l as usize];
            let start = share.held.offsets[row];
            for (b, &place) in share.places[row].iter().enumerate() {
                k.values[start + place as usize] = local.values[first + b];
            }
        }
        k
    }

    fn accept_step(&mut self, _solver: &mut World) {
        systems::solver::model_host::accept_step(&mut self.local);
    }

    fn assemble_multiphysics(
        &mut self,
        solver: &mut World,
        pattern: &Arc<BlockPattern>,
    ) -> Matrix4 {
        self.copy_state(solver);
        super::multiphysics::assemble(self, pattern)
    }
}

impl Simulation {
    /// The solver world at the rank's current state: the owned points' kinematics and
    /// temperatures, all-gathered (a Verlet solver before this one moved them on the ranks).
    fn solver_world_from_ranks(&mut self, mut solver: World) -> World {
        let d = self.dist.as_ref().expect("invariant: a distributed run");
        let gather =
            |width, pick: &dyn Fn(usize) -> [f64; 3], into: &mut dyn FnMut(usize, &[f64])| {
                all_gather_owned(&*d.comm, &d.owned, &d.owned_of, width, pick, into)
            };
        let kin = self.world.resource::<Kinematics>();
        let temps = self.world.resource::<Temperatures>();
        {
            let mut to = solver.resource_mut::<Kinematics>();
            let to = &mut *to;
            for field in 0..5 {
                let pick = |l: usize| match field {
                    0 => kin.current[l],
                    1 => kin.displacement[l],
                    2 => kin.velocity[l],
                    3 => kin.acceleration[l],
                    _ => kin.force_density[l],
                };
                let into = match field {
                    0 => &mut to.current,
                    1 => &mut to.displacement,
                    2 => &mut to.velocity,
                    3 => &mut to.acceleration,
                    _ => &mut to.force_density,
                };
                gather(3, &|l| pick(l).to_array(), &mut |g, v| {
                    into[g] = DVec3::from_slice(v)
                });
            }
        }
        {
            let mut to = solver.resource_mut::<Temperatures>();
            let to = &mut *to;
            gather(
                2,
                &|l| [temps.temperature[l], temps.change[l], 0.0],
                &mut |g, v| {
                    to.temperature[g] = v[0];
                    to.change[g] = v[1];
                },
            );
        }
        super::multiphysics::gather_fluid(
            &*d.comm,
            &d.owned,
            &d.owned_of,
            &self.world,
            &mut solver,
        );
        solver
    }

    /// One implicit or quasi-static solver of a distributed run, number `index` of the
    /// sequence, after `done` steps of it.
    pub(super) fn run_distributed_implicit(
        &mut self,
        index: usize,
        spec: &SolverSpec,
        sinks: &mut Sinks,
        done: u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<(), Error> {
        let d = self.dist.as_mut().expect("invariant: a distributed run");
        let solver = d
            .solver_world
            .take()
            .expect("invariant: a run with implicit solvers has a solver world");
        let mut solver = self.solver_world_from_ranks(solver);
        let d = self.dist.as_ref().expect("invariant");
        let (comm, fields) = (Rc::clone(&d.comm), d.fields.clone());
        let root = comm.rank() == 0;
        let local = std::mem::replace(&mut self.world, World::new());
        solver.insert_non_send(HostedModel(Box::new(RanksModel::new(
            local,
            Rc::clone(&comm),
            d.local.global.clone(),
            d.owned.clone(),
            Rc::clone(&d.owned_of),
            d.bond_offsets.clone(),
        ))));
        let previous = match spec.kind {
            SolverKind::QuasiStatic(_) | SolverKind::NoxQuasiStatic(_) => {
                newton::take_velocity(&mut solver)
            }
            _ => Vec::new(),
        };
        let frame = |solver: &mut World| -> Option<HashMap<Field, Values>> {
            let mut host = solver
                .remove_non_send::<HostedModel>()
                .expect("invariant: the solver world holds its model");
            let ranks = (&mut *host.0 as &mut dyn std::any::Any)
                .downcast_mut::<RanksModel>()
                .expect("invariant: a distributed run's model is its ranks");
            let gathered = ranks.frame(solver, &fields);
            solver.insert_non_send(host);
            gathered
        };
        // b(t₀) and T(t₀) before the initial frame, as in the serial run (`newton`,
        // `implicit_diffusion_deck::start`).
        if let SolverKind::ImplicitDiffusion(_) = spec.kind {
            super::super::implicit_diffusion_deck::start(&mut solver, spec.initial_time);
        } else {
            newton::apply_start_conditions(&mut solver, spec.initial_time);
        }
        let gathered = frame(&mut solver);
        let written = if root {
            let f = FrameData::with_values(&solver, gathered.unwrap_or_default());
            sinks.initial_frame_of(&f, index, spec.initial_time)
        } else {
            Ok(())
        };
        agree(&*comm, written)?;

        let (stop, total, verbose) = (self.stop.clone(), self.plan.steps, spec.verbose);
        let mut warnings = Vec::new();
        // The step reporter and the halvings of `Adaptive output frequency` share the sinks.
        let sinks = std::cell::RefCell::new(sinks);
        let mut converged = |solver: &mut World,
                             step: u64,
                             time: f64,
                             newton: NewtonProgress|
         -> Result<(), Error> {
            let step = done + step;
            let signal = if root {
                stop.requested().unwrap_or(0) as u64
            } else {
                0
            };
            let want = u64::from(root && sinks.borrow().writes_at(step));
            let flags = comm.broadcast(want | (signal << 8));
            let signal = (flags >> 8) as usize;
            if flags & 1 == 1 || signal != 0 {
                let gathered = frame(solver);
                let written = if root {
                    let f = FrameData::with_values(solver, gathered.unwrap_or_default());
                    sinks.borrow_mut().step_of(&f, step, time, signal != 0)
                } else {
                    Ok(())
                };
                agree(&*comm, written)?;
            }
            if signal != 0 {
                let e = Error::Stopped {
                    signal,
                    step,
                    steps: total,
                    time,
                    restart: None,
                };
                return Err(if root {
                    e
                } else {
                    Error::OtherRank {
                        code: e.exit_code(),
                    }
                });
            }
            progress(Progress {
                step,
                steps: total,
                time,
                newton: Some(newton),
                verbose,
            });
            Ok(())
        };
        let (kind, result) = match &spec.kind {
            SolverKind::QuasiStatic(params) => (
                "QuasiStatic",
                quasi_static::run(
                    &mut solver,
                    params,
                    &previous,
                    &mut |w: &mut World, r: &quasi_static::StepReport| {
                        converged(w, r.step, r.time, NewtonProgress::of_quasi_static(r))
                    },
                    &mut |_: &mut World| {
                        // Every rank halves the same step; rank 0 holds the outputs.
                        if root && params.adaptive.is_some_and(|a| a.adaptive_output_frequency) {
                            sinks.borrow_mut().multiply_frequency(2.0);
                        }
                    },
                    &mut |w| warnings.push(w),
                )
                .map(|_| ()),
            ),
            SolverKind::Implicit(params) => (
                "Implicit",
                implicit_solver::run(
                    &mut solver,
                    params,
                    &mut |w: &mut World, r: &implicit_solver::StepReport| {
                        converged(
                            w,
                            r.step,
                            r.time,
                            NewtonProgress::of_implicit(r, params.tolerance),
                        )
                    },
                    &mut |w| warnings.push(w),
                )
                .map(|_| ()),
            ),
            SolverKind::NoxQuasiStatic(params) => (
                "NOXQuasiStatic",
                nox_quasi_static::run(
                    &mut solver,
                    params,
                    &previous,
                    &mut |w: &mut World, r: &nox_quasi_static::StepReport| {
                        converged(w, r.step, r.time, NewtonProgress::of_nox(r))
                    },
                )
                .map(|_| ()),
            ),
            SolverKind::Verlet { .. } => unreachable!("invariant: an implicit solver"),
            SolverKind::ImplicitDiffusion(params) => (
                "ImplicitDiffusion",
                super::implicit_diffusion::run(
                    &mut solver,
                    params,
                    &mut |w: &mut World, r: &StepReport| {
                        converged(w, r.step, r.time, NewtonProgress::of_diffusion(r))
                    },
                    &mut |w| warnings.push(w),
                )
                .map(|_| ()),
            ),
        };
        for w in &warnings {
            (self.on_warning)(w);
        }
        // The rank's world back, at the solver world's last state (a Verlet solver may follow).
        let host = solver
            .remove_non_send::<HostedModel>()
            .expect("invariant: the solver world holds its model");
        let mut ranks = (host.0 as Box<dyn std::any::Any>)
            .downcast::<RanksModel>()
            .expect("invariant: a distributed run's model is its ranks");
        ranks.copy_state(&solver);
        // The outcome is judged on the solver world (global point numbers, the same on every
        // rank), then the worlds go back where they were.
        self.world = solver;
        self.report_warnings();
        let outcome = if let SolverKind::ImplicitDiffusion(_) = spec.kind {
            self.diffusion_outcome(spec, result)
        } else {
            self.solver_outcome(spec, kind, result)
        };
        let solver = std::mem::replace(&mut self.world, ranks.into_local());
        self.dist
            .as_mut()
            .expect("invariant: a distributed run")
            .solver_world = Some(solver);
        self.report_warnings();
        outcome
    }
}
