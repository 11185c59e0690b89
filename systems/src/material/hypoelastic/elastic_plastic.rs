//! `Elastic Plastic Hypoelastic Correspondence`: J2 perfect plasticity (radial return) on the
//! unrotated Cauchy stress of every bond and point, on the kinematics of
//! [`super::kinematics`]; each bond carries its own equivalent plastic strain
//! (`Bond_Equivalent_Plastic_Strain`).
//!
//! Peridigm `src/materials/Peridigm_ElasticPlasticHypoelasticCorrespondenceMaterial.cpp`
//! (`computeCauchyStress` calls `CORRESPONDENCE::updateElasticPerfectlyPlasticCauchyStress` on
//! the point and on the bond rates): the return of `Elastic Plastic Correspondence`
//! ([`crate::material::elastic_plastic_correspondence`]), with `Yield Stress` σ_Y.
use crate::material::correspondence::{StressUpdate, Tensor};
use crate::material::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams;

/// The deck name.
pub const NAME: &str = "Elastic Plastic Hypoelastic Correspondence";

/// σ̂_{n+1} and ε̄ᵖ_{n+1} by radial return for yield stress `yield_stress`.
pub fn update_stress(
    yield_stress: f64,
    k: f64,
    g: f64,
    d: &Tensor,
    dt: f64,
    stress_n: &Tensor,
    eqps_n: f64,
) -> StressUpdate {
    ElasticPlasticCorrespondenceParams { yield_stress }.update_stress(k, g, d, dt, stress_n, eqps_n)
}
