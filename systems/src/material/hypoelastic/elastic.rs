//! `Elastic Hypoelastic Correspondence`: hypo-elastic Hooke's law on the unrotated Cauchy
//! stress of every bond (and of every point, for output), on the kinematics of
//! [`super::kinematics`].
//!
//! Peridigm `src/materials/Peridigm_ElasticHypoelasticCorrespondenceMaterial.cpp`
//! (`computeCauchyStress` calls `CORRESPONDENCE::updateElasticCauchyStress` on the point and
//! on the bond rates of deformation): with Δε = d Δt, Δε_v = tr Δε and Δε' = Δε − ⅓Δε_v I,
//! σ̂_{n+1} = σ̂_n + 2G Δε' + K Δε_v I. The model has no thermal strain (Peridigm rejects
//! `Thermal Expansion Coefficient` for every hypoelastic model).
use crate::material::correspondence::{StressUpdate, Tensor};

/// The deck name.
pub const NAME: &str = "Elastic Hypoelastic Correspondence";

/// σ̂_{n+1} for unrotated rate of deformation `d` over `dt`, with bulk and shear moduli `k`, `g`.
pub fn update_stress(k: f64, g: f64, d: &Tensor, dt: f64, stress_n: &Tensor) -> StressUpdate {
    StressUpdate {
        stress: crate::material::elastic_correspondence::update_stress(k, g, d, dt, stress_n, 0.0),
        von_mises: 0.0,
        equivalent_plastic_strain: 0.0,
    }
}
