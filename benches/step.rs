//! Force evaluation per model family and one whole Verlet step on a 40×40×40 grid with horizon
//! 3.015 spacings (the Foundation issue's bench). Throughput is reported in bonds, so the figures
//! read as bonds per second.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use systems::schedule::{ModelEvaluation, VerletStep};

mod common;

fn bench_model(c: &mut Criterion, name: &str, material: &str) {
    let mut sim = common::cube(40, material);
    let bonds = sim
        .world()
        .resource::<components::bonds::BondFamily>()
        .n_bonds() as u64;
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(bonds));
    group.sample_size(20);
    group.bench_function("force_density", |b| {
        b.iter(|| sim.world_mut().run_schedule(ModelEvaluation))
    });
    sim.world_mut()
        .resource_mut::<components::time::SimTime>()
        .dt = 1.0e-5;
    group.bench_function("verlet_step", |b| {
        b.iter(|| sim.world_mut().run_schedule(VerletStep))
    });
    group.finish();
}

fn lps(c: &mut Criterion) {
    bench_model(c, "lps", common::ELASTIC);
}

fn pmb(c: &mut Criterion) {
    bench_model(c, "pmb", common::BOND_BASED);
}

fn correspondence(c: &mut Criterion) {
    bench_model(c, "correspondence", common::ELASTIC_CORRESPONDENCE);
}

criterion_group!(benches, lps, pmb, correspondence);
criterion_main!(benches);
