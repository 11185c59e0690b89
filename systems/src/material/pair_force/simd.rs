//! The pair-force kernels four bonds at a time (issue 25): `Elastic Bond Based` and both passes
//! of `Elastic`, across the bonds of one point.
//!
//! A point's bonds are taken in chunks of [`LANES`] = 4 in family order: the neighbours'
//! positions and per-point constants are gathered with scalar loads into the lanes (y_j is a
//! 24-byte `DVec3`; no gather instruction is used), then |η|, the stretch, the force magnitude and the
//! contribution of each bond are computed lane by lane with the scalar kernels' expressions and
//! operation order (`bond_based::point_force`, `lps::dilatation`, `lps::point_force`): vector
//! square roots and divisions are correctly rounded per lane and nothing is fused, so every
//! bond's stretch, damage decision and contribution has the scalar kernel's bits. The damage
//! test of each lane calls the scalar path's own closure (`d = if s > s_c { broken } else
//! { d }`, stored as a byte or an `f64`), in bond order, so the same bonds break. A bond
//! without force adds an exact zero (a branch-free select) where the scalar loop skips it.
//!
//! The whole chunks of a family are read as `[_; 4]` arrays (`slice::as_chunks`), and only the
//! last, partial one goes through the padded path: a loop that tested every lane for the
//! family's end and bounds-checked every bond array spent about a third of its instructions
//! on that. Done for all three kernels on 25 Dec 2026, it took disk_impact's shortened run on
//! one thread from 10.1 s to 5.7 s (`docs/PERFORMANCE.md`, "Whole chunks"). `Elastic`'s first
//! pass had stayed scalar (in the padded form its lanes measured within 4 % of the scalar
//! loop); in whole chunks it is faster, and θ now sums in the lanes' order too.
//!
//! **What changes is the order of each point's sum:** lane l accumulates bonds l, l + 4,
//! l + 8, …; the last partial chunk fills lanes 0, 1, … (its empty lanes add zero), and after
//! the loop the lanes are added as ((lane 0 + lane 1) + lane 2) + lane 3. That order is fixed
//! by the family alone, so results stay independent of the thread count and are the same bits
//! on every machine: the kernel bodies are written once over `Lanes4`, whose AVX2
//! implementation (`__m256d` intrinsics, in functions compiled with AVX2 and chosen at run
//! time) and portable one (arrays, any target, `Isa::portable`) do the same IEEE operations
//! lane by lane, which `tests::avx2_and_portable_give_the_same_bits` checks. Against the scalar
//! kernels (family order, `--scalar-kernels`) the sums differ by rounding, below 1e-14 of the
//! largest force on the test lattice (`docs/PERFORMANCE.md` "SIMD across a point's bonds").
//! AVX-512 is not used (not tried): eight lanes would change the sum order again unless they
//! fed the same four accumulators.
use components::DVec3;
use components::binary_damage::DamageValue;
use components::bonds::BondFamily;

use super::lps::LpsInput;

/// Bonds per chunk, and accumulators per component.
pub const LANES: usize = 4;

type Lanes = [f64; LANES];

/// The instruction set the lane kernels are compiled for. Only [`Isa::detect`] gives AVX2,
/// where the CPU has it, so the `unsafe` calls below run only where they may.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Isa(Target);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Target {
    Avx2,
    Portable,
}

impl Isa {
    /// AVX2 where this CPU has it (checked at run time), else the portable build.
    pub fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Isa(Target::Avx2);
        }
        Isa::portable()
    }

    /// The portable build of the same loop (baseline instructions): the same bits.
    pub fn portable() -> Isa {
        Isa(Target::Portable)
    }

    /// The name the benches print.
    pub fn name(self) -> &'static str {
        match self.0 {
            Target::Avx2 => "avx2",
            Target::Portable => "portable",
        }
    }
}

/// Four `f64` lanes and the operations the kernels use, each correctly rounded lane by lane
/// (IEEE 754 add, sub, mul, div, sqrt; no fused multiply-add), so that both implementations
/// give the same bits.
trait Lanes4: Copy {
    fn splat(x: f64) -> Self;
    fn from_array(a: Lanes) -> Self;
    fn to_array(self) -> Lanes;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    fn sqrt(self) -> Self;
    /// `c` where `t != 0` (true for NaN, as the scalar test), else +0.
    fn where_nonzero(t: Self, c: Self) -> Self;
}

/// The portable lanes: plain arrays, lane by lane.
#[derive(Clone, Copy)]
struct Portable(Lanes);

impl Lanes4 for Portable {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Portable([x; LANES])
    }
    #[inline(always)]
    fn from_array(a: Lanes) -> Self {
        Portable(a)
    }
    #[inline(always)]
    fn to_array(self) -> Lanes {
        self.0
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Portable(std::array::from_fn(|l| self.0[l] + o.0[l]))
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Portable(std::array::from_fn(|l| self.0[l] - o.0[l]))
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Portable(std::array::from_fn(|l| self.0[l] * o.0[l]))
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Portable(std::array::from_fn(|l| self.0[l] / o.0[l]))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Portable(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn where_nonzero(t: Self, c: Self) -> Self {
        Portable(std::array::from_fn(|l| {
            if t.0[l] != 0.0 { c.0[l] } else { 0.0 }
        }))
    }
}

/// AVX2 lanes: one `__m256d`. Used only inside the `#[target_feature(enable = "avx2")]`
/// kernels below, which [`Isa`] lets run only on a CPU with AVX2.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Avx2(std::arch::x86_64::__m256d);

#[cfg(target_arch = "x86_64")]
impl Lanes4 for Avx2 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY (every method): inlined only into the AVX2 kernels (see the type).
        unsafe { Avx2(std::arch::x86_64::_mm256_set1_pd(x)) }
    }
    #[inline(always)]
    fn from_array(a: Lanes) -> Self {
        unsafe { Avx2(std::arch::x86_64::_mm256_loadu_pd(a.as_ptr())) }
    }
    #[inline(always)]
    fn to_array(self) -> Lanes {
        let mut a = [0.0; LANES];
        unsafe { std::arch::x86_64::_mm256_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        unsafe { Avx2(std::arch::x86_64::_mm256_add_pd(self.0, o.0)) }
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        unsafe { Avx2(std::arch::x86_64::_mm256_sub_pd(self.0, o.0)) }
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        unsafe { Avx2(std::arch::x86_64::_mm256_mul_pd(self.0, o.0)) }
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        unsafe { Avx2(std::arch::x86_64::_mm256_div_pd(self.0, o.0)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Avx2(std::arch::x86_64::_mm256_sqrt_pd(self.0)) }
    }
    #[inline(always)]
    fn where_nonzero(t: Self, c: Self) -> Self {
        use std::arch::x86_64::*;
        unsafe {
            let zero = _mm256_setzero_pd();
            Avx2(_mm256_blendv_pd(
                zero,
                c.0,
                _mm256_cmp_pd::<_CMP_NEQ_UQ>(t.0, zero),
            ))
        }
    }
}

/// The neighbour ids and ζ of the chunk at `k0` of a family, padded past its end with the
/// point itself and ζ = 1 (η = 0, a finite stretch of −1, damage 1: no force, no θ).
#[inline(always)]
fn chunk(neighbors: &[u32], lengths: &[f64], i: usize, k0: usize) -> ([usize; LANES], Lanes) {
    let valid = (neighbors.len() - k0).min(LANES);
    let js = std::array::from_fn(|l| {
        if l < valid {
            neighbors[k0 + l] as usize
        } else {
            i
        }
    });
    let zeta = std::array::from_fn(|l| if l < valid { lengths[k0 + l] } else { 1.0 });
    (js, zeta)
}

/// `per_bond(k)` for the chunk's bonds, `pad` for its padded lanes.
#[inline(always)]
fn per_lane<V: Lanes4>(
    n: usize,
    k0: usize,
    pad: f64,
    mut per_bond: impl FnMut(usize, usize) -> f64,
) -> V {
    V::from_array(std::array::from_fn(|l| {
        if k0 + l < n { per_bond(k0 + l, l) } else { pad }
    }))
}

/// η = y_j − y_i of each lane, by component, and |η| as `DVec3::length` forms it.
#[inline(always)]
fn bond_vectors<V: Lanes4>(y: &[DVec3], yi: DVec3, js: &[usize; LANES]) -> ([V; 3], V) {
    let eta = [
        V::from_array(js.map(|j| y[j].x)).sub(V::splat(yi.x)),
        V::from_array(js.map(|j| y[j].y)).sub(V::splat(yi.y)),
        V::from_array(js.map(|j| y[j].z)).sub(V::splat(yi.z)),
    ];
    let len = (eta[0].mul(eta[0]).add(eta[1].mul(eta[1])))
        .add(eta[2].mul(eta[2]))
        .sqrt();
    (eta, len)
}

/// acc += (t η/|η|) V_j lane by lane, adding exactly zero where t = 0 (the scalar loops skip
/// such a bond; the select also drops the 0/0 of a padded lane).
#[inline(always)]
fn accumulate<V: Lanes4>(acc: &mut [V; 3], t: V, eta: &[V; 3], len: V, vj: V) {
    for (a, e) in acc.iter_mut().zip(eta) {
        *a = a.add(V::where_nonzero(t, t.mul(e.div(len)).mul(vj)));
    }
}

/// The fixed horizontal order: ((lane 0 + lane 1) + lane 2) + lane 3.
#[inline(always)]
fn horizontal<V: Lanes4>(a: V) -> f64 {
    let a = a.to_array();
    ((a[0] + a[1]) + a[2]) + a[3]
}

#[inline(always)]
fn horizontal3<V: Lanes4>(acc: &[V; 3]) -> DVec3 {
    DVec3::new(horizontal(acc[0]), horizontal(acc[1]), horizontal(acc[2]))
}

/// PMB f_i (`bond_based::point_force`, same arguments) in lanes.
#[inline(always)]
fn pmb_lanes<V: Lanes4, F: FnMut(usize, f64) -> f64>(
    bonds: &BondFamily,
    y: &[DVec3],
    volume: &[f64],
    micromodulus: &[f64],
    i: usize,
    mut damage_of: F,
) -> DVec3 {
    let (yi, ci) = (y[i], V::splat(micromodulus[i]));
    let family = bonds.range(i);
    let (neighbors, lengths) = (&bonds.neighbors[family.clone()], &bonds.length[family]);
    let n = neighbors.len();
    let mut acc = [V::splat(0.0); 3];
    // Whole chunks as `[_; 4]` arrays, then the padded last one (as `lps_force_lanes`).
    let full = n / LANES * LANES;
    let (n4, _) = neighbors[..full].as_chunks::<LANES>();
    let (z4, _) = lengths[..full].as_chunks::<LANES>();
    for (c, (js, zeta)) in n4.iter().zip(z4).enumerate() {
        let js = js.map(|j| j as usize);
        let (eta, len, s) = stretch::<V>(y, yi, &js, V::from_array(*zeta));
        let s_l = s.to_array();
        let d = V::from_array(std::array::from_fn(|l| damage_of(LANES * c + l, s_l[l])));
        let lanes = (eta, len, s, d);
        pmb_chunk(&mut acc, ci, (volume, micromodulus), &js, lanes);
    }
    if full < n {
        let (js, zeta) = chunk(neighbors, lengths, i, full);
        let (eta, len, s) = stretch::<V>(y, yi, &js, V::from_array(zeta));
        let s_l = s.to_array();
        let d: V = per_lane(n, full, 1.0, |k, l| damage_of(k, s_l[l]));
        pmb_chunk(&mut acc, ci, (volume, micromodulus), &js, (eta, len, s, d));
    }
    horizontal3(&acc)
}

/// η, |η| and the stretch s = (|η| − ζ)/ζ of a chunk's bonds.
#[inline(always)]
fn stretch<V: Lanes4>(y: &[DVec3], yi: DVec3, js: &[usize; LANES], zeta: V) -> ([V; 3], V, V) {
    let (eta, len) = bond_vectors::<V>(y, yi, js);
    (eta, len, len.sub(zeta).div(zeta))
}

/// One chunk's PMB pair forces ½(1 − d)(c_i + c_j) s into `acc`.
#[inline(always)]
fn pmb_chunk<V: Lanes4>(
    acc: &mut [V; 3],
    ci: V,
    (volume, micromodulus): (&[f64], &[f64]),
    js: &[usize; LANES],
    (eta, len, s, d): ([V; 3], V, V, V),
) {
    let cj = V::from_array(js.map(|j| micromodulus[j]));
    let t = V::splat(0.5)
        .mul(V::splat(1.0).sub(d))
        .mul(ci.add(cj))
        .mul(s);
    accumulate(acc, t, &eta, len, V::from_array(js.map(|j| volume[j])));
}

/// LPS θ_i (`lps::dilatation`, same arguments; the caller has taken the points with
/// m_i = 0) in lanes: every bond's extension and damage decision are the scalar pass's bits
/// (`damage_of` is called lane by lane, in bond order), the sum is in the lanes' order.
#[inline(always)]
fn lps_dilatation_lanes<V: Lanes4, F: FnMut(usize, f64, f64) -> f64>(
    input: &LpsInput,
    i: usize,
    mut damage_of: F,
) -> f64 {
    let LpsInput {
        bonds, y, volume, ..
    } = *input;
    let yi = y[i];
    let family = bonds.range(i);
    let omega = input.omega_of(family.clone());
    let (neighbors, lengths) = (&bonds.neighbors[family.clone()], &bonds.length[family]);
    let n = neighbors.len();
    let mut acc = V::splat(0.0);
    let full = n / LANES * LANES;
    let (n4, _) = neighbors[..full].as_chunks::<LANES>();
    let (z4, _) = lengths[..full].as_chunks::<LANES>();
    let (w4, _) = omega[..full].as_chunks::<LANES>();
    for (c, ((js, zeta), w)) in n4.iter().zip(z4).zip(w4).enumerate() {
        let js = js.map(|j| j as usize);
        let e = bond_vectors::<V>(y, yi, &js).1.sub(V::from_array(*zeta));
        let e_l = e.to_array();
        let d = V::from_array(std::array::from_fn(|l| {
            damage_of(LANES * c + l, e_l[l], zeta[l])
        }));
        let vj = V::from_array(js.map(|j| volume[j]));
        acc = acc.add(theta_term(
            d,
            V::from_array(*w),
            V::from_array(*zeta),
            e,
            vj,
        ));
    }
    if full < n {
        let (js, zeta) = chunk(neighbors, lengths, i, full);
        let e = bond_vectors::<V>(y, yi, &js).1.sub(V::from_array(zeta));
        let e_l = e.to_array();
        // A padded lane has d = 1, so it adds (1 − 1)·… = ±0.
        let d: V = per_lane(n, full, 1.0, |k, l| damage_of(k, e_l[l], zeta[l]));
        let w: V = per_lane(n, full, 1.0, |k, _| omega[k]);
        let vj = V::from_array(js.map(|j| volume[j]));
        acc = acc.add(theta_term(d, w, V::from_array(zeta), e, vj));
    }
    3.0 * horizontal(acc) / input.m[i]
}

/// (1 − d) ω ζ e V_j, in the scalar pass's order.
#[inline(always)]
fn theta_term<V: Lanes4>(d: V, w: V, zeta: V, e: V, vj: V) -> V {
    V::splat(1.0).sub(d).mul(w).mul(zeta).mul(e).mul(vj)
}

/// LPS f_i (`lps::point_force`, same arguments) in lanes.
///
/// The family's whole chunks of four bonds first, read as `[_; 4]` arrays (no per-lane end
/// test, no bounds check on the bond arrays: a third of the loop's instructions were those),
/// then the padded last chunk; the same lanes and order as one padded loop, so the same bits.
#[inline(always)]
fn lps_force_lanes<V: Lanes4, D: DamageValue>(
    input: &LpsInput,
    constants: &[[f64; 2]],
    d_i: &[D],
    i: usize,
) -> DVec3 {
    let LpsInput {
        bonds, y, volume, ..
    } = *input;
    let [alpha_i, c_i] = constants[i];
    let at_i = (y[i], V::splat(alpha_i), V::splat(c_i));
    let family = bonds.range(i);
    let omega = input.omega_of(family.clone());
    let (neighbors, lengths) = (&bonds.neighbors[family.clone()], &bonds.length[family]);
    let n = neighbors.len();
    let mut acc = [V::splat(0.0); 3];
    let full = n / LANES * LANES;
    let (n4, _) = neighbors[..full].as_chunks::<LANES>();
    let (z4, _) = lengths[..full].as_chunks::<LANES>();
    let (d4, _) = d_i[..full].as_chunks::<LANES>();
    let (w4, _) = omega[..full].as_chunks::<LANES>();
    for (((js, zeta), d), w) in n4.iter().zip(z4).zip(d4).zip(w4) {
        let d = V::from_array(d.map(|d| d.value()));
        let js = js.map(|j| j as usize);
        let lanes = (V::from_array(*zeta), d, V::from_array(*w));
        lps_force_chunk(&mut acc, &at_i, (y, volume, constants), js, lanes);
    }
    if full < n {
        let (js, zeta) = chunk(neighbors, lengths, i, full);
        let d: V = per_lane(n, full, 1.0, |k, _| d_i[k].value());
        let w: V = per_lane(n, full, 1.0, |k, _| omega[k]);
        let lanes = (V::from_array(zeta), d, w);
        lps_force_chunk(&mut acc, &at_i, (y, volume, constants), js, lanes);
    }
    horizontal3(&acc)
}

/// One chunk of [`lps_force_lanes`]: the bonds to `js` with (ζ, d, ω) in lanes, from the
/// point at `yi` with (α_i, c_i), reading (y, V, [α, c]) of the neighbours. A function, not a
/// closure, so that it is inlined into the AVX2 build.
#[inline(always)]
fn lps_force_chunk<V: Lanes4>(
    acc: &mut [V; 3],
    &(yi, alpha_i, c_i): &(DVec3, V, V),
    (y, volume, constants): (&[DVec3], &[f64], &[[f64; 2]]),
    js: [usize; LANES],
    (zeta, d, w): (V, V, V),
) {
    let (eta, len) = bond_vectors::<V>(y, yi, &js);
    let alpha_j = V::from_array(js.map(|j| constants[j][0]));
    let c_j = V::from_array(js.map(|j| constants[j][1]));
    let broken = V::splat(1.0).sub(d);
    let dilatational = w.mul(c_i.add(c_j)).mul(zeta);
    let deviatoric = broken.mul(w).mul(alpha_i.add(alpha_j)).mul(len.sub(zeta));
    let t = broken.mul(dilatational.add(deviatoric));
    accumulate(acc, t, &eta, len, V::from_array(js.map(|j| volume[j])));
}

/// One kernel compiled twice: `$avx2` with AVX2 enabled (its body inlined, so LLVM vectorises
/// the lanes 4 wide) and the dispatcher `$name`, which runs the portable build elsewhere.
macro_rules! dispatched {
    ($(#[$doc:meta])* $name:ident, $avx2:ident, $body:ident,
     <$($g:ident: $bound:path),*>($($arg:ident: $ty:ty),*) -> $ret:ty) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2<$($g: $bound),*>($($arg: $ty),*) -> $ret {
            $body::<Avx2, $($g),*>($($arg),*)
        }

        $(#[$doc])*
        #[inline]
        pub fn $name<$($g: $bound),*>(isa: Isa, $($arg: $ty),*) -> $ret {
            match isa.0 {
                // SAFETY: `Target::Avx2` is made only by `Isa::detect`, after it found AVX2.
                #[cfg(target_arch = "x86_64")]
                Target::Avx2 => unsafe { $avx2($($arg),*) },
                _ => $body::<Portable, $($g),*>($($arg),*),
            }
        }
    };
}

dispatched!(
    /// `bond_based::point_force` four bonds at a time on `isa`.
    pmb_point_force, pmb_avx2, pmb_lanes,
    <F: FnMut(usize, f64) -> f64>(
        bonds: &BondFamily, y: &[DVec3], volume: &[f64], micromodulus: &[f64], i: usize,
        damage_of: F
    ) -> DVec3
);

dispatched!(
    /// `lps::dilatation` four bonds at a time on `isa`.
    lps_dilatation, lps_dilatation_avx2, lps_dilatation_lanes,
    <F: FnMut(usize, f64, f64) -> f64>(input: &LpsInput, i: usize, damage_of: F) -> f64
);

dispatched!(
    /// `lps::point_force` four bonds at a time on `isa`.
    lps_point_force, lps_force_avx2, lps_force_lanes,
    <D: DamageValue>(input: &LpsInput, constants: &[[f64; 2]], d_i: &[D], i: usize) -> DVec3
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::elastic::weighted_volume;
    use crate::material::pair_force::test_lattice::{
        broken_every, lattice, max_difference, perturbed,
    };
    use crate::material::pair_force::{bond_based, lps};
    use components::bonds::BondDamage;

    /// The lattice of the tests: 7³ points, horizon 2.015 (families of 6 to 32 bonds, so every
    /// remainder of a chunk occurs), positions perturbed by ±0.02 so that bonds break at
    /// s_c = 0.01, every 11th bond broken before.
    fn problem() -> (BondFamily, Vec<DVec3>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let (x, bonds, volume, horizon) = lattice(7, 2.015);
        let y = perturbed(&x, 0.02);
        let before = broken_every(&bonds, 11);
        let remainders: std::collections::BTreeSet<usize> =
            (0..x.len()).map(|i| bonds.count(i) % LANES).collect();
        assert_eq!(remainders.len(), LANES, "{remainders:?}");
        (bonds, y, volume, horizon, before)
    }

    /// The three damage storages of the PMB kernel (d^N and d^NP1; in place as `f64`; in
    /// place as bytes) and no damage model, on `lanes` and `threads`: (f, d^NP1) of each.
    fn pmb_runs(lanes: Option<Isa>, threads: usize) -> Vec<(Vec<DVec3>, Vec<f64>)> {
        let (bonds, y, volume, horizon, before) = problem();
        let c: Vec<f64> = horizon.iter().map(|h| 1.0e3 / h.powi(4)).collect();
        let storages = [
            (
                before.clone(),
                vec![f64::NAN; before.len()],
                false,
                Some(0.01),
            ),
            (Vec::new(), before.clone(), false, Some(0.01)),
            (Vec::new(), before.clone(), true, Some(0.01)),
            (Vec::new(), before.clone(), true, None),
        ];
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        storages
            .into_iter()
            .map(|(n, np1, binary, s_c)| {
                let mut damage = BondDamage {
                    n,
                    np1,
                    binary: Vec::new(),
                };
                if binary {
                    assert!(damage.make_binary());
                }
                let mut f = vec![DVec3::ZERO; y.len()];
                let rule = s_c.map(|s| super::super::CriticalStretches::uniform(s, y.len()));
                pool.install(|| {
                    bond_based::evaluate(
                        &bonds,
                        &y,
                        &volume,
                        &c,
                        rule.as_ref(),
                        lanes,
                        &mut damage,
                        &mut f,
                    );
                });
                (f, damage.np1_values().into_owned())
            })
            .collect()
    }

    /// Both LPS passes, d^N and d^NP1 or in place as bytes, on `lanes` and `threads`:
    /// (f, d^NP1, θ) of each.
    fn lps_runs(lanes: Option<Isa>, threads: usize) -> Vec<(Vec<DVec3>, Vec<f64>, Vec<f64>)> {
        let (bonds, y, volume, _, before) = problem();
        let omega: Vec<f64> = bonds.length.iter().map(|z| 1.0 / z).collect();
        let mut m = vec![0.0; y.len()];
        weighted_volume(&bonds, &omega, &volume, |_| true, &mut m);
        let moduli = vec![[1.0e3, 6.0e2]; y.len()];
        let stretches = super::super::CriticalStretches::uniform(0.01, y.len());
        let input = LpsInput {
            bonds: &bonds,
            omega: &omega,
            unit_omega: &[],
            y: &y,
            volume: &volume,
            m: &m,
            moduli: &moduli,
            critical_stretch: Some(&stretches),
            lanes,
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        [before.clone(), Vec::new()]
            .into_iter()
            .map(|n| {
                let in_place = n.is_empty();
                let mut damage = BondDamage {
                    n,
                    np1: before.clone(),
                    binary: Vec::new(),
                };
                assert_eq!(damage.make_binary(), in_place);
                let (mut theta, mut constants) = (vec![0.0; y.len()], vec![[0.0; 2]; y.len()]);
                let mut f = vec![DVec3::ZERO; y.len()];
                pool.install(|| {
                    lps::evaluate(&input, &mut damage, &mut theta, &mut constants, &mut f);
                });
                (f, damage.np1_values().into_owned(), theta)
            })
            .collect()
    }

    /// Every broken bond the same as the scalar kernels', forces within 1e-14 of the largest
    /// (the rounding of the reordered sums), bonds breaking.
    #[test]
    fn lanes_break_the_scalar_kernels_bonds_and_agree_to_rounding() {
        let (_, _, _, _, before) = problem();
        let close = |a: &[DVec3], b: &[DVec3]| {
            let (diff, scale) = max_difference(a, b);
            assert!(diff <= 1e-14 * scale, "max |Δf| = {diff:e} of {scale:e}");
            assert!(diff > 0.0, "the sums are reordered");
        };
        for (lanes, scalar) in pmb_runs(Some(Isa::detect()), 1)
            .iter()
            .zip(pmb_runs(None, 1))
        {
            assert_eq!(lanes.1, scalar.1, "the same bonds break");
            close(&lanes.0, &scalar.0);
        }
        for (lanes, scalar) in lps_runs(Some(Isa::detect()), 1)
            .iter()
            .zip(lps_runs(None, 1))
        {
            let newly_broken = scalar.1.iter().zip(&before).filter(|(a, b)| a != b).count();
            assert!(newly_broken > 50, "{newly_broken} bonds break");
            assert_eq!(lanes.1, scalar.1, "the same bonds break");
            close(&lanes.0, &scalar.0);
            let theta_scale = scalar.2.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
            for (a, b) in lanes.2.iter().zip(&scalar.2) {
                assert!(
                    (a - b).abs() <= 1e-14 * theta_scale,
                    "θ {a:e} against {b:e}"
                );
            }
        }
    }

    /// The AVX2 build and the portable build give the same bits (on a CPU without AVX2 both
    /// are the portable build), and so do 1 and 3 threads.
    #[test]
    fn avx2_and_portable_give_the_same_bits() {
        #[cfg(target_arch = "x86_64")]
        assert_eq!(
            Isa::detect().name(),
            if std::arch::is_x86_feature_detected!("avx2") {
                "avx2"
            } else {
                "portable"
            }
        );
        let (fast, portable) = (Some(Isa::detect()), Some(Isa::portable()));
        assert_eq!(pmb_runs(fast, 1), pmb_runs(portable, 1));
        assert_eq!(pmb_runs(fast, 1), pmb_runs(fast, 3));
        assert_eq!(lps_runs(fast, 1), lps_runs(portable, 1));
        assert_eq!(lps_runs(fast, 1), lps_runs(fast, 3));
    }
}
