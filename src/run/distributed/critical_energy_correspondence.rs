//! The DLR fork's `Critical Energy Correspondence` damage on several ranks (docs/MPI.md,
//! "Critical Energy Correspondence"): the rank's [`CecRanks`] for
//! `systems::damage::critical_energy_correspondence`, which calls it where the serial result
//! is not decided by a rank's own points (PeriHub/Peridigm
//! `src/damage/Peridigm_EnergyReleaseDamageCorrepondenceModel.cpp`):
//!
//! * the far end's correspondence tensor A_j = P K⁻¹ at the current positions: each owner's
//!   (F, A) replace the ghosts' (18 values a ghost, one message per neighbouring rank);
//! * `Stable Bond Difference`: the fork leaves its point loop at the block's first point past
//!   it, so every later point of the block keeps its state of step N; that point is the
//!   smallest global index over the ranks' owned stopped points (an all-gather of one value a
//!   block);
//! * `Detached Nodes Check`: the fork repeats its sweep until nothing changes. A point is
//!   detached when its shape tensor over its unbroken bonds is singular, and a bond breaks when
//!   its point or its far end is detached: a monotone rule (a bond once broken stays broken, a
//!   shape tensor loses terms), so the sweeps reach the same fixed point in any order, and
//!   each rank sweeps its owned points, takes its ghosts' flags from their owners and sweeps
//!   again until no rank's ghost changed.
//!
//! The ranks hold a second ghost layer with families (as for `Critical Energy`), so that a
//! layer-1 point's bond to its far end finds the reverse bond's influence ω(ζ, δ_j).
use std::rc::Rc;

use bevy_ecs::prelude::*;
use systems::damage::critical_energy_correspondence::ranks::{CecRanks, CecRanksHook};
use systems::material::correspondence::Tensor;

use crate::parallel::comm::{Communicator, exchange_packed, exchange_scalars};
use crate::parallel::ghosts::{ExchangePlan, LocalPoints};

/// One rank's side of the model's collectives.
struct Ranks {
    comm: Rc<dyn Communicator>,
    plan: Rc<ExchangePlan>,
    /// Global index of every local point (ascending).
    global: Vec<u32>,
    /// Per local point: owned by this rank.
    owned: Vec<bool>,
}

impl CecRanks for Ranks {
    fn owned(&self, i: usize) -> bool {
        self.owned[i]
    }

    fn exchange_tensors(&self, tensors: &mut [[Tensor; 2]]) {
        exchange_packed(
            &*self.comm,
            &self.plan,
            18,
            tensors,
            |t, l, out| out.extend(t[l].iter().flatten()),
            |t, l, v| {
                for (k, x) in t[l].iter_mut().flatten().enumerate() {
                    *x = v[k];
                }
            },
        );
    }

    fn reset_from(&self, first_stopped: &[Option<usize>]) -> Vec<Option<usize>> {
        let mine: Vec<f64> = first_stopped
            .iter()
            .map(|f| f.map_or(f64::INFINITY, |l| f64::from(self.global[l])))
            .collect();
        let all = self.comm.all_gather(&mine);
        (0..first_stopped.len())
            .map(|blk| {
                let first = all
                    .iter()
                    .skip(blk)
                    .step_by(first_stopped.len())
                    .copied()
                    .fold(f64::INFINITY, f64::min);
                // The local points after it (local order is global order).
                first
                    .is_finite()
                    .then(|| self.global.partition_point(|&g| f64::from(g) <= first))
            })
            .collect()
    }

    fn exchange_detached(&self, detached: &mut [f64]) -> bool {
        let before = detached.to_vec();
        exchange_scalars(&*self.comm, &self.plan, &mut [detached]);
        let changed = detached
            .iter()
            .zip(&before)
            .any(|(a, b)| a.to_bits() != b.to_bits());
        self.comm.all_max(f64::from(u8::from(changed))) > 0.0
    }
}

/// Puts the rank's [`CecRanksHook`] into its world.
pub(super) fn prepare(
    world: &mut World,
    comm: Rc<dyn Communicator>,
    plan: Rc<ExchangePlan>,
    local: &LocalPoints,
) {
    world.insert_non_send(CecRanksHook(Box::new(Ranks {
        comm,
        plan,
        global: local.global.clone(),
        owned: local.layer.iter().map(|&l| l == 0).collect(),
    })));
}
