//! A run on several MPI ranks (issue 13, docs/MPI.md): every rank builds the global model as a
//! serial run does, keeps its owned points and two ghost layers ([`crate::parallel`]), and
//! runs the unchanged systems on that local world. Per Verlet step the ranks exchange the
//! ghosts' current positions (after the drift, before the model evaluation: the only field
//! the supported materials and damage models read on another point), agree on the step's
//! checks, and, when a frame is due, gather the owned points' output fields to rank 0, which
//! writes the one Exodus file and its globals exactly as a serial run does.
//!
//! Owned points compute exactly what the serial run computes for them, bit for bit: ghosts
//! hold the positions the owner computed, the local numbering keeps global order (so every
//! per-point sum adds the same terms in the same order), and the time step comes from the
//! global model. Rank 0 also streams the gathered frames to rerun, as a serial run does.
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::Instant;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondFamily};
use components::point::{Kinematics, PointData};
use systems::damage::DamageModel;
use systems::material::MaterialModel;
use systems::material::elastic::LpsState;
use systems::material::pair_force::{
    PairForcePlan, PairLaw, PlanInputs, evaluate_pair_forces, pair_force_dilatation, pair_forces_on,
};
use systems::schedule::{ModelEvaluation, VerletStep, VerletSystems};
use systems::solver::verlet::VerletParams;

use super::sinks::{RerunStart, Sinks};
use super::stop::ENERGY_GROWTH_LIMIT;
use super::{
    Progress, RunSummary, Simulation, SolverKind, Timeline, check_top_keys, solver_plans, world_of,
};
use crate::Error;
use crate::deck::{DeckError, ParamList};
use crate::output::exodus::{ExodusOutput, Start};
use crate::output::fields::{Field, FrameData, Layout, Values};
use crate::output::{ComputeClasses, OutputSettings, Variable, output_settings};
use crate::parallel::comm::{Communicator, agree, exchange_scalars, exchange_vectors};
use crate::parallel::decomposition::{bond_weights, recursive_bisection};
use crate::parallel::ghosts::{
    ExchangePlan, LocalPoints, exchange_plan, layered_points, neighbour_ghosts,
};
use crate::parallel::local::local_model;
use crate::world::{Model, build_model};

mod adaptive_verlet;
mod bond_level;
mod checkpoint;
mod contact;
mod critical_energy_correspondence;
mod implicit;
mod implicit_diffusion;
mod multiphysics;
mod restart;

/// What a rank of a distributed run holds besides its local world.
pub(super) struct Distributed {
    comm: Rc<dyn Communicator>,
    plan: Rc<ExchangePlan>,
    local: LocalPoints,
    /// Local indices of the owned points, ascending.
    owned: Vec<u32>,
    /// Per rank, the global indices of its owned points, ascending.
    owned_of: Rc<Vec<Vec<u32>>>,
    /// With `Bond_Damage` output: the global families' CSR offsets (its bonds are gathered).
    bond_offsets: Option<Rc<Vec<usize>>>,
    /// Runs with implicit or quasi-static solvers: the world of all the points those solvers
    /// run on, on every rank (`implicit`); the rank's world is its model.
    solver_world: Option<World>,

    /// Rank 0 only: the global points, blocks and materials the output is laid out on.
    reference: Option<World>,
    /// The fields every frame needs (outputs, globals and compute classes).
    fields: Vec<Field>,
    global_points: usize,
    global_bonds: usize,
    min_horizon: f64,
    /// Whether the kinetic-energy check is on, and whether E₀ includes stored energy.
    energy_check: Option<bool>,
}

/// The ghost exchange the Verlet step runs after its drift (a non-send resource: MPI
/// communicators are not `Send`).
struct GhostPositions {
    comm: Rc<dyn Communicator>,
    plan: Rc<ExchangePlan>,
    /// Wall-clock time spent in the exchange so far (packing, MPI, unpacking).
    spent: std::cell::Cell<std::time::Duration>,
}

/// Runs one ghost exchange with the run's communicator and plan, adding its time to the
/// total.
fn timed_exchange(
    world: &mut World,
    exchange: impl FnOnce(&dyn Communicator, &ExchangePlan, &mut World),
) {
    let Some(g) = world.get_non_send::<GhostPositions>() else {
        return;
    };
    let start = Instant::now();
    let (comm, plan) = (Rc::clone(&g.comm), Rc::clone(&g.plan));
    exchange(&*comm, &plan, world);
    if let Some(g) = world.get_non_send::<GhostPositions>() {
        g.spent.set(g.spent.get() + start.elapsed());
    }
}

/// After the drift: the ghosts' current positions from their owners.
fn exchange_ghost_positions(world: &mut World) {
    timed_exchange(world, |comm, plan, world| {
        exchange_vectors(comm, plan, &mut world.resource_mut::<Kinematics>().current);
    });
}

/// After the drift, for materials that read their neighbours' velocities (correspondence):
/// the ghosts' current positions and velocities from their owners.
fn exchange_ghost_positions_and_velocities(world: &mut World) {
    timed_exchange(world, |comm, plan, world| {
        let mut kin = world.resource_mut::<Kinematics>();
        exchange_vectors(comm, plan, &mut kin.current);
        exchange_vectors(comm, plan, &mut kin.velocity);
    });
}

/// Between the two passes of `Elastic` on the pair-force path: the ghosts' dilatation θ and
/// weighted volume m from their owners (a ghost without its family has neither; the force
/// pass reads both at the far end of every bond).
fn exchange_ghost_dilatation(world: &mut World) {
    timed_exchange(world, |comm, plan, world| {
        let mut lps = world.resource_mut::<LpsState>();
        let lps = &mut *lps;
        exchange_scalars(
            comm,
            plan,
            &mut [&mut lps.dilatation[..], &mut lps.weighted_volume[..]],
        );
    });
}

/// Rank 0 removes an older periodic restart directory.
fn remove_periodic(root: bool, old: Option<PathBuf>) -> Result<(), Error> {
    match old {
        Some(old) if root => std::fs::remove_dir_all(&old)
            .map_err(|source| crate::restart::RestartError::Io { path: old, source }.into()),
        _ => Ok(()),
    }
}

/// A world with the global points, blocks and materials only: what output layout, compute
/// classes and globals read besides the point fields (rank 0 of a distributed run).
fn reference_world(model: &Model) -> World {
    let mut w = World::new();
    w.insert_resource(model.points.clone());
    w.insert_resource(model.blocks.clone());
    w.insert_resource(model.materials.clone());
    w.insert_resource(model.orientation.clone());
    w
}

/// What `Bond_Damage`'s VTP series reads besides that: the families, their damage and the
/// current positions (the last two gathered for every frame, `Simulation::gather_frame`).
fn add_bond_state(w: &mut World, model: &Model) {
    w.insert_resource(model.bonds.clone());
    w.insert_resource(model.bond_damage.clone());
    w.insert_resource(Kinematics::at_rest(&model.points.reference));
}

/// Each rank's values of its owned points (`width` ≤ 3 per point, `pick(l)` of local point
/// l), on every rank, handed to `into(g, values)` for every global point g.
pub(super) fn all_gather_owned(
    comm: &dyn Communicator,
    owned: &[u32],
    owned_of: &[Vec<u32>],
    width: usize,
    pick: impl Fn(usize) -> [f64; 3],
    mut into: impl FnMut(usize, &[f64]),
) {
    let send: Vec<f64> = owned
        .iter()
        .flat_map(|&l| pick(l as usize).into_iter().take(width))
        .collect();
    let counts: Vec<usize> = owned_of.iter().map(|o| width * o.len()).collect();
    let all = comm.all_gather_varcount(&send, &counts);
    let mut at = 0;
    for owned in owned_of {
        for &g in owned {
            into(g as usize, &all[at..at + width]);
            at += width;
        }
    }
}

/// Bond damage (NP1) of the owned points' families (local indices `owned` of `world`),
/// gathered on rank 0 in global bond order (`global_offsets`: the global families' CSR
/// offsets); `None` on the other ranks.
fn gather_bond_damage(
    world: &World,
    comm: &dyn Communicator,
    owned: &[u32],
    owned_of: &[Vec<u32>],
    global_offsets: &[usize],
) -> Option<Vec<f64>> {
    let bonds = world.resource::<BondFamily>();
    let damage = world.resource::<BondDamage>();
    let send: Vec<f64> = owned
        .iter()
        .flat_map(|&l| bonds.range(l as usize).map(|b| damage.value(b)))
        .collect();
    let parts = comm.gather(&send)?;
    let mut all = vec![0.0; global_offsets.last().copied().unwrap_or(0)];
    for (part, owned) in parts.iter().zip(owned_of) {
        let mut at = 0;
        for &g in owned {
            let range = global_offsets[g as usize]..global_offsets[g as usize + 1];
            let len = range.len();
            all[range].copy_from_slice(&part[at..at + len]);
            at += len;
        }
    }
    Some(all)
}

/// The point fields the outputs and compute classes read at a frame, in a fixed order.
fn frame_fields(outputs: &[OutputSettings], computes: &ComputeClasses) -> Vec<Field> {
    let mut fields = Vec::new();
    add_fields(
        &mut fields,
        outputs
            .iter()
            .flat_map(|o| o.variables.iter().filter_map(Variable::point_field))
            .chain(computes.0.iter().map(|c| c.variable)),
    );
    fields
}

/// `extra` added to `fields`, each once.
fn add_fields(fields: &mut Vec<Field>, extra: impl IntoIterator<Item = Field>) {
    for f in extra {
        if !fields.contains(&f) {
            fields.push(f);
        }
    }
}

impl Simulation {
    /// After rerun was enabled: a distributed run gathers the fields its frames read too.
    pub(super) fn gather_rerun_fields(&mut self) {
        if let Some(d) = &mut self.dist
            && self.rerun.sinks.any()
        {
            add_fields(&mut d.fields, self.rerun.fields());
        }
    }
}

fn width(f: Field) -> usize {
    match f.layout() {
        Layout::NodalVector => 3,
        Layout::ElementScalar | Layout::NodalScalar => 1,
        Layout::ElementTensor => 9,
    }
}

/// The `fields` of the owned points (local indices `owned` of `world`), gathered on rank 0
/// in global order for the `n` global points (`None` on the other ranks); `owned_of[q]` are
/// rank q's owned points' global indices.
fn gather_fields(
    world: &World,
    comm: &dyn Communicator,
    owned: &[u32],
    owned_of: &[Vec<u32>],
    fields: &[Field],
    n: usize,
) -> Option<HashMap<Field, Values>> {
    let mut send = Vec::new();
    for &f in fields {
        let owned = owned.iter().map(|&l| l as usize);
        match f.values(world) {
            Values::Scalar(v) => send.extend(owned.map(|l| v[l])),
            Values::Vector(v) => send.extend(owned.flat_map(|l| v[l].to_array())),
            Values::Tensor(v) => send.extend(owned.flat_map(|l| v[l])),
        }
    }
    let parts = comm.gather(&send)?;
    let mut out = HashMap::new();
    let mut at = vec![0usize; parts.len()];
    for &f in fields {
        let w = width(f);
        let mut flat = vec![0.0; n * w];
        for (q, part) in parts.iter().enumerate() {
            for (k, &g) in owned_of[q].iter().enumerate() {
                let src = at[q] + k * w;
                flat[g as usize * w..(g as usize + 1) * w].copy_from_slice(&part[src..src + w]);
            }
            at[q] += owned_of[q].len() * w;
        }
        if f == Field::ProcNum {
            // Peridigm writes the owning rank.
            for (q, owned) in owned_of.iter().enumerate() {
                for &g in owned {
                    flat[g as usize] = q as f64;
                }
            }
        }
        let values = match f.layout() {
            Layout::NodalVector => {
                Values::Vector(flat.chunks_exact(3).map(DVec3::from_slice).collect())
            }
            Layout::ElementScalar | Layout::NodalScalar => Values::Scalar(flat),
            Layout::ElementTensor => Values::Tensor(
                flat.chunks_exact(9)
                    .map(|c| c.try_into().expect("invariant: 9 components"))
                    .collect(),
            ),
        };
        out.insert(f, values);
    }
    Some(out)
}

impl Simulation {
    /// [`Simulation::prepare`] for one rank of a run on `comm.size()` ranks.
    ///
    /// # Errors
    /// Any deck or mesh problem, a feature not distributed yet (exit code 3), or an error on
    /// another rank ([`Error::OtherRank`]).
    pub fn prepare_distributed(
        deck: &ParamList,
        base: &Path,
        out_dir: &Path,
        comm: Rc<dyn Communicator>,
        peridigm_order: bool,
    ) -> Result<Self, Error> {
        // A failure at the checkpoint (`checkpoint`) is known to every rank already.
        let mut agreed = false;
        let prepared = Self::prepare_rank(
            deck,
            base,
            out_dir,
            Rc::clone(&comm),
            peridigm_order,
            &mut agreed,
        );
        if agreed {
            prepared
        } else {
            agree(&*comm, prepared)
        }
    }

    fn prepare_rank(
        deck: &ParamList,
        base: &Path,
        out_dir: &Path,
        comm: Rc<dyn Communicator>,
        peridigm_order: bool,
        agreed: &mut bool,
    ) -> Result<Self, Error> {
        crate::deck::take_ignored_entry_warnings();
        check_top_keys(deck)?;
        let model = build_model(deck, base)?;
        // The bond-level correspondence models read a second ring of families (`bond_level`).
        let bond_level = bond_level::extra_family_layers(deck)?;
        let cec = model.damage.0.iter().any(|d| {
            matches!(
                d,
                systems::damage::DamageModel::CriticalEnergyCorrespondence(_)
            )
        });
        if model.rkpm.is_some() {
            // Each block smooths its points in order, reading neighbours already smoothed: a
            // rank's block copy would read other ranks' points unsmoothed, not the serial bits.
            return Err(DeckError::unsupported(
                deck.span_of(crate::world::rkpm::KERNELS_KEY),
                "RKPM Kernels in a distributed run",
                "not implemented for more than one rank (the smoothing runs point by point in a block's order, so ranks would not give the serial result); run it in one process",
            )
            .into());
        }
        let mut notes = model.notes.clone();
        let mut warnings = model.warnings.clone();
        warnings.extend(crate::world::hints::model_warnings(deck, &model));
        let (solvers, plan) = solver_plans(deck, &model, &mut notes, &mut warnings)?;
        // The explicit run a `Switch to Verlet` starts inside a QuasiStatic solver is not
        // distributed (the ranks' Verlet loop runs whole Verlet solvers only).
        if solvers.iter().any(|s| {
            matches!(&s.kind, SolverKind::QuasiStatic(p)
                if p.adaptive.is_some_and(|a| a.switch_to_verlet.is_some()))
        }) {
            return Err(DeckError::unsupported(
                &deck.span,
                "Switch to Verlet",
                "not implemented in a distributed run; run the deck in one process",
            )
            .into());
        }
        let mut reference = reference_world(&model);
        let computes = Arc::new(ComputeClasses::from_deck(
            deck,
            &reference,
            &model.node_sets,
        )?);
        // Every rank's model keeps the whole `Data Loader` field (`local_model`); each rank's
        // world reads its points' values by global id, and the frames gather them.
        let outputs = output_settings(
            deck,
            out_dir,
            &computes,
            model.data_loader.as_ref().map(|l| l.field),
            &mut warnings,
        )?;
        let rerun = crate::output::rerun::rerun_settings(
            deck,
            out_dir,
            &computes,
            &model.points,
            plan.steps,
        )?;
        // Bond damage is gathered for `Bond_Damage` output and for rerun's `Bonds Of Point`
        // (whether rerun logs is known only once the command line's flags are in,
        // `Simulation::enable_rerun`).
        let bond_output = outputs
            .iter()
            .any(|o| o.variables.contains(&Variable::BondDamage))
            || rerun.bonds_of_point.is_some();
        if bond_output {
            add_bond_state(&mut reference, &model);
        }

        let ranks = comm.size() as usize;
        let rank = comm.rank();
        let owner = recursive_bisection(
            &model.points.reference,
            &bond_weights(&model.bonds.offsets),
            ranks,
        );
        // The pair-force path as a serial run takes it, decided on the global model. It reads
        // of a neighbour only its position (and for `Elastic` its θ and m), so the rank then
        // holds one ghost layer without families instead of two: no family is evaluated
        // twice.
        // A sequence of Verlet and implicit solvers takes the path during its Verlet solvers
        // (`super::solver_path`), decided here as for an all-Verlet run; the rank keeps
        // Peridigm's ghost layers, which the implicit solvers read.
        let sequence = super::solver_path::is_mixed_sequence(&solvers);
        let global_plan = if !peridigm_order && (super::all_explicit(&solvers) || sequence) {
            PairForcePlan::of_model(&PlanInputs {
                points: &model.points,
                bonds: &model.bonds,
                materials: &model.materials.0,
                damage_models: &model.damage.0,
                damage: &model.bond_damage,
                omega: &model.influence.0,
            })
            .ok()
            // A mixed bond's d_ji lives in the far end's family, which a ghost lacks.
            .filter(|p| {
                p.critical_stretch
                    .as_ref()
                    .is_none_or(|c| c.mixed.is_empty())
            })
        } else {
            None
        };
        let (pair, sequence_plan) = if sequence {
            (None, global_plan)
        } else {
            (global_plan, None)
        };
        let all = if pair.is_some() {
            neighbour_ghosts(&model.bonds, &owner, ranks)
        } else {
            // Critical Energy reads the far end's dilatation for a bond: the layer-1 families'
            // points need their own families too (Critical Energy Correspondence: the reverse
            // bond's influence; its tensors come from the owners, `critical_energy_correspondence`).
            let critical_energy = model
                .damage
                .0
                .iter()
                .any(|d| matches!(d, DamageModel::CriticalEnergy(_)))
                || cec;
            layered_points(
                &model.bonds,
                &owner,
                ranks,
                1 + usize::from(critical_energy) + bond_level,
            )
        };
        let owned_of: Rc<Vec<Vec<u32>>> = Rc::new(
            all.iter()
                .map(|p| p.owned().iter().map(|&l| p.global[l as usize]).collect())
                .collect(),
        );
        let exchange = exchange_plan(&all, &owner, rank);
        let local = all
            .into_iter()
            .nth(rank as usize)
            .expect("invariant: one LocalPoints per rank");
        // Implicit solvers run on a world of all the points on every rank (`implicit`).
        let solver_world = (!super::all_explicit(&solvers)).then(|| world_of(&model, &plan));
        let velocities = model
            .materials
            .0
            .iter()
            .any(|m| matches!(m, MaterialModel::Correspondence(_)))
            || bond_level > 0;
        let mut world = world_of(&local_model(&model, &local), &plan);
        checkpoint::agree_before_collectives(&*comm, &model, agreed)?;
        // Contact runs on the ranks' own systems (`contact`), its pairs searched here as the
        // serial world's `Initialize` searches them (before a restart state is restored).
        contact::install(&mut world, &comm, &local, &owner, &model.points);
        let (restart_plan, resume, timeline) = super::resume_plan(
            deck,
            &model,
            &solvers,
            &plan,
            out_dir,
            &mut notes,
            |state| {
                restart::restore_local(
                    &mut world,
                    &local,
                    &model.bonds.offsets,
                    &state.payload.arrays,
                )
            },
        )?;
        notes.extend(super::unwritten_last_frame_notes(
            &outputs,
            solvers.len(),
            timeline.offset,
            &plan,
        ));
        let lps_exchange = matches!(pair.as_ref().or(sequence_plan.as_ref()),
            Some(p) if matches!(p.law, PairLaw::Lps { .. }));
        if let Some(pair) = pair {
            super::take_pair_force_path(&mut world, pair.restricted(&local.global));
        }
        if let Some(plan) = sequence_plan {
            super::solver_path::allow(&mut world, &solvers, Some(plan.restricted(&local.global)));
        }
        let exchange = Rc::new(exchange);
        world.insert_non_send(GhostPositions {
            comm: Rc::clone(&comm),
            plan: Rc::clone(&exchange),
            spent: std::cell::Cell::default(),
        });
        world.schedule_scope(VerletStep, |_, schedule| {
            if velocities {
                schedule.add_systems(
                    exchange_ghost_positions_and_velocities
                        .after(VerletSystems::Drift)
                        .before(VerletSystems::Evaluate),
                );
            } else {
                schedule.add_systems(
                    exchange_ghost_positions
                        .after(VerletSystems::Drift)
                        .before(VerletSystems::Evaluate),
                );
            }
        });
        if bond_level > 0 {
            bond_level::prepare(&mut world, &model.materials);
        }
        if cec {
            critical_energy_correspondence::prepare(
                &mut world,
                Rc::clone(&comm),
                Rc::clone(&exchange),
                &local,
            );
        }
        if solvers.iter().any(|s| {
            matches!(
                &s.kind,
                SolverKind::Verlet {
                    adaptive: Some(_),
                    ..
                }
            )
        }) {
            adaptive_verlet::prepare(&mut world, Rc::clone(&comm), &local);
        }
        if lps_exchange {
            world.schedule_scope(ModelEvaluation, |_, schedule| {
                schedule.add_systems(
                    exchange_ghost_dilatation
                        .after(pair_force_dilatation)
                        .before(evaluate_pair_forces)
                        // A sequence's implicit solvers run in Peridigm's order, without it.
                        .run_if(pair_forces_on),
                );
            });
        }
        let mut fields = frame_fields(&outputs, &computes);
        // `Construct Interfaces`: rank 0 writes the apertures from the gathered positions.
        if bond_output {
            add_fields(&mut fields, [Field::Coordinates]);
        }
        if model.interfaces.is_some() {
            add_fields(&mut fields, [Field::ModelCoordinates, Field::Coordinates]);
        }
        if rerun.sinks.any() {
            add_fields(&mut fields, rerun.fields());
        }
        let energy_check = super::stop::energy_check(&model.conditions, &model.materials.0);
        let dist = Distributed {
            comm,
            plan: exchange,
            owned: local.owned(),
            local,
            owned_of,
            bond_offsets: bond_output.then(|| Rc::new(model.bonds.offsets.clone())),
            solver_world,
            reference: (rank == 0).then_some(reference),
            fields,
            global_points: model.points.len(),
            global_bonds: model.bonds.n_bonds(),
            min_horizon: model
                .points
                .horizon
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min),
            energy_check,
        };
        warnings.extend(crate::deck::take_ignored_entry_warnings());
        let sim = Simulation {
            world,
            plan,
            solvers,
            outputs,
            node_sets: model.node_sets,
            computes,
            timeline,
            restart: restart_plan,
            resume,
            notes,
            warnings,
            on_warning: Box::new(|_| {}),
            stop: super::stop::StopRequest::new(),
            stop_on_instability: false,
            instability_warned: false,
            rerun,
            deck_source: None,
            dist: Some(dist),
            write_last: false,
            // The interfaces file rides on rank 0's first output, as a serial run's does.
            interfaces: (rank == 0)
                .then(|| model.interfaces.clone())
                .flatten()
                .map(|i| (i, out_dir.join("Interfaces.e"))),
        };
        sim.check_status()?;
        Ok(sim)
    }

    /// This rank and the number of ranks, for a distributed run.
    pub fn ranks(&self) -> Option<(u32, u32)> {
        self.dist.as_ref().map(|d| (d.comm.rank(), d.comm.size()))
    }

    /// The frame of the current state: the owned points' fields gathered on rank 0 in global
    /// order (`None` on the other ranks).
    fn gather_frame(&mut self) -> Option<HashMap<Field, Values>> {
        let d = self.dist.as_mut().expect("invariant: a distributed run");
        let gathered = gather_fields(
            &self.world,
            &*d.comm,
            &d.owned,
            &d.owned_of,
            &d.fields,
            d.global_points,
        );
        if let Some(offsets) = &d.bond_offsets {
            let damage = gather_bond_damage(&self.world, &*d.comm, &d.owned, &d.owned_of, offsets);
            if let (Some(reference), Some(damage), Some(values)) =
                (d.reference.as_mut(), damage, gathered.as_ref())
            {
                reference.resource_mut::<BondDamage>().np1 = damage;
                if let Some(Values::Vector(y)) = values.get(&Field::Coordinates) {
                    reference.resource_mut::<Kinematics>().current.clone_from(y);
                }
            }
        }
        gathered
    }

    /// A frame to every sink (rank 0) from the gathered fields, or nothing to write.
    fn frame_to_sinks(
        &self,
        sinks: &mut Sinks,
        gathered: Option<HashMap<Field, Values>>,
        write: impl FnOnce(&mut Sinks, &FrameData) -> Result<(), Error>,
    ) -> Result<(), Error> {
        let d = self.dist.as_ref().expect("invariant: a distributed run");
        match &d.reference {
            Some(reference) => {
                let frame = FrameData::with_values(reference, gathered.unwrap_or_default());
                write(sinks, &frame)
            }
            None => Ok(()),
        }
    }

    /// Σ over every rank's owned points of ½ ρ V |v|², each rank's sum in point order, the
    /// ranks' sums in rank order (deterministic for a rank count, not the serial sum's bits).
    fn kinetic_energy(&self) -> f64 {
        let d = self.dist.as_ref().expect("invariant: a distributed run");
        let points = self.world.resource::<PointData>();
        let v = &self.world.resource::<Kinematics>().velocity;
        let mine: f64 = d
            .owned
            .iter()
            .map(|&l| {
                let i = l as usize;
                0.5 * points.density[i] * points.volume[i] * v[i].length_squared()
            })
            .sum();
        d.comm.all_gather(&[mine]).iter().sum()
    }

    fn stored_energy(&self) -> f64 {
        let d = self.dist.as_ref().expect("invariant: a distributed run");
        let points = self.world.resource::<PointData>();
        let w = crate::output::fields::strain_energy_density(&self.world);
        let mine: f64 = d
            .owned
            .iter()
            .map(|&l| w[l as usize] * points.volume[l as usize])
            .sum();
        d.comm.all_gather(&[mine]).iter().sum()
    }

    /// The checks of `super::stop::StepMonitor` over the ranks: the first runaway point in
    /// global order, then the kinetic energy against E₀. The same answer on every rank.
    fn distributed_trouble(
        &mut self,
        dt: f64,
        initial_energy: Option<f64>,
        step: u64,
        time: f64,
    ) -> Option<Error> {
        let d = self.dist.as_ref().expect("invariant: a distributed run");
        let comm = Rc::clone(&d.comm);
        let mut steps: Vec<DVec3> = {
            let kin = self.world.resource::<Kinematics>();
            kin.velocity
                .iter()
                .zip(&kin.acceleration)
                .map(|(v, a)| dt * (*v - 0.5 * dt * *a))
                .collect()
        };
        let longest = d
            .owned
            .iter()
            .map(|&l| steps[l as usize].length())
            .fold(0.0, f64::max);
        if 2.0 * comm.all_max(longest) > d.min_horizon {
            // Ghosts' velocities and accelerations are not their owners': their step comes
            // from the owner.
            exchange_vectors(&*comm, &d.plan, &mut steps);
            let points = self.world.resource::<PointData>();
            let bonds = self.world.resource::<BondFamily>();
            let damage = self.world.resource::<BondDamage>();
            let found = d.owned.iter().find_map(|&l| {
                let i = l as usize;
                let h = points.horizon[i];
                bonds
                    .range(i)
                    .filter(|&b| damage.get(b).is_none_or(|x| x < 1.0))
                    .map(|b| {
                        let j = bonds.neighbors[b] as usize;
                        (j, (steps[j] - steps[i]).length())
                    })
                    .find(|&(_, dist)| dist > h)
                    .map(|(j, dist)| {
                        [
                            f64::from(d.local.global[i]),
                            points.global_id[i] as f64,
                            points.global_id[j] as f64,
                            dist,
                            h,
                        ]
                    })
            });
            let mine = found.unwrap_or([f64::INFINITY, 0.0, 0.0, 0.0, 0.0]);
            let all = comm.all_gather(&mine);
            let first = all
                .chunks_exact(5)
                .min_by(|a, b| a[0].total_cmp(&b[0]))
                .expect("invariant: at least one rank");
            if first[0].is_finite() {
                return Some(Error::RunawayPoint {
                    step,
                    time,
                    point: first[1] as u64 + 1,
                    neighbor: first[2] as u64 + 1,
                    distance: first[3],
                    horizon: first[4],
                    dt,
                    critical_dt: self.plan.critical_dt.0,
                });
            }
        }
        let initial = initial_energy?;
        let kinetic = self.kinetic_energy();
        (kinetic > ENERGY_GROWTH_LIMIT * initial).then_some(Error::Unstable {
            step,
            time,
            kinetic,
            initial,
            dt,
            critical_dt: self.plan.critical_dt.0,
        })
    }

    /// [`Simulation::run`] of a distributed run: the Verlet solvers of the sequence, rank 0
    /// writing the outputs.
    pub(super) fn run_distributed(
        &mut self,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<RunSummary, Error> {
        let start = Instant::now();
        let comm = Rc::clone(&self.dist.as_ref().expect("invariant").comm);
        let root = comm.rank() == 0;
        let resume = self.resume.take();
        let mut outputs = Vec::new();
        let mut initial = Vec::new();
        if root {
            let reference = self
                .dist
                .as_ref()
                .and_then(|d| d.reference.as_ref())
                .expect("invariant: rank 0 holds the reference world");
            for s in &self.outputs {
                let file = s
                    .path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let saved = resume.as_ref().and_then(|r| r.output(&file));
                let made = ExodusOutput::setup(
                    s.clone(),
                    Arc::clone(&self.computes),
                    reference,
                    &self.node_sets,
                    saved,
                );
                match made {
                    Ok((o, started)) => {
                        self.notes.extend(super::recreated_note(&s.path, &started));
                        initial.push(started != Start::Continued);
                        outputs.push(o);
                    }
                    Err(e) => {
                        agree(&*comm, Err::<(), Error>(e.into()))?;
                    }
                }
            }
            if let Some((interfaces, path)) = &self.interfaces {
                let attached = super::InterfaceStream::create(path, Arc::clone(interfaces))
                    .and_then(|stream| match outputs.first_mut() {
                        Some(o) => {
                            o.attach_interfaces(stream);
                            Ok(())
                        }
                        None => stream.finish(),
                    });
                if let Err(e) = attached {
                    agree(&*comm, Err::<(), Error>(e.into()))?;
                }
            }
        }
        agree(&*comm, Ok(()))?;
        let rerun = root.then(|| RerunStart {
            settings: self.rerun.clone(),
            node_sets: self.node_sets.clone(),
            deck: self.deck_source.clone(),
        });
        let mut sinks = Sinks::new(
            outputs,
            initial,
            rerun,
            Arc::clone(&self.computes),
            self.timeline.offset,
            self.plan.steps,
        );
        sinks.write_last = self.write_last;
        let mut restart_number = match &self.restart {
            Some(r) => {
                let next = if root {
                    crate::restart::next_number(&r.out_dir).map_err(Error::from)
                } else {
                    Ok(0)
                };
                Some(comm.broadcast(u64::from(agree(&*comm, next)?)) as u32)
            }
            None => None,
        };
        let steps_start = Instant::now();
        let mut periodic = None;
        // Steps taken: the planned ones, or what `Adapt dt` made of them.
        let mut taken = self.plan.steps;
        let result = self.run_distributed_solvers(
            &mut sinks,
            resume.is_some(),
            &mut restart_number,
            &mut periodic,
            &mut taken,
            progress,
        );
        let mut restart_dir = None;
        let result = match (result, restart_number) {
            (Ok(()), Some(number)) => {
                let written = self.write_distributed_restart(
                    number,
                    self.timeline,
                    self.plan.steps,
                    &sinks.exodus,
                );
                written.and_then(|dir| {
                    restart_dir = Some(dir);
                    remove_periodic(root, periodic.take())
                })
            }
            (result, _) => result,
        };
        let finished = if root { sinks.finish() } else { Ok(Vec::new()) };
        let written = agree(&*comm, result.and(finished))?;
        // The exchange's share of the step loop, the largest over the ranks (issue 13 asks
        // for it; docs/MPI.md quotes it).
        let exchange = self
            .world
            .get_non_send::<GhostPositions>()
            .map_or(0.0, |g| g.spent.get().as_secs_f64());
        let exchange = comm.all_max(exchange);
        let loop_time = comm.all_max(steps_start.elapsed().as_secs_f64());
        if root && loop_time > 0.0 {
            self.notes.push(format!(
                "ghost exchange {exchange:.3} s of the {loop_time:.3} s step loop ({:.1} %), \
                 the largest over {} ranks",
                100.0 * exchange / loop_time,
                comm.size()
            ));
        }
        let d = self.dist.as_ref().expect("invariant");
        Ok(RunSummary {
            points: d.global_points,
            bonds: d.global_bonds,
            steps: taken,
            wall: start.elapsed(),
            outputs: written,
            restart: restart_dir,
        })
    }

    /// The solvers of the sequence; `resumed`: the first (Verlet) solver continues a restart
    /// state. With restart on, writes every `Restart Frequency` steps (keeping the newest
    /// such state in `periodic`) and when a stop is asked for.
    fn run_distributed_solvers(
        &mut self,
        sinks: &mut Sinks,
        resumed: bool,
        restart_number: &mut Option<u32>,
        periodic: &mut Option<PathBuf>,
        taken: &mut u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<(), Error> {
        let comm = Rc::clone(&self.dist.as_ref().expect("invariant").comm);
        let root = comm.rank() == 0;
        let mut done = 0;
        for (index, spec) in self.solvers.clone().iter().enumerate() {
            let SolverKind::Verlet {
                dt,
                steps,
                numerical_damping,
                ref adaptive,
            } = spec.kind
            else {
                self.run_distributed_implicit(index, spec, sinks, done, progress)?;
                done += spec.steps();
                continue;
            };
            self.world
                .insert_resource(VerletParams { numerical_damping });
            super::solver_path::enter_verlet(&mut self.world);
            if !resumed || index > 0 {
                self.initialize_verlet(spec.initial_time, dt);
                agree(&*comm, self.check_status())?;
            }
            let timeline = if index == 0 {
                self.timeline
            } else {
                Timeline {
                    origin: spec.initial_time,
                    offset: 0,
                }
            };
            let gathered = self.gather_frame();
            let written = self.frame_to_sinks(sinks, gathered, |s, f| {
                s.initial_frame_of(f, index, timeline.time(0, dt))
            });
            agree(&*comm, written)?;
            let energy_check = self.dist.as_ref().expect("invariant").energy_check;
            let initial_energy = match energy_check {
                None => None,
                Some(displaced) => {
                    let e0 =
                        self.kinetic_energy() + if displaced { self.stored_energy() } else { 0.0 };
                    (e0 > 0.0 && e0.is_finite()).then_some(e0)
                }
            };
            // Fixed, or the DLR fork's `Adapt dt` as in a serial run (`super::adaptive_verlet`;
            // its scan reduced over the ranks, `adaptive_verlet`).
            let span = spec.final_time - spec.initial_time;
            super::adaptive_verlet::install(&mut self.world, adaptive.as_ref(), dt, span, timeline);
            let mut clock = super::adaptive_verlet::Clock::new(&self.world, dt, steps, timeline);
            let mut n = 0;
            while clock.more(&self.world, n) {
                let time = clock.begin(&mut self.world, n);
                let (t, dt) = (time.t, time.dt);
                *self.world.resource_mut::<components::time::SimTime>() = time;
                self.world.run_schedule(VerletStep);
                self.report_warnings();
                agree(&*comm, self.check_status())?;
                if clock.abandoned(&self.world) {
                    continue;
                }
                clock.replan(&self.world, n + 1, sinks);
                let step = timeline.offset + n + 1;
                // Every rank finds the same, so every rank warns (only rank 0 prints) or
                // stops alike; after the one warning the checks are off (see `super::stop`).
                let trouble = if self.instability_warned {
                    None
                } else {
                    self.distributed_trouble(dt, initial_energy, step, t)
                        .and_then(|e| self.instability(e))
                };
                // Rank 0 decides whether a frame is written and whether a stop was asked for
                // (mpirun forwards the signal to every rank, not necessarily at once).
                let signal = if root {
                    self.stop.requested().unwrap_or(0) as u64
                } else {
                    0
                };
                let want = u64::from(root && sinks.writes_at(done + n + 1));
                let flags = comm.broadcast(want | (signal << 8));
                let signal = (flags >> 8) as usize;
                let force = trouble.is_some() || signal != 0;
                let gathered = if flags & 1 == 1 || force {
                    self.gather_frame()
                } else {
                    None
                };
                let written = self
                    .frame_to_sinks(sinks, gathered, |s, f| s.step_of(f, done + n + 1, t, force));
                agree(&*comm, written)?;
                if let Some(e) = trouble {
                    return Err(if root {
                        e
                    } else {
                        Error::OtherRank {
                            code: e.exit_code(),
                        }
                    });
                }
                if signal != 0 {
                    let mut restart = None;
                    if let Some(number) = *restart_number {
                        let dir =
                            self.write_distributed_restart(number, timeline, n + 1, &sinks.exodus)?;
                        remove_periodic(root, periodic.take())?;
                        restart = Some(dir);
                    }
                    let e = Error::Stopped {
                        signal,
                        step: done + n + 1,
                        steps: self.plan.steps,
                        time: t,
                        restart,
                    };
                    return Err(if root {
                        e
                    } else {
                        Error::OtherRank {
                            code: e.exit_code(),
                        }
                    });
                }
                if let (Some(r), Some(number)) = (&self.restart, restart_number.as_mut())
                    && let Some(f) = r.settings.frequency
                    && (n + 1) % f == 0
                    && n + 1 < clock.steps(&self.world)
                {
                    let dir =
                        self.write_distributed_restart(*number, timeline, n + 1, &sinks.exodus)?;
                    *number += 1;
                    // Only the newest periodic state is kept (see `crate::restart`).
                    remove_periodic(root, periodic.replace(dir))?;
                }
                progress(Progress {
                    step: done + n + 1,
                    steps: self.plan.steps,
                    time: t,
                    newton: None,
                    verbose: false,
                });
                n += 1;
            }
            clock.finish(&mut self.world);
            super::solver_path::leave_verlet(&mut self.world, &self.solvers[index + 1..]);
            done += n;
            *taken = (*taken + n).saturating_sub(steps);
        }
        Ok(())
    }
}
