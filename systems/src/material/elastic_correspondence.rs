//! `Elastic Correspondence`: hypo-elastic Hooke's law on the unrotated Cauchy stress, on the
//! shared correspondence kinematics of [`super::correspondence`].
//!
//! Silling et al. 2007, doi:10.1007/s10659-007-9125-1 (§15); Peridigm
//! `src/materials/elastic_correspondence.cxx` (`updateElasticCauchyStress`); spec §3.6.
//!
//! With Δε = d Δt, Δε_v = tr Δε and Δε' = Δε − ⅓Δε_v I:
//! σ̂_{n+1} = σ̂_n + 2G Δε' + K Δε_v I.
//!
//! Peridigm: the law is incremental, not a total small-strain law; the stress is accumulated
//! from rates, so a quasi-static step feeds it v = Δu/Δt (spec §3.6).
//!
//! `Thermal Expansion Coefficient` α (Peridigm `Peridigm_ElasticCorrespondenceMaterial.cpp`,
//! the only correspondence model that reads it): the volumetric increment loses the thermal
//! strain increment, Δε_v ← Δε_v − 3(α ΔT_{n+1} − α ΔT_n), after the deviator was formed, so
//! thermal strain is purely volumetric. ΔT is `Temperature_Change` (ΔT_n of the last accepted
//! step, ΔT_{n+1} of the step under way).
use super::correspondence::Tensor;

/// Parameters of `Elastic Correspondence` beyond the shared K, G and hourglass coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ElasticCorrespondenceParams {
    /// `Thermal Expansion Coefficient` α (0 without thermal strain).
    pub thermal_expansion: f64,
}

impl ElasticCorrespondenceParams {
    /// The thermal strain increment α ΔT_{n+1} − α ΔT_n for the temperature changes
    /// `[ΔT_n, ΔT_{n+1}]` of a point (0 without thermal strain), each product formed first as
    /// Peridigm's `thermalStrainNP1 - thermalStrainN` does.
    pub fn thermal_strain_increment(&self, delta_temperature: [f64; 2]) -> f64 {
        if self.thermal_expansion == 0.0 {
            return 0.0;
        }
        let alpha = self.thermal_expansion;
        alpha * delta_temperature[1] - alpha * delta_temperature[0]
    }
}

/// σ̂_{n+1} = σ̂_n + 2G Δε' + K (Δε_v − 3 Δε_th) I for unrotated rate of deformation `d` over
/// `dt`, with thermal strain increment `thermal_increment` = α ΔT_{n+1} − α ΔT_n (0 without).
pub fn update_stress(
    k: f64,
    g: f64,
    d: &Tensor,
    dt: f64,
    stress_n: &Tensor,
    thermal_increment: f64,
) -> Tensor {
    let mut inc = [0.0; 9];
    for (e, r) in inc.iter_mut().zip(d) {
        *e = dt * r;
    }
    let mut dilatation = inc[0] + inc[4] + inc[8];
    let mut deviatoric = inc;
    for c in [0, 4, 8] {
        deviatoric[c] = inc[c] - dilatation / 3.0;
    }
    // Peridigm subtracts the thermal part from the volumetric increment only, after the
    // deviator (`elastic_correspondence.cxx`).
    if thermal_increment != 0.0 {
        dilatation -= 3.0 * thermal_increment;
    }
    let mut out = [0.0; 9];
    for c in 0..9 {
        out[c] = stress_n[c] + 2.0 * g * deviatoric[c];
        if c % 4 == 0 {
            out[c] += k * dilatation;
        }
    }
    out
}
