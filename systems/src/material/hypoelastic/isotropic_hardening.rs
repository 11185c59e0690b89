//! `Isotropic Hardening Hypoelastic Correspondence`: J2 plasticity with power-law isotropic
//! hardening σ_y(ε̄ᵖ) = σ_Y (1 + ε̄ᵖ/ε₀)ⁿ on the unrotated Cauchy stress of every bond and
//! point, on the kinematics of [`super::kinematics`]; each bond carries its own equivalent
//! plastic strain.
//!
//! Peridigm
//! `src/materials/Peridigm_IsotropicHardeningPlasticHypoelasticCorrespondenceMaterial.cpp`
//! reads `Yield Stress` σ_Y, `Hardening Characteristic Strain` ε₀ and `Hardening Exponent` n,
//! and its `computeCauchyStress` calls the flying-point overloads of
//! `CORRESPONDENCE::updateElasticIsotropicPowerlawHardeningPlasticCauchyStress` (points) and
//! `updateBondLevelElasticIsotropicPowerlawHardeningPlasticCauchyStress` (bonds) in
//! `isotropic_hardening_correspondence.cxx`. Those are not the Newton return of the
//! bond-associated model ([`crate::material::hardening_rules`]) but a projected one:
//!
//! 1. the elastic trial; elastic when σ_vm^tr < σ_y(ε̄ᵖ_n);
//! 2. Δλ = (6 G n̄:Δe − √6 σ_y(ε̄ᵖ_n) + 3|s_n|) / (2(H + 3G)), first with H = H(ε̄ᵖ_n), then with
//!    H the mean of H(ε̄ᵖ_n) and H(ε̄ᵖ_n + √(2/3) Δλ), H(ε̄ᵖ) = σ_Y n/ε₀ (1 + ε̄ᵖ/ε₀)ⁿ⁻¹;
//! 3. the surface σ_y* = σ_y(ε̄ᵖ_n + √(2/3) Δλ); the trial deviator is scaled onto it — at a
//!    point only if σ_vm^tr > σ_y* (else the step stays elastic), at a bond always;
//! 4. ε̄ᵖ from the projection of the plastic strain increment, as every correspondence J2 model.
use crate::material::correspondence::{StressUpdate, Tensor};
use crate::material::elastic_plastic_correspondence::hardening_return_onto;
use crate::material::hardening_rules::HardeningRule;

/// The deck name.
pub const NAME: &str = "Isotropic Hardening Hypoelastic Correspondence";

/// Where the update runs: upstream's point and bond loops differ in one test (step 3 above).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Site {
    /// A point's stress (`updateElasticIsotropicPowerlawHardeningPlasticCauchyStress`).
    Point,
    /// A bond's stress (`updateBondLevelElasticIsotropicPowerlawHardeningPlasticCauchyStress`).
    Bond,
}

/// σ̂_{n+1} and ε̄ᵖ_{n+1} for the power law `rule` (a [`HardeningRule::PowerLaw`]).
#[expect(
    clippy::too_many_arguments,
    reason = "the state one stress update reads, each named"
)]
pub fn update_stress(
    rule: &HardeningRule,
    site: Site,
    k: f64,
    g: f64,
    d: &Tensor,
    dt: f64,
    stress_n: &Tensor,
    eqps_n: f64,
) -> StressUpdate {
    let yield_n = rule.flow_stress(eqps_n);
    hardening_return_onto(
        k,
        g,
        d,
        dt,
        stress_n,
        eqps_n,
        yield_n,
        site == Site::Point,
        |scalar_inc, norm_n| {
            let delta_lambda = |h: f64| {
                (6.0 * scalar_inc * g - 6.0f64.sqrt() * yield_n + 3.0 * norm_n)
                    / (2.0 * (h + 3.0 * g))
            };
            let h_n = rule.hardening_modulus(eqps_n);
            let projected = eqps_n + (2.0f64 / 3.0).sqrt() * delta_lambda(h_n);
            let h = 0.5 * (h_n + rule.hardening_modulus(projected));
            rule.flow_stress(eqps_n + (2.0f64 / 3.0).sqrt() * delta_lambda(h))
        },
    )
}
