//! Material models: the registry of deck names, the elastic constants every model shares, and
//! the force assembly that turns per-bond force states into force densities.
//!
//! A material writes the scalar force state t_ij of every bond i → j owned by a point of its
//! blocks into [`BondForces`] (spec §0: "pairwise assembly from one side"). [`assemble_force_density`]
//! then gathers, per point, f_i = Σ_j (t_ij + t_ji) M_ij V_j, which equals Peridigm's scatter
//! f_i += t_ij M V_j, f_j −= t_ij M V_i summed over both copies of every bond, but is computed by
//! one thread per point in a fixed order, so results do not depend on the thread count.
//!
//! Adding a model: one file here with its params, kernel, initialisation and force systems,
//! one arm in [`MaterialModel`], one line in [`SUPPORTED_MODELS`], and its systems added in
//! `schedule.rs` (initialisation, and `ModelEvaluationSystems::InternalForce`). State
//! variables (per point or per bond, constant or two-step N/NP1) go in [`state::MaterialState`]
//! under Peridigm's field names: the step acceptance, the output of point fields and restart
//! handle every registered field, so a model never touches the integrators or the output.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondFamily, BondForces, NO_REVERSE};
use components::point::{Kinematics, PointData};

pub mod anisotropic_elastic_bond_associated_correspondence;
pub mod bond_associated_kinematics;
pub mod bond_associated_outputs;
pub mod constants;
pub mod correspondence;
pub mod correspondence_stabilization;
pub mod diffusion;
pub mod elastic;
pub mod elastic_bond_associated_correspondence;
pub mod elastic_bond_based;
pub mod elastic_correspondence;
pub mod elastic_partial_volume;
pub mod elastic_plastic;
pub mod elastic_plastic_bond_associated_correspondence;
pub mod elastic_plastic_correspondence;
pub mod elastic_plastic_hardening;
pub mod hardening_rules;
pub mod hypoelastic;
pub mod isotropic_hardening_bond_associated_correspondence;
pub mod isotropic_hardening_correspondence;
pub mod linear_elastic_correspondence;
pub mod linear_lps_partial_volume;
pub mod multiphysics_elastic;
pub mod pair_force;
pub mod pals;
pub mod partial_stress;
pub mod partial_volume;
pub mod state;
pub mod user_bond_associated_correspondence;
pub mod user_correspondence;
pub mod user_routine;
pub mod viscoelastic;
pub mod viscoplastic_needleman_correspondence;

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
    "User Correspondence",
    "Linear Elastic Correspondence",
    "Anisotropic Elastic Bond Associated Correspondence",
    "User Bond Associated Correspondence",
];

/// The models this build implements.
pub const SUPPORTED_MODELS: &[&str] = &[
    "Elastic",
    "Elastic Bond Based",
    "Elastic Plastic",
    "Elastic Plastic Hardening",
    "Viscoelastic",
    "Pals",
    "Elastic Correspondence",
    "Elastic Plastic Correspondence",
    "Isotropic Hardening Correspondence",
    "Viscoplastic Needleman Correspondence",
    "Elastic Partial Volume",
    "Linear LPS Partial Volume",
    "User Correspondence",
    "Linear Elastic Correspondence",
    "Elastic Bond Associated Correspondence",
    "Elastic Plastic Bond Associated Correspondence",
    "Anisotropic Elastic Bond Associated Correspondence",
    "User Bond Associated Correspondence",
    "Isotropic Hardening Bond Associated Correspondence",
    "Diffusion",
    "Elastic Hypoelastic Correspondence",
    "Elastic Plastic Hypoelastic Correspondence",
    "Isotropic Hardening Hypoelastic Correspondence",
    "Multiphysics Elastic",
];

/// The material of one block, with its derived constants.
#[derive(Debug, Clone, PartialEq)]
pub enum MaterialModel {
    /// `Elastic`: linear peridynamic solid (spec §3.1).
    Elastic(elastic::ElasticParams),
    /// `Elastic Bond Based`: prototype microelastic brittle material (spec §3.2).
    ElasticBondBased(elastic_bond_based::ElasticBondBasedParams),
    /// `Elastic Plastic`: ordinary state-based perfect plasticity (spec §3.3).
    ElasticPlastic(elastic_plastic::ElasticPlasticParams),
    /// `Elastic Plastic Hardening`: plasticity with linear hardening (spec §3.4).
    ElasticPlasticHardening(elastic_plastic_hardening::ElasticPlasticHardeningParams),
    /// `Viscoelastic`: ordinary state-based standard linear solid (spec §3.5).
    Viscoelastic(viscoelastic::ViscoelasticParams),
    /// `Pals`: position-aware linear solid (spec §3.9).
    Pals(pals::PalsParams),
    /// `Elastic Correspondence`, `Elastic Plastic Correspondence`, `Isotropic Hardening
    /// Correspondence` and `Viscoplastic Needleman Correspondence`: the shared correspondence
    /// kinematics with the model's stress update (spec §3.6–3.8).
    Correspondence(correspondence::CorrespondenceParams),
    /// `Elastic Partial Volume`: LPS integrated with partial volumes (Users Guide §3.3.5).
    ElasticPartialVolume(elastic_partial_volume::ElasticPartialVolumeParams),
    /// `Linear LPS Partial Volume`: linearised LPS, optionally with partial volumes (Users
    /// Guide §3.3.7).
    LinearLpsPartialVolume(linear_lps_partial_volume::LinearLpsPartialVolumeParams),
    /// `Elastic Bond Associated Correspondence` and `Elastic Plastic Bond Associated
    /// Correspondence`: the bond-associated kinematics with the model's stress update.
    BondAssociatedCorrespondence(bond_associated_kinematics::BondAssociatedParams),
    /// `Diffusion`: peridynamic heat conduction, no mechanics (spec §3, §6.8).
    Diffusion(diffusion::DiffusionParams),
    /// The hypoelastic (bond-associated, semi-Lagrangian) correspondence models (Peridigm
    /// `Peridigm_HypoelasticCorrespondenceMaterial.cpp`).
    Hypoelastic(hypoelastic::HypoelasticParams),
    /// `Multiphysics Elastic`: LPS coupled to the fluid pressure of a `Multiphysics: 1` run.
    MultiphysicsElastic(multiphysics_elastic::MultiphysicsElasticParams),
}

impl MaterialModel {
    /// Bulk modulus K (used by the critical time step for every model, spec §6.3).
    pub fn bulk_modulus(&self) -> f64 {
        match self {
            MaterialModel::Elastic(p) => p.bulk_modulus,
            MaterialModel::ElasticBondBased(p) => p.bulk_modulus,
            MaterialModel::ElasticPlastic(p) => p.bulk_modulus,
            MaterialModel::ElasticPlasticHardening(p) => p.bulk_modulus,
            MaterialModel::Viscoelastic(p) => p.bulk_modulus,
            MaterialModel::Pals(p) => p.bulk_modulus,
            MaterialModel::Correspondence(p) => p.bulk_modulus,
            MaterialModel::ElasticPartialVolume(p) => p.bulk_modulus,
            MaterialModel::LinearLpsPartialVolume(p) => p.bulk_modulus,
            MaterialModel::BondAssociatedCorrespondence(p) => p.bulk_modulus,
            // No mechanics: its blocks run only with ImplicitDiffusion, which takes no
            // time step from the bulk modulus.
            MaterialModel::Diffusion(_) => 0.0,
            MaterialModel::Hypoelastic(p) => p.bulk_modulus,
            MaterialModel::MultiphysicsElastic(p) => p.elastic.bulk_modulus,
        }
    }

    /// Whether the model has the LPS fields `Weighted_Volume` and `Dilatation`.
    pub fn has_dilatation(&self) -> bool {
        !matches!(
            self,
            MaterialModel::ElasticBondBased(_)
                | MaterialModel::Diffusion(_)
                | MaterialModel::Hypoelastic(_)
        )
    }

    /// Whether the model has a stored elastic energy density W (`Elastic`, `Elastic Bond Based`
    /// as ¼cΣs²ζV, `Pals`).
    pub fn has_stored_energy(&self) -> bool {
        matches!(
            self,
            MaterialModel::Elastic(_) | MaterialModel::ElasticBondBased(_) | MaterialModel::Pals(_)
        )
    }

    /// Whether the model's weighted volume is the LPS m_i = Σ ω ζ² V_j of §3.1.
    pub fn uses_lps_weighted_volume(&self) -> bool {
        matches!(
            self,
            MaterialModel::Elastic(_)
                | MaterialModel::ElasticPlastic(_)
                | MaterialModel::ElasticPlasticHardening(_)
                | MaterialModel::Viscoelastic(_)
                | MaterialModel::MultiphysicsElastic(_)
        )
    }

    /// The point state fields (of [`state::MaterialState`]) the model has, by output name: the
    /// blocks of other models do not hold them in the Exodus truth table (spec §10.2).
    pub fn point_state_fields(&self) -> &'static [&'static str] {
        match self {
            MaterialModel::ElasticPlastic(_) => &[elastic_plastic::LAMBDA],
            MaterialModel::ElasticPlasticHardening(_) => &[
                elastic_plastic::LAMBDA,
                elastic_plastic_hardening::SURFACE_CORRECTION_FACTOR,
            ],
            MaterialModel::Pals(_) => pals::POINT_FIELDS,
            MaterialModel::BondAssociatedCorrespondence(p) => {
                bond_associated_outputs::point_fields(p)
            }
            MaterialModel::Hypoelastic(p) => hypoelastic::outputs::point_fields(p),
            _ => &[],
        }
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

thread_local! {
    /// M_ij of the family [`force_density`] is assembling on this thread.
    static UNIT: std::cell::RefCell<Vec<DVec3>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Gives every thread of the pool its [`force_density`] scratch list for the longest family
/// before the run, so the assembly never grows it during a step: a thread that first gets
/// assembly work late (a busy machine can keep a worker idle through the first steps) would
/// otherwise allocate then (`tests/zero_allocation.rs`).
pub fn reserve_assembly_scratch(bonds: Res<BondFamily>) {
    let longest = bonds
        .offsets
        .windows(2)
        .map(|w| w[1] - w[0])
        .max()
        .unwrap_or(0);
    rayon::broadcast(|_| UNIT.with_borrow_mut(|unit| unit.reserve(longest)));
}

/// f_i = Σ_{j∈H_i} t_ij M_ij V_j − Σ_{k: i∈H_k} t_ki M_ki V_k, with M_ij the unit vector from
/// y_i to y_j (spec §0, §3.1). `t` has one entry per bond; `y`, `volume` and `f` one per point.
///
/// The terms are added in the order serial Peridigm adds them (owners k < i, then i's own
/// bonds, then owners k > i; each term as (t·M)·V), so a run reproduces Peridigm's rounding.
///
/// The term of i's own bond i → j and the term of its reverse j → i use the same vector
/// y_j − y_i, so M_ij is formed once per own bond (one square root and three divisions, kept
/// in a per-thread scratch list that stops growing after the first steps) and read by both;
/// only incoming-only bonds of asymmetric families form theirs on the spot.
pub fn force_density(bonds: &BondFamily, t: &[f64], y: &[DVec3], volume: &[f64], f: &mut [DVec3]) {
    crate::par::fill_per_point(f, |i| {
        UNIT.with_borrow_mut(|unit| {
            let yi = y[i];
            let family = bonds.range(i);
            // The family's bond arrays as slices, zipped below: no index checks per bond.
            let neighbors = &bonds.neighbors[family.clone()];
            let reverse = &bonds.reverse[family.clone()];
            let t_own = &t[family];
            unit.clear();
            unit.resize(neighbors.len(), DVec3::ZERO);
            for (((m, &j), &rev), &t_b) in unit.iter_mut().zip(neighbors).zip(reverse).zip(t_own) {
                if t_b != 0.0 || (rev != NO_REVERSE && t[rev as usize] != 0.0) {
                    let eta = y[j as usize] - yi;
                    *m = eta / eta.length();
                }
            }
            // Term of a bond with force state t_b held by point k, with M_ki = −M_ik:
            // −(t_ki M_ki) V_k = (t_ki M_ik) V_k.
            let term = |t_b: f64, k: usize, m_ik: DVec3| -> DVec3 {
                if t_b == 0.0 {
                    return DVec3::ZERO;
                }
                (t_b * m_ik) * volume[k]
            };
            // Incoming-only bonds have no own bond to borrow M from.
            let term_incoming = |b: usize, k: usize| -> DVec3 {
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
                    *sum += term_incoming(b, k);
                    next += 1;
                }
            };
            let bonds_of_family = || neighbors.iter().zip(reverse).zip(unit.iter());
            for ((&j, &rev), &m) in bonds_of_family() {
                let j = j as usize;
                if j > i {
                    break;
                }
                add_incoming_before(j, &mut sum);
                if rev != NO_REVERSE {
                    sum += term(t[rev as usize], j, m);
                }
            }
            add_incoming_before(i, &mut sum);
            for ((&j, &t_b), &m) in neighbors.iter().zip(t_own).zip(unit.iter()) {
                sum += term(t_b, j as usize, m);
            }
            for ((&j, &rev), &m) in bonds_of_family() {
                let j = j as usize;
                if j < i {
                    continue;
                }
                add_incoming_before(j, &mut sum);
                if rev != NO_REVERSE {
                    sum += term(t[rev as usize], j, m);
                }
            }
            add_incoming_before(usize::MAX, &mut sum);
            sum
        })
    });
}
