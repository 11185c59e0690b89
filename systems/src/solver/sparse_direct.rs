//! The sparse direct solver of `QuasiStatic` and `Implicit` (issue 27): a supernodal sparse
//! Cholesky factorisation L Lᵀ = P S Pᵀ from the `faer` crate, with S = (A + Aᵀ)/2 the
//! symmetric part of the tangent and P an ordering of the point graph (each point's three
//! unknowns kept together, so the supernodes hold whole points): approximate minimum degree or
//! geometric nested dissection (`nested_dissection`), whichever gives the smaller factor.
//!
//! Peridigm solves these systems with Belos CG (QuasiStatic, `src/core/Peridigm.cpp`,
//! `executeQuasiStatic`) or AztecOO (Implicit, `executeImplicit`) to a relative residual of
//! 10⁻⁴…10⁻⁶; a direct solve gives the Newton step to rounding instead, so the iterates are
//! exact Newton steps of the symmetrised tangent. The finite-difference tangents are symmetric
//! to rounding of their probes (the verbose output reports ‖A − Aᵀ‖_max / ‖A‖_max), and the
//! block Gauss–Seidel CG that this replaces also treats A as symmetric.
//!
//! The choice ([`choose`]): the direct solve wherever no rigid motion is left free (the matrix
//! is then positive definite; with free rigid modes it is singular and the projected CG of
//! `block_sgs` stays) and the factor L, whose size the symbolic factorisation gives before any
//! number is computed, holds at most [`MAX_FACTOR_ENTRIES`] values; else the Krylov solver of
//! the caller. A factorisation that meets a non-positive pivot (an unstable, softening tangent)
//! also hands the system to the caller's Krylov solver, which then falls back as before.
//!
//! Reuse: the pattern of the tangent is fixed for a run (the bond families), so the ordering and
//! the symbolic factorisation are computed once and kept in a [`DirectCache`] for every Newton
//! iteration and load step. The numeric factorisation is redone for every solve: Peridigm forms
//! the tangent anew at every Newton iteration of both solvers, with no option to keep it.
//!
//! Determinism: the factorisation and the triangular solves run sequentially (`Par::Seq`) on
//! values gathered in a fixed order, so the bits do not depend on the thread count. A matrix
//! split over ranks is all-gathered first and factored redundantly on every rank, so a
//! distributed run takes the serial bits (every rank holds the whole right-hand side).
use std::sync::Arc;
use std::time::{Duration, Instant};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky, simplicial,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use glam::DVec3;

use super::block_sgs::LinearStats;
use super::sparse::{BlockMatrix, BlockPattern};

/// Largest factor L (stored values, 8 bytes each) the direct solver takes: 1.5 × 10⁸ values,
/// 1.2 GB. tensile_test's factor holds 3.9 × 10⁷ (PERFORMANCE.md, "Quasi-static solves").
pub const MAX_FACTOR_ENTRIES: usize = 150_000_000;

/// GMRES restart length and iteration limit of the refinement on A (the asymmetry of the
/// finite-difference tangents, ~10⁻³ of its largest entry in tensile_test, takes 2–4).
const REFINEMENT_RESTART: usize = 30;
const REFINEMENT_MAX_ITERATIONS: usize = 100;

/// GMRES iterations a solve preconditioned by an earlier tangent's factor may take before the
/// tangent is factored anew (one restart cycle), and the count above which the next solve
/// factors anew: a factorisation costs about as much as tens of iterations' triangular solves.
const REUSE_MAX_ITERATIONS: usize = 30;
const REFACTOR_AFTER: usize = 10;

/// Which linear solver a system gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choice {
    /// The sparse Cholesky factorisation.
    Direct,
    /// The caller's preconditioned Krylov solver: rigid modes are free.
    KrylovFreeRigidModes,
    /// The caller's preconditioned Krylov solver: the factor would hold this many values.
    KrylovFactorTooLarge(usize),
    /// The caller's preconditioned Krylov solver: the pattern is not structurally symmetric.
    KrylovUnsymmetricPattern,
}

/// The selection rule: direct where no rigid mode is free and the factor of `factor_entries`
/// values fits under [`MAX_FACTOR_ENTRIES`].
pub fn choose(free_rigid_modes: bool, factor_entries: usize) -> Choice {
    if free_rigid_modes {
        Choice::KrylovFreeRigidModes
    } else if factor_entries > MAX_FACTOR_ENTRIES {
        Choice::KrylovFactorTooLarge(factor_entries)
    } else {
        Choice::Direct
    }
}

/// What the last factorisation was (for the verbose report).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FactorInfo {
    /// Scalar unknowns.
    pub n: usize,
    /// Values stored in L.
    pub factor_entries: usize,
    /// max |A_rc − A_cr| / max |A_rc| of the matrix factored.
    pub asymmetry: f64,
    /// Time of the numeric factorisation.
    pub factor_time: Duration,
    /// The ordering of the points.
    pub ordering: PointOrdering,
    /// Whether the solve was preconditioned by the factor of an earlier tangent (then
    /// `factor_time` is zero).
    pub reused: bool,
}

/// The fill-reducing ordering of the points.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum PointOrdering {
    /// Approximate minimum degree (faer's AMD on the point graph).
    #[default]
    MinimumDegree,
    /// Geometric nested dissection (`nested_dissection`).
    NestedDissection,
}

impl PointOrdering {
    /// Its name in the verbose report.
    pub fn name(self) -> &'static str {
        match self {
            PointOrdering::MinimumDegree => "AMD",
            PointOrdering::NestedDissection => "nested dissection",
        }
    }
}

/// The ordering and symbolic factorisation of one pattern.
struct Symbolic {
    /// The point ordering that gave the smaller factor.
    ordering: PointOrdering,
    pattern: Arc<BlockPattern>,
    /// Upper triangle of the scalar matrix in compressed columns: column 3i + d holds the
    /// rows 3p + e ≤ 3i + d of the blocks (i, p), p ≤ i, in ascending order (empty where the
    /// point graph showed the factor too large).
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// For each block (i, p) with p ≤ i, in row order, the index of block (p, i); row point
    /// i's start at `transposed_start[i]`.
    transposed: Vec<usize>,
    transposed_start: Vec<usize>,
    /// `None` where the factor is too large (then only its size is kept).
    cholesky: Option<SymbolicCholesky<usize>>,
    /// Values of L: what the supernodal factorisation stores, or where the point graph
    /// declined it, the exact fill of the better ordering (no more than that).
    factor_entries: usize,
}

/// The symbolic factorisation kept across Newton iterations and load steps.
#[derive(Default)]
pub struct DirectCache {
    symbolic: Option<Result<Symbolic, Choice>>,
    /// The factor L of the last factorisation, kept to precondition the next solves.
    factor: Option<KeptFactor>,
    /// The reference positions of the points, for the nested-dissection ordering (without
    /// them only minimum degree is tried).
    points: Option<Vec<DVec3>>,
}

/// A numeric factorisation kept for later solves.
struct KeptFactor {
    /// The values of L, in the symbolic factorisation's layout.
    values: Vec<f64>,
    /// max |A − Aᵀ| / max |A| of the matrix it factored.
    asymmetry: f64,
}

/// Why a direct solve was not done (the caller's Krylov solver takes the system).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Declined {
    /// The selection rule chose the Krylov solver.
    Chosen(Choice),
    /// The factorisation met a non-positive pivot.
    NotPositiveDefinite,
    /// GMRES preconditioned by the factorisation did not reach the tolerance.
    RefinementFailed,
}

impl DirectCache {
    /// A cache with nothing computed yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// A cache for the tangents of `world`'s points, whose orderings may also dissect the
    /// body by the points' reference positions.
    pub fn of_world(world: &bevy_ecs::world::World) -> Self {
        let points = &world.resource::<components::point::PointData>().reference;
        DirectCache {
            symbolic: None,
            factor: None,
            points: Some(points.clone()),
        }
    }

    /// Solves A x = b to relative residual `tolerance` by the sparse Cholesky factorisation
    /// of its symmetric part where [`choose`] picks it (`free_rigid_modes`: the constraints
    /// leave a rigid motion free), refined by GMRES on A. A matrix split over ranks is
    /// gathered first.
    ///
    /// # Errors
    /// [`Declined`]: the caller solves with its Krylov solver.
    pub fn solve(
        &mut self,
        a: &BlockMatrix,
        b: &[f64],
        tolerance: f64,
        free_rigid_modes: bool,
    ) -> Result<(Vec<f64>, LinearStats), Declined> {
        if free_rigid_modes {
            return Err(Declined::Chosen(Choice::KrylovFreeRigidModes));
        }
        let _timed = crate::timing::Phase::LinearSolve.start();
        let start = Instant::now();
        let a = a.gathered();
        if self
            .refresh_symbolic(&a.pattern)
            .map_err(Declined::Chosen)?
        {
            self.factor = None;
        }
        let Some(Ok(symbolic)) = &self.symbolic else {
            unreachable!("invariant: refresh_symbolic succeeded")
        };
        let Some(cholesky) = &symbolic.cholesky else {
            return Err(Declined::Chosen(Choice::KrylovFactorTooLarge(
                symbolic.factor_entries,
            )));
        };
        let info = |kept: &KeptFactor, factor_time, reused| FactorInfo {
            n: a.dim(),
            factor_entries: symbolic.factor_entries,
            asymmetry: kept.asymmetry,
            factor_time,
            ordering: symbolic.ordering,
            reused,
        };
        // The factor of an earlier tangent first: the pattern is the run's, the values move
        // little between Newton iterations and steps, so GMRES on A preconditioned by it
        // reaches the tolerance in a few iterations where a new factorisation would take the
        // time of hundreds. Only the iteration count decides (never a clock), so the choice
        // and the bits are the same on every thread and rank count.
        if let Some(kept) = &self.factor {
            let llt = LltRef::new(cholesky, &kept.values);
            if let Ok((x, iterations)) = refine(&a, llt, b, tolerance, REUSE_MAX_ITERATIONS) {
                let stats = LinearStats {
                    iterations,
                    setup: start.elapsed(),
                    factor: Some(info(kept, Duration::ZERO, true)),
                    ..LinearStats::default()
                };
                if iterations > REFACTOR_AFTER {
                    self.factor = None;
                }
                crate::timing::add_direct_solve();
                return Ok((x, stats));
            }
        }
        let (values, asymmetry) = symbolic.upper_values(&a);
        let n = a.dim();
        let upper = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(n, n, &symbolic.col_ptr, None, &symbolic.row_idx),
            &values,
        );
        let mut l_values = vec![0.0; cholesky.len_val()];
        let par = Par::Seq;
        let mut mem =
            MemBuffer::new(cholesky.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
        let factor_start = Instant::now();
        let factorising = crate::timing::Phase::Preconditioner.start();
        cholesky
            .factorize_numeric_llt(
                &mut l_values,
                upper,
                Side::Upper,
                Default::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|_| Declined::NotPositiveDefinite)?;
        drop(factorising);
        let factor_time = factor_start.elapsed();
        let kept = KeptFactor {
            values: l_values,
            asymmetry,
        };
        // A itself, not S, is the tangent: GMRES on A preconditioned by S⁻¹ from x = S⁻¹ b
        // takes the solution to the tolerance of the CG it replaces (a few iterations for the
        // asymmetry of a finite-difference tangent; none where A is symmetric).
        let llt = LltRef::new(cholesky, &kept.values);
        let (x, iterations) = refine(&a, llt, b, tolerance, REFINEMENT_MAX_ITERATIONS)?;
        crate::timing::add_direct_solve();
        let stats = LinearStats {
            iterations,
            setup: start.elapsed(),
            factor: Some(info(&kept, factor_time, false)),
            ..LinearStats::default()
        };
        self.factor = Some(kept);
        Ok((x, stats))
    }

    /// Makes the symbolic factorisation that of `pattern`, computing it on first use and
    /// whenever the pattern changes (a gathered matrix brings an equal pattern in a new
    /// allocation); `true` where it was computed anew.
    fn refresh_symbolic(&mut self, pattern: &Arc<BlockPattern>) -> Result<bool, Choice> {
        let stale = match &self.symbolic {
            Some(Ok(s)) => !Arc::ptr_eq(&s.pattern, pattern) && *s.pattern != **pattern,
            Some(Err(_)) | None => true,
        };
        if stale {
            let _timed = crate::timing::Phase::Preconditioner.start();
            self.symbolic = Some(Symbolic::new(pattern, self.points.as_deref()));
        }
        match &self.symbolic {
            Some(Ok(_)) => Ok(stale),
            Some(Err(c)) => Err(*c),
            None => unreachable!("invariant: set above"),
        }
    }
}

impl Symbolic {
    /// Orders the point graph, builds the scalar upper pattern and factors it symbolically.
    fn new(pattern: &Arc<BlockPattern>, points: Option<&[DVec3]>) -> Result<Self, Choice> {
        let np = pattern.n_points();
        let n = 3 * np;
        // Structural symmetry: block (p, i) for every block (i, p).
        let mut transposed = Vec::new();
        let mut transposed_start = Vec::with_capacity(np + 1);
        for i in 0..np {
            transposed_start.push(transposed.len());
            for k in pattern.offsets[i]..pattern.offsets[i + 1] {
                let p = pattern.cols[k] as usize;
                if p > i {
                    break;
                }
                transposed.push(pattern.find(p, i).ok_or(Choice::KrylovUnsymmetricPattern)?);
            }
        }
        transposed_start.push(transposed.len());
        // Both orderings are factored symbolically (cheap next to one numeric factorisation)
        // and the one with the smaller factor is kept: dissection wins on bodies that are thick
        // in every direction, minimum degree on thin ones.
        let amd = point_ordering(pattern).ok_or(Choice::KrylovUnsymmetricPattern)?;
        let nd = points.and_then(|x| super::nested_dissection::order(pattern, x));
        // The exact fill of either ordering from the point graph first: where even the smaller
        // is over the limit, the scalar analysis (which stores at least that many values, its
        // supernodes padded) cannot choose the direct solver, and it and the scalar pattern
        // took seconds and hundreds of MB at 51,200 points (`block_fill`).
        let fewest = std::iter::once(&amd)
            .chain(&nd)
            .map(|order| block_fill(pattern, order))
            .min()
            .unwrap_or(0);
        let (mut col_ptr, mut row_idx) = (Vec::new(), Vec::new());
        let (ordering, cholesky, factor_entries) = if choose(false, fewest) == Choice::Direct {
            (col_ptr, row_idx) = scalar_upper_pattern(pattern);
            let upper = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
            let mut best = (
                PointOrdering::MinimumDegree,
                symbolic_cholesky(upper, &amd, CholeskySymbolicParams::default())?,
            );
            if let Some(nd) = nd {
                let dissected = symbolic_cholesky(upper, &nd, CholeskySymbolicParams::default())?;
                if dissected.len_val() < best.1.len_val() {
                    best = (PointOrdering::NestedDissection, dissected);
                }
            }
            let (ordering, cholesky) = best;
            let factor_entries = cholesky.len_val();
            let cholesky = (choose(false, factor_entries) == Choice::Direct).then_some(cholesky);
            (ordering, cholesky, factor_entries)
        } else {
            (PointOrdering::MinimumDegree, None, fewest)
        };
        Ok(Symbolic {
            ordering,
            pattern: Arc::clone(pattern),
            col_ptr,
            row_idx,
            transposed,
            transposed_start,
            cholesky,
            factor_entries,
        })
    }

    /// The values of the upper pattern from S = (A + Aᵀ)/2, and max |A − Aᵀ| / max |A|.
    fn upper_values(&self, a: &BlockMatrix) -> (Vec<f64>, f64) {
        let pattern = &*self.pattern;
        let mut values = Vec::with_capacity(self.row_idx.len());
        let (mut skew, mut largest) = (0.0_f64, 0.0_f64);
        for i in 0..pattern.n_points() {
            let row = pattern.offsets[i]..pattern.offsets[i + 1];
            // Blocks p ≤ i of this row come first; their transposes are listed in row order.
            let lower_before = self.transposed_start[i];
            for d in 0..3 {
                for (m, k) in row.clone().enumerate() {
                    let p = pattern.cols[k] as usize;
                    if p > i {
                        break;
                    }
                    let kt = self.transposed[lower_before + m];
                    let top = if p == i { d + 1 } else { 3 };
                    for e in 0..top {
                        // (3i + d, 3p + e) from block (i, p); (3p + e, 3i + d) from (p, i).
                        let here = a.values[k][3 * d + e];
                        let there = a.values[kt][3 * e + d];
                        skew = skew.max((here - there).abs());
                        largest = largest.max(here.abs());
                        values.push(0.5 * (here + there));
                    }
                }
            }
        }
        let asymmetry = if largest > 0.0 { skew / largest } else { 0.0 };
        (values, asymmetry)
    }
}

/// x with A x = b to relative residual `tolerance`: GMRES on A preconditioned by the
/// factor `llt` of (an approximation of) its symmetric part, from x = (L Lᵀ)⁻¹ b, sequential.
fn refine(
    a: &BlockMatrix,
    llt: LltRef<'_, usize, f64>,
    b: &[f64],
    tolerance: f64,
    max_iterations: usize,
) -> Result<(Vec<f64>, usize), Declined> {
    let n = a.dim();
    let par = Par::Seq;
    let scratch = llt.symbolic().solve_in_place_scratch::<f64>(1, par);
    let precondition = |r: &[f64], z: &mut [f64]| {
        z.copy_from_slice(r);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(z, n, 1),
            par,
            MemStack::new(&mut MemBuffer::new(scratch)),
        );
    };
    let mut x = vec![0.0; n];
    precondition(b, &mut x);
    if !x.iter().all(|v| v.is_finite()) {
        return Err(Declined::NotPositiveDefinite);
    }
    let iterations = super::sparse::gmres(
        &mut |v, out| a.mul_vec(v, out),
        &precondition,
        b,
        &mut x,
        tolerance,
        REFINEMENT_RESTART.min(max_iterations),
        max_iterations,
        &mut Vec::new(),
    )
    .map_err(|_| Declined::RefinementFailed)?;
    Ok((x, iterations))
}

/// The upper triangle of the scalar pattern of a block pattern, by columns (column ptr, rows):
/// every point's three unknowns consecutive.
fn scalar_upper_pattern(pattern: &BlockPattern) -> (Vec<usize>, Vec<usize>) {
    let np = pattern.n_points();
    let mut col_ptr = Vec::with_capacity(3 * np + 1);
    let mut row_idx = Vec::new();
    col_ptr.push(0);
    for i in 0..np {
        let row = pattern.offsets[i]..pattern.offsets[i + 1];
        for d in 0..3 {
            for k in row.clone() {
                let p = pattern.cols[k] as usize;
                if p > i {
                    break;
                }
                let top = if p == i { d + 1 } else { 3 };
                row_idx.extend((0..top).map(|e| 3 * p + e));
            }
            col_ptr.push(row_idx.len());
        }
    }
    (col_ptr, row_idx)
}

/// The symbolic Cholesky factorisation of the scalar upper pattern with the points eliminated
/// in `point_order` (each point's three unknowns together).
fn symbolic_cholesky(
    upper: SymbolicSparseColMatRef<'_, usize>,
    point_order: &[usize],
    params: CholeskySymbolicParams,
) -> Result<SymbolicCholesky<usize>, Choice> {
    let n = 3 * point_order.len();
    let mut perm_fwd = Vec::with_capacity(n);
    for &p in point_order {
        perm_fwd.extend([3 * p, 3 * p + 1, 3 * p + 2]);
    }
    let mut perm_inv = vec![0usize; n];
    for (k, &p) in perm_fwd.iter().enumerate() {
        perm_inv[p] = k;
    }
    let perm = faer::perm::PermRef::new_checked(&perm_fwd, &perm_inv, n);
    factorize_symbolic_cholesky(upper, Side::Upper, SymmetricOrdering::Custom(perm), params)
        .map_err(|_| Choice::KrylovFactorTooLarge(usize::MAX))
}

/// The number of values in the exact Cholesky factor L of the scalar matrix with the points
/// eliminated in `point_order`, from the point graph alone: the elimination tree and column
/// counts of the permuted point pattern (faer's `prefactorize_symbolic_cholesky`, about nnz(L)
/// operations on a ninth of the scalar matrix's entries). Each point's three unknowns are
/// eliminated together and every block is dense, so the scalar pattern's fill is the point
/// pattern's with every entry a 3×3 block: a diagonal block holds 6 values of L, an
/// off-diagonal one 9.
fn block_fill(pattern: &BlockPattern, point_order: &[usize]) -> usize {
    let np = pattern.n_points();
    let mut position = vec![0usize; np];
    for (k, &p) in point_order.iter().enumerate() {
        position[p] = k;
    }
    // The upper part of P A Pᵀ by columns: column k holds the new indices ≤ k of its point's
    // neighbours in the pattern (symmetric where this is reached), itself included.
    let mut col_ptr = Vec::with_capacity(np + 1);
    let mut row_idx = Vec::with_capacity(pattern.cols.len() / 2 + np);
    col_ptr.push(0);
    for (k, &p) in point_order.iter().enumerate() {
        let start = row_idx.len();
        row_idx.extend(
            pattern.cols[pattern.offsets[p]..pattern.offsets[p + 1]]
                .iter()
                .map(|&q| position[q as usize])
                .filter(|&r| r <= k),
        );
        row_idx[start..].sort_unstable();
        col_ptr.push(row_idx.len());
    }
    let upper = SymbolicSparseColMatRef::new_checked(np, np, &col_ptr, None, &row_idx);
    let mut etree = vec![0isize; np];
    let mut counts = vec![0usize; np];
    let mut mem = MemBuffer::new(simplicial::prefactorize_symbolic_cholesky_scratch::<usize>(
        np,
        row_idx.len(),
    ));
    simplicial::prefactorize_symbolic_cholesky(
        &mut etree,
        &mut counts,
        upper,
        MemStack::new(&mut mem),
    );
    let blocks: usize = counts.iter().sum();
    9 * (blocks - np) + 6 * np
}

/// An approximate-minimum-degree ordering of the points (faer's AMD on the block pattern).
fn point_ordering(pattern: &BlockPattern) -> Option<Vec<usize>> {
    let np = pattern.n_points();
    let col_ptr: Vec<usize> = pattern.offsets.clone();
    let row_idx: Vec<usize> = pattern.cols.iter().map(|&c| c as usize).collect();
    let graph = SymbolicSparseColMatRef::new_checked(np, np, &col_ptr, None, &row_idx);
    let mut fwd = vec![0usize; np];
    let mut inv = vec![0usize; np];
    let mut mem = MemBuffer::new(amd::order_maybe_unsorted_scratch::<usize>(
        np,
        row_idx.len(),
    ));
    amd::order_maybe_unsorted(
        &mut fwd,
        &mut inv,
        graph,
        amd::Control::default(),
        MemStack::new(&mut mem),
    )
    .ok()?;
    Some(fwd)
}

/// The verbose report of a load step's linear solver: "; linear solver: sparse Cholesky
/// (faer), n = …, nnz(L) = …" or the preconditioned CG.
pub fn describe(work: &super::block_sgs::LinearWork) -> String {
    match work.factor {
        Some(f) => format!(
            "; linear solver: sparse Cholesky (faer), n = {}, nnz(L) = {} ({} ordering), {} \
             solves with {} factorisations {:.3} s (the others preconditioned by an earlier \
             factor), tangent asymmetry {:.1e} (the CG iterations are those of the GMRES \
             refinement)",
            f.n,
            f.factor_entries,
            f.ordering.name(),
            work.cholesky_solves,
            work.factorisations,
            work.factor_time.as_secs_f64(),
            f.asymmetry
        ),
        None if work.solves > 0 => match work.declined {
            Some(Declined::Chosen(Choice::KrylovFactorTooLarge(m))) => format!(
                "; linear solver: preconditioned CG (the sparse Cholesky factor would hold {m} \
                 values, over {MAX_FACTOR_ENTRIES})"
            ),
            Some(Declined::Chosen(Choice::KrylovFreeRigidModes)) => {
                "; linear solver: preconditioned CG (free rigid modes)".into()
            }
            Some(d) => format!("; linear solver: preconditioned CG (sparse Cholesky: {d:?})"),
            None => "; linear solver: preconditioned CG".into(),
        },
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4×3×2 lattice of points, each coupled to the points within one cell (27-point
    /// stencil), with anisotropic 3×3 blocks: diagonally dominant, so symmetric positive
    /// definite; `skew` is added to one entry of the blocks above the diagonal only.
    fn lattice(skew: f64) -> BlockMatrix {
        let (nx, ny, nz) = (4usize, 3usize, 2usize);
        let id = |x: usize, y: usize, z: usize| x + nx * (y + ny * z);
        let coords: Vec<(usize, usize, usize)> = (0..nz)
            .flat_map(|z| (0..ny).flat_map(move |y| (0..nx).map(move |x| (x, y, z))))
            .collect();
        let mut offsets = vec![0];
        let mut cols = Vec::new();
        for &(x, y, z) in &coords {
            let mut row = Vec::new();
            for (cx, cy, cz) in coords.iter().copied() {
                if cx.abs_diff(x) <= 1 && cy.abs_diff(y) <= 1 && cz.abs_diff(z) <= 1 {
                    row.push(id(cx, cy, cz) as u32);
                }
            }
            row.sort_unstable();
            cols.extend(row);
            offsets.push(cols.len());
        }
        let mut a = BlockMatrix::zeros(Arc::new(BlockPattern { offsets, cols }));
        let p = Arc::clone(&a.pattern);
        for i in 0..p.n_points() {
            for k in p.offsets[i]..p.offsets[i + 1] {
                let j = p.cols[k] as usize;
                let w = -0.3 - 0.01 * ((i + j) % 5) as f64;
                let s = if i < j { skew } else { 0.0 };
                a.values[k] = if i == j {
                    [40.0, 1.0, 0.5, 1.0, 30.0, 0.2, 0.5, 0.2, 20.0]
                } else {
                    [w, 0.1 * w + s, 0.0, 0.1 * w, 2.0 * w, 0.05, 0.0, 0.05, w]
                };
            }
        }
        a
    }

    /// The dense scalar matrix of `a`.
    fn dense(a: &BlockMatrix) -> Vec<Vec<f64>> {
        let n = a.dim();
        (0..n)
            .map(|r| (0..n).map(|c| a.get(r, c)).collect())
            .collect()
    }

    /// x = M⁻¹ b by Gaussian elimination with partial pivoting.
    fn dense_solve(mut m: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
        let n = b.len();
        for col in 0..n {
            let piv = (col..n)
                .max_by(|&x, &y| m[x][col].abs().total_cmp(&m[y][col].abs()))
                .expect("rows");
            m.swap(col, piv);
            b.swap(col, piv);
            for r in col + 1..n {
                let (top, bottom) = m.split_at_mut(r);
                let (pivot, row) = (&top[col], &mut bottom[0]);
                let f = row[col] / pivot[col];
                for (x, p) in row[col..].iter_mut().zip(&pivot[col..]) {
                    *x -= f * p;
                }
                b[r] -= f * b[col];
            }
        }
        let mut x = vec![0.0; n];
        for r in (0..n).rev() {
            let s: f64 = (r + 1..n).map(|c| m[r][c] * x[c]).sum();
            x[r] = (b[r] - s) / m[r][r];
        }
        x
    }

    const TOL: f64 = 1.0e-13;

    /// An n × n × n lattice of unit spacing coupled within one cell (27-point stencil), with
    /// the blocks of [`lattice`] (positive definite), and its points.
    fn cube(n: usize) -> (BlockMatrix, Vec<DVec3>) {
        let id = |x: usize, y: usize, z: usize| x + n * (y + n * z);
        let mut points = Vec::new();
        let (mut offsets, mut cols) = (vec![0], Vec::new());
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    points.push(DVec3::new(x as f64, y as f64, z as f64));
                    for cz in z.saturating_sub(1)..(z + 2).min(n) {
                        for cy in y.saturating_sub(1)..(y + 2).min(n) {
                            for cx in x.saturating_sub(1)..(x + 2).min(n) {
                                cols.push(id(cx, cy, cz) as u32);
                            }
                        }
                    }
                    offsets.push(cols.len());
                }
            }
        }
        let mut a = BlockMatrix::zeros(Arc::new(BlockPattern { offsets, cols }));
        let p = Arc::clone(&a.pattern);
        for i in 0..p.n_points() {
            for k in p.offsets[i]..p.offsets[i + 1] {
                let w = -0.3 - 0.01 * ((i + p.cols[k] as usize) % 5) as f64;
                a.values[k] = if p.cols[k] as usize == i {
                    [40.0, 1.0, 0.5, 1.0, 30.0, 0.2, 0.5, 0.2, 20.0]
                } else {
                    [w, 0.1 * w, 0.0, 0.1 * w, 2.0 * w, 0.05, 0.0, 0.05, w]
                };
            }
        }
        (a, points)
    }

    /// The fill counted on the point graph is the exact scalar factor's (a simplicial
    /// symbolic factorisation of the scalar pattern), for both orderings, and no more than
    /// what the supernodal factorisation stores.
    #[test]
    fn the_point_graph_gives_the_exact_scalar_fill() {
        use faer::sparse::linalg::SupernodalThreshold;
        let (a, points) = cube(7);
        let pattern = &*a.pattern;
        let (col_ptr, row_idx) = scalar_upper_pattern(pattern);
        let n = a.dim();
        let upper = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let amd = point_ordering(pattern).unwrap();
        let nd = crate::solver::nested_dissection::order(pattern, &points).unwrap();
        assert_ne!(amd, nd);
        for order in [amd, nd] {
            let simplicial = CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
                ..Default::default()
            };
            let exact = symbolic_cholesky(upper, &order, simplicial).unwrap();
            let stored = symbolic_cholesky(upper, &order, Default::default()).unwrap();
            assert_eq!(block_fill(pattern, &order), exact.len_val());
            assert!(exact.len_val() <= stored.len_val());
        }
    }

    #[test]
    fn a_thick_body_is_dissected_with_less_fill_than_minimum_degree_and_the_same_solution() {
        let (a, points) = cube(20);
        let b: Vec<f64> = (0..a.dim()).map(|k| ((k * 7) % 11) as f64 - 5.0).collect();
        let mut amd = DirectCache::new();
        let mut nd = DirectCache {
            points: Some(points),
            ..DirectCache::new()
        };
        let (x_amd, s_amd) = amd.solve(&a, &b, 1.0e-13, false).expect("direct");
        let (x_nd, s_nd) = nd.solve(&a, &b, 1.0e-13, false).expect("direct");
        let (f_amd, f_nd) = (s_amd.factor.unwrap(), s_nd.factor.unwrap());
        assert_eq!(f_amd.ordering, PointOrdering::MinimumDegree);
        assert_eq!(f_nd.ordering, PointOrdering::NestedDissection);
        assert!(
            (f_nd.factor_entries as f64) < 0.8 * f_amd.factor_entries as f64,
            "nested dissection {} against AMD {}",
            f_nd.factor_entries,
            f_amd.factor_entries
        );
        let scale = x_amd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (p, q) in x_amd.iter().zip(&x_nd) {
            assert!((p - q).abs() <= 1.0e-12 * scale, "{p} {q}");
        }
    }

    fn rhs(n: usize) -> Vec<f64> {
        (0..n).map(|k| ((k * 7) % 11) as f64 - 5.0).collect()
    }

    fn max_rel_diff(x: &[f64], y: &[f64]) -> f64 {
        let scale = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        x.iter()
            .zip(y)
            .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()))
            / scale
    }

    #[test]
    fn the_cholesky_solve_matches_a_dense_solve() {
        let a = lattice(0.0);
        let b = rhs(a.dim());
        let (x, stats) = DirectCache::new().solve(&a, &b, TOL, false).expect("SPD");
        let reference = dense_solve(dense(&a), b);
        let diff = max_rel_diff(&x, &reference);
        assert!(diff <= 1.0e-12, "relative difference {diff:e}");
        let f = stats.factor.expect("factored");
        assert_eq!(f.n, 72);
        assert_eq!(f.asymmetry, 0.0);
        // The factor holds at least the lower triangle of A (every point couples to its own
        // cell) and at most the dense lower triangle.
        let lower = (a.pattern.n_blocks() * 9 + 72) / 2;
        assert!(
            f.factor_entries >= lower && f.factor_entries <= 72 * 73,
            "{f:?}"
        );
    }

    #[test]
    fn an_unsymmetric_tangent_is_solved_exactly() {
        // Factored by its symmetric part, refined by GMRES on A itself.
        let a = lattice(0.02);
        let b = rhs(a.dim());
        let (x, stats) = DirectCache::new()
            .solve(&a, &b, TOL, false)
            .expect("SPD part");
        let diff = max_rel_diff(&x, &dense_solve(dense(&a), b));
        assert!(diff <= 1.0e-12, "relative difference {diff:e}");
        assert!(stats.iterations >= 1, "refined: {stats:?}");
        // max |A − Aᵀ| = 0.02 against max |A| = 40.
        let asym = stats.factor.expect("factored").asymmetry;
        assert!((asym - 0.02 / 40.0).abs() < 1.0e-12, "{asym}");
    }

    #[test]
    fn the_selection_rule() {
        assert_eq!(choose(true, 10), Choice::KrylovFreeRigidModes);
        assert_eq!(choose(false, 10), Choice::Direct);
        assert_eq!(choose(false, MAX_FACTOR_ENTRIES), Choice::Direct);
        assert_eq!(
            choose(false, MAX_FACTOR_ENTRIES + 1),
            Choice::KrylovFactorTooLarge(MAX_FACTOR_ENTRIES + 1)
        );
        let a = lattice(0.0);
        let b = rhs(a.dim());
        assert_eq!(
            DirectCache::new().solve(&a, &b, TOL, true).map(|_| ()),
            Err(Declined::Chosen(Choice::KrylovFreeRigidModes))
        );
    }

    #[test]
    fn an_indefinite_matrix_is_declined() {
        let mut a = lattice(0.0);
        a.scale(-1.0);
        let b = rhs(a.dim());
        assert_eq!(
            DirectCache::new().solve(&a, &b, TOL, false).map(|_| ()),
            Err(Declined::NotPositiveDefinite)
        );
    }

    #[test]
    fn the_symbolic_factorisation_is_kept_for_the_same_pattern() {
        let a = lattice(0.0);
        let b = rhs(a.dim());
        let mut cache = DirectCache::new();
        cache.solve(&a, &b, TOL, false).expect("SPD");
        let first = match &cache.symbolic {
            Some(Ok(s)) => s.row_idx.as_ptr(),
            _ => panic!("symbolic kept"),
        };
        // Same pattern in a new allocation (as a gathered matrix brings it): kept.
        let mut c = BlockMatrix::zeros(Arc::new((*a.pattern).clone()));
        c.values.clone_from(&a.values);
        let (x, _) = cache.solve(&c, &b, TOL, false).expect("SPD");
        match &cache.symbolic {
            Some(Ok(s)) => assert_eq!(s.row_idx.as_ptr(), first),
            _ => panic!("symbolic kept"),
        }
        let (y, _) = DirectCache::new().solve(&a, &b, TOL, false).expect("SPD");
        assert_eq!(x, y);
    }

    /// ‖A x − b‖ / ‖b‖.
    fn relative_residual(a: &BlockMatrix, x: &[f64], b: &[f64]) -> f64 {
        let mut ax = vec![0.0; b.len()];
        a.mul_vec(x, &mut ax);
        let r: f64 = ax.iter().zip(b).map(|(p, q)| (p - q).powi(2)).sum();
        (r / b.iter().map(|v| v * v).sum::<f64>()).sqrt()
    }

    /// `a` with its diagonal blocks scaled by `s`.
    fn scaled_diagonal(a: &BlockMatrix, s: f64) -> BlockMatrix {
        let mut m = a.clone();
        let p = Arc::clone(&m.pattern);
        for i in 0..p.n_points() {
            let k = p.find(i, i).expect("a diagonal block");
            m.values[k].iter_mut().for_each(|v| *v *= s);
        }
        m
    }

    #[test]
    fn a_later_tangent_is_solved_with_the_kept_factor_until_it_takes_too_many_iterations() {
        let (a, _) = cube(8);
        let b = rhs(a.dim());
        let mut cache = DirectCache::new();
        let (_, first) = cache.solve(&a, &b, TOL, false).expect("SPD");
        assert!(!first.factor.unwrap().reused);
        // A tangent 1 % from the factored one: the kept factor preconditions it.
        let near = scaled_diagonal(&a, 1.01);
        let (x, stats) = cache.solve(&near, &b, TOL, false).expect("SPD");
        let info = stats.factor.unwrap();
        assert!(info.reused && info.factor_time == Duration::ZERO);
        assert!(stats.iterations <= REFACTOR_AFTER, "{}", stats.iterations);
        assert!(relative_residual(&near, &x, &b) <= 10.0 * TOL);
        // A tangent far from it: solved to the tolerance either way; after a reuse that took
        // more than REFACTOR_AFTER iterations (or failed), the next solve factors anew.
        let far = scaled_diagonal(&a, 0.7);
        let (x, stats) = cache.solve(&far, &b, TOL, false).expect("SPD");
        assert!(relative_residual(&far, &x, &b) <= 10.0 * TOL);
        let info = stats.factor.unwrap();
        let (_, next) = cache.solve(&far, &b, TOL, false).expect("SPD");
        let next = next.factor.unwrap();
        if info.reused {
            assert!(stats.iterations > REFACTOR_AFTER, "{}", stats.iterations);
            assert!(!next.reused);
        } else {
            // The reuse failed and the far tangent was factored: the next solve reuses that.
            assert!(next.reused);
        }
        // A new pattern drops the kept factor with the symbolic factorisation.
        let (c, _) = cube(5);
        let (_, other) = cache.solve(&c, &rhs(c.dim()), TOL, false).expect("SPD");
        assert!(!other.factor.unwrap().reused);
    }

    #[test]
    fn the_bits_do_not_depend_on_the_thread_count() {
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool")
                .install(|| {
                    let a = lattice(0.01);
                    let b = rhs(a.dim());
                    DirectCache::new().solve(&a, &b, TOL, false).expect("SPD").0
                })
        };
        let one = run(1);
        for threads in [2, 3] {
            let other = run(threads);
            assert!(
                one.iter()
                    .zip(&other)
                    .all(|(p, q)| p.to_bits() == q.to_bits()),
                "{threads} threads"
            );
        }
    }
}
