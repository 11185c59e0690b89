//! Pair-force evaluation: `Elastic Bond Based` and `Elastic` computed pair by pair from one
//! end, fused with `Critical Stretch`: the fast path of explicit runs (issue 11).
//!
//! Peridigm's order (the [`super::assemble_force_density`] path) stores a force state t_ij per
//! directed bond and then gathers, per point, t_ij and the reverse copy's t_ji in its serial
//! summation order. Here each point i instead computes the whole pair force of each of its
//! bonds, (t_ij + t_ji) M_ij V_j, from its own bond and the neighbour's per-point constants
//! (LAMMPS `PairPeriPMB::compute`, `PairPeriLPS::compute`), in the same pass that tests the
//! critical stretch on the same stretch: one position gather per bond instead of three (PMB),
//! no stored force state, no reverse gather. `docs/PERFORMANCE.md` ("Pair-force evaluation")
//! has the measurements.
//!
//! **What it changes:** t_ij + t_ji is added before it is multiplied by M V_j, so every force
//! density differs from Peridigm's in its last bits (≈ 1e-15 relative per evaluation); runs
//! agree with the gold files within their tolerances, not byte for byte. Every f_i is still a
//! sum in family order written by one thread, so results do not depend on the thread count.
//! `peridigm --peridigm-order` (or [`PairForceEvaluation`] left out of the world) runs
//! Peridigm's order instead.
//!
//! **When it applies** ([`PairForcePlan::of`]): the pair force from one end needs the other
//! end's copy of the bond to be known without reading it, which holds when
//! - every block is `Elastic Bond Based`, or every block is `Elastic` without thermal strain,
//!   each with its own constants (t_ji is computed with j's block's, as Peridigm's order does:
//!   [`per_point`]);
//! - every block's damage model is `Critical Stretch` without thermal strain, none, or
//!   `Initial Damage` (these never break a bond), each block its own s_c. Both copies of a
//!   bond see the same stretch |η| − ζ, so where the two ends' s_c agree they break in the same
//!   step and d_ij = d_ji stays true; where they differ (a no-fail edge block), the points of
//!   such mixed bonds read d_ji from the far end's copy after the damage pass ([`per_point`]);
//! - every bond has its reverse copy (symmetric families, no partial volumes), with equal
//!   damage (mixed bonds excepted) and, for `Elastic`, equal ω at both copies;
//! - every solver is `Verlet` (the implicit solvers' tangents read the stored force states; a
//!   sequence's Verlet solvers alone would need the distributed run to switch paths between
//!   solvers as the serial one does, or `mpirun` would stop giving the serial bits). A
//!   distributed run takes it where, in addition, no bond is mixed (a ghost has no family to
//!   read d_ji from).
//!
//! Otherwise the run takes Peridigm's order, as it does with `--peridigm-order`.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondFamily, NO_REVERSE};
use components::point::{Kinematics, PointData};
use rayon::prelude::*;

use super::elastic::LpsState;
use super::{BlockMaterials, MaterialModel};
use crate::damage::{BlockDamageModels, DamageModel};
use crate::influence::BondInfluence;

pub mod bond_based;
pub mod compact;
pub mod lps;
pub mod per_point;
pub mod simd;

pub use per_point::CriticalStretches;

/// The material law of a pair-force run.
#[derive(Debug, Clone, PartialEq)]
pub enum PairLaw {
    /// `Elastic Bond Based`: the micromodulus c_i of every point (from its block and horizon).
    BondBased {
        /// c_i = 18K/(πδ_i⁴) (planar: 12K/(πhδ_i³)).
        micromodulus: Vec<f64>,
    },
    /// `Elastic` (LPS) with the (K, G) of every point's block, and its per-point scratch.
    Lps {
        /// [K_i, G_i] of every point (its block's).
        moduli: Vec<[f64; 2]>,
        /// Per point [α_i, c_i] with α_i = 15G/m_i and c_i = θ_i(3K/m_i − α_i/3), refilled
        /// every evaluation (kept between evaluations: no allocation per step).
        constants: Vec<[f64; 2]>,
    },
}

/// What a pair-force evaluation needs besides the world's resources.
#[derive(Debug, Clone, PartialEq)]
pub struct PairForcePlan {
    /// The material law.
    pub law: PairLaw,
    /// The critical stretch of every point, `None` where no block breaks bonds.
    pub critical_stretch: Option<CriticalStretches>,
    /// Ones as long as the longest family, where the compact layout released ω (every weight
    /// 1, [`compact`]); empty otherwise.
    pub unit_omega: Vec<f64>,
    /// The instruction set of the lane kernels ([`simd`], the default: `Isa::detect`), or
    /// `None` for the scalar kernels (`--scalar-kernels`).
    pub lanes: Option<simd::Isa>,
}

/// What [`PairForcePlan::of_model`] decides from.
#[derive(Clone, Copy)]
pub struct PlanInputs<'a> {
    /// The points.
    pub points: &'a PointData,
    /// The families.
    pub bonds: &'a BondFamily,
    /// The material of every block.
    pub materials: &'a [MaterialModel],
    /// The damage model of every block.
    pub damage_models: &'a [DamageModel],
    /// The initial bond damage.
    pub damage: &'a BondDamage,
    /// ω per bond.
    pub omega: &'a [f64],
}

/// The pair-force plan of a run, present (and `Some`) when the run takes this path.
#[derive(Resource, Debug, Clone, Default)]
pub struct PairForceEvaluation(pub Option<PairForcePlan>);

/// Run condition: whether this evaluation takes the pair-force path.
pub fn pair_forces_on(plan: Option<Res<PairForceEvaluation>>) -> bool {
    plan.is_some_and(|p| p.0.is_some())
}

/// Whether `world` evaluates on the pair-force path now ([`pair_forces_on`] outside a
/// schedule).
pub fn takes_pair_forces(world: &World) -> bool {
    world
        .get_resource::<PairForceEvaluation>()
        .is_some_and(|p| p.0.is_some())
}

/// Run condition: whether this evaluation takes Peridigm's order.
pub fn peridigm_order(plan: Option<Res<PairForceEvaluation>>) -> bool {
    !pair_forces_on(plan)
}

impl PairForcePlan {
    /// The plan of a subset of the points, `points[l]` the index in this plan of the subset's
    /// point `l` (a rank's local points of a distributed run).
    pub fn restricted(&self, points: &[u32]) -> PairForcePlan {
        let law = match &self.law {
            PairLaw::BondBased { micromodulus } => PairLaw::BondBased {
                micromodulus: points.iter().map(|&g| micromodulus[g as usize]).collect(),
            },
            PairLaw::Lps { moduli, .. } => PairLaw::Lps {
                moduli: points.iter().map(|&g| moduli[g as usize]).collect(),
                constants: vec![[0.0; 2]; points.len()],
            },
        };
        PairForcePlan {
            law,
            critical_stretch: self.critical_stretch.as_ref().map(|c| c.restricted(points)),
            unit_omega: self.unit_omega.clone(),
            lanes: self.lanes,
        }
    }

    /// The plan for the world's model, or why it takes Peridigm's order (see the module docs).
    /// The caller checks the solvers.
    ///
    /// # Errors
    /// The first condition that does not hold, in words.
    pub fn of(world: &World) -> Result<PairForcePlan, &'static str> {
        Self::of_model(&PlanInputs {
            points: world.resource::<PointData>(),
            bonds: world.resource::<BondFamily>(),
            materials: &world.resource::<BlockMaterials>().0,
            damage_models: &world.resource::<BlockDamageModels>().0,
            damage: world.resource::<BondDamage>(),
            omega: &world.resource::<BondInfluence>().0,
        })
    }

    /// [`PairForcePlan::of`] from the model's parts (a distributed run decides on the global
    /// model every rank holds, before it builds its local world).
    ///
    /// # Errors
    /// The first condition that does not hold, in words.
    pub fn of_model(inputs: &PlanInputs) -> Result<PairForcePlan, &'static str> {
        let PlanInputs {
            points,
            bonds,
            materials: mats,
            damage_models,
            damage,
            omega,
        } = *inputs;
        if points.is_empty() || mats.is_empty() {
            return Err("there are no points");
        }
        let law = match &mats[0] {
            MaterialModel::ElasticBondBased(_) => {
                let mut micromodulus = Vec::with_capacity(points.len());
                for i in 0..points.len() {
                    match &mats[points.block[i] as usize] {
                        MaterialModel::ElasticBondBased(p) => {
                            micromodulus.push(p.micromodulus(points.horizon[i]));
                        }
                        _ => return Err("the blocks have different material models"),
                    }
                }
                PairLaw::BondBased { micromodulus }
            }
            MaterialModel::Elastic(_) => {
                // Each end's force state with its own block's (K, G): t_ji is what Peridigm's
                // order computes at j (`elastic.cxx` per block), so blocks may differ.
                let moduli = per_point::elastic_moduli(points, mats)?;
                // The checks over every bond run in parallel: serially they took about a
                // tenth of the setup (issue 24); a yes/no answer does not depend on the split.
                if omega.len() != bonds.n_bonds()
                    || (0..omega.len()).into_par_iter().any(|b| {
                        let r = bonds.reverse[b];
                        r == NO_REVERSE || omega[b] != omega[r as usize]
                    })
                {
                    return Err("the two copies of a bond have different influence weights");
                }
                PairLaw::Lps {
                    moduli,
                    constants: vec![[0.0; 2]; points.len()],
                }
            }
            _ => return Err("the material is neither Elastic Bond Based nor Elastic"),
        };
        let critical_stretch = CriticalStretches::of(points, bonds, damage_models)?;
        if bonds.partial.is_some() {
            return Err("the bonds have partial volumes");
        }
        if !bonds.incoming_bonds.is_empty() {
            return Err("the families are not symmetric");
        }
        // A bond whose ends break at different stretches may differ (`per_point`).
        let mixed = |b: usize| {
            critical_stretch
                .as_ref()
                .is_some_and(|c| c.mixed_bond(bonds, b))
        };
        let symmetric = |d: &[f64]| {
            (0..bonds.n_bonds()).into_par_iter().all(|b| {
                let r = bonds.reverse[b];
                r != NO_REVERSE && (d[b] == d[r as usize] || mixed(b))
            })
        };
        if !symmetric(&damage.n) || !symmetric(&damage.np1) {
            return Err("the two copies of a bond have different damage");
        }
        Ok(PairForcePlan {
            law,
            critical_stretch,
            unit_omega: Vec::new(),
            lanes: Some(simd::Isa::detect()),
        })
    }
}

/// The `Elastic` inputs of both passes; `law` is the per-point (K, G) and s_c.
#[allow(clippy::too_many_arguments)]
fn lps_input<'a>(
    bonds: &'a BondFamily,
    omega: &'a BondInfluence,
    unit_omega: &'a [f64],
    points: &'a PointData,
    y: &'a [DVec3],
    m: &'a [f64],
    law: (&'a [[f64; 2]], Option<&'a CriticalStretches>),
    lanes: Option<simd::Isa>,
) -> lps::LpsInput<'a> {
    lps::LpsInput {
        bonds,
        omega: &omega.0,
        unit_omega,
        y,
        volume: &points.volume,
        m,
        moduli: law.0,
        critical_stretch: law.1,
        lanes,
    }
}

/// The first pass of an `Elastic` evaluation on the pair-force path: bond damage d^NP1 from
/// d^N and the critical stretch, and the dilatation θ, which the force pass reads at both
/// ends of every bond (a distributed run exchanges the ghosts' θ between the two passes,
/// `run/distributed.rs`). Nothing for `Elastic Bond Based`, whose one pass does both.
pub fn pair_force_dilatation(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    omega: Res<BondInfluence>,
    plan: Res<PairForceEvaluation>,
    mut damage: ResMut<BondDamage>,
    mut lps: ResMut<LpsState>,
    kin: Res<Kinematics>,
) {
    let Some(plan) = plan.0.as_ref() else { return };
    if let PairLaw::Lps { moduli, .. } = &plan.law {
        let lps = &mut *lps;
        let law = (&moduli[..], plan.critical_stretch.as_ref());
        let input = lps_input(
            &bonds,
            &omega,
            &plan.unit_omega,
            &points,
            &kin.current,
            &lps.weighted_volume,
            law,
            plan.lanes,
        );
        lps::damage_and_dilatation(&input, &mut damage, &mut lps.dilatation);
    }
}

/// Model evaluation on the pair-force path after [`pair_force_dilatation`]: for `Elastic
/// Bond Based` bond damage and force density in one pass, for `Elastic` the per-point
/// constants and the force density. Together the two replace the damage, internal-force and
/// assembly phases of Peridigm's order (`schedule.rs`); point damage and contact follow as
/// there.
pub fn evaluate_pair_forces(
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    omega: Res<BondInfluence>,
    mut plan: ResMut<PairForceEvaluation>,
    mut damage: ResMut<BondDamage>,
    lps: Res<LpsState>,
    mut kin: ResMut<Kinematics>,
) {
    let Some(plan) = plan.0.as_mut() else { return };
    let critical_stretch = plan.critical_stretch.as_ref();
    let kin = &mut *kin;
    let (unit_omega, lanes) = (&plan.unit_omega, plan.lanes);
    match &mut plan.law {
        PairLaw::BondBased { micromodulus } => {
            bond_based::evaluate(
                &bonds,
                &kin.current,
                &points.volume,
                micromodulus,
                critical_stretch,
                lanes,
                &mut damage,
                &mut kin.force_density,
            );
        }
        PairLaw::Lps { moduli, constants } => {
            let law = (&moduli[..], critical_stretch);
            let input = lps_input(
                &bonds,
                &omega,
                unit_omega,
                &points,
                &kin.current,
                &lps.weighted_volume,
                law,
                lanes,
            );
            lps::force(
                &input,
                &damage,
                &lps.dilatation,
                constants,
                &mut kin.force_density,
            );
        }
    }
}

/// A small lattice for the tests of both laws.
#[cfg(test)]
pub(crate) mod test_lattice {
    use components::DVec3;
    use components::bonds::BondFamily;

    /// An n³ lattice of unit spacing with unit volumes and horizon `horizon` (in cells), its
    /// families (every other point within the horizon, found by brute force) and horizons.
    pub fn lattice(n: usize, horizon: f64) -> (Vec<DVec3>, BondFamily, Vec<f64>, Vec<f64>) {
        let mut x = Vec::with_capacity(n * n * n);
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    x.push(DVec3::new(i as f64, j as f64, k as f64));
                }
            }
        }
        let lists: Vec<Vec<u32>> = (0..x.len())
            .map(|i| {
                (0..x.len())
                    .filter(|&j| j != i && x[i].distance(x[j]) <= horizon)
                    .map(|j| j as u32)
                    .collect()
            })
            .collect();
        let bonds = BondFamily::from_lists(&lists, &x);
        let n_points = x.len();
        (x, bonds, vec![1.0; n_points], vec![horizon; n_points])
    }

    /// `x` moved by a deterministic pseudo-random vector of up to ±`amplitude` per component.
    pub fn perturbed(x: &[DVec3], amplitude: f64) -> Vec<DVec3> {
        let noise = |k: u64| {
            // splitmix64
            let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE5_E9B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        x.iter()
            .enumerate()
            .map(|(i, p)| {
                let k = 3 * i as u64;
                *p + amplitude * DVec3::new(noise(k), noise(k + 1), noise(k + 2))
            })
            .collect()
    }

    /// Damage with every `every`-th bond broken at both copies, as a symmetric damage state
    /// has them.
    pub fn broken_every(bonds: &BondFamily, every: usize) -> Vec<f64> {
        let mut d = vec![0.0; bonds.n_bonds()];
        for b in (0..bonds.n_bonds()).step_by(every) {
            d[b] = 1.0;
            d[bonds.reverse[b] as usize] = 1.0;
        }
        d
    }

    /// Peridigm's order's damage after a `Critical Stretch` s_c test of `before` at `y`.
    pub fn critical_stretch_reference(
        bonds: &BondFamily,
        y: &[DVec3],
        before: &[f64],
        s_c: f64,
    ) -> Vec<f64> {
        let mut d = before.to_vec();
        let cs = crate::damage::critical_stretch::CriticalStretchParams {
            critical_stretch: s_c,
            thermal_expansion: 0.0,
        };
        crate::damage::critical_stretch::break_bonds(bonds, y, |_| Some(cs), &mut d);
        d
    }

    /// (max_i |a_i − b_i|, max_i |b_i|).
    pub fn max_difference(a: &[DVec3], b: &[DVec3]) -> (f64, f64) {
        let scale = b.iter().map(|v| v.length()).fold(0.0, f64::max);
        let diff = a
            .iter()
            .zip(b)
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0, f64::max);
        (diff, scale)
    }
}
