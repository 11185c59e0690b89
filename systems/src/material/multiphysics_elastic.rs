//! `Multiphysics Elastic`: the linear peridynamic solid coupled to a pore-fluid pressure, and
//! the nonlocal fluid flow driven by that pressure (Peridigm
//! `src/materials/Peridigm_MultiphysicsElasticMaterial.cpp`, whose `computeForce` calls
//! `computeDilatation` and `computeInternalForceLinearElasticCoupled` /
//! `computeInternalFluidFlow` of `src/materials/nonlocal_diffusion.cxx`).
//!
//! Each point carries, besides its displacement, the fluid pressure p (Peridigm's
//! `Fluid_Pressure_Y`, the trial value of the unknown `Fluid_Pressure_U`). With the LPS
//! symbols of `super::elastic` (ζ, e, ω, m, θ, α = 15G/m, bond damage d):
//!
//! | quantity | Peridigm's code |
//! |---|---|
//! | force state | t_ij = (1−d)[(ω θ_i (3K/m_i − α/3) − 3ω p_i/m_i) ζ + (1−d) ω α e] |
//! | nonlocal permeability | K̄ = k − ¼·tr(k I) = k/4 per axis (`NONLOCAL_PERMEABILITY_CORRESPONDENCE_COEF` 0.25, tr = 3k), k = `Permeability` |
//! | bond permeability | κ₀ = η·K̄η (η = y_j − y_i), κ = κ₀ + (κ_max − κ₀)/(1 + exp(a(d − d_c))) |
//! | bond flow | q_ij = (ρ_f/μ_i)·(4/(πδ²))·(κ/\|η\|⁴)·(p_j − p_i) |
//! | flux density | F_i = Σ_j q_ij V_j − Σ_{k: i∈H_k} q_ki V_k (`Flux_Density`) |
//!
//! κ_max = `Max permeability`, a = `Permeability alpha`, d_c = `Permeability curve inflection
//! damage`, ρ_f = `Fluid density`, δ the block's horizon, μ_i = `Fluid dynamic viscosity`,
//! times exp(`Fluid Reynolds viscosity temperature effect` · ΔT_i) when the block has thermal
//! strains (`Thermal Expansion Coefficient` given: then e and θ lose α_T ΔT_i ζ as in
//! `Elastic`). The logistic is Peridigm's as written: an intact bond (d = 0) already takes
//! 1/(1 + exp(−a d_c)) of the way to κ_max, and with a > 0 damage moves κ away from κ_max
//! (upstream's comment says damage raises the flow; its formula does so for a < 0). `Fluid compressibility` and `Fluid linear thermal
//! expansion` are read (Peridigm requires them) but its QuasiStatic solve never uses them.
//!
//! The pressure enters the force only through the owner's p_i; the flow only through p_j − p_i
//! and the deformed bond. Sums run per point in a fixed order, so results do not depend on the
//! thread count.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondFamily, BondForces, NO_REVERSE};
use components::point::{Kinematics, PointData};
use components::thermal::Temperatures;

use super::elastic::{self, ElasticParams, LpsState};
use super::{BlockMaterials, MaterialModel};
use crate::influence::BondInfluence;
use crate::par;

/// Peridigm's `NONLOCAL_PERMEABILITY_CORRESPONDENCE_COEF` (`nonlocal_diffusion.cxx`).
const NONLOCAL_PERMEABILITY_COEF: f64 = 0.25;

/// Constants of one `Multiphysics Elastic` block (every parameter Peridigm's constructor reads).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiphysicsElasticParams {
    /// K, G and α_T (0 without `Thermal Expansion Coefficient`).
    pub elastic: ElasticParams,
    /// Whether `Thermal Expansion Coefficient` was given (Peridigm's `m_applyThermalStrains`,
    /// which also switches the viscosity's temperature dependence on).
    pub thermal_strains: bool,
    /// `Permeability` k.
    pub permeability: f64,
    /// `Fluid density` ρ_f.
    pub fluid_density: f64,
    /// `Fluid compressibility` (read, unused by QuasiStatic).
    pub fluid_compressibility: f64,
    /// `Fluid dynamic viscosity` μ.
    pub fluid_dynamic_viscosity: f64,
    /// `Fluid linear thermal expansion` (read, unused by QuasiStatic).
    pub fluid_linear_thermal_expansion: f64,
    /// `Fluid Reynolds viscosity temperature effect` R: μ_i = μ exp(R ΔT_i) with thermal strains.
    pub reynolds_viscosity_temperature_effect: f64,
    /// `Permeability curve inflection damage` d_c.
    pub permeability_inflection_damage: f64,
    /// `Max permeability` κ_max.
    pub max_permeability: f64,
    /// `Permeability alpha` a.
    pub permeability_alpha: f64,
}

impl MultiphysicsElasticParams {
    /// α_T ΔT_i of point i (0 without thermal strains).
    #[inline]
    pub fn thermal_strain(&self, delta_t: &[f64], i: usize) -> f64 {
        if self.thermal_strains {
            self.elastic.thermal_expansion * delta_t[i]
        } else {
            0.0
        }
    }

    /// (ρ_f/μ_i)·4/(πδ²), the factor of every bond flow of point i.
    #[inline]
    pub fn flow_factor(&self, delta_t: &[f64], i: usize, horizon: f64) -> f64 {
        let mu = if self.thermal_strains {
            self.fluid_dynamic_viscosity
                * (self.reynolds_viscosity_temperature_effect * delta_t[i]).exp()
        } else {
            self.fluid_dynamic_viscosity
        };
        (self.fluid_density / mu) * (4.0 / (std::f64::consts::PI * horizon * horizon))
    }

    /// k − ¼ tr(k I), the diagonal of the nonlocal permeability K̄.
    #[inline]
    pub fn nonlocal_permeability(&self) -> f64 {
        self.permeability - NONLOCAL_PERMEABILITY_COEF * (3.0 * self.permeability)
    }

    /// s = 1/(1 + exp(a(d − d_c))), the weight of κ_max in a bond with damage d.
    #[inline]
    pub fn damage_weight(&self, d: f64) -> f64 {
        1.0 / (1.0 + (self.permeability_alpha * (d - self.permeability_inflection_damage)).exp())
    }
}

/// The fluid-pressure unknown of every point and its flux density; `active` when the deck has
/// `Multiphysics: 1`.
#[derive(Resource, Debug, Default, Clone)]
pub struct FluidPressure {
    /// Whether the run solves for the fluid pressure.
    pub active: bool,
    /// `Fluid_Pressure_U`: the converged pressure.
    pub u: Vec<f64>,
    /// `Fluid_Pressure_Y`: the pressure of the state being evaluated (U + ΔU).
    pub y: Vec<f64>,
    /// `Fluid_Pressure_V`: ΔU/Δt of the load step.
    pub v: Vec<f64>,
    /// `Flux_Density` F_i of the last evaluation.
    pub flux_density: Vec<f64>,
    /// q of every bond of the last evaluation (scratch of the flux assembly).
    pub flow: Vec<f64>,
}

impl FluidPressure {
    /// All zero for `n` points.
    pub fn new(n: usize, active: bool) -> Self {
        FluidPressure {
            active,
            u: vec![0.0; n],
            y: vec![0.0; n],
            v: vec![0.0; n],
            flux_density: vec![0.0; n],
            flow: Vec::new(),
        }
    }
}

/// The block's parameters if it is a `Multiphysics Elastic` block.
pub fn params_of(mats: &BlockMaterials, block: u32) -> Option<&MultiphysicsElasticParams> {
    match &mats.0[block as usize] {
        MaterialModel::MultiphysicsElastic(p) => Some(p),
        _ => None,
    }
}

/// Force state t_ij of every bond of the points where `params(i)` is `Some` (see the module
/// docs): the `Elastic` state (`elastic::bond_force_states`) plus the pore-pressure term of
/// Peridigm's c₁, −(1−d) 3ω p_i ζ/m_i (`computeInternalForceLinearElasticCoupled` forms c₁ first,
/// so the sum agrees with it to rounding).
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
pub fn coupled_force_states(
    bonds: &BondFamily,
    omega: &[f64],
    y: &[DVec3],
    damage: &[f64],
    m: &[f64],
    theta: &[f64],
    delta_t: &[f64],
    pressure: &[f64],
    params: impl Fn(usize) -> Option<MultiphysicsElasticParams> + Sync,
    t: &mut [f64],
) {
    let elastic_params = |i: usize| params(i).map(|p| p.elastic);
    elastic::bond_force_states(
        bonds,
        omega,
        y,
        damage,
        m,
        theta,
        delta_t,
        elastic_params,
        t,
    );
    par::for_each_family_mut(&bonds.offsets, t, |i, t_i| {
        if params(i).is_none() || m[i] == 0.0 {
            return;
        }
        let c = 3.0 * pressure[i] / m[i];
        for (t_b, b) in t_i.iter_mut().zip(bonds.range(i)) {
            *t_b -= (1.0 - damage[b]) * omega[b] * c * bonds.length[b];
        }
    });
}

/// Bond permeability κ of a bond with deformed vector `eta` and damage `d`.
#[inline]
pub fn bond_permeability(p: &MultiphysicsElasticParams, eta: DVec3, d: f64) -> f64 {
    let kbar = p.nonlocal_permeability();
    let k0 = eta.x * kbar * eta.x + eta.y * kbar * eta.y + eta.z * kbar * eta.z;
    k0 + (p.max_permeability - k0) * p.damage_weight(d)
}

/// q_ij of every bond of the points where `params(i)` is `Some`, 0 elsewhere
/// (`computeInternalFluidFlow`, in its operation order).
#[expect(
    clippy::too_many_arguments,
    reason = "a kernel takes its slices explicitly"
)]
pub fn bond_flows(
    bonds: &BondFamily,
    y: &[DVec3],
    pressure: &[f64],
    damage: &[f64],
    delta_t: &[f64],
    horizon: &[f64],
    params: impl Fn(usize) -> Option<MultiphysicsElasticParams> + Sync,
    q: &mut [f64],
) {
    par::for_each_family_mut(&bonds.offsets, q, |i, q_i| {
        let Some(p) = params(i) else {
            q_i.fill(0.0);
            return;
        };
        let factor = p.flow_factor(delta_t, i, horizon[i]);
        for (q_b, b) in q_i.iter_mut().zip(bonds.range(i)) {
            let j = bonds.neighbors[b] as usize;
            let eta = y[j] - y[i];
            let kappa = bond_permeability(&p, eta, damage[b]);
            *q_b = factor * (kappa / eta.length().powf(4.0)) * (pressure[j] - pressure[i]);
        }
    });
}

/// F_i = Σ_j q_ij V_j − Σ_{k: i∈H_k} q_ki V_k: what Peridigm's scatter (`flow_i += q V_j`,
/// `flow_j −= q V_i`) sums, gathered per point (own bonds, then the reverse copies, then the
/// incoming-only bonds).
pub fn flux_density(bonds: &BondFamily, q: &[f64], volume: &[f64], out: &mut [f64]) {
    par::fill_per_point(out, |i| {
        let mut sum = 0.0;
        for b in bonds.range(i) {
            sum += q[b] * volume[bonds.neighbors[b] as usize];
        }
        for b in bonds.range(i) {
            let rev = bonds.reverse[b];
            if rev != NO_REVERSE {
                sum -= q[rev as usize] * volume[bonds.neighbors[b] as usize];
            }
        }
        for &b in bonds.incoming(i) {
            let b = b as usize;
            sum -= q[b] * volume[bonds.owner(b)];
        }
        sum
    });
}

/// Model evaluation of the `Multiphysics Elastic` blocks: dilatation, coupled force states
/// (into [`BondForces`], assembled with every other model's) and the flux density at the
/// pressure [`FluidPressure::y`].
#[expect(
    clippy::too_many_arguments,
    reason = "a system names every resource it reads and writes"
)]
pub fn compute_force_multiphysics_elastic(
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    damage: Res<BondDamage>,
    omega: Res<BondInfluence>,
    mats: Res<BlockMaterials>,
    temperatures: Res<Temperatures>,
    fluid: Option<ResMut<FluidPressure>>,
    mut lps: ResMut<LpsState>,
    mut forces: ResMut<BondForces>,
) {
    let Some(mut fluid) = fluid else { return };
    if !mats
        .0
        .iter()
        .any(|m| matches!(m, MaterialModel::MultiphysicsElastic(_)))
    {
        return;
    }
    let params = |i: usize| params_of(&mats, points.block[i]).copied();
    let lps = &mut *lps;
    let fluid = &mut *fluid;
    let delta_t = &temperatures.change;
    elastic::dilatation(
        &bonds,
        &omega.0,
        &kin.current,
        &points.volume,
        &damage.np1,
        &lps.weighted_volume,
        |i| params(i).map(|p| p.thermal_strain(delta_t, i)),
        &mut lps.dilatation,
    );
    coupled_force_states(
        &bonds,
        &omega.0,
        &kin.current,
        &damage.np1,
        &lps.weighted_volume,
        &lps.dilatation,
        delta_t,
        &fluid.y,
        params,
        &mut forces.t,
    );
    fluid.flow.resize(bonds.n_bonds(), 0.0);
    bond_flows(
        &bonds,
        &kin.current,
        &fluid.y,
        &damage.np1,
        delta_t,
        &points.horizon,
        params,
        &mut fluid.flow,
    );
    fluid.flux_density.resize(points.len(), 0.0);
    flux_density(&bonds, &fluid.flow, &points.volume, &mut fluid.flux_density);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> MultiphysicsElasticParams {
        MultiphysicsElasticParams {
            elastic: ElasticParams {
                bulk_modulus: 3.0,
                shear_modulus: 2.0,
                thermal_expansion: 0.0,
                compute_partial_stress: false,
            },
            thermal_strains: false,
            permeability: 0.8,
            fluid_density: 2.0,
            fluid_compressibility: 1.0,
            fluid_dynamic_viscosity: 0.5,
            fluid_linear_thermal_expansion: 0.0,
            reynolds_viscosity_temperature_effect: 0.0,
            permeability_inflection_damage: 0.1,
            max_permeability: 1.0,
            permeability_alpha: 0.25,
        }
    }

    /// Two points 2 apart with unit volumes, stretched by `u` along x.
    fn pair(u: f64) -> (BondFamily, Vec<DVec3>) {
        let x = vec![DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0)];
        let bonds = BondFamily::from_lists(&[vec![1], vec![0]], &x);
        let y = vec![x[0] - DVec3::X * u / 2.0, x[1] + DVec3::X * u / 2.0];
        (bonds, y)
    }

    #[test]
    fn coupled_force_state_adds_the_pore_pressure_term_to_the_lps_state() {
        let (bonds, y) = pair(0.02);
        let m = [4.0, 4.0]; // ζ² V = 4
        let theta = [0.03, 0.03]; // 3/m · ζ e V = 3/4 · 2 · 0.02
        let mut t = [0.0; 2];
        coupled_force_states(
            &bonds,
            &[1.0; 2],
            &y,
            &[0.0; 2],
            &m,
            &theta,
            &[0.0; 2],
            &[0.5, 0.0],
            |_| Some(params()),
            &mut t,
        );
        // Elastic part 0.135 (`elastic` tests); pressure part −3ω/m p ζ = −3/4 · 0.5 · 2.
        assert!((t[0] - (0.135 - 0.75)).abs() < 1e-14, "{}", t[0]);
        assert!((t[1] - 0.135).abs() < 1e-14, "{}", t[1]);
        // A broken bond carries neither part.
        coupled_force_states(
            &bonds,
            &[1.0; 2],
            &y,
            &[1.0; 2],
            &m,
            &theta,
            &[0.0; 2],
            &[0.5, 0.0],
            |_| Some(params()),
            &mut t,
        );
        assert_eq!(t, [0.0, 0.0]);
    }

    #[test]
    fn bond_flow_and_flux_density_match_hand_values() {
        let (bonds, y) = pair(0.0);
        let p = params();
        let horizon = [3.0, 3.0];
        let mut q = [0.0; 2];
        bond_flows(
            &bonds,
            &y,
            &[1.0, 4.0],
            &[0.0; 2],
            &[0.0; 2],
            &horizon,
            |_| Some(p),
            &mut q,
        );
        // K̄ = 0.8 − 0.25·2.4 = 0.2; κ₀ = 0.2·|η|² = 0.8; s = 1/(1+e^{−0.025});
        // κ = 0.8 + 0.2 s; q₀₁ = (2/0.5)(4/9π)(κ/16)(4 − 1).
        let s = 1.0 / (1.0 + (-0.025_f64).exp());
        let kappa = 0.8 + 0.2 * s;
        let q01 = 4.0 * (4.0 / (9.0 * std::f64::consts::PI)) * (kappa / 16.0) * 3.0;
        assert!((q[0] - q01).abs() < 1e-14 * q01, "{} {q01}", q[0]);
        assert!((q[1] + q01).abs() < 1e-14 * q01, "{}", q[1]);
        let mut flux = [0.0; 2];
        flux_density(&bonds, &q, &[1.0, 1.0], &mut flux);
        // Each point gets its own bond's q and minus its neighbour's: 2 q₀₁ into point 0.
        assert!((flux[0] - 2.0 * q01).abs() < 1e-14 * q01);
        assert!((flux[1] + 2.0 * q01).abs() < 1e-14 * q01);
    }

    /// The logistic weight as `nonlocal_diffusion.cxx` writes it, 1/(1 + exp(a(d − d_c))):
    /// with a > 0 it falls as the damage grows (the code's comment says damage raises the flow;
    /// its formula does so only for a < 0).
    #[test]
    fn bond_permeability_follows_peridigms_logistic_in_the_damage() {
        let p = params();
        let eta = DVec3::new(2.0, 0.0, 0.0);
        let intact = bond_permeability(&p, eta, 0.0);
        let broken = bond_permeability(&p, eta, 1.0);
        // κ₀ = 0.2·4 = 0.8, κ_max = 1: s(0) = 1/(1 + e^{−0.025}), s(1) = 1/(1 + e^{0.225}).
        let s0 = 1.0 / (1.0 + (-0.025_f64).exp());
        let s1 = 1.0 / (1.0 + 0.225_f64.exp());
        assert!((intact - (0.8 + 0.2 * s0)).abs() < 1e-15, "{intact}");
        assert!((broken - (0.8 + 0.2 * s1)).abs() < 1e-15, "{broken}");
        assert!(broken < intact);
        let rising = MultiphysicsElasticParams {
            permeability_alpha: -0.25,
            ..p
        };
        assert!(bond_permeability(&rising, eta, 1.0) > bond_permeability(&rising, eta, 0.0));
    }
}
