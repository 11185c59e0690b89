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
///
/// Only outputs and restart files read D_i, so an evaluation leaves it to them
/// ([`point_damage_values`] forms it from the bond damage when asked) instead of summing every
/// bond of every point at every step (6 % of disk_impact's steps). Where a `Johnson Cook`
/// model writes its own points' D_i after the sum, the sum is formed at every evaluation as
/// before. The values are the same either way: the bond damage does not change between an
/// evaluation and the next reader (accepting a step copies d^NP1 into d^N).
#[derive(Resource, Debug, Default, Clone)]
pub struct PointDamage {
    /// D_i of every point, unless `deferred`.
    pub values: Vec<f64>,
    /// The last evaluation left D_i to its readers.
    pub deferred: bool,
}

impl PointDamage {
    /// The stored values (a restart state's, the initial zeros, or an eager evaluation's).
    pub fn stored(values: Vec<f64>) -> Self {
        PointDamage {
            values,
            deferred: false,
        }
    }
}

/// D_i of every point of `world` (see [`PointDamage`]): the stored values, or the sum over
/// the bond damage now where the last evaluation deferred it.
pub fn point_damage_values(world: &World) -> Vec<f64> {
    let Some(point) = world.get_resource::<PointDamage>() else {
        return Vec::new();
    };
    if !point.deferred {
        return point.values.clone();
    }
    let points = world.resource::<PointData>();
    let mut values = vec![0.0; points.len()];
    let default_display = DamageDisplay::default();
    let display = world
        .get_resource::<DamageDisplay>()
        .unwrap_or(&default_display);
    fill_point_damage(
        points,
        world.resource::<BondFamily>(),
        world.resource::<BondDamage>(),
        display,
        &mut values,
    );
    values
}

/// D_i of every point into `out`.
fn fill_point_damage(
    points: &PointData,
    bonds: &BondFamily,
    damage: &BondDamage,
    display: &DamageDisplay,
    out: &mut [f64],
) {
    // The compact layout's one byte per bond reads as the same f64 (`binary_damage`).
    components::with_storage!(damage.np1_storage(), |d| {
        par::fill_per_point(out, |i| {
            let pre = display.precrack.get(i).copied().unwrap_or([0.0; 2]);
            damage_of_point(
                bonds,
                d,
                &points.volume,
                display.weighting_of(points.block[i]),
                pre,
                i,
            )
        })
    });
}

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

/// Damage phase, last system: D_i of every point, or (no `Johnson Cook` model) a note that its
/// readers form it (see [`PointDamage`]).
pub fn point_damage(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    damage: Res<BondDamage>,
    display: Res<DamageDisplay>,
    models: Option<Res<BlockDamageModels>>,
    mut point: ResMut<PointDamage>,
) {
    let johnson_cook = models.is_some_and(|m| johnson_cook::any_johnson_cook(&m));
    if !johnson_cook {
        if !point.deferred {
            point.deferred = true;
        }
        return;
    }
    let point = &mut *point;
    point.deferred = false;
    point.values.resize(points.len(), 0.0);
    fill_point_damage(&points, &bonds, &damage, &display, &mut point.values);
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

    /// Without a Johnson Cook model the evaluation defers D_i and its readers get the sum the
    /// evaluation would have formed (the same bits, count and volume weighting, a precrack
    /// shown as broken); with one it is formed at the evaluation as before.
    #[test]
    fn deferred_point_damage_reads_as_the_evaluations_sum() {
        let x = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let bonds = BondFamily::from_lists(&[vec![1, 2, 3], vec![0], vec![0], vec![0]], &x);
        let points = PointData {
            reference: x.clone(),
            volume: vec![1.0, 2.0, 3.0, 0.5],
            block: vec![0, 0, 1, 1],
            global_id: (0..4).collect(),
            horizon: vec![1.5; 4],
            density: vec![1.0; 4],
        };
        let display = DamageDisplay {
            weighting: vec![DamageWeighting::Count, DamageWeighting::Volume],
            precrack: vec![[1.0, 2.0], [0.0; 2], [0.0; 2], [0.0; 2]],
        };
        let np1 = vec![1.0, 0.0, 1.0, 0.0, 1.0, 0.0];
        let expected: Vec<f64> = (0..4)
            .map(|i| {
                damage_of_point(
                    &bonds,
                    &np1,
                    &points.volume,
                    display.weighting_of(points.block[i]),
                    display.precrack[i],
                    i,
                )
            })
            .collect();
        let mut world = World::new();
        world.insert_resource(points);
        world.insert_resource(bonds);
        world.insert_resource(BondDamage {
            n: np1.clone(),
            np1,
            binary: Vec::new(),
        });
        world.insert_resource(display);
        world.insert_resource(BlockDamageModels(vec![DamageModel::None; 2]));
        world.insert_resource(PointDamage::stored(vec![0.0; 4]));
        assert_eq!(
            point_damage_values(&world),
            vec![0.0; 4],
            "before an evaluation"
        );
        world.run_system_cached(point_damage).unwrap();
        let point = world.resource::<PointDamage>();
        assert!(point.deferred);
        assert_eq!(point_damage_values(&world), expected);
        assert_eq!(
            expected[0], 0.75,
            "2 of 3 bonds and the precrack: {expected:?}"
        );
    }
}
