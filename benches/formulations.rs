//! Three formulations of one force + damage evaluation (issue 11, item 3), PMB (`Elastic Bond
//! Based`, group `pmb`) and LPS (`Elastic`, group `lps`), on the step
//! bench's 40³ lattice (`common::cube_with_damage`: horizon 3.015, 7,153,608 directed bonds,
//! Critical Stretch 1e-2 on, 0.1 % strain), on one thread, in one criterion run. Throughput is in
//! directed bonds, so criterion's "elem/s" reads as bonds per second, as in the step bench.
//!
//! - `production`: our scheduled kernels in Peridigm's order (d^NP1 ← d^N, Critical Stretch,
//!   stored force states t_ij, then the assembly's per-point gather with the reverse bond's t_ji
//!   in Peridigm's serial summation order): the real systems, run as the bounds bench runs them.
//! - `full_list_gather`: one pass, LAMMPS-like (`PairPeriPMB::compute`): for each point i and
//!   each directed bond i → j, y_j gathered once, one square root, the stretch, the
//!   critical-stretch test, and the whole pair force added to f_i only. No stored force state,
//!   no reverse index; the bond's damage is the only per-bond state it writes.
//! - `half_list_bond_once`: each undirected pair once (j > i, from a half list built once):
//!   the same arithmetic, the pair force added to f_i and subtracted from f_j. Serial scatter: a
//!   parallel version needs a colouring of the pairs or per-thread force buffers, and the order
//!   in which each f_j receives its terms then depends on the partition.
//!
//! LPS in (b) and (c) takes two passes (θ_i needs all of i's bonds before any force state):
//! the critical-stretch test and θ, then per-point α_i = 15G/m_i and c_i = θ_i(3K/m_i − α_i/3),
//! then the pair forces with α_j, c_j gathered from the neighbour; (c) scatters θ_j as well.
//!
//! Point damage (Σ d / N per point) is left out of all three: it is the same loop in each.
//!
//! Outside the timed loops, once, on the same lattice with the positions perturbed so that some
//! bonds break (a deterministic pseudo-random displacement of up to ±0.01 cells per component,
//! stretches up to ≈ 3.5 %), the bench asserts that `full_list_gather` and `half_list_bond_once`
//! give the production force densities to [`FORCE_TOLERANCE`] (normwise: max_i |Δf_i| /
//! max_i |f_i|) and exactly its broken-bond set, and that `full_list_gather` on a 2-thread pool
//! gives the 1-thread result bit for bit; it prints the measured differences, the per-bond state
//! of each formulation in bytes per directed bond, and the load (`/proc/loadavg`).
//!
//! Time is the process's CPU time (as in `benches/bounds.rs`): on this shared machine the wall
//! clock of a 1-thread loop measures the load as much as the loop.
use std::hint::black_box;
use std::time::Duration;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use components::DVec3;
use components::bonds::{BondDamage, BondFamily, NO_REVERSE};
use components::point::{Kinematics, PointData};
use criterion::{Criterion, Throughput};
use peridigm::run::Simulation;
use rayon::prelude::*;
use systems::material::{BlockMaterials, MaterialModel};

mod common;
use common::{CpuTime, load, now};

/// Critical stretch of `common::cube_with_damage`.
const CRITICAL_STRETCH: f64 = 1.0e-2;
/// Largest accepted normwise relative difference of a formulation's force densities from the
/// production ones: the formulations differ only in the order their roundings happen.
const FORCE_TOLERANCE: f64 = 1.0e-12;
/// Amplitude (cells) of the perturbation of the check, which breaks some bonds.
const PERTURBATION: f64 = 0.01;

// ---------------------------------------------------------------------------------------------
// (a) Production: the scheduled systems.

/// d^NP1 ← d^N, Critical Stretch, the model's force states (LPS: dilatation, then force
/// states), the assembly.
fn production_schedule(lps: bool) -> Schedule {
    #[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
    struct Production;
    let mut s = Schedule::new(Production);
    s.set_executor(SingleThreadedExecutor::new());
    let damage = (
        systems::damage::begin_damage,
        systems::damage::critical_stretch::break_bonds_critical_stretch,
    );
    if lps {
        s.add_systems(
            (
                damage.chain(),
                systems::material::elastic::compute_force_elastic,
                systems::material::assemble_force_density,
            )
                .chain(),
        );
    } else {
        s.add_systems(
            (
                damage.chain(),
                systems::material::elastic_bond_based::compute_force_elastic_bond_based,
                systems::material::assemble_force_density,
            )
                .chain(),
        );
    }
    s
}

// ---------------------------------------------------------------------------------------------
// The inputs of (b) and (c), copied out of the prepared simulation.

/// Positions, volumes and the micromodulus c_i = 18K/(πδ_i⁴) of every point (a per-point
/// constant: production computes it per family from the point's horizon).
struct Points {
    y: Vec<DVec3>,
    volume: Vec<f64>,
    c: Vec<f64>,
}

impl Points {
    fn of(sim: &Simulation) -> Points {
        let w = sim.world();
        let points = w.resource::<PointData>();
        let p = match &w.resource::<BlockMaterials>().0[0] {
            MaterialModel::ElasticBondBased(p) => *p,
            other => panic!("the formulations bench runs a PMB block, found {other:?}"),
        };
        Points {
            y: w.resource::<Kinematics>().current.clone(),
            volume: points.volume.clone(),
            c: points.horizon.iter().map(|&h| p.micromodulus(h)).collect(),
        }
    }
}

/// The pair force on i from j along M_ij, per unit volume²: t_ij + t_ji with
/// t = ½ (1−d) c s, c of each end (the same as production's two copies for a symmetric damage
/// state, which Critical Stretch gives: both copies see the same |η|). Added in one sum here,
/// so rounded differently from production's two separate terms.
#[inline(always)]
fn pair_force_state(d: f64, c_i: f64, c_j: f64, s: f64) -> f64 {
    0.5 * (1.0 - d) * (c_i + c_j) * s
}

// ---------------------------------------------------------------------------------------------
// (b) Full list, one gather pass.

/// f_i of one point and its bonds' damage, in one pass over its family (in family order, so
/// the sum is the same whatever thread runs it).
#[inline(always)]
fn full_list_point(bonds: &BondFamily, pts: &Points, i: usize, d_i: &mut [f64]) -> DVec3 {
    let (yi, ci) = (pts.y[i], pts.c[i]);
    let family = bonds.range(i);
    let bond_data = bonds.neighbors[family.clone()]
        .iter()
        .zip(&bonds.length[family]);
    let mut sum = DVec3::ZERO;
    for (d, (&j, &zeta)) in d_i.iter_mut().zip(bond_data) {
        let j = j as usize;
        let eta = pts.y[j] - yi;
        let l = eta.length();
        let s = (l - zeta) / zeta;
        if s > CRITICAL_STRETCH {
            *d = 1.0;
        }
        let t = pair_force_state(*d, ci, pts.c[j], s);
        if t != 0.0 {
            sum += (t * (eta / l)) * pts.volume[j];
        }
    }
    sum
}

/// (b) on the calling thread.
#[inline(never)]
fn full_list_gather(bonds: &BondFamily, pts: &Points, d: &mut [f64], f: &mut [DVec3]) {
    for (i, f_i) in f.iter_mut().enumerate() {
        let range = bonds.range(i);
        *f_i = full_list_point(bonds, pts, i, &mut d[range]);
    }
}

/// (b) over the current rayon pool, one point per task item: each f_i and d_i has one writer.
fn full_list_gather_parallel(bonds: &BondFamily, pts: &Points, d: &mut [f64], f: &mut [DVec3]) {
    let mut families: Vec<&mut [f64]> = Vec::with_capacity(f.len());
    let mut rest = d;
    for i in 0..f.len() {
        let (head, tail) = rest.split_at_mut(bonds.count(i));
        families.push(head);
        rest = tail;
    }
    f.par_iter_mut()
        .zip(families.par_iter_mut())
        .enumerate()
        .for_each(|(i, (f_i, d_i))| *f_i = full_list_point(bonds, pts, i, d_i));
}

// ---------------------------------------------------------------------------------------------
// (c) Half list, each pair once.

/// The bonds i → j with j > i of every family (the tail of each ascending family), CSR.
struct HalfList {
    offsets: Vec<usize>,
    neighbors: Vec<u32>,
    length: Vec<f64>,
}

impl HalfList {
    fn of(bonds: &BondFamily) -> HalfList {
        let mut h = HalfList {
            offsets: vec![0],
            neighbors: Vec::new(),
            length: Vec::new(),
        };
        for i in 0..bonds.n_points() {
            for b in bonds.range(i) {
                if bonds.neighbors[b] as usize > i {
                    h.neighbors.push(bonds.neighbors[b]);
                    h.length.push(bonds.length[b]);
                }
            }
            h.offsets.push(h.neighbors.len());
        }
        h
    }
}

/// (c): f = 0, then per pair (i, j > i) the pair force p = t M_ij, f_i += p V_j, f_j −= p V_i.
#[inline(never)]
fn half_list_bond_once(half: &HalfList, pts: &Points, d: &mut [f64], f: &mut [DVec3]) {
    f.fill(DVec3::ZERO);
    for i in 0..f.len() {
        let (yi, ci, vi) = (pts.y[i], pts.c[i], pts.volume[i]);
        let pairs = half.offsets[i]..half.offsets[i + 1];
        let pair_data = half.neighbors[pairs.clone()]
            .iter()
            .zip(&half.length[pairs.clone()]);
        let mut sum = DVec3::ZERO;
        for (d, (&j, &zeta)) in d[pairs].iter_mut().zip(pair_data) {
            let j = j as usize;
            let eta = pts.y[j] - yi;
            let l = eta.length();
            let s = (l - zeta) / zeta;
            if s > CRITICAL_STRETCH {
                *d = 1.0;
            }
            let t = pair_force_state(*d, ci, pts.c[j], s);
            if t != 0.0 {
                let p = t * (eta / l);
                sum += p * pts.volume[j];
                f[j] -= p * vi;
            }
        }
        f[i] += sum;
    }
}

/// The half list's damage as one value per directed bond (a bond j → i, j > i, takes its
/// pair's value through the reverse index).
fn directed_damage(bonds: &BondFamily, half_d: &[f64]) -> Vec<f64> {
    let mut d = vec![f64::NAN; bonds.n_bonds()];
    let mut k = 0;
    for i in 0..bonds.n_points() {
        for b in bonds.range(i) {
            if bonds.neighbors[b] as usize > i {
                d[b] = half_d[k];
                k += 1;
            }
        }
    }
    for i in 0..bonds.n_points() {
        for b in bonds.range(i) {
            if (bonds.neighbors[b] as usize) < i {
                d[b] = d[bonds.reverse[b] as usize];
            }
        }
    }
    d
}

// ---------------------------------------------------------------------------------------------
// The check, once.

/// max_i |f_i − g_i| / max_i |g_i|.
fn normwise_difference(f: &[DVec3], reference: &[DVec3]) -> f64 {
    let diff = f
        .iter()
        .zip(reference)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    diff / reference.iter().map(|g| g.length()).fold(0.0, f64::max)
}

/// A deterministic pseudo-random value in [−1, 1) (splitmix64 of `k`).
fn noise(k: u64) -> f64 {
    let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE5_E9B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Prints and asserts the check's comparisons: (b) and (c) against (a) to [`FORCE_TOLERANCE`]
/// with the same broken bonds, (b) on 2 threads bit for bit against (b) on 1.
fn compare(
    model: &str,
    (f_a, d_a): (&[DVec3], &[f64]),
    (f_b, d_b): (&[DVec3], &[f64]),
    (f_c, d_c): (&[DVec3], &[f64]),
    (f_b2, d_b2): (&[DVec3], &[f64]),
) {
    let n = f_a.len();
    let broken = d_a.iter().filter(|&&d| d == 1.0).count();
    let (rel_b, rel_c) = (normwise_difference(f_b, f_a), normwise_difference(f_c, f_a));
    let identical = |f: &[DVec3]| f.iter().zip(f_a).filter(|(a, b)| a == b).count();
    println!(
        "# {model} check (positions perturbed by up to ±{PERTURBATION} cells): {broken} of {} \
         directed bonds broken in production",
        d_a.len()
    );
    println!(
        "#   full_list_gather:    max |Δf| / max |f| = {rel_b:.3e}, {} of {n} points \
         bit-identical, broken set {}",
        identical(f_b),
        if d_b == d_a { "identical" } else { "DIFFERENT" }
    );
    println!(
        "#   half_list_bond_once: max |Δf| / max |f| = {rel_c:.3e}, {} of {n} points \
         bit-identical, broken set {}",
        identical(f_c),
        if d_c == d_a { "identical" } else { "DIFFERENT" }
    );
    let same_bits = f_b2
        .iter()
        .zip(f_b)
        .all(|(a, b)| a.to_array().map(f64::to_bits) == b.to_array().map(f64::to_bits));
    println!(
        "#   full_list_gather on 2 threads against 1 thread: {}",
        if same_bits && d_b2 == d_b {
            "bit-identical"
        } else {
            "DIFFERENT"
        }
    );
    assert!(broken > 0, "the perturbation breaks some bonds");
    assert!(rel_b <= FORCE_TOLERANCE && rel_c <= FORCE_TOLERANCE);
    assert!(d_b == d_a && d_c == d_a, "the same bonds break");
    assert!(
        same_bits && d_b2 == d_b,
        "(b) does not depend on the thread count"
    );
}

// ---------------------------------------------------------------------------------------------
// LPS (`Elastic`) in the same three formulations.

/// Values of a per-bond array at the half list's bonds (i → j, j > i), in half-list order.
fn half_of(bonds: &BondFamily, v: &[f64]) -> Vec<f64> {
    (0..bonds.n_points())
        .flat_map(|i| {
            bonds
                .range(i)
                .filter(move |&b| bonds.neighbors[b] as usize > i)
        })
        .map(|b| v[b])
        .collect()
}

/// What the LPS formulations read, copied out of the prepared simulation, and their per-point
/// scratch: θ, α = 15G/m and c = θ(3K/m − α/3) of every point (production's per-point
/// constants, `elastic.rs`).
struct Lps {
    y: Vec<DVec3>,
    volume: Vec<f64>,
    omega: Vec<f64>,
    omega_half: Vec<f64>,
    m: Vec<f64>,
    bulk_modulus: f64,
    shear_modulus: f64,
    theta: Vec<f64>,
    alpha: Vec<f64>,
    c_iso: Vec<f64>,
}

impl Lps {
    fn of(sim: &Simulation) -> Lps {
        let w = sim.world();
        let bonds = w.resource::<BondFamily>();
        let p = match &w.resource::<BlockMaterials>().0[0] {
            MaterialModel::Elastic(p) => *p,
            other => panic!("the formulations bench runs an Elastic block, found {other:?}"),
        };
        assert_eq!(p.thermal_expansion, 0.0, "no thermal strain");
        let omega = w.resource::<systems::influence::BondInfluence>().0.clone();
        assert_eq!(omega.len(), bonds.n_bonds(), "ω is stored per bond");
        // The pair formulations use one ω per pair: ω depends on ζ and the (uniform) horizon.
        assert!(
            (0..omega.len()).all(|b| omega[b] == omega[bonds.reverse[b] as usize]),
            "ω_ij = ω_ji"
        );
        let n = bonds.n_points();
        Lps {
            y: w.resource::<Kinematics>().current.clone(),
            volume: w.resource::<PointData>().volume.clone(),
            omega_half: half_of(bonds, &omega),
            omega,
            m: w.resource::<systems::material::elastic::LpsState>()
                .weighted_volume
                .clone(),
            bulk_modulus: p.bulk_modulus,
            shear_modulus: p.shear_modulus,
            theta: vec![0.0; n],
            alpha: vec![0.0; n],
            c_iso: vec![0.0; n],
        }
    }

    /// α_i and c_i from θ_i, as production forms them.
    fn point_constants(&mut self) {
        for i in 0..self.m.len() {
            let alpha = 15.0 * self.shear_modulus / self.m[i];
            self.alpha[i] = alpha;
            self.c_iso[i] = self.theta[i] * (3.0 * self.bulk_modulus / self.m[i] - alpha / 3.0);
        }
    }
}

/// The LPS pair force state t_ij + t_ji with t_ij = (1−d)(ω c_i ζ + (1−d) ω α_i e) (the same
/// d, ω, ζ and e at both ends), added in one sum.
#[inline(always)]
fn lps_pair_force_state(d: f64, w: f64, zeta: f64, e: f64, c_sum: f64, alpha_sum: f64) -> f64 {
    (1.0 - d) * (w * c_sum * zeta + (1.0 - d) * w * alpha_sum * e)
}

/// Pass 1 of (b) for one point: the critical-stretch test and θ_i, in family order (the same
/// expression and order as production's dilatation, so θ_i is bit-identical to it).
#[inline(always)]
fn lps_full_dilatation_point(bonds: &BondFamily, l: &Lps, i: usize, d_i: &mut [f64]) -> f64 {
    let yi = l.y[i];
    let family = bonds.range(i);
    let bond_data = bonds.neighbors[family.clone()]
        .iter()
        .zip(&bonds.length[family.clone()])
        .zip(&l.omega[family]);
    let mut sum = 0.0;
    for (d, ((&j, &zeta), &w)) in d_i.iter_mut().zip(bond_data) {
        let j = j as usize;
        let len = (l.y[j] - yi).length();
        if (len - zeta) / zeta > CRITICAL_STRETCH {
            *d = 1.0;
        }
        sum += (1.0 - *d) * w * zeta * (len - zeta) * l.volume[j];
    }
    3.0 * sum / l.m[i]
}

/// Pass 2 of (b) for one point: f_i from the pair force of every directed bond, with α_j, c_j
/// gathered from the neighbour (LAMMPS gathers θ_j and m_j and divides per bond instead).
#[inline(always)]
fn lps_full_force_point(bonds: &BondFamily, l: &Lps, i: usize, d_i: &[f64]) -> DVec3 {
    let (yi, ci, ai) = (l.y[i], l.c_iso[i], l.alpha[i]);
    let family = bonds.range(i);
    let bond_data = bonds.neighbors[family.clone()]
        .iter()
        .zip(&bonds.length[family.clone()])
        .zip(&l.omega[family]);
    let mut sum = DVec3::ZERO;
    for (&d, ((&j, &zeta), &w)) in d_i.iter().zip(bond_data) {
        let j = j as usize;
        let eta = l.y[j] - yi;
        let len = eta.length();
        let t = lps_pair_force_state(d, w, zeta, len - zeta, ci + l.c_iso[j], ai + l.alpha[j]);
        if t != 0.0 {
            sum += (t * (eta / len)) * l.volume[j];
        }
    }
    sum
}

/// (b) for LPS on the calling thread: two passes over the full list (θ needs every bond of a
/// point before its force states), per-point constants between them.
#[inline(never)]
fn lps_full_list_gather(bonds: &BondFamily, l: &mut Lps, d: &mut [f64], f: &mut [DVec3]) {
    for i in 0..f.len() {
        let range = bonds.range(i);
        l.theta[i] = lps_full_dilatation_point(bonds, l, i, &mut d[range]);
    }
    l.point_constants();
    for (i, f_i) in f.iter_mut().enumerate() {
        *f_i = lps_full_force_point(bonds, l, i, &d[bonds.range(i)]);
    }
}

/// (b) for LPS over the current rayon pool.
fn lps_full_list_gather_parallel(bonds: &BondFamily, l: &mut Lps, d: &mut [f64], f: &mut [DVec3]) {
    let mut families: Vec<&mut [f64]> = Vec::with_capacity(f.len());
    let mut rest = &mut *d;
    for i in 0..f.len() {
        let (head, tail) = rest.split_at_mut(bonds.count(i));
        families.push(head);
        rest = tail;
    }
    let mut theta = std::mem::take(&mut l.theta);
    let shared = &*l;
    theta
        .par_iter_mut()
        .zip(families.par_iter_mut())
        .enumerate()
        .for_each(|(i, (th, d_i))| *th = lps_full_dilatation_point(bonds, shared, i, d_i));
    l.theta = theta;
    l.point_constants();
    let (shared, d) = (&*l, &*d);
    f.par_iter_mut()
        .enumerate()
        .for_each(|(i, f_i)| *f_i = lps_full_force_point(bonds, shared, i, &d[bonds.range(i)]));
}

/// (c) for LPS: pass 1 over the pairs (test, then each pair's term added to θ_i and θ_j),
/// per-point constants, pass 2 over the pairs (f_i += p V_j, f_j −= p V_i).
#[inline(never)]
fn lps_half_list_bond_once(half: &HalfList, l: &mut Lps, d: &mut [f64], f: &mut [DVec3]) {
    let n = f.len();
    l.theta.fill(0.0);
    for i in 0..n {
        let (yi, vi) = (l.y[i], l.volume[i]);
        let pairs = half.offsets[i]..half.offsets[i + 1];
        let pair_data = half.neighbors[pairs.clone()]
            .iter()
            .zip(&half.length[pairs.clone()])
            .zip(&l.omega_half[pairs.clone()]);
        let mut sum = 0.0;
        for (d, ((&j, &zeta), &w)) in d[pairs].iter_mut().zip(pair_data) {
            let j = j as usize;
            let len = (l.y[j] - yi).length();
            if (len - zeta) / zeta > CRITICAL_STRETCH {
                *d = 1.0;
            }
            let term = (1.0 - *d) * w * zeta * (len - zeta);
            sum += term * l.volume[j];
            l.theta[j] += term * vi;
        }
        l.theta[i] += sum;
    }
    for i in 0..n {
        l.theta[i] = 3.0 * l.theta[i] / l.m[i];
    }
    l.point_constants();
    f.fill(DVec3::ZERO);
    for i in 0..n {
        let (yi, vi, ci, ai) = (l.y[i], l.volume[i], l.c_iso[i], l.alpha[i]);
        let pairs = half.offsets[i]..half.offsets[i + 1];
        let pair_data = half.neighbors[pairs.clone()]
            .iter()
            .zip(&half.length[pairs.clone()])
            .zip(&l.omega_half[pairs.clone()]);
        let mut sum = DVec3::ZERO;
        for (&d, ((&j, &zeta), &w)) in d[pairs].iter().zip(pair_data) {
            let j = j as usize;
            let eta = l.y[j] - yi;
            let len = eta.length();
            let t = lps_pair_force_state(d, w, zeta, len - zeta, ci + l.c_iso[j], ai + l.alpha[j]);
            if t != 0.0 {
                let p = t * (eta / len);
                sum += p * l.volume[j];
                f[j] -= p * vi;
            }
        }
        f[i] += sum;
    }
}

// ---------------------------------------------------------------------------------------------
// Both models: the check and the timed loops.

/// The two models' formulations (b) and (c) behind one interface.
enum Model {
    Pmb(Points),
    Lps(Box<Lps>),
}

impl Model {
    fn of(sim: &Simulation, lps: bool) -> Model {
        if lps {
            Model::Lps(Box::new(Lps::of(sim)))
        } else {
            Model::Pmb(Points::of(sim))
        }
    }

    fn full(&mut self, bonds: &BondFamily, d: &mut [f64], f: &mut [DVec3]) {
        match self {
            Model::Pmb(p) => full_list_gather(bonds, p, d, f),
            Model::Lps(l) => lps_full_list_gather(bonds, l, d, f),
        }
    }

    fn full_parallel(&mut self, bonds: &BondFamily, d: &mut [f64], f: &mut [DVec3]) {
        match self {
            Model::Pmb(p) => full_list_gather_parallel(bonds, p, d, f),
            Model::Lps(l) => lps_full_list_gather_parallel(bonds, l, d, f),
        }
    }

    fn half(&mut self, half: &HalfList, d: &mut [f64], f: &mut [DVec3]) {
        match self {
            Model::Pmb(p) => half_list_bond_once(half, p, d, f),
            Model::Lps(l) => lps_half_list_bond_once(half, l, d, f),
        }
    }
}

/// Runs the three formulations once on perturbed positions and asserts they agree; restores
/// the simulation's positions and damage afterwards.
fn check(name: &str, lps: bool, sim: &mut Simulation, half: &HalfList, production: &mut Schedule) {
    let original = sim.world().resource::<Kinematics>().current.clone();
    {
        let mut kin = sim.world_mut().resource_mut::<Kinematics>();
        for (i, y) in kin.current.iter_mut().enumerate() {
            let k = 3 * i as u64;
            *y += PERTURBATION * DVec3::new(noise(k), noise(k + 1), noise(k + 2));
        }
    }
    production.run(sim.world_mut());
    let w = sim.world();
    let bonds = w.resource::<BondFamily>();
    let f_a = w.resource::<Kinematics>().force_density.clone();
    let d_a = w.resource::<BondDamage>().np1_values().into_owned();
    let mut model = Model::of(sim, lps);
    let n = f_a.len();

    let mut d_b = vec![0.0; bonds.n_bonds()];
    let mut f_b = vec![DVec3::ZERO; n];
    model.full(bonds, &mut d_b, &mut f_b);
    if let Model::Lps(l) = &model {
        // (b)'s θ is production's expression in production's order.
        let theta_a = &w
            .resource::<systems::material::elastic::LpsState>()
            .dilatation;
        let same = l
            .theta
            .iter()
            .zip(theta_a)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        println!(
            "#   full_list_gather dilatation θ against production: {}",
            if same { "bit-identical" } else { "DIFFERENT" }
        );
        assert!(same, "(b)'s θ is production's");
    }
    let mut d_c = vec![0.0; half.neighbors.len()];
    let mut f_c = vec![DVec3::ZERO; n];
    model.half(half, &mut d_c, &mut f_c);
    let d_c = directed_damage(bonds, &d_c);
    let mut d_b2 = vec![0.0; bonds.n_bonds()];
    let mut f_b2 = vec![DVec3::ZERO; n];
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a 2-thread pool")
        .install(|| model.full_parallel(bonds, &mut d_b2, &mut f_b2));
    compare(
        name,
        (&f_a, &d_a),
        (&f_b, &d_b),
        (&f_c, &d_c),
        (&f_b2, &d_b2),
    );

    let w = sim.world_mut();
    w.resource_mut::<Kinematics>().current = original;
    let mut damage = w.resource_mut::<BondDamage>();
    assert!(damage.n.iter().all(|&d| d == 0.0), "no step was accepted");
    damage.np1.fill(0.0);
    damage.binary.fill(0);
}

/// Per-bond state of each formulation, bytes per directed bond (`omega`: ω stored per bond).
fn state_bytes(name: &str, bonds: &BondFamily, half: &HalfList, omega: bool) {
    let nb = bonds.n_bonds() as f64;
    let w = if omega { 8 } else { 0 };
    // Production: neighbour id 4, ζ 8, reverse id 4, d^N 8, d^NP1 8, t 8 (+ ω; + incoming
    // lists, empty for the symmetric families of this lattice).
    let production = (bonds.neighbors.len() * 4
        + bonds.length.len() * 8
        + bonds.reverse.len() * 4
        + bonds.incoming_bonds.len() * 4
        + bonds.n_bonds() * (3 * 8 + w)) as f64
        / nb;
    let full = (bonds.n_bonds() * (4 + 8 + 8 + w)) as f64 / nb;
    let pairs = half.neighbors.len();
    let half_bytes = (pairs * (4 + 8 + 8 + w)) as f64 / nb;
    let omega = if omega { ", ω" } else { "" };
    println!(
        "# {name} per-bond state, bytes per directed bond: production {production:.1} (id, ζ, \
         reverse, d^N, d^NP1, t{omega}), full_list_gather {full:.1} (id, ζ, d{omega}), \
         half_list_bond_once {half_bytes:.1} (id, ζ, d{omega} per pair; {pairs} pairs)"
    );
}

fn bench_model(c: &mut Criterion<CpuTime>, lps: bool) {
    let (name, material) = if lps {
        ("lps", common::ELASTIC)
    } else {
        ("pmb", common::BOND_BASED)
    };
    let mut sim = common::cube_with_damage(40, material);
    sim.world_mut()
        .resource_mut::<components::time::SimTime>()
        .dt = 1.0e-5;
    let mut production = production_schedule(lps);
    let bonds = sim.world().resource::<BondFamily>().clone();
    assert!(
        bonds.reverse.iter().all(|&r| r != NO_REVERSE),
        "symmetric families"
    );
    let half = HalfList::of(&bonds);
    check(name, lps, &mut sim, &half, &mut production);
    state_bytes(name, &bonds, &half, lps);

    let mut model = Model::of(&sim, lps);
    let n = bonds.n_points();
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(bonds.n_bonds() as u64));
    g.bench_function("production", |b| {
        b.iter(|| production.run(black_box(sim.world_mut())))
    });
    let mut d = vec![0.0; bonds.n_bonds()];
    let mut f = vec![DVec3::ZERO; n];
    g.bench_function("full_list_gather", |b| {
        b.iter(|| model.full(&bonds, black_box(&mut d), &mut f))
    });
    black_box(&f);
    let mut d = vec![0.0; half.neighbors.len()];
    g.bench_function("half_list_bond_once", |b| {
        b.iter(|| model.half(&half, black_box(&mut d), &mut f))
    });
    black_box(&f);
    g.finish();
}

fn main() {
    // One thread: every figure is per core; the production kernels run on the pool's one worker.
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .expect("the global thread pool is built once");
    println!(
        "# formulations, PMB and LPS + Critical Stretch, 40³, 1 thread, process CPU time, {} UTC, \
         load {} at start",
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
