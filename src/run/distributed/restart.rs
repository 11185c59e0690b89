//! Restart in a distributed run (docs/MPI.md, "Restart").
//!
//! Each rank writes its owned points' part of the state (`state-part-NNNNNN.bin` in the
//! restart directory, the format of a serial `state.bin` with the owned points' values and
//! their global indices, `crate::restart`); rank 0 makes the directory appear whole once every
//! part is written. Reading assembles the parts into the state of all the points, so a state
//! saved on any number of ranks resumes on any number, one included, and a serial `state.bin`
//! resumes on several ranks: each rank then takes its own points' values.
use std::path::PathBuf;

use bevy_ecs::prelude::*;

use super::super::{Simulation, Timeline};
use crate::Error;
use crate::output::exodus::ExodusOutput;
use crate::parallel::comm::agree;
use crate::parallel::ghosts::LocalPoints;
use crate::restart::{self, PART_LAYOUT, PART_POINTS};

/// The state arrays of the owned points of `world` (local indices `owned`, global indices
/// from `local`), with the part's point list and layout (see `crate::restart::PART_LAYOUT`).
fn owned_state(world: &World, local: &LocalPoints, owned: &[u32]) -> Vec<(String, Vec<f64>)> {
    let n_local = local.global.len();
    let bonds = world.resource::<components::bonds::BondFamily>();
    let per_bond = restart::bond_arrays(world);
    let mut layout = Vec::new();
    let mut arrays: Vec<(String, Vec<f64>)> = restart::capture(world)
        .into_iter()
        .map(|(name, values)| {
            let part: Vec<f64> = if per_bond.contains(&name) {
                layout.push(-1.0);
                owned
                    .iter()
                    .flat_map(|&l| values[bonds.range(l as usize)].iter().copied())
                    .collect()
            } else {
                let w = values.len() / n_local.max(1);
                layout.push(w as f64);
                owned
                    .iter()
                    .flat_map(|&l| values[l as usize * w..(l as usize + 1) * w].iter().copied())
                    .collect()
            };
            (name, part)
        })
        .collect();
    arrays.push((
        PART_POINTS.into(),
        owned
            .iter()
            .map(|&l| f64::from(local.global[l as usize]))
            .collect(),
    ));
    arrays.push((PART_LAYOUT.into(), layout));
    arrays
}

/// Puts the state of all the points, `arrays` (as a serial `state.bin` holds it), into the
/// rank's `world`: each local point's values, and the bonds of every local family.
///
/// # Errors
/// An array that does not fit the model (the message says which).
pub(super) fn restore_local(
    world: &mut World,
    local: &LocalPoints,
    global_offsets: &[usize],
    arrays: &[(String, Vec<f64>)],
) -> Result<(), String> {
    let n = global_offsets.len() - 1;
    let per_bond = restart::bond_arrays(world);
    let bonds = world.resource::<components::bonds::BondFamily>();
    let mut out = Vec::with_capacity(arrays.len());
    for (name, values) in arrays {
        let mine: Vec<f64> = if per_bond.contains(name) {
            if values.len() != global_offsets[n] {
                return Err(format!(
                    "its {name} holds {} values where this model has {}",
                    values.len(),
                    global_offsets[n]
                ));
            }
            let mut mine = Vec::with_capacity(bonds.n_bonds());
            for (l, &g) in local.global.iter().enumerate() {
                let (g, family) = (g as usize, bonds.range(l).len());
                if family == 0 {
                    continue;
                }
                let range = global_offsets[g]..global_offsets[g + 1];
                if range.len() != family {
                    return Err(format!("point {} has another family", g + 1));
                }
                mine.extend_from_slice(&values[range]);
            }
            mine
        } else {
            let w = values.len() / n.max(1);
            if values.len() != w * n {
                return Err(format!(
                    "its {name} holds {} values, not a whole number per point",
                    values.len()
                ));
            }
            local
                .global
                .iter()
                .flat_map(|&g| values[g as usize * w..(g as usize + 1) * w].iter().copied())
                .collect()
        };
        out.push((name.clone(), mine));
    }
    restart::restore(world, &out)
}

impl Simulation {
    /// Restart directory `number` for the state after `steps` steps of this run: every rank
    /// writes its part, rank 0 the directory (`outputs`: rank 0's streams).
    pub(super) fn write_distributed_restart(
        &self,
        number: u32,
        timeline: Timeline,
        steps: u64,
        outputs: &[ExodusOutput],
    ) -> Result<PathBuf, Error> {
        let d = self.dist.as_ref().expect("invariant: a distributed run");
        let r = self
            .restart
            .as_ref()
            .expect("invariant: called only with restart on");
        let comm = &*d.comm;
        let root = comm.rank() == 0;
        let begun = if root {
            restart::begin_directory(&r.out_dir, number)
                .map(|_| ())
                .map_err(Error::from)
        } else {
            Ok(())
        };
        agree(comm, begun)?;
        let header = self.restart_header(r, d.global_points, d.global_bonds, timeline, steps);
        let payload = restart::Payload {
            arrays: owned_state(&self.world, &d.local, &d.owned),
            outputs: outputs.iter().map(ExodusOutput::resume_info).collect(),
        };
        let path =
            restart::partial_directory(&r.out_dir, number).join(restart::part_file(comm.rank()));
        let written = restart::write_file(&path, &header, &payload).map_err(Error::from);
        agree(comm, written)?;
        let finished = if root {
            restart::finish_directory(&r.out_dir, number, header.time)
                .map(|_| ())
                .map_err(Error::from)
        } else {
            Ok(())
        };
        agree(comm, finished)?;
        Ok(r.out_dir.join(format!("restart-{number:06}")))
    }
}
