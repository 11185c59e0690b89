//! Kinematics of the hypoelastic (semi-Lagrangian, bond-associated) correspondence models:
//! gradient weights in the current configuration, the point and bond velocity gradients, the
//! non-homogeneity integral and the bond force state. Everything is evaluated on the current
//! bonds η = y_j − y_i with the `Actual Horizon` δ, and volumes are current, J_j V_j.
//!
//! Behzadinasab & Foster 2020, "A semi-Lagrangian constitutive correspondence framework for
//! peridynamics", doi:10.1016/j.jmps.2019.103862; Peridigm `src/materials/correspondence.cxx`
//! (`computeGradientWeights`, `invertAndCond`, `computeVelocityGradient`,
//! `computeBondLevelVelocityGradient`, `updateDeformationGradient`,
//! `computeGreenLagrangeStrain`, `computeNonhomogeneityIntegral`, `computeWeightedVolume`,
//! `computeUndamagedWeightedVolume`) and `Peridigm_HypoelasticCorrespondenceMaterial.cpp`
//! (`computeForce`). Each sum adds its terms in Peridigm's order.
//!
//! | symbol | meaning |
//! |---|---|
//! | η | current bond y_j − y_i |
//! | δ | `Actual Horizon` |
//! | ω | influence ω(\|η\|, δ) (1 − d_b), d_b the bond damage at N |
//! | Q | monomials (η/δ)^p of orders 1 … n (`Gradient Order Of Accuracy`) |
//! | M | moment matrix Σ ω Q⊗Q J_j V_j |
//! | φ | gradient weights φ_k = ω (M⁺ Q)_k / δ, k = x, y, z |
//! | L | velocity gradient Σ (v_j − v_i)⊗φ J_j V_j |
//! | L_b | bond velocity gradient L̄ + (v_j − v_i − L̄ η)⊗η/\|η\|², L̄ = ½(L_i + L_j) |
//! | N | non-homogeneity integral Σ ω (½/w_i + ½/w_j) σ_b (I − η⊗η/\|η\|²) J_j V_j |
//! | w | undamaged weighted volume Σ ω(\|η\|, δ) J_j V_j |
//! | T | bond force state ω/w_i σ_b η/\|η\|² + N_i φ |
use components::DVec3;

use crate::material::correspondence::{Tensor, ZERO, mul};

/// Influence function of the hypoelastic models, evaluated on the current bond length with the
/// `Actual Horizon` (Peridigm `m_OMEGA`, the `Influence Function` of the discretization).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HypoInfluence {
    /// ω = 1.
    #[default]
    One,
    /// Parabolic decay to zero at the horizon.
    ParabolicDecay,
    /// Gaussian with standard deviation 0.4δ/√2.
    Gaussian,
}

impl HypoInfluence {
    /// ω(ζ, δ), as `systems::influence::InfluenceFunction::omega`.
    #[inline]
    pub fn omega(self, zeta: f64, horizon: f64) -> f64 {
        match self {
            HypoInfluence::One => 1.0,
            HypoInfluence::ParabolicDecay => {
                if zeta > horizon {
                    return 0.0;
                }
                let s = zeta / horizon;
                if s < 0.5 { 1.0 } else { -4.0 * s * s + 4.0 * s }
            }
            HypoInfluence::Gaussian => (-(zeta * zeta) / (0.16 * horizon * horizon)).exp(),
        }
    }
}

/// The exponents (p_x, p_y, p_z) of the monomials of orders 1 … `order`, in Peridigm's order
/// (order ascending; p_x descending, then p_y descending).
pub fn monomial_powers(order: usize) -> Vec<[usize; 3]> {
    let mut out = Vec::new();
    for this in 1..=order {
        for p1 in (0..=this).rev() {
            for p2 in (0..=this - p1).rev() {
                out.push([p1, p2, this - p1 - p2]);
            }
        }
    }
    out
}

/// Q(η) for the monomial `powers`, each product formed factor by factor (x, then y, then z).
#[inline]
fn monomials(powers: &[[usize; 3]], eta: DVec3, delta: f64, q: &mut [f64]) {
    for (qk, p) in q.iter_mut().zip(powers) {
        let mut v = 1.0;
        for _ in 0..p[0] {
            v *= eta.x / delta;
        }
        for _ in 0..p[1] {
            v *= eta.y / delta;
        }
        for _ in 0..p[2] {
            v *= eta.z / delta;
        }
        *qk = v;
    }
}

/// Pseudo-inverse of the symmetric positive semi-definite `n`×`n` matrix `m` (row-major):
/// Σ_k v_k v_kᵀ / w_k over the singular values w_k > `threshold` (Peridigm `invertAndCond`,
/// which takes them from an SVD; for a symmetric positive semi-definite matrix they are its
/// eigenvalues, found here by cyclic Jacobi rotations).
pub fn pseudo_inverse(m: &[f64], n: usize, threshold: f64) -> Vec<f64> {
    let mut a = m.to_vec();
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _sweep in 0..100 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..n {
            diag += a[i * n + i] * a[i * n + i];
            for j in 0..n {
                if i != j {
                    off += a[i * n + j] * a[i * n + j];
                }
            }
        }
        if off <= 1.0e-30 * diag || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = a[k * n + p];
                    let akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = a[p * n + k];
                    let aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut out = vec![0.0; n * n];
    for k in 0..n {
        let w = a[k * n + k];
        if w > threshold {
            for i in 0..n {
                for j in 0..n {
                    out[i * n + j] += v[i * n + k] / w * v[j * n + k];
                }
            }
        }
    }
    out
}

/// The current data of the points a hypoelastic evaluation reads.
#[derive(Clone, Copy)]
pub struct Current<'a> {
    /// Bond families.
    pub bonds: &'a components::bonds::BondFamily,
    /// Current positions y.
    pub y: &'a [DVec3],
    /// Velocities v.
    pub v: &'a [DVec3],
    /// Reference volumes V.
    pub volume: &'a [f64],
    /// J at N.
    pub jacobian: &'a [f64],
    /// Bond damage at N.
    pub damage: &'a [f64],
}

impl Current<'_> {
    /// J_j V_j.
    #[inline]
    pub fn current_volume(&self, j: usize) -> f64 {
        self.jacobian[j] * self.volume[j]
    }
}

/// The gradient weights φ of point `i`'s bonds (Peridigm `computeGradientWeights`), written
/// to `phi` (one per bond of the family). The moment matrix is pseudo-inverted with the
/// threshold 10⁻⁶ δ³ of Peridigm.
pub fn gradient_weights(
    c: &Current,
    influence: HypoInfluence,
    delta: f64,
    powers: &[[usize; 3]],
    i: usize,
    phi: &mut [DVec3],
) {
    let n = powers.len();
    let mut q = vec![0.0; n];
    let mut m = vec![0.0; n * n];
    let range = c.bonds.range(i);
    for b in range.clone() {
        let j = c.bonds.neighbors[b] as usize;
        let eta = c.y[j] - c.y[i];
        monomials(powers, eta, delta, &mut q);
        let mut omega = influence.omega(eta.length(), delta);
        omega *= 1.0 - c.damage[b];
        let temp = omega * c.current_volume(j);
        for col in 0..n {
            for row in 0..n {
                m[n * row + col] += temp * q[row] * q[col];
            }
        }
    }
    let m_inv = pseudo_inverse(&m, n, 1.0e-6 * delta * delta * delta);
    for (k, b) in range.enumerate() {
        let j = c.bonds.neighbors[b] as usize;
        let eta = c.y[j] - c.y[i];
        monomials(powers, eta, delta, &mut q);
        let mut omega = influence.omega(eta.length(), delta);
        omega *= 1.0 - c.damage[b];
        let mut w = [0.0; 3];
        for (d, wd) in w.iter_mut().enumerate() {
            for (col, qc) in q.iter().enumerate() {
                *wd += omega * m_inv[n * d + col] * qc / delta;
            }
        }
        phi[k] = DVec3::new(w[0], w[1], w[2]);
    }
}

/// The velocity gradient L_i = Σ (v_j − v_i)⊗φ J_j V_j (Peridigm `computeVelocityGradient`).
pub fn velocity_gradient(c: &Current, phi: &[DVec3], i: usize) -> Tensor {
    let mut l = ZERO;
    let vi = c.v[i];
    for (k, b) in c.bonds.range(i).enumerate() {
        let j = c.bonds.neighbors[b] as usize;
        let nv = c.current_volume(j);
        let dv = c.v[j] - vi;
        let p = phi[k];
        for (r, s) in [dv.x, dv.y, dv.z].into_iter().enumerate() {
            l[3 * r] += s * p.x * nv;
            l[3 * r + 1] += s * p.y * nv;
            l[3 * r + 2] += s * p.z * nv;
        }
    }
    l
}

/// The undamaged weighted volume w_i = Σ ω(\|η\|, δ) J_j V_j (Peridigm
/// `computeUndamagedWeightedVolume`) and the damaged one Σ (1 − d_b) ω J_j V_j
/// (`computeWeightedVolume`), in that order.
pub fn weighted_volumes(c: &Current, influence: HypoInfluence, delta: f64, i: usize) -> (f64, f64) {
    let (mut undamaged, mut damaged) = (0.0, 0.0);
    for b in c.bonds.range(i) {
        let j = c.bonds.neighbors[b] as usize;
        let omega = influence.omega((c.y[j] - c.y[i]).length(), delta);
        let nv = c.current_volume(j);
        undamaged += omega * nv;
        damaged += (1.0 - c.damage[b]) * omega * nv;
    }
    (undamaged, damaged)
}

/// The bond velocity gradient of bond i → j: L̄ + (v_j − v_i − L̄ η)⊗η/\|η\|² with
/// L̄ = ½(L_i + L_j) (Peridigm `computeBondLevelVelocityGradient`).
pub fn bond_velocity_gradient(l_i: &Tensor, l_j: &Tensor, eta: DVec3, dv: DVec3) -> Tensor {
    let mut mean = ZERO;
    for k in 0..9 {
        mean[k] = 0.5 * (l_i[k] + l_j[k]);
    }
    let len = (eta.x * eta.x + eta.y * eta.y + eta.z * eta.z).sqrt();
    let len_sq = len * len;
    let e = [eta.x, eta.y, eta.z];
    let dv = [dv.x, dv.y, dv.z];
    let mut out = ZERO;
    for r in 0..3 {
        let temp = mean[3 * r] * e[0] + mean[3 * r + 1] * e[1] + mean[3 * r + 2] * e[2];
        for c in 0..3 {
            out[3 * r + c] = mean[3 * r + c] + (dv[r] - temp) * e[c] / len_sq;
        }
    }
    out
}

/// F_{n+1} = F_n + (L F_n) Δt (Peridigm `updateDeformationGradient`, kept for output only).
pub fn update_deformation_gradient(l: &Tensor, f_n: &Tensor, dt: f64) -> Tensor {
    let f_dot = mul(l, f_n);
    let mut out = *f_n;
    for k in 0..9 {
        out[k] += f_dot[k] * dt;
    }
    out
}

/// E = ½(FᵀF − I) (Peridigm `computeGreenLagrangeStrain`).
pub fn green_lagrange_strain(f: &Tensor) -> Tensor {
    let ftf = crate::material::correspondence::mul_transpose_left(f, f);
    let mut e = ZERO;
    for k in 0..9 {
        e[k] = 0.5 * ftf[k];
    }
    e[0] -= 0.5;
    e[4] -= 0.5;
    e[8] -= 0.5;
    e
}

/// One term of the non-homogeneity integral of bond i → j: σ_b (I − η⊗η/\|η\|²), which the
/// caller weights by ω (½/w_i + ½/w_j) J_j V_j (Peridigm `computeNonhomogeneityIntegral`).
pub fn nonhomogeneity_integrand(stress: &Tensor, eta: DVec3) -> Tensor {
    let len_sq = eta.x * eta.x + eta.y * eta.y + eta.z * eta.z;
    let t01 = -eta.x * eta.y / len_sq;
    let t02 = -eta.x * eta.z / len_sq;
    let t12 = -eta.y * eta.z / len_sq;
    let temp = [
        1.0 - eta.x * eta.x / len_sq,
        t01,
        t02,
        t01,
        1.0 - eta.y * eta.y / len_sq,
        t12,
        t02,
        t12,
        1.0 - eta.z * eta.z / len_sq,
    ];
    mul(stress, &temp)
}

/// The force state T of bond i → j: ω/w_i σ_b η/\|η\|² + N_i φ (Peridigm
/// `HypoelasticCorrespondenceMaterial::computeForce`), or zero when ω = 0.
#[inline]
pub fn bond_force_state(
    omega: f64,
    w_i: f64,
    stress: &Tensor,
    eta: DVec3,
    integral: &Tensor,
    phi: DVec3,
) -> DVec3 {
    if omega <= 0.0 {
        return DVec3::ZERO;
    }
    let len_sq = eta.x * eta.x + eta.y * eta.y + eta.z * eta.z;
    let s = stress;
    let n = integral;
    let tx = omega / w_i * (s[0] * eta.x + s[1] * eta.y + s[2] * eta.z) / len_sq
        + (n[0] * phi.x + n[1] * phi.y + n[2] * phi.z);
    let ty = omega / w_i * (s[3] * eta.x + s[4] * eta.y + s[5] * eta.z) / len_sq
        + (n[3] * phi.x + n[4] * phi.y + n[5] * phi.z);
    let tz = omega / w_i * (s[6] * eta.x + s[7] * eta.y + s[8] * eta.z) / len_sq
        + (n[6] * phi.x + n[7] * phi.y + n[8] * phi.z);
    DVec3::new(tx, ty, tz)
}
