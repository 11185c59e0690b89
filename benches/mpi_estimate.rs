//! Estimated time per explicit step on 1 to 64 MPI ranks (issue 13), from what each rank
//! holds and sends under the decomposition a distributed run uses (`peridigm::parallel`:
//! recursive coordinate bisection weighted by bond count; one ghost layer without families on
//! the pair-force path, two layers in Peridigm's order), counted on the global model of an
//! LPS cube with Critical Stretch, and from one measured serial figure: the time per family
//! bond of a Verlet step on this machine.
//!
//! A rank's step is modelled as
//!
//! ```text
//! t(p) = max_r [ b_r · t_bond                    evaluation: the families the rank holds
//!              + x · m_r · α + 8 B · w · g_r / β ]   ghosts: x exchanges of m_r messages,
//!      + 5 · ⌈log₂ p⌉ · α                        g_r ghosts of w values; five collectives
//! ```
//!
//! with t_bond measured here (1 thread), α the message latency and β the bandwidth per rank
//! (`MPI_ALPHA_US`, default 2 µs, and `MPI_BETA_GBS`, default 5 GB/s: an InfiniBand-class
//! network shared by the cores of a node), x = 2 and w = 5 (positions, then θ and m) on the
//! pair-force path, x = 1 and w = 3 in Peridigm's order. The counts are exact; the time is a
//! model. Run: `cargo bench --bench mpi_estimate` (`MPI_ESTIMATE_N=100`: 10⁶ points).
use std::time::Instant;

use components::bonds::BondFamily;
use components::point::PointData;
use peridigm::parallel::decomposition::{bond_weights, recursive_bisection};
use peridigm::parallel::ghosts::{exchange_plan, local_points, neighbour_ghosts};
use systems::schedule::VerletStep;

mod common;

fn env(key: &str, default: f64) -> f64 {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let n = env("MPI_ESTIMATE_N", 100.0) as usize;
    let alpha = env("MPI_ALPHA_US", 2.0) * 1e-6;
    let beta = env("MPI_BETA_GBS", 5.0) * 1e9;
    println!(
        "# mpi_estimate: {n}^3 points, {} UTC, load {}",
        common::now(),
        common::load()
    );

    // One thread: t_bond is per core; built before the simulation touches the pool.
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .expect("the global thread pool is built once");
    let mut sim = common::cube_with_damage(n, common::ELASTIC);
    // The serial figure: a few steps after a warm-up one.
    sim.world_mut().run_schedule(VerletStep);
    let steps = 3;
    let start = Instant::now();
    for _ in 0..steps {
        sim.world_mut().run_schedule(VerletStep);
    }
    let step = start.elapsed().as_secs_f64() / steps as f64;
    let world = sim.world();
    let bonds = world.resource::<BondFamily>();
    let points = world.resource::<PointData>();
    let t_bond = step / bonds.n_bonds() as f64;
    println!(
        "# serial step {step:.3} s, {} points, {} bonds, {:.2} ns per bond ({}), \
         alpha {:.1} us, beta {:.1} GB/s",
        points.len(),
        bonds.n_bonds(),
        t_bond * 1e9,
        if sim.uses_pair_forces() {
            "pair-force path"
        } else {
            "Peridigm's order"
        },
        alpha * 1e6,
        beta * 1e-9
    );
    let weights = bond_weights(&bonds.offsets);
    // Peridigm's order holds two ghost layers and evaluates layer 1 again; the pair-force path
    // (this cube's path) holds one layer without families and exchanges θ and m as well.
    for (design, pair) in [
        ("pair-force path: one ghost layer", true),
        ("Peridigm's order: two ghost layers", false),
    ] {
        println!("\n{design}\n");
        println!(
            "| ranks | owned points (max) | family bonds (max) | evaluated again (layer 1) | ghosts received (max) | messages (max) | bytes sent per step (max) | est. step s | speed-up | efficiency |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|");
        for ranks in [1usize, 2, 4, 8, 16, 32, 64] {
            let owner = recursive_bisection(&points.reference, &weights, ranks);
            let all = if pair {
                neighbour_ghosts(bonds, &owner, ranks)
            } else {
                local_points(bonds, &owner, ranks)
            };
            // Values per ghost and exchanges per step: positions (3), and with LPS on the
            // pair-force path θ and m (2) in a second exchange.
            let (width, exchanges) = if pair { (5.0, 2.0) } else { (3.0, 1.0) };
            let (mut owned, mut family_bonds, mut received, mut messages, mut sent) =
                (0, 0, 0, 0, 0.0f64);
            let (mut redundant, mut worst) = (0.0f64, 0.0f64);
            for (r, local) in all.iter().enumerate() {
                let plan = exchange_plan(&all, &owner, r as u32);
                let (mut fb, mut own_b) = (0usize, 0usize);
                for (l, &g) in local.global.iter().enumerate() {
                    let b = bonds.range(g as usize).len();
                    if local.has_family(l) {
                        fb += b;
                    }
                    if local.layer[l] == 0 {
                        own_b += b;
                    }
                }
                let m = plan.sends.len().max(plan.receives.len());
                let bytes = 8.0 * width * plan.sent().max(plan.received()) as f64;
                let t = fb as f64 * t_bond + exchanges * m as f64 * alpha + bytes / beta;
                owned = owned.max(local.owned().len());
                family_bonds = family_bonds.max(fb);
                redundant = redundant.max((fb - own_b) as f64 / own_b as f64);
                received = received.max(plan.received());
                messages = messages.max(m);
                sent = sent.max(bytes);
                worst = worst.max(t);
            }
            let collectives = if ranks > 1 {
                5.0 * (ranks as f64).log2().ceil() * alpha
            } else {
                0.0
            };
            let t = worst + collectives;
            let speedup = step / t;
            println!(
                "| {ranks} | {owned} | {family_bonds} | {:.1} % | {received} | {messages} | {sent:.0} | {t:.4} | {speedup:.2} | {:.0} % |",
                100.0 * redundant,
                100.0 * speedup / ranks as f64
            );
        }
    }
}
