//! The model library's families (issue 22) beside `Elastic Correspondence`, on the step bench's
//! 40³ lattice (horizon 3.015 spacings, 0.1 % strain; `common::cube`): one force evaluation
//! (`ModelEvaluation`) and one Verlet step per model, throughput in directed bonds, so
//! criterion's "elem/s" reads as bonds per second and the cost per bond of each family sits
//! next to classic correspondence's in one run.
//!
//! Groups: `correspondence` (classic `Elastic Correspondence`, the reference),
//! `bond_associated` (`Elastic Bond Associated Correspondence`: a deformation gradient per
//! bond over the bond's associated horizon), `bond_associated_plastic` (`Elastic Plastic Bond
//! Associated Correspondence`: the same kinematics, a return mapping per bond),
//! `hypoelastic` (`Elastic Hypoelastic Correspondence`: point and bond velocity gradients,
//! Flanagan–Taylor rotation per point and per bond) and `linear_elastic_correspondence` (the
//! DLR fork's anisotropic stiffness rotated by each point's angles), and `diffusion`
//! (`Diffusion`: the flux divergence q_i = Σ_j c·6/(πδ⁴|ξ|)(T_j − T_i)V_j of one
//! `ImplicitDiffusion` residual, on the same lattice's families, a temperature field linear in x).
//!
//! The bond-level models hold several tensors per bond: on the 40³ lattice (7.2 M bonds) they
//! need about 6 GB. `MODEL_LIBRARY_N` sets another lattice size (e.g. 24 on a small machine);
//! the size and the bond count are printed with the load (`/proc/loadavg`).
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use systems::schedule::{ModelEvaluation, VerletStep};

mod common;

/// `Elastic Bond Associated Correspondence` with the step bench's constants; `Actual Horizon`
/// as the block's horizon (the gradient weights then see the whole family).
const BOND_ASSOCIATED: &str = r#"      Material Model: "Elastic Bond Associated Correspondence"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9"#;

/// `Elastic Plastic Bond Associated Correspondence` with a yield stress the 0.1 % strain
/// passes (the return mapping runs).
const BOND_ASSOCIATED_PLASTIC: &str = r#"      Material Model: "Elastic Plastic Bond Associated Correspondence"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Yield Stress: 50.0e6"#;

/// `Elastic Hypoelastic Correspondence`; `Actual Horizon` is required by the model.
const HYPOELASTIC: &str = r#"      Material Model: "Elastic Hypoelastic Correspondence"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Actual Horizon: 3.015"#;

/// The fork's `Linear Elastic Correspondence` with its two isotropic constants (the stiffness
/// is still the general 6×6 one, rotated per point).
const LINEAR_ELASTIC_CORRESPONDENCE: &str = r#"      Material Model: "Linear Elastic Correspondence"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Hourglass Coefficient: 0.02"#;

fn lattice() -> usize {
    std::env::var("MODEL_LIBRARY_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40)
}

fn bench_model(c: &mut Criterion, name: &str, material: &str) {
    let n = lattice();
    let mut sim = common::cube(n, material);
    let bonds = sim
        .world()
        .resource::<components::bonds::BondFamily>()
        .n_bonds() as u64;
    println!(
        "{name}: {n}³ lattice, {bonds} directed bonds, load {}",
        common::load()
    );
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(bonds));
    group.sample_size(10);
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

/// One `Diffusion` residual (the flux divergence of every point) on the lattice's families.
fn bench_diffusion(c: &mut Criterion) {
    use components::bonds::BondFamily;
    use components::point::PointData;
    use systems::material::diffusion::{DiffusionParams, flux_divergence};
    use systems::material::{BlockMaterials, MaterialModel};
    let n = lattice();
    let mut sim = common::cube(n, common::ELASTIC);
    let world = sim.world_mut();
    world.insert_resource(BlockMaterials(vec![MaterialModel::Diffusion(
        DiffusionParams { coefficient: 50.0 },
    )]));
    let points = world.resource::<PointData>();
    let bonds = world.resource::<BondFamily>();
    let materials = world.resource::<BlockMaterials>();
    let temperature: Vec<f64> = points.reference.iter().map(|x| 300.0 + x.x).collect();
    let mut q = vec![0.0; points.len()];
    println!(
        "diffusion: {n}³ lattice, {} directed bonds, load {}",
        bonds.n_bonds(),
        common::load()
    );
    let mut group = c.benchmark_group("diffusion");
    group.throughput(Throughput::Elements(bonds.n_bonds() as u64));
    group.sample_size(10);
    group.bench_function("flux_divergence", |b| {
        b.iter(|| flux_divergence(points, bonds, materials, &temperature, &mut q))
    });
    group.finish();
}

fn families(c: &mut Criterion) {
    bench_model(c, "correspondence", common::ELASTIC_CORRESPONDENCE);
    bench_model(c, "bond_associated", BOND_ASSOCIATED);
    bench_model(c, "bond_associated_plastic", BOND_ASSOCIATED_PLASTIC);
    bench_model(c, "hypoelastic", HYPOELASTIC);
    bench_model(
        c,
        "linear_elastic_correspondence",
        LINEAR_ELASTIC_CORRESPONDENCE,
    );
    bench_diffusion(c);
}

criterion_group!(benches, families);
criterion_main!(benches);
