//! `Partial_Stress`: the stress a point's own bonds carry, σ^p_i = Σ_j T_ij ⊗ ξ_ij V_j, with
//! row a the force component T_a and column b the reference-bond component ξ_b (Peridigm's
//! `psOwned[3a + b] += T_a ξ_b V_j`).
//!
//! Peridigm computes it in two places, with the force state of the model:
//!
//! * `Elastic` with `Compute Partial Stress: true` (`src/materials/elastic.cxx`,
//!   `computeInternalForceLinearElastic`): T_ij = t_ij M_ij, the scalar force state along the
//!   deformed bond direction M = η/|η|; without the flag the field does not exist.
//! * every correspondence model, always (`src/materials/Peridigm_CorrespondenceMaterial.cpp`,
//!   `computeForce`): T_ij = ω P_i K_i⁻¹ ξ, the Piola part only (the hourglass force is added
//!   to the force density after the partial stress is summed). Since K_i = Σ ω ξ⊗ξ V_j over the
//!   same bonds, σ^p_i = P_i K_i⁻¹ K_i = P_i up to rounding, the first Piola–Kirchhoff stress,
//!   at every point, boundary points included.
//!
//! Only the bonds a point owns enter (Peridigm sums into the owner's tensor only), each term in
//! the family's order, so the result does not depend on the thread count.
use components::DVec3;
use components::bonds::BondFamily;

use super::correspondence::{Tensor, ZERO, mul_vec};
use crate::par;

/// Adds T ⊗ ξ V to `sum`, in Peridigm's component order (T_x ξ_x, T_x ξ_y, …, T_z ξ_z).
#[inline]
fn add_term(sum: &mut Tensor, t: DVec3, xi: DVec3, v: f64) {
    let (t, xi) = (t.to_array(), xi.to_array());
    for a in 0..3 {
        for b in 0..3 {
            sum[3 * a + b] += t[a] * xi[b] * v;
        }
    }
}

/// σ^p_i = Σ_j (t_ij M_ij) ⊗ ξ_ij V_j of the points where `selected(i)` (zero elsewhere), from
/// the scalar force states `t` (one per bond) of an LPS-type model; M_ij = η/|η| is formed as
/// Peridigm does, t·η_a/|η|. A bond with t = 0 adds nothing (a broken bond, or one whose ends
/// coincide, where Peridigm would divide by |η| = 0).
pub fn scalar_state(
    bonds: &BondFamily,
    x: &[DVec3],
    y: &[DVec3],
    volume: &[f64],
    t: &[f64],
    selected: impl Fn(usize) -> bool + Sync,
    out: &mut [Tensor],
) {
    par::fill_per_point(out, |i| {
        let mut sum = ZERO;
        if !selected(i) {
            return sum;
        }
        for b in bonds.range(i) {
            if t[b] == 0.0 {
                continue;
            }
            let j = bonds.neighbors[b] as usize;
            let eta = y[j] - y[i];
            let dy = eta.length();
            let force = DVec3::new(t[b] * eta.x / dy, t[b] * eta.y / dy, t[b] * eta.z / dy);
            add_term(&mut sum, force, x[j] - x[i], volume[j]);
        }
        sum
    });
}

/// σ^p_i = Σ_j (ω_ij A_i ξ_ij) ⊗ ξ_ij V_j of the correspondence points where `selected(i)`
/// (zero elsewhere), with A_i = P_i K_i⁻¹ the force tensor of the last evaluation.
pub fn correspondence(
    bonds: &BondFamily,
    omega: &[f64],
    x: &[DVec3],
    volume: &[f64],
    force_tensor: &[Tensor],
    selected: impl Fn(usize) -> bool + Sync,
    out: &mut [Tensor],
) {
    par::fill_per_point(out, |i| {
        let mut sum = ZERO;
        if !selected(i) {
            return sum;
        }
        for b in bonds.range(i) {
            let j = bonds.neighbors[b] as usize;
            let xi = x[j] - x[i];
            add_term(
                &mut sum,
                omega[b] * mul_vec(&force_tensor[i], xi),
                xi,
                volume[j],
            );
        }
        sum
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::correspondence::{invert, mul, mul_transpose_right, shape_tensor};
    use crate::material::elastic::{ElasticParams, bond_force_states, dilatation, weighted_volume};

    /// Two points of volumes 1 and 0.5, 2 apart along x, point 1 moved by (0.02, 0.01, 0).
    fn pair() -> (BondFamily, Vec<DVec3>, Vec<DVec3>, Vec<f64>) {
        let x = vec![DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0)];
        let bonds = BondFamily::from_lists(&[vec![1], vec![0]], &x);
        let y = vec![x[0], x[1] + DVec3::new(0.02, 0.01, 0.0)];
        (bonds, x, y, vec![1.0, 0.5])
    }

    #[test]
    fn two_point_lps_partial_stress_is_peridigms_formula_by_hand() {
        let (bonds, x, y, vol) = pair();
        let (k, g) = (3.0, 2.0);
        let mut m = vec![0.0; 2];
        weighted_volume(&bonds, &[1.0; 2], &vol, |_| true, &mut m);
        let mut theta = vec![0.0; 2];
        dilatation(
            &bonds,
            &[1.0; 2],
            &y,
            &vol,
            &[0.0; 2],
            &m,
            |_| Some(0.0),
            &mut theta,
        );
        let p = ElasticParams {
            bulk_modulus: k,
            shear_modulus: g,
            thermal_expansion: 0.0,
            compute_partial_stress: true,
        };
        let mut t = vec![0.0; 2];
        bond_force_states(
            &bonds,
            &[1.0; 2],
            &y,
            &[0.0; 2],
            &m,
            &theta,
            &[0.0; 2],
            |_| Some(p),
            &mut t,
        );
        let mut ps = vec![ZERO; 2];
        scalar_state(&bonds, &x, &y, &vol, &t, |_| true, &mut ps);
        // By hand (spec §3.1, ω = 1): |η| = √(2.02² + 0.01²), e = |η| − 2; point 0 sees V_1 =
        // 0.5, so m_0 = 4·0.5 = 2, θ_0 = 3/m ζ e V = 1.5 e, α = 15G/m = 15,
        // t = θ(3K/m − α/3)ζ + α e, and σ^p_0 = t η/|η| ⊗ ξ V_1 with ξ = (2, 0, 0).
        let len = (2.02f64 * 2.02 + 0.01 * 0.01).sqrt();
        let e = len - 2.0;
        let (m0, v1) = (2.0, 0.5);
        let theta0 = 3.0 / m0 * 2.0 * e * v1;
        let alpha = 15.0 * g / m0;
        let t0 = theta0 * (3.0 * k / m0 - alpha / 3.0) * 2.0 + alpha * e;
        assert!(
            (t[0] - t0).abs() < 1e-15 * t0.abs().max(1.0),
            "{} {t0}",
            t[0]
        );
        let expected_0 = [
            t0 * 2.02 / len * 2.0 * v1,
            0.0,
            0.0,
            t0 * 0.01 / len * 2.0 * v1,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        for (c, (got, want)) in ps[0].iter().zip(&expected_0).enumerate() {
            assert!((got - want).abs() < 1e-15, "component {c}: {got} vs {want}");
        }
        // Point 1 owns the reverse bond: ξ = (−2, 0, 0), M = −η/|η|, V_0 = 1, m_1 = 4.
        let (m1, v0) = (4.0, 1.0);
        let theta1 = 3.0 / m1 * 2.0 * e * v0;
        let alpha1 = 15.0 * g / m1;
        let t1 = theta1 * (3.0 * k / m1 - alpha1 / 3.0) * 2.0 + alpha1 * e;
        assert!((ps[1][0] - t1 * 2.02 / len * 2.0 * v0).abs() < 1e-15);
        assert!((ps[1][3] - t1 * 0.01 / len * 2.0 * v0).abs() < 1e-15);
        // The force density Peridigm assembles from the same states: f_0 = (t_01 + t_10) M V.
        let mut f = vec![DVec3::ZERO; 2];
        super::super::force_density(&bonds, &t, &y, &vol, &mut f);
        let m_dir = (y[1] - y[0]) / len;
        let f0 = t0 * m_dir * v1 + t1 * m_dir * v1;
        assert!((f[0] - f0).length() < 1e-15, "{:?} vs {f0:?}", f[0]);
        // Unselected points and broken bonds give zero.
        scalar_state(&bonds, &x, &y, &vol, &[0.0, t[1]], |i| i == 0, &mut ps);
        assert_eq!(ps, vec![ZERO; 2]);
    }

    #[test]
    fn correspondence_partial_stress_is_the_piola_stress() {
        // A point with six neighbours at unequal distances and volumes, and an arbitrary
        // (non-symmetric) force tensor A: Σ ω (A ξ) ⊗ ξ V = A K.
        let x = vec![
            DVec3::ZERO,
            DVec3::new(1.0, 0.1, 0.0),
            DVec3::new(-0.9, 0.0, 0.2),
            DVec3::new(0.0, 1.1, 0.0),
            DVec3::new(0.1, -1.0, 0.0),
            DVec3::new(0.0, 0.2, 1.2),
            DVec3::new(0.0, 0.0, -0.8),
        ];
        let mut lists = vec![Vec::new(); 7];
        lists[0] = vec![1, 2, 3, 4, 5, 6];
        let bonds = BondFamily::from_lists(&lists, &x);
        let vol = vec![1.0, 0.5, 1.5, 1.0, 0.7, 1.2, 0.9];
        let omega: Vec<f64> = (0..6).map(|b| 1.0 / (1.0 + f64::from(b))).collect();
        let p: Tensor = [3.0, 0.5, -0.2, 0.4, 2.0, 0.1, -0.3, 0.6, 1.0];
        let k = shape_tensor(&bonds, &omega, &x, &vol, 0);
        let (k_inv, _) = invert(&k).unwrap();
        let a = mul(&p, &k_inv);
        let mut tensors = vec![ZERO; 7];
        tensors[0] = a;
        let mut ps = vec![ZERO; 7];
        correspondence(&bonds, &omega, &x, &vol, &tensors, |i| i == 0, &mut ps);
        assert!(ps[1..].iter().all(|t| *t == ZERO));
        for (c, (got, want)) in ps[0].iter().zip(&p).enumerate() {
            assert!((got - want).abs() < 1e-14, "component {c}: {got} vs {want}");
        }
        // Not the transpose: the rows are force components.
        let pt = mul_transpose_right(&super::super::correspondence::IDENTITY, &p);
        assert!((ps[0][1] - pt[1]).abs() > 0.05);
    }
}
