//! The stabilisations of DLR's Peridigm fork for the classic correspondence models
//! (PeriHub/Peridigm `src/materials/Peridigm_CorrespondenceMaterial.cpp`, the base class of
//! `Elastic`, `Elastic Plastic`, `Isotropic Hardening`, `Viscoplastic Needleman`, `User` and
//! `Linear Elastic Correspondence`): its `Stabilizaton Type` (sic) replaces the hourglass force.
//!
//! | `Stabilizaton Type` | fork | bond force added to ω P K⁻¹ ξ |
//! |---|---|---|
//! | `Bond Based` | type 1, `computeHourglassForce` with the block's K | Peridigm's hourglass force, 18 C_hg K/(π δ⁴) |
//! | `State Based` | type 2, `computeCorrespondenceStabilityForce` | ω 18 C_hg K/(π δ⁵) (η − F ξ) (Silling 2017) |
//! | `Global Stiffness` | type 3, `createHourglassStiffness` in `computeForcesAndStresses` | ω C_hg H (η − F ξ), H of C and K⁻¹ (Wan et al. 2019) |
//!
//! The base class reads `Hourglass Coefficient` only with a `Stabilizaton Type` and gets the
//! stiffness C of `Global Stiffness` from `getStiffnessmatrix` on the material's parameters,
//! whatever the derived model: the isotropic C of the block's K and G unless the list has a
//! `Material Symmetry` (`Linear Elastic Correspondence`, whose C may be anisotropic and
//! rotated by the point's `Local_Angles`). `Bond Based` is this build's hourglass force (the
//! block's `hourglass_coefficient`); the other two are the per-point tensor H_i of
//! [`CorrespondenceState::global_stiffness`](super::correspondence::CorrespondenceState).
use super::correspondence::{CorrespondenceLaw, CorrespondenceParams, IDENTITY, Tensor, ZERO};
use super::linear_elastic_correspondence::Stiffness;

/// How zero-energy modes are suppressed (the fork's `m_stabilizationType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stabilization {
    /// `Global Stiffness` (type 3, the default): Wan et al.'s stiffness-based bond force.
    GlobalStiffness,
    /// `Bond Based` (type 1): Peridigm's hourglass force.
    BondBased,
    /// `State Based` (type 2): Silling 2017 (doi:10.1016/j.cma.2017.03.043), the bond force
    /// ω 18 C_hg K/(π δ⁵) (η − F ξ) (fork `computeCorrespondenceStabilityForce`, whose
    /// normalisation ω₀ is set to 1).
    StateBased,
}

/// The `State Based` or `Global Stiffness` stabilisation of a correspondence model other than
/// `Linear Elastic Correspondence` (which keeps its own, with its anisotropic stiffness).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForkStabilization {
    /// `State Based` or `Global Stiffness` (`Bond Based` is the hourglass force).
    pub kind: Stabilization,
    /// C_hg, the `Hourglass Coefficient`.
    pub coefficient: f64,
    /// C of `getStiffnessmatrix` (isotropic from K and G).
    pub stiffness: Stiffness,
}

impl ForkStabilization {
    /// H_i of a point with shape-tensor inverse `k_inv`, bulk modulus `k` and horizon `delta`.
    pub fn hourglass_stiffness(&self, k_inv: &Tensor, k: f64, delta: f64) -> Tensor {
        hourglass_stiffness(
            self.kind,
            self.coefficient,
            || self.stiffness.full(),
            k_inv,
            k,
            delta,
        )
    }
}

/// H_i of the bond force ω H_i (η − F_i ξ): C_hg H(C, K⁻¹) of `Global Stiffness` with C the
/// (rotated) stiffness `stiffness()`, 18 C_hg K/(π δ⁵) I of `State Based`, zero for `Bond
/// Based` or C_hg = 0. H is the fork's `createHourglassStiffness`, term by term, including its
/// choice of C entries for the off-diagonal terms (it reads C[3][5] where the contraction
/// C_ijkl K⁻¹_kl has C[4][5], and the like): those entries vanish for an orthotropic stiffness
/// in its own frame, so only rotated anisotropic blocks see them.
pub fn hourglass_stiffness(
    kind: Stabilization,
    c_hg: f64,
    stiffness: impl FnOnce() -> [[f64; 6]; 6],
    k_inv: &Tensor,
    k: f64,
    delta: f64,
) -> Tensor {
    if kind == Stabilization::BondBased || c_hg == 0.0 {
        return [0.0; 9];
    }
    if kind == Stabilization::StateBased {
        let first = 18.0 * c_hg * k / std::f64::consts::PI;
        let c = first / (delta * delta * delta * delta * delta);
        return [c, 0.0, 0.0, 0.0, c, 0.0, 0.0, 0.0, c];
    }
    let c = stiffness();
    let s = k_inv;
    let h0 = s[0] * c[0][0]
        + s[1] * c[0][5]
        + s[2] * c[0][4]
        + s[3] * c[0][5]
        + s[4] * c[0][1]
        + s[5] * c[0][3]
        + s[6] * c[0][4]
        + s[7] * c[0][3]
        + s[8] * c[0][2];
    let h1 = s[0] * c[0][5]
        + s[1] * c[5][5]
        + s[2] * c[3][5]
        + s[3] * c[5][5]
        + s[4] * c[1][5]
        + s[5] * c[3][4]
        + s[6] * c[3][5]
        + s[7] * c[3][4]
        + s[8] * c[2][3];
    let h2 = s[0] * c[0][4]
        + s[1] * c[3][5]
        + s[2] * c[4][4]
        + s[3] * c[3][5]
        + s[4] * c[1][4]
        + s[5] * c[4][5]
        + s[6] * c[4][4]
        + s[7] * c[4][5]
        + s[8] * c[2][4];
    let h4 = s[0] * c[0][1]
        + s[1] * c[1][5]
        + s[2] * c[1][4]
        + s[3] * c[1][5]
        + s[4] * c[1][1]
        + s[5] * c[1][3]
        + s[6] * c[1][4]
        + s[7] * c[1][3]
        + s[8] * c[1][2];
    let h5 = s[0] * c[0][3]
        + s[1] * c[3][4]
        + s[2] * c[4][5]
        + s[3] * c[3][4]
        + s[4] * c[1][3]
        + s[5] * c[3][3]
        + s[6] * c[4][5]
        + s[7] * c[3][3]
        + s[8] * c[2][3];
    let h8 = s[0] * c[0][2]
        + s[1] * c[2][3]
        + s[2] * c[2][4]
        + s[3] * c[2][3]
        + s[4] * c[1][2]
        + s[5] * c[2][3]
        + s[6] * c[2][4]
        + s[7] * c[2][3]
        + s[8] * c[2][2];
    let h = [h0, h1, h2, h1, h4, h5, h2, h5, h8];
    h.map(|v| c_hg * v)
}

/// H_i of a point of a correspondence block (`rotation`: its material rotation, read by
/// `Linear Elastic Correspondence` only); zero without a stiffness-based stabilisation.
pub fn point_hourglass_stiffness(
    params: &CorrespondenceParams,
    k_inv: &Tensor,
    rotation: Option<&Tensor>,
    delta: f64,
) -> Tensor {
    match (&params.law, &params.stabilization) {
        (CorrespondenceLaw::LinearElastic(lp), _) => lp.hourglass_stiffness(
            k_inv,
            rotation.unwrap_or(&IDENTITY),
            params.bulk_modulus,
            delta,
        ),
        (_, Some(s)) => s.hourglass_stiffness(k_inv, params.bulk_modulus, delta),
        _ => ZERO,
    }
}

/// Whether a block's points carry an H_i.
pub fn has_hourglass_stiffness(params: &CorrespondenceParams) -> bool {
    point_hourglass_stiffness(params, &IDENTITY, Some(&IDENTITY), 1.0) != ZERO
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::elastic_correspondence::ElasticCorrespondenceParams;
    use crate::material::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams;
    use crate::material::linear_elastic_correspondence::{
        LinearElasticCorrespondenceParams, isotropic_stiffness,
    };

    fn with(
        law: CorrespondenceLaw,
        stabilization: Option<ForkStabilization>,
    ) -> CorrespondenceParams {
        CorrespondenceParams {
            bulk_modulus: 5.0,
            shear_modulus: 3.0,
            hourglass_coefficient: 0.0,
            stabilization,
            law,
        }
    }

    fn fork(kind: Stabilization, coefficient: f64) -> Option<ForkStabilization> {
        Some(ForkStabilization {
            kind,
            coefficient,
            stiffness: Stiffness::from_full(&isotropic_stiffness(5.0, 3.0)),
        })
    }

    /// The stiffness by hand on an elastic and a plastic model: with K⁻¹ of ones each entry of
    /// H sums one row of C over the nine (k, l) pairs, so H_xx = C11 + 2 C12 = 3K and
    /// H_xy = 2 C66 = 2G, times C_hg = 2; `State Based` is 18 C_hg K/(π δ⁵) I; `Bond Based`
    /// (the hourglass force) and a model without a stabilisation have none.
    #[test]
    fn hourglass_stiffness_of_each_stabilization_on_elastic_and_plastic_models() {
        let laws = [
            CorrespondenceLaw::Elastic(ElasticCorrespondenceParams {
                thermal_expansion: 0.0,
            }),
            CorrespondenceLaw::ElasticPlastic(ElasticPlasticCorrespondenceParams {
                yield_stress: 1.0,
            }),
        ];
        let (k, g) = (5.0, 3.0);
        for law in laws {
            let p = with(law, fork(Stabilization::GlobalStiffness, 2.0));
            assert!(has_hourglass_stiffness(&p));
            let h = point_hourglass_stiffness(&p, &[1.0; 9], None, 1.0);
            let (d, o) = (2.0 * 3.0 * k, 2.0 * 2.0 * g);
            let expect = [d, o, o, o, d, o, o, o, d];
            for c in 0..9 {
                assert!((h[c] - expect[c]).abs() < 1e-12, "{c}: {h:?}");
            }
            let p = with(law, fork(Stabilization::StateBased, 2.0));
            let c = 18.0 * 2.0 * k / std::f64::consts::PI / 32.0;
            assert_eq!(
                point_hourglass_stiffness(&p, &[1.0; 9], None, 2.0),
                [c, 0.0, 0.0, 0.0, c, 0.0, 0.0, 0.0, c]
            );
            for p in [
                with(law, None),
                with(law, fork(Stabilization::GlobalStiffness, 0.0)),
            ] {
                assert!(!has_hourglass_stiffness(&p));
                assert_eq!(point_hourglass_stiffness(&p, &[1.0; 9], None, 2.0), ZERO);
            }
        }
    }

    /// The isotropic stiffness of another model gives `Linear Elastic Correspondence`'s H of
    /// the same constants bit for bit (the fork's base class builds both from
    /// `getStiffnessmatrix`), for a general K⁻¹.
    #[test]
    fn another_models_stiffness_is_the_linear_elastic_one_of_its_constants() {
        let k_inv = [0.7, 0.1, -0.2, 0.1, 0.9, 0.05, -0.2, 0.05, 1.3];
        let lec = with(
            CorrespondenceLaw::LinearElastic(LinearElasticCorrespondenceParams {
                stiffness: Stiffness::from_full(&isotropic_stiffness(5.0, 3.0)),
                stabilization: Stabilization::GlobalStiffness,
                global_stiffness_coefficient: 0.4,
            }),
            None,
        );
        let elastic = with(
            CorrespondenceLaw::Elastic(ElasticCorrespondenceParams {
                thermal_expansion: 0.0,
            }),
            fork(Stabilization::GlobalStiffness, 0.4),
        );
        assert_eq!(
            point_hourglass_stiffness(&lec, &k_inv, None, 1.5),
            point_hourglass_stiffness(&elastic, &k_inv, None, 1.5)
        );
    }
}
