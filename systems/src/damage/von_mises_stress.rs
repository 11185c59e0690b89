//! `Von Mises Stress` (DLR fork `src/damage/Peridigm_VonMisesStressDamageModel.cpp`): a bond
//! is damaged by the von Mises stress σ_b the material computed for it
//! (`Bond_Von_Mises_Stress`, see [`super::bond_level`]).
//!
//! With r = σ_b/σ_c (σ_c the `Critical Von Mises Stress`), `Threshold Damage` r_t (0.99) and
//! `Critical Damage` r_c (1.0): d̃ = 1 if r ≥ r_c, 0 if r ≤ r_t, else (r − r_t)/(r_c − r_t),
//! and d_ij ← max(d_ij, d̃) (non-decreasing). Then, per point,
//! `Broken_Bond_Volume_Averaged` = Σ_j d_ij ω(|y_ij|, δ) J_j V_j / m₀ and `Flying_Point_Flag` =
//! 1 where that exceeds `Critical Damage To Neglect Material Point` (0.95), −1 elsewhere. The
//! fork's model does not write `Damage`; this build reports its usual point damage for these
//! blocks (see [`super::point_damage`]).
use bevy_ecs::prelude::*;
use components::bonds::{BondDamage, BondFamily};
use components::point::{Kinematics, PointData};

use super::bond_level::{fields, volume_average};
use super::{BlockDamageModels, DamageModel};
use crate::influence::InfluenceFunction;
use crate::material::state::MaterialState;
use crate::par;

/// Parameters of one `Von Mises Stress` model.
#[derive(Debug, Clone)]
pub struct VonMisesStressParams {
    /// `Critical Von Mises Stress` σ_c.
    pub critical_von_mises_stress: f64,
    /// `Critical Damage` r_c (default 1.0).
    pub critical_damage: f64,
    /// `Threshold Damage` r_t (default 0.99).
    pub threshold_damage: f64,
    /// `Critical Damage To Neglect Material Point` (default 0.95).
    pub neglect_point: f64,
    /// The deck's influence function (the fork weights the average with it).
    pub influence: InfluenceFunction,
}

impl VonMisesStressParams {
    /// The damage d̃ a bond of von Mises stress `sigma` reaches (before the max with its past).
    pub fn bond_damage(&self, sigma: f64) -> f64 {
        let r = sigma / self.critical_von_mises_stress;
        if r >= self.critical_damage {
            1.0
        } else if r <= self.threshold_damage {
            0.0
        } else {
            (r - self.threshold_damage) / (self.critical_damage - self.threshold_damage)
        }
    }
}

/// Damage phase: the bonds of `Von Mises Stress` blocks.
pub fn break_bonds_von_mises_stress(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    models: Res<BlockDamageModels>,
    mut state: ResMut<MaterialState>,
    mut damage: ResMut<BondDamage>,
) {
    if !models
        .0
        .iter()
        .any(|m| matches!(m, DamageModel::VonMisesStress(_)))
    {
        return;
    }
    let Some(f) = fields(&mut state) else { return };
    let params = |i: usize| match &models.0[points.block[i] as usize] {
        DamageModel::VonMisesStress(p) => Some(p),
        _ => None,
    };
    // Per point: (Broken_Bond_Volume_Averaged, Flying_Point_Flag) of NP1.
    let mut out: Vec<[f64; 2]> = (0..points.len())
        .map(|i| [f.broken_bond_volume_averaged.1[i], f.flying_point[i]])
        .collect();
    let y = &kin.current;
    par::for_each_point_and_family_mut(&bonds.offsets, &mut out, &mut damage.np1, |i, o, d| {
        let Some(p) = params(i) else { return };
        let first = bonds.offsets[i];
        for (k, d) in d.iter_mut().enumerate() {
            *d = d.max(p.bond_damage(f.von_mises[first + k]));
        }
        let avg = volume_average(
            &bonds,
            &points,
            y,
            &p.influence,
            f.jacobian_n,
            f.undamaged_weighted_volume[i],
            d,
            i,
        );
        *o = [avg, if avg > p.neglect_point { 1.0 } else { -1.0 }];
    });
    for (i, o) in out.iter().enumerate() {
        if params(i).is_some() {
            f.broken_bond_volume_averaged.1[i] = o[0];
            f.flying_point[i] = o[1];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> VonMisesStressParams {
        VonMisesStressParams {
            critical_von_mises_stress: 250.0e6,
            critical_damage: 1.0,
            threshold_damage: 0.99,
            neglect_point: 0.95,
            influence: InfluenceFunction::One,
        }
    }

    #[test]
    fn bond_damage_ramps_from_threshold_to_critical_stress() {
        let p = params();
        // r ≤ 0.99: intact; r ≥ 1: broken; between: linear (hand values).
        assert_eq!(p.bond_damage(0.99 * 250.0e6), 0.0);
        assert_eq!(p.bond_damage(200.0e6), 0.0);
        assert_eq!(p.bond_damage(250.0e6), 1.0);
        assert_eq!(p.bond_damage(300.0e6), 1.0);
        // σ = 248.75 MPa: r = 0.995, d = 0.005/0.01 = 0.5.
        assert!((p.bond_damage(248.75e6) - 0.5).abs() < 1e-10);
        // σ = 248.0 MPa: r = 0.992, d = 0.2.
        assert!((p.bond_damage(248.0e6) - 0.2).abs() < 1e-10);
        // A wider ramp: r_t = 0.5, r_c = 0.9; σ = 175 MPa → r = 0.7 → d = 0.5.
        let wide = VonMisesStressParams {
            threshold_damage: 0.5,
            critical_damage: 0.9,
            ..params()
        };
        assert!((wide.bond_damage(175.0e6) - 0.5).abs() < 1e-10);
        assert_eq!(wide.bond_damage(225.0e6), 1.0);
    }

    /// Three points in a row, two bonds at the middle one: σ_b = 248.75 MPa on one (d = ½),
    /// 251 MPa on the other (d = 1); damage never heals when the stress drops; the volume
    /// average is Σ d ω J V / m₀ and the flag goes up once it passes 0.95.
    #[test]
    fn system_breaks_bonds_at_the_formula_stress_and_averages_by_volume() {
        use crate::damage::bond_level::{
            BOND_VON_MISES_STRESS, BROKEN_BOND_VOLUME_AVERAGED, FLYING_POINT_FLAG,
            JACOBIAN_DETERMINANT, UNDAMAGED_WEIGHTED_VOLUME, initialize_bond_level_damage,
        };
        use components::DVec3;
        let x = vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0];
        let bonds = BondFamily::from_lists(&[vec![1], vec![0, 2], vec![1]], &x);
        let mut world = World::new();
        let points = PointData {
            reference: x.clone(),
            volume: vec![1.0, 1.0, 3.0],
            horizon: vec![1.5; 3],
            block: vec![0; 3],
            density: vec![1.0; 3],
            global_id: vec![0, 1, 2],
        };
        world.insert_resource(points);
        world.insert_resource(Kinematics::at_rest(&x));
        world.insert_resource(bonds);
        world.insert_resource(BlockDamageModels(vec![DamageModel::VonMisesStress(
            params(),
        )]));
        world.insert_resource(MaterialState::default());
        world.insert_resource(BondDamage {
            n: vec![0.0; 4],
            np1: vec![0.0; 4],
            binary: Vec::new(),
        });
        world
            .run_system_cached(initialize_bond_level_damage)
            .unwrap();
        {
            let mut s = world.resource_mut::<MaterialState>();
            // Bond order: 0→1 | 1→0, 1→2 | 2→1.
            s.constant_mut(BOND_VON_MISES_STRESS)
                .copy_from_slice(&[100.0e6, 248.75e6, 251.0e6, 0.0]);
            s.constant_mut(UNDAMAGED_WEIGHTED_VOLUME)
                .copy_from_slice(&[1.0, 4.0, 1.0]);
            s.two_step_mut(JACOBIAN_DETERMINANT).1.fill(1.0);
            s.accept_step_of(JACOBIAN_DETERMINANT);
        }
        world
            .run_system_cached(break_bonds_von_mises_stress)
            .unwrap();
        let d = world.resource::<BondDamage>().np1.clone();
        assert!((d[1] - 0.5).abs() < 1e-10 && d[2] == 1.0 && d[0] == 0.0 && d[3] == 0.0);
        let s = world.resource::<MaterialState>();
        // Point 1: (½·1·1·1 + 1·1·1·3)/4 = 0.875 ≤ 0.95: not flying.
        let bbva = s.current(BROKEN_BOND_VOLUME_AVERAGED);
        assert!((bbva[1] - 0.875).abs() < 1e-10, "{bbva:?}");
        assert_eq!(s.current(FLYING_POINT_FLAG)[1], -1.0);
        // The stress drops: the damage stays (d_NP1 starts from the accepted d_N).
        {
            let mut bd = world.resource_mut::<BondDamage>();
            let np1 = bd.np1.clone();
            bd.n.copy_from_slice(&np1);
            let mut s = world.resource_mut::<MaterialState>();
            s.constant_mut(BOND_VON_MISES_STRESS).fill(0.0);
            // The first bond now reaches 249.75 MPa: r = 0.999, d = 0.9 → average
            // (0.9 + 3)/4 = 0.975 > 0.95.
            s.constant_mut(BOND_VON_MISES_STRESS)[1] = 249.75e6;
        }
        world
            .run_system_cached(break_bonds_von_mises_stress)
            .unwrap();
        let d = world.resource::<BondDamage>().np1.clone();
        assert!((d[1] - 0.9).abs() < 1e-10 && d[2] == 1.0, "{d:?}");
        let s = world.resource::<MaterialState>();
        assert!((s.current(BROKEN_BOND_VOLUME_AVERAGED)[1] - 0.975).abs() < 1e-10);
        assert_eq!(s.current(FLYING_POINT_FLAG)[1], 1.0);
    }
}
