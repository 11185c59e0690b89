//! The quasi-static solver on a 50×32×32 bar (51,200 points, `Elastic`, horizon 1.5 spacings,
//! pulled 0.1 % at one end): one whole load step timed once with its counters (Newton
//! iterations, tangent and linear-solve time; too slow for criterion's ten samples), the
//! analytic tangent assembly and one model evaluation under criterion, the coloured
//! finite-difference tangent timed once; a whole load step of a 25×16×16 bar (6,400 points)
//! under criterion.
//! Finite differences probing one point at a time (what Peridigm does, in whole-model form)
//! are measured on a 10×10×10 cube next to the coloured ones there; their cost grows as N², so
//! the 51,200-point figure is extrapolated from it (×(51200/1000)²).
use std::sync::Arc;

use bevy_ecs::prelude::*;
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use peridigm::run::Simulation;
use systems::schedule::ModelEvaluation;
use systems::solver::quasi_static::{self, QuasiStaticParams, Tolerance};
use systems::solver::tangent;

fn ids(nx: usize, ny: usize, nz: usize, i: usize) -> String {
    let mut s = String::new();
    for k in 0..nz {
        for j in 0..ny {
            s.push_str(&format!("{} ", 1 + i + nx * (j + ny * k)));
        }
    }
    s
}

/// An `Elastic` bar of nx×ny×nz unit cells, min-x face fixed, max-x face pulled by 10⁻³ nx t.
fn bar(nx: usize, ny: usize, nz: usize) -> Simulation {
    let deck = format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {nx}.0
      Y Length: {ny}.0
      Z Length: {nz}.0
      Number Points X: {nx}
      Number Points Y: {ny}
      Number Points Z: {nz}
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.5
  Boundary Conditions:
    Min X Node Set: "{min}"
    Max X Node Set: "{max}"
    Fix X:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.0"
    Fix Y:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "y"
      Value: "0.0"
    Fix Z:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "z"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "x"
      Value: "{pull}*t"
  Solver:
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 1
"#,
        min = ids(nx, ny, nz, 0),
        max = ids(nx, ny, nz, nx - 1),
        pull = 1.0e-3 * nx as f64,
    );
    let deck = peridigm::deck::parse_yaml(&deck, std::path::Path::new("bench.yaml"))
        .expect("bench deck parses");
    Simulation::prepare(&deck, std::path::Path::new("."), std::path::Path::new("."))
        .expect("bench deck builds")
}

/// A world deformed by the pull's linear field (so bonds are stretched), evaluated.
fn deformed(nx: usize, ny: usize, nz: usize) -> World {
    let mut sim = bar(nx, ny, nz);
    let mut world = std::mem::take(sim.world_mut());
    world.resource_scope(|world, mut kin: Mut<components::point::Kinematics>| {
        let points = world.resource::<components::point::PointData>();
        for i in 0..points.len() {
            let x = points.reference[i];
            kin.displacement[i].x = 1.0e-3 * x.x;
            kin.current[i] = x + kin.displacement[i];
        }
    });
    world.run_schedule(ModelEvaluation);
    world
}

fn params() -> QuasiStaticParams {
    QuasiStaticParams {
        times: vec![0.0, 1.0],
        max_iterations: 10,
        tolerance: Tolerance::Relative(1.0e-6),
        damped_scale: 1.0001,
        damped_shift: 1.0e-5,
        disable_heuristics: false,
        initialize_predictor: false,
        adaptive: None,
        linear_tolerance: 1.0e-4,
    }
}

/// One load step of the bar, returning its report.
fn solve_once(nx: usize, ny: usize, nz: usize) -> quasi_static::StepReport {
    let mut world = std::mem::take(bar(nx, ny, nz).world_mut());
    let mut report = None;
    quasi_static::run::<()>(
        &mut world,
        &params(),
        &[],
        &mut |_, r| {
            report = Some(*r);
            Ok(())
        },
        &mut |_| {},
        &mut |_| {},
    )
    .expect("the bench load step converges");
    report.expect("one step was accepted")
}

fn load_step(c: &mut Criterion) {
    // 51,200 points: one load step takes minutes on two cores, too long for criterion's ten
    // samples, so it is timed once here with the step's own counters.
    let start = std::time::Instant::now();
    let r = solve_once(50, 32, 32);
    let wall = start.elapsed().as_secs_f64();
    eprintln!(
        "51,200 points, one load step (single measurement): {wall:.1} s, {} Newton iterations \
         ({:.1} s per iteration), tangent assembly {:.2} s, linear solves {:.1} s, {} model \
         evaluations",
        r.iterations,
        wall / f64::from(r.iterations.max(1)),
        r.assembly_time.as_secs_f64(),
        r.solve_time.as_secs_f64(),
        r.evaluations
    );
    let mut group = c.benchmark_group("quasi_static_6k");
    group.sample_size(10);
    group.bench_function("load_step", |b| {
        b.iter_batched(
            || std::mem::take(bar(25, 16, 16).world_mut()),
            |mut world| {
                quasi_static::run::<()>(
                    &mut world,
                    &params(),
                    &[],
                    &mut |_, _| Ok(()),
                    &mut |_| {},
                    &mut |_| {},
                )
                .expect("the bench load step converges");
                world
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
    let (nx, ny, nz) = (50, 32, 32);
    let mut group = c.benchmark_group("quasi_static_51k");
    group.sample_size(10);
    let world = deformed(nx, ny, nz);
    let pattern = Arc::new(tangent::pattern_of(&world));
    eprintln!(
        "{} points, {} blocks of 3×3 in the tangent",
        pattern.n_points(),
        pattern.n_blocks()
    );
    group.bench_function("tangent_analytic", |b| {
        b.iter(|| tangent::assemble_analytic(&world, &pattern))
    });
    let mut world = world;
    group.bench_function("model_evaluation", |b| {
        b.iter(|| world.run_schedule(ModelEvaluation))
    });
    group.finish();
    // The coloured finite-difference tangent at 51,200 points: 6 × colours whole-model
    // evaluations, timed once (ten criterion samples would take several minutes).
    let (colours, n_colours) =
        tangent::colouring(world.resource::<components::bonds::BondFamily>());
    let eps = tangent::default_probe_length(world.resource::<components::point::PointData>());
    let start = std::time::Instant::now();
    let k =
        tangent::assemble_finite_difference(&mut world, &pattern, &colours, n_colours, eps, 1.0);
    eprintln!(
        "51,200 points: coloured FD tangent (single measurement) {:.1} s with {n_colours} colours \
         ({} whole-model evaluations)",
        start.elapsed().as_secs_f64(),
        6 * n_colours
    );
    drop(k);
}

fn point_by_point(c: &mut Criterion) {
    let mut world = deformed(10, 10, 10);
    let pattern = Arc::new(tangent::pattern_of(&world));
    let (colours, n_colours) =
        tangent::colouring(world.resource::<components::bonds::BondFamily>());
    let n = colours.len();
    let one_by_one: Vec<u32> = (0..n as u32).collect();
    let eps = tangent::default_probe_length(world.resource::<components::point::PointData>());
    let mut group = c.benchmark_group("fd_1k");
    group.sample_size(10);
    group.bench_function("tangent_coloured_fd", |b| {
        b.iter(|| {
            tangent::assemble_finite_difference(&mut world, &pattern, &colours, n_colours, eps, 1.0)
        })
    });
    group.bench_function("tangent_point_by_point_fd", |b| {
        b.iter(|| {
            tangent::assemble_finite_difference(&mut world, &pattern, &one_by_one, n, eps, 1.0)
        })
    });
    group.finish();
}

criterion_group!(benches, load_step, point_by_point);
criterion_main!(benches);
