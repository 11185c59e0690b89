//! `Elastic` (LPS) on the pair-force path: two passes over each family.
//!
//! θ_i needs every bond of i before any force, so pass 1 tests the critical stretch and sums
//! θ_i = 3/m_i Σ (1−d) ω ζ e V_j with the expression of `material::elastic::dilatation` (in
//! family order with the scalar kernels, so θ is bit-identical to Peridigm's order; in the
//! lanes' order with the default lane kernels, `simd`, so it differs by rounding); then every point
//! forms α_i = 15G/m_i and c_i = θ_i(3K/m_i − α_i/3) once; pass 2 adds the pair force
//! (t_ij + t_ji) M_ij V_j with t_ij = (1−d)(ω c_i ζ + (1−d) ω α_i e) (spec §3.1) and t_ji the
//! same with α_j, c_j gathered from the neighbour (LAMMPS gathers θ_j and m_j and divides per
//! bond instead).
use components::DVec3;
use components::binary_damage::DamageValue;
use components::bonds::{BondDamage, BondFamily};
use components::with_storage;

use super::per_point::{CriticalStretches, mixed_lps_force};
use super::simd::{self, Isa};
use crate::par;

/// What both passes read.
pub struct LpsInput<'a> {
    /// The families.
    pub bonds: &'a BondFamily,
    /// ω per bond (equal at both copies of a bond); empty where the compact layout released
    /// it (every weight 1).
    pub omega: &'a [f64],
    /// Ones as long as the longest family, read for ω where `omega` is empty.
    pub unit_omega: &'a [f64],
    /// Current positions.
    pub y: &'a [DVec3],
    /// Point volumes.
    pub volume: &'a [f64],
    /// Weighted volumes m_i.
    pub m: &'a [f64],
    /// [K_i, G_i] of every point (`per_point`).
    pub moduli: &'a [[f64; 2]],
    /// s_c of every point, `None` without damage (`per_point`).
    pub critical_stretch: Option<&'a CriticalStretches>,
    /// The lane kernels' instruction set (`simd`), `None` for the scalar kernels.
    pub lanes: Option<Isa>,
}

impl LpsInput<'_> {
    /// ω of the bonds `family`: stored, or ones (×1 is exact, so the bits are those of a
    /// stored ω = 1).
    #[inline(always)]
    pub(super) fn omega_of(&self, family: std::ops::Range<usize>) -> &[f64] {
        if self.omega.is_empty() {
            &self.unit_omega[..family.len()]
        } else {
            &self.omega[family]
        }
    }
}

/// f_i on the input's kernels ([`point_force`] or `simd::lps_point_force`).
#[inline(always)]
fn point_force_of<D: DamageValue>(
    input: &LpsInput,
    constants: &[[f64; 2]],
    d_i: &[D],
    i: usize,
) -> DVec3 {
    match input.lanes {
        None => point_force(input, constants, d_i, i),
        Some(isa) => simd::lps_point_force(isa, input, constants, d_i, i),
    }
}

/// θ_i; `damage_of(k, e)` gives (and records) the NP1 damage of the family's k-th bond from
/// its extension e = |η| − ζ.
#[inline(always)]
fn dilatation(
    input: &LpsInput,
    i: usize,
    mut damage_of: impl FnMut(usize, f64, f64) -> f64,
) -> f64 {
    if input.m[i] == 0.0 {
        return 0.0;
    }
    if let Some(isa) = input.lanes {
        return simd::lps_dilatation(isa, input, i, damage_of);
    }
    let LpsInput {
        bonds, y, volume, ..
    } = *input;
    let yi = y[i];
    let family = bonds.range(i);
    let bond_data = bonds.neighbors[family.clone()]
        .iter()
        .zip(&bonds.length[family.clone()])
        .zip(input.omega_of(family));
    let mut sum = 0.0;
    for (k, ((&j, &zeta), &w)) in bond_data.enumerate() {
        let j = j as usize;
        let e = (y[j] - yi).length() - zeta;
        let d = damage_of(k, e, zeta);
        sum += (1.0 - d) * w * zeta * e * volume[j];
    }
    3.0 * sum / input.m[i]
}

/// f_i from the pair force of every bond of i.
#[inline(always)]
fn point_force<D: DamageValue>(
    input: &LpsInput,
    constants: &[[f64; 2]],
    d_i: &[D],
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
        .zip(input.omega_of(family))
        .zip(d_i);
    let mut sum = DVec3::ZERO;
    for (((&j, &zeta), &w), &d) in bond_data {
        let (j, d) = (j as usize, d.value());
        let eta = y[j] - yi;
        let l = eta.length();
        let [alpha_j, c_j] = constants[j];
        let t =
            (1.0 - d) * (w * (c_i + c_j) * zeta + (1.0 - d) * w * (alpha_i + alpha_j) * (l - zeta));
        if t != 0.0 {
            sum += (t * (eta / l)) * volume[j];
        }
    }
    sum
}

/// Bond damage (with a critical stretch), θ, the per-point constants and the force density of
/// every point.
pub fn evaluate(
    input: &LpsInput,
    damage: &mut BondDamage,
    theta: &mut [f64],
    constants: &mut [[f64; 2]],
    f: &mut [DVec3],
) {
    damage_and_dilatation(input, damage, theta);
    force(input, damage, theta, constants, f);
}

/// Pass 1: bond damage (with a critical stretch) and θ of every point with a family. Without
/// d^N (the compact layout) the damage is updated in place: each bond's d^NP1 is read as d^N
/// just before it is written, from `f64` or from one byte per bond
/// (`components::binary_damage`; one body for both).
pub fn damage_and_dilatation(input: &LpsInput, damage: &mut BondDamage, theta: &mut [f64]) {
    let bonds = input.bonds;
    match input.critical_stretch.map(|c| &c.per_point[..]) {
        Some(s_c) if damage.n.is_empty() => with_storage!(damage.np1_storage_mut(), |d| {
            in_place(input, s_c, d, theta)
        }),
        None => with_storage!(damage.np1_storage(), |d| {
            par::fill_per_point(theta, |i| {
                let d_i = &d[bonds.range(i)];
                dilatation(input, i, |k, _, _| d_i[k].value())
            })
        }),
        Some(s_c) => {
            let (d_n, d_np1) = (&damage.n, &mut damage.np1);
            par::for_each_point_and_family_mut(&bonds.offsets, theta, d_np1, |i, theta_i, d_i| {
                let (before, s_c) = (&d_n[bonds.range(i)], s_c[i]);
                *theta_i = dilatation(input, i, |k, e, zeta| {
                    let d = if e / zeta > s_c { 1.0 } else { before[k] };
                    d_i[k] = d;
                    d
                });
            });
        }
    }
}

/// Pass 1 with damage `d` updated in place.
fn in_place<D: DamageValue>(input: &LpsInput, s_c: &[f64], d: &mut [D], theta: &mut [f64]) {
    par::for_each_point_and_family_mut(&input.bonds.offsets, theta, d, |i, t, d| {
        let s_c = s_c[i];
        *t = dilatation(input, i, |k, e, zeta| {
            d[k] = if e / zeta > s_c { D::BROKEN } else { d[k] };
            d[k].value()
        });
    });
}

/// Pass 2: the per-point constants from θ and m, and the force density of every point.
pub fn force(
    input: &LpsInput,
    damage: &BondDamage,
    theta: &[f64],
    constants: &mut [[f64; 2]],
    f: &mut [DVec3],
) {
    let bonds = input.bonds;
    par::fill_per_point(constants, |i| {
        let ([k, g], m) = (input.moduli[i], input.m[i]);
        if m == 0.0 {
            // Peridigm gives such a point no force state; its bonds get only the far end's.
            return [0.0; 2];
        }
        let alpha = 15.0 * g / m;
        [alpha, theta[i] * (3.0 * k / m - alpha / 3.0)]
    });
    let constants = &*constants;
    let mixed = input.critical_stretch.filter(|c| !c.mixed.is_empty());
    with_storage!(damage.np1_storage(), |d| {
        par::fill_per_point(f, |i| match mixed {
            Some(c) if c.is_mixed(i) => mixed_lps_force(input, constants, d, i),
            _ => point_force_of(input, constants, &d[bonds.range(i)], i),
        })
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::elastic::{ElasticParams, bond_force_states, dilatation, weighted_volume};
    use crate::material::force_density;
    use crate::material::pair_force::test_lattice::{
        broken_every, critical_stretch_reference, lattice, max_difference, perturbed,
    };

    /// On a perturbed lattice where some bonds break, with ω = 1/ζ: θ bit-identical to
    /// Peridigm's order, the same broken bonds, force densities equal to rounding, and the same
    /// bits on 1 and 3 threads.
    #[test]
    fn matches_peridigm_order_to_rounding_and_breaks_the_same_bonds() {
        let (x, bonds, volume, _) = lattice(7, 2.015);
        let y = perturbed(&x, 0.02);
        let p = ElasticParams {
            bulk_modulus: 1.0e3,
            shear_modulus: 6.0e2,
            thermal_expansion: 0.0,
            compute_partial_stress: false,
        };
        let s_c = 0.01;
        let n_bonds = bonds.n_bonds();
        let omega: Vec<f64> = bonds.length.iter().map(|z| 1.0 / z).collect();
        let mut m = vec![0.0; x.len()];
        weighted_volume(&bonds, &omega, &volume, |_| true, &mut m);
        let before = broken_every(&bonds, 13);
        // Peridigm's order.
        let d_ref = critical_stretch_reference(&bonds, &y, &before, s_c);
        let mut theta_ref = vec![0.0; x.len()];
        dilatation(
            &bonds,
            &omega,
            &y,
            &volume,
            &d_ref,
            &m,
            |_| Some(0.0),
            &mut theta_ref,
        );
        let mut t = vec![0.0; n_bonds];
        let no_dt = vec![0.0; x.len()];
        bond_force_states(
            &bonds,
            &omega,
            &y,
            &d_ref,
            &m,
            &theta_ref,
            &no_dt,
            |_| Some(p),
            &mut t,
        );
        let mut f_ref = vec![DVec3::ZERO; x.len()];
        force_density(&bonds, &t, &y, &volume, &mut f_ref);
        let input = LpsInput {
            bonds: &bonds,
            omega: &omega,
            unit_omega: &[],
            y: &y,
            volume: &volume,
            m: &m,
            moduli: &vec![[p.bulk_modulus, p.shear_modulus]; x.len()],
            critical_stretch: Some(&CriticalStretches::uniform(s_c, x.len())),
            lanes: None,
        };
        let run = |threads: usize| {
            let mut damage = BondDamage {
                n: before.clone(),
                np1: vec![f64::NAN; n_bonds],
                binary: Vec::new(),
            };
            let mut theta = vec![f64::NAN; x.len()];
            let mut constants = vec![[0.0; 2]; x.len()];
            let mut f = vec![DVec3::ZERO; x.len()];
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| evaluate(&input, &mut damage, &mut theta, &mut constants, &mut f));
            (f, damage.np1, theta)
        };
        let (f1, d1, theta1) = run(1);
        let (f3, d3, theta3) = run(3);
        let newly_broken = d_ref.iter().zip(&before).filter(|(a, b)| a != b).count();
        assert!(newly_broken > 50, "{newly_broken} bonds break");
        assert_eq!(d1, d_ref, "the same bonds break");
        assert_eq!(theta1, theta_ref, "θ bit for bit");
        let (diff, scale) = max_difference(&f1, &f_ref);
        assert!(diff <= 1e-13 * scale, "max |Δf| = {diff:e} of {scale:e}");
        assert!(
            f1 == f3 && d1 == d3 && theta1 == theta3,
            "independent of the thread count"
        );
    }

    /// The compact layout's damage in place (no d^N), as f64 or one byte per bond, and unit ω
    /// from a slice of ones give the bits of d^N, d^NP1 and a stored ω = 1.
    #[test]
    fn in_place_damage_and_unit_omega_give_the_same_bits() {
        let (x, bonds, volume, _) = lattice(6, 2.015);
        let y = perturbed(&x, 0.02);
        let omega = vec![1.0; bonds.n_bonds()];
        let ones = vec![1.0; 32];
        let mut m = vec![0.0; x.len()];
        weighted_volume(&bonds, &omega, &volume, |_| true, &mut m);
        let before = broken_every(&bonds, 13);
        let run = |omega: &[f64], unit_omega: &[f64], n: Vec<f64>, binary: bool| {
            let input = LpsInput {
                bonds: &bonds,
                omega,
                unit_omega,
                y: &y,
                volume: &volume,
                m: &m,
                moduli: &vec![[1.0e3, 6.0e2]; x.len()],
                critical_stretch: Some(&CriticalStretches::uniform(0.01, x.len())),
                lanes: None,
            };
            let mut damage = BondDamage {
                n,
                np1: before.clone(),
                binary: Vec::new(),
            };
            assert_eq!(damage.make_binary(), binary);
            let mut theta = vec![0.0; x.len()];
            let mut constants = vec![[0.0; 2]; x.len()];
            let mut f = vec![DVec3::ZERO; x.len()];
            evaluate(&input, &mut damage, &mut theta, &mut constants, &mut f);
            assert_eq!(damage.is_binary(), binary);
            (f, damage.np1_values().into_owned(), theta)
        };
        let stored = run(&omega, &[], before.clone(), false);
        let compact = run(&[], &ones, Vec::new(), true);
        assert!(stored.1 != before, "bonds break");
        assert_eq!(stored, compact);
        // Without a damage model the bytes are read as they are.
        let input = LpsInput {
            bonds: &bonds,
            omega: &[],
            unit_omega: &ones,
            y: &y,
            volume: &volume,
            m: &m,
            moduli: &vec![[1.0e3, 6.0e2]; x.len()],
            critical_stretch: None,
            lanes: None,
        };
        let mut damage = BondDamage {
            n: Vec::new(),
            np1: compact.1.clone(),
            binary: Vec::new(),
        };
        assert!(damage.make_binary());
        let (mut theta, mut constants) = (vec![0.0; x.len()], vec![[0.0; 2]; x.len()]);
        let mut f = vec![DVec3::ZERO; x.len()];
        evaluate(&input, &mut damage, &mut theta, &mut constants, &mut f);
        assert_eq!((f, theta), (stored.0, stored.2));
    }
}
