//! No heap allocation inside the time step (issue 11; like Peridynamics.jl's zero-allocation
//! check). A counting global allocator, in this test binary only, counts every `alloc` and
//! `realloc` made by any thread while a flag is set; the flag is set by the run's progress
//! callback after the warm-up steps, so the count covers whole production steps of
//! `Simulation::run` (Verlet step schedule, damage, materials, assembly, BCs, status checks) on
//! every rayon worker, and nothing of the setup.
//!
//! Each deck breaks bonds during the counted steps (asserted), so the damage paths run on a
//! changing bond state, and has a prescribed displacement, an initial velocity and a body force
//! written as functions of position and time.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is a side
// effect that does not touch the memory handed out.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: the caller's contract for `alloc` is passed on as is.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` through the methods above.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: as for `alloc`; `ptr` came from `System`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Steps run before counting starts (thread-pool start-up, first-use growth of buffers).
const WARM_UP: u64 = 5;

/// A 16 × 8 × 8 block, horizon 3.015 cells, thrown apart at ±20 m/s so a tensile wave breaks
/// bonds (Critical Stretch 1e-3), with `material` as the block's material entry.
fn deck(material: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 16.0
      Y Length: 8.0
      Z Length: 8.0
      Number Points X: 16
      Number Points Y: 8
      Number Points Z: 8
  Materials:
    Steel:
{material}
  Damage Models:
    Brittle:
      Damage Model: "Critical Stretch"
      Critical Stretch: 1.0e-3
  Blocks:
    Block:
      Block Names: "block_1"
      Material: "Steel"
      Damage Model: "Brittle"
      Horizon: 3.015
  Boundary Conditions:
    Min X Node Set: "1 17 33 49 65 81 97 113"
    Pull Min X:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "-0.1*t"
    Throw Apart:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "20.0*((x>8.0)-(x<8.0))"
    Push Y:
      Type: "Body Force"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "1.0e5*cos(3.141592653589793*z/8.0)*(1.0+100.0*t)"
  Solver:
    Initial Time: 0.0
    Final Time: FINAL_TIME
    Verlet:
      Fixed dt: 1.0e-4
"#
    )
}

/// Runs `material`'s deck to `final_time`, in Peridigm's force order if `peridigm_order` (else
/// on the pair-force path, which these decks take by default), and returns (allocations during
/// the steps after the warm-up, steps counted, bonds broken at the end).
fn run(material: &str, final_time: &str, peridigm_order: bool) -> (usize, u64, usize) {
    let text = deck(material).replace("FINAL_TIME", final_time);
    let deck = peridigm::deck::parse_yaml(&text, std::path::Path::new("zero_allocation.yaml"))
        .expect("the deck parses");
    let dir = tempfile::tempdir().expect("temporary directory");
    let mut sim =
        peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).expect("the deck builds");
    if peridigm_order {
        sim.use_peridigm_order();
    }
    assert_eq!(sim.uses_pair_forces(), !peridigm_order);
    let steps = sim.plan().steps;
    ALLOCATIONS.store(0, Ordering::SeqCst);
    let mut counted = 0;
    // The callback runs after each step: counting is on from the end of the warm-up to the end
    // of the last step, and off before the run builds its summary.
    let result = sim.run(&mut |p| {
        if p.step > WARM_UP {
            counted += 1;
        }
        COUNTING.store(p.step >= WARM_UP && p.step < steps, Ordering::SeqCst);
    });
    COUNTING.store(false, Ordering::SeqCst);
    result.expect("the run succeeds");
    let broken = sim
        .world()
        .resource::<components::bonds::BondDamage>()
        .np1_values()
        .iter()
        .filter(|&&d| d > 0.0)
        .count();
    (ALLOCATIONS.load(Ordering::SeqCst), counted, broken)
}

/// The counter is global, so the tests take turns.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn check(name: &str, material: &str) {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // As `peridigm` does (src/main.rs): the thread that runs the time loop is a worker of the
    // pool, so the kernels' joins push onto its own deque. From outside a pool every parallel
    // call is injected into the pool's shared queue, which allocates a block per 63 jobs.
    // (A local pool that uses the current thread is leaked by rayon; two small leaks here.)
    let _pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .use_current_thread()
        .build()
        .expect("a thread pool");
    for peridigm_order in [false, true] {
        let name = format!("{name}, Peridigm's order {peridigm_order}");
        let (_, _, broken_in_warm_up) = run(material, "5.5e-4", peridigm_order);
        let (allocations, steps, broken) = run(material, "4.05e-3", peridigm_order);
        assert_eq!(steps, 40 - WARM_UP, "{name}: counted steps");
        assert!(
            broken > broken_in_warm_up,
            "{name}: the counted steps must break bonds ({broken_in_warm_up} broken after the \
             warm-up, {broken} at the end)"
        );
        assert_eq!(
            allocations, 0,
            "{name}: {allocations} heap allocations in {steps} Verlet steps after the warm-up"
        );
    }
}

/// `Elastic` (LPS) with Critical Stretch: no allocation per step.
#[test]
fn lps_with_damage_allocates_nothing_per_step() {
    check(
        "Elastic",
        r#"      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9"#,
    );
}

/// `Elastic Bond Based` (PMB) with Critical Stretch: no allocation per step.
#[test]
fn pmb_with_damage_allocates_nothing_per_step() {
    check(
        "Elastic Bond Based",
        r#"      Material Model: "Elastic Bond Based"
      Density: 7800.0
      Bulk Modulus: 130.0e9"#,
    );
}
