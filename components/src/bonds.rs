//! Bond families as CSR tables (spec §0: full, directed neighbour lists).
//!
//! Bond `b` in `offsets[i]..offsets[i+1]` is the bond i → `neighbors[b]`, stored in i's list.
//! A physical bond appears once in each of its end points' lists, and each copy has its own bond
//! data (damage), exactly as Peridigm stores it. With different horizons a family can be
//! asymmetric (j ∈ H_i but i ∉ H_j), so [`BondFamily::reverse`] may be absent for a bond, and
//! [`BondFamily::incoming`] lists the bonds k → i that i does not hold itself.
use bevy_ecs::prelude::*;

/// Marker for a bond that has no copy in the other point's list.
pub const NO_REVERSE: u32 = u32::MAX;

/// The bond families of all points, in CSR form.
#[derive(Resource, Debug, Default, Clone)]
pub struct BondFamily {
    /// `offsets[i]..offsets[i+1]` are the bonds of point i; `offsets.len() == n_points + 1`.
    pub offsets: Vec<usize>,
    /// Neighbour point index of each bond, ascending within a family.
    pub neighbors: Vec<u32>,
    /// Reference bond length ζ = |X_j − X_i| of each bond.
    pub length: Vec<f64>,
    /// For bond i → j, the index of bond j → i in j's list, or [`NO_REVERSE`].
    pub reverse: Vec<u32>,
    /// CSR offsets of [`BondFamily::incoming_bonds`] per point.
    pub incoming_offsets: Vec<usize>,
    /// For point i, the bonds k → i (indices into the bond arrays) whose owner k is not in
    /// i's own family. Empty when all families are symmetric.
    pub incoming_bonds: Vec<u32>,
    /// Partial volumes, when `Compute Element-Horizon Intersections` is on.
    pub partial: Option<PartialVolumes>,
}

/// Element-horizon intersection volumes (Peridigm's `Neighbor_Volume`), computed once at setup.
#[derive(Debug, Default, Clone)]
pub struct PartialVolumes {
    /// Per bond i → j: the volume of j's element inside i's horizon.
    pub neighbor: Vec<f64>,
}

impl PartialVolumes {
    /// Per bond i → j, the volume of i's own element inside j's horizon (Peridigm's per-bond
    /// `Self_Volume`, which weighs the reaction a bond puts on its neighbour): the partial
    /// volume of the reverse bond j → i, or 0 when j's horizon does not reach i's element.
    pub fn self_volume(&self, reverse: &[u32], b: usize) -> f64 {
        match reverse[b] {
            NO_REVERSE => 0.0,
            r => self.neighbor[r as usize],
        }
    }
}

impl BondFamily {
    /// Builds the table from per-point neighbour lists (each sorted ascending) and the
    /// reference positions, computing lengths, reverse bonds and incoming-only bonds.
    pub fn from_lists(lists: &[Vec<u32>], reference: &[glam::DVec3]) -> Self {
        let n = lists.len();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        for l in lists {
            offsets.push(offsets.last().copied().unwrap_or(0) + l.len());
        }
        let neighbors: Vec<u32> = lists.iter().flatten().copied().collect();
        let mut length = Vec::with_capacity(neighbors.len());
        for (i, l) in lists.iter().enumerate() {
            for &j in l {
                length.push((reference[j as usize] - reference[i]).length());
            }
        }
        let mut reverse = vec![NO_REVERSE; neighbors.len()];
        let mut incoming: Vec<Vec<u32>> = vec![Vec::new(); n];
        for i in 0..n {
            for b in offsets[i]..offsets[i + 1] {
                let j = neighbors[b] as usize;
                let theirs = &neighbors[offsets[j]..offsets[j + 1]];
                match theirs.binary_search(&(i as u32)) {
                    Ok(k) => reverse[b] = (offsets[j] + k) as u32,
                    Err(_) => incoming[j].push(b as u32),
                }
            }
        }
        let mut incoming_offsets = Vec::with_capacity(n + 1);
        incoming_offsets.push(0);
        for l in &incoming {
            incoming_offsets.push(incoming_offsets.last().copied().unwrap_or(0) + l.len());
        }
        BondFamily {
            offsets,
            neighbors,
            length,
            reverse,
            incoming_offsets,
            incoming_bonds: incoming.into_iter().flatten().collect(),
            partial: None,
        }
    }

    /// Number of points.
    pub fn n_points(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Total number of (directed) bonds.
    pub fn n_bonds(&self) -> usize {
        self.neighbors.len()
    }

    /// Bond index range of point `i`.
    #[inline]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// Number of bonds of point `i` (`Number_Of_Neighbors`).
    #[inline]
    pub fn count(&self, i: usize) -> usize {
        self.offsets[i + 1] - self.offsets[i]
    }

    /// The incoming-only bonds k → i of point `i`.
    #[inline]
    pub fn incoming(&self, i: usize) -> &[u32] {
        &self.incoming_bonds[self.incoming_offsets[i]..self.incoming_offsets[i + 1]]
    }

    /// The volume bond `b` integrates over: its partial volume when intersections were computed,
    /// else the neighbour's whole volume.
    #[inline]
    pub fn neighbor_volume(&self, b: usize, volume: &[f64]) -> f64 {
        match &self.partial {
            Some(p) => p.neighbor[b],
            None => volume[self.neighbors[b] as usize],
        }
    }

    /// The owner point of bond `b` (binary search over the offsets).
    pub fn owner(&self, b: usize) -> usize {
        self.offsets.partition_point(|&o| o <= b) - 1
    }
}

/// Per-bond damage d (0 intact, 1 broken) in state N and NP1 (spec §4, §7.2).
#[derive(Resource, Debug, Default, Clone)]
pub struct BondDamage {
    /// Damage at the last converged step.
    pub n: Vec<f64>,
    /// Damage being computed for the current step.
    pub np1: Vec<f64>,
    /// Damage being computed for the current step as one byte per bond (0 or 1) where damage
    /// is binary and updated in place (the compact layout); `n` and `np1` are then empty.
    /// Read through the accessors of [`crate::binary_damage`].
    pub binary: Vec<u8>,
}

impl BondDamage {
    /// All bonds intact.
    pub fn intact(n_bonds: usize) -> Self {
        BondDamage {
            n: vec![0.0; n_bonds],
            np1: vec![0.0; n_bonds],
            binary: Vec::new(),
        }
    }

    /// Accept the step: N ← NP1 (Peridigm swaps buffers, spec §7.2; Critical Stretch then
    /// copies N into NP1 at the next evaluation, so a copy is equivalent).
    /// Without N (the pair-force path's compact layout, which updates NP1 in place) there is
    /// nothing to copy.
    pub fn accept_step(&mut self) {
        if !self.n.is_empty() {
            self.n.copy_from_slice(&self.np1);
        }
    }
}

/// Per point: how many of the point's bonds broke in the current step (the DLR fork's
/// `Bond_Damage_Diff`, a NODE TWO_STEP field of `Peridigm_EnergyReleaseDamageCorrepondenceModel.cpp`).
/// Written by the damage evaluation; read by the fork's adaptive time step in `Verlet`.
#[derive(Resource, Debug, Default, Clone)]
pub struct BondDamageDiff(pub Vec<f64>);

/// Per-bond scalar force state t_ij written by materials and read by force assembly.
#[derive(Resource, Debug, Default, Clone)]
pub struct BondForces {
    /// Scalar force state of each directed bond (force density per unit volume², along M).
    pub t: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn from_lists_finds_reverse_and_incoming_bonds() {
        // Three points on a line; point 0 sees 1 and 2, 1 sees 0, 2 sees nobody (asymmetric).
        let x = [DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        let f = BondFamily::from_lists(&[vec![1, 2], vec![0], vec![]], &x);
        assert_eq!(f.offsets, vec![0, 2, 3, 3]);
        assert_eq!(f.reverse, vec![2, NO_REVERSE, 0]);
        assert_eq!(f.incoming(2), &[1]);
        assert_eq!(f.length, vec![1.0, 2.0, 1.0]);
        assert_eq!(f.owner(2), 1);
    }
}
