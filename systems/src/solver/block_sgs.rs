//! The linear solves of `QuasiStatic`: conjugate gradients preconditioned by symmetric block
//! Gauss–Seidel (SSOR with ω = 1 on the 3×3 blocks), M = (D + L) D⁻¹ (D + U), which is
//! symmetric positive definite wherever the block diagonal D of the symmetric positive definite
//! −K is, and takes CG to its tolerance in a fraction of the block-Jacobi iterations
//! (`sparse::solve`) for about one extra matrix product per iteration (the PERFORMANCE.md
//! figures of tensile_test). The two sweeps run row point by row point in index order, so the
//! solve does not depend on the thread count. Where CG fails, `sparse`'s direct LU, as before.
//!
//! A matrix that holds only some rows (a distributed run, `run::distributed::implicit`) is
//! gathered whole onto every rank first, and every rank runs the very sweeps and CG of the
//! serial run on it: the natural-order sweep is sequential, and a multicolour sweep that the
//! ranks could share would change the serial run's iterations (docs/MPI.md). The vectors are
//! already whole on every rank and the dot products summed in index order there, so every
//! rank count gives the serial iterates bit for bit; the products keep the split matrix (each
//! rank its rows, all-gathered: the same row sums).
use std::borrow::Cow;
use std::time::{Duration, Instant};

use super::sparse::{self, BlockMatrix, LinearSolveError, invert3};

/// An orthogonal projector applied in place (the free rigid modes' complement).
pub type Projector<'a> = &'a dyn Fn(&mut [f64]);

/// What one linear solve took.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinearStats {
    /// CG iterations (0 for a direct solve).
    pub iterations: usize,
    /// Time to set the preconditioner up.
    pub setup: Duration,
    /// Whether the direct LU solved it (CG failed).
    pub direct: bool,
    /// The sparse Cholesky factorisation that solved it, if one did (`sparse_direct`).
    pub factor: Option<super::sparse_direct::FactorInfo>,
}

/// The linear solves of one load step, summed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinearWork {
    /// Linear solves.
    pub solves: u32,
    /// CG iterations of all of them.
    pub iterations: usize,
    /// Time spent setting preconditioners up (part of the solve time).
    pub preconditioner_time: Duration,
    /// Solves the direct LU finished after CG failed.
    pub direct_solves: u32,
    /// Solves by the sparse Cholesky factorisation (`sparse_direct`).
    pub cholesky_solves: u32,
    /// The last of those factorisations.
    pub factor: Option<super::sparse_direct::FactorInfo>,
    /// Numeric factorisations among them (the others reused an earlier tangent's factor).
    pub factorisations: u32,
    /// Time of their numeric factorisations.
    pub factor_time: Duration,
    /// Why the last solve that the sparse Cholesky did not take was left to CG.
    pub declined: Option<super::sparse_direct::Declined>,
}

impl LinearWork {
    /// Counts one solve.
    pub fn add(&mut self, s: &LinearStats) {
        self.solves += 1;
        self.iterations += s.iterations;
        self.preconditioner_time += s.setup;
        self.direct_solves += u32::from(s.direct);
        if let Some(f) = s.factor {
            self.cholesky_solves += 1;
            self.factorisations += u32::from(!f.reused);
            self.factor_time += f.factor_time;
            self.factor = Some(f);
        }
    }
}

/// M⁻¹ of symmetric block Gauss–Seidel on a matrix of all rows.
///
/// The sweeps read the off-diagonal blocks rounded to `f32` (`sweep`), accumulating in `f64`:
/// they are sequential and stream the whole matrix once per application, so half the bytes
/// is most of half their time, and a preconditioner needs no more digits. M stays symmetric
/// (the rounding of a symmetric matrix is symmetric; the diagonal solves keep `f64` D⁻¹), so
/// CG keeps its guarantees, and the products of CG keep the `f64` matrix.
pub struct BlockSgs<'a> {
    /// The matrix of all rows (a split matrix's rows gathered).
    a: Cow<'a, BlockMatrix>,
    /// Its blocks rounded to `f32`, read by the sweeps.
    sweep: Vec<[f32; 9]>,
    /// Per row point, where its strictly lower blocks end and its strictly upper ones start
    /// (the columns of a row are ascending).
    split: Vec<(usize, usize)>,
    /// D_i⁻¹ (identity where the block is singular or absent).
    inv: Vec<[f64; 9]>,
}

impl<'a> BlockSgs<'a> {
    /// The preconditioner of `a` (of all its processes' rows where it is split).
    pub fn new(a: &'a BlockMatrix) -> Self {
        let _timed = crate::timing::Phase::Preconditioner.start();
        let a = a.gathered();
        let p = &*a.pattern;
        let n = p.n_points();
        let inv = (0..n)
            .map(|i| {
                p.find(i, i)
                    .and_then(|k| invert3(&a.values[k]))
                    .unwrap_or([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
            })
            .collect();
        let mut sweep = vec![[0.0_f32; 9]; a.values.len()];
        let values = &a.values;
        crate::par::fill_per_point(&mut sweep, |k| values[k].map(|v| v as f32));
        let split = (0..n)
            .map(|i| {
                let (start, end) = (p.offsets[i], p.offsets[i + 1]);
                let cols = &p.cols[start..end];
                (
                    start + cols.partition_point(|&c| (c as usize) < i),
                    start + cols.partition_point(|&c| (c as usize) <= i),
                )
            })
            .collect();
        BlockSgs {
            a,
            sweep,
            split,
            inv,
        }
    }

    /// The matrix of all rows the sweeps run on.
    pub fn matrix(&self) -> &BlockMatrix {
        &self.a
    }

    /// z = M⁻¹ r: forward sweep (D + L) w = r, then backward sweep (D + U) z = D w.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let p = &*self.a.pattern;
        let values = &self.sweep;
        let n = p.n_points();
        let mul = |m: &[f64; 9], v: [f64; 3]| {
            [
                m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
                m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
                m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
            ]
        };
        let mul32 = |m: &[f32; 9], v: [f64; 3]| {
            let m = m.map(f64::from);
            mul(&m, v)
        };
        let at = |z: &[f64], c: u32| -> [f64; 3] {
            let c = 3 * c as usize;
            [z[c], z[c + 1], z[c + 2]]
        };
        for i in 0..n {
            let mut s = [r[3 * i], r[3 * i + 1], r[3 * i + 2]];
            let lower = p.offsets[i]..self.split[i].0;
            for (&c, b) in p.cols[lower.clone()].iter().zip(&values[lower]) {
                let t = mul32(b, at(z, c));
                for d in 0..3 {
                    s[d] -= t[d];
                }
            }
            z[3 * i..3 * i + 3].copy_from_slice(&mul(&self.inv[i], s));
        }
        for i in (0..n).rev() {
            let mut s = [0.0; 3];
            let upper = self.split[i].1..p.offsets[i + 1];
            for (&c, b) in p.cols[upper.clone()].iter().zip(&values[upper]).rev() {
                let t = mul32(b, at(z, c));
                for d in 0..3 {
                    s[d] += t[d];
                }
            }
            let t = mul(&self.inv[i], s);
            for d in 0..3 {
                z[3 * i + d] -= t[d];
            }
        }
    }
}

/// Solves A x = b for the symmetric positive definite −K of a load step, restricted to the
/// range of `project` where rigid modes are free (as `sparse::solve_projected`): symmetric
/// block Gauss–Seidel CG to relative residual `tolerance`, the direct LU where CG fails on a
/// system of at most `sparse::DIRECT_LIMIT` unknowns.
///
/// # Errors
/// CG failed and the system is too large for the LU, or the LU met a zero pivot.
pub fn solve(
    a: &BlockMatrix,
    b: &[f64],
    tolerance: f64,
    project: Option<Projector<'_>>,
) -> Result<(Vec<f64>, LinearStats), LinearSolveError> {
    let start = Instant::now();
    let pre = BlockSgs::new(a);
    let mut stats = LinearStats {
        setup: start.elapsed(),
        ..LinearStats::default()
    };
    let mut rhs = b.to_vec();
    if let Some(pr) = project {
        pr(&mut rhs);
    }
    let mut x = vec![0.0; b.len()];
    let cg = sparse::conjugate_gradient(
        |v, out| {
            a.mul_vec(v, out);
            if let Some(pr) = project {
                pr(out);
            }
        },
        |r, z| {
            pre.apply(r, z);
            if let Some(pr) = project {
                pr(z);
            }
        },
        &rhs,
        &mut x,
        tolerance,
        10 * b.len().max(10),
    );
    match cg {
        Ok(iterations) => {
            stats.iterations = iterations;
            Ok((x, stats))
        }
        Err(_) if a.dim() <= sparse::DIRECT_LIMIT => {
            let mut x = sparse::solve_direct(pre.matrix(), b)?;
            if let Some(pr) = project {
                pr(&mut x);
            }
            stats.direct = true;
            Ok((x, stats))
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::sparse::BlockPattern;
    use std::sync::Arc;

    /// A 1-D chain of `n` points coupled to two neighbours each side, SPD.
    fn chain(n: usize) -> BlockMatrix {
        let mut offsets = vec![0];
        let mut cols = Vec::new();
        for i in 0..n {
            for j in i.saturating_sub(2)..(i + 3).min(n) {
                cols.push(j as u32);
            }
            offsets.push(cols.len());
        }
        let mut a = BlockMatrix::zeros(Arc::new(BlockPattern { offsets, cols }));
        let p = Arc::clone(&a.pattern);
        for i in 0..n {
            for k in p.offsets[i]..p.offsets[i + 1] {
                let j = p.cols[k] as usize;
                let v = match i.abs_diff(j) {
                    0 => 6.0,
                    1 => -2.0,
                    _ => -0.5,
                };
                // Anisotropic blocks with a symmetric off-diagonal coupling.
                a.values[k] = [v, 0.1 * v, 0.0, 0.1 * v, 2.0 * v, 0.0, 0.0, 0.0, 0.5 * v];
            }
        }
        a
    }

    #[test]
    fn sgs_cg_solves_what_block_jacobi_cg_solves_in_fewer_iterations() {
        let a = chain(200);
        let b: Vec<f64> = (0..a.dim()).map(|k| ((k * 7) % 11) as f64 - 5.0).collect();
        let (x, stats) = solve(&a, &b, 1.0e-12, None).expect("SPD");
        assert!(!stats.direct);
        let mut ax = vec![0.0; b.len()];
        a.mul_vec(&x, &mut ax);
        let res: f64 = ax
            .iter()
            .zip(&b)
            .map(|(p, q)| (p - q).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(res <= 1.0e-11 * sparse::norm2(&b), "residual {res}");
        let pre = sparse::BlockJacobi::new(&a);
        let mut xj = vec![0.0; b.len()];
        let jacobi = sparse::conjugate_gradient(
            |v, o| a.mul_vec(v, o),
            |r, z| pre.apply(r, z),
            &b,
            &mut xj,
            1.0e-12,
            10_000,
        )
        .expect("SPD");
        assert!(
            2 * stats.iterations < jacobi,
            "SGS {} vs Jacobi {jacobi} iterations",
            stats.iterations
        );
    }

    #[test]
    fn the_preconditioner_is_symmetric() {
        // M⁻¹ symmetric: e_kᵀ M⁻¹ e_m = e_mᵀ M⁻¹ e_k, which CG needs.
        let a = chain(12);
        let pre = BlockSgs::new(&a);
        let n = a.dim();
        let column = |m: usize| {
            let mut e = vec![0.0; n];
            e[m] = 1.0;
            let mut z = vec![0.0; n];
            pre.apply(&e, &mut z);
            z
        };
        let cols: Vec<Vec<f64>> = (0..n).map(column).collect();
        for (m, col) in cols.iter().enumerate() {
            for (k, row) in cols.iter().enumerate() {
                let (u, v) = (col[k], row[m]);
                assert!(
                    (u - v).abs() <= 1.0e-12 * u.abs().max(1.0),
                    "({k},{m}): {u} vs {v}"
                );
            }
        }
    }
}
