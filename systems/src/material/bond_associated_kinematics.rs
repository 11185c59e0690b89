//! The bond-associated correspondence kinematics and force (Peridigm
//! `src/materials/Peridigm_BondAssociatedCorrespondenceMaterial.cpp` and the bond-associated
//! functions of `src/materials/correspondence.cxx`): Lagrangian gradient weights of order
//! `Gradient Order Of Accuracy`, a point deformation gradient from them, a deformation gradient
//! per bond over the bond's associated horizon, a Flanagan–Taylor polar increment and the
//! model's stress update per bond, the first Piola stress per bond, a stress integral per point
//! and the force state. The stress update is the only model-specific part
//! ([`BondAssociatedLaw`]: `elastic_bond_associated_correspondence`,
//! `elastic_plastic_bond_associated_correspondence`,
//! `isotropic_hardening_bond_associated_correspondence`, and the DLR fork's
//! `anisotropic_elastic_bond_associated_correspondence`, which also reads each point's
//! material rotation, and `user_bond_associated_correspondence`).
//!
//! Behzadinasab & Foster 2020, "A semi-Lagrangian constitutive correspondence framework for
//! peridynamics", doi:10.1016/j.jmps.2019.103862 (the bond-associated deformation gradient);
//! Chen & Spencer's "reproducing kernel" gradient weights as Peridigm's
//! `computeLagrangianGradientWeights` builds them; Flanagan & Taylor 1987.
//!
//! | symbol | meaning |
//! |---|---|
//! | ξ, η, ν | reference bond X_j − X_i, current bond y_j − y_i, relative velocity v_j − v_i |
//! | ω | influence state ω(\|ξ\|, δ_i)(1 − d) of the bond (Peridigm `Influence_State`) |
//! | Q(ξ) | the monomials (ξ/δ)^p of orders 1 … n (n = `Gradient Order Of Accuracy`) |
//! | M | moment matrix Σ ω Q⊗Q V_j, inverted by SVD with singular values ≤ 10⁻⁶ δ³ dropped |
//! | φ | gradient weight ω (M⁻¹ Q)_{x,y,z}/δ of the bond |
//! | F_i, Ḟ_i | point gradients I + Σ (u_j − u_i)⊗φ V_j and Σ (v_j − v_i)⊗φ V_j |
//! | F_b | bond gradient F̄ + (η − F̄ξ)⊗ξ/\|ξ\|², F̄ = ½(F_i + F_j); Ḟ_b alike with ν |
//! | P_b | first Piola stress J_b σ_b F_b⁻ᵀ, σ_b = R_b σ̂_b R_bᵀ |
//! | w_i | weighted volume Σ ω V_j (at initialisation, as Peridigm) |
//! | S_i | stress integral Σ ω (½/w_i + ½/w_j) V_j P_b (I − ξ⊗ξ/\|ξ\|²) |
//! | T_b | force state ω/w_i P_b ξ/\|ξ\|² + S_i φ_b; f_i += T_b V_j, f_j −= T_b V_i |
//!
//! Peridigm: the point-level V, R, d and stress are computed only for output (they do not enter
//! the force), from the point gradients; the same here (into the shared correspondence point
//! state, so `Cauchy_Stress`, `Left_Stretch_Tensor`, … are written as for the other
//! correspondence models). The gradient weights are recomputed for a point whose bonds' damage
//! changed (Peridigm's `Gradient_Weight_Evaluation_Flag`); the weighted volume is not (Peridigm
//! computes it once). A bond whose influence state is 0 keeps its N state and carries no force.
//! A point of another material bonded to a bond-associated point gets gradient weights of
//! order 1 so the bond average is defined (Peridigm leaves that neighbour's gradient at 0).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondFamily, NO_REVERSE};
use components::orientation::PointOrientation;
use components::point::{Kinematics, PointData};
use components::time::SimTime;
use rayon::prelude::*;

use super::correspondence::{
    CorrespondencePoint, CorrespondenceState, IDENTITY, NP1, StressUpdate, Tensor, ZERO, add_outer,
    flanagan_taylor, invert, mul, mul_transpose_right, mul_vec,
};
use super::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams;
use super::hardening_rules::HardeningRule;
use super::linear_elastic_correspondence::Stiffness;
use super::state::{MaterialState, Relation};
use super::{BlockMaterials, MaterialModel};
use crate::influence::BondInfluence;
use crate::par;
use crate::status::RunStatus;

mod weights;
pub use weights::{
    BondWeight, Reference, gradient_weights, moment_dimension, symmetric_eigen,
    symmetric_pseudo_inverse,
};

/// The constitutive update of a bond-associated block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BondAssociatedLaw {
    /// `Elastic Bond Associated Correspondence`.
    Elastic,
    /// `Elastic Plastic Bond Associated Correspondence` (J2 perfect plasticity).
    ElasticPlastic(ElasticPlasticCorrespondenceParams),
    /// `Anisotropic Elastic Bond Associated Correspondence` (DLR fork): the material-frame
    /// stiffness, rotated by each point's `Local_Angles`.
    AnisotropicElastic(Stiffness),
    /// `User Bond Associated Correspondence` (DLR fork): the elastic update.
    User,
    /// `Isotropic Hardening Bond Associated Correspondence` (J2 with a hardening rule).
    IsotropicHardening(HardeningRule),
}

/// Constants of one bond-associated correspondence block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondAssociatedParams {
    /// Bulk modulus K.
    pub bulk_modulus: f64,
    /// Shear modulus G.
    pub shear_modulus: f64,
    /// `Gradient Order Of Accuracy` n ≥ 1 (Peridigm's default 1).
    pub accuracy_order: usize,
    /// The stress update.
    pub law: BondAssociatedLaw,
}

impl BondAssociatedParams {
    /// The deck name of the model.
    pub fn model_name(&self) -> &'static str {
        match self.law {
            BondAssociatedLaw::Elastic => "Elastic Bond Associated Correspondence",
            BondAssociatedLaw::ElasticPlastic(_) => {
                "Elastic Plastic Bond Associated Correspondence"
            }
            BondAssociatedLaw::AnisotropicElastic(_) => {
                "Anisotropic Elastic Bond Associated Correspondence"
            }
            BondAssociatedLaw::User => "User Bond Associated Correspondence",
            BondAssociatedLaw::IsotropicHardening(_) => {
                "Isotropic Hardening Bond Associated Correspondence"
            }
        }
    }

    /// Whether the model has `Equivalent_Plastic_Strain`.
    pub fn is_plastic(&self) -> bool {
        !matches!(
            self.law,
            BondAssociatedLaw::Elastic
                | BondAssociatedLaw::AnisotropicElastic(_)
                | BondAssociatedLaw::User
        )
    }

    /// σ̂_{n+1} from σ̂_n and the unrotated rate of deformation `d` over `dt`; `rotation` is
    /// the point's material rotation (read by the anisotropic model only).
    pub fn update_stress(
        &self,
        d: &Tensor,
        dt: f64,
        stress_n: &Tensor,
        eqps_n: f64,
        rotation: Option<&Tensor>,
    ) -> StressUpdate {
        let (k, g) = (self.bulk_modulus, self.shear_modulus);
        match &self.law {
            BondAssociatedLaw::Elastic => {
                super::elastic_bond_associated_correspondence::update_stress(k, g, d, dt, stress_n)
            }
            BondAssociatedLaw::ElasticPlastic(p) => {
                super::elastic_plastic_bond_associated_correspondence::update_stress(
                    p, k, g, d, dt, stress_n, eqps_n,
                )
            }
            BondAssociatedLaw::AnisotropicElastic(c) => {
                super::anisotropic_elastic_bond_associated_correspondence::update_stress(
                    c, d, dt, stress_n, rotation,
                )
            }
            BondAssociatedLaw::User => {
                super::user_bond_associated_correspondence::update_stress(k, g, d, dt, stress_n)
            }
            BondAssociatedLaw::IsotropicHardening(rule) => {
                super::isotropic_hardening_bond_associated_correspondence::update_stress(
                    rule,
                    (k, g),
                    (d, dt),
                    (stress_n, eqps_n),
                )
            }
        }
    }
}

/// The bond-associated parameters of `block`, if its material is one.
pub fn params_of(mats: &BlockMaterials, block: u32) -> Option<&BondAssociatedParams> {
    match &mats.0[block as usize] {
        MaterialModel::BondAssociatedCorrespondence(p) => Some(p),
        _ => None,
    }
}

/// Peridigm's names of the two-step bond fields, XX … ZZ: left stretch V_b, rotation R_b and
/// unrotated Cauchy stress σ̂_b (kept in [`MaterialState`], so step acceptance and restart
/// carry them).
pub const LEFT_STRETCH: [&str; 9] = [
    "Left_Stretch_Tensor_XX",
    "Left_Stretch_Tensor_XY",
    "Left_Stretch_Tensor_XZ",
    "Left_Stretch_Tensor_YX",
    "Left_Stretch_Tensor_YY",
    "Left_Stretch_Tensor_YZ",
    "Left_Stretch_Tensor_ZX",
    "Left_Stretch_Tensor_ZY",
    "Left_Stretch_Tensor_ZZ",
];
/// See [`LEFT_STRETCH`].
pub const ROTATION: [&str; 9] = [
    "Rotation_Tensor_XX",
    "Rotation_Tensor_XY",
    "Rotation_Tensor_XZ",
    "Rotation_Tensor_YX",
    "Rotation_Tensor_YY",
    "Rotation_Tensor_YZ",
    "Rotation_Tensor_ZX",
    "Rotation_Tensor_ZY",
    "Rotation_Tensor_ZZ",
];
/// See [`LEFT_STRETCH`].
pub const UNROTATED_STRESS: [&str; 9] = [
    "Unrotated_Cauchy_Stress_XX",
    "Unrotated_Cauchy_Stress_XY",
    "Unrotated_Cauchy_Stress_XZ",
    "Unrotated_Cauchy_Stress_YX",
    "Unrotated_Cauchy_Stress_YY",
    "Unrotated_Cauchy_Stress_YZ",
    "Unrotated_Cauchy_Stress_ZX",
    "Unrotated_Cauchy_Stress_ZY",
    "Unrotated_Cauchy_Stress_ZZ",
];
/// Peridigm's two-step bond field of ε̄ᵖ.
pub const BOND_EQPS: &str = "Bond_Equivalent_Plastic_Strain";

/// The N state of one bond and what one evaluation makes of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondUpdate {
    /// V_b at NP1.
    pub left_stretch: Tensor,
    /// R_b at NP1.
    pub rotation: Tensor,
    /// σ̂_b at NP1.
    pub unrotated_stress: Tensor,
    /// ε̄ᵖ_b at NP1.
    pub eqps: f64,
    /// P_b (0 on a bond without influence).
    pub piola: Tensor,
    /// σ_vm of σ̂_b at NP1 (`Bond_Von_Mises_Stress`).
    pub von_mises: f64,
    /// η of σ̂_b at NP1 (`Bond_Stress_Triaxiality`; 0 for the elastic models).
    pub triaxiality: f64,
}

impl Default for BondUpdate {
    fn default() -> Self {
        BondUpdate {
            left_stretch: IDENTITY,
            rotation: IDENTITY,
            unrotated_stress: ZERO,
            eqps: 0.0,
            piola: ZERO,
            von_mises: 0.0,
            triaxiality: 0.0,
        }
    }
}

/// The bond-associated state that is not two-step (the two-step bond fields are in
/// [`MaterialState`], the point-level output state in [`CorrespondenceState`]).
#[derive(Resource, Debug, Default, Clone)]
pub struct BondAssociatedState {
    /// Whether any block uses a bond-associated model.
    pub active: bool,
    /// Gradient weights of every bond.
    pub weights: Vec<BondWeight>,
    /// Weighted volume w_i = Σ ω V_j of every point.
    pub weighted_volume: Vec<f64>,
    /// Point gradients F_i of the last evaluation.
    pub deformation_gradient: Vec<Tensor>,
    /// Point rates Ḟ_i of the last evaluation.
    pub deformation_gradient_dot: Vec<Tensor>,
    /// Per-bond results of the last evaluation.
    pub bonds: Vec<BondUpdate>,
    /// S_i of the last evaluation.
    pub stress_integral: Vec<Tensor>,
    /// T_b of the last evaluation (0 on bonds of other materials).
    pub force: Vec<DVec3>,
    /// Whether a singular bond gradient was already reported.
    pub singular_reported: bool,
    /// The material rotation of every point's `Local_Angles` for the anisotropic model
    /// (`None` where the angles are zero; empty without an anisotropic block).
    pub material_rotation: Vec<Option<Tensor>>,
}

/// (F_i, Ḟ_i) of point `i` from its gradient weights (Peridigm `computeDeformationGradient`).
pub fn point_gradients(
    r: &Reference,
    weights: &[BondWeight],
    u: impl Fn(usize) -> DVec3,
    v: &[DVec3],
    i: usize,
) -> (Tensor, Tensor) {
    let mut f = IDENTITY;
    let mut f_dot = ZERO;
    let (ui, vi) = (u(i), v[i]);
    for b in r.bonds.range(i) {
        let j = r.bonds.neighbors[b] as usize;
        let phi = weights[b].phi;
        let vol = r.volume[j];
        add_outer(&mut f, vol, u(j) - ui, phi);
        add_outer(&mut f_dot, vol, v[j] - vi, phi);
    }
    (f, f_dot)
}

/// F̄ + (w − F̄ξ)⊗ξ/|ξ|²: the bond gradient of a mean point gradient `mean` and bond state `w`.
#[inline]
pub fn bond_gradient(mean: &Tensor, w: DVec3, xi: DVec3) -> Tensor {
    let len_sq = xi.length_squared();
    let fx = mul_vec(mean, xi);
    let mut out = *mean;
    add_outer(&mut out, 1.0 / len_sq, w - fx, xi);
    out
}

fn mean(a: &Tensor, b: &Tensor) -> Tensor {
    let mut m = [0.0; 9];
    for k in 0..9 {
        m[k] = 0.5 * (a[k] + b[k]);
    }
    m
}

/// The N state of every bond, read from the two-step fields.
struct BondHistory<'a> {
    v: [&'a [f64]; 9],
    r: [&'a [f64]; 9],
    s: [&'a [f64]; 9],
    eqps: &'a [f64],
}

impl BondHistory<'_> {
    fn at(&self, b: usize) -> (Tensor, Tensor, Tensor, f64) {
        let g = |f: &[&[f64]; 9]| std::array::from_fn(|k| f[k][b]);
        (g(&self.v), g(&self.r), g(&self.s), self.eqps[b])
    }
}

/// One bond's evaluation (Peridigm `computeBondLevelUnrotatedRateOfDeformationAndRotationTensor`,
/// the model's bond-level stress update, `rotateBondLevelCauchyStress`,
/// `computeBondLevelPiolaStress`): `None` when the bond gradient is singular.
#[expect(
    clippy::too_many_arguments,
    reason = "the state one bond's evaluation reads, each named"
)]
fn evaluate_bond(
    params: &BondAssociatedParams,
    history: (Tensor, Tensor, Tensor, f64),
    omega: f64,
    f: (&Tensor, &Tensor),
    f_dot: (&Tensor, &Tensor),
    xi: DVec3,
    eta: DVec3,
    nu: DVec3,
    dt: f64,
    rotation: Option<&Tensor>,
) -> Option<BondUpdate> {
    let (v_n, r_n, s_n, eqps_n) = history;
    if omega <= 0.0 {
        // Peridigm keeps V and R and feeds d = 0 to the stress update; the bond carries no
        // force.
        let update = params.update_stress(&ZERO, dt, &s_n, eqps_n, rotation);
        let (von_mises, triaxiality) = super::bond_associated_outputs::bond_values(params, &update);
        return Some(BondUpdate {
            left_stretch: v_n,
            rotation: r_n,
            unrotated_stress: update.stress,
            eqps: update.equivalent_plastic_strain,
            piola: ZERO,
            von_mises,
            triaxiality,
        });
    }
    let fb = bond_gradient(&mean(f.0, f.1), eta, xi);
    let fb_dot = bond_gradient(&mean(f_dot.0, f_dot.1), nu, xi);
    let (f_inv, jacobian) = invert(&fb)?;
    let l = mul(&fb_dot, &f_inv);
    let inc = flanagan_taylor(&l, &v_n, &r_n, dt);
    let update = params.update_stress(
        &inc.unrotated_rate_of_deformation,
        dt,
        &s_n,
        eqps_n,
        rotation,
    );
    let r = &inc.rotation;
    let sigma = mul(r, &mul_transpose_right(&update.stress, r));
    // P = J σ F⁻ᵀ, scaled after the product as Peridigm's MatrixMultiply does.
    let mut piola = mul_transpose_right(&sigma, &f_inv);
    for c in &mut piola {
        *c *= jacobian;
    }
    let (von_mises, triaxiality) = super::bond_associated_outputs::bond_values(params, &update);
    Some(BondUpdate {
        left_stretch: inc.left_stretch,
        rotation: inc.rotation,
        unrotated_stress: update.stress,
        eqps: update.equivalent_plastic_strain,
        piola,
        von_mises,
        triaxiality,
    })
}

/// The point-level output state of point `i` (Peridigm
/// `computeNodeLevelUnrotatedRateOfDeformationAndRotationTensor`, the node-level stress
/// update, `rotateCauchyStress`): `false` when F_i is singular.
fn evaluate_point_output(
    params: &BondAssociatedParams,
    f: &Tensor,
    f_dot: &Tensor,
    dt: f64,
    rotation: Option<&Tensor>,
    p: &mut CorrespondencePoint,
) -> bool {
    let Some((f_inv, _)) = invert(f) else {
        return false;
    };
    let l = mul(f_dot, &f_inv);
    p.advance_from_velocity_gradient(&l, dt, |d, dt, s, e| {
        params.update_stress(d, dt, s, e, rotation)
    });
    true
}

/// Initialisation (Peridigm `BondAssociatedCorrespondenceMaterial::initialize`): the two-step
/// bond fields with V = R = I, the gradient weights and the weighted volumes. Runs after
/// `initialize_correspondence`, whose point state holds the point-level output.
#[expect(
    clippy::too_many_arguments,
    reason = "a system names every resource it reads and writes"
)]
pub fn initialize_bond_associated(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    influence: Res<BondInfluence>,
    damage: Option<Res<BondDamage>>,
    mats: Res<BlockMaterials>,
    mut state: ResMut<BondAssociatedState>,
    mut fields: ResMut<MaterialState>,
    mut corr: ResMut<CorrespondenceState>,
    orientation: Option<Res<PointOrientation>>,
) {
    let n = points.len();
    let active = (0..n).any(|i| params_of(&mats, points.block[i]).is_some());
    *state = BondAssociatedState {
        active,
        ..Default::default()
    };
    if !active {
        return;
    }
    let nb = bonds.n_bonds();
    for names in [&LEFT_STRETCH, &ROTATION, &UNROTATED_STRESS] {
        for name in names.iter() {
            fields.register(name, Relation::Bond, true, nb);
        }
    }
    fields.register(BOND_EQPS, Relation::Bond, true, nb);
    super::bond_associated_outputs::register(&mut fields, n, nb);
    for names in [&LEFT_STRETCH, &ROTATION] {
        for k in [0, 4, 8] {
            fields.two_step_mut(names[k]).1.fill(1.0);
            fields.accept_step_of(names[k]);
            fields.two_step_mut(names[k]).1.fill(1.0);
        }
    }
    // The point-level output state lives in the correspondence state (V = R = I).
    if !corr.active {
        corr.active = true;
        corr.points = vec![CorrespondencePoint::default(); n];
        corr.deformation_gradient = vec![ZERO; n];
        corr.force_tensor = vec![ZERO; n];
        corr.hourglass_constant = vec![0.0; n];
    }
    let zero_damage;
    let damage: &[f64] = match &damage {
        Some(d) if d.np1.len() == nb => &d.np1,
        _ => {
            zero_damage = vec![0.0; nb];
            &zero_damage
        }
    };
    let r = Reference {
        bonds: &bonds,
        influence: &influence.0,
        x: &points.reference,
        volume: &points.volume,
        horizon: &points.horizon,
    };
    state.weights = vec![BondWeight::default(); nb];
    par::for_each_family_mut(&bonds.offsets, &mut state.weights, |i, w| {
        let order = params_of(&mats, points.block[i]).map_or(1, |p| p.accuracy_order);
        gradient_weights(&r, damage, order, i, w);
    });
    let weights = &state.weights;
    let mut w0 = vec![0.0; n];
    par::fill_per_point(&mut w0, |i| {
        let mut s = 0.0;
        for b in bonds.range(i) {
            s += weights[b].omega * points.volume[bonds.neighbors[b] as usize];
        }
        s
    });
    state.weighted_volume = w0;
    state.deformation_gradient = vec![IDENTITY; n];
    state.deformation_gradient_dot = vec![ZERO; n];
    state.bonds = vec![BondUpdate::default(); nb];
    state.stress_integral = vec![ZERO; n];
    state.force = vec![DVec3::ZERO; nb];
    state.material_rotation = material_rotations(&points, &mats, orientation.as_deref());
}

/// R of `Local_Angles` for every point of an anisotropic block (`None` where its angles
/// are zero, as the fork skips the rotation there); empty without such a block.
fn material_rotations(
    points: &PointData,
    mats: &BlockMaterials,
    orientation: Option<&PointOrientation>,
) -> Vec<Option<Tensor>> {
    let anisotropic = |i: usize| {
        matches!(
            params_of(mats, points.block[i]).map(|p| p.law),
            Some(BondAssociatedLaw::AnisotropicElastic(_))
        )
    };
    let n = points.len();
    if !(0..n).any(anisotropic) {
        return Vec::new();
    }
    (0..n)
        .map(|i| {
            let angles = orientation.map_or([0.0; 3], |o| o.angles_of(i));
            (anisotropic(i) && angles != [0.0; 3])
                .then(|| components::orientation::rotation_matrix(angles))
        })
        .collect()
}

/// Model evaluation (Peridigm `BondAssociatedCorrespondenceMaterial::precompute` and
/// `computeForce`): weights of damaged points, point gradients, bond kinematics and stresses,
/// stress integrals and the force state T_b of every bond of a bond-associated point.
#[expect(
    clippy::too_many_arguments,
    reason = "a system names every resource it reads and writes"
)]
pub fn compute_force_bond_associated(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    influence: Res<BondInfluence>,
    damage: Option<Res<BondDamage>>,
    mats: Res<BlockMaterials>,
    time: Res<SimTime>,
    mut state: ResMut<BondAssociatedState>,
    mut fields: ResMut<MaterialState>,
    mut corr: ResMut<CorrespondenceState>,
    mut status: ResMut<RunStatus>,
) {
    if !state.active {
        return;
    }
    let dt = time.dt;
    let nb = bonds.n_bonds();
    let st = &mut *state;
    let r = Reference {
        bonds: &bonds,
        influence: &influence.0,
        x: &points.reference,
        volume: &points.volume,
        horizon: &points.horizon,
    };
    let selected = |i: usize| params_of(&mats, points.block[i]);
    // Weights of points whose bonds' damage changed (Peridigm
    // `updateGradientWeightEvaluationFlag`, which looks at the point's damage).
    if let Some(d) = damage.as_ref().filter(|d| d.np1.len() == nb) {
        let d = &d.np1;
        par::for_each_family_mut(&bonds.offsets, &mut st.weights, |i, w| {
            let first = bonds.offsets[i];
            if w.iter().enumerate().any(|(k, w)| w.damage != d[first + k]) {
                let order = selected(i).map_or(1, |p| p.accuracy_order);
                gradient_weights(&r, d, order, i, w);
            }
        });
    }
    let (y, v, x) = (&kin.current, &kin.velocity, &points.reference);
    let weights = &st.weights;
    {
        let (f, f_dot) = (
            &mut st.deformation_gradient,
            &mut st.deformation_gradient_dot,
        );
        f.par_iter_mut()
            .zip(f_dot.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, (f, fd))| {
                (*f, *fd) = point_gradients(&r, weights, |k| y[k] - x[k], v, i);
            });
    }
    // Bond kinematics and stresses.
    let [v_fields, r_fields, s_fields] = [&LEFT_STRETCH, &ROTATION, &UNROTATED_STRESS];
    {
        let get = |name: &str| -> &[f64] {
            match &fields
                .get(name)
                .expect("invariant: registered at initialisation")
                .steps
            {
                super::state::Steps::TwoStep { n, .. } => n,
                super::state::Steps::Constant(c) => c,
            }
        };
        let history = BondHistory {
            v: std::array::from_fn(|k| get(v_fields[k])),
            r: std::array::from_fn(|k| get(r_fields[k])),
            s: std::array::from_fn(|k| get(s_fields[k])),
            eqps: get(BOND_EQPS),
        };
        let (f, f_dot) = (&st.deformation_gradient, &st.deformation_gradient_dot);
        let rotations = &st.material_rotation;
        let rotation = |i: usize| rotations.get(i).and_then(Option::as_ref);
        par::for_each_family_mut(&bonds.offsets, &mut st.bonds, |i, out| {
            let Some(params) = selected(i) else {
                return;
            };
            let first = bonds.offsets[i];
            for (k, o) in out.iter_mut().enumerate() {
                let b = first + k;
                let j = bonds.neighbors[b] as usize;
                *o = evaluate_bond(
                    params,
                    history.at(b),
                    weights[b].omega,
                    (&f[i], &f[j]),
                    (&f_dot[i], &f_dot[j]),
                    x[j] - x[i],
                    y[j] - y[i],
                    v[j] - v[i],
                    dt,
                    rotation(i),
                )
                .unwrap_or(BondUpdate {
                    piola: [f64::NAN; 9],
                    ..history_update(history.at(b))
                });
            }
        });
    }
    // The new bond state into the two-step fields (NP1), one field at a time.
    let bond_results = &st.bonds;
    for (names, pick) in [
        (&LEFT_STRETCH, 0usize),
        (&ROTATION, 1usize),
        (&UNROTATED_STRESS, 2usize),
    ] {
        for (k, name) in names.iter().enumerate() {
            let np1 = fields.two_step_mut(name).1;
            np1.par_iter_mut()
                .zip(bond_results.par_iter())
                .with_min_len(4096)
                .for_each(|(o, u)| {
                    *o = match pick {
                        0 => u.left_stretch[k],
                        1 => u.rotation[k],
                        _ => u.unrotated_stress[k],
                    };
                });
        }
    }
    {
        let np1 = fields.two_step_mut(BOND_EQPS).1;
        np1.par_iter_mut()
            .zip(bond_results.par_iter())
            .with_min_len(4096)
            .for_each(|(o, u)| *o = u.eqps);
    }
    super::bond_associated_outputs::write_bond_fields(&mut fields, bond_results);
    // Stress integrals.
    let w0 = &st.weighted_volume;
    {
        let si = &mut st.stress_integral;
        par::fill_per_point(si, |i| {
            let mut s = ZERO;
            if selected(i).is_none() {
                return s;
            }
            for b in bonds.range(i) {
                let omega = weights[b].omega;
                if omega <= 0.0 {
                    continue;
                }
                let j = bonds.neighbors[b] as usize;
                let xi = x[j] - x[i];
                let len_sq = xi.length_squared();
                let xv = [xi.x, xi.y, xi.z];
                let mut proj = IDENTITY;
                for rr in 0..3 {
                    for c in 0..3 {
                        proj[3 * rr + c] -= xv[rr] * xv[c] / len_sq;
                    }
                }
                let integrand = mul(&bond_results[b].piola, &proj);
                let scale = omega * (0.5 / w0[i] + 0.5 / w0[j]) * points.volume[j];
                for c in 0..9 {
                    s[c] += scale * integrand[c];
                }
            }
            s
        });
    }
    // Force states.
    let si = &st.stress_integral;
    par::for_each_family_mut(&bonds.offsets, &mut st.force, |i, t| {
        let first = bonds.offsets[i];
        if selected(i).is_none() {
            t.fill(DVec3::ZERO);
            return;
        }
        for (k, tb) in t.iter_mut().enumerate() {
            let b = first + k;
            let w = &weights[b];
            if w.omega <= 0.0 {
                *tb = DVec3::ZERO;
                continue;
            }
            let j = bonds.neighbors[b] as usize;
            let xi = x[j] - x[i];
            let along =
                mul_vec(&bond_results[b].piola, xi) * (w.omega / w0[i] / xi.length_squared());
            *tb = along + mul_vec(&si[i], w.phi);
        }
    });
    // Point-level output state.
    let (f, f_dot) = (&st.deformation_gradient, &st.deformation_gradient_dot);
    let rotations = &st.material_rotation;
    let corr = &mut *corr;
    corr.points
        .par_iter_mut()
        .zip(corr.deformation_gradient.par_iter_mut())
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, (p, fi))| {
            let Some(params) = selected(i) else {
                return;
            };
            *fi = f[i];
            let rotation = rotations.get(i).and_then(Option::as_ref);
            if !evaluate_point_output(params, &f[i], &f_dot[i], dt, rotation, p) {
                p.cauchy_stress[NP1] = [f64::NAN; 9];
            }
        });
    super::bond_associated_outputs::write_point_triaxiality(&mut fields, &corr.points, |i| {
        selected(i).is_some_and(BondAssociatedParams::is_plastic)
    });
    if !st.singular_reported
        && let Some(b) = st.force.iter().position(|t| !t.x.is_finite())
    {
        st.singular_reported = true;
        let i = bonds.owner(b);
        let xi = x[i];
        status.warnings.push(format!(
            "the bond-associated force of a bond of point {} (at {}, {}, {}) is not finite at step {}: its bond deformation gradient is singular (a collapsed or inverted neighbourhood), the motion has blown up, or a plastic return did not reach the yield surface in {} iterations (Peridigm aborts there)",
            points.global_id[i] + 1,
            xi.x,
            xi.y,
            xi.z,
            time.step,
            super::hardening_rules::MAX_ITERATIONS
        ));
    }
}

/// A bond state that keeps its N values.
fn history_update(h: (Tensor, Tensor, Tensor, f64)) -> BondUpdate {
    BondUpdate {
        left_stretch: h.0,
        rotation: h.1,
        unrotated_stress: h.2,
        eqps: h.3,
        piola: ZERO,
        von_mises: 0.0,
        triaxiality: 0.0,
    }
}

/// Adds the bond-associated force densities: f_i += Σ_b T_b V_j over i's bonds and
/// f_i −= T_b V_k over the bonds b = (k → i) of bond-associated owners k, in a fixed order
/// (own bonds, their reverse copies, incoming-only bonds), so the sum does not depend on the
/// thread count.
pub fn assemble_bond_associated_force(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    mats: Res<BlockMaterials>,
    state: Res<BondAssociatedState>,
    mut kin: ResMut<Kinematics>,
) {
    if !state.active {
        return;
    }
    let t = &state.force;
    let volume = &points.volume;
    let selected = |i: usize| params_of(&mats, points.block[i]).is_some();
    kin.force_density
        .par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, f_i)| {
            let mut sum = DVec3::ZERO;
            if selected(i) {
                for b in bonds.range(i) {
                    sum += t[b] * volume[bonds.neighbors[b] as usize];
                }
            }
            for b in bonds.range(i) {
                let rev = bonds.reverse[b];
                let k = bonds.neighbors[b] as usize;
                if rev != NO_REVERSE && selected(k) {
                    sum -= t[rev as usize] * volume[k];
                }
            }
            for &b in bonds.incoming(i) {
                let k = bonds.owner(b as usize);
                if selected(k) {
                    sum -= t[b as usize] * volume[k];
                }
            }
            *f_i += sum;
        });
}

/// Adds T_b to `g[b]` for every bond of a bond-associated owner (the finite-difference
/// tangent's bond force vectors: f_o receives g_b V_j, f_j receives −g_b V_o). T_b depends on
/// the positions of the owner's two-ring (its neighbours' families), which the tangent's
/// pattern and colouring account for ([`reach`]).
pub fn add_bond_force_vectors(
    points: &PointData,
    bonds: &BondFamily,
    mats: &BlockMaterials,
    state: &BondAssociatedState,
    g: &mut [DVec3],
) {
    if !state.active {
        return;
    }
    par::for_each_family_mut(&bonds.offsets, g, |o, g_o| {
        if params_of(mats, points.block[o]).is_none() {
            return;
        }
        let first = bonds.offsets[o];
        for (k, g_b) in g_o.iter_mut().enumerate() {
            *g_b += state.force[first + k];
        }
    });
}

/// How many hops of the bond graph an owner's bond force vectors depend on: 2 for a
/// bond-associated owner (T_b reads F_o, F_j and the stress integral, i.e. F of every
/// neighbour), `None` for other materials (the tangent's own rule).
pub fn reach(model: &MaterialModel) -> Option<usize> {
    matches!(model, MaterialModel::BondAssociatedCorrespondence(_)).then_some(2)
}

#[cfg(test)]
mod fork_tests;
#[cfg(test)]
mod tests;
