//! Sparse tangent matrices in 3×3-block CSR form and the linear solves of the implicit solvers.
//!
//! Row point i holds the 3×3 blocks K_ip for the points p it couples to (sorted ascending); the
//! degree of freedom (i, d) is the scalar unknown 3i + d. The pattern comes from the bond
//! families (see `tangent`), so it is fixed for a run and shared between assemblies.
//!
//! Linear solves: conjugate gradients with a block-Jacobi (3×3) preconditioner, which suits the
//! symmetric positive definite −K of a stable body (Peridigm solves with Belos CG, without a
//! preconditioner); where CG breaks down, a sparse direct LU with an AMD fill-reducing ordering
//! from the `rsparse` crate (a port of Davis' CSparse) for up to [`DIRECT_LIMIT`] unknowns. GMRES
//! for the non-symmetric Jacobians of `NOXQuasiStatic`. No dense matrices are formed.
//!
//! A matrix may hold only some of the rows ([`RowSplit`]): in a distributed run (`docs/MPI.md`)
//! each rank holds the rows of the points it owns, computes their part of every product and
//! all-gathers the result, so each row is summed exactly as a matrix of all rows sums it and
//! the solvers' vectors, which every rank holds whole, take the serial run's bits.
use std::rc::Rc;
use std::sync::Arc;

use rayon::prelude::*;

/// Largest number of unknowns the direct LU takes over when CG fails (its fill grows fast
/// with the two-hop pattern of state-based models).
pub const DIRECT_LIMIT: usize = 30_000;

/// The coupled points of every row point, in CSR form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockPattern {
    /// `offsets[i]..offsets[i+1]` index `cols` for row point i.
    pub offsets: Vec<usize>,
    /// Column point of each block, ascending within a row.
    pub cols: Vec<u32>,
}

impl BlockPattern {
    /// Number of row points.
    pub fn n_points(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Number of 3×3 blocks.
    pub fn n_blocks(&self) -> usize {
        self.cols.len()
    }

    /// Index into the block arrays of block (i, p), if it is in the pattern.
    #[inline]
    pub fn find(&self, i: usize, p: usize) -> Option<usize> {
        let row = &self.cols[self.offsets[i]..self.offsets[i + 1]];
        row.binary_search(&(p as u32))
            .ok()
            .map(|k| self.offsets[i] + k)
    }
}

/// The processes the rows of a matrix are split over (the ranks of a distributed run), as a
/// [`RowSplit`] sees them.
pub trait RowExchange {
    /// Every process's `width` values per row it holds (`mine`, in the order of its
    /// [`RowSplit::rows`]), on every process, in `full` at `width` per global row point.
    fn all_gather_rows(&self, mine: &[f64], width: usize, full: &mut [f64]);
    /// Every process's rows, on every process: the matrix of all rows (no split) on the
    /// global pattern.
    fn all_gather_matrix(&self, mine: &BlockMatrix) -> BlockMatrix;
}

/// Which rows of the global matrix a [`BlockMatrix`] holds.
#[derive(Clone)]
pub struct RowSplit {
    /// Global row point of each row held (the matrix's pattern row of the same index).
    pub rows: Vec<u32>,
    /// Number of global row points.
    pub n_points: usize,
    /// The other processes.
    pub exchange: Rc<dyn RowExchange>,
}

/// A 3N × 3N matrix of 3×3 blocks (row-major within a block) on a [`BlockPattern`]: all
/// its rows, or with a [`RowSplit`] the rows of some row points (the pattern's rows are then
/// those, in the split's order, with global column points).
#[derive(Clone)]
pub struct BlockMatrix {
    /// The shared pattern.
    pub pattern: Arc<BlockPattern>,
    /// One row-major 3×3 block per pattern entry.
    pub values: Vec<[f64; 9]>,
    /// The rows held, where they are not all of them.
    pub split: Option<Rc<RowSplit>>,
}

impl std::fmt::Debug for BlockMatrix {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BlockMatrix")
            .field("dim", &self.dim())
            .field("rows_held", &self.pattern.n_points())
            .field("blocks", &self.pattern.n_blocks())
            .finish()
    }
}

impl BlockMatrix {
    /// The zero matrix on `pattern`.
    pub fn zeros(pattern: Arc<BlockPattern>) -> Self {
        let n = pattern.n_blocks();
        BlockMatrix {
            pattern,
            values: vec![[0.0; 9]; n],
            split: None,
        }
    }

    /// The zero matrix holding the rows of `split` on `pattern` (one pattern row per
    /// `split.rows` entry, global column points).
    pub fn zeros_split(pattern: Arc<BlockPattern>, split: Rc<RowSplit>) -> Self {
        debug_assert_eq!(pattern.n_points(), split.rows.len());
        BlockMatrix {
            split: Some(split),
            ..BlockMatrix::zeros(pattern)
        }
    }

    /// Number of scalar rows (3N).
    pub fn dim(&self) -> usize {
        3 * self
            .split
            .as_ref()
            .map_or(self.pattern.n_points(), |s| s.n_points)
    }

    /// Global row point of held row `i`.
    #[inline]
    fn global_row(&self, i: usize) -> usize {
        self.split.as_ref().map_or(i, |s| s.rows[i] as usize)
    }

    /// The matrix of all rows: itself, or with a split every process's rows gathered.
    pub fn gathered(&self) -> std::borrow::Cow<'_, BlockMatrix> {
        match &self.split {
            None => std::borrow::Cow::Borrowed(self),
            Some(s) => std::borrow::Cow::Owned(s.exchange.all_gather_matrix(self)),
        }
    }

    /// Entry (r, c) of the scalar matrix (0 outside the pattern, and in a row not held).
    pub fn get(&self, r: usize, c: usize) -> f64 {
        let i = match &self.split {
            None => Some(r / 3),
            Some(s) => s.rows.iter().position(|&g| g as usize == r / 3),
        };
        match i.and_then(|i| self.pattern.find(i, c / 3)) {
            Some(k) => self.values[k][3 * (r % 3) + c % 3],
            None => 0.0,
        }
    }

    /// y = A x, each row summed in column order (independent of the thread count); with a
    /// split, the held rows' values all-gathered (the same sums).
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        match &self.split {
            None => self.mul_vec_held(x, y),
            Some(s) => {
                let mut mine = vec![0.0; 3 * self.pattern.n_points()];
                self.mul_vec_held(x, &mut mine);
                s.exchange.all_gather_rows(&mine, 3, y);
            }
        }
    }

    /// The held rows of A x, in held order.
    fn mul_vec_held(&self, x: &[f64], y: &mut [f64]) {
        let (p, values) = (&*self.pattern, &self.values);
        y.par_chunks_mut(3)
            .with_min_len(256)
            .enumerate()
            .for_each(|(i, yi)| {
                let mut s = [0.0; 3];
                let row = p.offsets[i]..p.offsets[i + 1];
                for (&col, b) in p.cols[row.clone()].iter().zip(&values[row]) {
                    let c = 3 * col as usize;
                    for (d, sd) in s.iter_mut().enumerate() {
                        *sd += b[3 * d] * x[c] + b[3 * d + 1] * x[c + 1] + b[3 * d + 2] * x[c + 2];
                    }
                }
                yi.copy_from_slice(&s);
            });
    }

    /// y = Aᵀ x (the gradient JᵀF of NOX's trust-region Cauchy step), accumulated row point
    /// by row point in a fixed order, so independent of the thread count. With a split, on
    /// the gathered matrix (once per trust-region linearisation).
    pub fn mul_vec_transposed(&self, x: &[f64], y: &mut [f64]) {
        if self.split.is_some() {
            return self.gathered().mul_vec_transposed(x, y);
        }
        let p = &*self.pattern;
        y.fill(0.0);
        for i in 0..p.n_points() {
            let xi = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
            for k in p.offsets[i]..p.offsets[i + 1] {
                let c = 3 * p.cols[k] as usize;
                let b = &self.values[k];
                for d in 0..3 {
                    y[c + d] += b[d] * xi[0] + b[3 + d] * xi[1] + b[6 + d] * xi[2];
                }
            }
        }
    }

    /// The scalar diagonal (all of it, also with a split).
    pub fn diagonal(&self) -> Vec<f64> {
        let p = &*self.pattern;
        let mut d = vec![0.0; 3 * p.n_points()];
        for i in 0..p.n_points() {
            if let Some(k) = p.find(i, self.global_row(i)) {
                for c in 0..3 {
                    d[3 * i + c] = self.values[k][4 * c];
                }
            }
        }
        match &self.split {
            None => d,
            Some(s) => {
                let mut full = vec![0.0; self.dim()];
                s.exchange.all_gather_rows(&d, 3, &mut full);
                full
            }
        }
    }

    /// Every entry multiplied by `s`.
    pub fn scale(&mut self, s: f64) {
        for b in &mut self.values {
            for v in b {
                *v *= s;
            }
        }
    }

    /// Adds `s` to every diagonal entry.
    pub fn add_to_diagonal(&mut self, s: &[f64]) {
        let p = Arc::clone(&self.pattern);
        for i in 0..p.n_points() {
            let g = self.global_row(i);
            if let Some(k) = p.find(i, g) {
                for c in 0..3 {
                    self.values[k][4 * c] += s[3 * g + c];
                }
            }
        }
    }

    /// Kinematic boundary conditions (Peridigm
    /// `applyKinematicBC_InsertZerosAndSetDiagonal`, spec §6.9): the rows and columns of the
    /// prescribed unknowns are zeroed and their diagonal set to −(1/3N) Σ_k |K_kk|, the
    /// negated mean absolute diagonal taken before zeroing.
    pub fn apply_kinematic_bcs(&mut self, prescribed: &[bool]) {
        let diag = self.diagonal();
        let n = diag.len().max(1);
        let mean = diag.iter().map(|v| v.abs()).sum::<f64>() / n as f64;
        let p = Arc::clone(&self.pattern);
        for i in 0..p.n_points() {
            let g = self.global_row(i);
            for k in p.offsets[i]..p.offsets[i + 1] {
                let j = p.cols[k] as usize;
                let b = &mut self.values[k];
                for r in 0..3 {
                    for c in 0..3 {
                        if prescribed[3 * g + r] || prescribed[3 * j + c] {
                            b[3 * r + c] = if g == j && r == c { -mean } else { 0.0 };
                        }
                    }
                }
            }
        }
    }

    /// The scalar matrix in compressed-column form for `rsparse` (entries of exact zero kept,
    /// so the symbolic pattern is that of the bond families).
    fn to_csc(&self) -> rsparse::data::Sprs<f64> {
        // Row-major blocks of row point i, column point p: the scalar column 3p + c holds the
        // entries (3i + r, 3p + c). Build by columns from the transposed pattern.
        let p = &*self.pattern;
        let n = self.dim();
        let mut col_count = vec![0usize; n];
        for &c in &p.cols {
            for d in 0..3 {
                col_count[3 * c as usize + d] += 3;
            }
        }
        let mut colp = vec![0isize; n + 1];
        for c in 0..n {
            colp[c + 1] = colp[c] + col_count[c] as isize;
        }
        let nnz = colp[n] as usize;
        let mut next: Vec<usize> = colp[..n].iter().map(|&v| v as usize).collect();
        let mut rows = vec![0usize; nnz];
        let mut vals = vec![0.0; nnz];
        for i in 0..p.n_points() {
            for k in p.offsets[i]..p.offsets[i + 1] {
                let cp = 3 * p.cols[k] as usize;
                for c in 0..3 {
                    for r in 0..3 {
                        let at = next[cp + c];
                        rows[at] = 3 * i + r;
                        vals[at] = self.values[k][3 * r + c];
                        next[cp + c] += 1;
                    }
                }
            }
        }
        rsparse::data::Sprs {
            nzmax: nnz,
            m: n,
            n,
            p: colp,
            i: rows,
            x: vals,
        }
    }
}

/// Why a linear solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearSolveError {
    /// The LU factorisation met a zero pivot.
    #[error("the tangent matrix is singular (LU factorisation failed: {0})")]
    Singular(String),
    /// CG did not reach its tolerance.
    #[error(
        "conjugate gradients did not converge in {iterations} iterations (relative residual {residual:e})"
    )]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// ‖r‖/‖b‖ reached.
        residual: f64,
    },
    /// A value became NaN or infinite.
    #[error("the linear solve produced a non-finite value")]
    NonFinite,
}

/// Solves A x = b for the symmetric positive definite matrices of the implicit solvers:
/// block-Jacobi conjugate gradients to relative residual `cg_tolerance`, and, where CG fails
/// (an indefinite tangent) on a system of at most [`DIRECT_LIMIT`] unknowns, the direct LU.
pub fn solve(a: &BlockMatrix, b: &[f64], cg_tolerance: f64) -> Result<Vec<f64>, LinearSolveError> {
    let _timed = crate::timing::Phase::LinearSolve.start();
    let pre = BlockJacobi::new(a);
    let mut x = vec![0.0; b.len()];
    match conjugate_gradient(
        |v, out| a.mul_vec(v, out),
        |r, z| pre.apply(r, z),
        b,
        &mut x,
        cg_tolerance,
        10 * b.len().max(10),
    ) {
        Ok(_) => Ok(x),
        Err(_) if a.dim() <= DIRECT_LIMIT => solve_direct(a, b),
        Err(e) => Err(e),
    }
}

/// [`solve`] restricted to the range of the orthogonal projector `project` (p ← P p), for a
/// singular A whose null space P removes (the free rigid modes of a static problem,
/// `rigid_modes`): CG on P A P with the preconditioner P M⁻¹ P and right-hand side P b, so
/// every iterate lies in the range of P and the solve neither stalls on the part of b that A
/// cannot reach nor returns a multiple of the null space. Where CG fails, the direct LU
/// solution, projected.
pub fn solve_projected(
    a: &BlockMatrix,
    b: &[f64],
    cg_tolerance: f64,
    project: &dyn Fn(&mut [f64]),
) -> Result<Vec<f64>, LinearSolveError> {
    let _timed = crate::timing::Phase::LinearSolve.start();
    let pre = BlockJacobi::new(a);
    let mut rhs = b.to_vec();
    project(&mut rhs);
    let mut x = vec![0.0; b.len()];
    match conjugate_gradient(
        |v, out| {
            a.mul_vec(v, out);
            project(out);
        },
        |r, z| {
            pre.apply(r, z);
            project(z);
        },
        &rhs,
        &mut x,
        cg_tolerance,
        10 * b.len().max(10),
    ) {
        Ok(_) => Ok(x),
        Err(_) if a.dim() <= DIRECT_LIMIT => {
            let mut x = solve_direct(a, b)?;
            project(&mut x);
            Ok(x)
        }
        Err(e) => Err(e),
    }
}

/// Sparse LU with partial pivoting and an AMD ordering of A + Aᵀ ([`LuFactors`]).
pub fn solve_direct(a: &BlockMatrix, b: &[f64]) -> Result<Vec<f64>, LinearSolveError> {
    let _timed = crate::timing::Phase::LinearSolve.start();
    let mut x = vec![0.0; b.len()];
    LuFactors::new(a)?.solve(b, &mut x);
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(LinearSolveError::Singular("a zero pivot".into()))
    }
}

/// A sparse LU factorisation P A Q = L U (`rsparse::sqr` with an AMD ordering of A + Aᵀ, then
/// `rsparse::lu` with partial pivoting), kept for repeated solves.
pub struct LuFactors {
    symbolic: rsparse::data::Symb,
    numeric: rsparse::data::Nmrc<f64>,
    n: usize,
}

impl LuFactors {
    /// Factorises `a`.
    ///
    /// # Errors
    /// A zero pivot.
    pub fn new(a: &BlockMatrix) -> Result<Self, LinearSolveError> {
        Self::of_csc(&a.gathered().to_csc())
    }

    /// Factorises a square matrix given in compressed columns.
    ///
    /// # Errors
    /// A zero pivot.
    pub fn of_csc(csc: &rsparse::data::Sprs<f64>) -> Result<Self, LinearSolveError> {
        let _timed = crate::timing::Phase::Preconditioner.start();
        let mut symbolic = rsparse::sqr(csc, 1, false);
        let numeric = rsparse::lu(csc, &mut symbolic, 1.0)
            .map_err(|e| LinearSolveError::Singular(format!("{e:?}")))?;
        Ok(LuFactors {
            symbolic,
            numeric,
            n: csc.n,
        })
    }

    /// x = A⁻¹ b.
    pub fn solve(&self, b: &[f64], x: &mut [f64]) {
        let mut w = vec![0.0; self.n];
        match &self.numeric.pinv {
            Some(p) => {
                for k in 0..self.n {
                    w[p[k] as usize] = b[k];
                }
            }
            None => w.copy_from_slice(b),
        }
        rsparse::lsolve(&self.numeric.l, &mut w);
        rsparse::usolve(&self.numeric.u, &mut w);
        match &self.symbolic.q {
            Some(q) => {
                for k in 0..self.n {
                    x[q[k] as usize] = w[k];
                }
            }
            None => x.copy_from_slice(&w),
        }
    }
}

/// The inverses of the 3×3 diagonal blocks (identity where a block is singular).
#[derive(Debug, Clone)]
pub struct BlockJacobi {
    inv: Vec<[f64; 9]>,
}

impl BlockJacobi {
    /// Inverts the diagonal blocks of `a` (with a split, the held rows' blocks, then
    /// all-gathered: 9 values per point once per preconditioner, none per application).
    pub fn new(a: &BlockMatrix) -> Self {
        let _timed = crate::timing::Phase::Preconditioner.start();
        let p = &*a.pattern;
        let inv: Vec<[f64; 9]> = (0..p.n_points())
            .map(|i| {
                p.find(i, a.global_row(i))
                    .and_then(|k| invert3(&a.values[k]))
                    .unwrap_or([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
            })
            .collect();
        let Some(s) = &a.split else {
            return BlockJacobi { inv };
        };
        let mine: Vec<f64> = inv.iter().flatten().copied().collect();
        let mut full = vec![0.0; 9 * s.n_points];
        s.exchange.all_gather_rows(&mine, 9, &mut full);
        BlockJacobi {
            inv: full
                .chunks_exact(9)
                .map(|c| c.try_into().expect("invariant: chunks of 9"))
                .collect(),
        }
    }

    /// z = M⁻¹ r.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        for (i, m) in self.inv.iter().enumerate() {
            let (a, b, c) = (r[3 * i], r[3 * i + 1], r[3 * i + 2]);
            z[3 * i] = m[0] * a + m[1] * b + m[2] * c;
            z[3 * i + 1] = m[3] * a + m[4] * b + m[5] * c;
            z[3 * i + 2] = m[6] * a + m[7] * b + m[8] * c;
        }
    }
}

/// The inverse of a row-major 3×3 matrix, `None` if it is singular.
pub fn invert3(m: &[f64; 9]) -> Option<[f64; 9]> {
    let c00 = m[4] * m[8] - m[5] * m[7];
    let c01 = m[5] * m[6] - m[3] * m[8];
    let c02 = m[3] * m[7] - m[4] * m[6];
    let det = m[0] * c00 + m[1] * c01 + m[2] * c02;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let s = 1.0 / det;
    Some([
        c00 * s,
        (m[2] * m[7] - m[1] * m[8]) * s,
        (m[1] * m[5] - m[2] * m[4]) * s,
        c01 * s,
        (m[0] * m[8] - m[2] * m[6]) * s,
        (m[2] * m[3] - m[0] * m[5]) * s,
        c02 * s,
        (m[1] * m[6] - m[0] * m[7]) * s,
        (m[0] * m[4] - m[1] * m[3]) * s,
    ])
}

/// Dot product in index order.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Euclidean norm.
pub fn norm2(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Preconditioned conjugate gradients (Hestenes–Stiefel) from the initial `x`, stopping when
/// ‖r‖ ≤ `tolerance` ‖b‖. Returns the iterations done.
pub fn conjugate_gradient(
    mul: impl Fn(&[f64], &mut [f64]),
    precondition: impl Fn(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
) -> Result<usize, LinearSolveError> {
    let _timed = crate::timing::Phase::LinearSolve.start();
    let n = b.len();
    let b_norm = norm2(b);
    if b_norm == 0.0 {
        x.fill(0.0);
        return Ok(0);
    }
    let mut r = vec![0.0; n];
    mul(x, &mut r);
    for (ri, bi) in r.iter_mut().zip(b) {
        *ri = bi - *ri;
    }
    let mut z = vec![0.0; n];
    precondition(&r, &mut z);
    let mut p = z.clone();
    let mut q = vec![0.0; n];
    let mut rz = dot(&r, &z);
    for it in 0..max_iterations {
        let rn = norm2(&r);
        if !rn.is_finite() {
            return Err(LinearSolveError::NonFinite);
        }
        if rn <= tolerance * b_norm {
            return Ok(it);
        }
        mul(&p, &mut q);
        let pq = dot(&p, &q);
        if pq == 0.0 || !pq.is_finite() {
            return Err(LinearSolveError::NotConverged {
                iterations: it,
                residual: rn / b_norm,
            });
        }
        let alpha = rz / pq;
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * q[k];
        }
        crate::timing::add_linear_iterations(1);
        precondition(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
    }
    let rn = norm2(&r);
    if rn <= tolerance * b_norm {
        Ok(max_iterations)
    } else {
        Err(LinearSolveError::NotConverged {
            iterations: max_iterations,
            residual: rn / b_norm,
        })
    }
}

/// Restarted GMRES(m) with right preconditioning from the initial `x`, stopping when the
/// residual estimate falls to `tolerance` ‖b‖ (the inexact Newton solves of `NOXQuasiStatic`,
/// whose AztecOO default is GMRES with relative tolerance 10⁻⁴). Returns the iterations done.
#[expect(
    clippy::too_many_arguments,
    reason = "operator, preconditioner and stopping rule are all explicit"
)]
pub fn gmres(
    mul: &mut dyn FnMut(&[f64], &mut [f64]),
    precondition: &dyn Fn(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    restart: usize,
    max_iterations: usize,
    work: &mut Vec<f64>,
) -> Result<usize, LinearSolveError> {
    let _timed = crate::timing::Phase::LinearSolve.start();
    let n = b.len();
    let b_norm = norm2(b);
    if b_norm == 0.0 {
        x.fill(0.0);
        return Ok(0);
    }
    let m = restart.max(1);
    let mut total = 0;
    let mut tmp = vec![0.0; n];
    let mut z = vec![0.0; n];
    loop {
        // r = b − A x
        mul(x, &mut tmp);
        let r: Vec<f64> = b.iter().zip(&tmp).map(|(bi, ai)| bi - ai).collect();
        let beta = norm2(&r);
        if !beta.is_finite() {
            return Err(LinearSolveError::NonFinite);
        }
        if beta <= tolerance * b_norm {
            return Ok(total);
        }
        if total >= max_iterations {
            return Err(LinearSolveError::NotConverged {
                iterations: total,
                residual: beta / b_norm,
            });
        }
        work.clear();
        work.extend(r.iter().map(|v| v / beta));
        let mut h = vec![vec![0.0; m]; m + 1];
        let (mut cs, mut sn) = (vec![0.0; m], vec![0.0; m]);
        let mut g = vec![0.0; m + 1];
        g[0] = beta;
        let mut k_done = 0;
        for k in 0..m {
            precondition(&work[k * n..(k + 1) * n], &mut z);
            mul(&z, &mut tmp);
            // Modified Gram–Schmidt.
            for j in 0..=k {
                let v = &work[j * n..(j + 1) * n];
                let hj = dot(&tmp, v);
                h[j][k] = hj;
                for (t, vi) in tmp.iter_mut().zip(v) {
                    *t -= hj * vi;
                }
            }
            let hn = norm2(&tmp);
            h[k + 1][k] = hn;
            for j in 0..k {
                let t = cs[j] * h[j][k] + sn[j] * h[j + 1][k];
                h[j + 1][k] = -sn[j] * h[j][k] + cs[j] * h[j + 1][k];
                h[j][k] = t;
            }
            let d = (h[k][k] * h[k][k] + h[k + 1][k] * h[k + 1][k]).sqrt();
            if d == 0.0 {
                k_done = k;
                break;
            }
            cs[k] = h[k][k] / d;
            sn[k] = h[k + 1][k] / d;
            h[k][k] = d;
            h[k + 1][k] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            total += 1;
            crate::timing::add_linear_iterations(1);
            k_done = k + 1;
            let converged = g[k + 1].abs() <= tolerance * b_norm;
            if converged || hn == 0.0 || total >= max_iterations {
                break;
            }
            work.extend(tmp.iter().map(|v| v / hn));
        }
        // Back substitution for y, then x += M⁻¹ V y.
        let mut y = vec![0.0; k_done];
        for i in (0..k_done).rev() {
            let mut s = g[i];
            for j in i + 1..k_done {
                s -= h[i][j] * y[j];
            }
            y[i] = s / h[i][i];
        }
        tmp.fill(0.0);
        for (j, yj) in y.iter().enumerate() {
            for (t, v) in tmp.iter_mut().zip(&work[j * n..(j + 1) * n]) {
                *t += yj * v;
            }
        }
        precondition(&tmp, &mut z);
        for (xi, zi) in x.iter_mut().zip(&z) {
            *xi += zi;
        }
        if k_done == 0 {
            return Err(LinearSolveError::NotConverged {
                iterations: total,
                residual: 1.0,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1-D chain of `n` points coupled to their neighbours, isotropic in each block.
    fn chain(n: usize) -> BlockMatrix {
        let mut offsets = vec![0];
        let mut cols = Vec::new();
        for i in 0..n {
            for p in i.saturating_sub(1)..(i + 2).min(n) {
                cols.push(p as u32);
            }
            offsets.push(cols.len());
        }
        let pattern = Arc::new(BlockPattern { offsets, cols });
        let mut a = BlockMatrix::zeros(Arc::clone(&pattern));
        for i in 0..n {
            for k in pattern.offsets[i]..pattern.offsets[i + 1] {
                let v = if pattern.cols[k] as usize == i {
                    4.0
                } else {
                    -1.0
                };
                a.values[k] = [v, 0.1, 0.0, 0.1, v, 0.0, 0.0, 0.0, v];
            }
        }
        a
    }

    fn residual(a: &BlockMatrix, x: &[f64], b: &[f64]) -> f64 {
        let mut ax = vec![0.0; b.len()];
        a.mul_vec(x, &mut ax);
        ax.iter()
            .zip(b)
            .map(|(u, v)| (u - v).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn direct_cg_and_gmres_solve_the_same_system() {
        let a = chain(20);
        let b: Vec<f64> = (0..60).map(|k| (k as f64 * 0.37).sin()).collect();
        let x = solve_direct(&a, &b).unwrap();
        assert!(residual(&a, &x, &b) < 1e-12);
        let pre = BlockJacobi::new(&a);
        let mut y = vec![0.0; 60];
        conjugate_gradient(
            |v, o| a.mul_vec(v, o),
            |r, z| pre.apply(r, z),
            &b,
            &mut y,
            1e-13,
            500,
        )
        .unwrap();
        assert!(residual(&a, &y, &b) < 1e-11);
        let mut w = vec![0.0; 60];
        let mut work = Vec::new();
        gmres(
            &mut |v, o| a.mul_vec(v, o),
            &|r, z| pre.apply(r, z),
            &b,
            &mut w,
            1e-13,
            7,
            500,
            &mut work,
        )
        .unwrap();
        assert!(residual(&a, &w, &b) < 1e-11);
    }

    #[test]
    fn the_transposed_product_is_the_product_with_the_transpose() {
        let mut a = chain(4);
        // Make it non-symmetric.
        for (k, b) in a.values.iter_mut().enumerate() {
            b[1] += 0.3 * k as f64;
            b[5] -= 0.07 * k as f64;
        }
        let x: Vec<f64> = (0..12).map(|k| (k as f64 * 0.91).cos()).collect();
        let mut y = vec![0.0; 12];
        a.mul_vec_transposed(&x, &mut y);
        for (c, yc) in y.iter().enumerate() {
            let expected: f64 = x.iter().enumerate().map(|(r, xr)| a.get(r, c) * xr).sum();
            assert!((yc - expected).abs() < 1e-14, "{c}: {yc} vs {expected}");
        }
    }

    #[test]
    fn a_projected_solve_of_a_singular_system_has_no_null_space_part() {
        // A free chain (no Dirichlet end) is singular: the uniform x-, y- and z-motions are
        // its null space. A consistent right-hand side (orthogonal to them) is solved in
        // the complement.
        let mut a = chain(6);
        for i in 0..6 {
            let end = i == 0 || i == 5;
            let k = a.pattern.find(i, i).unwrap();
            let d = if end { 1.0 } else { 2.0 };
            a.values[k] = [d, 0.0, 0.0, 0.0, d, 0.0, 0.0, 0.0, d];
            for j in [i.wrapping_sub(1), i + 1] {
                if let Some(k) = (j < 6).then(|| a.pattern.find(i, j)).flatten() {
                    a.values[k] = [-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0];
                }
            }
        }
        let project = |v: &mut [f64]| {
            for c in 0..3 {
                let mean = (0..6).map(|i| v[3 * i + c]).sum::<f64>() / 6.0;
                (0..6).for_each(|i| v[3 * i + c] -= mean);
            }
        };
        let mut b: Vec<f64> = (0..18).map(|k| (k as f64 * 0.37).sin()).collect();
        project(&mut b);
        let x = solve_projected(&a, &b, 1e-13, &project).unwrap();
        assert!(residual(&a, &x, &b) < 1e-12);
        for c in 0..3 {
            let mean: f64 = (0..6).map(|i| x[3 * i + c]).sum::<f64>();
            assert!(mean.abs() < 1e-13, "component {c}: {mean}");
        }
    }

    #[test]
    fn kinematic_bcs_zero_rows_and_columns_and_set_the_mean_diagonal() {
        let mut a = chain(3);
        let mut fixed = vec![false; 9];
        fixed[4] = true;
        a.apply_kinematic_bcs(&fixed);
        assert_eq!(a.get(4, 4), -4.0);
        assert_eq!(a.get(4, 3), 0.0);
        assert_eq!(a.get(3, 4), 0.0);
        assert_eq!(a.get(1, 4), 0.0);
        assert_eq!(a.get(0, 1), 0.1);
    }

    /// One process holding every row, in `order`: the split's bookkeeping without ranks.
    struct OneProcess {
        order: Vec<u32>,
        global: Arc<BlockPattern>,
    }

    impl RowExchange for OneProcess {
        fn all_gather_rows(&self, mine: &[f64], width: usize, full: &mut [f64]) {
            for (i, &g) in self.order.iter().enumerate() {
                let g = g as usize;
                full[width * g..width * (g + 1)].copy_from_slice(&mine[width * i..width * (i + 1)]);
            }
        }

        fn all_gather_matrix(&self, mine: &BlockMatrix) -> BlockMatrix {
            let mut k = BlockMatrix::zeros(Arc::clone(&self.global));
            for (i, &g) in self.order.iter().enumerate() {
                let g = g as usize;
                let row = &mine.values[mine.pattern.offsets[i]..mine.pattern.offsets[i + 1]];
                k.values[self.global.offsets[g]..self.global.offsets[g + 1]].copy_from_slice(row);
            }
            k
        }
    }

    /// `a`'s rows in reverse order, as a split matrix.
    fn reversed(a: &BlockMatrix) -> BlockMatrix {
        let p = &*a.pattern;
        let order: Vec<u32> = (0..p.n_points() as u32).rev().collect();
        let mut held = BlockPattern {
            offsets: vec![0],
            cols: Vec::new(),
        };
        let mut values = Vec::new();
        for &g in &order {
            let range = p.offsets[g as usize]..p.offsets[g as usize + 1];
            held.cols.extend_from_slice(&p.cols[range.clone()]);
            values.extend_from_slice(&a.values[range]);
            held.offsets.push(held.cols.len());
        }
        let split = Rc::new(RowSplit {
            rows: order.clone(),
            n_points: p.n_points(),
            exchange: Rc::new(OneProcess {
                order,
                global: Arc::clone(&a.pattern),
            }),
        });
        let mut k = BlockMatrix::zeros_split(Arc::new(held), split);
        k.values = values;
        k
    }

    #[test]
    fn a_split_matrix_gives_the_bits_of_the_matrix_of_all_rows() {
        let mut a = chain(7);
        for (k, b) in a.values.iter_mut().enumerate() {
            b[1] += 0.3 * k as f64;
            b[5] -= 0.07 * k as f64;
        }
        let mut fixed = vec![false; 21];
        fixed[4] = true;
        fixed[17] = true;
        let add: Vec<f64> = (0..21).map(|k| 0.01 * k as f64).collect();
        let mut split = reversed(&a);
        for m in [&mut a, &mut split] {
            m.apply_kinematic_bcs(&fixed);
            m.scale(-1.5);
            m.add_to_diagonal(&add);
        }
        assert_eq!(split.dim(), 21);
        assert_eq!(split.diagonal(), a.diagonal());
        assert_eq!(split.get(4, 4), a.get(4, 4));
        let x: Vec<f64> = (0..21).map(|k| (k as f64 * 0.91).cos()).collect();
        let (mut y, mut z) = (vec![0.0; 21], vec![0.0; 21]);
        a.mul_vec(&x, &mut y);
        split.mul_vec(&x, &mut z);
        assert_eq!(y, z);
        a.mul_vec_transposed(&x, &mut y);
        split.mul_vec_transposed(&x, &mut z);
        assert_eq!(y, z);
        BlockJacobi::new(&a).apply(&x, &mut y);
        BlockJacobi::new(&split).apply(&x, &mut z);
        assert_eq!(y, z);
        LuFactors::new(&a).unwrap().solve(&x, &mut y);
        LuFactors::new(&split).unwrap().solve(&x, &mut z);
        assert_eq!(y, z);
        assert_eq!(solve(&a, &x, 1e-12), solve(&split, &x, 1e-12));
        let sgs = |m: &BlockMatrix| super::super::block_sgs::solve(m, &x, 1e-12, None);
        let (all, held) = (sgs(&a).unwrap(), sgs(&split).unwrap());
        assert_eq!((all.0, all.1.iterations), (held.0, held.1.iterations));
    }

    #[test]
    fn invert3_inverts() {
        let m = [2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0];
        let inv = invert3(&m).unwrap();
        for r in 0..3 {
            for c in 0..3 {
                let v: f64 = (0..3).map(|k| m[3 * r + k] * inv[3 * k + c]).sum();
                assert!((v - if r == c { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        assert!(invert3(&[0.0; 9]).is_none());
    }
}
