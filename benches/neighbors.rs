//! Neighbour search (spec §1.5) for 10⁶ points with about 120 neighbours each: a 100³ lattice
//! of unit spacing with horizon 3.015 (122 neighbours in the interior). Throughput is in
//! points, so the figure reads as points searched per second.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn lattice(n: usize) -> Vec<[f64; 3]> {
    let mut x = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                x.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    x
}

fn neighbor_search(c: &mut Criterion) {
    let x = lattice(100);
    let horizon = vec![3.015; x.len()];
    let mut group = c.benchmark_group("neighbors");
    group.throughput(Throughput::Elements(x.len() as u64));
    group.sample_size(10);
    group.bench_function("lattice_1e6_horizon_3_015", |b| {
        b.iter(|| peridigm::world::neighbors::neighbor_lists(&x, &horizon).unwrap())
    });
    group.finish();
}

criterion_group!(benches, neighbor_search);
criterion_main!(benches);
