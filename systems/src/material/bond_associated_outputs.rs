//! The von Mises stress and stress triaxiality the bond-associated correspondence models write
//! besides their stress: per bond `Bond_Von_Mises_Stress` (every model) and
//! `Bond_Stress_Triaxiality` (the plastic ones), per point `Stress_Triaxiality` (the plastic
//! ones), which DLR's stress-based damage models read (`Von Mises Stress`, `Johnson Cook`;
//! [`crate::damage::bond_level`]).
//!
//! Peridigm `src/materials/Peridigm_ElasticBondAssociatedCorrespondenceMaterial.cpp` registers
//! `Bond_Von_Mises_Stress`; `Peridigm_ElasticPlasticBondAssociatedCorrespondenceMaterial.cpp`
//! and `Peridigm_IsotropicHardeningPlasticBondAssociatedCorrespondenceMaterial.cpp` also
//! `Stress_Triaxiality` and `Bond_Stress_Triaxiality`. The values come from the stress
//! updates (`updateBondLevelElasticCauchyStress`,
//! `updateBondLevelElasticPerfectlyPlasticCauchyStress` in `elastic_plastic_correspondence.cxx`,
//! the two bond-level hardening updates of `isotropic_hardening_correspondence.cxx` and their
//! point-level twins): σ_vm = √(3/2 s:s) of the new unrotated stress, and after the return
//! η = tr σ̂_{n+1} / (3 max(σ_vm, 10⁻²⁰)). The fork's `Anisotropic Elastic` and `User Bond
//! Associated Correspondence` write the bond von Mises stress as the elastic model does.
use super::bond_associated_kinematics::{BondAssociatedParams, BondUpdate};
use super::correspondence::{CorrespondencePoint, NP1, StressUpdate, Tensor};
use super::state::{MaterialState, Relation};
use crate::damage::bond_level::{BOND_STRESS_TRIAXIALITY, BOND_VON_MISES_STRESS};
use rayon::prelude::*;

/// The point-level triaxiality of the plastic bond-associated models (constant per point).
pub const STRESS_TRIAXIALITY: &str = "Stress_Triaxiality";

/// The point fields a bond-associated block writes besides the correspondence point state.
pub fn point_fields(params: &BondAssociatedParams) -> &'static [&'static str] {
    if params.is_plastic() {
        &[STRESS_TRIAXIALITY]
    } else {
        &[]
    }
}

/// η = tr σ / (3 max(σ_vm, 10⁻²⁰)) of a stress and its von Mises stress, as upstream's
/// "compute stress triaxiality" lines (the floor keeps a purely hydrostatic stress finite:
/// tr σ / 3 · 10²⁰).
pub fn triaxiality(stress: &Tensor, von_mises: f64) -> f64 {
    (stress[0] + stress[4] + stress[8]) / (3.0 * von_mises.max(1.0e-20))
}

/// (σ_vm, η) that one bond's update writes: η only for the plastic models (upstream's elastic
/// updates have no triaxiality argument; the field stays 0 there).
pub fn bond_values(params: &BondAssociatedParams, update: &StressUpdate) -> (f64, f64) {
    let eta = if params.is_plastic() {
        triaxiality(&update.stress, update.von_mises)
    } else {
        0.0
    };
    (update.von_mises, eta)
}

/// Registers the bond fields (zero, as upstream's `initialize` puts them) and the point
/// triaxiality.
pub fn register(fields: &mut MaterialState, n_points: usize, n_bonds: usize) {
    fields.register(BOND_VON_MISES_STRESS, Relation::Bond, false, n_bonds);
    fields.register(BOND_STRESS_TRIAXIALITY, Relation::Bond, false, n_bonds);
    fields.register(STRESS_TRIAXIALITY, Relation::Point, false, n_points);
}

/// Copies every bond's σ_vm and η of the last evaluation into the bond fields (bonds of other
/// materials keep 0).
pub fn write_bond_fields(fields: &mut MaterialState, bonds: &[BondUpdate]) {
    for (name, pick) in [
        (BOND_VON_MISES_STRESS, 0usize),
        (BOND_STRESS_TRIAXIALITY, 1),
    ] {
        fields
            .constant_mut(name)
            .par_iter_mut()
            .zip(bonds.par_iter())
            .with_min_len(4096)
            .for_each(|(o, u)| {
                *o = if pick == 0 {
                    u.von_mises
                } else {
                    u.triaxiality
                }
            });
    }
}

/// `Stress_Triaxiality` of every point of a plastic bond-associated block from its NP1 point
/// state (output only, as the point stress).
pub fn write_point_triaxiality(
    fields: &mut MaterialState,
    points: &[CorrespondencePoint],
    plastic: impl Fn(usize) -> bool + Sync,
) {
    fields
        .constant_mut(STRESS_TRIAXIALITY)
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, o)| {
            if plastic(i) {
                let p = &points[i];
                *o = triaxiality(&p.unrotated_cauchy_stress[NP1], p.von_mises_stress[NP1]);
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::bond_associated_kinematics::BondAssociatedLaw;
    use crate::material::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams;

    fn von_mises(s: &Tensor) -> f64 {
        let p = (s[0] + s[4] + s[8]) / 3.0;
        let d = [s[0] - p, s[4] - p, s[8] - p];
        let ss = d[0] * d[0]
            + d[1] * d[1]
            + d[2] * d[2]
            + 2.0 * (s[1] * s[1] + s[2] * s[2] + s[5] * s[5]);
        (1.5 * ss).sqrt()
    }

    #[test]
    fn triaxiality_of_uniaxial_stress_pure_shear_and_hydrostatic_tension() {
        // Uniaxial stress σ e_x⊗e_x: σ_m = σ/3, σ_vm = σ → η = 1/3.
        let uni = [2.0e8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert!((triaxiality(&uni, von_mises(&uni)) - 1.0 / 3.0).abs() < 1e-15);
        // Uniaxial compression: −1/3.
        let comp = uni.map(|c| -c);
        assert!((triaxiality(&comp, von_mises(&comp)) + 1.0 / 3.0).abs() < 1e-15);
        // Pure shear τ(e_x⊗e_y + e_y⊗e_x): tr σ = 0 → η = 0 (σ_vm = √3 τ).
        let shear = [0.0, 5.0e7, 0.0, 5.0e7, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert!((von_mises(&shear) - 3f64.sqrt() * 5.0e7).abs() < 1e-6);
        assert_eq!(triaxiality(&shear, von_mises(&shear)), 0.0);
        // Equibiaxial tension: σ_m = 2σ/3, σ_vm = σ → 2/3.
        let bi = [1.0e8, 0.0, 0.0, 0.0, 1.0e8, 0.0, 0.0, 0.0, 0.0];
        assert!((triaxiality(&bi, von_mises(&bi)) - 2.0 / 3.0).abs() < 1e-15);
        // Hydrostatic tension p I: σ_vm = 0, floored at 1e-20 → η = p/1e-20.
        let hydro = [3.0e6, 0.0, 0.0, 0.0, 3.0e6, 0.0, 0.0, 0.0, 3.0e6];
        assert_eq!(von_mises(&hydro), 0.0);
        assert_eq!(triaxiality(&hydro, 0.0), 3.0e6 / 1.0e-20);
    }

    #[test]
    fn only_the_plastic_models_write_a_triaxiality() {
        let update = StressUpdate {
            stress: [2.0e8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            von_mises: 2.0e8,
            equivalent_plastic_strain: 0.0,
        };
        let params = |law| BondAssociatedParams {
            bulk_modulus: 1.0e11,
            shear_modulus: 5.0e10,
            accuracy_order: 1,
            law,
        };
        let plastic = params(BondAssociatedLaw::ElasticPlastic(
            ElasticPlasticCorrespondenceParams {
                yield_stress: 1.0e9,
            },
        ));
        let (vm, eta) = bond_values(&plastic, &update);
        assert_eq!(vm, 2.0e8);
        assert!((eta - 1.0 / 3.0).abs() < 1e-15);
        assert_eq!(point_fields(&plastic), &[STRESS_TRIAXIALITY]);
        let elastic = params(BondAssociatedLaw::Elastic);
        assert_eq!(bond_values(&elastic, &update), (2.0e8, 0.0));
        assert!(point_fields(&elastic).is_empty());
    }
}
