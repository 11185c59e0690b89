//! `Johnson Cook` (DLR fork `src/damage/Peridigm_JohnsonCookDamageModel.cpp`; Johnson & Cook
//! 1985, doi:10.1016/0013-7944(85)90052-9): a bond accumulates the damage parameter
//! D_ij += Δε̄ᵖ/ε_f with the failure strain ε_f = d₁ + d₂ exp(−d₃ η), where Δε̄ᵖ and η are the
//! bond's equivalent plastic strain increment and stress triaxiality that the material computed
//! (`Bond_Equivalent_Plastic_Strain`, `Bond_Stress_Triaxiality`, see [`super::bond_level`]).
//!
//! The fork evaluates damage before the material, after the step's N ↔ NP1 swap, so the last
//! increment is Δε̄ᵖ = ε̄ᵖ_N − ε̄ᵖ_NP1, and only a positive increment counts. D is capped at 1;
//! the bond damage is d_ij = (D − D_t)/(1 − D_t) above `Threshold Damage` D_t and 0 below.
//! `Critical Damage` D_c is only checked (D_t < D_c < 1); the fork never uses it otherwise.
//! Point `Damage` is Σ_j D_ij ω(|y_ij|, δ) J_j V_j / m₀ (the damage *parameter*, volume
//! averaged), `Broken_Bond_Volume_Averaged` the same with d_ij, and `Flying_Point_Flag` is 1
//! where the latter exceeds `Critical Damage To Neglect Material Point` (0.95).
use bevy_ecs::prelude::*;
use components::bonds::{BondDamage, BondFamily};
use components::point::{Kinematics, PointData};

use super::bond_level::{fields, volume_average};
use super::{BlockDamageModels, DamageModel, PointDamage};
use crate::influence::InfluenceFunction;
use crate::material::state::MaterialState;
use crate::par;

/// Parameters of one `Johnson Cook` model.
#[derive(Debug, Clone)]
pub struct JohnsonCookParams {
    /// `Damage Parameter 1`, `2`, `3`: d₁, d₂, d₃.
    pub d: [f64; 3],
    /// `Critical Damage` D_c (< 1, > D_t; checked only, as in the fork).
    pub critical_damage: f64,
    /// `Threshold Damage` D_t.
    pub threshold_damage: f64,
    /// `Critical Damage To Neglect Material Point` (default 0.95).
    pub neglect_point: f64,
    /// The deck's influence function (the fork weights the averages with it).
    pub influence: InfluenceFunction,
}

impl JohnsonCookParams {
    /// (D_NP1, d_ij) of a bond from its D_N, the plastic strains at N and NP1 (after the swap)
    /// and its triaxiality.
    pub fn update(&self, d_n: f64, eqps_n: f64, eqps_np1: f64, triaxiality: f64) -> (f64, f64) {
        let deqps = eqps_n - eqps_np1;
        let eps_f = self.d[0] + self.d[1] * (-self.d[2] * triaxiality).exp();
        let delta = deqps / eps_f;
        let mut d = d_n;
        if delta > 0.0 {
            d += delta;
        }
        if d >= 1.0 {
            d = 1.0;
        }
        let bond = if d > self.threshold_damage {
            (d - self.threshold_damage) / (1.0 - self.threshold_damage)
        } else {
            0.0
        };
        (d, bond)
    }
}

fn params_of(models: &BlockDamageModels, block: u32) -> Option<&JohnsonCookParams> {
    match &models.0[block as usize] {
        DamageModel::JohnsonCook(p) => Some(p),
        _ => None,
    }
}

pub(super) fn any_johnson_cook(models: &BlockDamageModels) -> bool {
    models
        .0
        .iter()
        .any(|m| matches!(m, DamageModel::JohnsonCook(_)))
}

/// Damage phase: the bonds of `Johnson Cook` blocks.
pub fn break_bonds_johnson_cook(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    models: Res<BlockDamageModels>,
    mut state: ResMut<MaterialState>,
    mut damage: ResMut<BondDamage>,
) {
    if !any_johnson_cook(&models) {
        return;
    }
    let Some(f) = fields(&mut state) else { return };
    let params = |i: usize| params_of(&models, points.block[i]);
    let mut out: Vec<[f64; 2]> = (0..points.len())
        .map(|i| [f.broken_bond_volume_averaged.1[i], f.flying_point[i]])
        .collect();
    let y = &kin.current;
    let (dp_n, dp_np1) = f.damage_parameter;
    par::for_each_point_and_families_mut(
        &bonds.offsets,
        &mut out,
        &mut damage.np1,
        dp_np1,
        |i, o, d, dp| {
            let Some(p) = params(i) else { return };
            let first = bonds.offsets[i];
            for k in 0..d.len() {
                let b = first + k;
                let (param, bond) = p.update(dp_n[b], f.eqps.0[b], f.eqps.1[b], f.triaxiality[b]);
                dp[k] = param;
                d[k] = bond;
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
        },
    );
    for (i, o) in out.iter().enumerate() {
        if params(i).is_some() {
            f.broken_bond_volume_averaged.1[i] = o[0];
            f.flying_point[i] = o[1];
        }
    }
}

/// After [`super::point_damage`]: `Damage` of `Johnson Cook` points is the volume-averaged
/// damage parameter, as the fork writes it.
pub fn johnson_cook_point_damage(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    models: Res<BlockDamageModels>,
    mut state: ResMut<MaterialState>,
    mut point: ResMut<PointDamage>,
) {
    if !any_johnson_cook(&models) {
        return;
    }
    let Some(f) = fields(&mut state) else { return };
    let dp = &*f.damage_parameter.1;
    let y = &kin.current;
    par::for_each_point_mut(&mut point.values, |i, out| {
        let Some(p) = params_of(&models, points.block[i]) else {
            return;
        };
        let r = bonds.range(i);
        *out = volume_average(
            &bonds,
            &points,
            y,
            &p.influence,
            f.jacobian_n,
            f.undamaged_weighted_volume[i],
            &dp[r],
            i,
        );
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::damage::bond_level::{
        BOND_DAMAGE_PARAMETER, BOND_EQUIVALENT_PLASTIC_STRAIN, BOND_STRESS_TRIAXIALITY,
        JACOBIAN_DETERMINANT, UNDAMAGED_WEIGHTED_VOLUME, initialize_bond_level_damage,
    };
    use components::DVec3;

    fn params() -> JohnsonCookParams {
        JohnsonCookParams {
            d: [0.1, 0.2, 1.5],
            critical_damage: 0.9,
            threshold_damage: 0.5,
            neglect_point: 0.95,
            influence: InfluenceFunction::One,
        }
    }

    #[test]
    fn failure_strain_and_threshold_follow_the_formula() {
        let p = params();
        // η = 1/3: ε_f = 0.1 + 0.2 e^{−0.5} = 0.221306131942526686…
        let eps_f = 0.1 + 0.2 * (-0.5f64).exp();
        assert!((eps_f - 0.221_306_131_942_526_7).abs() < 1e-15);
        // Δε̄ᵖ = 0.05 (N after the swap holds the newer value): D = 0.05/ε_f.
        let (d, bond) = p.update(0.0, 0.15, 0.10, 1.0 / 3.0);
        assert!((d - 0.225_931_380_938_803).abs() < 1e-10, "{d}");
        assert_eq!(bond, 0.0);
        // From D = 0.6: +0.05/ε_f → 0.825931…, d = (D − 0.5)/0.5.
        let (d, bond) = p.update(0.6, 0.15, 0.10, 1.0 / 3.0);
        assert!((d - 0.825_931_380_938_803).abs() < 1e-10);
        assert!((bond - 0.651_862_761_877_606_1).abs() < 1e-10);
        // Past 1 the parameter is capped and the bond fully broken.
        assert_eq!(p.update(0.9, 0.15, 0.10, 1.0 / 3.0), (1.0, 1.0));
        // A negative increment (elastic unloading) leaves D alone.
        assert_eq!(p.update(0.6, 0.10, 0.15, 1.0 / 3.0).0, 0.6);
    }

    /// Two points, one bond each way; ε̄ᵖ grows by 0.05 per step at η = 1/3: the bond breaks
    /// (d = 1) at the step where Σ Δε̄ᵖ/ε_f reaches 1, i.e. step ⌈ε_f/0.05⌉ = 5.
    #[test]
    fn bond_breaks_when_accumulated_plastic_strain_reaches_the_failure_strain() {
        let x = vec![DVec3::ZERO, DVec3::X];
        let bonds = BondFamily::from_lists(&[vec![1], vec![0]], &x);
        let mut world = World::new();
        let points = PointData {
            reference: x.clone(),
            volume: vec![2.0, 2.0],
            horizon: vec![1.5, 1.5],
            block: vec![0, 0],
            density: vec![1.0, 1.0],
            global_id: vec![0, 1],
        };
        world.insert_resource(points);
        world.insert_resource(Kinematics::at_rest(&x));
        world.insert_resource(bonds);
        world.insert_resource(BlockDamageModels(vec![DamageModel::JohnsonCook(params())]));
        world.insert_resource(MaterialState::default());
        world.insert_resource(BondDamage {
            n: vec![0.0; 2],
            np1: vec![0.0; 2],
            binary: Vec::new(),
        });
        world.insert_resource(PointDamage::stored(vec![0.0; 2]));
        world
            .run_system_cached(initialize_bond_level_damage)
            .unwrap();
        {
            let mut s = world.resource_mut::<MaterialState>();
            s.constant_mut(BOND_STRESS_TRIAXIALITY).fill(1.0 / 3.0);
            s.constant_mut(UNDAMAGED_WEIGHTED_VOLUME).fill(2.0);
            s.two_step_mut(JACOBIAN_DETERMINANT).1.fill(1.0);
            s.accept_step_of(JACOBIAN_DETERMINANT);
        }
        let eps_f = 0.1 + 0.2 * (-0.5f64).exp();
        let mut broken_at = None;
        for step in 1..=6 {
            {
                // The material's last step: ε̄ᵖ = 0.05·(step − 1) at N after the swap, the
                // value before it at NP1.
                let mut s = world.resource_mut::<MaterialState>();
                let (_, np1) = s.two_step_mut(BOND_EQUIVALENT_PLASTIC_STRAIN);
                np1.fill(0.05 * step as f64);
                s.accept_step_of(BOND_EQUIVALENT_PLASTIC_STRAIN);
                let (_, np1) = s.two_step_mut(BOND_EQUIVALENT_PLASTIC_STRAIN);
                np1.fill(0.05 * (step - 1) as f64);
            }
            world.run_system_cached(break_bonds_johnson_cook).unwrap();
            world.run_system_cached(johnson_cook_point_damage).unwrap();
            let d = world.resource::<BondDamage>().np1.clone();
            let expect_param = (0.05 * step as f64 / eps_f).min(1.0);
            let expect_bond = if expect_param > 0.5 {
                (expect_param - 0.5) / 0.5
            } else {
                0.0
            };
            assert!((d[0] - expect_bond).abs() < 1e-10, "step {step}: {d:?}");
            // Damage = D ω J V / m₀ = D · 1 · 1 · 2 / 2.
            let pd = world.resource::<PointDamage>().values[0];
            assert!((pd - expect_param).abs() < 1e-10, "step {step}: {pd}");
            if d[0] == 1.0 && broken_at.is_none() {
                broken_at = Some(step);
            }
            // Accept: bond damage and the damage parameter become N.
            let mut bd = world.resource_mut::<BondDamage>();
            let np1 = bd.np1.clone();
            bd.n = np1;
            world
                .resource_mut::<MaterialState>()
                .accept_step_of(BOND_DAMAGE_PARAMETER);
            let mut s = world.resource_mut::<MaterialState>();
            let (n, np1) = s.two_step_mut(BOND_DAMAGE_PARAMETER);
            np1.copy_from_slice(n);
        }
        assert_eq!(broken_at, Some((eps_f / 0.05).ceil() as i32));
    }
}
