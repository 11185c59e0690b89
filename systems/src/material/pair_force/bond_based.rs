//! `Elastic Bond Based` on the pair-force path: one pass over each family.
//!
//! Per bond i → j: y_j gathered once, s = (|η| − ζ)/ζ (the expression of
//! `damage::critical_stretch` and `material::elastic_bond_based`, so the same bonds break in the
//! same step as in Peridigm's order), d^NP1 = 1 if s > s_c else d^N, and the pair force
//! (t_ij + t_ji) M_ij V_j with t_ij = ½(1−d)c_i s and t_ji = ½(1−d)c_j s (spec §3.2), added as
//! ½(1−d)(c_i + c_j)s. Bonds without force (broken) add nothing, as in the assembly.
use components::DVec3;
use components::binary_damage::DamageValue;
use components::bonds::{BondDamage, BondFamily};
use components::with_storage;

use super::per_point::{CriticalStretches, mixed_bond_based};
use super::simd::{self, Isa};
use crate::par;

/// f_i of point i; `damage_of(k, s)` gives (and records) the NP1 damage of the family's k-th
/// bond from its stretch.
#[inline(always)]
pub(super) fn point_force(
    bonds: &BondFamily,
    y: &[DVec3],
    volume: &[f64],
    micromodulus: &[f64],
    i: usize,
    mut damage_of: impl FnMut(usize, f64) -> f64,
) -> DVec3 {
    let (yi, ci) = (y[i], micromodulus[i]);
    let family = bonds.range(i);
    let bond_data = bonds.neighbors[family.clone()]
        .iter()
        .zip(&bonds.length[family]);
    let mut sum = DVec3::ZERO;
    for (k, (&j, &zeta)) in bond_data.enumerate() {
        let j = j as usize;
        let eta = y[j] - yi;
        let l = eta.length();
        let s = (l - zeta) / zeta;
        let d = damage_of(k, s);
        let t = 0.5 * (1.0 - d) * (ci + micromodulus[j]) * s;
        if t != 0.0 {
            sum += (t * (eta / l)) * volume[j];
        }
    }
    sum
}

/// f_i on the kernels `lanes` names ([`point_force`], or `simd::pmb_point_force` on an
/// instruction set).
#[inline(always)]
fn point_force_of(
    lanes: Option<Isa>,
    (bonds, y, volume, micromodulus): (&BondFamily, &[DVec3], &[f64], &[f64]),
    i: usize,
    damage_of: impl FnMut(usize, f64) -> f64,
) -> DVec3 {
    match lanes {
        None => point_force(bonds, y, volume, micromodulus, i, damage_of),
        Some(isa) => simd::pmb_point_force(isa, bonds, y, volume, micromodulus, i, damage_of),
    }
}

/// Bond damage (with `critical_stretch`) and the force density of every point, on the
/// kernels `lanes` names (`None`: the scalar [`point_force`]). Without d^N
/// (the compact layout) the damage is updated in place: each bond's d^NP1 is read as d^N just
/// before it is written, from `f64` or from one byte per bond (`components::binary_damage`;
/// the same body for both, and a byte reads as exactly the `f64` it stands for). Mixed bonds
/// (`per_point`) take two passes.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    bonds: &BondFamily,
    y: &[DVec3],
    volume: &[f64],
    micromodulus: &[f64],
    critical_stretch: Option<&CriticalStretches>,
    lanes: Option<Isa>,
    damage: &mut BondDamage,
    f: &mut [DVec3],
) {
    if let Some(c) = critical_stretch.filter(|c| !c.mixed.is_empty()) {
        mixed_bond_based(bonds, y, volume, micromodulus, c, damage, f);
        return;
    }
    let model = (bonds, y, volume, micromodulus);
    match critical_stretch.map(|c| &c.per_point[..]) {
        Some(s_c) if damage.n.is_empty() => with_storage!(damage.np1_storage_mut(), |d| {
            in_place(model, s_c, lanes, d, f)
        }),
        None => with_storage!(damage.np1_storage(), |d| {
            par::fill_per_point(f, |i| {
                let d_i = &d[bonds.range(i)];
                point_force_of(lanes, model, i, |k, _| d_i[k].value())
            })
        }),
        Some(s_c) => {
            let (d_n, d_np1) = (&damage.n, &mut damage.np1);
            par::for_each_point_and_family_mut(&bonds.offsets, f, d_np1, |i, f_i, d_i| {
                let (before, s_c) = (&d_n[bonds.range(i)], s_c[i]);
                *f_i = point_force_of(lanes, model, i, |k, s| {
                    let d = if s > s_c { 1.0 } else { before[k] };
                    d_i[k] = d;
                    d
                });
            });
        }
    }
}

/// [`evaluate`] with damage `d` updated in place (d^NP1 = 1 if s > s_c else d^N, d^N read
/// from the same slot just before).
fn in_place<D: DamageValue>(
    model: (&BondFamily, &[DVec3], &[f64], &[f64]),
    s_c: &[f64],
    lanes: Option<Isa>,
    d: &mut [D],
    f: &mut [DVec3],
) {
    par::for_each_point_and_family_mut(&model.0.offsets, f, d, |i, f_i, d| {
        let s_c = s_c[i];
        *f_i = point_force_of(lanes, model, i, |k, s| {
            d[k] = if s > s_c { D::BROKEN } else { d[k] };
            d[k].value()
        });
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::elastic_bond_based::{ElasticBondBasedParams, bond_force_states};
    use crate::material::force_density;
    use crate::material::pair_force::test_lattice::{
        broken_every, critical_stretch_reference, lattice, max_difference, perturbed,
    };

    /// On a perturbed lattice where some bonds break, the pair-force path gives Peridigm's
    /// order's force densities to rounding and exactly its broken bonds, on any thread count.
    #[test]
    fn matches_peridigm_order_to_rounding_and_breaks_the_same_bonds() {
        let (x, bonds, volume, horizon) = lattice(7, 2.015);
        let y = perturbed(&x, 0.02);
        let p = ElasticBondBasedParams {
            bulk_modulus: 1.0e3,
            thickness: None,
        };
        let s_c = 0.01;
        let n_bonds = bonds.n_bonds();
        let before = broken_every(&bonds, 11);
        // Peridigm's order.
        let d_ref = critical_stretch_reference(&bonds, &y, &before, s_c);
        let mut t = vec![0.0; n_bonds];
        bond_force_states(&bonds, &horizon, &y, &d_ref, |_| Some(p), &mut t);
        let mut f_ref = vec![DVec3::ZERO; x.len()];
        force_density(&bonds, &t, &y, &volume, &mut f_ref);
        // Pair forces, on 1 and 3 threads.
        let c: Vec<f64> = horizon.iter().map(|&h| p.micromodulus(h)).collect();
        let rule = CriticalStretches::uniform(s_c, x.len());
        let run = |threads: usize, mut damage: BondDamage| {
            let mut f = vec![DVec3::ZERO; x.len()];
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    evaluate(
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
            (f, damage)
        };
        let from_before = BondDamage {
            n: before.clone(),
            np1: vec![f64::NAN; n_bonds],
            binary: Vec::new(),
        };
        let ((f1, d1), (f3, d3)) = (run(1, from_before.clone()), run(3, from_before));
        let (d1, d3) = (d1.np1, d3.np1);
        let newly_broken = d_ref.iter().zip(&before).filter(|(a, b)| a != b).count();
        assert!(newly_broken > 50, "{newly_broken} bonds break");
        assert_eq!(d1, d_ref, "the same bonds break");
        let (diff, scale) = max_difference(&f1, &f_ref);
        assert!(diff <= 1e-13 * scale, "max |Δf| = {diff:e} of {scale:e}");
        assert!(f1 == f3 && d1 == d3, "independent of the thread count");
        // Without a damage model the bonds keep their damage and the force is the same law.
        let mut damage = BondDamage {
            n: d_ref.clone(),
            np1: d_ref.clone(),
            binary: Vec::new(),
        };
        let mut f = vec![DVec3::ZERO; x.len()];
        evaluate(&bonds, &y, &volume, &c, None, None, &mut damage, &mut f);
        assert_eq!(f, f1);
        // The compact layout's damage in place (no d^N), as f64 and as one byte per bond, on
        // 1 and 3 threads: the same bits.
        for binary in [false, true] {
            for threads in [1, 3] {
                let mut damage = BondDamage {
                    n: Vec::new(),
                    np1: before.clone(),
                    binary: Vec::new(),
                };
                assert!(damage.make_binary());
                if !binary {
                    damage.make_real();
                }
                let (mut f, mut damage) = run(threads, damage);
                assert_eq!(damage.is_binary(), binary);
                assert_eq!((&f, damage.np1_values().as_ref()), (&f1, &d1[..]));
                // Without a damage model the bytes are read as they are.
                evaluate(&bonds, &y, &volume, &c, None, None, &mut damage, &mut f);
                assert_eq!((&f, damage.np1_values().as_ref()), (&f1, &d1[..]));
            }
        }
    }
}
