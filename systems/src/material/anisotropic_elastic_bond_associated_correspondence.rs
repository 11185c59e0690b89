//! `Anisotropic Elastic Bond Associated Correspondence` of DLR's Peridigm fork: a hypo-elastic
//! anisotropic law on the unrotated Cauchy stress of every bond, on the bond-associated
//! kinematics of [`super::bond_associated_kinematics`].
//!
//! PeriHub/Peridigm `src/materials/Peridigm_AnisotropicElasticBondAssociatedCorrespondenceMaterial.cpp`:
//! the class derives from `BondAssociatedCorrespondenceMaterial` (the kinematics, force and
//! fields of `Elastic Bond Associated Correspondence`), reads the stiffness with
//! `getStiffnessmatrix` (`Material Symmetry`, `C11` … `C66`, as `Linear Elastic
//! Correspondence`) and each point's `Local_Angles`, and updates every bond with
//! `updateBondLevelAnisotropicElasticCauchyStress` from the bond's unrotated rate of
//! deformation d, σ̂_n, C, the angles and Δt. The fork's stored sources declare that update
//! but never define it (no stored `elastic_correspondence.cxx` has it), so this module reads
//! it by its arguments, as the rotated incremental Hooke's law the isotropic model's
//! `updateBondLevelElasticCauchyStress` is the isotropic case of:
//!
//! σ̂_{n+1} = σ̂_n + R (C : (Rᵀ Δε R)) Rᵀ,  Δε = d Δt,
//!
//! with R = R_x(α_x) R_y(α_y) R_z(α_z) of the owner point's angles (the fork's
//! `MATRICES::tensorRotation`, skipped where the angles are zero) and C : in the Voigt order
//! of [`Stiffness::stress_of`]. With the isotropic C of (K, G) this is exactly the increment
//! 2G Δε' + K tr(Δε) I of `Elastic Bond Associated Correspondence`. The point-level stress is
//! computed only for output, by the same update (the fork's point output reads a
//! `Deformation_Gradient` field that its bond-associated base class never fills). The
//! fork's planar variants (`Plane Strain`/`Plane Stress`, its `m_type` 1 and 2) and thermal
//! strains (rejected by the base class) are not here.
use super::correspondence::{StressUpdate, Tensor};
use super::linear_elastic_correspondence::Stiffness;

/// σ̂_{n+1} and its von Mises stress for unrotated rate of deformation `d` over `dt`, with
/// the material-frame stiffness `c` and the point's material rotation `rotation`.
pub fn update_stress(
    c: &Stiffness,
    d: &Tensor,
    dt: f64,
    stress_n: &Tensor,
    rotation: Option<&Tensor>,
) -> StressUpdate {
    let strain_inc = d.map(|v| v * dt);
    let inc = c.stress_of(&strain_inc, rotation);
    let mut stress = *stress_n;
    for (s, i) in stress.iter_mut().zip(inc) {
        *s += i;
    }
    super::elastic_bond_associated_correspondence::with_von_mises(stress)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::linear_elastic_correspondence::isotropic_stiffness;
    use components::orientation::rotation_matrix;

    #[test]
    fn isotropic_stiffness_is_the_elastic_bond_associated_increment() {
        let (k, g) = (160.0e9, 79.3e9);
        let c = Stiffness::from_full(&isotropic_stiffness(k, g));
        let d = [
            1.0e-3, 2.0e-4, -3.0e-4, 2.0e-4, -5.0e-4, 1.0e-4, -3.0e-4, 1.0e-4, 7.0e-4,
        ];
        let s_n = [1.0e6, 2.0e5, 0.0, 2.0e5, -3.0e6, 4.0e5, 0.0, 4.0e5, 5.0e5];
        let iso = crate::material::elastic_bond_associated_correspondence::update_stress(
            k, g, &d, 0.5, &s_n,
        );
        // A rotation of an isotropic stiffness changes nothing either.
        let r = rotation_matrix([10.0, -25.0, 40.0]);
        for rot in [None, Some(&r)] {
            let ani = update_stress(&c, &d, 0.5, &s_n, rot);
            for i in 0..9 {
                assert!(
                    (ani.stress[i] - iso.stress[i]).abs() <= 1e-10 * 1e8,
                    "{i}: {} vs {}",
                    ani.stress[i],
                    iso.stress[i]
                );
            }
            assert!((ani.von_mises - iso.von_mises).abs() <= 1e-10 * iso.von_mises);
        }
    }
}
