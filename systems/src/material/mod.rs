//! Material models: the registry of deck names, the elastic constants every model shares, and
//! the force assembly that turns per-bond force states into force densities.
//!
//! A material writes the scalar force state t_ij of every bond i → j owned by a point of its
//! blocks into [`BondForces`] (spec §0: "pairwise assembly from one side"). [`assemble_force_density`]
//! then gathers, per point, f_i = Σ_j (t_ij + t_ji) M_ij V_j, which equals Peridigm's scatter
//! f_i += t_ij M V_j, f_j −= t_ij M V_i summed over both copies of every bond, but is computed by
//! one thread per point in a fixed order, so results do not depend on the thread count.
//!
//! Adding a model: one file here with its params, kernel and system, one arm in
//! [`MaterialModel`], one line in [`SUPPORTED_MODELS`], and its system added in
//! `schedule.rs` to `ModelEvaluationSystems::InternalForce`.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondFamily, BondForces, NO_REVERSE};
use components::point::{Kinematics, PointData};

pub mod constants;
pub mod correspondence;
pub mod elastic;
pub mod elastic_bond_based;
pub mod elastic_correspondence;
pub mod elastic_plastic_correspondence;
pub mod isotropic_hardening_correspondence;

pub use constants::{ElasticConstants, PlaneCondition};

/// Every material model name Peridigm's factory knows (spec §3), for did-you-mean messages.
pub const PERIDIGM_MODELS: &[&str] = &[
    "Elastic",
    "Multiphysics Elastic",
    "Elastic Plastic",
    "Elastic Plastic Hardening",
    "Viscoelastic",
    "Elastic Correspondence",
    "Elastic Plastic Correspondence",
    "Viscoplastic Needleman Correspondence",
    "Isotropic Hardening Correspondence",
    "Elastic Hypoelastic Correspondence",
    "Elastic Plastic Hypoelastic Correspondence",
    "Isotropic Hardening Hypoelastic Correspondence",
    "Elastic Bond Associated Correspondence",
    "Elastic Plastic Bond Associated Correspondence",
    "Isotropic Hardening Bond Associated Correspondence",
    "LCM",
    "Elastic Bond Based",
    "Vector Poisson",
    "Diffusion",
    "Pals",
    "Linear LPS Partial Volume",
    "Elastic Partial Volume",
    "Elastic Correspondence Partial Stress",
    "Pressure Dependent Elastic Plastic",
];

/// The models this build implements.
pub const SUPPORTED_MODELS: &[&str] = &[
    "Elastic",
    "Elastic Bond Based",
    "Elastic Correspondence",
    "Elastic Plastic Correspondence",
    "Isotropic Hardening Correspondence",
];

/// The material of one block, with its derived constants.
#[derive(Debug, Clone, PartialEq)]
pub enum MaterialModel {
    /// `Elastic`: linear peridynamic solid (spec §3.1).
    Elastic(elastic::ElasticParams),
    /// `Elastic Bond Based`: prototype microelastic brittle material (spec §3.2).
    ElasticBondBased(elastic_bond_based::ElasticBondBasedParams),
    /// `Elastic Correspondence`, `Elastic Plastic Correspondence` and `Isotropic Hardening
    /// Correspondence`: the shared correspondence kinematics with the model's stress update
    /// (spec §3.6–3.8).
    Correspondence(correspondence::CorrespondenceParams),
}

impl MaterialModel {
    /// Bulk modulus K (used by the critical time step for every model, spec §6.3).
    pub fn bulk_modulus(&self) -> f64 {
        match self {
            MaterialModel::Elastic(p) => p.bulk_modulus,
            MaterialModel::ElasticBondBased(p) => p.bulk_modulus,
            MaterialModel::Correspondence(p) => p.bulk_modulus,
        }
    }

    /// Whether the model has the LPS fields `Weighted_Volume` and `Dilatation`.
    pub fn has_dilatation(&self) -> bool {
        matches!(self, MaterialModel::Elastic(_))
    }
}

/// The material of every block, indexed by block index.
#[derive(Resource, Debug, Default, Clone)]
pub struct BlockMaterials(pub Vec<MaterialModel>);

/// Gathers the force density of every point from the per-bond force states (see module docs).
pub fn assemble_force_density(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    forces: Res<BondForces>,
    mut kin: ResMut<Kinematics>,
) {
    let kin = &mut *kin;
    force_density(
        &bonds,
        &forces.t,
        &kin.current,
        &points.volume,
        &mut kin.force_density,
    );
}

/// f_i = Σ_{j∈H_i} t_ij M_ij V_j − Σ_{k: i∈H_k} t_ki M_ki V_k, with M_ij the unit vector from
/// y_i to y_j (spec §0, §3.1). `t` has one entry per bond; `y`, `volume` and `f` one per point.
///
/// The terms are added in the order serial Peridigm adds them (owners k < i, then i's own
/// bonds, then owners k > i; each term as (t·M)·V), so a run reproduces Peridigm's rounding.
pub fn force_density(bonds: &BondFamily, t: &[f64], y: &[DVec3], volume: &[f64], f: &mut [DVec3]) {
    crate::par::fill_per_point(f, |i| {
        let yi = y[i];
        // Term of bond b held by point k: −(t_ki M_ki) V_k = (t_ki M_ik) V_k, exactly.
        let term = |b: usize, k: usize| -> DVec3 {
            if t[b] == 0.0 {
                return DVec3::ZERO;
            }
            let eta = y[k] - yi;
            (t[b] * (eta / eta.length())) * volume[k]
        };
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
                *sum += term(b, k);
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
                sum += term(bonds.reverse[b] as usize, j);
            }
        }
        add_incoming_before(i, &mut sum);
        for b in family.clone() {
            sum += term(b, bonds.neighbors[b] as usize);
        }
        for b in family {
            let j = bonds.neighbors[b] as usize;
            if j < i {
                continue;
            }
            add_incoming_before(j, &mut sum);
            if bonds.reverse[b] != NO_REVERSE {
                sum += term(bonds.reverse[b] as usize, j);
            }
        }
        add_incoming_before(usize::MAX, &mut sum);
        sum
    });
}
