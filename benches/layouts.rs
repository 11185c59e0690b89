//! Layouts side by side (issue 11): the same PMB and LPS force kernels over
//! (a) bevy_ecs component storage queried directly (neighbours fetched by `Entity`),
//! (b) structure-of-arrays slices indexed by point id (the production layout: `Kinematics`,
//!     `PointData`, `BondFamily` are slices of `DVec3`/`f64`/`u32`),
//! (c) an array of structs per point and per bond,
//! each with CSR families, and each with the points in the order the grid generator writes them
//! (`read`), reordered along a Morton (Z-order) curve with every family sorted (`morton`), and
//! shuffled (`shuffled`, what an unordered mesh file gives).
//!
//! Every variant runs on one thread (the layout, not the parallel split, is what differs) over
//! a cube of `LAYOUT_N`³ points (default 32³ = 32,768, ~3.7 M bonds), horizon 3.015 spacings,
//! and its forces are checked against the SoA/read result before timing (relative 1e-12).
//! Throughput is in bonds, so criterion's "elem/s" reads as bonds per second.
//!
//! Then the production run's per-bond layouts (`peridigm --layout`, issue 25), each on the same
//! `LAYOUT_RUN_N`³ cube (default 24³) with Critical Stretch, `Elastic` and `Elastic Bond
//! Based`: the bytes per bond of the per-bond arrays the run holds and the ns per bond of one
//! whole Verlet step (median of 15 steps after 3, one line each, with the time and load); the
//! compact layout's state after those steps is checked bit for bit against the pair-force
//! layout's, and Peridigm's order against both to rounding.
//!
//! Kernels (full lists, gather per point, as production does):
//! PMB  f_i = Σ_j (1−d) c s_ij η/|η| V_j, s = (|η| − ζ)/ζ;
//! LPS  θ_i = 3/m_i Σ_j (1−d) ζ e V_j, then
//!      f_i = Σ_j (1−d)[(3K−5G)(θ_i/m_i + θ_j/m_j) ζ + 15G(1/m_i + 1/m_j) e] η/|η| V_j.
use bevy_ecs::prelude::*;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use peridigm::run::{Layout, Simulation};

mod common;

const HORIZON: f64 = 3.015;
const C: f64 = 1.0e3;
const K: f64 = 2.0;
const G: f64 = 1.2;

/// Points, their lattice coordinates and CSR families in some order.
struct Lattice {
    x: Vec<DVec3>,
    y: Vec<DVec3>,
    volume: Vec<f64>,
    offsets: Vec<usize>,
    neighbors: Vec<u32>,
    length: Vec<f64>,
    damage: Vec<f64>,
    /// `order[k]` = the as-read index of the point stored at k.
    order: Vec<usize>,
}

fn morton(ix: usize, iy: usize, iz: usize) -> u64 {
    fn spread(v: usize) -> u64 {
        let mut x = v as u64 & 0x1f_ffff;
        x = (x | x << 32) & 0x1f00000000ffff;
        x = (x | x << 16) & 0x1f0000ff0000ff;
        x = (x | x << 8) & 0x100f00f00f00f00f;
        x = (x | x << 4) & 0x10c30c30c30c30c3;
        x = (x | x << 2) & 0x1249249249249249;
        x
    }
    spread(ix) | spread(iy) << 1 | spread(iz) << 2
}

/// A deterministic pseudo-random permutation (xorshift, Fisher–Yates).
fn shuffled(n: usize) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    for i in (1..n).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        p.swap(i, (s % (i as u64 + 1)) as usize);
    }
    p
}

impl Lattice {
    /// An n³ unit lattice in x-fastest order, stored in `ordering`.
    fn new(n: usize, ordering: &str) -> Self {
        let idx = |ix: usize, iy: usize, iz: usize| ix + n * (iy + n * iz);
        let read: Vec<(usize, usize, usize)> = (0..n * n * n)
            .map(|p| (p % n, (p / n) % n, p / (n * n)))
            .collect();
        let order: Vec<usize> = match ordering {
            "read" => (0..read.len()).collect(),
            "morton" => {
                let mut o: Vec<usize> = (0..read.len()).collect();
                o.sort_by_key(|&p| morton(read[p].0, read[p].1, read[p].2));
                o
            }
            "shuffled" => shuffled(read.len()),
            _ => unreachable!(),
        };
        let mut new_of = vec![0u32; read.len()];
        for (k, &p) in order.iter().enumerate() {
            new_of[p] = k as u32;
        }
        let r = HORIZON.floor() as isize;
        let mut offsets = vec![0];
        let mut neighbors = Vec::new();
        let mut length = Vec::new();
        let x: Vec<DVec3> = order
            .iter()
            .map(|&p| DVec3::new(read[p].0 as f64, read[p].1 as f64, read[p].2 as f64))
            .collect();
        for &p in &order {
            let (ix, iy, iz) = read[p];
            let mut fam: Vec<u32> = Vec::new();
            for dz in -r..=r {
                for dy in -r..=r {
                    for dx in -r..=r {
                        let d2 = (dx * dx + dy * dy + dz * dz) as f64;
                        if d2 == 0.0 || d2 > HORIZON * HORIZON {
                            continue;
                        }
                        let (jx, jy, jz) = (ix as isize + dx, iy as isize + dy, iz as isize + dz);
                        let inside = |v: isize| v >= 0 && v < n as isize;
                        if inside(jx) && inside(jy) && inside(jz) {
                            fam.push(new_of[idx(jx as usize, jy as usize, jz as usize)]);
                        }
                    }
                }
            }
            fam.sort_unstable();
            let i = new_of[p] as usize;
            for &j in &fam {
                length.push((x[j as usize] - x[i]).length());
            }
            neighbors.extend_from_slice(&fam);
            offsets.push(neighbors.len());
        }
        // A smooth, non-uniform deformation so every bond is stretched differently, and a
        // sprinkling of broken bonds.
        let y: Vec<DVec3> = x
            .iter()
            .map(|p| {
                *p + 1e-3
                    * DVec3::new(
                        (0.3 * p.y).sin() * p.x,
                        (0.2 * p.z).cos() * p.y,
                        0.5 * p.x * p.z / n as f64,
                    )
            })
            .collect();
        // Broken bonds chosen by the as-read ids of the pair, so every ordering breaks the same.
        let mut damage = Vec::with_capacity(neighbors.len());
        for i in 0..x.len() {
            for &j in &neighbors[offsets[i]..offsets[i + 1]] {
                let (a, b) = (order[i], order[j as usize]);
                damage.push(if (a + 3 * b) % 17 == 0 { 1.0 } else { 0.0 });
            }
        }
        Lattice {
            volume: vec![1.0; x.len()],
            x,
            y,
            offsets,
            neighbors,
            length,
            damage,
            order,
        }
    }

    fn n_bonds(&self) -> usize {
        self.neighbors.len()
    }

    fn weighted_volume(&self) -> Vec<f64> {
        (0..self.x.len())
            .map(|i| {
                (self.offsets[i]..self.offsets[i + 1])
                    .map(|b| {
                        self.length[b] * self.length[b] * self.volume[self.neighbors[b] as usize]
                    })
                    .sum()
            })
            .collect()
    }
}

// (b) SoA: the production layout.
mod soa {
    use super::*;

    pub fn pmb(l: &Lattice, f: &mut [DVec3]) {
        for (i, fi) in f.iter_mut().enumerate() {
            let yi = l.y[i];
            let mut sum = DVec3::ZERO;
            for b in l.offsets[i]..l.offsets[i + 1] {
                let j = l.neighbors[b] as usize;
                let eta = l.y[j] - yi;
                let r = eta.length();
                let zeta = l.length[b];
                let s = (r - zeta) / zeta;
                sum += ((1.0 - l.damage[b]) * C * s * l.volume[j] / r) * eta;
            }
            *fi = sum;
        }
    }

    pub fn lps(l: &Lattice, m: &[f64], theta: &mut [f64], f: &mut [DVec3]) {
        for (i, t) in theta.iter_mut().enumerate() {
            let yi = l.y[i];
            let mut sum = 0.0;
            for b in l.offsets[i]..l.offsets[i + 1] {
                let j = l.neighbors[b] as usize;
                let zeta = l.length[b];
                let e = (l.y[j] - yi).length() - zeta;
                sum += (1.0 - l.damage[b]) * zeta * e * l.volume[j];
            }
            *t = 3.0 * sum / m[i];
        }
        for (i, fi) in f.iter_mut().enumerate() {
            let yi = l.y[i];
            let (ti, mi) = (theta[i] / m[i], 1.0 / m[i]);
            let mut sum = DVec3::ZERO;
            for b in l.offsets[i]..l.offsets[i + 1] {
                let j = l.neighbors[b] as usize;
                let eta = l.y[j] - yi;
                let r = eta.length();
                let zeta = l.length[b];
                let e = r - zeta;
                let t = (1.0 - l.damage[b])
                    * ((3.0 * K - 5.0 * G) * (ti + theta[j] / m[j]) * zeta
                        + 15.0 * G * (mi + 1.0 / m[j]) * e);
                sum += (t * l.volume[j] / r) * eta;
            }
            *fi = sum;
        }
    }
}

// (c) AoS: one struct per point, one per bond.
mod aos {
    use super::*;

    #[derive(Clone, Copy)]
    pub struct Point {
        pub y: DVec3,
        pub volume: f64,
        pub m: f64,
        pub theta: f64,
        pub force: DVec3,
    }

    #[derive(Clone, Copy)]
    pub struct Bond {
        pub j: u32,
        pub zeta: f64,
        pub damage: f64,
    }

    pub struct Model {
        pub points: Vec<Point>,
        pub offsets: Vec<usize>,
        pub bonds: Vec<Bond>,
    }

    impl Model {
        pub fn new(l: &Lattice, m: &[f64]) -> Self {
            Model {
                points: (0..l.x.len())
                    .map(|i| Point {
                        y: l.y[i],
                        volume: l.volume[i],
                        m: m[i],
                        theta: 0.0,
                        force: DVec3::ZERO,
                    })
                    .collect(),
                offsets: l.offsets.clone(),
                bonds: (0..l.n_bonds())
                    .map(|b| Bond {
                        j: l.neighbors[b],
                        zeta: l.length[b],
                        damage: l.damage[b],
                    })
                    .collect(),
            }
        }
    }

    pub fn pmb(m: &mut Model) {
        for i in 0..m.points.len() {
            let yi = m.points[i].y;
            let mut sum = DVec3::ZERO;
            for bond in &m.bonds[m.offsets[i]..m.offsets[i + 1]] {
                let pj = &m.points[bond.j as usize];
                let eta = pj.y - yi;
                let r = eta.length();
                let s = (r - bond.zeta) / bond.zeta;
                sum += ((1.0 - bond.damage) * C * s * pj.volume / r) * eta;
            }
            m.points[i].force = sum;
        }
    }

    pub fn lps(m: &mut Model) {
        for i in 0..m.points.len() {
            let yi = m.points[i].y;
            let mut sum = 0.0;
            for bond in &m.bonds[m.offsets[i]..m.offsets[i + 1]] {
                let pj = &m.points[bond.j as usize];
                let e = (pj.y - yi).length() - bond.zeta;
                sum += (1.0 - bond.damage) * bond.zeta * e * pj.volume;
            }
            m.points[i].theta = 3.0 * sum / m.points[i].m;
        }
        for i in 0..m.points.len() {
            let pi = m.points[i];
            let (ti, mi) = (pi.theta / pi.m, 1.0 / pi.m);
            let mut sum = DVec3::ZERO;
            for bond in &m.bonds[m.offsets[i]..m.offsets[i + 1]] {
                let pj = &m.points[bond.j as usize];
                let eta = pj.y - pi.y;
                let r = eta.length();
                let e = r - bond.zeta;
                let t = (1.0 - bond.damage)
                    * ((3.0 * K - 5.0 * G) * (ti + pj.theta / pj.m) * bond.zeta
                        + 15.0 * G * (mi + 1.0 / pj.m) * e);
                sum += (t * pj.volume / r) * eta;
            }
            m.points[i].force = sum;
        }
    }
}

// (a) bevy_ecs components, neighbours looked up by `Entity` through a query.
mod ecs {
    use super::*;

    #[derive(Component)]
    pub struct Current(pub DVec3);
    #[derive(Component)]
    pub struct Volume(pub f64);
    #[derive(Component)]
    pub struct WeightedVolume(pub f64);
    #[derive(Component)]
    pub struct Dilatation(pub f64);
    #[derive(Component)]
    pub struct Force(pub DVec3);

    pub struct Model {
        pub world: World,
        pub entities: Vec<Entity>,
        pub offsets: Vec<usize>,
        pub neighbors: Vec<Entity>,
        pub length: Vec<f64>,
        pub damage: Vec<f64>,
        pub scratch: Vec<DVec3>,
        pub scratch_theta: Vec<f64>,
    }

    impl Model {
        pub fn new(l: &Lattice, m: &[f64]) -> Self {
            let mut world = World::new();
            let entities: Vec<Entity> = (0..l.x.len())
                .map(|i| {
                    world
                        .spawn((
                            Current(l.y[i]),
                            Volume(l.volume[i]),
                            WeightedVolume(m[i]),
                            Dilatation(0.0),
                            Force(DVec3::ZERO),
                        ))
                        .id()
                })
                .collect();
            Model {
                world,
                neighbors: l.neighbors.iter().map(|&j| entities[j as usize]).collect(),
                entities,
                offsets: l.offsets.clone(),
                length: l.length.clone(),
                damage: l.damage.clone(),
                scratch: vec![DVec3::ZERO; l.x.len()],
                scratch_theta: vec![0.0; l.x.len()],
            }
        }
    }

    pub fn pmb(m: &mut Model) {
        let mut q = m.world.query::<(&Current, &Volume)>();
        for (i, &e) in m.entities.iter().enumerate() {
            let (yi, _) = q.get(&m.world, e).expect("point entity");
            let yi = yi.0;
            let mut sum = DVec3::ZERO;
            for b in m.offsets[i]..m.offsets[i + 1] {
                let (yj, vj) = q.get(&m.world, m.neighbors[b]).expect("neighbour entity");
                let eta = yj.0 - yi;
                let r = eta.length();
                let zeta = m.length[b];
                let s = (r - zeta) / zeta;
                sum += ((1.0 - m.damage[b]) * C * s * vj.0 / r) * eta;
            }
            m.scratch[i] = sum;
        }
        let mut out = m.world.query::<&mut Force>();
        for (mut f, s) in out.iter_mut(&mut m.world).zip(&m.scratch) {
            f.0 = *s;
        }
    }

    pub fn lps(m: &mut Model) {
        let mut q = m.world.query::<(&Current, &Volume, &WeightedVolume)>();
        for (i, &e) in m.entities.iter().enumerate() {
            let (yi, _, mi) = q.get(&m.world, e).expect("point entity");
            let yi = yi.0;
            let mut sum = 0.0;
            for b in m.offsets[i]..m.offsets[i + 1] {
                let (yj, vj, _) = q.get(&m.world, m.neighbors[b]).expect("neighbour entity");
                let zeta = m.length[b];
                let ext = (yj.0 - yi).length() - zeta;
                sum += (1.0 - m.damage[b]) * zeta * ext * vj.0;
            }
            m.scratch_theta[i] = 3.0 * sum / mi.0;
        }
        let mut th = m.world.query::<&mut Dilatation>();
        for (mut t, s) in th.iter_mut(&mut m.world).zip(&m.scratch_theta) {
            t.0 = *s;
        }
        let mut q = m
            .world
            .query::<(&Current, &Volume, &WeightedVolume, &Dilatation)>();
        for (i, &e) in m.entities.iter().enumerate() {
            let (yi, _, wi, thi) = q.get(&m.world, e).expect("point entity");
            let (yi, ti, mi) = (yi.0, thi.0 / wi.0, 1.0 / wi.0);
            let mut sum = DVec3::ZERO;
            for b in m.offsets[i]..m.offsets[i + 1] {
                let (yj, vj, wj, thj) = q.get(&m.world, m.neighbors[b]).expect("neighbour");
                let eta = yj.0 - yi;
                let r = eta.length();
                let zeta = m.length[b];
                let ext = r - zeta;
                let t = (1.0 - m.damage[b])
                    * ((3.0 * K - 5.0 * G) * (ti + thj.0 / wj.0) * zeta
                        + 15.0 * G * (mi + 1.0 / wj.0) * ext);
                sum += (t * vj.0 / r) * eta;
            }
            m.scratch[i] = sum;
        }
        let mut out = m.world.query::<&mut Force>();
        for (mut f, s) in out.iter_mut(&mut m.world).zip(&m.scratch) {
            f.0 = *s;
        }
    }

    pub fn forces(m: &mut Model) -> Vec<DVec3> {
        let mut q = m.world.query::<&Force>();
        m.entities
            .iter()
            .map(|&e| q.get(&m.world, e).expect("point entity").0)
            .collect()
    }
}

/// Forces of a variant, put back in as-read order.
fn as_read(l: &Lattice, f: &[DVec3]) -> Vec<DVec3> {
    let mut out = vec![DVec3::ZERO; f.len()];
    for (k, &p) in l.order.iter().enumerate() {
        out[p] = f[k];
    }
    out
}

fn assert_close(what: &str, reference: &[DVec3], f: &[DVec3]) {
    let scale = reference.iter().map(|v| v.length()).fold(0.0, f64::max);
    for (i, (a, b)) in reference.iter().zip(f).enumerate() {
        assert!(
            (*a - *b).length() <= 1e-12 * scale,
            "{what}: point {i}: {a} vs {b}"
        );
    }
}

fn layouts(c: &mut Criterion) {
    let n: usize = std::env::var("LAYOUT_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(32);
    let mut reference: Option<(Vec<DVec3>, Vec<DVec3>)> = None;
    for ordering in ["read", "morton", "shuffled"] {
        let l = Lattice::new(n, ordering);
        let m = l.weighted_volume();
        let np = l.x.len();
        let mut f = vec![DVec3::ZERO; np];
        let mut theta = vec![0.0; np];
        soa::pmb(&l, &mut f);
        let pmb_ref = as_read(&l, &f);
        soa::lps(&l, &m, &mut theta, &mut f);
        let lps_ref = as_read(&l, &f);
        let (pmb_read, lps_read) =
            reference.get_or_insert_with(|| (pmb_ref.clone(), lps_ref.clone()));
        assert_close(&format!("soa pmb {ordering}"), pmb_read, &pmb_ref);
        assert_close(&format!("soa lps {ordering}"), lps_read, &lps_ref);
        let mut a = aos::Model::new(&l, &m);
        aos::pmb(&mut a);
        let fa: Vec<DVec3> = a.points.iter().map(|p| p.force).collect();
        assert_close(&format!("aos pmb {ordering}"), pmb_read, &as_read(&l, &fa));
        aos::lps(&mut a);
        let fa: Vec<DVec3> = a.points.iter().map(|p| p.force).collect();
        assert_close(&format!("aos lps {ordering}"), lps_read, &as_read(&l, &fa));
        let mut e = ecs::Model::new(&l, &m);
        ecs::pmb(&mut e);
        assert_close(
            &format!("ecs pmb {ordering}"),
            pmb_read,
            &as_read(&l, &ecs::forces(&mut e)),
        );
        ecs::lps(&mut e);
        assert_close(
            &format!("ecs lps {ordering}"),
            lps_read,
            &as_read(&l, &ecs::forces(&mut e)),
        );

        let mut group = c.benchmark_group(format!("layouts/{ordering}"));
        group.throughput(Throughput::Elements(l.n_bonds() as u64));
        group.sample_size(10);
        group.bench_function("pmb/ecs", |b| b.iter(|| ecs::pmb(&mut e)));
        group.bench_function("pmb/soa", |b| b.iter(|| soa::pmb(&l, &mut f)));
        group.bench_function("pmb/aos", |b| b.iter(|| aos::pmb(&mut a)));
        group.bench_function("lps/ecs", |b| b.iter(|| ecs::lps(&mut e)));
        group.bench_function("lps/soa", |b| {
            b.iter(|| soa::lps(&l, &m, &mut theta, &mut f))
        });
        group.bench_function("lps/aos", |b| b.iter(|| aos::lps(&mut a)));
        group.finish();
    }
}

/// Bytes per bond of the per-bond arrays `sim` holds (capacities: what is allocated).
fn per_bond_bytes(sim: &Simulation) -> f64 {
    let w = sim.world();
    let f = w.resource::<components::bonds::BondFamily>();
    let d = w.resource::<components::bonds::BondDamage>();
    let bytes = 4 * (f.neighbors.capacity() + f.reverse.capacity() + f.incoming_bonds.capacity())
        + 8 * f.length.capacity()
        + d.heap_bytes()
        + 8 * w.resource::<components::bonds::BondForces>().t.capacity()
        + 8 * w
            .resource::<systems::influence::BondInfluence>()
            .0
            .capacity();
    bytes as f64 / f.n_bonds() as f64
}

/// Each run layout on one problem: bytes and ns per bond (see the module docs).
fn run_layouts(_: &mut Criterion) {
    use systems::schedule::VerletStep;
    let n: usize = std::env::var("LAYOUT_RUN_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24);
    for (material, deck) in [
        ("Elastic", common::ELASTIC),
        ("Elastic Bond Based", common::BOND_BASED),
    ] {
        let mut states = Vec::new();
        for layout in Layout::ALL {
            let mut sim = common::cube_with_damage(n, deck);
            sim.use_layout(layout);
            assert_eq!(sim.layout(), layout, "{material} takes {layout:?}");
            sim.world_mut()
                .resource_mut::<components::time::SimTime>()
                .dt = 1.0e-5;
            let bonds = sim
                .world()
                .resource::<components::bonds::BondFamily>()
                .n_bonds();
            let mut times: Vec<f64> = (0..18)
                .map(|_| {
                    let t = std::time::Instant::now();
                    sim.world_mut().run_schedule(VerletStep);
                    t.elapsed().as_secs_f64()
                })
                .skip(3)
                .collect();
            times.sort_by(f64::total_cmp);
            println!(
                "layouts/run {material}, {n}³, {bonds} bonds, {:>14}: {:5.1} B/bond, {:6.2} ns/bond \
                 ({}, load {})",
                layout.name(),
                per_bond_bytes(&sim),
                times[times.len() / 2] * 1e9 / bonds as f64,
                common::now(),
                common::load()
            );
            let w = sim.world();
            states.push((
                w.resource::<components::point::Kinematics>()
                    .current
                    .clone(),
                w.resource::<components::bonds::BondDamage>()
                    .np1_values()
                    .into_owned(),
            ));
        }
        let (order, pair, compact) = (&states[0], &states[1], &states[2]);
        assert!(
            pair == compact,
            "{material}: compact gives the pair-force bits"
        );
        assert_eq!(order.1, pair.1, "{material}: the same bonds break");
        let scale = order.0.iter().map(|y| y.length()).fold(0.0, f64::max);
        for (a, b) in order.0.iter().zip(&pair.0) {
            assert!(
                (*a - *b).length() <= 1e-12 * scale,
                "{material}: {a} vs {b}"
            );
        }
    }
}

criterion_group!(benches, layouts, run_layouts);
criterion_main!(benches);
