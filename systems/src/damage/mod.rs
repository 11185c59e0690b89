//! Damage models: which blocks break bonds, and the point `Damage` they report.
//!
//! Damage runs first in every model evaluation, on the current positions, so a bond broken in a
//! step carries no force in that same step (spec §4, §7.1). Bond damage lives in the owner's
//! bond list; the two copies of a physical bond break independently (spec §4, Appendix A.3).
//!
//! The damage phase is a chain of systems (`schedule.rs`): [`begin_damage`] starts every bond
//! from the last accepted damage (d^{NP1} ← d^N: broken bonds stay broken), each model then
//! breaks the bonds of its own points (one module per model), `Interface Aware` disconnects
//! rank-deficient points, and [`point_damage`] turns bond damage into the `Damage` output.
use bevy_ecs::prelude::*;
use components::bonds::{BondDamage, BondFamily};
use components::point::PointData;

pub mod bond_level;
pub mod critical_energy;
pub mod critical_energy_correspondence;
pub mod critical_stretch;
pub mod energy_release;
pub mod initial_damage;
pub mod interface_aware;
pub mod johnson_cook;
pub mod time_dependent_critical_stretch;
pub mod von_mises_stress;

use crate::par;

/// Every damage model name Peridigm (and the DLR fork) knows, for did-you-mean messages.
pub const PERIDIGM_DAMAGE_MODELS: &[&str] = &[
    "Critical Stretch",
    "Interface Aware",
    "Time Dependent Critical Stretch",
    "Initial Damage",
    "Johnson Cook",
    "Von Mises Stress",
    "Critical Energy",
    "Critical Energy Correspondence",
];

/// The damage models this build implements.
pub const SUPPORTED_DAMAGE_MODELS: &[&str] = &[
    "Critical Stretch",
    "Time Dependent Critical Stretch",
    "Interface Aware",
    "Initial Damage",
    "Critical Energy",
    "Johnson Cook",
    "Von Mises Stress",
    "Critical Energy Correspondence",
];

/// The damage model of one block.
#[derive(Debug, Clone)]
pub enum DamageModel {
    /// No damage: bonds never break.
    None,
    /// `Critical Stretch` (spec §4.1).
    CriticalStretch(critical_stretch::CriticalStretchParams),
    /// `Time Dependent Critical Stretch`: s_c = f(t) (spec §4.3).
    TimeDependentCriticalStretch(crate::function::Function),
    /// `Interface Aware`: critical stretch across blocks plus the rank-deficiency check
    /// (spec §4.4).
    InterfaceAware(critical_stretch::CriticalStretchParams),
    /// `Critical Energy` (DLR fork, spec §4.7).
    CriticalEnergy(critical_energy::CriticalEnergyParams),
    /// `Initial Damage`: bonds cut by its filters start broken; nothing breaks later (spec §4.2).
    InitialDamage,
    /// `Von Mises Stress` (DLR fork): bonds break by the material's bond von Mises stress.
    VonMisesStress(von_mises_stress::VonMisesStressParams),
    /// `Johnson Cook` (DLR fork): bonds break by accumulated bond plastic strain.
    JohnsonCook(johnson_cook::JohnsonCookParams),
    /// `Critical Energy Correspondence` (DLR fork): bond energies from the correspondence stress.
    CriticalEnergyCorrespondence(
        critical_energy_correspondence::CriticalEnergyCorrespondenceParams,
    ),
}

impl DamageModel {
    /// The model with the deck's influence function, which the stress-based models weight
    /// their volume averages with (it is read after the damage models).
    pub fn with_influence(mut self, f: &crate::influence::InfluenceFunction) -> Self {
        match &mut self {
            DamageModel::VonMisesStress(p) => p.influence = f.clone(),
            DamageModel::JohnsonCook(p) => p.influence = f.clone(),
            _ => {}
        }
        self
    }
}

/// The damage model of every block, indexed by block index.
#[derive(Resource, Debug, Default, Clone)]
pub struct BlockDamageModels(pub Vec<DamageModel>);

/// Point damage D_i (the `Damage` output), NP1.
#[derive(Resource, Debug, Default, Clone)]
pub struct PointDamage(pub Vec<f64>);

/// How the bonds of a point are weighted in its `Damage`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DamageWeighting {
    /// D_i = Σ_j d_ij / N_i: Peridigm's `Critical Stretch` (spec §4).
    #[default]
    Count,
    /// D_i = Σ_j d_ij V_j / Σ_j V_j: the DLR fork's `calculateDamageIndex` (spec §4).
    Volume,
}

/// How `Damage` is reported: the weighting of each block and the bonds that bond filters
/// removed but the user asked to see (`Show As Damage`).
#[derive(Resource, Debug, Default, Clone)]
pub struct DamageDisplay {
    /// Weighting per block (empty: `Count` everywhere).
    pub weighting: Vec<DamageWeighting>,
    /// Per point, the count and the neighbour volume of filtered bonds shown as broken
    /// (empty: none).
    pub precrack: Vec<[f64; 2]>,
}

impl DamageDisplay {
    fn weighting_of(&self, block: u32) -> DamageWeighting {
        self.weighting
            .get(block as usize)
            .copied()
            .unwrap_or_default()
    }
}

/// Damage phase, first system: every bond starts from the last accepted damage.
pub fn begin_damage(mut damage: ResMut<BondDamage>) {
    let damage = &mut *damage;
    // Without d^N (the compact layout, `material::pair_force::compact`) NP1 already holds it.
    if !damage.n.is_empty() {
        crate::par::copy(&mut damage.np1, &damage.n);
    }
}

/// D_i of one point: broken bonds (weight 1 or V_j) plus the filtered bonds shown as broken,
/// over all of them; 0 for a point without bonds.
pub fn damage_of_point<D: components::binary_damage::DamageValue>(
    bonds: &BondFamily,
    d: &[D],
    volume: &[f64],
    weighting: DamageWeighting,
    precrack: [f64; 2],
    i: usize,
) -> f64 {
    let r = bonds.range(i);
    let (broken, total) = match weighting {
        DamageWeighting::Count => (
            d[r.clone()].iter().map(|x| x.value()).sum::<f64>(),
            r.len() as f64,
        ),
        DamageWeighting::Volume => {
            let (mut broken, mut total) = (0.0, 0.0);
            for b in r {
                let v = volume[bonds.neighbors[b] as usize];
                broken += d[b].value() * v;
                total += v;
            }
            (broken, total)
        }
    };
    let shown = match weighting {
        DamageWeighting::Count => precrack[0],
        DamageWeighting::Volume => precrack[1],
    };
    if total + shown == 0.0 {
        0.0
    } else {
        (broken + shown) / (total + shown)
    }
}

/// Damage phase, last system: D_i of every point.
pub fn point_damage(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    damage: Res<BondDamage>,
    display: Res<DamageDisplay>,
    mut point: ResMut<PointDamage>,
) {
    point.0.resize(points.len(), 0.0);
    // The compact layout's one byte per bond reads as the same f64 (`binary_damage`).
    components::with_storage!(damage.np1_storage(), |d| {
        par::fill_per_point(&mut point.0, |i| {
            let pre = display.precrack.get(i).copied().unwrap_or([0.0; 2]);
            damage_of_point(
                &bonds,
                d,
                &points.volume,
                display.weighting_of(points.block[i]),
                pre,
                i,
            )
        })
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use components::DVec3;

    #[test]
    fn count_and_volume_weighting_differ_and_precracks_count_as_broken() {
        let x = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let bonds = BondFamily::from_lists(&[vec![1, 2], vec![0], vec![0]], &x);
        let volume = [1.0, 1.0, 3.0];
        let d = [1.0, 0.0, 0.0, 0.0];
        let count = damage_of_point(&bonds, &d, &volume, DamageWeighting::Count, [0.0; 2], 0);
        assert_eq!(count, 0.5);
        let vol = damage_of_point(&bonds, &d, &volume, DamageWeighting::Volume, [0.0; 2], 0);
        assert_eq!(vol, 0.25);
        // One byte per bond (the compact layout) gives the same bits.
        let bytes = [1u8, 0, 0, 0];
        for w in [DamageWeighting::Count, DamageWeighting::Volume] {
            let (a, b) = (
                damage_of_point(&bonds, &bytes, &volume, w, [2.0, 2.0], 0),
                damage_of_point(&bonds, &d, &volume, w, [2.0, 2.0], 0),
            );
            assert_eq!(a.to_bits(), b.to_bits());
        }
        // Two filtered bonds (neighbour volume 2 in all) shown as broken.
        let shown = damage_of_point(&bonds, &d, &volume, DamageWeighting::Count, [2.0, 2.0], 0);
        assert_eq!(shown, 0.75);
        let shown = damage_of_point(&bonds, &d, &volume, DamageWeighting::Volume, [2.0, 2.0], 0);
        assert_eq!(shown, 0.5);
        // A point whose every bond was filtered still shows full damage.
        let lone = BondFamily::from_lists(&[vec![], vec![], vec![]], &x);
        let none: &[f64] = &[];
        let d = damage_of_point(&lone, none, &volume, DamageWeighting::Count, [3.0, 5.0], 0);
        assert_eq!(d, 1.0);
        let d = damage_of_point(&lone, none, &volume, DamageWeighting::Count, [0.0; 2], 0);
        assert_eq!(d, 0.0);
    }
}
