//! The stress triaxiality the plastic hypoelastic models write besides their stress: per point
//! `Stress_Triaxiality` (an output) and per bond `Bond_Stress_Triaxiality`.
//!
//! Peridigm `src/materials/Peridigm_ElasticPlasticHypoelasticCorrespondenceMaterial.cpp` and
//! `Peridigm_IsotropicHardeningPlasticHypoelasticCorrespondenceMaterial.cpp` register both
//! (constant fields, zeroed in `initialize`) and hand them to the point and bond stress
//! updates of `elastic_plastic_correspondence.cxx` / `isotropic_hardening_correspondence.cxx`,
//! which after the return write η = tr σ̂_{n+1} / (3 max(σ_vm, 10⁻²⁰)) of the new unrotated
//! stress and its von Mises stress: the formula the bond-associated models share
//! ([`crate::material::bond_associated_outputs::triaxiality`]). `Elastic Hypoelastic
//! Correspondence` (`Peridigm_ElasticHypoelasticCorrespondenceMaterial.cpp`) registers
//! neither.
use components::bonds::BondFamily;
use components::point::PointData;

use super::{HypoelasticParams, HypoelasticState, NP1, params_of};
use crate::damage::bond_level::BOND_STRESS_TRIAXIALITY;
use crate::material::BlockMaterials;
use crate::material::bond_associated_outputs::{
    STRESS_TRIAXIALITY, triaxiality, write_point_triaxiality,
};
use crate::material::correspondence::CorrespondenceState;
use crate::material::state::{MaterialState, Relation};
use crate::par;

/// The point fields a hypoelastic block writes besides the correspondence point state.
pub fn point_fields(params: &HypoelasticParams) -> &'static [&'static str] {
    if params.is_plastic() {
        &[STRESS_TRIAXIALITY]
    } else {
        &[]
    }
}

fn plastic(points: &PointData, mats: &BlockMaterials, i: usize) -> bool {
    params_of(mats, points.block[i]).is_some_and(HypoelasticParams::is_plastic)
}

/// Registers the two fields (zero, as upstream's `initialize` puts them) when a block uses a
/// plastic hypoelastic model.
pub fn register(fields: &mut MaterialState, points: &PointData, mats: &BlockMaterials, nb: usize) {
    if (0..points.len()).any(|i| plastic(points, mats, i)) {
        fields.register(STRESS_TRIAXIALITY, Relation::Point, false, points.len());
        fields.register(BOND_STRESS_TRIAXIALITY, Relation::Bond, false, nb);
    }
}

/// η of every point and bond of a plastic hypoelastic block from the NP1 state of the last
/// evaluation (points and bonds of other models keep what their model wrote, or 0).
pub fn write(
    fields: &mut MaterialState,
    points: &PointData,
    bonds: &BondFamily,
    mats: &BlockMaterials,
    corr: &CorrespondenceState,
    state: &HypoelasticState,
) {
    if fields.get(BOND_STRESS_TRIAXIALITY).is_none() || fields.get(STRESS_TRIAXIALITY).is_none() {
        return;
    }
    write_point_triaxiality(fields, &corr.points, |i| plastic(points, mats, i));
    let np1 = &state.bonds[NP1];
    // Family by family, so each bond's owner is known without a search.
    par::for_each_family_mut(
        &bonds.offsets,
        fields.constant_mut(BOND_STRESS_TRIAXIALITY),
        |i, family| {
            if plastic(points, mats, i) {
                let states = &np1[bonds.range(i)];
                for (o, s) in family.iter_mut().zip(states) {
                    *o = triaxiality(&s.unrotated_cauchy_stress, s.von_mises_stress);
                }
            }
        },
    );
}
