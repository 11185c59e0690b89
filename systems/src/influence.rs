//! Influence functions ω(ζ, δ): the weight of a bond of reference length ζ in a family of
//! horizon δ (Peridigm `src/core/Peridigm_InfluenceFunction.cpp`; spec §2; Users Guide §3.2.3).
//!
//! | deck name | ω(ζ, δ) |
//! |---|---|
//! | `One` (default) | 1 |
//! | `Parabolic Decay` | 0 if ζ > δ; with s = ζ/δ: 1 if s < ½, else −4s² + 4s |
//! | `Gaussian` | exp(−ζ²/(0.16 δ²)), no cut-off (0.16 = 0.4²) |
//! | anything else | a user function of `zeta` and `horizon`, result in `value` |
//!
//! Used by the LPS weighted volume, dilatation, force and stored energy (spec §3.1); not by the
//! bond-based force, the critical time step or contact (spec §2). The weights only depend on
//! reference data, so they are computed once per bond ([`BondInfluence`]).
use bevy_ecs::prelude::*;
use rayon::prelude::*;

use crate::function::{Function, FunctionError};

/// Variables a user-defined influence function may use, in `eval` order.
pub const INFLUENCE_VARIABLES: &[&str] = &["zeta", "horizon"];

/// The influence function chosen by `Discretization → Influence Function`.
#[derive(Debug, Clone, Default)]
pub enum InfluenceFunction {
    /// ω = 1.
    #[default]
    One,
    /// Parabolic decay to zero at the horizon.
    ParabolicDecay,
    /// Gaussian with standard deviation 0.4δ/√2.
    Gaussian,
    /// A user expression of `zeta` and `horizon`.
    User(Function),
}

impl InfluenceFunction {
    /// The function named `name`: a predefined one (exact spelling, as Peridigm matches it),
    /// otherwise the name is compiled as a user function.
    ///
    /// # Errors
    /// The user expression does not compile.
    pub fn from_name(name: &str) -> Result<Self, FunctionError> {
        Ok(match name {
            "One" => InfluenceFunction::One,
            "Parabolic Decay" => InfluenceFunction::ParabolicDecay,
            "Gaussian" => InfluenceFunction::Gaussian,
            _ => InfluenceFunction::User(Function::compile(name, INFLUENCE_VARIABLES)?),
        })
    }

    /// ω(ζ, δ).
    #[inline]
    pub fn omega(&self, zeta: f64, horizon: f64) -> f64 {
        match self {
            InfluenceFunction::One => 1.0,
            InfluenceFunction::ParabolicDecay => {
                if zeta > horizon {
                    return 0.0;
                }
                let s = zeta / horizon;
                if s < 0.5 { 1.0 } else { -4.0 * s * s + 4.0 * s }
            }
            InfluenceFunction::Gaussian => (-(zeta * zeta) / (0.16 * horizon * horizon)).exp(),
            InfluenceFunction::User(f) => f.eval(&[zeta, horizon]),
        }
    }
}

/// ω of every bond, computed once from the owner's horizon (bond order of `BondFamily`).
#[derive(Resource, Debug, Default, Clone)]
pub struct BondInfluence(pub Vec<f64>);

impl BondInfluence {
    /// Weights of every bond of `bonds`, with the horizon of each bond's owner.
    ///
    /// # Errors
    /// The index of the first bond whose weight is not finite (a bad user function).
    pub fn new(
        function: &InfluenceFunction,
        bonds: &components::bonds::BondFamily,
        horizon: &[f64],
    ) -> Result<Self, usize> {
        // In parallel over the points, each weight by the same expression, then the first
        // bad bond: the same weights and error for any thread count (issue 24).
        if bonds.offsets.is_empty() {
            return Ok(BondInfluence(Vec::new()));
        }
        let points = bonds.n_points().min(horizon.len());
        let offsets = &bonds.offsets[..points + 1];
        let mut w = vec![0.0; offsets[points]];
        crate::par::for_each_family_mut(offsets, &mut w, |i, family| {
            let first = offsets[i];
            for (k, omega) in family.iter_mut().enumerate() {
                *omega = function.omega(bonds.length[first + k], horizon[i]);
            }
        });
        match w.par_iter().position_first(|omega| !omega.is_finite()) {
            Some(b) => Err(b),
            None => Ok(BondInfluence(w)),
        }
    }

    /// ω of the `n_bonds` bonds: the stored weights, or ones where the pair-force path's
    /// compact layout released them because every weight was 1
    /// (`material::pair_force::compact`).
    pub fn weights(&self, n_bonds: usize) -> std::borrow::Cow<'_, [f64]> {
        if self.0.is_empty() && n_bonds > 0 {
            std::borrow::Cow::Owned(vec![1.0; n_bonds])
        } else {
            std::borrow::Cow::Borrowed(&self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predefined_functions_match_spec_section_2() {
        let one = InfluenceFunction::from_name("One").unwrap();
        assert_eq!(one.omega(0.7, 1.0), 1.0);
        let p = InfluenceFunction::from_name("Parabolic Decay").unwrap();
        assert_eq!(p.omega(0.4, 1.0), 1.0);
        // s = 0.75: −4·0.5625 + 3 = 0.75
        assert!((p.omega(0.75, 1.0) - 0.75).abs() < 1e-15);
        assert_eq!(p.omega(1.2, 1.0), 0.0);
        let g = InfluenceFunction::from_name("Gaussian").unwrap();
        assert!((g.omega(0.4, 1.0) - (-1.0f64).exp()).abs() < 1e-15);
    }

    #[test]
    fn user_function_reads_zeta_and_horizon() {
        let u = InfluenceFunction::from_name("1.0 - zeta/horizon").unwrap();
        assert!((u.omega(0.25, 1.0) - 0.75).abs() < 1e-15);
        assert!(InfluenceFunction::from_name("1.0 - zeta/horizn").is_err());
    }
}
