//! The correspondence family's shared kinematics and force: shape tensor, deformation gradient,
//! velocity gradient, Flanagan–Taylor polar decomposition, first Piola–Kirchhoff force state and
//! hourglass stabilisation. The constitutive update (unrotated Cauchy stress from the unrotated
//! rate of deformation) is the only model-specific part; each model has its own module
//! (`elastic_correspondence`, `elastic_plastic_correspondence`,
//! `isotropic_hardening_correspondence`, `viscoplastic_needleman_correspondence`) and plugs in through [`CorrespondenceLaw`].
//!
//! Silling, Epton, Weckner, Xu & Askari 2007, "Peridynamic states and constitutive modeling",
//! doi:10.1007/s10659-007-9125-1 (§15, the correspondence force state);
//! Flanagan & Taylor 1987, "An accurate numerical algorithm for stress integration with finite
//! rotations", doi:10.1016/0045-7825(87)90065-X; Peridigm `src/materials/correspondence.cxx`,
//! `Peridigm_CorrespondenceMaterial.cpp`; spec §3.6.
//!
//! | symbol | meaning |
//! |---|---|
//! | ξ | reference bond X_j − X_i, ζ = \|ξ\| |
//! | η | current bond y_j − y_i |
//! | ω | influence function ω(ζ, δ_i) of the bond |
//! | K | shape tensor Σ ω ξ⊗ξ V_j |
//! | F | deformation gradient (Σ ω η⊗ξ V_j) K⁻¹ |
//! | Ḟ | (Σ ω (v_j − v_i)⊗ξ V_j) K⁻¹, with the velocity of the state being computed |
//! | L, D, W | Ḟ F⁻¹, its symmetric and skew parts |
//! | V, R | left stretch and rotation (F = V R), integrated from I by Flanagan–Taylor |
//! | d | unrotated rate of deformation Rᵀ D R |
//! | σ̂, σ | unrotated and rotated Cauchy stress, σ = R σ̂ Rᵀ |
//! | P | first Piola–Kirchhoff stress J σ F⁻ᵀ |
//! | A | P K⁻¹, so the force state is T_ij = ω A_i ξ |
//!
//! Tensors are `[f64; 9]` in row-major order (XX, XY, XZ, YX, …, ZZ), as Peridigm stores and
//! writes them (spec §10.2), and every product below adds its terms in Peridigm's order.
//!
//! Peridigm: bond damage is not used by the kinematics or the force (spec §3.6: a hard-coded
//! `bondDamage = 0`), so a damage model changes `Damage` but not the mechanics; the same here.
//! Peridigm aborts on an exactly zero shape-tensor determinant ("at least three neighbours");
//! we reject a family whose bonds do not span three dimensions at setup
//! ([`first_singular_shape_tensor`]), with a relative tolerance, so a nearly planar family is
//! reported rather than turned into huge or NaN forces. Peridigm's rotation increment
//! Q = I + sin(ΔtΩ)/Ω Ω − (1 − cos(ΔtΩ))/Ω² Ω² has the opposite sign of Rodrigues' second-order
//! term, so R drifts from orthogonality by about (ΔtΩ)² per step; kept, because the gold files
//! are written with it (the 60° rotation test measures it).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondFamily, NO_REVERSE};
use components::point::{Kinematics, PointData};
use components::thermal::Temperatures;
use components::time::SimTime;
use rayon::prelude::*;

use super::{BlockMaterials, MaterialModel};
use crate::influence::BondInfluence;
use crate::par;
use crate::status::RunStatus;

/// A 3×3 tensor in row-major order.
pub type Tensor = [f64; 9];

/// The identity tensor.
pub const IDENTITY: Tensor = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

/// The zero tensor.
pub const ZERO: Tensor = [0.0; 9];

/// Relative size below which det K counts as zero: |det K| ≤ 1e-12 (tr K / 3)³. A family whose
/// bonds lie in a plane or on a line has det K = 0 in exact arithmetic; rounding leaves it at
/// about 1e-16 of the scale, far below this, while any family spanning three dimensions with a
/// reasonable aspect ratio is many orders above it.
pub const SINGULAR_SHAPE_TOLERANCE: f64 = 1.0e-12;

/// a·b (Peridigm `MatrixMultiply(false, false, …)`).
#[inline]
pub fn mul(a: &Tensor, b: &Tensor) -> Tensor {
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
        }
    }
    r
}

/// a·bᵀ (Peridigm `MatrixMultiply(false, true, …)`).
#[inline]
pub fn mul_transpose_right(a: &Tensor, b: &Tensor) -> Tensor {
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[3 * i + j] =
                a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1] + a[3 * i + 2] * b[3 * j + 2];
        }
    }
    r
}

/// aᵀ·b (Peridigm `MatrixMultiply(true, false, …)`).
#[inline]
pub fn mul_transpose_left(a: &Tensor, b: &Tensor) -> Tensor {
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
        }
    }
    r
}

/// a·v.
#[inline]
pub fn mul_vec(a: &Tensor, v: DVec3) -> DVec3 {
    DVec3::new(
        a[0] * v.x + a[1] * v.y + a[2] * v.z,
        a[3] * v.x + a[4] * v.y + a[5] * v.z,
        a[6] * v.x + a[7] * v.y + a[8] * v.z,
    )
}

/// The inverse by cofactors and the determinant, or `None` when the determinant is exactly
/// zero (Peridigm `Invert3by3Matrix`, whose minors and signs this follows term by term).
pub fn invert(m: &Tensor) -> Option<(Tensor, f64)> {
    let minor0 = m[4] * m[8] - m[5] * m[7];
    let minor1 = m[3] * m[8] - m[5] * m[6];
    let minor2 = m[3] * m[7] - m[4] * m[6];
    let minor3 = m[1] * m[8] - m[2] * m[7];
    let minor4 = m[0] * m[8] - m[6] * m[2];
    let minor5 = m[0] * m[7] - m[1] * m[6];
    let minor6 = m[1] * m[5] - m[2] * m[4];
    let minor7 = m[0] * m[5] - m[2] * m[3];
    let minor8 = m[0] * m[4] - m[1] * m[3];
    let det = m[0] * minor0 - m[1] * minor1 + m[2] * minor2;
    if det == 0.0 {
        return None;
    }
    Some((
        [
            minor0 / det,
            -minor3 / det,
            minor6 / det,
            -minor1 / det,
            minor4 / det,
            -minor7 / det,
            minor2 / det,
            -minor5 / det,
            minor8 / det,
        ],
        det,
    ))
}

/// Adds `w · a⊗b` to `sum`, each entry as (w·a_r)·b_c like Peridigm's loops.
#[inline]
pub(crate) fn add_outer(sum: &mut Tensor, w: f64, a: DVec3, b: DVec3) {
    let wa = [w * a.x, w * a.y, w * a.z];
    let b = [b.x, b.y, b.z];
    for r in 0..3 {
        for c in 0..3 {
            sum[3 * r + c] += wa[r] * b[c];
        }
    }
}

/// The shape tensor K_i = Σ ω ξ⊗ξ V_j of point `i`.
pub fn shape_tensor(
    bonds: &BondFamily,
    omega: &[f64],
    x: &[DVec3],
    volume: &[f64],
    i: usize,
) -> Tensor {
    let mut k = ZERO;
    for b in bonds.range(i) {
        let j = bonds.neighbors[b] as usize;
        let xi = x[j] - x[i];
        add_outer(&mut k, omega[b] * volume[j], xi, xi);
    }
    k
}

/// Σ ω (w_j − w_i)⊗ξ V_j of point `i` for a point field `w`: with w = y the first factor of F,
/// with w = v the first factor of Ḟ.
pub fn gradient_sum(
    bonds: &BondFamily,
    omega: &[f64],
    x: &[DVec3],
    w: &[DVec3],
    volume: &[f64],
    i: usize,
) -> Tensor {
    let mut s = ZERO;
    for b in bonds.range(i) {
        let j = bonds.neighbors[b] as usize;
        add_outer(&mut s, omega[b] * volume[j], w[j] - w[i], x[j] - x[i]);
    }
    s
}

/// K⁻¹ of point `i` when its bonds span three dimensions (see [`SINGULAR_SHAPE_TOLERANCE`]).
pub fn shape_tensor_inverse(k: &Tensor) -> Option<Tensor> {
    let scale = (k[0] + k[4] + k[8]) / 3.0;
    let (inv, det) = invert(k)?;
    let limit = SINGULAR_SHAPE_TOLERANCE * scale * scale * scale;
    if !det.is_finite() || det.abs() <= limit || limit.is_nan() {
        return None;
    }
    Some(inv)
}

/// The first point for which `selected` holds whose family has a singular shape tensor (fewer
/// than three bonds, or bonds that are collinear or coplanar), with its number of bonds.
pub fn first_singular_shape_tensor(
    bonds: &BondFamily,
    omega: &[f64],
    x: &[DVec3],
    volume: &[f64],
    selected: impl Fn(usize) -> bool + Sync,
) -> Option<(usize, usize)> {
    (0..bonds.n_points())
        .into_par_iter()
        .filter(|&i| selected(i))
        .find_first(|&i| shape_tensor_inverse(&shape_tensor(bonds, omega, x, volume, i)).is_none())
        .map(|i| (i, bonds.count(i)))
}

/// F_i = (Σ ω η⊗ξ V_j) K⁻¹ for every point (Peridigm
/// `computeShapeTensorInverseAndApproximateDeformationGradient`, used by its
/// `Deformation_Gradient` compute class for every material). A point whose family has a
/// singular shape tensor gets F = 0, as Peridigm's zeroed inverse gives.
pub fn deformation_gradients(
    bonds: &BondFamily,
    omega: &[f64],
    x: &[DVec3],
    y: &[DVec3],
    volume: &[f64],
) -> Vec<Tensor> {
    let mut f = vec![ZERO; x.len()];
    par::fill_per_point(&mut f, |i| {
        match shape_tensor_inverse(&shape_tensor(bonds, omega, x, volume, i)) {
            Some(k_inv) => mul(&gradient_sum(bonds, omega, x, y, volume, i), &k_inv),
            None => ZERO,
        }
    });
    f
}

/// One Flanagan–Taylor increment (spec §3.6 step 5; Flanagan & Taylor 1987 eqs. 10–44).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarIncrement {
    /// V_{n+1} = V_n + Δt (L V_n − V_n Ω).
    pub left_stretch: Tensor,
    /// R_{n+1} = Q R_n.
    pub rotation: Tensor,
    /// d = R_{n+1}ᵀ D R_{n+1}.
    pub unrotated_rate_of_deformation: Tensor,
}

/// Advances V and R over Δt with velocity gradient L (Peridigm
/// `computeUnrotatedRateOfDeformationAndRotationTensor`, term by term).
pub fn flanagan_taylor(l: &Tensor, v_n: &Tensor, r_n: &Tensor, dt: f64) -> PolarIncrement {
    let d = [
        l[0],
        0.5 * (l[1] + l[3]),
        0.5 * (l[2] + l[6]),
        0.5 * (l[1] + l[3]),
        l[4],
        0.5 * (l[5] + l[7]),
        0.5 * (l[2] + l[6]),
        0.5 * (l[5] + l[7]),
        l[8],
    ];
    let w12 = 0.5 * (l[1] - l[3]);
    let w13 = 0.5 * (l[2] - l[6]);
    let w23 = 0.5 * (l[5] - l[7]);
    let spin = [0.0, w12, w13, -w12, 0.0, w23, -w13, -w23, 0.0];
    let v = v_n;
    // z_i = ε_ikj D_jm V_mk (F&T eq. 13), expanded.
    let z = [
        -v[2] * d[3] - v[5] * d[4] - v[8] * d[5] + v[1] * d[6] + v[4] * d[7] + v[7] * d[8],
        v[2] * d[0] + v[5] * d[1] + v[8] * d[2] - v[0] * d[6] - v[3] * d[7] - v[6] * d[8],
        -v[1] * d[0] - v[4] * d[1] - v[7] * d[2] + v[0] * d[3] + v[3] * d[4] + v[6] * d[5],
    ];
    // w_i = −½ ε_ijk W_jk (eq. 11).
    let w = [
        0.5 * (spin[7] - spin[5]),
        0.5 * (spin[2] - spin[6]),
        0.5 * (spin[3] - spin[1]),
    ];
    let tr = v[0] + v[4] + v[8];
    let temp = [
        tr - v[0],
        -v[1],
        -v[2],
        -v[3],
        tr - v[4],
        -v[5],
        -v[6],
        -v[7],
        tr - v[8],
    ];
    // Peridigm leaves the inverse zero when tr(V) I − V is singular (it never is for a
    // stretch near I).
    let t_inv = invert(&temp).map(|(m, _)| m).unwrap_or(ZERO);
    // ω = w + (tr V I − V)⁻¹ z (eq. 12).
    let om = [
        w[0] + t_inv[0] * z[0] + t_inv[1] * z[1] + t_inv[2] * z[2],
        w[1] + t_inv[3] * z[0] + t_inv[4] * z[1] + t_inv[5] * z[2],
        w[2] + t_inv[6] * z[0] + t_inv[7] * z[1] + t_inv[8] * z[2],
    ];
    // Ω_ij = ε_ikj ω_k (eq. 10).
    let omega_t = [0.0, -om[2], om[1], om[2], 0.0, -om[0], -om[1], om[0], 0.0];
    let omega_sq = om[0] * om[0] + om[1] * om[1] + om[2] * om[2];
    let q = if omega_sq > 1.0e-30 {
        // Q = I + sin(ΔtΩ)/Ω Ω − (1 − cos(ΔtΩ))/Ω² Ω² (eq. 44).
        let omega_abs = omega_sq.sqrt();
        let s1 = (dt * omega_abs).sin() / omega_abs;
        let s2 = -(1.0 - (dt * omega_abs).cos()) / omega_sq;
        let o2 = mul(&omega_t, &omega_t);
        let mut q = [0.0; 9];
        for k in 0..9 {
            q[k] = IDENTITY[k] + s1 * omega_t[k] + s2 * o2[k];
        }
        q
    } else {
        IDENTITY
    };
    let rotation = mul(&q, r_n);
    let lv = mul(l, v);
    let vo = mul(v, &omega_t);
    let mut left_stretch = [0.0; 9];
    for k in 0..9 {
        left_stretch[k] = v[k] + dt * (lv[k] - vo[k]);
    }
    let dr = mul(&d, &rotation);
    PolarIncrement {
        left_stretch,
        rotation,
        unrotated_rate_of_deformation: mul_transpose_left(&rotation, &dr),
    }
}

/// The constitutive update a correspondence model supplies: σ̂_{n+1} from σ̂_n and d over Δt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressUpdate {
    /// Unrotated Cauchy stress σ̂_{n+1}.
    pub stress: Tensor,
    /// von Mises stress of σ̂_{n+1} (models without plasticity report 0: Peridigm has no field).
    pub von_mises: f64,
    /// Equivalent plastic strain ε̄ᵖ_{n+1}.
    pub equivalent_plastic_strain: f64,
}

/// Which constitutive update a correspondence block uses, with its own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CorrespondenceLaw {
    /// `Elastic Correspondence` (spec §3.6), with its optional thermal expansion.
    Elastic(super::elastic_correspondence::ElasticCorrespondenceParams),
    /// `Elastic Plastic Correspondence` (spec §3.7).
    ElasticPlastic(super::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams),
    /// `Isotropic Hardening Correspondence` (spec §3.8).
    IsotropicHardening(
        super::isotropic_hardening_correspondence::IsotropicHardeningCorrespondenceParams,
    ),
    /// `Viscoplastic Needleman Correspondence` (Peridigm
    /// `viscoplastic_needleman_correspondence.cxx`).
    ViscoplasticNeedleman(
        super::viscoplastic_needleman_correspondence::ViscoplasticNeedlemanCorrespondenceParams,
    ),
    /// `User Correspondence` (DLR's fork): a user routine, called by
    /// `user_correspondence::compute_stress_user_correspondence`.
    User(super::user_correspondence::UserCorrespondenceParams),
    /// `Linear Elastic Correspondence` (DLR fork): a total anisotropic law on F, handled by
    /// [`evaluate_point`] without the polar decomposition.
    LinearElastic(super::linear_elastic_correspondence::LinearElasticCorrespondenceParams),
}

/// Constants of one correspondence block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrespondenceParams {
    /// Bulk modulus K.
    pub bulk_modulus: f64,
    /// Shear modulus G.
    pub shear_modulus: f64,
    /// `Hourglass Coefficient` C_hg (required, no default: spec §3.6).
    pub hourglass_coefficient: f64,
    /// The DLR fork's `State Based` or `Global Stiffness` stabilisation of a model other than
    /// `Linear Elastic Correspondence` (`None`: the hourglass force of `hourglass_coefficient`).
    pub stabilization: Option<super::correspondence_stabilization::ForkStabilization>,
    /// The constitutive update.
    pub law: CorrespondenceLaw,
}

impl CorrespondenceParams {
    /// The deck name of the model.
    pub fn model_name(&self) -> &'static str {
        match self.law {
            CorrespondenceLaw::Elastic(_) => "Elastic Correspondence",
            CorrespondenceLaw::ElasticPlastic(_) => "Elastic Plastic Correspondence",
            CorrespondenceLaw::IsotropicHardening(_) => "Isotropic Hardening Correspondence",
            CorrespondenceLaw::ViscoplasticNeedleman(_) => "Viscoplastic Needleman Correspondence",
            CorrespondenceLaw::User(_) => "User Correspondence",
            CorrespondenceLaw::LinearElastic(_) => "Linear Elastic Correspondence",
        }
    }

    /// Whether the model has `Von_Mises_Stress` and `Equivalent_Plastic_Strain`.
    pub fn is_plastic(&self) -> bool {
        !matches!(
            self.law,
            CorrespondenceLaw::Elastic(_)
                | CorrespondenceLaw::User(_)
                | CorrespondenceLaw::LinearElastic(_)
        )
    }

    /// σ̂_{n+1} for unrotated rate of deformation `d` over `dt` at reference position `x`, with
    /// temperature changes `[ΔT_n, ΔT_{n+1}]` (read by the elastic law only: Peridigm's other
    /// correspondence models have no thermal strain).
    pub fn update_stress(
        &self,
        d: &Tensor,
        dt: f64,
        stress_n: &Tensor,
        eqps_n: f64,
        x: DVec3,
        delta_temperature: [f64; 2],
    ) -> StressUpdate {
        let (k, g) = (self.bulk_modulus, self.shear_modulus);
        match &self.law {
            CorrespondenceLaw::Elastic(p) => StressUpdate {
                stress: super::elastic_correspondence::update_stress(
                    k,
                    g,
                    d,
                    dt,
                    stress_n,
                    p.thermal_strain_increment(delta_temperature),
                ),
                von_mises: 0.0,
                equivalent_plastic_strain: eqps_n,
            },
            CorrespondenceLaw::ElasticPlastic(p) => p.update_stress(k, g, d, dt, stress_n, eqps_n),
            CorrespondenceLaw::IsotropicHardening(p) => {
                p.update_stress(k, g, d, dt, stress_n, eqps_n, x)
            }
            CorrespondenceLaw::ViscoplasticNeedleman(p) => {
                p.update_stress(k, g, d, dt, stress_n, eqps_n, x)
            }
            // The user routine needs per-point state this signature does not carry (its
            // state variables, F_n, the point's index); `compute_stress_user_correspondence`
            // calls it right after this evaluation and replaces σ̂_n kept here.
            CorrespondenceLaw::User(_) => StressUpdate {
                stress: *stress_n,
                von_mises: 0.0,
                equivalent_plastic_strain: eqps_n,
            },
            // A total law on F: `evaluate_point` computes it and never calls this; the rate
            // form here is its small-strain tangent, C : (d Δt) added to σ̂_n.
            CorrespondenceLaw::LinearElastic(p) => {
                let mut e = [0.0; 9];
                for (v, r) in e.iter_mut().zip(d) {
                    *v = dt * r;
                }
                let mut f = IDENTITY;
                for (v, de) in f.iter_mut().zip(&e) {
                    *v += de;
                }
                let inc = p.stress(&f, None);
                let mut stress = *stress_n;
                for (s, i) in stress.iter_mut().zip(&inc) {
                    *s += i;
                }
                StressUpdate {
                    stress,
                    von_mises: 0.0,
                    equivalent_plastic_strain: eqps_n,
                }
            }
        }
    }

    /// Hourglass constant C_i = 18 C_hg K/(π δ_i⁴) for horizon δ_i (spec §3.6 step 9).
    pub fn hourglass_constant(&self, horizon: f64) -> f64 {
        let first = 18.0 * self.hourglass_coefficient * self.bulk_modulus / std::f64::consts::PI;
        first / (horizon * horizon * horizon * horizon)
    }
}

/// The correspondence parameters of `block`, if its material is a correspondence model.
pub fn params_of(mats: &BlockMaterials, block: u32) -> Option<&CorrespondenceParams> {
    match &mats.0[block as usize] {
        MaterialModel::Correspondence(p) => Some(p),
        _ => None,
    }
}

/// Per-point state of a correspondence point, N and NP1 where Peridigm keeps two steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrespondencePoint {
    /// K⁻¹ (constant).
    pub shape_tensor_inverse: Tensor,
    /// V at N and NP1.
    pub left_stretch: [Tensor; 2],
    /// R at N and NP1.
    pub rotation: [Tensor; 2],
    /// d of the last evaluation.
    pub unrotated_rate_of_deformation: Tensor,
    /// σ̂ at N and NP1.
    pub unrotated_cauchy_stress: [Tensor; 2],
    /// σ at N and NP1.
    pub cauchy_stress: [Tensor; 2],
    /// von Mises stress at N and NP1.
    pub von_mises_stress: [f64; 2],
    /// ε̄ᵖ at N and NP1.
    pub equivalent_plastic_strain: [f64; 2],
    /// `Temperature_Change` ΔT at N and NP1: NP1 is the value the last evaluation read, N the
    /// one of the last accepted step (Peridigm's two-step field, which the thermal strain
    /// increment of `Elastic Correspondence` reads).
    pub temperature_change: [f64; 2],
    /// R of the point's `Local_Angles` for `Linear Elastic Correspondence` (`None` where the
    /// angles are zero: the fork then skips the rotation).
    pub material_rotation: Option<Tensor>,
}

impl CorrespondencePoint {
    /// The rate update of the point from its velocity gradient `l` over `dt`, as Peridigm's
    /// bond-associated and hypoelastic models make it for their point outputs
    /// (`computeNodeLevelUnrotatedRateOfDeformationAndRotationTensor`, the model's stress
    /// update, `rotateCauchyStress`): V, R and d by Flanagan–Taylor from state N, σ̂ and the
    /// plastic values by `update(d, dt, σ̂_N, ε̄ᵖ_N)`, then σ = R σ̂ Rᵀ, all at NP1.
    pub fn advance_from_velocity_gradient(
        &mut self,
        l: &Tensor,
        dt: f64,
        update: impl FnOnce(&Tensor, f64, &Tensor, f64) -> StressUpdate,
    ) {
        let inc = flanagan_taylor(l, &self.left_stretch[N], &self.rotation[N], dt);
        self.left_stretch[NP1] = inc.left_stretch;
        self.rotation[NP1] = inc.rotation;
        self.unrotated_rate_of_deformation = inc.unrotated_rate_of_deformation;
        let u = update(
            &inc.unrotated_rate_of_deformation,
            dt,
            &self.unrotated_cauchy_stress[N],
            self.equivalent_plastic_strain[N],
        );
        self.unrotated_cauchy_stress[NP1] = u.stress;
        self.von_mises_stress[NP1] = u.von_mises;
        self.equivalent_plastic_strain[NP1] = u.equivalent_plastic_strain;
        let r = &inc.rotation;
        self.cauchy_stress[NP1] = mul(r, &mul_transpose_right(&u.stress, r));
    }
}

/// Index of state N in the two-step arrays.
pub const N: usize = 0;
/// Index of state NP1 in the two-step arrays.
pub const NP1: usize = 1;

impl Default for CorrespondencePoint {
    /// Peridigm's initial state: V = R = I, everything else zero.
    fn default() -> Self {
        CorrespondencePoint {
            shape_tensor_inverse: ZERO,
            left_stretch: [IDENTITY; 2],
            rotation: [IDENTITY; 2],
            unrotated_rate_of_deformation: ZERO,
            unrotated_cauchy_stress: [ZERO; 2],
            cauchy_stress: [ZERO; 2],
            von_mises_stress: [0.0; 2],
            equivalent_plastic_strain: [0.0; 2],
            temperature_change: [0.0; 2],
            material_rotation: None,
        }
    }
}

/// The state of every point (default values on points of other materials).
#[derive(Resource, Debug, Default, Clone)]
pub struct CorrespondenceState {
    /// Per-point tensors and scalars.
    pub points: Vec<CorrespondencePoint>,
    /// F of the last evaluation (zero on other materials' points).
    pub deformation_gradient: Vec<Tensor>,
    /// A_i = P_i K_i⁻¹ of the last evaluation, so T_ij = ω A_i ξ (zero elsewhere).
    pub force_tensor: Vec<Tensor>,
    /// Hourglass constant C_i (zero on other materials' points).
    pub hourglass_constant: Vec<f64>,
    /// C_hg H_i of the fork's `Global Stiffness` or `State Based` stabilisation (zero
    /// elsewhere; empty when no block uses one): the bond force gains ω H_i (η − F_i ξ).
    pub global_stiffness: Vec<Tensor>,
    /// Whether any block uses a correspondence model (nothing to do otherwise).
    pub active: bool,
    /// First point whose deformation gradient could not be inverted, already reported.
    pub singular_reported: bool,
}

impl CorrespondenceState {
    /// Accept the step where the output is written *after* acceptance (our Verlet step, whose
    /// `AcceptStep` set precedes the frame): N ← NP1, so the frame shows the new state, as
    /// Peridigm's Verlet frame (written before its swap) does.
    pub fn accept_step(&mut self) {
        if !self.active {
            return;
        }
        self.points.par_iter_mut().for_each(|p| {
            p.left_stretch[N] = p.left_stretch[NP1];
            p.rotation[N] = p.rotation[NP1];
            p.unrotated_cauchy_stress[N] = p.unrotated_cauchy_stress[NP1];
            p.cauchy_stress[N] = p.cauchy_stress[NP1];
            p.von_mises_stress[N] = p.von_mises_stress[NP1];
            p.equivalent_plastic_strain[N] = p.equivalent_plastic_strain[NP1];
            p.temperature_change[N] = p.temperature_change[NP1];
        });
    }

    /// Accept the step where the output was written *before* acceptance (the quasi-static and
    /// implicit solvers, as in Peridigm): N ↔ NP1, a swap as Peridigm's
    /// `DataManager::updateState` does (spec §7.2). Every evaluation rewrites all NP1 values
    /// of a correspondence point, so the swap only shows in a frame written before the next
    /// evaluation (the first frame of a second solver), which then holds the previous N, as
    /// in the PredictorFromPreviousSolver golds.
    pub fn swap_step(&mut self) {
        if !self.active {
            return;
        }
        self.points.par_iter_mut().for_each(|p| {
            p.left_stretch.swap(N, NP1);
            p.rotation.swap(N, NP1);
            p.unrotated_cauchy_stress.swap(N, NP1);
            p.cauchy_stress.swap(N, NP1);
            p.von_mises_stress.swap(N, NP1);
            p.equivalent_plastic_strain.swap(N, NP1);
            p.temperature_change.swap(N, NP1);
        });
    }
}

/// Initialisation (Peridigm `CorrespondenceMaterial::initialize`): V = R = I, K⁻¹ and F on the
/// reference configuration, hourglass constants. Families are checked at setup, so a singular
/// shape tensor cannot occur here.
pub fn initialize_correspondence(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    omega: Res<BondInfluence>,
    mats: Res<BlockMaterials>,
    orientation: Option<Res<components::orientation::PointOrientation>>,
    mut state: ResMut<CorrespondenceState>,
) {
    let n = points.len();
    let active = (0..n).any(|i| params_of(&mats, points.block[i]).is_some());
    *state = CorrespondenceState {
        active,
        ..Default::default()
    };
    if !active {
        return;
    }
    state.points = vec![CorrespondencePoint::default(); n];
    state.deformation_gradient = vec![ZERO; n];
    state.force_tensor = vec![ZERO; n];
    state.hourglass_constant = vec![0.0; n];
    let x = &points.reference;
    let state = &mut *state;
    state
        .points
        .par_iter_mut()
        .zip(state.deformation_gradient.par_iter_mut())
        .zip(state.hourglass_constant.par_iter_mut())
        .enumerate()
        .for_each(|(i, ((p, f), c))| {
            let Some(params) = params_of(&mats, points.block[i]) else {
                return;
            };
            // A point without a family only occurs as the outer ghost layer of a distributed
            // run (docs/MPI.md): nothing reads its state (a built model's correspondence
            // points all have invertible shape tensors).
            if bonds.range(i).is_empty() {
                return;
            }
            let k = shape_tensor(&bonds, &omega.0, x, &points.volume, i);
            let k_inv = shape_tensor_inverse(&k)
                .expect("invariant: shape tensors are checked when the model is built");
            p.shape_tensor_inverse = k_inv;
            *f = mul(
                &gradient_sum(&bonds, &omega.0, x, &kin.current, &points.volume, i),
                &k_inv,
            );
            *c = params.hourglass_constant(points.horizon[i]);
            if let CorrespondenceLaw::LinearElastic(_) = params.law {
                let angles = orientation.as_ref().map_or([0.0; 3], |o| o.angles_of(i));
                p.material_rotation =
                    (angles != [0.0; 3]).then(|| components::orientation::rotation_matrix(angles));
            }
        });
    // The fork's `Global Stiffness` / `State Based` stabilisation: C_hg H_i from K⁻¹ and the
    // (rotated) stiffness (fork `createHourglassStiffness`), constant over the run.
    let any_global = (0..n).any(|i| {
        params_of(&mats, points.block[i])
            .is_some_and(super::correspondence_stabilization::has_hourglass_stiffness)
    });
    if any_global {
        let mut h = vec![ZERO; n];
        par::fill_per_point(&mut h, |i| match params_of(&mats, points.block[i]) {
            Some(params) => {
                let p = &state.points[i];
                super::correspondence_stabilization::point_hourglass_stiffness(
                    params,
                    &p.shape_tensor_inverse,
                    p.material_rotation.as_ref(),
                    points.horizon[i],
                )
            }
            _ => ZERO,
        });
        state.global_stiffness = h;
    }
}

/// The reference data of the bond families a correspondence evaluation reads.
#[derive(Clone, Copy)]
pub struct Family<'a> {
    /// Bond families.
    pub bonds: &'a BondFamily,
    /// ω of every bond.
    pub omega: &'a [f64],
    /// Reference positions X.
    pub x: &'a [DVec3],
    /// Volumes V.
    pub volume: &'a [f64],
}

/// One evaluation of point `i` (spec §3.6 steps 2–8): updates the NP1 state of `p` from its
/// N state and returns (F, A = P K⁻¹), or `None` when F cannot be inverted. `y` and `v` are
/// the current positions and velocities of all points, `delta_temperature` the point's
/// current `Temperature_Change` (its NP1 value).
#[expect(
    clippy::too_many_arguments,
    reason = "the state one point's evaluation reads, each named"
)]
pub fn evaluate_point(
    params: &CorrespondenceParams,
    family: &Family,
    y: &[DVec3],
    v: &[DVec3],
    dt: f64,
    i: usize,
    delta_temperature: f64,
    p: &mut CorrespondencePoint,
) -> Option<(Tensor, Tensor)> {
    let Family {
        bonds,
        omega,
        x,
        volume,
    } = *family;
    let k_inv = p.shape_tensor_inverse;
    let f = mul(&gradient_sum(bonds, omega, x, y, volume, i), &k_inv);
    if let CorrespondenceLaw::LinearElastic(lp) = &params.law {
        // DLR fork: no polar decomposition (`nonLin` false), the total law on F is the Cauchy
        // stress of P = J σ F⁻ᵀ (`Peridigm_CorrespondenceMaterial.cpp`, `computeForcesAndStresses`).
        let (f_inv, jacobian) = invert(&f)?;
        let sigma = lp.stress(&f, p.material_rotation.as_ref());
        p.unrotated_cauchy_stress[NP1] = sigma;
        p.cauchy_stress[NP1] = sigma;
        p.temperature_change[NP1] = delta_temperature;
        let mut piola = mul_transpose_right(&sigma, &f_inv);
        for c in &mut piola {
            *c *= jacobian;
        }
        return Some((f, mul(&piola, &k_inv)));
    }
    let f_dot = mul(&gradient_sum(bonds, omega, x, v, volume, i), &k_inv);
    evaluate_rate_form(params, &f, &f_dot, dt, x[i], delta_temperature, p).map(|a| (f, a))
}

/// Steps 4–8 of [`evaluate_point`] for a rate-form law (every law but `Linear Elastic
/// Correspondence`) from F and Ḟ: L = Ḟ F⁻¹, Flanagan–Taylor, the stress update, σ and
/// A = (J σ F⁻ᵀ) K⁻¹ (returned, `None` when F cannot be inverted), updating the NP1 state of
/// `p` at reference position `x_i`. The per-owner tangent (`solver::tangent_correspondence`)
/// differentiates this map.
pub fn evaluate_rate_form(
    params: &CorrespondenceParams,
    f: &Tensor,
    f_dot: &Tensor,
    dt: f64,
    x_i: DVec3,
    delta_temperature: f64,
    p: &mut CorrespondencePoint,
) -> Option<Tensor> {
    let k_inv = p.shape_tensor_inverse;
    let (f_inv, jacobian) = invert(f)?;
    let l = mul(f_dot, &f_inv);
    let inc = flanagan_taylor(&l, &p.left_stretch[N], &p.rotation[N], dt);
    p.left_stretch[NP1] = inc.left_stretch;
    p.rotation[NP1] = inc.rotation;
    p.unrotated_rate_of_deformation = inc.unrotated_rate_of_deformation;
    p.temperature_change[NP1] = delta_temperature;
    let update = params.update_stress(
        &inc.unrotated_rate_of_deformation,
        dt,
        &p.unrotated_cauchy_stress[N],
        p.equivalent_plastic_strain[N],
        x_i,
        p.temperature_change,
    );
    p.unrotated_cauchy_stress[NP1] = update.stress;
    p.von_mises_stress[NP1] = update.von_mises;
    p.equivalent_plastic_strain[NP1] = update.equivalent_plastic_strain;
    let r = &inc.rotation;
    p.cauchy_stress[NP1] = mul(r, &mul_transpose_right(&update.stress, r));
    // P = J σ F⁻ᵀ, scaled after the product as Peridigm's MatrixMultiply does.
    let mut piola = mul_transpose_right(&p.cauchy_stress[NP1], &f_inv);
    for c in &mut piola {
        *c *= jacobian;
    }
    Some(mul(&piola, &k_inv))
}

/// Model evaluation, per point: F, Ḟ, L, the Flanagan–Taylor increment, the model's stress
/// update, σ = R σ̂ Rᵀ and A = (J σ F⁻ᵀ) K⁻¹ (spec §3.6 steps 2–8). The force itself is
/// gathered by [`assemble_correspondence_force`].
#[expect(
    clippy::too_many_arguments,
    reason = "a system names every resource it reads and writes"
)]
pub fn compute_force_correspondence(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    omega: Res<BondInfluence>,
    mats: Res<BlockMaterials>,
    time: Res<SimTime>,
    temperatures: Res<Temperatures>,
    mut state: ResMut<CorrespondenceState>,
    mut status: ResMut<RunStatus>,
) {
    if !state.active {
        return;
    }
    let dt = time.dt;
    let x = &points.reference;
    let st = &mut *state;
    st.points
        .par_iter_mut()
        .zip(st.deformation_gradient.par_iter_mut())
        .zip(st.force_tensor.par_iter_mut())
        .enumerate()
        .for_each(|(i, ((p, f), a))| {
            let Some(params) = params_of(&mats, points.block[i]) else {
                return;
            };
            // The outer ghost layer of a distributed run (see `initialize_correspondence`).
            if bonds.range(i).is_empty() {
                return;
            }
            let family = Family {
                bonds: &bonds,
                omega: &omega.0,
                x,
                volume: &points.volume,
            };
            // `Temperatures` is sized to the model's points, or empty without thermal fields.
            let delta_temperature = temperatures.change.get(i).copied().unwrap_or(0.0);
            match evaluate_point(
                params,
                &family,
                &kin.current,
                &kin.velocity,
                dt,
                i,
                delta_temperature,
                p,
            ) {
                Some((f_i, a_i)) => {
                    *f = f_i;
                    *a = a_i;
                }
                None => {
                    // An inverted or collapsed neighbourhood: the force is undefined. NaN makes
                    // check_finite stop the run at this point; the warning says why.
                    *a = [f64::NAN; 9];
                }
            }
        });
    if !st.singular_reported
        && let Some(i) = st.force_tensor.iter().position(|a| a[0].is_nan())
    {
        st.singular_reported = true;
        let xi = x[i];
        status.warnings.push(format!(
            "the deformation gradient of point {} (at {}, {}, {}) is singular at step {}: its \
             neighbourhood has collapsed or inverted, so the correspondence force is undefined",
            points.global_id[i] + 1,
            xi.x,
            xi.y,
            xi.z,
            time.step
        ));
    }
}

/// Hourglass force state T^hg of bond i → j (spec §3.6 step 9): with h = y_i + F_i ξ − y_j,
/// T = −C_i (h·η)/(ζ|η|) η. No influence function and no damage, as in Peridigm.
#[inline]
fn hourglass_term(c: f64, f_i: &Tensor, xi: DVec3, zeta: f64, y_i: DVec3, y_j: DVec3) -> DVec3 {
    let eta = y_j - y_i;
    let expected = y_i + mul_vec(f_i, xi);
    let h = expected - y_j;
    let dot = -(h.x * eta.x + h.y * eta.y + h.z * eta.z);
    let magnitude = c * (dot / zeta) * (1.0 / eta.length());
    magnitude * eta
}

/// Sum over point `i`'s bonds in the order serial Peridigm scatters them: owners k < i (their
/// bonds to i), then i's own bonds, then owners k > i. `own(b, j)` is the term of i's bond b to
/// j, `other(b, k)` the term i receives from bond b held by k.
pub(crate) fn sum_in_scatter_order(
    bonds: &BondFamily,
    i: usize,
    own: impl Fn(usize, usize) -> DVec3,
    other: impl Fn(usize, usize) -> DVec3,
) -> DVec3 {
    let incoming = bonds.incoming(i);
    let mut next = 0;
    let mut sum = DVec3::ZERO;
    let mut add_incoming_before = |owner_limit: usize, sum: &mut DVec3| {
        while next < incoming.len() {
            let b = incoming[next] as usize;
            let k = bonds.owner(b);
            if k >= owner_limit {
                break;
            }
            *sum += other(b, k);
            next += 1;
        }
    };
    let family = bonds.range(i);
    for b in family.clone() {
        let j = bonds.neighbors[b] as usize;
        if j > i {
            break;
        }
        add_incoming_before(j, &mut sum);
        if bonds.reverse[b] != NO_REVERSE {
            sum += other(bonds.reverse[b] as usize, j);
        }
    }
    add_incoming_before(i, &mut sum);
    for b in family.clone() {
        sum += own(b, bonds.neighbors[b] as usize);
    }
    for b in family {
        let j = bonds.neighbors[b] as usize;
        if j < i {
            continue;
        }
        add_incoming_before(j, &mut sum);
        if bonds.reverse[b] != NO_REVERSE {
            sum += other(bonds.reverse[b] as usize, j);
        }
    }
    add_incoming_before(usize::MAX, &mut sum);
    sum
}

/// f_i^hg = Σ_j T^hg_ij V_j − Σ_k T^hg_ki V_k of every point (`Hourglass_Force_Density`).
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
pub fn hourglass_force_density(
    bonds: &BondFamily,
    x: &[DVec3],
    y: &[DVec3],
    volume: &[f64],
    deformation_gradient: &[Tensor],
    hourglass_constant: &[f64],
    selected: impl Fn(usize) -> bool + Sync,
    out: &mut [DVec3],
) {
    par::fill_per_point(out, |i| {
        hg_sum(
            bonds,
            x,
            y,
            volume,
            deformation_gradient,
            hourglass_constant,
            &selected,
            i,
        )
    });
}

#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
#[inline]
fn hg_sum(
    bonds: &BondFamily,
    x: &[DVec3],
    y: &[DVec3],
    volume: &[f64],
    f: &[Tensor],
    c: &[f64],
    selected: &(impl Fn(usize) -> bool + Sync),
    i: usize,
) -> DVec3 {
    sum_in_scatter_order(
        bonds,
        i,
        |b, j| {
            if !selected(i) || c[i] == 0.0 {
                return DVec3::ZERO;
            }
            let t = hourglass_term(c[i], &f[i], x[j] - x[i], bonds.length[b], y[i], y[j]);
            t * volume[j]
        },
        |b, k| {
            if !selected(k) || c[k] == 0.0 {
                return DVec3::ZERO;
            }
            let t = hourglass_term(c[k], &f[k], x[i] - x[k], bonds.length[b], y[k], y[i]);
            -(t * volume[k])
        },
    )
}

/// Adds the correspondence force densities to every point's force density: the Piola part
/// Σ_j ω A_i ξ V_j − Σ_k ω A_k ξ_ki V_k, then the hourglass part (Peridigm sums the two vectors
/// after both are assembled). Points of other materials receive the forces of their
/// correspondence neighbours.
pub fn assemble_correspondence_force(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    omega: Res<BondInfluence>,
    mats: Res<BlockMaterials>,
    state: Res<CorrespondenceState>,
    mut kin: ResMut<Kinematics>,
) {
    if !state.active {
        return;
    }
    let selected = |i: usize| params_of(&mats, points.block[i]).is_some();
    let kin = &mut *kin;
    let x = &points.reference;
    let (y, f_out) = (&kin.current, &mut kin.force_density);
    let volume = &points.volume;
    let a = &state.force_tensor;
    let w = &omega.0;
    let fg = &state.deformation_gradient;
    let gs = &state.global_stiffness;
    f_out
        .par_iter_mut()
        .with_min_len(256)
        .enumerate()
        .for_each(|(i, f_i)| {
            let piola = sum_in_scatter_order(
                &bonds,
                i,
                |b, j| {
                    if !selected(i) {
                        return DVec3::ZERO;
                    }
                    let xi = x[j] - x[i];
                    let hs = global_stiffness_term(gs, fg, i, xi, y[j] - y[i]);
                    let t = w[b] * (mul_vec(&a[i], xi) + hs);
                    t * volume[j]
                },
                |b, k| {
                    if !selected(k) {
                        return DVec3::ZERO;
                    }
                    let xi = x[i] - x[k];
                    let hs = global_stiffness_term(gs, fg, k, xi, y[i] - y[k]);
                    let t = w[b] * (mul_vec(&a[k], xi) + hs);
                    -(t * volume[k])
                },
            );
            let hg = hg_sum(
                &bonds,
                x,
                y,
                volume,
                &state.deformation_gradient,
                &state.hourglass_constant,
                &selected,
                i,
            );
            *f_i += piola + hg;
        });
}

/// C_hg H_o (η − F_o ξ) of a bond of owner `o` with reference bond `xi` and current bond `eta`
/// (DLR fork `computeCorrespondenceStabilityWanEtAlShort`, `Global Stiffness`); zero where no
/// block uses it.
#[inline]
fn global_stiffness_term(gs: &[Tensor], f: &[Tensor], o: usize, xi: DVec3, eta: DVec3) -> DVec3 {
    match gs.get(o) {
        Some(h) if *h != ZERO => mul_vec(h, eta - mul_vec(&f[o], xi)),
        _ => DVec3::ZERO,
    }
}

/// Adds to `g[b]`, for every bond b = (o → j) owned by a correspondence point o, the force
/// vector the bond carries, ω A_o ξ + T^hg (f_o receives g_b V_j and f_j receives −g_b V_o,
/// like the scalar states' t_b M_b). It depends on y and v through o's family only, so a
/// finite-difference tangent built on owner families covers the correspondence models too.
pub fn add_bond_force_vectors(
    points: &PointData,
    bonds: &BondFamily,
    omega: &[f64],
    mats: &BlockMaterials,
    state: &CorrespondenceState,
    y: &[DVec3],
    g: &mut [DVec3],
) {
    if !state.active {
        return;
    }
    let x = &points.reference;
    par::for_each_family_mut(&bonds.offsets, g, |o, g_o| {
        if params_of(mats, points.block[o]).is_none() {
            return;
        }
        let first = bonds.offsets[o];
        let (a, f, c) = (
            &state.force_tensor[o],
            &state.deformation_gradient[o],
            state.hourglass_constant[o],
        );
        for (k, g_b) in g_o.iter_mut().enumerate() {
            let b = first + k;
            let j = bonds.neighbors[b] as usize;
            let xi = x[j] - x[o];
            let hs = global_stiffness_term(
                &state.global_stiffness,
                &state.deformation_gradient,
                o,
                xi,
                y[j] - y[o],
            );
            *g_b += omega[b] * (mul_vec(a, xi) + hs);
            if c != 0.0 {
                *g_b += hourglass_term(c, f, xi, bonds.length[b], y[o], y[j]);
            }
        }
    });
}

#[cfg(test)]
mod tests;
