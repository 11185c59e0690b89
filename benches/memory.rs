//! Memory per bond (issue 11 target: at most 24 bytes per bond for an `Elastic` run with
//! damage). A counting allocator tracks the bytes live on the heap; the figure is the growth
//! from before `Simulation::prepare` to after 5 Verlet steps of a 40³ LPS cube with Critical
//! Stretch (then the same for `Elastic Bond Based`), divided by the bonds, so it holds every per-point and per-bond array of the run
//! (and nothing freed after the setup, such as the neighbour-search scratch). The peak during
//! setup is printed too. Run: `cargo bench --bench memory`.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

use systems::schedule::VerletStep;

mod common;

struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);
static PEAK: AtomicIsize = AtomicIsize::new(0);

fn grow(by: isize) {
    let now = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counters are side
// effects that do not touch the memory handed out.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grow(layout.size() as isize);
        // SAFETY: the caller's contract for `alloc` is passed on as is.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        grow(layout.size() as isize);
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: `ptr` came from `System` through the methods above.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        grow(new_size as isize - layout.size() as isize);
        // SAFETY: as for `alloc`; `ptr` came from `System`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    for (material, deck) in [
        ("Elastic", common::ELASTIC),
        ("Elastic Bond Based", common::BOND_BASED),
    ] {
        measure(material, deck);
    }
}

/// The bytes per bond of a 40³ cube of `material` with Critical Stretch after 5 steps.
fn measure(material: &str, deck: &str) {
    let before = LIVE.load(Ordering::SeqCst);
    PEAK.store(before, Ordering::SeqCst);
    let mut sim = common::cube_with_damage(40, deck);
    sim.world_mut()
        .resource_mut::<components::time::SimTime>()
        .dt = 1.0e-5;
    for _ in 0..5 {
        sim.world_mut().run_schedule(VerletStep);
    }
    let live = LIVE.load(Ordering::SeqCst) - before;
    let peak = PEAK.load(Ordering::SeqCst) - before;
    let world = sim.world();
    let bonds = world.resource::<components::bonds::BondFamily>().n_bonds();
    let points = world.resource::<components::point::PointData>().len();
    println!(
        "memory: {material} + Critical Stretch, {points} points, {bonds} bonds: {live} bytes \
         live after 5 steps = {:.1} bytes/bond ({:.1} bytes/point); setup peak {:.1} bytes/bond",
        live as f64 / bonds as f64,
        live as f64 / points as f64,
        peak as f64 / bonds as f64
    );
    let f = world.resource::<components::bonds::BondFamily>();
    let per_bond = |len: usize, size: usize| (len * size) as f64 / bonds as f64;
    println!(
        "  BondFamily: neighbors {:.1}, length {:.1}, reverse {:.1}, incoming {:.1}; \
         BondDamage {:.1}; BondForces {:.1}; BondInfluence {:.1} bytes/bond",
        per_bond(f.neighbors.capacity(), 4),
        per_bond(f.length.capacity(), 8),
        per_bond(f.reverse.capacity(), 4),
        per_bond(f.incoming_bonds.capacity(), 4),
        per_bond(
            world
                .resource::<components::bonds::BondDamage>()
                .heap_bytes(),
            1
        ),
        per_bond(
            world
                .resource::<components::bonds::BondForces>()
                .t
                .capacity(),
            8
        ),
        per_bond(
            world
                .resource::<systems::influence::BondInfluence>()
                .0
                .capacity(),
            8
        ),
    );
}
