//! RKPM shape functions: Peridigm `src/rkpm/rkpmshapefunction.cxx` (`computeShapeFunction`,
//! `RKPMBasisFunction`, `applyShapeFunction`).
//!
//! For point i with neighbours j (its bond family), H(ξ) is the 3-D polynomial basis of order
//! p in ξ = X_j − X_i (monomials ξx^a ξy^b ξz^c, a+b+c ≤ p, ordered z outermost, x innermost;
//! H(0) = e₀). The moment matrix is M = φ(0) H(0)H(0)ᵀ + Σ_j φ(|ξ|/a)(1 − d_ij) H(ξ)H(ξ)ᵀ, the
//! coefficients b solve M b = e₀ (Teuchos `SerialQRDenseSolver`: Householder QR), and the
//! shape functions are ψ_i = φ(0) H(0)ᵀb (own) and ψ_ij = φ(ζ)(1 − d_ij) H(ξ)ᵀb (bonds).
use components::DVec3;
use components::bonds::BondFamily;

/// Number of monomials of the 3-D basis of order `order`: (p+1)(p+2)(p+3)/6.
pub fn basis_size(order: usize) -> usize {
    (order + 1) * (order + 2) * (order + 3) / 6
}

/// H(ξ) into `h` (length [`basis_size`]), in upstream's order; h[0] = 1.
pub fn basis(order: usize, xi: DVec3, h: &mut [f64]) {
    let mut k = 0;
    for kz in 0..=order {
        for jy in 0..=order {
            for ix in 0..=order {
                if ix + jy + kz <= order && k < h.len() {
                    // Upstream's `pow((xn-xi), n)`: the C library's pow, as `powf` calls it.
                    h[k] = xi.x.powf(ix as f64) * xi.y.powf(jy as f64) * xi.z.powf(kz as f64);
                    k += 1;
                }
            }
        }
    }
    h[0] = 1.0;
}

/// Solves M b = e₀ (n×n, row-major `m`, overwritten) by Householder QR in LAPACK's order
/// (`dgeqr2`, `dorm2r`, `dtrtrs`), as Teuchos `SerialQRDenseSolver::solve` does for these small
/// matrices. Returns `None` when R is rank-deficient (a diagonal entry below
/// [`RANK_TOLERANCE`] of the largest), where that QR's result is rounding noise.
pub fn solve_e0(m: &mut [f64], n: usize) -> Option<Vec<f64>> {
    let at = |r: usize, c: usize| r * n + c;
    let mut tau = vec![0.0; n];
    for k in 0..n {
        // dlarfg on the column below the diagonal.
        let alpha = m[at(k, k)];
        let xnorm = dnrm2((k + 1..n).map(|r| m[at(r, k)]));
        if xnorm == 0.0 {
            tau[k] = 0.0;
            continue;
        }
        let beta = -alpha.signum() * dlapy2(alpha, xnorm);
        tau[k] = (beta - alpha) / beta;
        let scale = 1.0 / (alpha - beta);
        for r in k + 1..n {
            m[at(r, k)] *= scale;
        }
        m[at(k, k)] = beta;
        // dlarf: A[k.., k+1..] -= tau v (vᵀ A), v = (1, m[k+1.., k]).
        for c in k + 1..n {
            let mut w = m[at(k, c)];
            for r in k + 1..n {
                w += m[at(r, k)] * m[at(r, c)];
            }
            let tw = tau[k] * w;
            m[at(k, c)] -= tw;
            for r in k + 1..n {
                m[at(r, c)] -= m[at(r, k)] * tw;
            }
        }
    }
    // b = Qᵀ e₀.
    let mut b = vec![0.0; n];
    b[0] = 1.0;
    for k in 0..n {
        let mut w = b[k];
        for r in k + 1..n {
            w += m[at(r, k)] * b[r];
        }
        let tw = tau[k] * w;
        b[k] -= tw;
        for r in k + 1..n {
            b[r] -= m[at(r, k)] * tw;
        }
    }
    let rmax = (0..n).map(|k| m[at(k, k)].abs()).fold(0.0, f64::max);
    if (0..n).any(|k| m[at(k, k)].abs() <= RANK_TOLERANCE * rmax) {
        return None;
    }
    // R x = b, column by column from the last (dtrsv, upper, no transpose).
    for j in (0..n).rev() {
        let d = m[at(j, j)];
        b[j] /= d;
        let x = b[j];
        for r in 0..j {
            b[r] -= x * m[at(r, j)];
        }
    }
    Some(b)
}

/// Smallest |R_kk| relative to the largest below which [`solve_e0`]'s QR is treated as
/// rank-deficient: the Body_Force mesh's moment matrices are either well above it (≥ 5e-9 in
/// eigenvalue ratio) or at rounding level (≈ 1e-18), as a 3×3 cross-section leaves most points
/// two distinct x (or y) values within the support, too few for a quadratic basis.
const RANK_TOLERANCE: f64 = 1e-10;

/// Eigenvalues of M below this fraction of the largest are dropped by [`solve_min_norm`].
const EIGEN_TOLERANCE: f64 = 1e-13;

/// The minimum-norm solution of M b = e₀ for a symmetric positive semi-definite M (row-major,
/// n×n): b = Σ_{λ_k > tol λ_max} v_k (v_k · e₀)/λ_k, from cyclic Jacobi rotations (the
/// bond-associated models' `symmetric_eigen`). Every
/// solution of M b = e₀ gives the same shape functions ψ_j = w_j H_jᵀ b (solutions differ by
/// null(M), which is orthogonal to every H_j), so this is the value upstream's QR approximates
/// where M is singular, without its rounding noise.
pub fn solve_min_norm(m: &[f64], n: usize) -> Vec<f64> {
    let (lambda, v) = crate::material::bond_associated_kinematics::symmetric_eigen(m, n);
    let lmax = lambda.iter().copied().fold(0.0, f64::max);
    let mut b = vec![0.0; n];
    for (k, &l) in lambda.iter().enumerate() {
        if l > EIGEN_TOLERANCE * lmax {
            // v_k is column k of v; v_k · e₀ = v[0][k].
            let f = v[k] / l;
            for r in 0..n {
                b[r] += v[r * n + k] * f;
            }
        }
    }
    b
}

/// ‖x‖₂ as the reference BLAS `dnrm2` forms it (scaled sum of squares).
fn dnrm2(x: impl Iterator<Item = f64>) -> f64 {
    let (mut scale, mut ssq) = (0.0f64, 1.0f64);
    for v in x {
        if v != 0.0 {
            let a = v.abs();
            if scale < a {
                ssq = 1.0 + ssq * (scale / a).powi(2);
                scale = a;
            } else {
                ssq += (a / scale).powi(2);
            }
        }
    }
    scale * ssq.sqrt()
}

/// √(x² + y²) as LAPACK's `dlapy2` forms it.
fn dlapy2(x: f64, y: f64) -> f64 {
    let (xa, ya) = (x.abs(), y.abs());
    let (w, z) = (xa.max(ya), xa.min(ya));
    if z == 0.0 {
        w
    } else {
        w * (1.0 + (z / w).powi(2)).sqrt()
    }
}

/// Why the shape functions of a point could not be formed.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeFunctionError {
    /// |Σψ − 1| > 1e-10 at the point (upstream's 0th-order consistency check); the sum.
    Inconsistent(usize, f64),
}

/// The shape functions of the points `points` (in this order): `own[i]` per point and
/// `bond[b]` per bond of those points (other entries untouched). `phi` is the kernel of ζ,
/// `support` the support a, `order` the basis order, `damage` the bond damage.
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
pub fn compute(
    bonds: &BondFamily,
    x: &[DVec3],
    damage: &[f64],
    points: &[u32],
    support: f64,
    order: usize,
    phi: &dyn Fn(f64) -> f64,
    own: &mut [f64],
    bond: &mut [f64],
) -> Result<(), ShapeFunctionError> {
    let n = basis_size(order);
    let mut h = vec![0.0; n];
    let mut m = vec![0.0; n * n];
    let add = |m: &mut [f64], h: &[f64], w: f64| {
        // M.multiply(NO_TRANS, TRANS, w, h, h, 1.0): M += w h hᵀ.
        for r in 0..n {
            for c in 0..n {
                // Reference dgemm: C(r,c) += (α B(c)) A(r).
                m[r * n + c] += w * h[c] * h[r];
            }
        }
    };
    for &p in points {
        let i = p as usize;
        m.fill(0.0);
        basis(order, DVec3::ZERO, &mut h);
        add(&mut m, &h, phi(0.0));
        for b in bonds.range(i) {
            let xi = x[bonds.neighbors[b] as usize] - x[i];
            basis(order, xi, &mut h);
            let zeta = (xi.length() / support).abs();
            add(&mut m, &h, phi(zeta) * (1.0 - damage[b]));
        }
        let moments = m.clone();
        let coef = solve_e0(&mut m, n).unwrap_or_else(|| solve_min_norm(&moments, n));
        let dot = |h: &[f64]| h.iter().zip(&coef).fold(0.0, |s, (a, c)| s + a * c);
        basis(order, DVec3::ZERO, &mut h);
        own[i] = phi(0.0) * dot(&h);
        let mut consistency = own[i];
        for b in bonds.range(i) {
            let xi = x[bonds.neighbors[b] as usize] - x[i];
            basis(order, xi, &mut h);
            let zeta = (xi.length() / support).abs();
            bond[b] = phi(zeta) * (1.0 - damage[b]) * dot(&h);
            consistency += bond[b];
        }
        if (consistency - 1.0).abs() > 1e-10 {
            return Err(ShapeFunctionError::Inconsistent(i, consistency));
        }
    }
    Ok(())
}

/// Smooths the current positions `y` of `points`, in this order and in place:
/// y_i ← X_i + ψ_i (y_i − X_i) + Σ_j ψ_ij (y_j − X_j), each point reading its neighbours as
/// they are at that moment (earlier points of the list already smoothed), as upstream's
/// `applyShapeFunction` does on a block's overlap vector.
pub fn apply(
    bonds: &BondFamily,
    x: &[DVec3],
    points: &[u32],
    own: &[f64],
    bond: &[f64],
    y: &mut [DVec3],
) {
    for &p in points {
        let i = p as usize;
        let mut yi = x[i] + (y[i] - x[i]) * own[i];
        for b in bonds.range(i) {
            let j = bonds.neighbors[b] as usize;
            // Upstream adds component by component into y_i itself; j ≠ i, so reading y_j
            // here is the same.
            yi += (y[j] - x[j]) * bond[b];
        }
        y[i] = yi;
    }
}
