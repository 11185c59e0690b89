//! The pair-force kernels scalar and four bonds at a time (issue 25,
//! `systems::material::pair_force::simd`), one thread, process CPU time, on the compact
//! layout's state of a `SIMD_N`³ cube (default 24³, horizon 3.015, Critical Stretch, 0.1 %
//! strain): PMB damage + force (`bond_based::evaluate`) and the LPS force pass (`lps::force`)
//! on the scalar kernels, the AVX2 lanes and the portable lanes, and beside them what bounds
//! the loop: the gather of y_j, c_j, V_j alone and the PMB force without the damage test.
//! Throughput is in bonds ("elem/s" reads as bonds per second).
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use systems::material::pair_force::simd::Isa;
use systems::material::pair_force::{PairForceEvaluation, PairLaw, bond_based, lps};

mod common;

fn kernels(c: &mut Criterion<common::CpuTime>) {
    use components::bonds::{BondDamage, BondFamily};
    use components::point::{Kinematics, PointData};
    let n: usize = std::env::var("SIMD_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24);
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .ok();
    let lanes = [
        ("scalar", None),
        ("avx2", Some(Isa::detect())),
        ("portable", Some(Isa::portable())),
    ];
    println!(
        "# simd, {n}³, 1 thread, {} UTC, load {}",
        common::now(),
        common::load()
    );
    for deck in [common::BOND_BASED, common::ELASTIC] {
        let mut sim = common::cube_with_damage(n, deck);
        let w = sim.world_mut();
        let bonds = w.resource::<BondFamily>().clone();
        let y = w.resource::<Kinematics>().current.clone();
        let volume = w.resource::<PointData>().volume.clone();
        let mut damage = w.resource::<BondDamage>().clone();
        let plan = w
            .resource::<PairForceEvaluation>()
            .0
            .clone()
            .expect("pair forces");
        let mut group = c.benchmark_group("simd");
        group.throughput(Throughput::Elements(bonds.n_bonds() as u64));
        group.sample_size(10);
        let mut f = vec![DVec3::ZERO; y.len()];
        match &plan.law {
            PairLaw::BondBased { micromodulus } => {
                for (name, isa) in lanes {
                    for (what, s_c) in [
                        ("damage + force", plan.critical_stretch.as_ref()),
                        ("force", None),
                    ] {
                        group.bench_function(format!("PMB {what}, {name}"), |b| {
                            b.iter(|| {
                                bond_based::evaluate(
                                    &bonds,
                                    &y,
                                    &volume,
                                    micromodulus,
                                    s_c,
                                    isa,
                                    &mut damage,
                                    &mut f,
                                );
                            });
                        });
                    }
                }
                group.bench_function("gather y_j, c_j, V_j alone", |b| {
                    b.iter(|| {
                        let mut acc = 0.0;
                        for i in 0..y.len() {
                            for &j in &bonds.neighbors[bonds.range(i)] {
                                let j = j as usize;
                                acc += y[j].x + y[j].y + y[j].z + micromodulus[j] + volume[j];
                            }
                        }
                        std::hint::black_box(acc)
                    });
                });
            }
            PairLaw::Lps { moduli, .. } => {
                let lps_state = w.resource::<systems::material::elastic::LpsState>().clone();
                let omega = w.resource::<systems::influence::BondInfluence>().0.clone();
                let mut constants = vec![[0.0; 2]; y.len()];
                for (name, isa) in lanes {
                    let input = lps::LpsInput {
                        bonds: &bonds,
                        omega: &omega,
                        unit_omega: &plan.unit_omega,
                        y: &y,
                        volume: &volume,
                        m: &lps_state.weighted_volume,
                        moduli,
                        critical_stretch: plan.critical_stretch.as_ref(),
                        lanes: isa,
                    };
                    group.bench_function(format!("LPS force pass, {name}"), |b| {
                        b.iter(|| {
                            lps::force(
                                &input,
                                &damage,
                                &lps_state.dilatation,
                                &mut constants,
                                &mut f,
                            );
                        });
                    });
                }
            }
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(common::CpuTime);
    targets = kernels
}
criterion_main!(benches);
