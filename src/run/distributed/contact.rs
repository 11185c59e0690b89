//! Contact in a distributed run (docs/MPI.md, "Contact").
//!
//! A contact pair joins points that are not bonded, so its far end may be anywhere: on the
//! rank, in its ghost layers or on a rank the owned point shares no bond with, and it moves.
//! At every contact search (the first step and every `Search Frequency` steps, as in a serial
//! run) each rank receives from the others their owned points within the search radius of
//! its owned points' bounding box (the ranks all-gather only the boxes and the counts), and
//! searches the pairs of its owned points among those and its own, exactly as the serial
//! search does (same positions, same tests, the same sorted lists); it asks the owners of
//! every far end it does not own for that point. Those
//! *contact ghosts* get their position and velocity from their owners after every drift, one
//! message per partner rank; the contact force of an owned point then sums over its pairs in
//! the serial order with the serial values, so it is the serial bits.
//!
//! The rank's world keeps no `ContactSettings`, so the serial contact systems do nothing there;
//! the systems here take their places in the schedules ([`install`]).
use std::rc::Rc;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::BondFamily;
use components::point::{Kinematics, PointData};
use components::time::SimTime;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use systems::contact::active::ActivePairs;
use systems::contact::search::LastSearch;
use systems::contact::short_range_force::contact_force_density;
use systems::contact::{ContactPairs, ContactSettings};
use systems::schedule::{ModelEvaluation, ModelEvaluationSystems, VerletStep, VerletSystems};
use systems::status::RunStatus;

use crate::parallel::comm::{Communicator, exchange_lists};
use crate::parallel::ghosts::{ExchangePlan, LocalPoints};

/// A rank's contact: settings, the global point data the search reads, and the contact
/// ghosts of the last search (a non-send resource of the rank's world).
pub(super) struct DistributedContact {
    settings: ContactSettings,
    comm: Rc<dyn Communicator>,
    /// Global index of every local point, ascending.
    global: Vec<u32>,
    /// Local indices of the owned points, ascending.
    owned: Vec<u32>,
    /// Owning rank of every global point.
    owner: Vec<u32>,
    /// Block, horizon and volume of every global point.
    block: Vec<u32>,
    horizon: Vec<f64>,
    volume: Vec<f64>,
    /// The owned points' pairs (rows: every local point; only owned rows have pairs). A far
    /// end is its local index if this rank owns it, else `local points + k` for contact ghost
    /// k.
    pairs: ContactPairs,
    /// The owned points' positions at the last search (the margin check's reference), its
    /// step and whether the margin warning was given.
    last: LastSearch,
    /// The pairs that can touch (`systems::contact::active`), and whether a search came since
    /// they were last refreshed.
    active: ActivePairs,
    fresh: bool,
    /// Global index of every contact ghost, ascending.
    ghosts: Vec<u32>,
    /// Their current positions and velocities.
    ghost_y: Vec<DVec3>,
    ghost_v: Vec<DVec3>,
    /// Sends: owned local indices per partner rank; receives: contact ghost slots.
    plan: ExchangePlan,
    /// Per local point then contact ghost: horizon and volume; positions and velocities
    /// (rebuilt for every evaluation).
    horizon_ext: Vec<f64>,
    volume_ext: Vec<f64>,
    y_ext: Vec<DVec3>,
    v_ext: Vec<DVec3>,
    searched: bool,
}

impl DistributedContact {
    /// The contact of a rank holding the local points `global` (owned: `owned`).
    pub(super) fn new(
        settings: ContactSettings,
        comm: Rc<dyn Communicator>,
        global: Vec<u32>,
        owned: Vec<u32>,
        owner: Vec<u32>,
        points: &PointData,
    ) -> Self {
        DistributedContact {
            settings,
            comm,
            global,
            owned,
            owner,
            block: points.block.clone(),
            horizon: points.horizon.clone(),
            volume: points.volume.clone(),
            pairs: ContactPairs::default(),
            last: LastSearch::default(),
            active: ActivePairs::default(),
            fresh: false,
            ghosts: Vec::new(),
            ghost_y: Vec::new(),
            ghost_v: Vec::new(),
            plan: ExchangePlan::default(),
            horizon_ext: Vec::new(),
            volume_ext: Vec::new(),
            y_ext: Vec::new(),
            v_ext: Vec::new(),
            searched: false,
        }
    }

    /// The points within the search radius of the owned points' bounding box, from every
    /// rank, the owned points included: (global index, current position), ascending. The
    /// ranks all-gather their padded boxes (6 values a rank) and how many points each sends
    /// each (P values a rank); each rank then sends every other rank its owned points inside
    /// that rank's box, one message per partner.
    fn candidates(&self, y: &[DVec3]) -> Vec<(u32, DVec3)> {
        let (lo, hi) = self.owned.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &l| (lo.min(y[l as usize]), hi.max(y[l as usize])),
        );
        let pad = DVec3::splat(self.settings.search_radius * (1.0 + 1e-9));
        let (lo, hi) = (lo - pad, hi + pad);
        let boxes = self.comm.all_gather(&[lo.x, lo.y, lo.z, hi.x, hi.y, hi.z]);
        let sends = boxes
            .chunks_exact(6)
            .enumerate()
            .map(|(q, b)| {
                let (lo, hi) = (DVec3::from_slice(&b[..3]), DVec3::from_slice(&b[3..]));
                let inside: Vec<f64> = self
                    .owned
                    .iter()
                    .filter(|&&l| {
                        let p = y[l as usize];
                        p.cmpge(lo).all() && p.cmple(hi).all()
                    })
                    .flat_map(|&l| {
                        let p = y[l as usize];
                        [f64::from(self.global[l as usize]), p.x, p.y, p.z]
                    })
                    .collect();
                (q as u32, inside)
            })
            .collect();
        let receive = exchange_lists(&*self.comm, sends);
        let mut out: Vec<(u32, DVec3)> = self
            .owned
            .iter()
            .map(|&l| (self.global[l as usize], y[l as usize]))
            .chain(
                receive
                    .iter()
                    .flat_map(|(_, r)| r.chunks_exact(4))
                    .map(|c| (c[0] as u32, DVec3::from_slice(&c[1..]))),
            )
            .collect();
        out.sort_unstable_by_key(|&(g, _)| g);
        out
    }

    /// The search at the rank's current positions `y` (its ghosts' are current too):
    /// the owned points' pairs, the contact ghosts and the exchange plan.
    fn search(&mut self, bonds: &BondFamily, y: &[DVec3], v: &[DVec3]) {
        let n_local = self.global.len();
        let r2 = self.settings.search_radius * self.settings.search_radius;
        let found = self.candidates(y);
        let candidates: Vec<u32> = found.iter().map(|&(g, _)| g).collect();
        let positions: Vec<DVec3> = found.iter().map(|&(_, p)| p).collect();
        let coords: Vec<[f64; 3]> = positions.iter().map(|p| p.to_array()).collect();
        let tree = ImmutableKdTree::<f64, 3>::new_from_slice(&coords).ok();
        let mut lists: Vec<Vec<(u32, u16, bool)>> = vec![Vec::new(); n_local];
        for &l in &self.owned {
            let l = l as usize;
            let Some(tree) = &tree else { break };
            let g = self.global[l] as usize;
            let yi = y[l];
            // Reference family and incoming bonds, as global indices (both ascending in the
            // local numbering, which keeps global order).
            let family: Vec<u32> = bonds.neighbors[bonds.range(l)]
                .iter()
                .map(|&k| self.global[k as usize])
                .collect();
            let mut incoming: Vec<u32> = bonds
                .incoming(l)
                .iter()
                .map(|&b| self.global[bonds.owner(b as usize)])
                .collect();
            incoming.sort_unstable();
            let list = &mut lists[l];
            tree.query(&yi.to_array())
                .within::<SquaredEuclidean<f64>>(r2 * (1.0 + 1e-9) + 1e-300)
                .unsorted()
                .visit(|r| {
                    let j = candidates[r.item as usize];
                    if j as usize == g || (positions[r.item as usize] - yi).length_squared() > r2 {
                        return;
                    }
                    let Some(m) = self
                        .settings
                        .model_for(self.block[g], self.block[j as usize])
                    else {
                        return;
                    };
                    if family.binary_search(&j).is_err() {
                        // j's list holds g unless g is in j's family, which (j not being in
                        // g's) only an incoming bond j → g says.
                        let mutual = incoming.binary_search(&j).is_err()
                            && self
                                .settings
                                .model_for(self.block[j as usize], self.block[g])
                                .is_some();
                        list.push((j, m, mutual));
                    }
                });
            list.sort_unstable();
        }
        // Far ends this rank does not own become contact ghosts.
        let mut ghosts: Vec<u32> = lists
            .iter()
            .flatten()
            .map(|&(j, _, _)| j)
            .filter(|&j| self.owner[j as usize] != self.comm.rank())
            .collect();
        ghosts.sort_unstable();
        ghosts.dedup();
        let mut offsets = Vec::with_capacity(n_local + 1);
        offsets.push(0);
        let (mut neighbors, mut model, mut mutual) = (Vec::new(), Vec::new(), Vec::new());
        let me = self.comm.rank();
        for list in &lists {
            for &(j, m, both) in list {
                let index = if self.owner[j as usize] == me {
                    self.global
                        .binary_search(&j)
                        .expect("invariant: an owned point is a local point")
                } else {
                    n_local
                        + ghosts
                            .binary_search(&j)
                            .expect("invariant: listed as a ghost above")
                };
                neighbors.push(index as u32);
                model.push(m);
                mutual.push(both);
            }
            offsets.push(neighbors.len());
        }
        self.pairs = ContactPairs {
            offsets,
            neighbors,
            model,
            mutual,
        };
        self.last.positions = self.owned.iter().map(|&l| y[l as usize]).collect();
        self.fresh = true;
        self.plan = self.exchange_plan(&ghosts);
        self.horizon_ext = (self.global.iter().chain(&ghosts))
            .map(|&g| self.horizon[g as usize])
            .collect();
        self.volume_ext = (self.global.iter().chain(&ghosts))
            .map(|&g| self.volume[g as usize])
            .collect();
        // Set by the exchange below.
        self.ghost_y = vec![DVec3::ZERO; ghosts.len()];
        self.ghost_v = vec![DVec3::ZERO; ghosts.len()];
        self.ghosts = ghosts;
        self.exchange(y, v);
        self.searched = true;
    }

    /// Who sends what: each rank sends every owner the contact ghosts it asks of it (their
    /// global indices, ascending).
    fn exchange_plan(&self, ghosts: &[u32]) -> ExchangePlan {
        // Per owner: the ghosts' slots and global indices, both ascending.
        let mut by_owner: std::collections::BTreeMap<u32, (Vec<u32>, Vec<f64>)> =
            std::collections::BTreeMap::new();
        for (k, &g) in ghosts.iter().enumerate() {
            let (slots, asked) = by_owner.entry(self.owner[g as usize]).or_default();
            slots.push(k as u32);
            asked.push(f64::from(g));
        }
        let mut plan = ExchangePlan::default();
        let mut asks = Vec::with_capacity(by_owner.len());
        for (q, (slots, asked)) in by_owner {
            plan.receives.push((q, slots));
            asks.push((q, asked));
        }
        for (q, asked) in exchange_lists(&*self.comm, asks) {
            let sends = asked
                .iter()
                .map(|&g| {
                    self.global
                        .binary_search(&(g as u32))
                        .expect("invariant: asked of its owner, a local point there")
                        as u32
                })
                .collect();
            plan.sends.push((q, sends));
        }
        plan
    }

    /// The contact ghosts' positions and velocities from their owners.
    fn exchange(&mut self, y: &[DVec3], v: &[DVec3]) {
        let send: Vec<Vec<f64>> = self
            .plan
            .sends
            .iter()
            .map(|(_, list)| {
                list.iter()
                    .flat_map(|&l| {
                        let l = l as usize;
                        y[l].to_array().into_iter().chain(v[l].to_array())
                    })
                    .collect()
            })
            .collect();
        let mut receive: Vec<Vec<f64>> = self
            .plan
            .receives
            .iter()
            .map(|(_, list)| vec![0.0; 6 * list.len()])
            .collect();
        self.comm.exchange(&self.plan, &send, &mut receive);
        for ((_, list), values) in self.plan.receives.iter().zip(&receive) {
            for (&k, v6) in list.iter().zip(values.chunks_exact(6)) {
                self.ghost_y[k as usize] = DVec3::from_slice(&v6[..3]);
                self.ghost_v[k as usize] = DVec3::from_slice(&v6[3..]);
            }
        }
    }

    /// The contact ghosts' positions and velocities from a world of all the points (the
    /// solver world of an implicit solver).
    pub(super) fn copy_ghosts_from(&mut self, y: &[DVec3], v: &[DVec3]) {
        for (k, &g) in self.ghosts.iter().enumerate() {
            self.ghost_y[k] = y[g as usize];
            self.ghost_v[k] = v[g as usize];
        }
    }
}

/// Puts a deck's contact on the rank's world: takes its `ContactSettings` (so the serial
/// contact systems do nothing there), searches the owned points' pairs at the world's current
/// positions and adds the rank's systems to the schedules. The search here stands for the
/// one of the serial world's `Initialize` schedule (`systems::schedule::initialize_schedule`
/// runs `search_contact_pairs`): the Verlet initialisation's model evaluation at t₀ and every
/// evaluation of an implicit solver use those pairs, so a deck whose bodies touch at t₀ gets
/// its contact force from the first evaluation on, as serially. Collective: every rank calls
/// it, before a restart state is restored (as serially, where `Initialize` runs first).
pub(super) fn install(
    world: &mut World,
    comm: &Rc<dyn Communicator>,
    local: &LocalPoints,
    owner: &[u32],
    points: &PointData,
) {
    let Some(settings) = world.remove_resource::<ContactSettings>() else {
        return;
    };
    let mut contact = DistributedContact::new(
        settings,
        Rc::clone(comm),
        local.global.clone(),
        local.owned(),
        owner.to_vec(),
        points,
    );
    let kin = world.resource::<Kinematics>();
    contact.search(world.resource::<BondFamily>(), &kin.current, &kin.velocity);
    world.insert_non_send(contact);
    world.schedule_scope(VerletStep, |_, schedule| {
        schedule.add_systems((
            search_contact_on_ranks
                .in_set(VerletSystems::ContactSearch)
                .after(systems::contact::search::search_contact_pairs),
            exchange_contact_ghosts
                .after(super::exchange_ghost_positions)
                .after(super::exchange_ghost_positions_and_velocities)
                .before(VerletSystems::Evaluate),
        ));
    });
    world.schedule_scope(ModelEvaluation, |_, schedule| {
        schedule.add_systems(
            contact_force_on_ranks
                .in_set(ModelEvaluationSystems::Contact)
                .after(systems::contact::short_range_force::compute_contact_force),
        );
    });
}

/// Verlet step, contact search set: the pairs of the owned points on the first step and
/// every `Search Frequency` steps (`systems::contact::search::search_contact_pairs`).
pub(super) fn search_contact_on_ranks(world: &mut World) {
    let step = world.resource::<SimTime>().step;
    let Some(mut contact) = world.remove_non_send::<DistributedContact>() else {
        return;
    };
    let due = step == 0 || step.is_multiple_of(contact.settings.search_frequency.max(1));
    if due || !contact.searched {
        let kin = world.resource::<Kinematics>();
        contact.search(world.resource::<BondFamily>(), &kin.current, &kin.velocity);
        contact.last.step = step;
    }
    world.insert_non_send(contact);
}

/// Verlet step, after the drift: the contact ghosts' positions and velocities, then the
/// margin check of `systems::contact::search::check_contact_margin` over all ranks.
pub(super) fn exchange_contact_ghosts(world: &mut World) {
    let Some(mut contact) = world.remove_non_send::<DistributedContact>() else {
        return;
    };
    if contact.searched {
        let kin = world.resource::<Kinematics>();
        contact.exchange(&kin.current, &kin.velocity);
        let moved = contact
            .owned
            .iter()
            .zip(&contact.last.positions)
            .map(|(&l, p)| (kin.current[l as usize] - *p).length())
            .fold(0.0, f64::max);
        let moved = contact.comm.all_max(moved);
        let margin = contact.settings.search_radius - contact.settings.max_contact_radius();
        if !contact.last.warned && 2.0 * moved > margin {
            contact.last.warned = true;
            let step = world.resource::<SimTime>().step;
            world.resource_mut::<RunStatus>().warnings.push(format!(
                "contact: at step {step} a point has moved {moved:e} since the search at step \
                 {}, more than half the search margin (Search Radius − Contact Radius = \
                 {margin:e}); contacts may be missed: raise \"Search Radius\" or lower \"Search \
                 Frequency\"",
                contact.last.step
            ));
        }
    }
    world.insert_non_send(contact);
}

/// Model evaluation, contact set: f^c of the owned points from their pairs, added to the
/// force density (`systems::contact::short_range_force::compute_contact_force`).
pub(super) fn contact_force_on_ranks(world: &mut World) {
    let Some(mut contact) = world.remove_non_send::<DistributedContact>() else {
        return;
    };
    if contact.searched {
        let t = world.resource::<SimTime>().t;
        let mut kin = world.resource_mut::<Kinematics>();
        let kin = &mut *kin;
        let c = &mut contact;
        c.y_ext.clear();
        c.y_ext.extend_from_slice(&kin.current);
        c.y_ext.extend_from_slice(&c.ghost_y);
        c.v_ext.clear();
        c.v_ext.extend_from_slice(&kin.velocity);
        c.v_ext.extend_from_slice(&c.ghost_v);
        let near = c
            .active
            .refresh_from_list(&c.settings, &c.pairs, &c.y_ext, c.fresh);
        c.fresh = false;
        contact_force_density(
            &c.settings,
            near,
            t,
            &c.horizon_ext,
            &c.volume_ext,
            &c.y_ext,
            &c.v_ext,
            &mut kin.contact_force_density,
        );
        for (f, fc) in kin.force_density.iter_mut().zip(&kin.contact_force_density) {
            *f += *fc;
        }
    }
    world.insert_non_send(contact);
}
