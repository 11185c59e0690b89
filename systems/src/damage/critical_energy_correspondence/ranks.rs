//! What a distributed run (docs/MPI.md) lends `Critical Energy Correspondence` at the three
//! places where a rank's own points do not decide the serial result:
//!
//! 1. a bond's energy reads A_j = P K⁻¹ of its far end at the current positions, which j
//!    computes from its own family: the owners' tensors replace the ghosts' after they are
//!    computed ([`CecRanks::exchange_tensors`]), so a ghost's tensor is the owner's whatever
//!    the rank holds of its family;
//! 2. the fork stops a whole block at its first point (in the block's order, the global one)
//!    whose count passes `Stable Bond Difference` (PeriHub/Peridigm
//!    `Peridigm_EnergyReleaseDamageCorrepondenceModel.cpp`, `computeDamage`'s `break` out of
//!    the point loop): the first such point over all ranks ([`CecRanks::reset_from`]);
//! 3. the detached-node search repeats sweeps until nothing changes: each rank sweeps its
//!    owned points to a fixed point, then the ghosts' flags come from their owners
//!    ([`CecRanks::exchange_detached`]), until no rank's ghost flag changed.
//!
//! The serial run has no [`CecRanksHook`] and none of this runs.

/// The collective operations of one rank (every rank calls each of them the same number of
/// times, in the same order).
pub trait CecRanks {
    /// Whether local point `i` is owned by this rank.
    fn owned(&self, i: usize) -> bool;
    /// The ghosts' (F, A) from their owners.
    fn exchange_tensors(&self, tensors: &mut [[crate::material::correspondence::Tensor; 2]]);
    /// Per block, from this rank's first owned stopped point (local index, `None` if none):
    /// the first local index of the points after the block's first stopped point over all
    /// ranks (the points the fork does not reach), `None` where no rank stopped.
    fn reset_from(&self, first_stopped: &[Option<usize>]) -> Vec<Option<usize>>;
    /// The ghosts' `Detached_Nodes` from their owners; whether any ghost flag changed on any
    /// rank.
    fn exchange_detached(&self, detached: &mut [f64]) -> bool;
}

/// A rank's [`CecRanks`] (a non-send resource of a distributed run's world).
pub struct CecRanksHook(pub Box<dyn CecRanks>);
