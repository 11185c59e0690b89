//! `Elastic Plastic Correspondence`: J2 perfect plasticity with radial return, on the shared
//! correspondence kinematics of [`super::correspondence`].
//!
//! Simo & Hughes 1998, *Computational Inelasticity*, §3.3 (radial return); Peridigm
//! `src/materials/elastic_plastic_correspondence.cxx`
//! (`updateElasticPerfectlyPlasticCauchyStress`); spec §3.7.
//!
//! Trial σ̂^tr = σ̂_n + 2G Δε' + K Δε_v I with deviator s^tr and σ_vm = √(3/2 s^tr:s^tr). If
//! σ_vm > σ_Y the deviator returns to s = √(2/3) σ_Y s^tr/max(1e-20, |s^tr|), and
//! ε̄ᵖ += max(0, √(2/3) Δeᵖ:n̄) with Δeᵖ = Δε' − (s_{n+1} − s_n)/2G and
//! n̄ = ½(s_{n+1}/|s^tr| + s_n/max(1e-20, |s_n|)).
//!
//! Peridigm: n̄ divides the returned deviator by the *trial* norm (spec §3.7), kept here.
use super::correspondence::{StressUpdate, Tensor};

/// Parameters of an `Elastic Plastic Correspondence` block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticPlasticCorrespondenceParams {
    /// `Yield Stress` σ_Y.
    pub yield_stress: f64,
}

/// Trial stress of the J2 models: σ̂_n + 2G Δε' + K Δε_v I, the deviatoric strain increment
/// Δε', the trial deviator and its spherical part.
pub(crate) struct Trial {
    pub(crate) stress: Tensor,
    pub(crate) deviatoric_strain_inc: Tensor,
    pub(crate) deviator: Tensor,
    pub(crate) spherical: f64,
    /// s:s of the trial deviator.
    pub(crate) norm_sq: f64,
}

pub(crate) fn trial(k: f64, g: f64, d: &Tensor, dt: f64, stress_n: &Tensor) -> Trial {
    let mut inc = [0.0; 9];
    for (e, r) in inc.iter_mut().zip(d) {
        *e = r * dt;
    }
    let dilatation = inc[0] + inc[4] + inc[8];
    let mut dev_inc = inc;
    for c in [0, 4, 8] {
        dev_inc[c] -= dilatation / 3.0;
    }
    let mut stress = [0.0; 9];
    for c in 0..9 {
        stress[c] = stress_n[c] + dev_inc[c] * 2.0 * g;
    }
    for c in [0, 4, 8] {
        stress[c] += k * dilatation;
    }
    let (deviator, spherical) = deviator(&stress);
    Trial {
        stress,
        deviatoric_strain_inc: dev_inc,
        deviator,
        spherical,
        norm_sq: contract(&deviator, &deviator),
    }
}

/// The deviator of `s` and its spherical part tr(s)/3.
pub(crate) fn deviator(s: &Tensor) -> (Tensor, f64) {
    let spherical = (s[0] + s[4] + s[8]) / 3.0;
    let mut dev = *s;
    for c in [0, 4, 8] {
        dev[c] -= spherical;
    }
    (dev, spherical)
}

/// a:b, summed in Peridigm's loop order.
pub(crate) fn contract(a: &Tensor, b: &Tensor) -> f64 {
    let mut sum = 0.0;
    for j in 0..3 {
        for i in 0..3 {
            sum += a[i + 3 * j] * b[i + 3 * j];
        }
    }
    sum
}

/// Returns the trial deviator to a yield surface of radius √(2/3) σ_y (scale by
/// √(2/3) σ_y / `trial_norm`), and the new stress and von Mises stress.
pub(crate) fn radial_return(t: &Trial, sigma_y: f64, trial_norm: f64) -> (Tensor, Tensor, f64) {
    let scale = (2.0f64 / 3.0).sqrt() * sigma_y / trial_norm;
    let mut dev = t.deviator;
    for v in &mut dev {
        *v *= scale;
    }
    let mut stress = dev;
    for c in [0, 4, 8] {
        stress[c] += t.spherical;
    }
    let vm = (3.0 / 2.0 * contract(&dev, &dev)).sqrt();
    (dev, stress, vm)
}

/// ε̄ᵖ_{n+1} = ε̄ᵖ_n + max(0, √(2/3) Δeᵖ:n̄) (spec §3.7), after a return to `dev_np1`.
pub(crate) fn plastic_strain_increment(
    g: f64,
    t: &Trial,
    dev_np1: &Tensor,
    trial_norm: f64,
    stress_n: &Tensor,
    eqps_n: f64,
) -> f64 {
    let (dev_n, _) = deviator(stress_n);
    let norm_n = 1.0e-20f64.max(contract(&dev_n, &dev_n).sqrt());
    let mut a = [0.0; 9];
    let mut b = [0.0; 9];
    for c in 0..9 {
        a[c] = t.deviatoric_strain_inc[c] - (dev_np1[c] - dev_n[c]) / 2.0 / g;
        b[c] = (dev_np1[c] / trial_norm + dev_n[c] / norm_n) / 2.0;
    }
    eqps_n + 0.0f64.max((2.0f64 / 3.0).sqrt() * contract(&a, &b))
}

/// The J2 return mapping of the hardening correspondence models (Peridigm's
/// `isotropic_hardening_correspondence.cxx`, which `viscoplastic_needleman_correspondence.cxx`
/// repeats): the elastic trial, a step inside the initial surface `sigma_y0` stays elastic;
/// otherwise `flow(scalar_inc, norm_n)` gives the model's flow stress after the step from
/// n̄:Δe and |s_n|, and a trial above it returns radially.
#[expect(
    clippy::too_many_arguments,
    reason = "the update reads the point's state explicitly"
)]
pub(crate) fn hardening_return(
    k: f64,
    g: f64,
    d: &Tensor,
    dt: f64,
    stress_n: &Tensor,
    eqps_n: f64,
    sigma_y0: f64,
    flow: impl FnOnce(f64, f64) -> f64,
) -> StressUpdate {
    hardening_return_onto(k, g, d, dt, stress_n, eqps_n, sigma_y0, true, flow)
}

/// [`hardening_return`], where `check_surface` false returns a plastic step onto the flow
/// stress whether or not the trial lies above it (the bond loops of Peridigm's power-law
/// hypoelastic update, `updateBondLevelElasticIsotropicPowerlawHardeningPlasticCauchyStress`,
/// skip that test).
#[expect(
    clippy::too_many_arguments,
    reason = "the update reads the point's state explicitly"
)]
pub(crate) fn hardening_return_onto(
    k: f64,
    g: f64,
    d: &Tensor,
    dt: f64,
    stress_n: &Tensor,
    eqps_n: f64,
    sigma_y0: f64,
    check_surface: bool,
    flow: impl FnOnce(f64, f64) -> f64,
) -> StressUpdate {
    let t = trial(k, g, d, dt, stress_n);
    let trial_norm = 1.0e-20f64.max(t.norm_sq.sqrt());
    let vm = (3.0 / 2.0 * t.norm_sq).sqrt();
    let elastic = StressUpdate {
        stress: t.stress,
        von_mises: vm,
        equivalent_plastic_strain: eqps_n,
    };
    if vm < sigma_y0 {
        return elastic;
    }
    let scalar_inc = contract(&t.deviator, &t.deviatoric_strain_inc) / trial_norm;
    let (dev_n, _) = deviator(stress_n);
    let norm_n = contract(&dev_n, &dev_n).sqrt();
    let sigma_y = flow(scalar_inc, norm_n);
    if !check_surface || vm > sigma_y {
        let (dev, stress, vm) = radial_return(&t, sigma_y, trial_norm);
        StressUpdate {
            stress,
            von_mises: vm,
            equivalent_plastic_strain: plastic_strain_increment(
                g, &t, &dev, trial_norm, stress_n, eqps_n,
            ),
        }
    } else {
        elastic
    }
}

impl ElasticPlasticCorrespondenceParams {
    /// The radial-return update for bulk modulus `k`, shear modulus `g`.
    pub fn update_stress(
        &self,
        k: f64,
        g: f64,
        d: &Tensor,
        dt: f64,
        stress_n: &Tensor,
        eqps_n: f64,
    ) -> StressUpdate {
        let t = trial(k, g, d, dt, stress_n);
        let vm = (3.0 / 2.0 * t.norm_sq).sqrt();
        if vm > self.yield_stress {
            let trial_norm = 1.0e-20f64.max(t.norm_sq.sqrt());
            let (dev, stress, vm) = radial_return(&t, self.yield_stress, trial_norm);
            StressUpdate {
                stress,
                von_mises: vm,
                equivalent_plastic_strain: plastic_strain_increment(
                    g, &t, &dev, trial_norm, stress_n, eqps_n,
                ),
            }
        } else {
            StressUpdate {
                stress: t.stress,
                von_mises: vm,
                equivalent_plastic_strain: eqps_n,
            }
        }
    }
}
