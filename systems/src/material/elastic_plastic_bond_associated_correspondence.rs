//! `Elastic Plastic Bond Associated Correspondence`: J2 perfect plasticity with radial return
//! on every bond, on the bond-associated kinematics of [`super::bond_associated_kinematics`].
//!
//! Peridigm `src/materials/Peridigm_ElasticPlasticBondAssociatedCorrespondenceMaterial.cpp`
//! (`updateElasticPerfectlyPlasticCauchyStress` at the point, for output, and its bond-level
//! twin on every bond, with `Bond_Equivalent_Plastic_Strain` as the bond's history): the
//! radial return of `Elastic Plastic Correspondence` (see
//! [`super::elastic_plastic_correspondence`]), with `Yield Stress` σ_Y required.
use super::correspondence::{StressUpdate, Tensor};
use super::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams;

/// σ̂_{n+1}, σ_vm and ε̄ᵖ_{n+1} of one bond (or point) for unrotated rate of deformation `d`
/// over `dt`, from σ̂_n and ε̄ᵖ_n.
pub fn update_stress(
    p: &ElasticPlasticCorrespondenceParams,
    k: f64,
    g: f64,
    d: &Tensor,
    dt: f64,
    stress_n: &Tensor,
    eqps_n: f64,
) -> StressUpdate {
    p.update_stress(k, g, d, dt, stress_n, eqps_n)
}
