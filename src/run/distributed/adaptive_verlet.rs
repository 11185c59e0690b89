//! The DLR fork's `Adapt dt` in `Verlet` on several ranks (docs/MPI.md). The ranks run the
//! serial run's step clock (`run::adaptive_verlet::Clock`, the same Δt, retries and step
//! count on every rank) and need to agree on one thing only: the retry decision, which the
//! fork takes from a scan of `Bond_Damage_Diff` in global point order (PeriHub/Peridigm
//! `src/core/Peridigm.cpp`, `executeExplicit`) that stops at the first point above `Stable
//! Bond Difference` and is high if a point at or above `Maximum Bond Difference` comes before
//! or at it. Each rank scans its owned points (whose counts are the serial ones) by their
//! global indices; the first of each mark over the ranks (an all-gather of two values) is the
//! serial scan's, so every rank takes the serial decision
//! (`systems::solver::adaptive_time_step::ScanRanks`).
use std::rc::Rc;

use bevy_ecs::prelude::*;
use systems::solver::adaptive_time_step::{ScanMarks, ScanRanks, ScanRanksHook};

use crate::parallel::comm::Communicator;
use crate::parallel::ghosts::LocalPoints;

struct Ranks {
    comm: Rc<dyn Communicator>,
    /// Per local point: its global index if this rank owns it.
    owned_global: Vec<Option<u64>>,
}

impl ScanRanks for Ranks {
    fn owned_global(&self, i: usize) -> Option<u64> {
        self.owned_global.get(i).copied().flatten()
    }

    fn smallest(&self, marks: ScanMarks) -> ScanMarks {
        // Global indices are below 2^53, so f64 holds them exactly.
        let value = |m: Option<u64>| m.map_or(f64::INFINITY, |g| g as f64);
        let all = self
            .comm
            .all_gather(&[value(marks.first_above_stable), value(marks.first_high)]);
        let min = |k: usize| {
            let m = all
                .iter()
                .skip(k)
                .step_by(2)
                .copied()
                .fold(f64::INFINITY, f64::min);
            m.is_finite().then_some(m as u64)
        };
        ScanMarks {
            first_above_stable: min(0),
            first_high: min(1),
        }
    }
}

/// Puts the rank's [`ScanRanksHook`] into its world.
pub(super) fn prepare(world: &mut World, comm: Rc<dyn Communicator>, local: &LocalPoints) {
    let owned_global = local
        .global
        .iter()
        .zip(&local.layer)
        .map(|(&g, &layer)| (layer == 0).then_some(u64::from(g)))
        .collect();
    world.insert_non_send(ScanRanksHook(Box::new(Ranks { comm, owned_global })));
}
