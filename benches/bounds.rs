//! What bounds the PMB and LPS step kernels (issue 11), measured: on the 40³ lattice of the step
//! bench (`common::cube_with_damage`: horizon 3.015, 7,153,608 directed bonds, Critical Stretch
//! on, 0.1 % strain), on one thread, in one criterion run, so every kernel's distance from each
//! bound is a ratio of two figures of the same run. Throughput is in directed bonds, so
//! criterion's "elem/s" reads as bonds per second (per step).
//!
//! Per model (groups `pmb`, `lps`):
//! - `arith`: the square roots and divisions our step does per directed bond, in our operation
//!   order and with the arithmetic around them (PMB: damage stretch 1 sqrt + 1 div, force state
//!   1 + 1, assembly M = η/|η| 1 + 3; LPS: damage 1 + 1, dilatation 1 + 0, force state 1 + 0,
//!   assembly 1 + 3), plus the per-point constants, the fixed-order sums (dilatation, both
//!   assembly terms) and the critical-stretch compare. The bond vectors come from small
//!   L1-resident tables (one copy per pass, so nothing is shared between passes that the real
//!   kernels compute separately): no gathers, no memory stream. Scalar, as our kernels are.
//! - `arith_simd` (PMB): the same per-bond values, bit for bit (vector sqrt and div are correctly
//!   rounded per lane), computed 8 bonds per AVX-512 instruction, with the sums still added one
//!   bond at a time in our order.
//! - `arith_fused_recip` (PMB): one pass, 1 sqrt + 1 div per bond (1/|η|, and a stored 1/ζ):
//!   what a LAMMPS-like single loop with reciprocals costs; changes the last bits.
//! - `memory`: streams exactly the contiguous bytes per bond-step our Verlet step reads and
//!   writes (counted from the code, see [`pmb_memory`], [`lps_memory`]), pass by pass, plus the
//!   per-point arrays of the integrator, with no arithmetic and no gathers.
//! - `gather_positions`: one pass of neighbour ids and gathered neighbour positions y_j alone;
//!   `gathers`: every gather of the step (PMB: 3 position passes, 2 volume gathers, 1 reverse
//!   force state; LPS: 4, 3, 1).
//! - the production kernels: `damage` (d^NP1 ← d^N, Critical Stretch, point damage),
//!   `force_states` (PMB force states; LPS dilatation + force states), `assembly`, and the
//!   whole `verlet_step`.
//!
//! Time is the process's CPU time (`CLOCK_PROCESS_CPUTIME_ID`, all threads), not wall time: on
//! this shared 2-core machine the wall clock of a 1-thread loop measures the load as much as the
//! loop, while CPU time counts only the time the loop was on a core (cache and memory-bandwidth
//! sharing with other processes still count). The load is printed at the start and the end.
//!
//! `BOUNDS_COUNT=1 cargo bench --bench bounds` runs each of these once without criterion, on a
//! `BOUNDS_N`³ lattice (default 12), each inside its own `count_*` function: `benches/bounds.sh`
//! runs that under callgrind and reports, per function, the square roots and divisions executed
//! per bond (from the instruction addresses), which checks that each bound loop does what it
//! says. `std::hint::black_box` keeps every result and input opaque to the optimiser.
use std::cell::RefCell;
use std::hint::black_box;
use std::time::Duration;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use components::DVec3;
use components::bonds::{BondDamage, BondFamily, BondForces};
use components::point::{Kinematics, PointData};
use criterion::{Criterion, Throughput};
use peridigm::run::Simulation;
use systems::material::elastic::{ElasticParams, LpsState};
use systems::material::elastic_bond_based::ElasticBondBasedParams;
use systems::material::{BlockMaterials, MaterialModel};
use systems::schedule::{ModelEvaluation, VerletStep};

mod common;
use common::{CpuTime, load, now};

/// Critical stretch of `common::cube_with_damage`.
const CRITICAL_STRETCH: f64 = 1.0e-2;
/// Bonds per arithmetic table (a power of two; 4 copies of 256 bond vectors = 24 KiB, L1).
const TABLE: usize = 256;

/// What the bound loops read, copied out of a prepared, once-evaluated simulation.
struct Data {
    bonds: BondFamily,
    y: Vec<DVec3>,
    volume: Vec<f64>,
    horizon: Vec<f64>,
    omega: Vec<f64>,
    t: Vec<f64>,
    weighted_volume: Vec<f64>,
    dilatation: Vec<f64>,
    /// The arithmetic tables: the first [`TABLE`] bonds of the lattice.
    table: Table,
}

/// Bond data of [`TABLE`] real bonds, contiguous: η = y_j − y_i (four copies, one per pass
/// of a step, so the optimiser cannot share a square root between passes), ζ, 1/ζ, d, ω,
/// V_j, t_ij, t_ji; and η once more as three component arrays for the vector loop.
struct Table {
    eta: [Box<[DVec3; TABLE]>; 4],
    eta_soa: [Box<[f64; TABLE]>; 3],
    zeta: Box<[f64; TABLE]>,
    inv_zeta: Box<[f64; TABLE]>,
    d: Box<[f64; TABLE]>,
    omega: Box<[f64; TABLE]>,
    volume: Box<[f64; TABLE]>,
    t_own: Box<[f64; TABLE]>,
    t_rev: Box<[f64; TABLE]>,
}

fn boxed<T: Copy>(f: impl Fn(usize) -> T) -> Box<[T; TABLE]> {
    Box::new(std::array::from_fn(f))
}

impl Data {
    fn of(sim: &Simulation) -> Data {
        let w = sim.world();
        let bonds = w.resource::<BondFamily>().clone();
        let y = w.resource::<Kinematics>().current.clone();
        let points = w.resource::<PointData>();
        let omega = w.resource::<systems::influence::BondInfluence>().0.clone();
        let t = w.resource::<BondForces>().t.clone();
        let d = w.resource::<BondDamage>().np1_values().into_owned();
        let (weighted_volume, dilatation) = w
            .get_resource::<LpsState>()
            .map(|s| (s.weighted_volume.clone(), s.dilatation.clone()))
            .unwrap_or_default();
        // TABLE consecutive bonds from the families of the middle point on: interior families,
        // in family order, so the share and pattern of force-free bonds (those perpendicular
        // to the strain, which the assembly skips) are the lattice's.
        let first = bonds.offsets[bonds.n_points() / 2];
        let bond = |k: usize| first + k;
        let owner: Vec<usize> = (0..TABLE).map(|k| bonds.owner(bond(k))).collect();
        let eta_of = |k: usize| y[bonds.neighbors[bond(k)] as usize] - y[owner[k]];
        let table = Table {
            eta: std::array::from_fn(|_| boxed(eta_of)),
            eta_soa: std::array::from_fn(|c| boxed(|k| eta_of(k)[c])),
            zeta: boxed(|k| bonds.length[bond(k)]),
            inv_zeta: boxed(|k| 1.0 / bonds.length[bond(k)]),
            d: boxed(|k| d[bond(k)]),
            omega: boxed(|k| omega.get(bond(k)).copied().unwrap_or(1.0)),
            volume: boxed(|k| points.volume[bonds.neighbors[bond(k)] as usize]),
            t_own: boxed(|k| t[bond(k)]),
            t_rev: boxed(|k| t[bonds.reverse[bond(k)] as usize]),
        };
        Data {
            bonds,
            y,
            volume: points.volume.clone(),
            horizon: points.horizon.clone(),
            omega,
            t,
            weighted_volume,
            dilatation,
            table,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// (a) The arithmetic bound.

/// The assembly's work for one own bond i → j (`material/mod.rs`): M = η/|η| (1 sqrt, 3 div),
/// formed only when the bond or its reverse carries a force, then the reverse copy's term
/// (t_ji M) V_j and the own term (t_ij M) V_j, each skipped when its force state is 0 (the
/// two terms go to different places of the fixed-order sum; here they are added in turn).
#[inline(always)]
fn assembly_terms(eta: DVec3, t: f64, t_rev: f64, volume: f64) -> DVec3 {
    let mut sum = DVec3::ZERO;
    if t != 0.0 || t_rev != 0.0 {
        let m = eta / eta.length();
        if t_rev != 0.0 {
            sum += (t_rev * m) * volume;
        }
        if t != 0.0 {
            sum += (t * m) * volume;
        }
    }
    sum
}

/// PMB per directed bond, in the order and form of `critical_stretch.rs` (s = (|η| − ζ)/ζ > s_c)
/// and `damage/mod.rs` (point damage Σ d / N, a fixed-order sum),
/// `elastic_bond_based.rs` (t = ½(1−d) c s, c per point) and `material/mod.rs` (M = η/|η| once
/// per own bond, then the own term (t_ij M) V_j and the reverse term (t_ji M) V_j).
#[inline(never)]
fn pmb_arith(
    bonds: &BondFamily,
    horizon: &[f64],
    p: ElasticBondBasedParams,
    tab: &Table,
) -> (u64, DVec3) {
    let mut broken = 0u64;
    let mut total = DVec3::ZERO;
    for (i, &delta) in horizon.iter().enumerate().take(bonds.n_points()) {
        let c = p.micromodulus(delta);
        let mut sum = DVec3::ZERO;
        let mut point_damage = 0.0;
        for b in bonds.range(i) {
            let k = b & (TABLE - 1);
            let zeta = tab.zeta[k];
            let s = (tab.eta[0][k].length() - zeta) / zeta;
            broken += u64::from(s > CRITICAL_STRETCH);
            point_damage += tab.d[k];
            let t = 0.5 * (1.0 - tab.d[k]) * c * ((tab.eta[1][k].length() - zeta) / zeta);
            let eta = tab.eta[2][k];
            sum += assembly_terms(eta, t, tab.t_rev[k], tab.volume[k]);
        }
        total += sum;
        total.x += point_damage / bonds.count(i) as f64;
    }
    (broken, total)
}

/// [`pmb_arith`] with the per-bond values computed 8 bonds at a time (AVX-512: each bond's
/// value is bit-identical to the scalar one) and only the fixed-order sums scalar; a whole
/// table per block, c of point 0 (the per-point constant costs 1 division per ~112 bonds).
///
/// # Safety
/// The CPU has AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn pmb_arith_simd(n_bonds: usize, c: f64, tab: &Table) -> (u64, DVec3) {
    let [ex, ey, ez] = &tab.eta_soa;
    let (zeta, d) = (&*tab.zeta, &*tab.d);
    let mut s = [0.0; TABLE];
    let mut t = [0.0; TABLE];
    let mut m = [[0.0; TABLE]; 3];
    let mut broken = 0u64;
    let mut sum = DVec3::ZERO;
    for _ in 0..n_bonds.div_ceil(TABLE) {
        // Three passes over the same bonds as the real kernels make, the compiler cannot
        // share them because each goes through black_box.
        let (x, y, z) = black_box((&**ex, &**ey, &**ez));
        for k in 0..TABLE {
            let l = (x[k] * x[k] + y[k] * y[k] + z[k] * z[k]).sqrt();
            s[k] = (l - zeta[k]) / zeta[k];
        }
        let (x, y, z) = black_box((&**ex, &**ey, &**ez));
        for k in 0..TABLE {
            let l = (x[k] * x[k] + y[k] * y[k] + z[k] * z[k]).sqrt();
            t[k] = 0.5 * (1.0 - d[k]) * c * ((l - zeta[k]) / zeta[k]);
        }
        let (x, y, z) = black_box((&**ex, &**ey, &**ez));
        for k in 0..TABLE {
            let l = (x[k] * x[k] + y[k] * y[k] + z[k] * z[k]).sqrt();
            m[0][k] = x[k] / l;
            m[1][k] = y[k] / l;
            m[2][k] = z[k] / l;
        }
        for k in 0..TABLE {
            broken += u64::from(s[k] > CRITICAL_STRETCH);
            let mk = DVec3::new(m[0][k], m[1][k], m[2][k]);
            sum += (tab.t_rev[k] * mk) * tab.volume[k];
            sum += (t[k] * mk) * tab.volume[k];
        }
        black_box((&mut s, &mut t, &mut m));
    }
    (broken, sum)
}

/// One pass per bond, 1 sqrt + 1 div: s = |η|·(1/ζ) − 1 with 1/ζ stored, M = η·(1/|η|).
/// Not Peridigm's rounding.
#[inline(never)]
fn pmb_arith_fused_recip(
    bonds: &BondFamily,
    horizon: &[f64],
    p: ElasticBondBasedParams,
    tab: &Table,
) -> (u64, DVec3) {
    let mut broken = 0u64;
    let mut total = DVec3::ZERO;
    for (i, &delta) in horizon.iter().enumerate().take(bonds.n_points()) {
        let c = p.micromodulus(delta);
        let mut sum = DVec3::ZERO;
        for b in bonds.range(i) {
            let k = b & (TABLE - 1);
            let eta = tab.eta[0][k];
            let l = eta.length();
            let s = l * tab.inv_zeta[k] - 1.0;
            broken += u64::from(s > CRITICAL_STRETCH);
            let t = 0.5 * (1.0 - tab.d[k]) * c * s;
            let t_rev = tab.t_rev[k];
            if t != 0.0 || t_rev != 0.0 {
                let m = eta * (1.0 / l);
                if t_rev != 0.0 {
                    sum += (t_rev * m) * tab.volume[k];
                }
                if t != 0.0 {
                    sum += (t * m) * tab.volume[k];
                }
            }
        }
        total += sum;
    }
    (broken, total)
}

/// LPS per directed bond, in the order and form of `critical_stretch.rs`, `elastic.rs`
/// (θ_i = 3 Σ (1−d) ω ζ e V_j / m_i; α = 15G/m_i, c = θ_i(3K/m_i − α/3) per point;
/// t = (1−d)(ω c ζ + (1−d) ω α e)) and `material/mod.rs` (as [`pmb_arith`]).
#[inline(never)]
fn lps_arith(
    bonds: &BondFamily,
    m: &[f64],
    theta: &[f64],
    p: ElasticParams,
    tab: &Table,
) -> (u64, f64, DVec3) {
    let mut broken = 0u64;
    let mut dilatations = 0.0;
    let mut total = DVec3::ZERO;
    for i in 0..bonds.n_points() {
        let alpha = 15.0 * p.shear_modulus / m[i];
        let c_iso = theta[i] * (3.0 * p.bulk_modulus / m[i] - alpha / 3.0);
        let mut dil = 0.0;
        let mut sum = DVec3::ZERO;
        let mut point_damage = 0.0;
        for b in bonds.range(i) {
            let k = b & (TABLE - 1);
            let (zeta, d, w) = (tab.zeta[k], tab.d[k], tab.omega[k]);
            let s = (tab.eta[0][k].length() - zeta) / zeta;
            broken += u64::from(s > CRITICAL_STRETCH);
            point_damage += d;
            let e = tab.eta[1][k].length() - zeta;
            dil += (1.0 - d) * w * zeta * e * tab.volume[k];
            let e = tab.eta[2][k].length() - zeta;
            let t = (1.0 - d) * (w * c_iso * zeta + (1.0 - d) * w * alpha * e);
            sum += assembly_terms(tab.eta[3][k], t, tab.t_rev[k], tab.volume[k]);
        }
        dilatations += 3.0 * dil / m[i] + point_damage / bonds.count(i) as f64;
        total += sum;
    }
    (broken, dilatations, total)
}

/// The damage phase's arithmetic alone: the critical-stretch test (1 sqrt, 1 div) and the
/// point damage Σ d / N.
#[inline(never)]
fn arith_damage(bonds: &BondFamily, tab: &Table) -> (u64, f64) {
    let mut broken = 0u64;
    let mut damage = 0.0;
    for i in 0..bonds.n_points() {
        let mut point_damage = 0.0;
        for b in bonds.range(i) {
            let k = b & (TABLE - 1);
            let zeta = tab.zeta[k];
            let s = (tab.eta[0][k].length() - zeta) / zeta;
            broken += u64::from(s > CRITICAL_STRETCH);
            point_damage += tab.d[k];
        }
        damage += point_damage / bonds.count(i) as f64;
    }
    (broken, damage)
}

/// PMB force states' arithmetic alone (1 sqrt, 1 div per bond; c per point).
#[inline(never)]
fn arith_pmb_force_states(
    bonds: &BondFamily,
    horizon: &[f64],
    p: ElasticBondBasedParams,
    tab: &Table,
) -> u64 {
    let mut h = 0u64;
    for (i, &delta) in horizon.iter().enumerate().take(bonds.n_points()) {
        let c = p.micromodulus(delta);
        for b in bonds.range(i) {
            let k = b & (TABLE - 1);
            let zeta = tab.zeta[k];
            let t = 0.5 * (1.0 - tab.d[k]) * c * ((tab.eta[1][k].length() - zeta) / zeta);
            // Opaque per bond, as the kernel's store is: no vectorising across bonds here.
            h = h.wrapping_add(black_box(t).to_bits());
        }
    }
    h
}

/// LPS dilatation and force states' arithmetic alone: per point a dilatation pass (1 sqrt per
/// bond, a fixed-order sum) and then a force-state pass (1 sqrt per bond) with α, c from θ_i.
#[inline(never)]
fn arith_lps_force_states(bonds: &BondFamily, m: &[f64], p: ElasticParams, tab: &Table) -> u64 {
    let mut h = 0u64;
    for (i, &m_i) in m.iter().enumerate().take(bonds.n_points()) {
        let mut dil = 0.0;
        for b in bonds.range(i) {
            let k = b & (TABLE - 1);
            let (zeta, d, w) = (tab.zeta[k], tab.d[k], tab.omega[k]);
            let e = tab.eta[1][k].length() - zeta;
            dil += (1.0 - d) * w * zeta * e * tab.volume[k];
        }
        let theta = 3.0 * dil / m_i;
        let alpha = 15.0 * p.shear_modulus / m_i;
        let c_iso = theta * (3.0 * p.bulk_modulus / m_i - alpha / 3.0);
        for b in bonds.range(i) {
            let k = b & (TABLE - 1);
            let (zeta, d, w) = (tab.zeta[k], tab.d[k], tab.omega[k]);
            let e = tab.eta[2][k].length() - zeta;
            let t = (1.0 - d) * (w * c_iso * zeta + (1.0 - d) * w * alpha * e);
            // Opaque per bond, as the kernel's store is: no vectorising across bonds here.
            h = h.wrapping_add(black_box(t).to_bits());
        }
    }
    h
}

/// The assembly's arithmetic alone ([`assembly_terms`] with the real force states of the table's
/// bonds, a fixed-order sum per point).
#[inline(never)]
fn arith_assembly(bonds: &BondFamily, tab: &Table) -> DVec3 {
    let mut total = DVec3::ZERO;
    for i in 0..bonds.n_points() {
        let mut sum = DVec3::ZERO;
        for b in bonds.range(i) {
            let k = b & (TABLE - 1);
            sum += assembly_terms(tab.eta[2][k], tab.t_own[k], tab.t_rev[k], tab.volume[k]);
        }
        total += sum;
    }
    total
}

// ---------------------------------------------------------------------------------------------
// (b) The memory bound: the contiguous streams of one Verlet step, pass by pass.

/// Copies of every array a step streams through, with their real lengths.
struct Streams {
    neighbors: Vec<u32>,
    reverse: Vec<u32>,
    length: Vec<f64>,
    omega: Vec<f64>,
    d_n: Vec<f64>,
    d_np1: Vec<f64>,
    t: Vec<f64>,
    reference: Vec<DVec3>,
    displacement: Vec<DVec3>,
    current: Vec<DVec3>,
    velocity: Vec<DVec3>,
    acceleration: Vec<DVec3>,
    force: Vec<DVec3>,
    external: Vec<DVec3>,
    density: Vec<f64>,
    point_damage: Vec<f64>,
    weighted_volume: Vec<f64>,
    dilatation: Vec<f64>,
}

impl Streams {
    fn of(data: &Data) -> Streams {
        let (n, nb) = (data.y.len(), data.bonds.n_bonds());
        Streams {
            neighbors: data.bonds.neighbors.clone(),
            reverse: data.bonds.reverse.clone(),
            length: data.bonds.length.clone(),
            omega: if data.omega.len() == nb {
                data.omega.clone()
            } else {
                vec![1.0; nb]
            },
            d_n: vec![0.0; nb],
            d_np1: vec![0.0; nb],
            t: data.t.clone(),
            reference: data.y.clone(),
            displacement: vec![DVec3::ZERO; n],
            current: data.y.clone(),
            velocity: vec![DVec3::ZERO; n],
            acceleration: vec![DVec3::ZERO; n],
            force: vec![DVec3::ZERO; n],
            external: vec![DVec3::ZERO; n],
            density: vec![1.0; n],
            point_damage: vec![0.0; n],
            weighted_volume: vec![1.0; n],
            dilatation: vec![0.0; n],
        }
    }
}

/// Reads a u32 slice (an opaque one: no pass can be merged with another).
fn read_u32(a: &[u32]) -> u64 {
    black_box(a)
        .iter()
        .fold(0u64, |h, &x| h.wrapping_add(u64::from(x)))
}

/// Reads an f64 slice.
fn read_f64(a: &[f64]) -> u64 {
    black_box(a)
        .iter()
        .fold(0u64, |h, x| h.wrapping_add(x.to_bits()))
}

/// Reads a DVec3 slice.
fn read_vec(a: &[DVec3]) -> u64 {
    black_box(a).iter().fold(0u64, |h, v| {
        h.wrapping_add(v.x.to_bits() ^ v.y.to_bits() ^ v.z.to_bits())
    })
}

/// The per-point streams of a Verlet step (`solver/verlet.rs`), 424 bytes per point (LPS: 448):
/// two half kicks (read v, a; write v: 72 B each), drift (read v, X, u; write y, u: 120 B),
/// the assembly's write of f (24 B), point damage (8 B), a = (f + b)/ρ (read f, b, ρ; write a:
/// 80 B), the finite check (read f, b: 48 B); LPS also writes θ (8 B) and reads m (8 B).
fn point_streams(s: &mut Streams, lps: bool) -> u64 {
    let dt = black_box(1.0e-5);
    for (v, a) in s.velocity.iter_mut().zip(&s.acceleration) {
        *v += 0.5 * dt * *a;
    }
    for (((y, u), v), x) in s
        .current
        .iter_mut()
        .zip(&mut s.displacement)
        .zip(&s.velocity)
        .zip(&s.reference)
    {
        let step = dt * *v;
        *y = *x + *u + step;
        *u += step;
    }
    black_box(&mut s.force).fill(DVec3::ONE);
    black_box(&mut s.point_damage).fill(0.0);
    let mut h = 0;
    if lps {
        h ^= read_f64(&s.weighted_volume);
        black_box(&mut s.dilatation).fill(0.0);
    }
    for (((a, f), b), rho) in s
        .acceleration
        .iter_mut()
        .zip(&s.force)
        .zip(&s.external)
        .zip(&s.density)
    {
        *a = (*f + *b) / *rho;
    }
    h ^= read_vec(&s.force) ^ read_vec(&s.external);
    for (v, a) in s.velocity.iter_mut().zip(&s.acceleration) {
        *v += 0.5 * dt * *a;
    }
    h
}

/// The damage phase's streams, 36 B per bond: begin damage (read d^N, write d^NP1: 16),
/// critical stretch (neighbour id, ζ: 12; d^NP1 is only written where a bond breaks), point
/// damage (read d^NP1: 8).
#[inline(never)]
fn memory_damage(s: &mut Streams) -> u64 {
    black_box(&mut s.d_np1).copy_from_slice(&s.d_n);
    read_u32(&s.neighbors) ^ read_f64(&s.length) ^ read_f64(&s.d_np1)
}

/// PMB force states' streams, 28 B per bond: neighbour id, ζ, d^NP1; write t.
#[inline(never)]
fn memory_pmb_force_states(s: &mut Streams) -> u64 {
    for (((t, &j), &z), &d) in black_box(&mut s.t)
        .iter_mut()
        .zip(&s.neighbors)
        .zip(&s.length)
        .zip(&s.d_np1)
    {
        *t = (1.0 - d) * z + f64::from(j);
    }
    0
}

/// LPS dilatation and force states' streams, 64 B per bond: dilatation (id, ζ, d^NP1, ω: 28),
/// force states (id, ζ, d^NP1, ω; write t: 36).
#[inline(never)]
fn memory_lps_force_states(s: &mut Streams) -> u64 {
    let h = read_u32(&s.neighbors) ^ read_f64(&s.length) ^ read_f64(&s.d_np1) ^ read_f64(&s.omega);
    for ((((t, &j), &z), &d), &w) in black_box(&mut s.t)
        .iter_mut()
        .zip(&s.neighbors)
        .zip(&s.length)
        .zip(&s.d_np1)
        .zip(&s.omega)
    {
        *t = (1.0 - d) * z * w + f64::from(j);
    }
    h
}

/// The assembly's streams, 36 B per bond: the M pass (id, reverse id, t: 16; M itself stays
/// in a per-family scratch that fits L1), the reverse-term passes (id, reverse id: 8) and the
/// own-term pass (id, t: 12).
#[inline(never)]
fn memory_assembly(s: &mut Streams) -> u64 {
    (read_u32(&s.neighbors) ^ read_u32(&s.reverse) ^ read_f64(&s.t))
        ^ (read_u32(&s.neighbors) ^ read_u32(&s.reverse))
        ^ (read_u32(&s.neighbors) ^ read_f64(&s.t))
}

/// The contiguous streams of a whole PMB step with Critical Stretch, 116 B per bond (damage 36,
/// force states 28, assembly 36, accept step: read d^NP1, write d^N 16) plus [`point_streams`].
#[inline(never)]
fn pmb_memory(s: &mut Streams) -> u64 {
    let h = memory_damage(s) ^ memory_pmb_force_states(s) ^ memory_assembly(s);
    black_box(&mut s.d_n).copy_from_slice(&s.d_np1);
    h ^ point_streams(s, false)
}

/// As [`pmb_memory`] for LPS, 152 B per bond (its force states stream 64).
#[inline(never)]
fn lps_memory(s: &mut Streams) -> u64 {
    let h = memory_damage(s) ^ memory_lps_force_states(s) ^ memory_assembly(s);
    black_box(&mut s.d_n).copy_from_slice(&s.d_np1);
    h ^ point_streams(s, true)
}

// ---------------------------------------------------------------------------------------------
// (c) The gathers.

/// Neighbour ids and the neighbour positions y_j they index: 4 B streamed + 24 B gathered.
#[inline(never)]
fn gather_positions(neighbors: &[u32], y: &[DVec3]) -> u64 {
    black_box(neighbors).iter().fold(0u64, |h, &j| {
        let p = y[j as usize];
        h.wrapping_add(p.x.to_bits() ^ p.y.to_bits() ^ p.z.to_bits())
    })
}

fn gather_f64(index: &[u32], v: &[f64]) -> u64 {
    black_box(index)
        .iter()
        .fold(0u64, |h, &j| h.wrapping_add(v[j as usize].to_bits()))
}

/// `positions` passes over y_j, `volumes` gathers of V_j and `reverse` gathers of t_ji: a
/// whole step (PMB 3, 2, 1; LPS 4, 3, 1: damage, force states, dilatation and the M pass
/// each gather y_j; dilatation and the assembly's two term passes gather V_j; the
/// reverse-term pass gathers t_ji), or one kernel.
#[inline(never)]
fn gathers(data: &Data, positions: usize, volumes: usize, reverse: usize) -> u64 {
    let nb = &data.bonds.neighbors;
    let mut h = 0;
    for _ in 0..positions {
        h ^= gather_positions(nb, &data.y);
    }
    for _ in 0..volumes {
        h ^= gather_f64(nb, &data.volume);
    }
    for _ in 0..reverse {
        h ^= gather_f64(&data.bonds.reverse, &data.t);
    }
    h
}

// ---------------------------------------------------------------------------------------------
// (d) The production kernels.

fn schedule<M>(systems: impl IntoScheduleConfigs<bevy_ecs::system::ScheduleSystem, M>) -> Schedule {
    #[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
    struct Kernel;
    let mut s = Schedule::new(Kernel);
    s.set_executor(SingleThreadedExecutor::new());
    s.add_systems(systems);
    s
}

fn damage_schedule() -> Schedule {
    schedule(
        (
            systems::damage::begin_damage,
            systems::damage::critical_stretch::break_bonds_critical_stretch,
            systems::damage::point_damage,
        )
            .chain(),
    )
}

/// A prepared 40³ (or `n`³) cube with Critical Stretch, evaluated once at its initial
/// displacement so force states and dilatations hold real values.
fn prepared(n: usize, material: &str) -> Simulation {
    let mut sim = common::cube_with_damage(n, material);
    let w = sim.world_mut();
    w.resource_mut::<components::time::SimTime>().dt = 1.0e-5;
    w.run_schedule(ModelEvaluation);
    sim
}

/// One model's prepared simulation, its copied data and its production schedules (behind
/// `RefCell`s, so every measured loop below can hold them at once and borrow them in turn).
struct Model {
    lps: bool,
    sim: RefCell<Simulation>,
    data: Data,
    streams: RefCell<Streams>,
    damage: RefCell<Schedule>,
    force_states: RefCell<Schedule>,
    assembly: RefCell<Schedule>,
}

impl Model {
    fn new(n: usize, lps: bool) -> Model {
        let (material, force_states) = if lps {
            (
                common::ELASTIC,
                schedule(systems::material::elastic::compute_force_elastic),
            )
        } else {
            (
                common::BOND_BASED,
                schedule(systems::material::elastic_bond_based::compute_force_elastic_bond_based),
            )
        };
        let sim = prepared(n, material);
        let data = Data::of(&sim);
        let streams = Streams::of(&data);
        Model {
            lps,
            sim: RefCell::new(sim),
            data,
            streams: RefCell::new(streams),
            damage: RefCell::new(damage_schedule()),
            force_states: RefCell::new(force_states),
            assembly: RefCell::new(schedule(systems::material::assemble_force_density)),
        }
    }

    fn name(&self) -> &'static str {
        if self.lps { "lps" } else { "pmb" }
    }

    fn material(&self) -> MaterialModel {
        self.sim.borrow().world().resource::<BlockMaterials>().0[0].clone()
    }
}

fn bits(v: DVec3) -> u64 {
    v.x.to_bits() ^ v.y.to_bits() ^ v.z.to_bits()
}

/// A measured loop: its name and one run of it (returning something for `black_box`).
type Loop<'a> = (&'static str, Box<dyn FnMut() -> u64 + 'a>);

/// Every measured loop of a model, bounds first, then the production kernels.
fn loops(m: &Model) -> Vec<Loop<'_>> {
    let d = &m.data;
    let streams = &m.streams;
    let mut v: Vec<Loop<'_>> = Vec::new();
    match m.material() {
        MaterialModel::ElasticBondBased(p) => {
            v.push((
                "arith",
                Box::new(move || {
                    let (a, b) = pmb_arith(&d.bonds, &d.horizon, p, &d.table);
                    a ^ bits(b)
                }),
            ));
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx512f") {
                let (n, c) = (d.bonds.n_bonds(), p.micromodulus(d.horizon[0]));
                v.push((
                    "arith_simd",
                    Box::new(move || {
                        // SAFETY: AVX-512F was detected above.
                        let (a, b) = unsafe { pmb_arith_simd(n, c, &d.table) };
                        a ^ bits(b)
                    }),
                ));
            }
            v.push((
                "arith_fused_recip",
                Box::new(move || {
                    let (a, b) = pmb_arith_fused_recip(&d.bonds, &d.horizon, p, &d.table);
                    a ^ bits(b)
                }),
            ));
            v.push((
                "memory",
                Box::new(move || pmb_memory(&mut streams.borrow_mut())),
            ));
            v.push(("gathers", Box::new(move || gathers(d, 3, 2, 1))));
            v.push((
                "arith_force_states",
                Box::new(move || arith_pmb_force_states(&d.bonds, &d.horizon, p, &d.table)),
            ));
            v.push((
                "memory_force_states",
                Box::new(move || memory_pmb_force_states(&mut streams.borrow_mut())),
            ));
        }
        MaterialModel::Elastic(p) => {
            v.push((
                "arith",
                Box::new(move || {
                    let (a, b, c) =
                        lps_arith(&d.bonds, &d.weighted_volume, &d.dilatation, p, &d.table);
                    a ^ b.to_bits() ^ bits(c)
                }),
            ));
            v.push((
                "memory",
                Box::new(move || lps_memory(&mut streams.borrow_mut())),
            ));
            v.push(("gathers", Box::new(move || gathers(d, 4, 3, 1))));
            v.push((
                "arith_force_states",
                Box::new(move || arith_lps_force_states(&d.bonds, &d.weighted_volume, p, &d.table)),
            ));
            v.push((
                "memory_force_states",
                Box::new(move || memory_lps_force_states(&mut streams.borrow_mut())),
            ));
            v.push((
                "gathers_force_states",
                Box::new(move || gathers(d, 2, 1, 0)),
            ));
        }
        other => panic!("the bounds bench runs PMB and LPS blocks, found {other:?}"),
    }
    v.push((
        "arith_damage",
        Box::new(move || {
            let (a, b) = arith_damage(&d.bonds, &d.table);
            a ^ b.to_bits()
        }),
    ));
    v.push((
        "memory_damage",
        Box::new(move || memory_damage(&mut streams.borrow_mut())),
    ));
    v.push((
        "gather_positions",
        Box::new(move || gather_positions(&d.bonds.neighbors, &d.y)),
    ));
    v.push((
        "arith_assembly",
        Box::new(move || bits(arith_assembly(&d.bonds, &d.table))),
    ));
    v.push((
        "memory_assembly",
        Box::new(move || memory_assembly(&mut streams.borrow_mut())),
    ));
    v.push(("gathers_assembly", Box::new(move || gathers(d, 1, 2, 1))));
    for (name, s) in [
        ("damage", &m.damage),
        ("force_states", &m.force_states),
        ("assembly", &m.assembly),
    ] {
        v.push((
            name,
            Box::new(move || {
                s.borrow_mut().run(m.sim.borrow_mut().world_mut());
                0
            }),
        ));
    }
    v.push((
        "verlet_step",
        Box::new(move || {
            m.sim.borrow_mut().world_mut().run_schedule(VerletStep);
            0
        }),
    ));
    v
}

fn bench_model(c: &mut Criterion<CpuTime>, lps: bool) {
    let model = Model::new(40, lps);
    let mut g = c.benchmark_group(model.name());
    g.throughput(Throughput::Elements(model.data.bonds.n_bonds() as u64));
    for (name, mut f) in loops(&model) {
        g.bench_function(name, |b| b.iter(|| black_box(f())));
    }
    g.finish();
}

/// Marks the start of a counted loop: `benches/bounds.sh` has callgrind dump its counters each
/// time this is entered, and names the parts from the `part` lines printed before each call.
#[inline(never)]
fn count_mark() -> u64 {
    black_box(0)
}

fn count_mode(n: usize) {
    let models = [Model::new(n, false), Model::new(n, true)];
    for m in &models {
        println!("count {} {} bonds", m.name(), m.data.bonds.n_bonds());
    }
    let mut all: Vec<(&Model, Loop<'_>)> = Vec::new();
    for m in &models {
        all.extend(loops(m).into_iter().map(|l| (m, l)));
    }
    // Each loop once before counting (first-run schedule initialisation, scratch growth).
    for (_, (_, f)) in &mut all {
        black_box(f());
    }
    for (m, (name, f)) in &mut all {
        println!("part {}/{name}", m.name());
        count_mark();
        black_box(f());
    }
    println!("part end");
    count_mark();
}

fn main() {
    // One thread: every figure is per core, and the rayon kernels run on the pool's one worker.
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .expect("the global thread pool is built once");
    if std::env::var_os("BOUNDS_COUNT").is_some() {
        let n = std::env::var("BOUNDS_N")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(12);
        count_mode(n);
        return;
    }
    println!(
        "# bounds, 1 thread, process CPU time, {} UTC, load {} at start",
        now(),
        load()
    );
    let mut c = Criterion::default()
        .with_measurement(CpuTime)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(10)
        .configure_from_args();
    bench_model(&mut c, false);
    bench_model(&mut c, true);
    c.final_summary();
    println!("# load at the end {} ({} UTC)", load(), now());
}
