//! The hardening rules of `Isotropic Hardening Bond Associated Correspondence` and their J2
//! return mapping (Peridigm `src/materials/isotropic_hardening_correspondence.cxx`:
//! `radialReturnPowerlaw` and `radialReturnSaturationExponential`, which
//! `updateElasticIsotropicPowerlawHardeningPlasticCauchyStress`,
//! `updateElasticIsotropicSaturationExponentialHardeningPlasticCauchyStress` and their
//! bond-level twins call for every point and every bond).
//!
//! | rule (`Hardening Rule`) | flow stress σ_y(ε̄ᵖ) | hardening modulus H = dσ_y/dε̄ᵖ |
//! |---|---|---|
//! | `Power-law` | σ_Y (1 + ε̄ᵖ/ε₀)ⁿ | σ_Y n/ε₀ (1 + ε̄ᵖ/ε₀)ⁿ⁻¹ |
//! | `Saturation type exponential` | σ₀ + (σ_s − σ₀)(1 − e^(−c ε̄ᵖ)) + h ε̄ᵖ | c (σ_s − σ₀) e^(−c ε̄ᵖ) + h |
//!
//! (σ_Y `Yield Stress`, ε₀ `Hardening Characteristic Strain`, n `Hardening Exponent`; σ₀
//! `Initial Yield Stress`, σ_s `Saturated Yield Stress`, c `Exponential Constant`, h `Linear
//! Constant`, all in the `Hardening Parameters` list.)
//!
//! The return (Simo & Hughes 1998, *Computational Inelasticity*, box 3.1): the elastic trial
//! of `Elastic Plastic Correspondence` (σ̂^tr = σ̂_n + 2G Δε' + K Δε_v I, σ_vm^tr of its
//! deviator s^tr); elastic when f = σ_vm^tr − σ_y(ε̄ᵖ_n) < 0. Otherwise Newton on
//! f(Δγ) = σ_vm^tr − 3G Δγ − σ_y(ε̄ᵖ_n + Δγ): δ = f/(3G + H), Δγ += δ, ε̄ᵖ += δ, and the
//! stress loses √6 G δ N with N = s^tr/|s^tr| at every iteration, until |f| ≤ 10⁻¹⁶ K;
//! σ_vm = σ_vm^tr − 3G Δγ. Peridigm aborts the run after 100 iterations ("Too many iterations
//! in the plastic radial return"); here the stress becomes NaN, so the force is not finite
//! and the run stops there with a message (see `bond_associated_kinematics`). A NaN residual
//! counts as not converged (Peridigm would leave the loop with it).
//!
//! Peridigm: unlike `Isotropic Hardening Correspondence` (one projected Δλ), this return
//! iterates to the yield surface, and ε̄ᵖ_{n+1} is ε̄ᵖ_n + Δγ (no projection increment).
use super::correspondence::{StressUpdate, Tensor};
use super::elastic_plastic_correspondence::Trial;

/// Peridigm's iteration limit of the return (`maxIterations`).
pub const MAX_ITERATIONS: usize = 100;

/// A `Hardening Rule` with its `Hardening Parameters`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HardeningRule {
    /// `Power-law`: σ_Y (1 + ε̄ᵖ/ε₀)ⁿ.
    PowerLaw {
        /// `Yield Stress` σ_Y.
        yield_stress: f64,
        /// `Hardening Characteristic Strain` ε₀.
        characteristic_strain: f64,
        /// `Hardening Exponent` n.
        exponent: f64,
    },
    /// `Saturation type exponential`: σ₀ + (σ_s − σ₀)(1 − e^(−c ε̄ᵖ)) + h ε̄ᵖ.
    SaturationExponential {
        /// `Initial Yield Stress` σ₀.
        initial_yield_stress: f64,
        /// `Saturated Yield Stress` σ_s.
        saturated_yield_stress: f64,
        /// `Exponential Constant` c.
        exponential_constant: f64,
        /// `Linear Constant` h.
        linear_constant: f64,
    },
}

impl HardeningRule {
    /// The flow stress σ_y(ε̄ᵖ), in Peridigm's operation order.
    pub fn flow_stress(&self, eqps: f64) -> f64 {
        match *self {
            HardeningRule::PowerLaw {
                yield_stress,
                characteristic_strain,
                exponent,
            } => yield_stress * (1.0 + eqps / characteristic_strain).powf(exponent),
            HardeningRule::SaturationExponential {
                initial_yield_stress: s0,
                saturated_yield_stress: ss,
                exponential_constant: c,
                linear_constant: h,
            } => s0 + (ss - s0) * (1.0 - (-c * eqps).exp()) + h * eqps,
        }
    }

    /// The hardening modulus dσ_y/dε̄ᵖ, in Peridigm's operation order.
    pub fn hardening_modulus(&self, eqps: f64) -> f64 {
        match *self {
            HardeningRule::PowerLaw {
                yield_stress,
                characteristic_strain,
                exponent,
            } => {
                yield_stress * exponent / characteristic_strain
                    * (1.0 + eqps / characteristic_strain).powf(exponent - 1.0)
            }
            HardeningRule::SaturationExponential {
                initial_yield_stress: s0,
                saturated_yield_stress: ss,
                exponential_constant: c,
                linear_constant: h,
            } => c * (ss - s0) * (-c * eqps).exp() + h,
        }
    }

    /// σ̂_{n+1}, σ_vm and ε̄ᵖ_{n+1} from the elastic trial `t` (of bulk and shear moduli
    /// `k`, `g`: `elastic_plastic_correspondence::trial`) and ε̄ᵖ_n (Peridigm `radialReturnPowerlaw`,
    /// `radialReturnSaturationExponential`).
    pub(crate) fn return_mapping(
        &self,
        (k, g): (f64, f64),
        t: &Trial,
        eqps_n: f64,
    ) -> StressUpdate {
        let trial_norm = 1.0e-20f64.max(t.norm_sq.sqrt());
        let vm_trial = (3.0 / 2.0 * t.norm_sq).sqrt();
        let mut f = vm_trial - self.flow_stress(eqps_n);
        if f < 0.0 {
            return StressUpdate {
                stress: t.stress,
                von_mises: vm_trial,
                equivalent_plastic_strain: eqps_n,
            };
        }
        let tol = 1.0e-16 * k;
        let flow: Tensor = std::array::from_fn(|c| t.deviator[c] / trial_norm);
        let mut stress = t.stress;
        let mut eqps = eqps_n;
        let mut gamma = 0.0;
        let mut iterations = 0;
        // Written so that a NaN residual (a rule evaluated outside its domain) counts as not
        // converged: Peridigm's `fabs(f) > tol` would leave the loop with that garbage.
        while f.is_nan() || f.abs() > tol {
            iterations += 1;
            if iterations > MAX_ITERATIONS {
                return StressUpdate {
                    stress: [f64::NAN; 9],
                    von_mises: f64::NAN,
                    equivalent_plastic_strain: f64::NAN,
                };
            }
            let delta = f / (3.0 * g + self.hardening_modulus(eqps));
            gamma += delta;
            eqps += delta;
            let step = 6.0f64.sqrt() * g * delta;
            for (s, n) in stress.iter_mut().zip(&flow) {
                *s -= step * n;
            }
            f = vm_trial - 3.0 * g * gamma - self.flow_stress(eqps);
        }
        StressUpdate {
            stress,
            von_mises: vm_trial - 3.0 * g * gamma,
            equivalent_plastic_strain: eqps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::elastic_plastic_correspondence::{contract, deviator, trial};

    const K: f64 = 1.6e11;
    const G: f64 = 8.0e10;

    fn power_law() -> HardeningRule {
        HardeningRule::PowerLaw {
            yield_stress: 3.0e8,
            characteristic_strain: 2.0e-3,
            exponent: 0.3,
        }
    }

    fn saturation(linear_constant: f64) -> HardeningRule {
        HardeningRule::SaturationExponential {
            initial_yield_stress: 3.0e8,
            saturated_yield_stress: 5.0e8,
            exponential_constant: 40.0,
            linear_constant,
        }
    }

    /// One uniaxial-stress step of axial strain increment `de` (Δt = 1): the lateral strain
    /// increment is solved by bisection so that σ̂_yy = σ̂_zz = 0 (σ̂_yy rises with it, and
    /// the bracket between 0 and −de holds the root: −ν de when elastic, −de/2 when flowing).
    fn uniaxial_stress_step(
        rule: &HardeningRule,
        stress_n: &Tensor,
        eqps_n: f64,
        de: f64,
    ) -> StressUpdate {
        let at = |lateral: f64| {
            let d = [de, 0.0, 0.0, 0.0, lateral, 0.0, 0.0, 0.0, lateral];
            rule.return_mapping((K, G), &trial(K, G, &d, 1.0, stress_n), eqps_n)
        };
        let (mut lo, mut hi) = ((-de).min(0.0), (-de).max(0.0));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if at(mid).stress[4] > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        at(0.5 * (lo + hi))
    }

    /// Drives `rule` in uniaxial stress to axial strain `steps · de` and checks every step
    /// against the closed form: σ = E ε below σ_y(0) with ε̄ᵖ = 0; past it σ_xx = σ_vm =
    /// σ_y(ε̄ᵖ) to 1e-10 and ε = σ/E + ε̄ᵖ (the plastic axial strain is ε̄ᵖ in uniaxial
    /// stress) to 1e-10 of ε. Returns (σ̂, ε̄ᵖ) of the last step.
    fn drive(rule: &HardeningRule, de: f64, steps: usize) -> (Tensor, f64) {
        let e_mod = 9.0 * K * G / (3.0 * K + G);
        let sigma_0 = rule.flow_stress(0.0);
        let mut stress = [0.0; 9];
        let mut eqps = 0.0;
        let mut yielded = false;
        for n in 1..=steps {
            let strain = de * n as f64;
            let u = uniaxial_stress_step(rule, &stress, eqps, de);
            let sxx = u.stress[0];
            assert!(
                u.stress[4].abs() < 1.0e-6 * sigma_0,
                "σ_yy = {}",
                u.stress[4]
            );
            assert!(
                u.stress[8].abs() < 1.0e-6 * sigma_0,
                "σ_zz = {}",
                u.stress[8]
            );
            let (dev, _) = deviator(&u.stress);
            let vm = (1.5 * contract(&dev, &dev)).sqrt();
            assert!((vm - u.von_mises).abs() < 1.0e-10 * sigma_0);
            if e_mod * strain < sigma_0 {
                // Before the first yield: Hooke's law, no plastic strain.
                assert_eq!(u.equivalent_plastic_strain, 0.0, "step {n}");
                assert!((sxx - e_mod * strain).abs() < 1.0e-10 * sigma_0, "step {n}");
            } else {
                yielded = true;
                let flow = rule.flow_stress(u.equivalent_plastic_strain);
                assert!(
                    u.equivalent_plastic_strain > eqps,
                    "step {n}: no plastic flow"
                );
                assert!(
                    (sxx - flow).abs() < 1.0e-10 * flow,
                    "step {n}: σ_xx = {sxx}, σ_y(ε̄ᵖ) = {flow}"
                );
                let total = sxx / e_mod + u.equivalent_plastic_strain;
                assert!(
                    (total - strain).abs() < 1.0e-10 * strain,
                    "step {n}: σ/E + ε̄ᵖ = {total}, ε = {strain}"
                );
            }
            stress = u.stress;
            eqps = u.equivalent_plastic_strain;
        }
        assert!(yielded, "the load never reached the yield stress");
        (stress, eqps)
    }

    #[test]
    fn power_law_return_follows_the_power_law_in_uniaxial_stress() {
        // Yield at 3e8 / E = 1.5e-3; driven to 1 % strain in 40 steps.
        let rule = power_law();
        let (stress, eqps) = drive(&rule, 2.5e-4, 40);
        let sigma = stress[0];
        let expected = 3.0e8 * (1.0 + eqps / 2.0e-3).powf(0.3);
        assert!((sigma - expected).abs() < 1.0e-10 * expected);
        assert!(sigma > 1.5 * 3.0e8, "{sigma}: the power law hardens");
    }

    #[test]
    fn saturation_return_follows_the_rule_and_tends_to_the_saturated_stress() {
        // h = 0: after ε̄ᵖ ≈ 0.6 (e^(−40·0.6) ≈ 4e-11) the flow stress is σ_s to 1e-9.
        let (stress, eqps) = drive(&saturation(0.0), 5.0e-3, 120);
        let sigma = stress[0];
        assert!(eqps > 0.55, "{eqps}");
        assert!((sigma - 5.0e8).abs() < 1.0e-9 * 5.0e8, "σ = {sigma}");
        // With a linear term the stress keeps rising with slope h past saturation.
        let h = 1.0e9;
        let (stress, eqps) = drive(&saturation(h), 5.0e-3, 120);
        let sigma = stress[0];
        let expected = 5.0e8 + h * eqps;
        assert!((sigma - expected).abs() < 1.0e-9 * expected, "σ = {sigma}");
    }

    #[test]
    fn elastic_steps_and_unloading_keep_the_plastic_strain() {
        let rule = power_law();
        let (stress, e) = drive(&rule, 2.5e-4, 20);
        assert!(e > 0.0);
        // An elastic step back from the yield surface keeps ε̄ᵖ.
        let back = uniaxial_stress_step(&rule, &stress, e, -1.0e-4);
        assert_eq!(back.equivalent_plastic_strain, e);
        assert!(back.stress[0] < stress[0]);
    }

    #[test]
    fn a_return_that_cannot_converge_gives_nan_not_a_panic() {
        // c < 0 makes σ_y fall exponentially: f(Δγ) = σ_vm^tr − 3G Δγ − σ_y has its minimum
        // near Δγ = ln(3G/(|c|(σ_s − σ₀)))/|c| = 1.8e-4, where it is still ≈ 1.3e9 > 0, so no
        // return exists; Newton wanders until the iteration limit, where Peridigm aborts.
        let rule = HardeningRule::SaturationExponential {
            initial_yield_stress: 3.0e8,
            saturated_yield_stress: 5.0e8,
            exponential_constant: -1.0e3,
            linear_constant: 0.0,
        };
        let d = [1.0e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let u = rule.return_mapping((K, G), &trial(K, G, &d, 1.0, &[0.0; 9]), 0.0);
        assert!(u.stress.iter().all(|s| s.is_nan()), "{:?}", u.stress);
        assert!(u.von_mises.is_nan());
    }
}
