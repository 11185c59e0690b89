//! The stable time step estimate of Peridigm `src/core/Peridigm_CriticalTimeStep.cpp` (spec §6.3,
//! checked there against the Contact_Cubes and Contact_Perforation golds).
//!
//! For every point, with its block's density ρ and bulk modulus K, its horizon δ, and the bond-based
//! micromodulus c = 18K/(πδ⁴) whatever the material (Silling & Askari 2005, §6):
//! Δt_i = sqrt(2ρ / Σ_j c V_j / ζ_ij), and Δt_crit = min_i Δt_i (10⁵⁰ for a point without bonds).
use components::blocks::Blocks;
use components::bonds::BondFamily;
use components::point::PointData;

/// Δt_crit over all points, and the index of the point that sets it.
pub fn critical_time_step(points: &PointData, bonds: &BondFamily, blocks: &Blocks) -> (f64, usize) {
    let mut best = (1.0e50, 0);
    for i in 0..points.len() {
        let block = &blocks.0[points.block[i] as usize];
        // The point's own horizon: the block's constant, or its function at X_i (spec §6.3).
        let c = 18.0 * block.bulk_modulus / (std::f64::consts::PI * points.horizon[i].powi(4));
        let r = bonds.range(i);
        if r.is_empty() {
            continue;
        }
        let mut sum = 0.0;
        for b in r {
            sum += c * points.volume[bonds.neighbors[b] as usize] / bonds.length[b];
        }
        let dt = (2.0 * block.density / sum).sqrt();
        if dt < best.0 {
            best = (dt, i);
        }
    }
    best
}
