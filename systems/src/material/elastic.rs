//! `Elastic`: the linear peridynamic solid (LPS), an ordinary state-based model.
//!
//! Silling, Epton, Weckner, Xu & Askari 2007, "Peridynamic states and constitutive modeling",
//! doi:10.1007/s10659-007-9125-1; Peridigm `src/materials/elastic.cxx`,
//! `src/materials/material_utilities.cxx`; spec §3.1 (checked there against the gold of
//! Compression_2x1x1 bit for bit).
//!
//! | symbol | meaning |
//! |---|---|
//! | ζ | reference bond length |
//! | e | extension \|η\| − ζ |
//! | ω | influence function (`One`: ω = 1) |
//! | m_i | weighted volume Σ ω ζ² V_j (once, at initialisation, independent of damage) |
//! | θ_i | dilatation 3/m_i Σ (1−d) ω ζ e V_j |
//! | t_ij | (1−d)[ω θ (3K/m − α/3) ζ + (1−d) ω α e], α = 15G/m |
//! | W_i | ½Kθ² + ½α Σ (1−d) ω (e − θζ/3)² V_j (stored elastic energy density) |
//!
//! Peridigm: there is no surface correction; `Plane Strain`/`Plane Stress` only change the K
//! derived from (E, ν) (spec §3.0, Appendix A.10). The arithmetic below keeps Peridigm's
//! operation order so results agree with its gold files to the last bit where possible.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondFamily, BondForces};
use components::point::{Kinematics, PointData};
use components::thermal::Temperatures;

use super::{BlockMaterials, MaterialModel};
use crate::influence::BondInfluence;
use crate::par;

/// Derived constants of one `Elastic` block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticParams {
    /// Bulk modulus K.
    pub bulk_modulus: f64,
    /// Shear modulus G.
    pub shear_modulus: f64,
    /// `Thermal Expansion Coefficient` α_T (0 without thermal strain): the extension of a bond
    /// of point i is |η| − ζ − α_T ΔT_i ζ (spec §3.1).
    pub thermal_expansion: f64,
    /// `Compute Partial Stress` (default false): the block has the `Partial_Stress` field,
    /// Σ_j t M ⊗ ξ V_j (Peridigm `elastic.cxx`; `super::partial_stress`).
    pub compute_partial_stress: bool,
}

/// LPS state per point: weighted volume m (constant) and dilatation θ (NP1), zero on points
/// of other materials.
#[derive(Resource, Debug, Default, Clone)]
pub struct LpsState {
    /// Weighted volume m_i.
    pub weighted_volume: Vec<f64>,
    /// Dilatation θ_i of the state being computed.
    pub dilatation: Vec<f64>,
}

fn params_of(mats: &BlockMaterials, block: u32) -> Option<&ElasticParams> {
    match &mats.0[block as usize] {
        MaterialModel::Elastic(p) => Some(p),
        _ => None,
    }
}

/// m_i = Σ_j ω ζ² V_j for points where `selected(i)`, 0 elsewhere.
pub fn weighted_volume(
    bonds: &BondFamily,
    omega: &[f64],
    volume: &[f64],
    selected: impl Fn(usize) -> bool + Sync,
    m: &mut [f64],
) {
    par::fill_per_point(m, |i| {
        if !selected(i) {
            return 0.0;
        }
        let mut sum = 0.0;
        for b in bonds.range(i) {
            let zeta = bonds.length[b];
            sum += omega[b] * zeta * zeta * volume[bonds.neighbors[b] as usize];
        }
        sum
    });
}

/// θ_i = 3/m_i Σ_j (1−d_ij) ω ζ e V_j for points where `thermal_strain(i)` is `Some` (0 if
/// m_i = 0); other points keep their θ, which another material writes (several LPS-type models
/// share the `Dilatation` array). `thermal_strain(i)` is α_T ΔT_i (0 without thermal strain), so
/// e = |η| − ζ − α_T ΔT_i ζ (spec §3.1; Peridigm subtracts the thermal term after forming
/// |η| − ζ, and so does this).
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
pub fn dilatation(
    bonds: &BondFamily,
    omega: &[f64],
    y: &[DVec3],
    volume: &[f64],
    damage: &[f64],
    m: &[f64],
    thermal_strain: impl Fn(usize) -> Option<f64> + Sync,
    theta: &mut [f64],
) {
    par::for_each_point_mut(theta, |i, theta_i| {
        let Some(thermal) = thermal_strain(i) else {
            return;
        };
        if m[i] == 0.0 {
            *theta_i = 0.0;
            return;
        }
        let yi = y[i];
        let family = bonds.range(i);
        let mut sum = 0.0;
        // Zipped family slices: no index checks per bond but the neighbour's.
        for (((&j, &zeta), &d), &w) in bonds.neighbors[family.clone()]
            .iter()
            .zip(&bonds.length[family.clone()])
            .zip(&damage[family.clone()])
            .zip(&omega[family])
        {
            let j = j as usize;
            let e = extension(y[j] - yi, zeta, thermal);
            sum += (1.0 - d) * w * zeta * e * volume[j];
        }
        *theta_i = 3.0 * sum / m[i];
    });
}

/// e = |η| − ζ − (α_T ΔT_i) ζ, in Peridigm's operation order (`elastic.cxx`).
#[inline]
pub fn extension(eta: DVec3, zeta: f64, thermal_strain: f64) -> f64 {
    let mut e = eta.length() - zeta;
    if thermal_strain != 0.0 {
        e -= thermal_strain * zeta;
    }
    e
}

/// Scalar force state t_ij of every bond of the points where `params(i)` is `Some`;
/// `delta_t` is ΔT per point (read only where the block has thermal strain).
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
pub fn bond_force_states(
    bonds: &BondFamily,
    omega: &[f64],
    y: &[DVec3],
    damage: &[f64],
    m: &[f64],
    theta: &[f64],
    delta_t: &[f64],
    params: impl Fn(usize) -> Option<ElasticParams> + Sync,
    t: &mut [f64],
) {
    par::for_each_family_mut(&bonds.offsets, t, |i, t_i| {
        let Some(p) = params(i) else { return };
        if m[i] == 0.0 {
            t_i.fill(0.0);
            return;
        }
        let alpha = 15.0 * p.shear_modulus / m[i];
        let c_iso = theta[i] * (3.0 * p.bulk_modulus / m[i] - alpha / 3.0);
        let thermal = thermal_strain(&p, delta_t, i);
        let yi = y[i];
        let family = bonds.range(i);
        let bond_data = bonds.neighbors[family.clone()]
            .iter()
            .zip(&bonds.length[family.clone()])
            .zip(&damage[family.clone()])
            .zip(&omega[family]);
        for (t_b, (((&j, &zeta), &d), &w)) in t_i.iter_mut().zip(bond_data) {
            let e = extension(y[j as usize] - yi, zeta, thermal);
            *t_b = (1.0 - d) * (w * c_iso * zeta + (1.0 - d) * w * alpha * e);
        }
    });
}

/// W_i = ½Kθ² + ½α Σ (1−d) ω (e − θζ/3)² V_j for `Elastic` points, 0 elsewhere.
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
pub fn stored_elastic_energy_density(
    bonds: &BondFamily,
    omega: &[f64],
    y: &[DVec3],
    volume: &[f64],
    damage: &[f64],
    m: &[f64],
    theta: &[f64],
    delta_t: &[f64],
    params: impl Fn(usize) -> Option<ElasticParams> + Sync,
    w: &mut [f64],
) {
    par::fill_per_point(w, |i| {
        let Some(p) = params(i) else { return 0.0 };
        if m[i] == 0.0 {
            return 0.0;
        }
        let alpha = 15.0 * p.shear_modulus / m[i];
        let thermal = thermal_strain(&p, delta_t, i);
        let mut sum = 0.0;
        for b in bonds.range(i) {
            let j = bonds.neighbors[b] as usize;
            let zeta = bonds.length[b];
            let e = extension(y[j] - y[i], zeta, thermal);
            let ed = e - theta[i] * zeta / 3.0;
            sum += (1.0 - damage[b]) * omega[b] * ed * ed * volume[j];
        }
        0.5 * p.bulk_modulus * theta[i] * theta[i] + 0.5 * alpha * sum
    });
}

/// α_T ΔT_i of point i (0 without thermal strain, whatever ΔT is).
#[inline]
fn thermal_strain(p: &ElasticParams, delta_t: &[f64], i: usize) -> f64 {
    if p.thermal_expansion == 0.0 {
        0.0
    } else {
        p.thermal_expansion * delta_t[i]
    }
}

/// Initialisation (Peridigm `Material::initialize`): weighted volumes of the points of every
/// LPS-type model (`Elastic`, `Elastic Plastic`, `Elastic Plastic Hardening`, `Viscoelastic`:
/// all use the global influence function here, spec §3.3–3.5).
pub fn initialize_elastic(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    omega: Res<BondInfluence>,
    mats: Res<BlockMaterials>,
    mut lps: ResMut<LpsState>,
) {
    let n = points.len();
    lps.weighted_volume.resize(n, 0.0);
    lps.dilatation.resize(n, 0.0);
    let selected = |i: usize| mats.0[points.block[i] as usize].uses_lps_weighted_volume();
    weighted_volume(
        &bonds,
        &omega.0,
        &points.volume,
        selected,
        &mut lps.weighted_volume,
    );
}

/// Model evaluation: dilatation, then the force states of every bond of `Elastic` points.
#[expect(
    clippy::too_many_arguments,
    reason = "a system names every resource it reads and writes"
)]
pub fn compute_force_elastic(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    damage: Res<BondDamage>,
    omega: Res<BondInfluence>,
    mats: Res<BlockMaterials>,
    temperatures: Res<Temperatures>,
    mut lps: ResMut<LpsState>,
    mut forces: ResMut<BondForces>,
) {
    let params = |i: usize| params_of(&mats, points.block[i]).copied();
    let lps = &mut *lps;
    let delta_t = &temperatures.change;
    dilatation(
        &bonds,
        &omega.0,
        &kin.current,
        &points.volume,
        &damage.np1,
        &lps.weighted_volume,
        |i| params(i).map(|p| thermal_strain(&p, delta_t, i)),
        &mut lps.dilatation,
    );
    bond_force_states(
        &bonds,
        &omega.0,
        &kin.current,
        &damage.np1,
        &lps.weighted_volume,
        &lps.dilatation,
        delta_t,
        params,
        &mut forces.t,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two points 2 apart with unit volumes, stretched by `u` along x.
    fn pair(u: f64) -> (BondFamily, Vec<DVec3>, Vec<f64>) {
        let x = vec![DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0)];
        let bonds = BondFamily::from_lists(&[vec![1], vec![0]], &x);
        let y = vec![x[0] - DVec3::X * u / 2.0, x[1] + DVec3::X * u / 2.0];
        (bonds, y, vec![1.0, 1.0])
    }

    #[test]
    fn two_point_dilatation_and_force_match_hand_values() {
        let (bonds, y, vol) = pair(0.02);
        let mut m = vec![0.0; 2];
        weighted_volume(&bonds, &[1.0; 2], &vol, |_| true, &mut m);
        assert_eq!(m, vec![4.0, 4.0]); // ζ² V = 2² · 1
        let mut theta = vec![0.0; 2];
        dilatation(
            &bonds,
            &[1.0; 2],
            &y,
            &vol,
            &[0.0, 0.0],
            &m,
            |_| Some(0.0),
            &mut theta,
        );
        // θ = 3/m · ζ e V = 3/4 · 2 · 0.02 = 0.03
        assert!((theta[0] - 0.03).abs() < 1e-15);
        let p = ElasticParams {
            bulk_modulus: 3.0,
            shear_modulus: 2.0,
            thermal_expansion: 0.0,
            compute_partial_stress: false,
        };
        let mut t = vec![0.0; 2];
        bond_force_states(
            &bonds,
            &[1.0; 2],
            &y,
            &[0.0, 0.0],
            &m,
            &theta,
            &[0.0, 0.0],
            |_| Some(p),
            &mut t,
        );
        // α = 15·2/4 = 7.5; t = θ(3K/m − α/3)ζ + α e = 0.03(2.25 − 2.5)2 + 7.5·0.02 = 0.135
        assert!((t[0] - 0.135).abs() < 1e-14, "{}", t[0]);
        let mut f = vec![DVec3::ZERO; 2];
        super::super::force_density(&bonds, &t, &y, &vol, &mut f);
        // Point 0 is pulled towards +x by both bond copies: 2 · 0.135.
        assert!((f[0].x - 0.27).abs() < 1e-14 && (f[1].x + 0.27).abs() < 1e-14);
    }

    #[test]
    fn broken_bond_carries_no_force_or_energy() {
        let (bonds, y, vol) = pair(0.02);
        let m = vec![4.0, 4.0];
        let d = [1.0, 1.0];
        let mut theta = vec![0.0; 2];
        dilatation(
            &bonds,
            &[1.0; 2],
            &y,
            &vol,
            &d,
            &m,
            |_| Some(0.0),
            &mut theta,
        );
        assert_eq!(theta, vec![0.0, 0.0]);
        let p = ElasticParams {
            bulk_modulus: 3.0,
            shear_modulus: 2.0,
            thermal_expansion: 0.0,
            compute_partial_stress: false,
        };
        let mut t = vec![1.0; 2];
        bond_force_states(
            &bonds,
            &[1.0; 2],
            &y,
            &d,
            &m,
            &theta,
            &[0.0, 0.0],
            |_| Some(p),
            &mut t,
        );
        assert_eq!(t, vec![0.0, 0.0]);
        let mut w = vec![1.0; 2];
        stored_elastic_energy_density(
            &bonds,
            &[1.0; 2],
            &y,
            &vol,
            &d,
            &m,
            &theta,
            &[0.0, 0.0],
            |_| Some(p),
            &mut w,
        );
        assert_eq!(w, vec![0.0, 0.0]);
    }
}
