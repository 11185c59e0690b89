//! `Elastic Bond Associated Correspondence`: hypo-elastic Hooke's law on the unrotated Cauchy
//! stress of every bond, on the bond-associated kinematics of
//! [`super::bond_associated_kinematics`].
//!
//! Peridigm `src/materials/Peridigm_ElasticBondAssociatedCorrespondenceMaterial.cpp`
//! (`updateElasticCauchyStress` at the point, for output, and
//! `updateBondLevelElasticCauchyStress` on every bond): with Δε = d Δt,
//! σ̂_{n+1} = σ̂_n + 2G Δε' + K tr(Δε) I, the increment of `Elastic Correspondence` without its
//! thermal strain (Peridigm rejects `Thermal Expansion Coefficient` for this model). The model
//! also writes `Von_Mises_Stress` (and `Bond_Von_Mises_Stress` per bond), √(3/2 s:s) of the
//! new stress.
use super::correspondence::{StressUpdate, Tensor};
use super::elastic_plastic_correspondence::{contract, deviator};

/// σ̂_{n+1} and its von Mises stress for unrotated rate of deformation `d` over `dt`.
pub fn update_stress(k: f64, g: f64, d: &Tensor, dt: f64, stress_n: &Tensor) -> StressUpdate {
    with_von_mises(super::elastic_correspondence::update_stress(
        k, g, d, dt, stress_n, 0.0,
    ))
}

/// The update of an elastic bond-associated model to `stress`: its von Mises stress
/// √(3/2 s:s) and no plastic strain.
pub fn with_von_mises(stress: Tensor) -> StressUpdate {
    let (dev, _) = deviator(&stress);
    StressUpdate {
        stress,
        von_mises: (1.5 * contract(&dev, &dev)).sqrt(),
        equivalent_plastic_strain: 0.0,
    }
}
