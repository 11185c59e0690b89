//! The bond-level state the DLR fork's stress-based damage models (`Von Mises Stress`, `Johnson
//! Cook`) read and write, under the fork's field names.
//!
//! Both models are driven by values that a bond-associated correspondence material computes
//! per bond (DLR fork `src/materials/Peridigm_*BondAssociatedCorrespondenceMaterial.cpp`):
//! `Bond_Von_Mises_Stress` (constant), `Bond_Equivalent_Plastic_Strain` (two-step),
//! `Bond_Stress_Triaxiality` (constant), and per point `Jacobian_Determinant` (two-step, read
//! at N) and `Undamaged_Weighted_Volume` (constant). They live in [`MaterialState`] under those
//! names: a material that computes them registers them with these layouts and writes them; the
//! damage model registers any that no material did (zeros, as the fork's `DataManager`
//! allocates a field a damage model asks for), so a block without such a material runs and no
//! bond of it breaks, as in the fork (the deck reader warns about that).
//!
//! The models' own state: `Bond_Damage_Parameter` (Johnson Cook, two-step, per bond),
//! `Broken_Bond_Volume_Averaged` and `Flying_Point_Flag` (two-step, per point).
use bevy_ecs::prelude::*;
use components::bonds::BondFamily;
use components::point::PointData;

use super::{BlockDamageModels, DamageModel};
use crate::material::state::{MaterialState, Relation, Steps};

/// Bond von Mises stress (constant per bond; written by the material).
pub const BOND_VON_MISES_STRESS: &str = "Bond_Von_Mises_Stress";
/// Bond equivalent plastic strain (two-step per bond; written by the material).
pub const BOND_EQUIVALENT_PLASTIC_STRAIN: &str = "Bond_Equivalent_Plastic_Strain";
/// Bond stress triaxiality σ_m/σ_e (constant per bond; written by the material).
pub const BOND_STRESS_TRIAXIALITY: &str = "Bond_Stress_Triaxiality";
/// Jacobian of the deformation gradient (two-step per point; written by the material).
pub const JACOBIAN_DETERMINANT: &str = "Jacobian_Determinant";
/// Σ_j ω V_j of the intact family (constant per point; written by the material).
pub const UNDAMAGED_WEIGHTED_VOLUME: &str = "Undamaged_Weighted_Volume";
/// Johnson–Cook damage parameter D of a bond (two-step per bond).
pub const BOND_DAMAGE_PARAMETER: &str = "Bond_Damage_Parameter";
/// Σ_j d_ij ω J_j V_j / m₀ (two-step per point).
pub const BROKEN_BOND_VOLUME_AVERAGED: &str = "Broken_Bond_Volume_Averaged";
/// 1 where `Broken_Bond_Volume_Averaged` passed `Critical Damage To Neglect Material Point`,
/// −1 elsewhere (two-step per point).
pub const FLYING_POINT_FLAG: &str = "Flying_Point_Flag";

/// The models' point fields that can be output (every block holds them; 0 outside the models'
/// blocks or without such a model).
pub const POINT_FIELDS: &[&str] = &[BROKEN_BOND_VOLUME_AVERAGED, FLYING_POINT_FLAG];

/// Registers every field the stress-based models use (those a material registered first are
/// kept). A no-op without a `Von Mises Stress` or `Johnson Cook` block.
pub fn initialize_bond_level_damage(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    models: Res<BlockDamageModels>,
    mut state: ResMut<MaterialState>,
) {
    if !models.0.iter().any(is_stress_based) {
        return;
    }
    let (np, nb) = (points.len(), bonds.n_bonds());
    state.register(BOND_VON_MISES_STRESS, Relation::Bond, false, nb);
    state.register(BOND_EQUIVALENT_PLASTIC_STRAIN, Relation::Bond, true, nb);
    state.register(BOND_STRESS_TRIAXIALITY, Relation::Bond, false, nb);
    state.register(JACOBIAN_DETERMINANT, Relation::Point, true, np);
    state.register(UNDAMAGED_WEIGHTED_VOLUME, Relation::Point, false, np);
    state.register(BOND_DAMAGE_PARAMETER, Relation::Bond, true, nb);
    state.register(BROKEN_BOND_VOLUME_AVERAGED, Relation::Point, true, np);
    state.register(FLYING_POINT_FLAG, Relation::Point, true, np);
}

/// Whether a model is one of the two stress-based ones.
pub fn is_stress_based(m: &DamageModel) -> bool {
    matches!(
        m,
        DamageModel::VonMisesStress(_) | DamageModel::JohnsonCook(_)
    )
}

/// The fields of [`MaterialState`] the models use, borrowed at once (disjoint fields).
pub(crate) struct Fields<'a> {
    pub von_mises: &'a [f64],
    pub eqps: (&'a [f64], &'a [f64]),
    pub triaxiality: &'a [f64],
    pub jacobian_n: &'a [f64],
    pub undamaged_weighted_volume: &'a [f64],
    pub damage_parameter: (&'a [f64], &'a mut [f64]),
    pub broken_bond_volume_averaged: (&'a [f64], &'a mut [f64]),
    pub flying_point: &'a mut [f64],
}

/// Borrows every field; `None` if [`initialize_bond_level_damage`] did not register them.
pub(crate) fn fields(state: &mut MaterialState) -> Option<Fields<'_>> {
    let mut vm = None;
    let mut eqps = None;
    let mut triax = None;
    let mut jac = None;
    let mut m0 = None;
    let mut dparam = None;
    let mut bbva = None;
    let mut flying = None;
    for f in state.fields_mut() {
        let name = f.name;
        match (name, &mut f.steps) {
            (BOND_VON_MISES_STRESS, Steps::Constant(v)) => vm = Some(&v[..]),
            (BOND_STRESS_TRIAXIALITY, Steps::Constant(v)) => triax = Some(&v[..]),
            (UNDAMAGED_WEIGHTED_VOLUME, Steps::Constant(v)) => m0 = Some(&v[..]),
            (BOND_EQUIVALENT_PLASTIC_STRAIN, Steps::TwoStep { n, np1 }) => {
                eqps = Some((&n[..], &np1[..]));
            }
            (JACOBIAN_DETERMINANT, Steps::TwoStep { n, .. }) => jac = Some(&n[..]),
            (BOND_DAMAGE_PARAMETER, Steps::TwoStep { n, np1 }) => {
                dparam = Some((&n[..], &mut np1[..]));
            }
            (BROKEN_BOND_VOLUME_AVERAGED, Steps::TwoStep { n, np1 }) => {
                bbva = Some((&n[..], &mut np1[..]));
            }
            (FLYING_POINT_FLAG, Steps::TwoStep { np1, .. }) => flying = Some(&mut np1[..]),
            _ => {}
        }
    }
    Some(Fields {
        von_mises: vm?,
        eqps: eqps?,
        triaxiality: triax?,
        jacobian_n: jac?,
        undamaged_weighted_volume: m0?,
        damage_parameter: dparam?,
        broken_bond_volume_averaged: bbva?,
        flying_point: flying?,
    })
}

/// Σ_j w_j ω(|y_j − y_i|, δ_i) J_j V_j / m₀ over the bonds of point i, in bond order: the fork's
/// volume average (`Broken_Bond_Volume_Averaged` with w = d, Johnson Cook's `Damage` with
/// w = D). ω is the deck's influence function of the *deformed* bond length, as the fork
/// evaluates it. 0 where m₀ = 0 (no material wrote it; the fork divides by zero there).
#[allow(clippy::too_many_arguments)]
pub(crate) fn volume_average(
    bonds: &BondFamily,
    points: &PointData,
    y: &[components::DVec3],
    omega: &crate::influence::InfluenceFunction,
    jacobian: &[f64],
    m0: f64,
    w: &[f64],
    i: usize,
) -> f64 {
    if m0 == 0.0 {
        return 0.0;
    }
    let mut sum = 0.0;
    for (k, b) in bonds.range(i).enumerate() {
        let j = bonds.neighbors[b] as usize;
        let len = (y[j] - y[i]).length();
        sum += w[k] * omega.omega(len, points.horizon[i]) / m0 * (jacobian[j] * points.volume[j]);
    }
    sum
}
