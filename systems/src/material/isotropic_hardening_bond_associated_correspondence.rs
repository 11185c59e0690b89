//! `Isotropic Hardening Bond Associated Correspondence`: J2 plasticity with a nonlinear
//! isotropic hardening rule on every bond, on the bond-associated kinematics of
//! [`super::bond_associated_kinematics`].
//!
//! Peridigm `src/materials/Peridigm_IsotropicHardeningPlasticBondAssociatedCorrespondenceMaterial.cpp`
//! (`updateElasticIsotropicPowerlawHardeningPlasticCauchyStress` or
//! `updateElasticIsotropicSaturationExponentialHardeningPlasticCauchyStress` at the point, for
//! output, and their bond-level twins on every bond, with `Bond_Equivalent_Plastic_Strain` as
//! the bond's history): the `Hardening Rule` and its return mapping of
//! [`super::hardening_rules`]. Not the linear-hardening law of `Isotropic Hardening
//! Correspondence`, despite the name.
use super::correspondence::{StressUpdate, Tensor};
use super::elastic_plastic_correspondence::trial;
use super::hardening_rules::HardeningRule;

/// σ̂_{n+1}, σ_vm and ε̄ᵖ_{n+1} of one bond (or point) for unrotated rate of deformation `d`
/// over `dt`, from its N state (σ̂_n, ε̄ᵖ_n): the elastic trial, then the rule's return.
pub fn update_stress(
    rule: &HardeningRule,
    (k, g): (f64, f64),
    (d, dt): (&Tensor, f64),
    (stress_n, eqps_n): (&Tensor, f64),
) -> StressUpdate {
    rule.return_mapping((k, g), &trial(k, g, d, dt, stress_n), eqps_n)
}
