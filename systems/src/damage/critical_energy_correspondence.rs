//! `Critical Energy Correspondence`: the DLR fork's energy-release damage for correspondence
//! materials (PeriHub/Peridigm `src/damage/Peridigm_EnergyReleaseDamageCorrepondenceModel.cpp`,
//! the version its `Peridigm_DamageModelFactory.cpp` builds; Foster, Silling & Chen 2011,
//! doi:10.1615/IntJMultCompEng.v9.i6.40; the hourglass term of Wan et al. 2019,
//! doi:10.1007/s10409-019-00873-y).
//!
//! For bond i → j with reference bond ξ = X_j − X_i, current bond Y = y_j − y_i and η = Y − ξ:
//!
//! 1. the force states of both ends, from the correspondence tensors A = P K⁻¹ of the
//!    current positions (the fork's `updateCauchyStress` evaluates the correspondence stress
//!    before the damage, `Peridigm.cpp`): T = ω_i (A_i ξ' + s T_S), T_N = ω_j (A_j ξ' + s T_S),
//!    with T_S = H_i (Y − F_i ξ') the Wan et al. term of point i for both ends (H_i the
//!    fork's `Hourglass_Stiffness`, nonzero only for `Linear Elastic Correspondence` with
//!    `Global Stiffness`), s the model's `Hourglass Coefficient` (0 with `Plastic`), and ξ' = ξ
//!    with its z component set to 0 in a plane model;
//! 2. both projected on η: T_P = (η·T/|η|²) η, T_PN likewise;
//! 3. the bond energy W_{n+1} = W_n + ¼ (1 − d) Σ_c (|T_P,c Δη_c| + |T_PN,c Δη_c|), where
//!    W_n = 0 and Δη = η, or with `Plastic` W_n the energy of the last step and Δη = Y − Y_N
//!    (the bond's change since the last step); W = 0 when η = 0;
//! 4. the ratio r = W / (G q), q = 4/(π δ̄⁴) in 3-D and 3/(δ̄³ h) in a plane, δ̄ = (δ_i + δ_j)/2;
//! 5. when G > 0 and r > 1 the bond damage grows by `Degradation Factor` (capped at 1), and the
//!    point's count of bonds whose damage grew, `Bond_Damage_Diff`, goes up by one: a broken
//!    bond whose `Plastic` energy stays above G q counts again in every step, as in the fork.
//!
//! With `Only Tension` a bond that is shorter than in the reference is skipped. When a point's
//! count passes `Stable Bond Difference`, the fork stops evaluating the block for this step
//! (the rest of that point's bonds and every later point keep their damage, energy and count).
//! With `Detached Nodes Check` the fork then repeats a search until nothing changes: a point
//! whose shape tensor Σ (1 − d) ω V_j ξ⊗ξ has determinant exactly 0 (2×2 in a plane) is
//! detached and all its bonds break, and so do the bonds of any point to a detached point.
//! Point `Damage` is volume-weighted (`calculateDamageIndex`).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondDamageDiff, BondFamily, NO_REVERSE};
use components::point::{Kinematics, PointData};
use components::thermal::Temperatures;
use components::time::SimTime;

use super::{BlockDamageModels, DamageModel};
use crate::influence::BondInfluence;
use crate::material::BlockMaterials;
use crate::material::correspondence::{
    CorrespondenceLaw, CorrespondenceParams, CorrespondenceState, Family, IDENTITY, Tensor, ZERO,
    evaluate_point, mul_vec, params_of,
};
use crate::material::linear_elastic_correspondence::Stabilization;
use crate::material::state::{MaterialState, Relation};
use crate::par;

/// The fork's per-bond energy (`Bond_Energy`, a two-step bond field).
pub const BOND_ENERGY: &str = "Bond_Energy";
/// The fork's `Detached_Nodes`: 1 where the search cut a point loose, else 0.
pub const DETACHED_NODES: &str = "Detached_Nodes";
/// The coordinates of the last step, which `Plastic` integrates the bond energy from (the
/// fork's `Coordinates` at STEP_N).
const COORDINATES_N: [&str; 3] = [
    "Critical_Energy_Coordinates_X",
    "Critical_Energy_Coordinates_Y",
    "Critical_Energy_Coordinates_Z",
];

/// `Stable Bond Difference` when the deck gives none: the fork's 1e10, never reached.
pub const NO_STABLE_BOND_DIFFERENCE: f64 = 1.0e10;

/// Parameters of one `Critical Energy Correspondence` model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalEnergyCorrespondenceParams {
    /// `Critical Energy` G (no bond breaks unless it is positive).
    pub critical_energy: f64,
    /// `Hourglass Coefficient` s of the Wan et al. term (the fork requires it).
    pub hourglass_coefficient: f64,
    /// `Degradation Factor`: the damage a bond gains each time its energy passes G q (1).
    pub degradation_factor: f64,
    /// `Plastic`: accumulate the energy over the steps (the fork's `m_incremental`).
    pub plastic: bool,
    /// `Detached Nodes Check`.
    pub detached_nodes_check: bool,
    /// `Plane Stress` or `Plane Strain`.
    pub plane: bool,
    /// `Thickness` h of a plane model.
    pub thickness: f64,
    /// `Only Tension`.
    pub only_tension: bool,
    /// `Stable Bond Difference` (see [`NO_STABLE_BOND_DIFFERENCE`]).
    pub stable_bond_difference: f64,
}

/// What the energy of one bond reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondState {
    /// Reference bond ξ.
    pub xi: DVec3,
    /// Current bond Y.
    pub y: DVec3,
    /// Δη: η, or with `Plastic` Y − Y_N.
    pub increment: DVec3,
    /// A_i and A_j (= P K⁻¹ of the two ends; zero off the correspondence models).
    pub a: [Tensor; 2],
    /// F_i.
    pub f: Tensor,
    /// H_i.
    pub h: Tensor,
    /// ω(ζ, δ_i) and ω(ζ, δ_j).
    pub omega: [f64; 2],
    /// Bond damage before this evaluation.
    pub damage: f64,
    /// W_n (0 without `Plastic`).
    pub energy_n: f64,
}

/// The bond energy W_{n+1} (steps 1–3 of the module documentation), term by term as the fork
/// adds them.
pub fn bond_energy(p: &CriticalEnergyCorrespondenceParams, b: &BondState) -> f64 {
    let eta = b.y - b.xi;
    let norm = eta.x * eta.x + eta.y * eta.y + eta.z * eta.z;
    // "this is to avoid numerical issues": an unstretched, unrotated bond stores nothing.
    if norm.is_nan() || norm <= 0.0 {
        return 0.0;
    }
    let xi = if p.plane {
        DVec3::new(b.xi.x, b.xi.y, 0.0)
    } else {
        b.xi
    };
    let ts = mul_vec(&b.h, b.y - mul_vec(&b.f, xi));
    let s = if p.plastic {
        0.0
    } else {
        p.hourglass_coefficient
    };
    let t = b.omega[0] * (mul_vec(&b.a[0], xi) + s * ts);
    let t_n = b.omega[1] * (mul_vec(&b.a[1], xi) + s * ts);
    let tp = ((eta.x * t.x + eta.y * t.y + eta.z * t.z) / norm) * eta;
    let tpn = ((eta.x * t_n.x + eta.y * t_n.y + eta.z * t_n.z) / norm) * eta;
    let inc = b.increment;
    b.energy_n
        + 0.25
            * (1.0 - b.damage)
            * ((tp.x * inc.x).abs()
                + (tpn.x * inc.x).abs()
                + (tp.y * inc.y).abs()
                + (tpn.y * inc.y).abs()
                + (tp.z * inc.z).abs()
                + (tpn.z * inc.z).abs())
}

/// r = W / (G q) for the horizons of the two ends (step 4).
pub fn critical_ratio(
    p: &CriticalEnergyCorrespondenceParams,
    energy: f64,
    delta_i: f64,
    delta_j: f64,
) -> f64 {
    let avg = 0.5 * (delta_i + delta_j);
    let q = if p.plane {
        3.0 / (avg * avg * avg * p.thickness)
    } else {
        4.0 / (std::f64::consts::PI * avg * avg * avg * avg)
    };
    energy / (p.critical_energy * q)
}

/// The bond's new damage when it grows (step 5), else `None`.
pub fn grown_damage(
    p: &CriticalEnergyCorrespondenceParams,
    damage: f64,
    ratio: f64,
) -> Option<f64> {
    let trial = if p.critical_energy > 0.0 && ratio > 1.0 {
        damage + p.degradation_factor
    } else {
        0.0
    };
    (trial > damage).then(|| trial.min(1.0))
}

/// The fork's determinant test of `MATRICES::Invert3by3Matrix` / `Invert2by2Matrix`: whether
/// the shape tensor `k` is singular (determinant exactly 0).
pub fn is_singular(k: &Tensor, plane: bool) -> bool {
    let det = if plane {
        k[0] * k[4] - k[1] * k[3]
    } else {
        let minor0 = k[4] * k[8] - k[5] * k[7];
        let minor1 = k[3] * k[8] - k[5] * k[6];
        let minor2 = k[3] * k[7] - k[4] * k[6];
        k[0] * minor0 - k[1] * minor1 + k[2] * minor2
    };
    det == 0.0
}

/// The fork's `checkDetachedNodes`, repeated until nothing changes, over the points `sweep`
/// (ascending) of the block that `in_block` tells (the whole block; a rank of a distributed
/// run sweeps its owned points, its ghosts of the block counting as neighbours): breaks bonds
/// in `d` and sets `detached` (1.0) in place. Only points of the same block count as detached
/// neighbours (the fork's block data manager holds its own flags).
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
pub fn detach_points_in(
    sweep: &[usize],
    in_block: &dyn Fn(usize) -> bool,
    bonds: &BondFamily,
    omega: &[f64],
    x: &[DVec3],
    volume: &[f64],
    plane: bool,
    d: &mut [f64],
    detached: &mut [f64],
) {
    loop {
        let mut changed = false;
        for &i in sweep {
            let r = bonds.range(i);
            let mut k = [0.0; 9];
            for b in r.clone() {
                let j = bonds.neighbors[b] as usize;
                if detached[i] == 0.0 {
                    let temp = (1.0 - d[b]) * omega[b] * volume[j];
                    let u = x[j] - x[i];
                    let c = [u.x, u.y, u.z];
                    for (row, ur) in c.iter().enumerate() {
                        for (col, uc) in c.iter().enumerate() {
                            k[3 * row + col] += temp * ur * uc;
                        }
                    }
                }
                if detached[j] != 0.0 && in_block(j) && d[b] != 1.0 {
                    d[b] = 1.0;
                    changed = true;
                }
            }
            if detached[i] != 0.0 || !is_singular(&k, plane) {
                continue;
            }
            changed = true;
            detached[i] = 1.0;
            for b in r {
                d[b] = 1.0;
            }
        }
        if !changed {
            return;
        }
    }
}

fn params_of_point<'a>(
    models: &'a BlockDamageModels,
    points: &PointData,
    i: usize,
) -> Option<&'a CriticalEnergyCorrespondenceParams> {
    match &models.0[points.block[i] as usize] {
        DamageModel::CriticalEnergyCorrespondence(p) => Some(p),
        _ => None,
    }
}

fn any_model(models: &BlockDamageModels) -> Option<&CriticalEnergyCorrespondenceParams> {
    models.0.iter().find_map(|m| match m {
        DamageModel::CriticalEnergyCorrespondence(p) => Some(p),
        _ => None,
    })
}

/// `DamageModel::initialize`: the energy, detached-node and (with `Plastic`) last-step
/// coordinate fields, and the shared `Bond_Damage_Diff` (inserted only where no other system
/// has, so that the adaptive time step reads the same resource).
pub fn initialize_critical_energy_correspondence(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    models: Res<BlockDamageModels>,
    mut state: ResMut<MaterialState>,
    diff: Option<ResMut<BondDamageDiff>>,
    mut commands: Commands,
) {
    if any_model(&models).is_none() {
        return;
    }
    let n = points.len();
    match diff {
        Some(mut d) => d.0.resize(n, 0.0),
        None => commands.insert_resource(BondDamageDiff(vec![0.0; n])),
    }
    state.register(BOND_ENERGY, Relation::Bond, true, bonds.n_bonds());
    state.register(DETACHED_NODES, Relation::Point, false, n);
    if models
        .0
        .iter()
        .any(|m| matches!(m, DamageModel::CriticalEnergyCorrespondence(p) if p.plastic))
    {
        // The fork's Coordinates at STEP_N hold the reference positions until the first
        // state swap (spec §7.1: they are loaded before the initial conditions).
        for (c, name) in COORDINATES_N.into_iter().enumerate() {
            state.register(name, Relation::Point, true, n);
            let (_, y_np1) = state.two_step_mut(name);
            for (v, x) in y_np1.iter_mut().zip(&points.reference) {
                *v = x[c];
            }
            state.accept_step_of(name);
        }
    }
}

/// F and A = P K⁻¹ of every correspondence point at the current positions, as the fork's
/// `updateCauchyStress` computes them before the damage (zero elsewhere). A `User
/// Correspondence` point keeps the tensors of the last evaluation: its stress comes from the
/// user routine, which runs with the material.
#[expect(
    clippy::too_many_arguments,
    reason = "the state one evaluation reads, each named"
)]
fn current_tensors(
    points: &PointData,
    kin: &Kinematics,
    bonds: &BondFamily,
    omega: &[f64],
    mats: &BlockMaterials,
    corr: &CorrespondenceState,
    dt: f64,
    delta_temperature: &[f64],
) -> Vec<[Tensor; 2]> {
    let mut out = vec![[ZERO; 2]; points.len()];
    if !corr.active {
        return out;
    }
    let family = Family {
        bonds,
        omega,
        x: &points.reference,
        volume: &points.volume,
    };
    par::fill_per_point(&mut out, |i| match params_of(mats, points.block[i]) {
        Some(params) if !bonds.range(i).is_empty() => {
            if let CorrespondenceLaw::User(_) = params.law {
                return [corr.deformation_gradient[i], corr.force_tensor[i]];
            }
            let mut p = corr.points[i];
            let dtemp = delta_temperature.get(i).copied().unwrap_or(0.0);
            evaluate_point(
                params,
                &family,
                &kin.current,
                &kin.velocity,
                dt,
                i,
                dtemp,
                &mut p,
            )
            .map_or([ZERO; 2], |(f, a)| [f, a])
        }
        _ => [ZERO; 2],
    });
    out
}

/// H_i, the fork's `Hourglass_Stiffness` (`createHourglassStiffness`, without the material's
/// coefficient): nonzero only for a correspondence model with `Global Stiffness`.
fn hourglass_stiffness(
    params: Option<&CorrespondenceParams>,
    corr: &CorrespondenceState,
    horizon: f64,
    i: usize,
) -> Tensor {
    match params {
        Some(CorrespondenceParams {
            law: CorrespondenceLaw::LinearElastic(lp),
            bulk_modulus,
            ..
        }) if lp.stabilization == Stabilization::GlobalStiffness => {
            let mut unit = *lp;
            unit.global_stiffness_coefficient = 1.0;
            let p = &corr.points[i];
            unit.hourglass_stiffness(
                &p.shape_tensor_inverse,
                &p.material_rotation.unwrap_or(IDENTITY),
                *bulk_modulus,
                horizon,
            )
        }
        // The same H of every other model the fork stabilises with `Global Stiffness`.
        Some(CorrespondenceParams {
            stabilization: Some(s),
            bulk_modulus,
            ..
        }) if s.kind == Stabilization::GlobalStiffness => {
            let unit = crate::material::correspondence_stabilization::ForkStabilization {
                coefficient: 1.0,
                ..*s
            };
            unit.hourglass_stiffness(&corr.points[i].shape_tensor_inverse, *bulk_modulus, horizon)
        }
        _ => ZERO,
    }
}

/// What the bond loop leaves for one point.
#[derive(Debug, Clone, Copy, Default)]
struct PointResult {
    /// Bonds whose damage grew (`Bond_Damage_Diff`), if the point has bonds.
    count: Option<f64>,
    /// The count passed `Stable Bond Difference`: the fork stops the block here.
    stopped: bool,
}

/// Damage phase: every `Critical Energy Correspondence` block's bond loop, the fork's stop at
/// `Stable Bond Difference`, and the detached-node search.
#[expect(
    clippy::too_many_arguments,
    reason = "a system names every resource it reads and writes"
)]
pub fn break_bonds_critical_energy_correspondence(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    omega: Res<BondInfluence>,
    models: Res<BlockDamageModels>,
    mats: Res<BlockMaterials>,
    corr: Res<CorrespondenceState>,
    time: Res<SimTime>,
    temperatures: Res<Temperatures>,
    mut state: ResMut<MaterialState>,
    mut damage: ResMut<BondDamage>,
    mut diff: Option<ResMut<BondDamageDiff>>,
    ranks: Option<NonSend<ranks::CecRanksHook>>,
) {
    if any_model(&models).is_none() {
        return;
    }
    let ranks = ranks.as_deref().map(|r| &*r.0);
    let n = points.len();
    let mut tensors = current_tensors(
        &points,
        &kin,
        &bonds,
        &omega.0,
        &mats,
        &corr,
        time.dt,
        &temperatures.change,
    );
    if let Some(r) = ranks {
        r.exchange_tensors(&mut tensors);
    }
    // `Plastic`: Y_N of the last step, and this evaluation's positions as its NP1.
    let plastic = models
        .0
        .iter()
        .any(|m| matches!(m, DamageModel::CriticalEnergyCorrespondence(p) if p.plastic));
    let y_n: Vec<DVec3> = if plastic {
        let [(xn, xp), (yn, yp), (zn, zp)] = state.two_steps_mut(COORDINATES_N);
        for (i, y) in kin.current.iter().enumerate() {
            (xp[i], yp[i], zp[i]) = (y.x, y.y, y.z);
        }
        (0..n).map(|i| DVec3::new(xn[i], yn[i], zn[i])).collect()
    } else {
        Vec::new()
    };
    let old_count: Vec<f64> = diff.as_ref().map_or_else(Vec::new, |d| d.0.clone());
    let mut results = vec![PointResult::default(); n];
    {
        let (energy_n, energy_np1) = state.two_step_mut(BOND_ENERGY);
        let damage = &mut *damage;
        let d_n = &damage.n;
        par::for_each_point_and_families_mut(
            &bonds.offsets,
            &mut results,
            &mut damage.np1,
            energy_np1,
            |i, out, d_i, e_i| {
                let Some(p) = params_of_point(&models, &points, i) else {
                    return;
                };
                let first = bonds.offsets[i];
                let h = hourglass_stiffness(
                    params_of(&mats, points.block[i]),
                    &corr,
                    points.horizon[i],
                    i,
                );
                let (x, y) = (&points.reference, &kin.current);
                let mut count = 0.0;
                for (k, (d, e)) in d_i.iter_mut().zip(e_i.iter_mut()).enumerate() {
                    let b = first + k;
                    *e = if p.plastic { energy_n[b] } else { 0.0 };
                    let j = bonds.neighbors[b] as usize;
                    let bond = y[j] - y[i];
                    let active = !p.only_tension || bond.length() - bonds.length[b] >= 0.0;
                    if active {
                        let xi = x[j] - x[i];
                        let increment = if p.plastic {
                            bond - (y_n[j] - y_n[i])
                        } else {
                            bond - xi
                        };
                        let omega_j = match bonds.reverse[b] {
                            NO_REVERSE => omega.0[b],
                            r => omega.0[r as usize],
                        };
                        let state = BondState {
                            xi,
                            y: bond,
                            increment,
                            a: [tensors[i][1], tensors[j][1]],
                            f: tensors[i][0],
                            h,
                            omega: [omega.0[b], omega_j],
                            damage: *d,
                            energy_n: *e,
                        };
                        *e = bond_energy(p, &state);
                        let ratio = critical_ratio(p, *e, points.horizon[i], points.horizon[j]);
                        if let Some(grown) = grown_damage(p, *d, ratio) {
                            *d = grown;
                            count += 1.0;
                        }
                    }
                    out.count = Some(count);
                    if count > p.stable_bond_difference {
                        out.stopped = true;
                        // The bonds the fork does not reach keep their state of step N.
                        let rest = first + k + 1..first + d_i.len();
                        d_i[k + 1..].copy_from_slice(&d_n[rest.clone()]);
                        e_i[k + 1..].copy_from_slice(&energy_n[rest]);
                        break;
                    }
                }
            },
        );
    }
    // The fork stops the whole block at its first point past `Stable Bond Difference`: every
    // later point of that block keeps its state of step N and its old count.
    // On ranks, the first over all ranks' owned points (`ranks`).
    let mut first_stopped: Vec<Option<usize>> = vec![None; models.0.len()];
    for (i, result) in results.iter().enumerate() {
        let first = &mut first_stopped[points.block[i] as usize];
        if result.stopped && first.is_none() && ranks.is_none_or(|r| r.owned(i)) {
            *first = Some(i);
        }
    }
    let reset_from = match ranks {
        Some(r) => r.reset_from(&first_stopped),
        None => first_stopped.iter().map(|f| f.map(|i| i + 1)).collect(),
    };
    for (i, result) in results.iter_mut().enumerate() {
        let blk = points.block[i];
        if reset_from[blk as usize].is_some_and(|from| i >= from) {
            *result = PointResult {
                count: None,
                stopped: false,
            };
            let r = bonds.range(i);
            let damage = &mut *damage;
            damage.np1[r.clone()].copy_from_slice(&damage.n[r.clone()]);
            let (energy_n, energy_np1) = state.two_step_mut(BOND_ENERGY);
            energy_np1[r.clone()].copy_from_slice(&energy_n[r]);
        }
    }
    if let Some(diff) = diff.as_mut() {
        diff.0.resize(n, 0.0);
        for (i, r) in results.iter().enumerate() {
            if params_of_point(&models, &points, i).is_none() {
                continue;
            }
            diff.0[i] = r.count.unwrap_or(old_count.get(i).copied().unwrap_or(0.0));
        }
    }
    // The search starts from no detached point: the fork's correspondence material copies
    // Detached_Nodes N over NP1 in every force evaluation, so the flags a search sets never
    // reach the next damage evaluation; a cut-loose point is found again from its bonds.
    let detached = state.constant_mut(DETACHED_NODES);
    detached.fill(0.0);
    for (blk, model) in models.0.iter().enumerate() {
        let DamageModel::CriticalEnergyCorrespondence(p) = model else {
            continue;
        };
        if !p.detached_nodes_check {
            continue;
        }
        let in_block = |j: usize| points.block[j] as usize == blk;
        let sweep: Vec<usize> = (0..n)
            .filter(|&i| in_block(i) && ranks.is_none_or(|r| r.owned(i)))
            .collect();
        loop {
            detach_points_in(
                &sweep,
                &in_block,
                &bonds,
                &omega.0,
                &points.reference,
                &points.volume,
                p.plane,
                &mut damage.np1,
                detached,
            );
            if !ranks.is_some_and(|r| r.exchange_detached(detached)) {
                break;
            }
        }
        if ranks.is_some() {
            let ghosts: Vec<usize> = (0..n)
                .filter(|&i| in_block(i) && sweep.binary_search(&i).is_err())
                .collect();
            break_detached_bonds(&ghosts, &in_block, &bonds, detached, &mut damage.np1);
        }
    }
}

/// After a distributed search, the bonds of the points `ghosts` (another rank's, swept there)
/// as their owners leave them, from the final flags: the search breaks a bond only because its
/// point or (in the block) its far end is detached.
pub fn break_detached_bonds(
    ghosts: &[usize],
    in_block: &dyn Fn(usize) -> bool,
    bonds: &BondFamily,
    detached: &[f64],
    d: &mut [f64],
) {
    for &i in ghosts {
        for b in bonds.range(i) {
            let j = bonds.neighbors[b] as usize;
            if detached[i] != 0.0 || (detached[j] != 0.0 && in_block(j)) {
                d[b] = 1.0;
            }
        }
    }
}

pub mod ranks;
#[cfg(test)]
mod tests;
