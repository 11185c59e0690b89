//! The Lagrangian gradient weights of the bond-associated models (Peridigm
//! `computeLagrangianGradientWeights` and `invertAndCond` in `correspondence.cxx`): the
//! monomials Q(ξ) of orders 1 … n, the moment matrix M = Σ ω Q⊗Q V_j, its pseudo-inverse and
//! φ_b = ω (M⁻¹ Q)_{x,y,z}/δ.
use components::DVec3;
use components::bonds::BondFamily;

/// The gradient weight of one bond and the damage it was computed with.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BondWeight {
    /// φ_b.
    pub phi: DVec3,
    /// Influence state ω(1 − d).
    pub omega: f64,
    /// The bond damage the weights were computed with.
    pub damage: f64,
}

/// The dimension of Q for accuracy order `order`: Σ_{p=1..n} (p + 1)(p + 2)/2.
pub fn moment_dimension(order: usize) -> usize {
    (1..=order).map(|p| (p + 1) * (p + 2) / 2).sum()
}

/// Q(ξ) in Peridigm's order (for each order p: x-power from p down to 0, then y-power from
/// what is left down to 0, z taking the rest).
fn monomials(xi: DVec3, delta: f64, order: usize, q: &mut Vec<f64>) {
    q.clear();
    let (x, y, z) = (xi.x / delta, xi.y / delta, xi.z / delta);
    for p in 1..=order {
        for p1 in (0..=p).rev() {
            for p2 in (0..=p - p1).rev() {
                let p3 = p - p1 - p2;
                let mut v = 1.0;
                for _ in 0..p1 {
                    v *= x;
                }
                for _ in 0..p2 {
                    v *= y;
                }
                for _ in 0..p3 {
                    v *= z;
                }
                q.push(v);
            }
        }
    }
}

/// Eigenvalues and eigenvectors (columns of the returned row-major matrix) of the symmetric
/// n×n matrix `m` (row-major), by cyclic Jacobi rotations.
pub fn symmetric_eigen(m: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = m.to_vec();
    let mut v = vec![0.0; n * n];
    for k in 0..n {
        v[k * n + k] = 1.0;
    }
    for _sweep in 0..64 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for p in 0..n {
            diag += a[p * n + p] * a[p * n + p];
            for q in p + 1..n {
                off += a[p * n + q] * a[p * n + q];
            }
        }
        if off <= 1.0e-32 * diag || off == 0.0 {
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
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|k| a[k * n + k]).collect(), v)
}

/// The pseudo-inverse of the symmetric n×n matrix `m` (row-major), dropping the singular
/// values at or below `threshold` (Peridigm `invertAndCond`, which uses an SVD; for a
/// symmetric matrix the singular values are the eigenvalues' magnitudes).
pub fn symmetric_pseudo_inverse(m: &[f64], n: usize, threshold: f64) -> Vec<f64> {
    let (lambda, v) = symmetric_eigen(m, n);
    let mut out = vec![0.0; n * n];
    for (k, &l) in lambda.iter().enumerate() {
        if l.abs() > threshold {
            for i in 0..n {
                for j in 0..n {
                    out[i * n + j] += v[i * n + k] * v[j * n + k] / l;
                }
            }
        }
    }
    out
}

/// The reference data the kinematics read.
#[derive(Clone, Copy)]
pub struct Reference<'a> {
    /// Bond families.
    pub bonds: &'a BondFamily,
    /// ω(|ξ|, δ) of every bond (without damage).
    pub influence: &'a [f64],
    /// Reference positions X.
    pub x: &'a [DVec3],
    /// Volumes V.
    pub volume: &'a [f64],
    /// Horizons δ.
    pub horizon: &'a [f64],
}

/// The gradient weights of point `i`'s bonds for accuracy order `order` and bond damage
/// `damage` (Peridigm `computeLagrangianGradientWeights`).
pub fn gradient_weights(
    r: &Reference,
    damage: &[f64],
    order: usize,
    i: usize,
    out: &mut [BondWeight],
) {
    let delta = r.horizon[i];
    let dim = moment_dimension(order);
    let mut q = Vec::with_capacity(dim);
    let mut m = vec![0.0; dim * dim];
    let first = r.bonds.offsets[i];
    for (k, w) in out.iter_mut().enumerate() {
        let b = first + k;
        let j = r.bonds.neighbors[b] as usize;
        let xi = r.x[j] - r.x[i];
        monomials(xi, delta, order, &mut q);
        let d = damage.get(b).copied().unwrap_or(0.0);
        let omega = r.influence[b] * (1.0 - d);
        *w = BondWeight {
            phi: DVec3::ZERO,
            omega,
            damage: d,
        };
        let temp = omega * r.volume[j];
        for a in 0..dim {
            for c in 0..dim {
                m[dim * a + c] += temp * q[a] * q[c];
            }
        }
    }
    let m_inv = symmetric_pseudo_inverse(&m, dim, 1.0e-6 * delta * delta * delta);
    for (k, w) in out.iter_mut().enumerate() {
        let b = first + k;
        let j = r.bonds.neighbors[b] as usize;
        monomials(r.x[j] - r.x[i], delta, order, &mut q);
        let row = |a: usize| -> f64 {
            let mut s = 0.0;
            for c in 0..dim {
                s += w.omega * m_inv[dim * a + c] * q[c] / delta;
            }
            s
        };
        w.phi = DVec3::new(row(0), row(1), row(2));
    }
}
