//! Blocks of different constants and damage rules on the pair-force path (issue 27).
//!
//! Peridigm evaluates each block's material and damage model over the block's own points
//! (`PeridigmNS::ModelEvaluator::evalModel`, one call per block): the force state t_ij of bond
//! i → j comes from i's block's constants, t_ji from j's, and the damage d_ij of the copy i → j
//! from i's block's damage model, d_ji from j's. From one end the path therefore reads of the
//! neighbour j its block's (K, G) through its per-point constants (`super::lps`) and its
//! critical stretch s_c,j.
//!
//! Damage: `Critical Stretch` breaks i → j when s > s_c,i, with s = (|η| − ζ)/ζ the same bits at
//! both ends (|−η| = |η| and ζ_ij = ζ_ji bit for bit); a block without a damage model or with
//! `Initial Damage` never breaks a bond (s_c = ∞ here, for which `s > s_c` never holds, NaN
//! included). Where s_c,i = s_c,j both copies break in the same step and d_ij = d_ji stays true.
//! A bond whose ends differ (a no-fail edge block bonded to a `Critical Stretch` block) is
//! *mixed*: its copies break at different stretches and d_ij ≠ d_ji. The force pass of such a
//! point (`mixed_lps_force`, `mixed_bond_based`) reads d_ji, the far end's own copy, after
//! the damage pass has written every copy of the step: exactly the damage Peridigm's order
//! gives t_ji. Only the points with a mixed bond take that slower kernel.
use components::DVec3;
use components::binary_damage::DamageValue;
use components::bonds::{BondDamage, BondFamily};
use components::point::PointData;
use components::with_storage;

use super::bond_based;
use super::lps::LpsInput;
use crate::damage::DamageModel;
use crate::material::MaterialModel;
use crate::par;

/// The critical stretch of every point of a pair-force run.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalStretches {
    /// s_c of every point: its block's `Critical Stretch`, ∞ where its block breaks no bond.
    pub per_point: Vec<f64>,
    /// Whether each point has a mixed bond (one to a point of another s_c); empty where no
    /// point has one.
    pub mixed: Vec<bool>,
}

impl CriticalStretches {
    /// One s_c for `n` points (no mixed bond).
    pub fn uniform(s_c: f64, n: usize) -> Self {
        CriticalStretches {
            per_point: vec![s_c; n],
            mixed: Vec::new(),
        }
    }

    /// The rules of `damage_models` (one per block) at every point, `None` where no block
    /// breaks bonds.
    ///
    /// # Errors
    /// A block's damage model is not `Critical Stretch` without thermal strain, `Initial
    /// Damage` or none.
    pub fn of(
        points: &PointData,
        bonds: &BondFamily,
        damage_models: &[DamageModel],
    ) -> Result<Option<Self>, &'static str> {
        let mut of_block = Vec::with_capacity(damage_models.len());
        for model in damage_models {
            of_block.push(match model {
                DamageModel::None | DamageModel::InitialDamage => f64::INFINITY,
                DamageModel::CriticalStretch(p) if p.thermal_expansion == 0.0 => p.critical_stretch,
                _ => return Err("a damage model is not Critical Stretch without thermal strain"),
            });
        }
        if of_block.iter().all(|&s| s == f64::INFINITY) {
            return Ok(None);
        }
        let per_point: Vec<f64> = (0..points.len())
            .map(|i| of_block.get(points.block[i] as usize).copied())
            .collect::<Option<_>>()
            .ok_or("a point's block has no damage entry")?;
        Ok(Some(Self::with_mixed(per_point, bonds)))
    }

    /// The rules `per_point`, with the points that have a mixed bond found in `bonds`.
    pub fn with_mixed(per_point: Vec<f64>, bonds: &BondFamily) -> Self {
        let mut mixed = vec![false; per_point.len()];
        par::fill_per_point(&mut mixed, |i| {
            let s_i = per_point[i];
            bonds.neighbors[bonds.range(i)]
                .iter()
                .any(|&j| per_point[j as usize] != s_i)
        });
        if !mixed.contains(&true) {
            mixed = Vec::new();
        }
        CriticalStretches { per_point, mixed }
    }

    /// The rules of a subset of the points, `points[l]` the index here of the subset's point l.
    pub fn restricted(&self, points: &[u32]) -> Self {
        let pick = |v: &[bool]| -> Vec<bool> {
            if v.is_empty() {
                Vec::new()
            } else {
                points.iter().map(|&g| v[g as usize]).collect()
            }
        };
        CriticalStretches {
            per_point: points.iter().map(|&g| self.per_point[g as usize]).collect(),
            mixed: pick(&self.mixed),
        }
    }

    /// Whether bond `b` (of the whole model, families present) is mixed.
    pub fn mixed_bond(&self, bonds: &BondFamily, b: usize) -> bool {
        let j = bonds.neighbors[b] as usize;
        // The owner of b: the point whose range holds it.
        let i = bonds.offsets.partition_point(|&o| o <= b) - 1;
        self.per_point[i] != self.per_point[j]
    }

    /// Whether point i takes the mixed kernel.
    #[inline(always)]
    pub fn is_mixed(&self, i: usize) -> bool {
        self.mixed.get(i).copied().unwrap_or(false)
    }
}

/// [K_i, G_i] of every point from its block's `Elastic` material.
///
/// # Errors
/// A block is not `Elastic`, or has thermal strain.
pub fn elastic_moduli(
    points: &PointData,
    materials: &[MaterialModel],
) -> Result<Vec<[f64; 2]>, &'static str> {
    let mut of_block = Vec::with_capacity(materials.len());
    for m in materials {
        match m {
            MaterialModel::Elastic(p) if p.thermal_expansion == 0.0 => {
                of_block.push([p.bulk_modulus, p.shear_modulus]);
            }
            MaterialModel::Elastic(_) => return Err("the material has thermal strain"),
            _ => return Err("the blocks have different material models"),
        }
    }
    (0..points.len())
        .map(|i| of_block.get(points.block[i] as usize).copied())
        .collect::<Option<_>>()
        .ok_or("a point's block has no material")
}

/// d_ji: the damage of the far end's copy of bond i → j, found in j's (ascending) family as
/// `compact::reverse_bonds` finds it (the compact layout releases the reverse index).
#[inline]
fn reverse_damage<D: DamageValue>(bonds: &BondFamily, d: &[D], i: usize, j: usize) -> f64 {
    let theirs = bonds.range(j);
    match bonds.neighbors[theirs.clone()].binary_search(&(i as u32)) {
        Ok(k) => d[theirs.start + k].value(),
        // The plan holds only for symmetric families: not reached.
        Err(_) => 0.0,
    }
}

/// `Elastic` f_i of a point with a mixed bond: t_ij with d_ij, t_ji with d_ji (read from the
/// far end's copy, written by this step's damage pass); `d` is the damage of every bond.
pub(super) fn mixed_lps_force<D: DamageValue>(
    input: &LpsInput,
    constants: &[[f64; 2]],
    d: &[D],
    i: usize,
) -> DVec3 {
    let LpsInput {
        bonds, y, volume, ..
    } = *input;
    let (yi, [alpha_i, c_i]) = (y[i], constants[i]);
    let family = bonds.range(i);
    let bond_data = bonds.neighbors[family.clone()]
        .iter()
        .zip(&bonds.length[family.clone()])
        .zip(input.omega_of(family.clone()))
        .zip(&d[family]);
    let mut sum = DVec3::ZERO;
    for (((&j, &zeta), &w), &d_ij) in bond_data {
        let (j, d_ij) = (j as usize, d_ij.value());
        let d_ji = reverse_damage(bonds, d, i, j);
        let eta = y[j] - yi;
        let l = eta.length();
        let [alpha_j, c_j] = constants[j];
        let e = l - zeta;
        // Peridigm's t_ij (`elastic.cxx`) at each end with that end's constants and damage.
        let t = (1.0 - d_ij) * (w * c_i * zeta + (1.0 - d_ij) * w * alpha_i * e)
            + (1.0 - d_ji) * (w * c_j * zeta + (1.0 - d_ji) * w * alpha_j * e);
        if t != 0.0 {
            sum += (t * (eta / l)) * volume[j];
        }
    }
    sum
}

/// `Elastic Bond Based` with mixed bonds, in two passes (the one-pass kernel cannot read d_ji
/// before j's pass writes it): every point's damage by its own rule on the stretch the force
/// kernel computes (the same expression), then the force with t_ij = ½(1−d_ij)c_i s and
/// t_ji = ½(1−d_ji)c_j s (spec §3.2) at the mixed points and the one-end kernel elsewhere.
pub(super) fn mixed_bond_based(
    bonds: &BondFamily,
    y: &[DVec3],
    volume: &[f64],
    micromodulus: &[f64],
    critical_stretch: &CriticalStretches,
    damage: &mut BondDamage,
    f: &mut [DVec3],
) {
    let s_c = &critical_stretch.per_point;
    // d^NP1 = 1 if s > s_c,i else d^N, with d^N from `n` or (the compact layout, in place)
    // from the slot itself, as `f64` or one byte per bond (`components::binary_damage`).
    fn break_family<D: DamageValue>(
        bonds: &BondFamily,
        y: &[DVec3],
        s_c: f64,
        i: usize,
        d_i: &mut [D],
        before: impl Fn(usize, D) -> D,
    ) {
        let family = bonds.range(i);
        for (k, (&j, &zeta)) in bonds.neighbors[family.clone()]
            .iter()
            .zip(&bonds.length[family])
            .enumerate()
        {
            let l = (y[j as usize] - y[i]).length();
            d_i[k] = if (l - zeta) / zeta > s_c {
                D::BROKEN
            } else {
                before(k, d_i[k])
            };
        }
    }
    if damage.n.is_empty() {
        with_storage!(damage.np1_storage_mut(), |d| {
            par::for_each_family_mut(&bonds.offsets, d, |i, d_i| {
                break_family(bonds, y, s_c[i], i, d_i, |_, d| d);
            })
        });
    } else {
        let (d_n, d_np1) = (&damage.n, &mut damage.np1);
        par::for_each_family_mut(&bonds.offsets, d_np1, |i, d_i| {
            let before = &d_n[bonds.range(i)];
            break_family(bonds, y, s_c[i], i, d_i, |k, _| before[k]);
        });
    }
    with_storage!(damage.np1_storage(), |d| {
        mixed_bond_based_force(bonds, y, volume, micromodulus, critical_stretch, d, f)
    });
}

/// The force pass of [`mixed_bond_based`] over the damage `d` of every bond.
fn mixed_bond_based_force<D: DamageValue>(
    bonds: &BondFamily,
    y: &[DVec3],
    volume: &[f64],
    micromodulus: &[f64],
    critical_stretch: &CriticalStretches,
    d: &[D],
    f: &mut [DVec3],
) {
    par::fill_per_point(f, |i| {
        let family = bonds.range(i);
        if !critical_stretch.is_mixed(i) {
            let d_i = &d[family];
            return bond_based::point_force(bonds, y, volume, micromodulus, i, |k, _| {
                d_i[k].value()
            });
        }
        let (yi, c_i) = (y[i], micromodulus[i]);
        let mut sum = DVec3::ZERO;
        for ((&j, &zeta), &d_ij) in bonds.neighbors[family.clone()]
            .iter()
            .zip(&bonds.length[family.clone()])
            .zip(&d[family])
        {
            let (j, d_ij) = (j as usize, d_ij.value());
            let d_ji = reverse_damage(bonds, d, i, j);
            let eta = y[j] - yi;
            let l = eta.length();
            let s = (l - zeta) / zeta;
            let t = 0.5 * (1.0 - d_ij) * c_i * s + 0.5 * (1.0 - d_ji) * micromodulus[j] * s;
            if t != 0.0 {
                sum += (t * (eta / l)) * volume[j];
            }
        }
        sum
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::damage::critical_stretch::{CriticalStretchParams, break_bonds};
    use crate::material::elastic::{ElasticParams, bond_force_states, dilatation, weighted_volume};
    use crate::material::elastic_bond_based::{self, ElasticBondBasedParams};
    use crate::material::force_density;
    use crate::material::pair_force::test_lattice::{lattice, max_difference, perturbed};
    use crate::material::pair_force::{bond_based, lps};

    /// Two blocks on a 7³ lattice: block 0 (x ≥ 2) `Critical Stretch` 0.01, block 1 (x < 2)
    /// other constants and no damage model (a no-fail edge). Per point: (block, s_c).
    fn two_blocks(x: &[DVec3]) -> (Vec<usize>, Vec<f64>) {
        let block: Vec<usize> = x.iter().map(|p| usize::from(p.x < 2.0)).collect();
        let s_c = block
            .iter()
            .map(|&b| if b == 0 { 0.01 } else { f64::INFINITY })
            .collect();
        (block, s_c)
    }

    /// Peridigm's damage model of point i of [`two_blocks`]: `Critical Stretch` 0.01 in block 0.
    fn block_rule(block: &[usize], i: usize) -> Option<CriticalStretchParams> {
        (block[i] == 0).then_some(CriticalStretchParams {
            critical_stretch: 0.01,
            thermal_expansion: 0.0,
        })
    }

    /// A pool of `threads` threads.
    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    /// Intact damage of `n_bonds` bonds: with d^N, or in place (`in_place`), as `f64` or as one
    /// byte per bond (`bytes`, in place only).
    fn intact(n_bonds: usize, in_place: bool, bytes: bool) -> BondDamage {
        let mut damage = BondDamage {
            n: if in_place {
                Vec::new()
            } else {
                vec![0.0; n_bonds]
            },
            np1: vec![0.0; n_bonds],
            binary: Vec::new(),
        };
        if bytes {
            assert!(damage.make_binary());
        }
        damage
    }

    /// The growing deformations of the steps.
    const AMPLITUDES: [f64; 4] = [0.005, 0.012, 0.02, 0.03];

    /// The counts of (bonds broken, bonds whose two copies differ) in `d`.
    fn broken(bonds: &BondFamily, d: &[f64]) -> (usize, usize) {
        let differ = (0..d.len())
            .filter(|&b| d[b] != d[bonds.reverse[b] as usize])
            .count();
        (d.iter().filter(|&&v| v == 1.0).count(), differ)
    }

    /// `Elastic`, four steps of growing deformation: the path (two blocks of different K, G,
    /// a no-fail block bonded to a `Critical Stretch` block) gives Peridigm's order's damage
    /// exactly at every step (d_ij ≠ d_ji on mixed bonds included), θ bit for bit, force
    /// densities within 1e-12 relative, and the same bits on 1 and 3 threads and with the
    /// compact layout's damage in place as one byte per bond.
    #[test]
    fn lps_blocks_of_different_constants_and_damage_match_peridigm_order() {
        let (x, bonds, volume, _) = lattice(7, 2.015);
        let (block, s_c) = two_blocks(&x);
        let params = [(1.0e3, 6.0e2), (4.0e3, 1.5e3)].map(|(k, g)| ElasticParams {
            bulk_modulus: k,
            shear_modulus: g,
            thermal_expansion: 0.0,
            compute_partial_stress: false,
        });
        let moduli: Vec<[f64; 2]> = block
            .iter()
            .map(|&b| [params[b].bulk_modulus, params[b].shear_modulus])
            .collect();
        let rule = CriticalStretches::with_mixed(s_c, &bonds);
        let n_mixed = rule.mixed.iter().filter(|&&m| m).count();
        assert!(n_mixed > 50, "{n_mixed} points with a mixed bond");
        let omega: Vec<f64> = bonds.length.iter().map(|z| 1.0 / z).collect();
        let mut m = vec![0.0; x.len()];
        weighted_volume(&bonds, &omega, &volume, |_| true, &mut m);
        let (n, n_bonds) = (x.len(), bonds.n_bonds());
        let cs = |i: usize| block_rule(&block, i);
        // `bytes`: the compact layout's in-place damage, one byte per bond.
        let run = |threads: usize, bytes: bool| {
            let pool = pool(threads);
            let mut d_ref = vec![0.0; n_bonds];
            let mut damage = intact(n_bonds, bytes, bytes);
            let mut out = Vec::new();
            for a in AMPLITUDES {
                let y = perturbed(&x, a);
                // Peridigm's order.
                break_bonds(&bonds, &y, cs, &mut d_ref);
                let mut theta_ref = vec![0.0; n];
                let no_thermal = |_| Some(0.0);
                dilatation(
                    &bonds,
                    &omega,
                    &y,
                    &volume,
                    &d_ref,
                    &m,
                    no_thermal,
                    &mut theta_ref,
                );
                let mut t = vec![0.0; n_bonds];
                let no_dt = vec![0.0; n];
                let p = |i: usize| Some(params[block[i]]);
                bond_force_states(
                    &bonds, &omega, &y, &d_ref, &m, &theta_ref, &no_dt, p, &mut t,
                );
                let mut f_ref = vec![DVec3::ZERO; n];
                force_density(&bonds, &t, &y, &volume, &mut f_ref);
                // The path.
                let input = LpsInput {
                    bonds: &bonds,
                    omega: &omega,
                    unit_omega: &[],
                    y: &y,
                    volume: &volume,
                    m: &m,
                    moduli: &moduli,
                    critical_stretch: Some(&rule),
                    lanes: None,
                };
                let mut theta = vec![f64::NAN; n];
                let mut constants = vec![[0.0; 2]; n];
                let mut f = vec![DVec3::ZERO; n];
                if !bytes {
                    damage.n.clone_from(&damage.np1);
                }
                pool.install(|| {
                    lps::evaluate(&input, &mut damage, &mut theta, &mut constants, &mut f)
                });
                let d = damage.np1_values().into_owned();
                assert_eq!(d, d_ref, "amplitude {a}: the same bonds break");
                assert_eq!(theta, theta_ref, "amplitude {a}: θ bit for bit");
                let (diff, scale) = max_difference(&f, &f_ref);
                assert!(
                    diff <= 1e-12 * scale,
                    "amplitude {a}: |Δf| {diff:e} of {scale:e}"
                );
                out.push((f, d));
            }
            out
        };
        let one = run(1, false);
        let (n_broken, n_differ) = broken(&bonds, &one.last().unwrap().1);
        assert!(
            n_broken > 100 && n_differ > 20,
            "{n_broken} broken, {n_differ} one-sided"
        );
        assert!(one == run(3, false), "independent of the thread count");
        assert!(one == run(2, true), "bytes in place give the same bits");
    }

    /// `Elastic Bond Based` likewise (two micromoduli, the two-pass kernel of mixed bonds),
    /// also with the compact layout's in-place damage, as `f64` and as bytes.
    #[test]
    fn bond_based_blocks_of_different_constants_and_damage_match_peridigm_order() {
        let (x, bonds, volume, horizon) = lattice(7, 2.015);
        let (block, s_c) = two_blocks(&x);
        let params = [1.0e3, 3.0e3].map(|k| ElasticBondBasedParams {
            bulk_modulus: k,
            thickness: None,
        });
        let c: Vec<f64> = (0..x.len())
            .map(|i| params[block[i]].micromodulus(horizon[i]))
            .collect();
        let rule = CriticalStretches::with_mixed(s_c, &bonds);
        let (n, n_bonds) = (x.len(), bonds.n_bonds());
        let cs = |i: usize| block_rule(&block, i);
        // `bytes`: in place, one byte per bond (the compact layout's storage).
        let run = |threads: usize, in_place: bool, bytes: bool| {
            let pool = pool(threads);
            let mut d_ref = vec![0.0; n_bonds];
            let mut damage = intact(n_bonds, in_place, bytes);
            let mut out = Vec::new();
            for a in AMPLITUDES {
                let y = perturbed(&x, a);
                break_bonds(&bonds, &y, cs, &mut d_ref);
                let mut t = vec![0.0; n_bonds];
                let p = |i: usize| Some(params[block[i]]);
                elastic_bond_based::bond_force_states(&bonds, &horizon, &y, &d_ref, p, &mut t);
                let mut f_ref = vec![DVec3::ZERO; n];
                force_density(&bonds, &t, &y, &volume, &mut f_ref);
                if !in_place {
                    damage.n.clone_from(&damage.np1);
                }
                let mut f = vec![DVec3::ZERO; n];
                pool.install(|| {
                    bond_based::evaluate(
                        &bonds,
                        &y,
                        &volume,
                        &c,
                        Some(&rule),
                        None,
                        &mut damage,
                        &mut f,
                    )
                });
                assert_eq!(damage.is_binary(), bytes);
                let d = damage.np1_values().into_owned();
                assert_eq!(d, d_ref, "amplitude {a}: the same bonds break");
                let (diff, scale) = max_difference(&f, &f_ref);
                assert!(
                    diff <= 1e-12 * scale,
                    "amplitude {a}: |Δf| {diff:e} of {scale:e}"
                );
                out.push((f, d));
            }
            out
        };
        let one = run(1, false, false);
        let (n_broken, n_differ) = broken(&bonds, &one.last().unwrap().1);
        assert!(
            n_broken > 100 && n_differ > 20,
            "{n_broken} broken, {n_differ} one-sided"
        );
        assert!(
            one == run(3, false, false),
            "independent of the thread count"
        );
        assert!(
            one == run(2, true, false),
            "in-place damage gives the same bits"
        );
        assert!(
            one == run(3, true, true),
            "bytes in place give the same bits"
        );
    }

    /// Blocks of one rule have no mixed bond; ∞ everywhere is no damage at all.
    #[test]
    fn mixed_points_are_those_bonded_across_rules() {
        let (x, bonds, _, _) = lattice(5, 1.5);
        let uniform = CriticalStretches::with_mixed(vec![0.01; x.len()], &bonds);
        assert!(uniform.mixed.is_empty());
        let (_, s_c) = two_blocks(&x);
        let rule = CriticalStretches::with_mixed(s_c, &bonds);
        for (i, p) in x.iter().enumerate() {
            // Horizon 1.5 cells: the points within 1.5 of the plane x = 2 − ½ have a mixed bond.
            let across = (p.x - 1.5).abs() < 1.0;
            assert_eq!(rule.is_mixed(i), across, "point {i} at {p}");
        }
        let b = bonds.range(25).start; // point (1, 0, 0) → its first neighbour
        assert_eq!(
            rule.mixed_bond(&bonds, b),
            x[bonds.neighbors[b] as usize].x >= 2.0
        );
    }
}
