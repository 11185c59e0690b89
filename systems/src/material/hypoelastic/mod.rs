//! Peridigm's hypoelastic correspondence models (`Elastic Hypoelastic Correspondence`,
//! `Elastic Plastic Hypoelastic Correspondence`, `Isotropic Hardening Hypoelastic
//! Correspondence`): the semi-Lagrangian, bond-associated correspondence formulation of
//! Behzadinasab & Foster (doi:10.1016/j.jmps.2019.103862), Peridigm
//! `src/materials/Peridigm_HypoelasticCorrespondenceMaterial.cpp`.
//!
//! Every evaluation (Peridigm `precompute` then `computeForce`):
//! 1. gradient weights φ on the current bonds, the point velocity gradient L_i, the
//!    Jacobian J_{n+1} = J_n (1 + tr L Δt) and the weighted volumes ([`kinematics`]);
//! 2. the deformation gradient F_{n+1} = F_n + L F_n Δt and Green–Lagrange strain (output);
//! 3. Flanagan–Taylor V, R and d = Rᵀ D R for every point (output) and every bond, from the
//!    bond velocity gradient L_b (the shared [`crate::material::correspondence::flanagan_taylor`]);
//! 4. the model's stress update of every point and bond (one file per model: [`elastic`],
//!    [`elastic_plastic`], [`isotropic_hardening`]), σ = R σ̂ Rᵀ;
//! 5. the non-homogeneity integral N_i and the bond force states T_b;
//! 6. f_i += J_i T_b J_j V_j for i's bonds and f_j −= J_j T_b J_i V_i, with J at N.
//!
//! The point values of step 3–4 are written to [`CorrespondenceState`] (the point-level
//! correspondence state), so `Left_Stretch_Tensor`, `Rotation_Tensor`,
//! `Unrotated_Rate_Of_Deformation`, `Unrotated_Cauchy_Stress`, `Cauchy_Stress`,
//! `Von_Mises_Stress` and `Equivalent_Plastic_Strain` are output, accepted and restarted as
//! for the other correspondence models; the bond state and J, F live in [`HypoelasticState`].
//!
//! Peridigm: `Actual Horizon` replaces every point's horizon in the model (its `Horizon`
//! field is overwritten at initialisation); the block `Horizon` only sizes the neighbour
//! lists, which are kept, and bonds beyond the actual horizon enter with ω(|η|, δ) (1 for the
//! default influence function `One`). The `Flying_Point_Flag` is initialised to −1 and never
//! changed by Peridigm's code, so every point is evaluated; the same here. Bond damage enters
//! through its value at N, as Peridigm reads `Bond_Damage` at `STEP_N`.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondFamily};
use components::point::{Kinematics, PointData};
use components::time::SimTime;
use rayon::prelude::*;

use super::correspondence::{
    CorrespondencePoint, CorrespondenceState, IDENTITY, StressUpdate, Tensor, ZERO,
    flanagan_taylor, mul, mul_transpose_right,
};
use super::state::MaterialState;
use super::{BlockMaterials, MaterialModel};
use crate::par;

pub mod elastic;
pub mod elastic_plastic;
pub mod isotropic_hardening;
pub mod kinematics;
pub mod outputs;
#[cfg(test)]
mod tests;

use crate::material::hardening_rules::HardeningRule;
pub use isotropic_hardening::Site;
use kinematics::{Current, HypoInfluence};

/// The constitutive update of a hypoelastic block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HypoelasticLaw {
    /// `Elastic Hypoelastic Correspondence`.
    Elastic,
    /// `Elastic Plastic Hypoelastic Correspondence` with `Yield Stress`.
    ElasticPlastic {
        /// σ_Y.
        yield_stress: f64,
    },
    /// `Isotropic Hardening Hypoelastic Correspondence`: the power law of `Yield Stress`,
    /// `Hardening Characteristic Strain` and `Hardening Exponent`.
    IsotropicHardening {
        /// A [`HardeningRule::PowerLaw`].
        rule: HardeningRule,
    },
}

/// Constants of one hypoelastic block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HypoelasticParams {
    /// Bulk modulus K.
    pub bulk_modulus: f64,
    /// Shear modulus G.
    pub shear_modulus: f64,
    /// `Actual Horizon` δ (required).
    pub actual_horizon: f64,
    /// `Gradient Order Of Accuracy` (default 1).
    pub order: usize,
    /// The discretization's influence function, evaluated on current bond lengths.
    pub influence: HypoInfluence,
    /// The stress update.
    pub law: HypoelasticLaw,
}

impl HypoelasticParams {
    /// The deck name of the model.
    pub fn model_name(&self) -> &'static str {
        match self.law {
            HypoelasticLaw::Elastic => elastic::NAME,
            HypoelasticLaw::ElasticPlastic { .. } => elastic_plastic::NAME,
            HypoelasticLaw::IsotropicHardening { .. } => isotropic_hardening::NAME,
        }
    }

    /// Whether the model has `Von_Mises_Stress` and `Equivalent_Plastic_Strain`.
    pub fn is_plastic(&self) -> bool {
        !matches!(self.law, HypoelasticLaw::Elastic)
    }

    /// σ̂_{n+1} (and ε̄ᵖ) of a point for unrotated rate of deformation `d` over `dt`.
    pub fn update_stress(
        &self,
        d: &Tensor,
        dt: f64,
        stress_n: &Tensor,
        eqps_n: f64,
    ) -> StressUpdate {
        self.update_stress_at(Site::Point, d, dt, stress_n, eqps_n)
    }

    /// σ̂_{n+1} (and ε̄ᵖ) at `site` (a point or a bond: Peridigm's power-law update differs
    /// between the two, see [`isotropic_hardening`]).
    pub fn update_stress_at(
        &self,
        site: Site,
        d: &Tensor,
        dt: f64,
        stress_n: &Tensor,
        eqps_n: f64,
    ) -> StressUpdate {
        let (k, g) = (self.bulk_modulus, self.shear_modulus);
        match self.law {
            HypoelasticLaw::Elastic => elastic::update_stress(k, g, d, dt, stress_n),
            HypoelasticLaw::ElasticPlastic { yield_stress } => {
                elastic_plastic::update_stress(yield_stress, k, g, d, dt, stress_n, eqps_n)
            }
            HypoelasticLaw::IsotropicHardening { rule } => {
                isotropic_hardening::update_stress(&rule, site, k, g, d, dt, stress_n, eqps_n)
            }
        }
    }
}

/// The hypoelastic parameters of `block`, if its material is a hypoelastic model.
pub fn params_of(mats: &BlockMaterials, block: u32) -> Option<&HypoelasticParams> {
    match &mats.0[block as usize] {
        MaterialModel::Hypoelastic(p) => Some(p),
        _ => None,
    }
}

/// The two-step state of one bond.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondState {
    /// Bond left stretch V_b.
    pub left_stretch: Tensor,
    /// Bond rotation R_b.
    pub rotation: Tensor,
    /// Bond unrotated Cauchy stress σ̂_b.
    pub unrotated_cauchy_stress: Tensor,
    /// Bond Cauchy stress σ_b = R_b σ̂_b R_bᵀ.
    pub cauchy_stress: Tensor,
    /// `Bond_Equivalent_Plastic_Strain`.
    pub equivalent_plastic_strain: f64,
    /// `Bond_Von_Mises_Stress` σ_vm of σ̂_b (the update's, for `Bond_Stress_Triaxiality`).
    pub von_mises_stress: f64,
}

impl Default for BondState {
    /// Peridigm's initial bond state: V = R = I, no stress.
    fn default() -> Self {
        BondState {
            left_stretch: IDENTITY,
            rotation: IDENTITY,
            unrotated_cauchy_stress: ZERO,
            cauchy_stress: ZERO,
            equivalent_plastic_strain: 0.0,
            von_mises_stress: 0.0,
        }
    }
}

/// Index of state N in the two-step arrays.
pub const N: usize = 0;
/// Index of state NP1 in the two-step arrays.
pub const NP1: usize = 1;

/// The state of the hypoelastic points and bonds (empty when no block uses the models).
#[derive(Resource, Debug, Default, Clone)]
pub struct HypoelasticState {
    /// Whether any block uses a hypoelastic model.
    pub active: bool,
    /// `Jacobian_Determinant` J at N and NP1 (1 on other points).
    pub jacobian: [Vec<f64>; 2],
    /// `Deformation_Gradient` F at N and NP1, integrated from L (output only).
    pub deformation_gradient: [Vec<Tensor>; 2],
    /// `Velocity_Gradient` L of the last evaluation.
    pub velocity_gradient: Vec<Tensor>,
    /// `Green_Lagrange_Strain` of F_{n+1}.
    pub green_lagrange_strain: Vec<Tensor>,
    /// `Nonhomogeneous_Integral` N.
    pub nonhomogeneous_integral: Vec<Tensor>,
    /// `Weighted_Volume` Σ (1 − d) ω J_j V_j.
    pub weighted_volume: Vec<f64>,
    /// `Undamaged_Weighted_Volume` Σ ω J_j V_j.
    pub undamaged_weighted_volume: Vec<f64>,
    /// Gradient weights φ of every bond.
    pub gradient_weights: Vec<DVec3>,
    /// Bond state at N and NP1.
    pub bonds: [Vec<BondState>; 2],
    /// Force state T_b of every bond of the last evaluation.
    pub force_state: Vec<DVec3>,
}

impl HypoelasticState {
    /// Peridigm's initial state for `n` points and `n_bonds` bonds: J = 1, F = V = R = I.
    pub fn initial(n: usize, n_bonds: usize) -> Self {
        HypoelasticState {
            active: true,
            jacobian: [vec![1.0; n], vec![1.0; n]],
            deformation_gradient: [vec![IDENTITY; n], vec![IDENTITY; n]],
            velocity_gradient: vec![ZERO; n],
            green_lagrange_strain: vec![ZERO; n],
            nonhomogeneous_integral: vec![ZERO; n],
            weighted_volume: vec![0.0; n],
            undamaged_weighted_volume: vec![0.0; n],
            gradient_weights: vec![DVec3::ZERO; n_bonds],
            bonds: [
                vec![BondState::default(); n_bonds],
                vec![BondState::default(); n_bonds],
            ],
            force_state: vec![DVec3::ZERO; n_bonds],
        }
    }

    /// N ← NP1 (our Verlet step, whose output follows acceptance; see
    /// [`CorrespondenceState::accept_step`]).
    pub fn accept_step(&mut self) {
        if !self.active {
            return;
        }
        let [jn, jnp1] = &mut self.jacobian;
        par::copy(jn, jnp1);
        let [fn_, fnp1] = &mut self.deformation_gradient;
        par::copy(fn_, fnp1);
        let [bn, bnp1] = &mut self.bonds;
        par::copy(bn, bnp1);
    }

    /// N ↔ NP1 (the quasi-static and implicit solvers, whose output precedes acceptance; see
    /// [`CorrespondenceState::swap_step`]).
    pub fn swap_step(&mut self) {
        if !self.active {
            return;
        }
        self.jacobian.swap(N, NP1);
        self.deformation_gradient.swap(N, NP1);
        self.bonds.swap(N, NP1);
    }
}

/// Initialisation (Peridigm `HypoelasticCorrespondenceMaterial::initialize`): J = 1, F = V =
/// R = I on points and bonds, no stress. Runs after `initialize_correspondence`, whose point
/// state it shares (sized here when no point-level correspondence block exists).
pub fn initialize_hypoelastic(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    mats: Res<BlockMaterials>,
    mut corr: ResMut<CorrespondenceState>,
    mut state: ResMut<HypoelasticState>,
    mut fields: ResMut<MaterialState>,
) {
    let n = points.len();
    let active = (0..n).any(|i| params_of(&mats, points.block[i]).is_some());
    *state = HypoelasticState {
        active,
        ..Default::default()
    };
    if !active {
        return;
    }
    *state = HypoelasticState::initial(n, bonds.n_bonds());
    outputs::register(&mut fields, &points, &mats, bonds.n_bonds());
    if corr.points.len() != n {
        corr.points = vec![CorrespondencePoint::default(); n];
        corr.deformation_gradient = vec![ZERO; n];
        corr.force_tensor = vec![ZERO; n];
        corr.hourglass_constant = vec![0.0; n];
    }
    corr.active = true;
}

/// Model evaluation (steps 1–5 of the module docs); the force is gathered by
/// [`assemble_hypoelastic_force`].
#[expect(
    clippy::too_many_arguments,
    reason = "a system names every resource it reads and writes"
)]
pub fn compute_force_hypoelastic(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    mats: Res<BlockMaterials>,
    time: Res<SimTime>,
    damage: Res<BondDamage>,
    mut corr: ResMut<CorrespondenceState>,
    mut state: ResMut<HypoelasticState>,
    mut fields: ResMut<MaterialState>,
) {
    if !state.active {
        return;
    }
    evaluate(
        &points, &kin, &bonds, &mats, time.dt, &damage.n, &mut corr, &mut state,
    );
    outputs::write(&mut fields, &points, &bonds, &mats, &corr, &state);
}

/// One evaluation on explicit data (the system above, and the unit tests).
#[expect(
    clippy::too_many_arguments,
    reason = "the state one evaluation reads and writes, each named"
)]
pub fn evaluate(
    points: &PointData,
    kin: &Kinematics,
    bonds: &BondFamily,
    mats: &BlockMaterials,
    dt: f64,
    damage: &[f64],
    corr: &mut CorrespondenceState,
    state: &mut HypoelasticState,
) {
    let hypo = |i: usize| params_of(mats, points.block[i]);
    let HypoelasticState {
        jacobian: [j_n, j_np1],
        deformation_gradient: [f_n, f_np1],
        velocity_gradient,
        green_lagrange_strain,
        nonhomogeneous_integral,
        weighted_volume,
        undamaged_weighted_volume,
        gradient_weights,
        bonds: [b_n, b_np1],
        force_state,
        ..
    } = state;
    let (y, v) = (&kin.current[..], &kin.velocity[..]);
    let current = Current {
        bonds,
        y,
        v,
        volume: &points.volume,
        jacobian: j_n,
        damage,
    };
    let offsets = &bonds.offsets;
    // 1. Gradient weights, L, J_{n+1} and weighted volumes (Peridigm `precompute`).
    let max_order = (0..points.len())
        .filter_map(|i| hypo(i).map(|p| p.order))
        .max()
        .unwrap_or(1);
    let powers: Vec<Vec<[usize; 3]>> = (0..=max_order).map(kinematics::monomial_powers).collect();
    par::for_each_family_mut(offsets, gradient_weights, |i, phi| {
        if let Some(p) = hypo(i) {
            kinematics::gradient_weights(
                &current,
                p.influence,
                p.actual_horizon,
                &powers[p.order],
                i,
                phi,
            );
        }
    });
    let phi = &gradient_weights[..];
    velocity_gradient
        .par_iter_mut()
        .zip(j_np1.par_iter_mut())
        .zip(undamaged_weighted_volume.par_iter_mut())
        .zip(weighted_volume.par_iter_mut())
        .enumerate()
        .for_each(|(i, (((l, jn1), w0), wv))| {
            let Some(p) = hypo(i) else { return };
            *l = kinematics::velocity_gradient(&current, &phi[offsets[i]..offsets[i + 1]], i);
            let tr = l[0] + l[4] + l[8];
            *jn1 = current.jacobian[i] * (1.0 + tr * dt);
            (*w0, *wv) = kinematics::weighted_volumes(&current, p.influence, p.actual_horizon, i);
        });
    let l_all = &velocity_gradient[..];
    // 2. F and the Green–Lagrange strain (output only).
    f_np1
        .par_iter_mut()
        .zip(green_lagrange_strain.par_iter_mut())
        .enumerate()
        .for_each(|(i, (f, e))| {
            if hypo(i).is_none() {
                return;
            }
            *f = kinematics::update_deformation_gradient(&l_all[i], &f_n[i], dt);
            *e = kinematics::green_lagrange_strain(f);
        });
    // 3–4. Point polar decomposition and stress (output only).
    corr.points.par_iter_mut().enumerate().for_each(|(i, c)| {
        let Some(p) = hypo(i) else { return };
        c.advance_from_velocity_gradient(&l_all[i], dt, |d, dt, s, e| p.update_stress(d, dt, s, e));
    });
    // 3–4. Bond velocity gradient, polar decomposition and stress.
    par::for_each_family_mut(offsets, b_np1, |i, family| {
        let Some(p) = hypo(i) else { return };
        let first = offsets[i];
        for (k, out) in family.iter_mut().enumerate() {
            let b = first + k;
            let j = bonds.neighbors[b] as usize;
            let lb =
                kinematics::bond_velocity_gradient(&l_all[i], &l_all[j], y[j] - y[i], v[j] - v[i]);
            let old = &b_n[b];
            let inc = flanagan_taylor(&lb, &old.left_stretch, &old.rotation, dt);
            let u = p.update_stress_at(
                Site::Bond,
                &inc.unrotated_rate_of_deformation,
                dt,
                &old.unrotated_cauchy_stress,
                old.equivalent_plastic_strain,
            );
            let r = &inc.rotation;
            *out = BondState {
                left_stretch: inc.left_stretch,
                rotation: inc.rotation,
                unrotated_cauchy_stress: u.stress,
                cauchy_stress: mul(r, &mul_transpose_right(&u.stress, r)),
                equivalent_plastic_strain: u.equivalent_plastic_strain,
                von_mises_stress: u.von_mises,
            };
        }
    });
    // 5. Non-homogeneity integral, then the force states.
    let b_np1 = &b_np1[..];
    let w0 = &undamaged_weighted_volume[..];
    nonhomogeneous_integral
        .par_iter_mut()
        .enumerate()
        .for_each(|(i, n_i)| {
            let Some(p) = hypo(i) else { return };
            let mut integral = ZERO;
            for b in bonds.range(i) {
                let j = bonds.neighbors[b] as usize;
                let eta = y[j] - y[i];
                let integrand = kinematics::nonhomogeneity_integrand(&b_np1[b].cauchy_stress, eta);
                let omega = (1.0 - damage[b]) * p.influence.omega(eta.length(), p.actual_horizon);
                if omega > 0.0 {
                    let s = omega * (0.5 / w0[i] + 0.5 / w0[j]) * current.current_volume(j);
                    for (acc, t) in integral.iter_mut().zip(&integrand) {
                        *acc += s * t;
                    }
                }
            }
            *n_i = integral;
        });
    let integral = &nonhomogeneous_integral[..];
    par::for_each_family_mut(offsets, force_state, |i, family| {
        let Some(p) = hypo(i) else { return };
        let first = offsets[i];
        for (k, t) in family.iter_mut().enumerate() {
            let b = first + k;
            let j = bonds.neighbors[b] as usize;
            let eta = y[j] - y[i];
            let omega = (1.0 - damage[b]) * p.influence.omega(eta.length(), p.actual_horizon);
            *t = kinematics::bond_force_state(
                omega,
                w0[i],
                &b_np1[b].cauchy_stress,
                eta,
                &integral[i],
                phi[b],
            );
        }
    });
}

/// Adds the hypoelastic force densities: f_i += Σ_j J_i T_ij J_j V_j − Σ_k J_i T_ki J_k V_k
/// with J at N, each point's sum in serial Peridigm's scatter order.
pub fn assemble_hypoelastic_force(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    mats: Res<BlockMaterials>,
    state: Res<HypoelasticState>,
    mut kin: ResMut<Kinematics>,
) {
    if !state.active {
        return;
    }
    let selected = |i: usize| params_of(&mats, points.block[i]).is_some();
    let j = &state.jacobian[N];
    let t = &state.force_state;
    let volume = &points.volume;
    kin.force_density
        .par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, f_i)| {
            *f_i += super::correspondence::sum_in_scatter_order(
                &bonds,
                i,
                |b, nb| {
                    if !selected(i) {
                        return DVec3::ZERO;
                    }
                    (j[i] * t[b]) * (j[nb] * volume[nb])
                },
                |b, k| {
                    if !selected(k) {
                        return DVec3::ZERO;
                    }
                    -((j[i] * t[b]) * (j[k] * volume[k]))
                },
            );
        });
}

/// Adds to `g[b]`, for every bond b = (o → j) of a hypoelastic owner, J_o J_j T_b: f_o
/// receives g_b V_j and f_j receives −g_b V_o, as the finite-difference tangent assembles
/// every material's bond vectors. T_b depends on o's family and its neighbours' velocity
/// gradients and weighted volumes (two hops), so the tangent built on owner families is an
/// approximation of the exact one for these models (the residual is exact).
pub fn add_bond_force_vectors(
    points: &PointData,
    bonds: &BondFamily,
    mats: &BlockMaterials,
    state: &HypoelasticState,
    g: &mut [DVec3],
) {
    if !state.active {
        return;
    }
    let j = &state.jacobian[N];
    par::for_each_family_mut(&bonds.offsets, g, |o, g_o| {
        if params_of(mats, points.block[o]).is_none() {
            return;
        }
        let first = bonds.offsets[o];
        for (k, g_b) in g_o.iter_mut().enumerate() {
            let b = first + k;
            let n = bonds.neighbors[b] as usize;
            *g_b += j[o] * state.force_state[b] * j[n];
        }
    });
}

/// A greedy colouring for the finite-difference tangent of a model with hypoelastic blocks:
/// no two points of one colour lie within four hops of each other. A hypoelastic bond force
/// depends on its owner's family and, through the neighbours' velocity gradients and weighted
/// volumes, on the families of those neighbours; with the distance-2 colouring of the other
/// models two perturbed points could then change one owner's bonds, and the tangent would mix
/// their columns. With this colouring each owner's bonds see at most one perturbed point, so
/// the tangent is the exact derivative restricted to the owner-family pattern.
pub fn wide_colouring(bonds: &BondFamily) -> (Vec<u32>, usize) {
    let pattern = crate::solver::tangent::pattern(bonds, |_| true);
    let n = pattern.n_points();
    let mut colour = vec![u32::MAX; n];
    let mut used: Vec<usize> = Vec::new();
    let mut count = 0;
    for p in 0..n {
        for &r in &pattern.cols[pattern.offsets[p]..pattern.offsets[p + 1]] {
            let r = r as usize;
            for &q in &pattern.cols[pattern.offsets[r]..pattern.offsets[r + 1]] {
                let c = colour[q as usize];
                if c != u32::MAX {
                    if used.len() <= c as usize {
                        used.resize(c as usize + 1, usize::MAX);
                    }
                    used[c as usize] = p;
                }
            }
        }
        let c = (0..)
            .find(|&c| used.get(c).is_none_or(|&m| m != p))
            .unwrap_or(0);
        colour[p] = c as u32;
        count = count.max(c + 1);
    }
    (colour, count)
}
