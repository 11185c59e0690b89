//! Evaluation speed of the function language (`systems::function`) on typical boundary-condition
//! strings, 10^6 points per iteration (the brief's target: well under 50 ms, i.e. < 50 ns per
//! evaluation, on one core). Throughput is reported in evaluations.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use systems::function::Function;

const N: usize = 1_000_000;
const XYZT: &[&str] = &["x", "y", "z", "t"];

/// Points spread over x in [0, 1) and t in [0, 4e-5) so both branches of the conditionals run.
fn points() -> Vec<[f64; 4]> {
    (0..N)
        .map(|i| {
            let s = i as f64 / N as f64;
            let x = (s * 7919.0).fract();
            [x, 1.0 - s, 0.5 * s, 4.0e-5 * s]
        })
        .collect()
}

fn bench_eval(c: &mut Criterion) {
    let pts = points();
    let cases = [
        (
            "eval_bc_1e6",
            "value = 0.001*sin(3.14159*t/2.0e-5)*(x > 0.5)",
        ),
        (
            "eval_if_1e6",
            "if(x < 1.0){value = 1.0e-3*t;} else {value = 0.0;}",
        ),
        ("eval_linear_1e6", "0.001*y*t/1.0e-8"),
        (
            "eval_twist_1e6",
            " if(t <= 0.2)\\{ value = x*cos(1.5*t)-y*sin(1.5*t)-x; \\} else\\{ value = x*cos(1.5*0.2)-y*sin(1.5*0.2)-x; \\} ",
        ),
        ("eval_const_1e6", "-244.959"),
    ];
    let mut group = c.benchmark_group("function");
    group.throughput(Throughput::Elements(N as u64));
    group.sample_size(10);
    for (id, src) in cases {
        let f = Function::compile(src, XYZT).expect("bench expression compiles");
        group.bench_function(id, |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for p in &pts {
                    sum += f.eval(black_box(p));
                }
                sum
            })
        });
    }
    group.finish();
}

fn bench_compile(c: &mut Criterion) {
    let src = " if(t <= 0.2)\\{ value = x*cos(1.5*t)-y*sin(1.5*t)-x; \\} else\\{ value = x*cos(1.5*0.2)-y*sin(1.5*0.2)-x; \\} ";
    let mut group = c.benchmark_group("function");
    group.throughput(Throughput::Elements(1));
    group.bench_function("compile_twist", |b| {
        b.iter(|| Function::compile(black_box(src), XYZT).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench_eval, bench_compile);
criterion_main!(benches);
