//! The tangent of a `Multiphysics: 1` QuasiStatic solve: J = ∂R/∂(y, p) over four unknowns
//! per point (4i + c: the displacement components c = 0, 1, 2, then the fluid pressure c = 3),
//! R_i = ((f_i + b_i) V_i, F_i V_i) with F the `Flux_Density`
//! (`crate::material::multiphysics_elastic`).
//!
//! Peridigm differentiates the same residual by automatic differentiation, one point's
//! neighbourhood at a time (`Peridigm_MultiphysicsElasticMaterial.cpp`,
//! `computeAutomaticDifferentiationJacobian`, rows scaled by the row point's volume); this
//! module writes the derivatives out. For a bond b = (o → j) with η = y_j − y_o, n = η/|η|,
//! P = (I − n⊗n)/|η|, the force vector g_b = t_b n and the flow q_b:
//!
//! * ∂g/∂y_k = n ⊗ (a ∇_k θ_o) + [k = j](dev n⊗n + t P), ∂g/∂y_o = n ⊗ (a ∇_o θ_o) − dev n⊗n − t P,
//!   a = (1−d) ω (3K/m − α/3) ζ, dev = (1−d)² ω α, ∇_k θ_o = (3/m)(1−d_ok) ω_ok ζ_ok V_k n_ok;
//! * ∂g/∂p_o = −(1−d) 3ω ζ/m · n;
//! * ∂q/∂p_j = −∂q/∂p_o = c κ/|η|⁴, ∂q/∂y_j = −∂q/∂y_o = c (p_j − p_o)[2(1−s) K̄ η/|η|⁴ − 4κ η/|η|⁶]
//!   (c the flow factor, s the damage weight of κ_max).
//!
//! Row r gathers +V_r V_j × the derivatives of its own bonds and −V_r V_o × those of the bonds
//! (o → r) that act on it, in a fixed order, so the matrix does not depend on the thread count.
use std::sync::Arc;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondFamily};
use components::point::{Kinematics, PointData};
use components::thermal::Temperatures;

use super::sparse::{BlockPattern, LinearSolveError, LuFactors};
use super::tangent::incoming_bonds;
use crate::influence::BondInfluence;
use crate::material::BlockMaterials;
use crate::material::elastic::LpsState;
use crate::material::multiphysics_elastic::{
    FluidPressure, MultiphysicsElasticParams, bond_permeability, params_of,
};
use crate::par;

/// A 4×4 block: rows (g_x, g_y, g_z, q), columns (y_x, y_y, y_z, p) of one column point.
pub type Block4 = [[f64; 4]; 4];

/// J in 4×4 blocks on the pattern of the mechanical tangent (`tangent::pattern_of`: every
/// derivative of a bond of owner o is on a point of o's family).
#[derive(Debug, Clone)]
pub struct Matrix4 {
    /// Row point → column points.
    pub pattern: Arc<BlockPattern>,
    /// One block per pattern entry.
    pub values: Vec<Block4>,
}

/// What one bond's derivatives need of the evaluated state.
struct State<'a> {
    points: &'a PointData,
    bonds: &'a BondFamily,
    y: &'a [DVec3],
    pressure: &'a [f64],
    damage: &'a [f64],
    omega: &'a [f64],
    lps: &'a LpsState,
    delta_t: &'a [f64],
    mats: &'a BlockMaterials,
}

impl State<'_> {
    /// The derivatives of bond b = (o → j) (see module docs), passed to `emit(point, block)`.
    fn bond(&self, b: usize, o: usize, emit: &mut dyn FnMut(usize, &Block4)) {
        let Some(p) = params_of(self.mats, self.points.block[o]) else {
            return;
        };
        let bonds = self.bonds;
        let j = bonds.neighbors[b] as usize;
        let eta = self.y[j] - self.y[o];
        let len = eta.length();
        if len == 0.0 {
            return;
        }
        let n = eta / len;
        let (zeta, d, w) = (bonds.length[b], self.damage[b], self.omega[b]);
        let mut at_o: Block4 = [[0.0; 4]; 4];
        let mut at_j: Block4 = [[0.0; 4]; 4];
        let m = self.lps.weighted_volume[o];
        if m != 0.0 {
            self.force_rows(p, b, o, (n, len), (zeta, d, w), &mut at_o, &mut at_j, emit);
        }
        // The flow q_b (row 3).
        let factor = p.flow_factor(self.delta_t, o, self.points.horizon[o]);
        let kappa = bond_permeability(p, eta, d);
        let dp = self.pressure[j] - self.pressure[o];
        let l4 = len.powi(4);
        let g = factor * kappa / l4;
        let dkappa = 2.0 * (1.0 - p.damage_weight(d)) * p.nonlocal_permeability();
        let h = factor * dp * (dkappa / l4 - 4.0 * kappa / (l4 * len * len)) * eta;
        for c in 0..3 {
            at_j[3][c] += h[c];
            at_o[3][c] -= h[c];
        }
        at_j[3][3] += g;
        at_o[3][3] -= g;
        emit(j, &at_j);
        emit(o, &at_o);
    }

    /// Rows 0–2 (the force vector g_b): the family columns are emitted here, the columns of o
    /// and j are added to `at_o` and `at_j`.
    #[expect(
        clippy::too_many_arguments,
        reason = "the bond's geometry is passed in pieces"
    )]
    fn force_rows(
        &self,
        p: &MultiphysicsElasticParams,
        b: usize,
        o: usize,
        (n, len): (DVec3, f64),
        (zeta, d, w): (f64, f64, f64),
        at_o: &mut Block4,
        at_j: &mut Block4,
        emit: &mut dyn FnMut(usize, &Block4),
    ) {
        let bonds = self.bonds;
        let j = bonds.neighbors[b] as usize;
        let m = self.lps.weighted_volume[o];
        let (k, g) = (p.elastic.bulk_modulus, p.elastic.shear_modulus);
        let alpha = 15.0 * g / m;
        let c_iso = 3.0 * k / m - alpha / 3.0;
        let theta = self.lps.dilatation[o];
        let thermal = p.thermal_strain(self.delta_t, o);
        let e = crate::material::elastic::extension(self.y[j] - self.y[o], zeta, thermal);
        let c1 = w * theta * c_iso - 3.0 * w / m * self.pressure[o];
        let t = (1.0 - d) * (c1 * zeta + (1.0 - d) * w * alpha * e);
        let a = (1.0 - d) * w * c_iso * zeta;
        let dev = (1.0 - d) * (1.0 - d) * w * alpha;
        // ∇_k θ_o for every k of o's family; its negative sum is ∇_o θ_o.
        let mut grad_o = DVec3::ZERO;
        for bk in bonds.range(o) {
            let kp = bonds.neighbors[bk] as usize;
            let ek = self.y[kp] - self.y[o];
            let lk = ek.length();
            if lk == 0.0 {
                continue;
            }
            let grad = 3.0 / m
                * (1.0 - self.damage[bk])
                * self.omega[bk]
                * bonds.length[bk]
                * self.points.volume[kp]
                * (ek / lk);
            grad_o -= grad;
            if kp == j {
                add_outer(at_j, n, a * grad);
            } else if kp != o {
                let mut blk: Block4 = [[0.0; 4]; 4];
                add_outer(&mut blk, n, a * grad);
                emit(kp, &blk);
            }
        }
        add_outer(at_o, n, a * grad_o);
        for r in 0..3 {
            for c in 0..3 {
                let proj = (if r == c { 1.0 } else { 0.0 } - n[r] * n[c]) / len;
                let v = dev * n[r] * n[c] + t * proj;
                at_j[r][c] += v;
                at_o[r][c] -= v;
            }
            at_o[r][3] += -(1.0 - d) * 3.0 * w * zeta / m * n[r];
        }
    }
}

/// blk[r][c] += n_r v_c over the displacement columns.
fn add_outer(blk: &mut Block4, n: DVec3, v: DVec3) {
    for r in 0..3 {
        for c in 0..3 {
            blk[r][c] += n[r] * v[c];
        }
    }
}

/// J at the world's evaluated state (the last model evaluation's dilatation and pressure Y).
pub fn assemble(world: &World, pattern: &Arc<BlockPattern>) -> Matrix4 {
    let points = world.resource::<PointData>();
    let bonds = world.resource::<BondFamily>();
    let fluid = world.resource::<FluidPressure>();
    let state = State {
        points,
        bonds,
        y: &world.resource::<Kinematics>().current,
        pressure: &fluid.y,
        damage: &world.resource::<BondDamage>().np1,
        omega: &world.resource::<BondInfluence>().0,
        lps: world.resource::<LpsState>(),
        delta_t: &world.resource::<Temperatures>().change,
        mats: world.resource::<BlockMaterials>(),
    };
    let pat = &**pattern;
    let mut values = vec![[[0.0; 4]; 4]; pat.cols.len()];
    par::for_each_family_mut(&pat.offsets, &mut values, |r, row| {
        let cols = &pat.cols[pat.offsets[r]..pat.offsets[r + 1]];
        let vr = points.volume[r];
        let mut add = |p: usize, blk: &Block4, s: f64| {
            if let Ok(at) = cols.binary_search(&(p as u32)) {
                for (dst, src) in row[at].iter_mut().zip(blk) {
                    for (d, v) in dst.iter_mut().zip(src) {
                        *d += s * v;
                    }
                }
            }
        };
        for b in bonds.range(r) {
            let s = vr * points.volume[bonds.neighbors[b] as usize];
            state.bond(b, r, &mut |p, blk| add(p, blk, s));
        }
        for (b, o) in incoming_bonds(bonds, r) {
            let s = -vr * points.volume[o];
            state.bond(b, o, &mut |p, blk| add(p, blk, s));
        }
    });
    Matrix4 {
        pattern: Arc::clone(pattern),
        values,
    }
}

impl Matrix4 {
    /// Scalar entry (row, column) of J.
    pub fn get(&self, row: usize, col: usize) -> f64 {
        let (i, p) = (row / 4, col / 4);
        let range = self.pattern.offsets[i]..self.pattern.offsets[i + 1];
        match self.pattern.cols[range.clone()].binary_search(&(p as u32)) {
            Ok(at) => self.values[range.start + at][row % 4][col % 4],
            Err(_) => 0.0,
        }
    }

    /// The diagonal of J.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..4 * self.pattern.n_points())
            .map(|k| self.get(k, k))
            .collect()
    }

    /// Solves (−J) x = rhs with the rows and columns of the `prescribed` unknowns replaced by
    /// the identity (their right-hand side is zero, so x is 0 there, as Peridigm's
    /// `applyKinematicBC_InsertZerosAndSetDiagonal` gives); `shift` is added to the diagonal of
    /// −J first (the damped Newton's, zero otherwise). See [`Self::factor_negated`].
    ///
    /// # Errors
    /// A singular matrix or a non-finite solution.
    pub fn solve_negated(
        &self,
        prescribed: &[bool],
        shift: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, LinearSolveError> {
        self.factor_negated(prescribed, shift)?.solve(rhs)
    }

    /// The sparse LU of −J + diag(`shift`) with the `prescribed` rows and columns the
    /// identity, for repeated solves. Each row is scaled by its largest entry first (the force
    /// rows are ~K, the flux rows ~k/μ: many decades apart), which leaves the solutions
    /// unchanged.
    ///
    /// # Errors
    /// A zero pivot.
    pub fn factor_negated(
        &self,
        prescribed: &[bool],
        shift: &[f64],
    ) -> Result<NegatedFactors, LinearSolveError> {
        let pat = &*self.pattern;
        let n = 4 * pat.n_points();
        // Scaled rows, as (column, value) lists per row.
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        let mut scale = vec![1.0; n];
        for i in 0..pat.n_points() {
            for r in 0..4 {
                let row = 4 * i + r;
                if prescribed[row] {
                    rows[row].push((row, 1.0));
                    continue;
                }
                let list = &mut rows[row];
                for k in pat.offsets[i]..pat.offsets[i + 1] {
                    let p = pat.cols[k] as usize;
                    for c in 0..4 {
                        let col = 4 * p + c;
                        if prescribed[col] {
                            continue;
                        }
                        let mut v = -self.values[k][r][c];
                        if col == row {
                            v += shift[row];
                        }
                        if v != 0.0 {
                            list.push((col, v));
                        }
                    }
                }
                let max = list.iter().fold(0.0_f64, |m, &(_, v)| m.max(v.abs()));
                if max > 0.0 {
                    scale[row] = 1.0 / max;
                    for e in list.iter_mut() {
                        e.1 *= scale[row];
                    }
                }
            }
        }
        // Compressed columns from the row lists (rows ascending within a column).
        let mut count = vec![0usize; n];
        for list in &rows {
            for &(c, _) in list {
                count[c] += 1;
            }
        }
        let mut colp = vec![0isize; n + 1];
        for c in 0..n {
            colp[c + 1] = colp[c] + count[c] as isize;
        }
        let nnz = colp[n] as usize;
        let mut next: Vec<usize> = colp[..n].iter().map(|&v| v as usize).collect();
        let (mut ri, mut x) = (vec![0usize; nnz], vec![0.0; nnz]);
        for (row, list) in rows.iter().enumerate() {
            for &(c, v) in list {
                ri[next[c]] = row;
                x[next[c]] = v;
                next[c] += 1;
            }
        }
        let csc = rsparse::data::Sprs {
            nzmax: nnz,
            m: n,
            n,
            p: colp,
            i: ri,
            x,
        };
        Ok(NegatedFactors {
            lu: LuFactors::of_csc(&csc)?,
            scale,
            prescribed: prescribed.to_vec(),
        })
    }

    /// out = J v (or Jᵀ v) with the `prescribed` rows and columns of J the identity.
    pub fn multiply(&self, prescribed: &[bool], v: &[f64], out: &mut [f64], transposed: bool) {
        let pat = &*self.pattern;
        out.fill(0.0);
        for i in 0..pat.n_points() {
            for k in pat.offsets[i]..pat.offsets[i + 1] {
                let p = pat.cols[k] as usize;
                for r in 0..4 {
                    for c in 0..4 {
                        let (row, col) = (4 * i + r, 4 * p + c);
                        if prescribed[row] || prescribed[col] {
                            continue;
                        }
                        let a = self.values[k][r][c];
                        if transposed {
                            out[col] += a * v[row];
                        } else {
                            out[row] += a * v[col];
                        }
                    }
                }
            }
        }
        for (k, &fixed) in prescribed.iter().enumerate() {
            if fixed {
                out[k] = v[k];
            }
        }
    }

    /// The inverse of every point's 4×4 diagonal block (its u and U rows and columns), with
    /// the `prescribed` rows and columns the identity; the identity where a block is singular.
    pub fn diagonal_block_inverses(&self, prescribed: &[bool]) -> Vec<Block4> {
        let pat = &*self.pattern;
        (0..pat.n_points())
            .map(|i| {
                let mut block = [[0.0; 4]; 4];
                if let Some(k) = pat.find(i, i) {
                    block = self.values[k];
                }
                for r in 0..4 {
                    for c in 0..4 {
                        if prescribed[4 * i + r] || prescribed[4 * i + c] {
                            block[r][c] = if r == c { 1.0 } else { 0.0 };
                        }
                    }
                }
                invert4(&block).unwrap_or(glam::DMat4::IDENTITY.to_cols_array_2d())
            })
            .collect()
    }
}

/// The inverse of a 4×4 block (glam's `DMat4`), `None` if it is singular or not finite.
pub fn invert4(m: &Block4) -> Option<Block4> {
    // Rows read as columns give Mᵀ, whose inverse's columns are M⁻¹'s rows.
    let transposed = glam::DMat4::from_cols_array_2d(m);
    let det = transposed.determinant();
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = transposed.inverse().to_cols_array_2d();
    inv.iter().flatten().all(|v| v.is_finite()).then_some(inv)
}

/// [`Matrix4::factor_negated`]'s factorisation.
pub struct NegatedFactors {
    lu: LuFactors,
    scale: Vec<f64>,
    prescribed: Vec<bool>,
}

impl NegatedFactors {
    /// x with (−J + diag(shift)) x = rhs, 0 on the prescribed unknowns.
    ///
    /// # Errors
    /// A non-finite solution (a zero pivot the factorisation passed).
    pub fn solve(&self, rhs: &[f64]) -> Result<Vec<f64>, LinearSolveError> {
        let b: Vec<f64> = (0..rhs.len())
            .map(|k| {
                if self.prescribed[k] {
                    0.0
                } else {
                    rhs[k] * self.scale[k]
                }
            })
            .collect();
        let mut sol = vec![0.0; rhs.len()];
        self.lu.solve(&b, &mut sol);
        if sol.iter().all(|v| v.is_finite()) {
            Ok(sol)
        } else {
            Err(LinearSolveError::Singular("a zero pivot".into()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row-major block with force rows ~10² and a flux row ~10⁻³ (a point's scales) times its
    /// inverse is the identity to 1e-12; a singular block has none.
    #[test]
    fn invert4_inverts_a_row_major_block_and_refuses_a_singular_one() {
        let m: Block4 = [
            [200.0, 10.0, 0.0, 1.5],
            [10.0, 150.0, 5.0, 0.0],
            [0.0, 5.0, 180.0, -1.5],
            [0.0, 0.0, 0.0, 2.0e-3],
        ];
        let inv = invert4(&m).expect("regular");
        for r in 0..4 {
            for c in 0..4 {
                let v: f64 = (0..4).map(|k| m[r][k] * inv[k][c]).sum();
                let expected = if r == c { 1.0 } else { 0.0 };
                assert!((v - expected).abs() <= 1e-12, "({r},{c}): {v}");
            }
        }
        let mut singular = m;
        singular[3] = singular[0];
        assert!(invert4(&singular).is_none());
    }
}
