//! The tangent K = ∂(f V)/∂y of the rate-form correspondence models (`Elastic Correspondence`,
//! `Elastic Plastic Correspondence`, `Isotropic Hardening Correspondence`, `Viscoplastic
//! Needleman Correspondence`) owner by owner, instead of the coloured finite differences of
//! `tangent` (6 × colours whole-model evaluations).
//!
//! Owner o's bond b = (o → j) carries g_b = ω_b A_o ξ_b + T^hg_b (`correspondence`), with
//! A_o = P(F_o, Ḟ_o) K_o⁻¹ and T^hg_b = −C_o (h·η)/(ζ|η|) η, h = y_o + F_o ξ − y_j. F_o is linear
//! in the family's positions: ∂F_o/∂y_{p,d} = e_d ⊗ w_p with w_p = ω_b V_p K_o⁻ᵀ ξ_b for the
//! neighbour p of bond b and w_o = −Σ_b w_b, and Ḟ_o is the same map of the velocities. The
//! solver probes v with ε/Δt together with y (as Peridigm's `Material::computeJacobian`, and the
//! coloured tangent, do), so along every direction of y the model sees F + δF and Ḟ + δF/Δt.
//! Hence
//!
//! ∂A_o/∂y_{p,d} = Σ_l w_{p,l} G_o[d,l],  G_o[d,l] = d/dh A_o(F + h e_d⊗e_l, Ḟ + h e_d⊗e_l/Δt),
//!
//! and G_o (nine 3×3 tensors) comes from central differences of the owner's own constitutive
//! update (`correspondence::evaluate_rate_form`, 18 point evaluations from its state N), so it
//! holds for every rate-form law, plastic ones included. The hourglass term is differentiated
//! in closed form: with n = η/|η|, ∂T/∂h = −(C/ζ) η⊗n and ∂T/∂η = −(C/ζ)(n⊗h + (h·n)(I − n⊗n)),
//! and dh = dy_o + dF ξ − dy_j, dη = dy_j − dy_o.
//!
//! Row r collects, in a fixed order (its own bonds, then the bonds acting on it in
//! `tangent::incoming_bonds` order), V_r Σ_b V_j ∂g_b/∂y_p of its own family and −V_r V_o ∂g_b/∂y_p
//! of every bond b = (o → r): one task per row, so the matrix does not depend on the thread
//! count. The cost is about |S|² × 30 flops per owner (|S| the family size), against
//! 6 × colours × |S| bond evaluations per point for the coloured tangent.
use std::sync::Arc;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::BondFamily;
use components::point::{Kinematics, PointData};
use components::thermal::Temperatures;
use components::time::SimTime;

use super::sparse::{BlockMatrix, BlockPattern};
use super::tangent::incoming_bonds;
use crate::influence::BondInfluence;
use crate::material::correspondence::{
    CorrespondenceLaw, CorrespondenceState, Tensor, evaluate_rate_form, gradient_sum, mul,
    params_of,
};
use crate::material::{BlockMaterials, MaterialModel};
use crate::par;

/// Step of the central differences of the constitutive update in F (dimensionless; Ḟ moves by
/// the same over Δt). A is smooth in F near the states a Newton step visits, so the truncation
/// error (h²) is far below the rounding error (10⁻¹⁶/h relative).
const STRESS_PROBE: f64 = 1.0e-6;

/// Whether every material of the world is a rate-form correspondence model whose bond forces
/// are the Piola and hourglass terms alone, so [`assemble`] gives the whole tangent.
pub fn available(world: &World) -> bool {
    let mats = world.resource::<BlockMaterials>();
    let Some(state) = world.get_resource::<CorrespondenceState>() else {
        return false;
    };
    let rate_form = mats.0.iter().all(|m| {
        matches!(m, MaterialModel::Correspondence(p) if matches!(
            p.law,
            CorrespondenceLaw::Elastic(_)
                | CorrespondenceLaw::ElasticPlastic(_)
                | CorrespondenceLaw::IsotropicHardening(_)
                | CorrespondenceLaw::ViscoplasticNeedleman(_)
        ))
    });
    // `Global Stiffness` adds a term of its own; two-ring, hypoelastic and partial-volume
    // owners carry other bond forces (the coloured tangent handles those).
    rate_form
        && state.active
        && state.global_stiffness.is_empty()
        && super::tangent::two_ring_owners(world).is_none()
        && !world
            .get_resource::<crate::material::hypoelastic::HypoelasticState>()
            .is_some_and(|s| s.active)
        && !world
            .get_resource::<crate::material::partial_volume::PartialVolumeForces>()
            .is_some_and(|s| s.active)
}

/// G_o of every point (see module docs): `g[o][3d + l]` is ∂A_o along e_d⊗e_l; zero for points
/// without a correspondence family or where F cannot be inverted.
fn stress_derivatives(world: &World, dt_probe: f64) -> Vec<[Tensor; 9]> {
    let points = world.resource::<PointData>();
    let bonds = world.resource::<BondFamily>();
    let omega = &world.resource::<BondInfluence>().0;
    let mats = world.resource::<BlockMaterials>();
    let kin = world.resource::<Kinematics>();
    let state = world.resource::<CorrespondenceState>();
    let dt = world.resource::<SimTime>().dt;
    let temperatures = world.get_resource::<Temperatures>();
    let x = &points.reference;
    let rate = if dt_probe > 0.0 && dt_probe.is_finite() {
        1.0 / dt_probe
    } else {
        0.0
    };
    let mut g = vec![[[0.0; 9]; 9]; points.len()];
    par::fill_per_point(&mut g, |o| {
        let mut out = [[0.0; 9]; 9];
        let Some(params) = params_of(mats, points.block[o]) else {
            return out;
        };
        if bonds.range(o).is_empty() {
            return out;
        }
        let point = &state.points[o];
        let k_inv = point.shape_tensor_inverse;
        let f = mul(
            &gradient_sum(bonds, omega, x, &kin.current, &points.volume, o),
            &k_inv,
        );
        let f_dot = mul(
            &gradient_sum(bonds, omega, x, &kin.velocity, &points.volume, o),
            &k_inv,
        );
        let delta_temperature = temperatures
            .and_then(|t| t.change.get(o).copied())
            .unwrap_or(0.0);
        let a_at = |q: usize, sign: f64| {
            let (mut fp, mut fdp) = (f, f_dot);
            fp[q] += sign * STRESS_PROBE;
            fdp[q] += sign * STRESS_PROBE * rate;
            let mut scratch = *point;
            evaluate_rate_form(params, &fp, &fdp, dt, x[o], delta_temperature, &mut scratch)
        };
        for (q, column) in out.iter_mut().enumerate() {
            if let (Some(plus), Some(minus)) = (a_at(q, 1.0), a_at(q, -1.0)) {
                for m in 0..9 {
                    column[m] = (plus[m] - minus[m]) / (2.0 * STRESS_PROBE);
                }
            }
        }
        out
    });
    g
}

/// a · v for a row-major 3×3 a.
#[inline]
fn apply(a: &Tensor, v: DVec3) -> DVec3 {
    crate::material::correspondence::mul_vec(a, v)
}

/// ∂T/∂h and ∂T/∂η of the hourglass term of a bond (module docs), row-major, or `None` where
/// the bond has no hourglass force (C = 0) or zero length.
fn hourglass_derivatives(
    c: f64,
    f: &Tensor,
    xi: DVec3,
    zeta: f64,
    y_o: DVec3,
    y_j: DVec3,
) -> Option<(Tensor, Tensor)> {
    let eta = y_j - y_o;
    let len = eta.length();
    if c == 0.0 || len == 0.0 {
        return None;
    }
    let n = eta / len;
    let h = y_o + apply(f, xi) - y_j;
    let s = -c / zeta;
    let hn = h.dot(n);
    let (e, nv, hv) = (eta.to_array(), n.to_array(), h.to_array());
    let mut dh = [0.0; 9];
    let mut de = [0.0; 9];
    for i in 0..3 {
        for k in 0..3 {
            let delta = if i == k { 1.0 } else { 0.0 };
            dh[3 * i + k] = s * e[i] * nv[k];
            de[3 * i + k] = s * (nv[i] * hv[k] + hn * (delta - nv[i] * nv[k]));
        }
    }
    Some((dh, de))
}

/// Adds s · blk to the row block of column point `p`, if it is in the row's pattern.
#[inline]
fn add_block(cols: &[u32], row: &mut [[f64; 9]], p: usize, blk: &Tensor, s: f64) {
    if let Ok(at) = cols.binary_search(&(p as u32)) {
        for (d, v) in row[at].iter_mut().zip(blk) {
            *d += s * v;
        }
    }
}

/// Adds s · Σ_l w_{p,l} N[d,l] (column d of each block) for every p of owner o's family:
/// `n[3d + l]` is the 3-vector the row receives per unit of w_{p,l} along e_d.
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
#[inline]
fn add_family(
    cols: &[u32],
    row: &mut [[f64; 9]],
    bonds: &BondFamily,
    w: &[DVec3],
    w_sum: DVec3,
    o: usize,
    n: &[DVec3; 9],
    s: f64,
) {
    let mut emit = |p: usize, wp: DVec3| {
        let Ok(at) = cols.binary_search(&(p as u32)) else {
            return;
        };
        let blk = &mut row[at];
        for d in 0..3 {
            let v = wp.x * n[3 * d] + wp.y * n[3 * d + 1] + wp.z * n[3 * d + 2];
            blk[d] += s * v.x;
            blk[3 + d] += s * v.y;
            blk[6 + d] += s * v.z;
        }
    };
    emit(o, -w_sum);
    for b in bonds.range(o) {
        emit(bonds.neighbors[b] as usize, w[b]);
    }
}

/// The tangent at the world's current (evaluated) state, for worlds where [`available`] holds;
/// `dt` scales the velocity probes as in `tangent::assemble_finite_difference`.
pub fn assemble(world: &World, pattern: &Arc<BlockPattern>, dt: f64) -> BlockMatrix {
    let g = stress_derivatives(world, dt);
    let points = world.resource::<PointData>();
    let bonds = world.resource::<BondFamily>();
    let omega = &world.resource::<BondInfluence>().0;
    let state = world.resource::<CorrespondenceState>();
    let y = &world.resource::<Kinematics>().current;
    let x = &points.reference;
    let volume = &points.volume;
    // w_b = ω_b V_j K_o⁻ᵀ ξ_b of every bond, and Σ_b w_b of every owner.
    let mut w = vec![DVec3::ZERO; bonds.n_bonds()];
    par::for_each_family_mut(&bonds.offsets, &mut w, |o, w_o| {
        let k = &state.points[o].shape_tensor_inverse;
        for (i, wb) in w_o.iter_mut().enumerate() {
            let b = bonds.offsets[o] + i;
            let j = bonds.neighbors[b] as usize;
            let xi = x[j] - x[o];
            let s = omega[b] * volume[j];
            *wb = s * DVec3::new(
                xi.x * k[0] + xi.y * k[3] + xi.z * k[6],
                xi.x * k[1] + xi.y * k[4] + xi.z * k[7],
                xi.x * k[2] + xi.y * k[5] + xi.z * k[8],
            );
        }
    });
    let mut w_sum = vec![DVec3::ZERO; points.len()];
    par::fill_per_point(&mut w_sum, |o| {
        w[bonds.range(o)].iter().fold(DVec3::ZERO, |a, v| a + *v)
    });
    let mats = world.resource::<BlockMaterials>();
    let is_owner =
        |o: usize| params_of(mats, points.block[o]).is_some() && !bonds.range(o).is_empty();
    let col = |t: &Tensor, d: usize| DVec3::new(t[d], t[3 + d], t[6 + d]);
    let mut k = BlockMatrix::zeros(Arc::clone(pattern));
    let pat = &**pattern;
    par::for_each_family_mut(&pat.offsets, &mut k.values, |r, row| {
        let cols = &pat.cols[pat.offsets[r]..pat.offsets[r + 1]];
        let vr = volume[r];
        // Own bonds: Σ_b V_j ∂g_b/∂y_p.
        if is_owner(r) {
            let (f, c) = (&state.deformation_gradient[r], state.hourglass_constant[r]);
            let mut s_sum = DVec3::ZERO;
            let mut n = [DVec3::ZERO; 9];
            for b in bonds.range(r) {
                let j = bonds.neighbors[b] as usize;
                let xi = x[j] - x[r];
                s_sum += (omega[b] * volume[j]) * xi;
                if let Some((dh, de)) = hourglass_derivatives(c, f, xi, bonds.length[b], y[r], y[j])
                {
                    let vj = volume[j];
                    for d in 0..3 {
                        for (l, xl) in xi.to_array().into_iter().enumerate() {
                            n[3 * d + l] += (vj * xl) * col(&dh, d);
                        }
                    }
                    let mut direct = dh;
                    for (a, e) in direct.iter_mut().zip(&de) {
                        *a -= e;
                    }
                    add_block(cols, row, r, &direct, vr * vj);
                    add_block(cols, row, j, &direct, -vr * vj);
                }
            }
            for (q, nq) in n.iter_mut().enumerate() {
                *nq += apply(&g[r][q], s_sum);
            }
            add_family(cols, row, bonds, &w, w_sum[r], r, &n, vr);
        }
        // Bonds b = (o → r) of other owners: −V_o ∂g_b/∂y_p.
        for (b, o) in incoming_bonds(bonds, r) {
            if !is_owner(o) {
                continue;
            }
            let xi = x[r] - x[o];
            let mut n = [DVec3::ZERO; 9];
            for (q, nq) in n.iter_mut().enumerate() {
                *nq = omega[b] * apply(&g[o][q], xi);
            }
            let s = -vr * volume[o];
            let (f, c) = (&state.deformation_gradient[o], state.hourglass_constant[o]);
            if let Some((dh, de)) = hourglass_derivatives(c, f, xi, bonds.length[b], y[o], y[r]) {
                for d in 0..3 {
                    for (l, xl) in xi.to_array().into_iter().enumerate() {
                        n[3 * d + l] += xl * col(&dh, d);
                    }
                }
                let mut direct = dh;
                for (a, e) in direct.iter_mut().zip(&de) {
                    *a -= e;
                }
                add_block(cols, row, o, &direct, s);
                add_block(cols, row, r, &direct, -s);
            }
            add_family(cols, row, bonds, &w, w_sum[o], o, &n, s);
        }
    });
    k
}
