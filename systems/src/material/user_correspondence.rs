//! `User Correspondence` (DLR's Peridigm fork, PeriHub/Peridigm): the correspondence kinematics
//! and force of [`super::correspondence`] with the unrotated Cauchy stress computed by a user
//! routine with the Abaqus `UMAT` interface, loaded at run time ([`super::user_routine`]).
//!
//! Fork sources: `src/materials/Peridigm_UserCorrespondenceMaterial.cpp` (deck keys, state
//! variables, one call per point), `src/materials/user_material_interface_correspondence.cxx`
//! (how the arguments are filled), `src/materials/umats/CFortranInterface.f` (`UMATINT`, the
//! C-bound shim that calls `UMAT`).
//!
//! The arguments, per point and evaluation (3-D only: NDI = NSHR = 3, NTENS = 6):
//!
//! | argument | value |
//! |---|---|
//! | STRESS | σ̂_n in the fork's Voigt order (11, 22, 33, 23, 13, 12; shear as ½(σ_ij + σ_ji)); the routine returns σ̂_{n+1} |
//! | STATEV | `State_Parameter_Field_1` … `_NSTATV` at N; returned as their NP1 values |
//! | DDSDDE, DDSDDT, DRPLDE | zero on entry, read back by nobody (explicit dynamics has no use for a tangent) |
//! | SSE, SPD, SCD, RPL, DRPLDT, PNEWDT, CELENT, PREDEF, DPRED | −1, as the fork sets them (“not supported”) |
//! | STRAN | the strain accumulated from the increments below (`Strains` at N), Voigt |
//! | DSTRAN | d Δt, the unrotated rate of deformation times the step, Voigt with tensor shear ½(ε_ij + ε_ji) |
//! | TIME(1), TIME(2) | both the time of the state being computed, as the fork passes `{time, time}` |
//! | DTIME | Δt |
//! | TEMP, DTEMP | ΔT_n and ΔT_{n+1} − ΔT_n of `Temperature_Change` (0 without thermal fields) |
//! | CMNAME | the material's name in the deck, blank padded to 80 characters (fork: `UMATINT`) |
//! | PROPS, NPROPS | `Prop_1` … `Prop_N` with N = `Number of Properties` |
//! | COORDS | the reference position X |
//! | DROT | R_{n+1} − R_n (the fork passes this difference, `DIFFTENSOR`, not the increment R_{n+1}R_nᵀ) |
//! | DFGRD0, DFGRD1 | F_n and F_{n+1} |
//! | NOEL | the point's index within its block, from 0 (the fork's `iID`) |
//! | NPT, LAYER, KSPT, KSTEP, KINC | −1 |
//!
//! Tensors (DROT, DFGRD0, DFGRD1) are passed row-major, as the fork passes its C arrays, so a
//! Fortran routine reading `DFGRD1(I,J)` gets F_JI.
//!
//! Where the fork's arguments are not what its regression gold shows, the gold wins (the gold
//! is what the fork computed): the fork's current interface passes Green–Lagrange strain
//! differences as DSTRAN and leaves STRESS uninitialised, but the stress of
//! UserMaterialFortranInterface_gold.e grows by exactly 2·PROPS(1)·d Δt per step (step 1:
//! σ_yy = 39992001.59968 = 2·10¹¹ · 99980.0039992 · 2·10⁻⁹), the hypoelastic increment on the
//! previous stress. docs/FEATURES.md lists the differences.
//!
//! The routine runs on one thread, point by point in index order: a Fortran routine may keep
//! `SAVE` state, and the call order then does not depend on the thread count.
use bevy_ecs::prelude::*;
use components::bonds::BondFamily;
use components::point::PointData;
use components::time::SimTime;

use super::correspondence::{
    CorrespondenceLaw, CorrespondenceState, N, NP1, Tensor, invert, mul, mul_transpose_right,
};
use super::state::{MaterialState, Relation};
use super::user_routine::{UmatArgs, UserRoutine, fortran_name};
use super::{BlockMaterials, MaterialModel};
use crate::status::RunStatus;

/// Parameters of one `User Correspondence` material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UserCorrespondenceParams {
    /// The loaded routine.
    pub routine: &'static UserRoutine,
    /// `Prop_1` … `Prop_N`.
    pub props: &'static [f64],
    /// `Number of State Vars` (0 without).
    pub state_vars: usize,
    /// The material's name in the deck (`CMNAME`).
    pub name: &'static str,
}

/// The fork's names of the state variables, `State_Parameter_Field_1` … (its
/// `Peridigm_UserCorrespondenceMaterial.cpp`), as static strings for [`MaterialState`].
pub fn state_field_name(k: usize) -> &'static str {
    static NAMES: std::sync::Mutex<Vec<&'static str>> = std::sync::Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    while names.len() < k {
        let next = format!("State_Parameter_Field_{}", names.len() + 1);
        names.push(Box::leak(next.into_boxed_str()));
    }
    names[k - 1]
}

/// `Strains` (the accumulated STRAN), one two-step point field per component.
pub const STRAIN_FIELDS: [&str; 9] = [
    "StrainsXX",
    "StrainsXY",
    "StrainsXZ",
    "StrainsYX",
    "StrainsYY",
    "StrainsYZ",
    "StrainsZX",
    "StrainsZY",
    "StrainsZZ",
];

/// F of the last accepted step (DFGRD0), one two-step point field per component.
pub const DEFORMATION_GRADIENT_N_FIELDS: [&str; 9] = [
    "User_Deformation_Gradient_N_XX",
    "User_Deformation_Gradient_N_XY",
    "User_Deformation_Gradient_N_XZ",
    "User_Deformation_Gradient_N_YX",
    "User_Deformation_Gradient_N_YY",
    "User_Deformation_Gradient_N_YZ",
    "User_Deformation_Gradient_N_ZX",
    "User_Deformation_Gradient_N_ZY",
    "User_Deformation_Gradient_N_ZZ",
];

/// The fork's Voigt vector of a tensor (`GetVoigtNotation`): 11, 22, 33, ½(23 + 32),
/// ½(13 + 31), ½(12 + 21).
pub fn voigt(t: &Tensor) -> [f64; 6] {
    [
        t[0],
        t[4],
        t[8],
        0.5 * (t[5] + t[7]),
        0.5 * (t[2] + t[6]),
        0.5 * (t[1] + t[3]),
    ]
}

/// The symmetric tensor of a Voigt vector (the fork's `GetTensorFromVoigtNotation`).
pub fn from_voigt(v: &[f64; 6]) -> Tensor {
    [v[0], v[5], v[4], v[5], v[1], v[3], v[4], v[3], v[2]]
}

/// The user parameters of `block`, if its material is `User Correspondence`.
fn user_params(mats: &BlockMaterials, block: u32) -> Option<&UserCorrespondenceParams> {
    match &mats.0[block as usize] {
        MaterialModel::Correspondence(p) => match &p.law {
            CorrespondenceLaw::User(u) => Some(u),
            _ => None,
        },
        _ => None,
    }
}

/// Index of every point within its block (the fork's NOEL), from 0.
#[derive(Resource, Debug, Default, Clone)]
pub struct UserCorrespondencePoints {
    /// NOEL of every point (−1 on points of other materials).
    pub noel: Vec<i32>,
    /// Whether any block uses `User Correspondence`.
    pub active: bool,
}

/// Initialisation, after `initialize_correspondence`: registers the state variables,
/// `Strains` and F_n (set to the reference F, so DFGRD0 of the first step is F_0), and the
/// NOEL of every point.
pub fn initialize_user_correspondence(
    points: Res<PointData>,
    mats: Res<BlockMaterials>,
    correspondence: Res<CorrespondenceState>,
    mut state: ResMut<MaterialState>,
    mut user: ResMut<UserCorrespondencePoints>,
) {
    let n = points.len();
    let blocks_used: Vec<bool> = (0..mats.0.len())
        .map(|b| user_params(&mats, b as u32).is_some())
        .collect();
    let active = blocks_used.iter().any(|&u| u);
    *user = UserCorrespondencePoints {
        noel: Vec::new(),
        active,
    };
    if !active {
        return;
    }
    let mut next = vec![0i32; mats.0.len()];
    user.noel = points
        .block
        .iter()
        .map(|&b| {
            if blocks_used[b as usize] {
                next[b as usize] += 1;
                next[b as usize] - 1
            } else {
                -1
            }
        })
        .collect();
    let most = (0..mats.0.len())
        .filter_map(|b| user_params(&mats, b as u32).map(|u| u.state_vars))
        .max()
        .unwrap_or(0);
    for k in 1..=most {
        state.register(state_field_name(k), Relation::Point, true, n);
    }
    for name in STRAIN_FIELDS.iter().chain(&DEFORMATION_GRADIENT_N_FIELDS) {
        state.register(name, Relation::Point, true, n);
    }
    for (c, name) in DEFORMATION_GRADIENT_N_FIELDS.iter().enumerate() {
        let np1 = state.two_step_mut(name).1;
        for (i, v) in np1.iter_mut().enumerate() {
            if user.noel[i] >= 0 {
                *v = correspondence
                    .deformation_gradient
                    .get(i)
                    .map_or(0.0, |f| f[c]);
            }
        }
        // The reference F becomes state N.
        state.accept_step_of(name);
    }
}

/// Reads the N values of `names` at point `i`.
fn read_n<const K: usize>(state: &mut MaterialState, names: &[&str; K], i: usize) -> [f64; K] {
    let mut out = [0.0; K];
    for (o, name) in out.iter_mut().zip(names) {
        *o = state.two_step_mut(name).0[i];
    }
    out
}

/// Writes the NP1 values of `names` at point `i`.
fn write_np1(state: &mut MaterialState, names: &[&str], i: usize, values: &[f64]) {
    for (name, v) in names.iter().zip(values) {
        state.two_step_mut(name).1[i] = *v;
    }
}

/// The user routine's stress update, right after `compute_force_correspondence`: that system
/// has computed F, R, V and d of the step and left σ̂_n as the stress of `User Correspondence`
/// points ([`CorrespondenceLaw::User`]); this one calls the routine per point, then forms
/// σ = R σ̂ Rᵀ and A = (J σ F⁻ᵀ) K⁻¹ exactly as `evaluate_point` does for the built-in laws.
///
/// A routine that returns a NaN or infinite stress or state variable ends the run (exit 1)
/// with a message naming the library, the symbol and the point.
#[expect(
    clippy::too_many_arguments,
    reason = "a system names every resource it reads and writes"
)]
pub fn compute_stress_user_correspondence(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    mats: Res<BlockMaterials>,
    time: Res<SimTime>,
    user: Res<UserCorrespondencePoints>,
    mut correspondence: ResMut<CorrespondenceState>,
    mut state: ResMut<MaterialState>,
    mut status: ResMut<RunStatus>,
) {
    if !user.active {
        return;
    }
    let st = &mut *correspondence;
    let state = &mut *state;
    for i in 0..points.len() {
        let Some(params) = user_params(&mats, points.block[i]) else {
            continue;
        };
        // Ghost points of a distributed run, and points whose F could not be inverted
        // (already NaN, reported by `compute_force_correspondence`).
        if bonds.range(i).is_empty() || st.force_tensor[i][0].is_nan() {
            continue;
        }
        let p = &mut st.points[i];
        let f1 = st.deformation_gradient[i];
        let dt = time.dt;
        let mut increment = [0.0; 9];
        for (e, d) in increment.iter_mut().zip(&p.unrotated_rate_of_deformation) {
            *e = dt * d;
        }
        let strain_n = voigt(&read_n(state, &STRAIN_FIELDS, i));
        let statev: Vec<f64> = (1..=params.state_vars)
            .map(|k| state.two_step_mut(state_field_name(k)).0[i])
            .collect();
        let mut drot = [0.0; 9];
        for (c, d) in drot.iter_mut().enumerate() {
            *d = p.rotation[NP1][c] - p.rotation[N][c];
        }
        let x = points.reference[i];
        let dstran = voigt(&increment);
        let mut args = UmatArgs {
            stress: voigt(&p.unrotated_cauchy_stress[N]),
            statev,
            ddsdde: [0.0; 36],
            energies: [-1.0; 4],
            ddsddt: [0.0; 6],
            drplde: [0.0; 6],
            drpldt: -1.0,
            stran: strain_n,
            dstran,
            time: [time.t, time.t],
            dtime: dt,
            temp: p.temperature_change[N],
            dtemp: p.temperature_change[NP1] - p.temperature_change[N],
            predef: [-1.0; 2],
            cmname: fortran_name(params.name),
            ndi_nshr_ntens: [3, 3, 6],
            props: params.props.to_vec(),
            coords: [x.x, x.y, x.z],
            drot,
            pnewdt: -1.0,
            celent: -1.0,
            dfgrd0: read_n(state, &DEFORMATION_GRADIENT_N_FIELDS, i),
            dfgrd1: f1,
            noel: user.noel[i],
            npt_layer_kspt: [-1; 3],
            kstep: [-1; 4],
            kinc: -1,
        };
        params.routine.call(&mut args);
        let bad = args
            .stress
            .iter()
            .position(|s| !s.is_finite())
            .map(|c| format!("STRESS({})", c + 1))
            .or_else(|| {
                args.statev
                    .iter()
                    .take(params.state_vars)
                    .position(|s| !s.is_finite())
                    .map(|c| format!("STATEV({})", c + 1))
            });
        if let Some(what) = bad {
            if status.user_routine_failure.is_none() {
                status.user_routine_failure = Some(format!(
                    "step {}: the user material routine `{}` of {} returned a non-finite {what} \
                     at point {} (at {}, {}, {}; material \"{}\"); the run stops",
                    time.step,
                    params.routine.symbol,
                    params.routine.path.display(),
                    points.global_id[i] + 1,
                    x.x,
                    x.y,
                    x.z,
                    params.name
                ));
            }
            st.force_tensor[i] = [f64::NAN; 9];
            continue;
        }
        let stress = from_voigt(&args.stress);
        p.unrotated_cauchy_stress[NP1] = stress;
        let r = &p.rotation[NP1];
        p.cauchy_stress[NP1] = mul(r, &mul_transpose_right(&stress, r));
        let Some((f_inv, jacobian)) = invert(&f1) else {
            st.force_tensor[i] = [f64::NAN; 9];
            continue;
        };
        // P = J σ F⁻ᵀ, scaled after the product, as `evaluate_point` forms it.
        let mut piola = mul_transpose_right(&p.cauchy_stress[NP1], &f_inv);
        for c in &mut piola {
            *c *= jacobian;
        }
        st.force_tensor[i] = mul(&piola, &p.shape_tensor_inverse);
        for k in 1..=params.state_vars {
            state.two_step_mut(state_field_name(k)).1[i] = args.statev[k - 1];
        }
        let mut strain_np1 = [0.0; 6];
        for ((s, a), b) in strain_np1.iter_mut().zip(&strain_n).zip(&dstran) {
            *s = a + b;
        }
        write_np1(state, &STRAIN_FIELDS, i, &from_voigt(&strain_np1));
        write_np1(state, &DEFORMATION_GRADIENT_N_FIELDS, i, &f1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn voigt_round_trip_uses_the_forks_order() {
        let t = [1.0, 6.0, 5.0, 6.0, 2.0, 4.0, 5.0, 4.0, 3.0];
        assert_eq!(voigt(&t), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(from_voigt(&voigt(&t)), t);
        // An asymmetric shear pair is averaged, as the fork's GetVoigtNotation does.
        let a = [0.0, 1.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(voigt(&a)[5], 2.0);
    }

    #[test]
    fn state_field_names_are_the_forks() {
        assert_eq!(state_field_name(1), "State_Parameter_Field_1");
        assert_eq!(state_field_name(12), "State_Parameter_Field_12");
        assert!(std::ptr::eq(state_field_name(3), state_field_name(3)));
    }

    #[test]
    fn fortran_names_are_blank_padded() {
        let n = fortran_name("My User Material");
        assert_eq!(&n[..16], b"My User Material");
        assert!(n[16..].iter().all(|&b| b == b' '));
    }
}
