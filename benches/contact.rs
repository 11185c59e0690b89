//! Contact search and force for 10⁵ points (a 47³ lattice of unit spacing, families of the six
//! nearest points, General Contact with contact radius 1.5 and search radius 2.2, so the
//! diagonal neighbours at √2 are in contact), and one Verlet step with contact on and off.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use peridigm::run::Simulation;
use systems::schedule::VerletStep;

fn lattice_deck(n: usize, contact: bool) -> Simulation {
    let contact = if contact {
        "  Contact:\n    Search Radius: 2.2\n    Search Frequency: 1\n    Models:\n      Spring:\n        Contact Model: \"Short Range Force\"\n        Contact Radius: 1.5\n        Spring Constant: 1.0e3\n        Friction Coefficient: 0.2\n    Interactions:\n      General Contact:\n        Contact Model: \"Spring\"\n"
    } else {
        ""
    };
    let deck = format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {n}.0
      Y Length: {n}.0
      Z Length: {n}.0
      Number Points X: {n}
      Number Points Y: {n}
      Number Points Z: {n}
  Materials:
    M:
      Material Model: "Elastic Bond Based"
      Density: 1.0
      Bulk Modulus: 1.0e3
  Blocks:
    All:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.01
  Boundary Conditions:
    Shake:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "0.01*sin(y)"
{contact}  Solver:
    Final Time: 1.0
    Verlet:
      Fixed dt: 1.0e-3
"#
    );
    let deck = peridigm::deck::parse_yaml(&deck, std::path::Path::new("contact.yaml")).unwrap();
    let mut sim =
        Simulation::prepare(&deck, std::path::Path::new("."), std::path::Path::new(".")).unwrap();
    sim.world_mut()
        .resource_mut::<components::time::SimTime>()
        .dt = 1.0e-3;
    sim
}

/// The whole pair list of a search at the world's current positions (Peridigm's search).
fn whole_list(w: &bevy_ecs::world::World) -> systems::contact::ContactPairs {
    let kin = w.resource::<components::point::Kinematics>();
    let p = w.resource::<components::point::PointData>();
    let bonds = w.resource::<components::bonds::BondFamily>();
    let s = w.resource::<systems::contact::ContactSettings>();
    systems::contact::search::search(s, &kin.current, &p.block, bonds)
}

fn contact(c: &mut Criterion) {
    let n = 47;
    let points = (n * n * n) as u64;
    let mut group = c.benchmark_group("contact");
    group.throughput(Throughput::Elements(points));
    group.sample_size(10);
    let mut on = lattice_deck(n, true);
    let whole = whole_list(on.world());
    eprintln!(
        "contact: {points} points, {} pairs in the search's list",
        whole.neighbors.len()
    );
    // Peridigm's search: the whole list (what a distributed rank builds).
    group.bench_function("search_1e5", |b| b.iter(|| whole_list(on.world())));
    // A serial run's take of the pairs that can touch, from the search's record.
    group.bench_function("near_pairs_1e5", |b| {
        let w = on.world();
        let kin = w.resource::<components::point::Kinematics>();
        let p = w.resource::<components::point::PointData>();
        let bonds = w.resource::<components::bonds::BondFamily>();
        let s = w.resource::<systems::contact::ContactSettings>();
        let last = w.resource::<systems::contact::search::LastSearch>();
        b.iter(|| {
            let mut active = systems::contact::active::ActivePairs::default();
            active
                .refresh_from_search(s, last, &kin.current, &p.block, bonds, true)
                .neighbors
                .len()
        })
    });
    // The force over the whole list (Peridigm's loop).
    group.bench_function("force_1e5", |b| {
        b.iter(|| {
            on.world_mut().resource_scope(
                |w, mut kin: bevy_ecs::world::Mut<components::point::Kinematics>| {
                    let kin = &mut *kin;
                    systems::contact::short_range_force::contact_force_density(
                        w.resource::<systems::contact::ContactSettings>(),
                        &whole,
                        0.0,
                        &w.resource::<components::point::PointData>().horizon,
                        &w.resource::<components::point::PointData>().volume,
                        &kin.current,
                        &kin.velocity,
                        &mut kin.contact_force_density,
                    );
                },
            )
        })
    });
    group.bench_function("verlet_step_with_contact", |b| {
        b.iter(|| on.world_mut().run_schedule(VerletStep))
    });
    let mut off = lattice_deck(n, false);
    group.bench_function("verlet_step_without_contact", |b| {
        b.iter(|| off.world_mut().run_schedule(VerletStep))
    });
    group.finish();
}

criterion_group!(benches, contact);
criterion_main!(benches);
