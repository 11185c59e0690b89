//! `Isotropic Hardening Hypoelastic Correspondence`: J2 plasticity with linear isotropic
//! hardening on the unrotated Cauchy stress of every bond and point, on the kinematics of
//! [`super::kinematics`]; each bond carries its own equivalent plastic strain.
//!
//! Peridigm
//! `src/materials/Peridigm_IsotropicHardeningPlasticHypoelasticCorrespondenceMaterial.cpp`
//! (`computeCauchyStress` calls
//! `CORRESPONDENCE::updateElasticIsotropicHardeningPlasticCauchyStress` on the point and on the
//! bond rates): the return of `Isotropic Hardening Correspondence`
//! ([`crate::material::isotropic_hardening_correspondence`]) with `Yield Stress` σ_Y and
//! `Hardening Modulus` H, without a flaw (the hypoelastic model reads no flaw keys).
use components::DVec3;

use crate::material::correspondence::{StressUpdate, Tensor};
use crate::material::isotropic_hardening_correspondence::IsotropicHardeningCorrespondenceParams;

/// The deck name.
pub const NAME: &str = "Isotropic Hardening Hypoelastic Correspondence";

/// σ̂_{n+1} and ε̄ᵖ_{n+1} for yield stress `yield_stress` and hardening modulus `hardening`.
#[expect(
    clippy::too_many_arguments,
    reason = "the state one stress update reads, each named"
)]
pub fn update_stress(
    yield_stress: f64,
    hardening: f64,
    k: f64,
    g: f64,
    d: &Tensor,
    dt: f64,
    stress_n: &Tensor,
    eqps_n: f64,
) -> StressUpdate {
    IsotropicHardeningCorrespondenceParams {
        yield_stress,
        hardening_modulus: hardening,
        flaw: None,
    }
    .update_stress(k, g, d, dt, stress_n, eqps_n, DVec3::ZERO)
}
