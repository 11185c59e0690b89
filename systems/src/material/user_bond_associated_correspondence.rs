//! `User Bond Associated Correspondence` of DLR's Peridigm fork, on the bond-associated
//! kinematics of [`super::bond_associated_kinematics`].
//!
//! PeriHub/Peridigm `src/materials/Peridigm_UserBondAssociatedCorrespondenceMaterial.cpp`
//! derives from `BondAssociatedCorrespondenceMaterial`, reads no parameter of its own (no
//! user routine, no `Prop_k`: unlike `User Correspondence` it loads and calls nothing) and
//! in `computeCauchyStress` calls exactly what `Elastic Bond Associated Correspondence`
//! calls: `CORRESPONDENCE::updateElasticCauchyStress` at the points (output only) and
//! `updateBondLevelElasticCauchyStress` on every bond, with the block's K and G, writing
//! `Von_Mises_Stress` and `Bond_Von_Mises_Stress`. Its stress is therefore the hypo-elastic
//! Hooke's law of [`super::elastic_bond_associated_correspondence`]:
//! σ̂_{n+1} = σ̂_n + 2G Δε' + K tr(Δε) I with Δε = d Δt.
use super::correspondence::{StressUpdate, Tensor};

/// σ̂_{n+1} and its von Mises stress for unrotated rate of deformation `d` over `dt`.
pub fn update_stress(k: f64, g: f64, d: &Tensor, dt: f64, stress_n: &Tensor) -> StressUpdate {
    super::elastic_bond_associated_correspondence::update_stress(k, g, d, dt, stress_n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_update_is_hookes_law_by_hand() {
        // d = 1e-3 e_x⊗e_x + 2e-4 (e_x⊗e_y + e_y⊗e_x) over Δt = 0.5 from σ̂_n: Δε_xx = 5e-4,
        // Δε_xy = 1e-4, tr Δε = 5e-4.
        let (k, g) = (1.6e11, 7.9e10);
        let d = [1.0e-3, 2.0e-4, 0.0, 2.0e-4, 0.0, 0.0, 0.0, 0.0, 0.0];
        let s_n = [1.0e6, 0.0, 3.0e5, 0.0, -2.0e6, 0.0, 3.0e5, 0.0, 4.0e5];
        let u = update_stress(k, g, &d, 0.5, &s_n);
        let (e, gamma) = (5.0e-4, 1.0e-4);
        let expect = [
            s_n[0] + (k + 4.0 * g / 3.0) * e,
            2.0 * g * gamma,
            s_n[2],
            2.0 * g * gamma,
            s_n[4] + (k - 2.0 * g / 3.0) * e,
            0.0,
            s_n[6],
            0.0,
            s_n[8] + (k - 2.0 * g / 3.0) * e,
        ];
        for (i, (got, want)) in u.stress.iter().zip(&expect).enumerate() {
            assert!((got - want).abs() <= 1e-12 * 1e8, "{i}: {got} vs {want}");
        }
        // von Mises of the new stress, √(3/2 s:s).
        let p = (expect[0] + expect[4] + expect[8]) / 3.0;
        let s = [expect[0] - p, expect[4] - p, expect[8] - p];
        let ss = s[0] * s[0]
            + s[1] * s[1]
            + s[2] * s[2]
            + 2.0 * (expect[1] * expect[1] + expect[2] * expect[2]);
        assert!((u.von_mises - (1.5 * ss).sqrt()).abs() <= 1e-12 * u.von_mises);
        assert_eq!(u.equivalent_plastic_strain, 0.0);
    }
}
