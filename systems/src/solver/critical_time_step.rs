//! The stable time step estimate of Peridigm `src/core/Peridigm_CriticalTimeStep.cpp` (spec §6.3,
//! checked there against the Contact_Cubes and Contact_Perforation golds).
//!
//! For every point, with its block's density ρ and bulk modulus K, its horizon δ, and the bond-based
//! micromodulus c = 18K/(πδ⁴) whatever the material (Silling & Askari 2005, §6):
//! Δt_i = sqrt(2ρ / Σ_j c V_j / ζ_ij), and Δt_crit = min_i Δt_i (10⁵⁰ for a point without bonds).
use components::blocks::Blocks;
use components::bonds::BondFamily;
use components::point::PointData;

use crate::material::elastic_bond_based::ElasticBondBasedParams;
use crate::material::{BlockMaterials, MaterialModel};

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

/// The stable step of the planar (`Plane Stress` / `Plane Strain`) `Elastic Bond Based` blocks
/// with the micromodulus their force actually uses, c = 12K/(πhδ³) (spec §3.2), and the index of
/// the point that sets it; `None` when no block is such a model (or no such point has bonds).
///
/// Peridigm's estimate ([`critical_time_step`]) takes 18K/(πδ⁴) for every model, which over a
/// layer of thickness h (point volumes A h) is sqrt(2δ/(3h)) times this bound: the thinner the
/// layer the larger its step, and it is above this bound whenever h < 2δ/3 (1.63 times it for
/// δ = 4h). Same sum as Peridigm's, with the same neighbour volumes and reference lengths.
pub fn planar_time_step(
    points: &PointData,
    bonds: &BondFamily,
    blocks: &Blocks,
    materials: &BlockMaterials,
) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for i in 0..points.len() {
        let b = points.block[i] as usize;
        let Some(MaterialModel::ElasticBondBased(ElasticBondBasedParams {
            bulk_modulus,
            thickness: Some(h),
        })) = materials.0.get(b)
        else {
            continue;
        };
        let r = bonds.range(i);
        if r.is_empty() {
            continue;
        }
        let c = 12.0 * bulk_modulus / (std::f64::consts::PI * h * points.horizon[i].powi(3));
        let mut sum = 0.0;
        for b in r {
            sum += c * points.volume[bonds.neighbors[b] as usize] / bonds.length[b];
        }
        let dt = (2.0 * blocks.0[points.block[i] as usize].density / sum).sqrt();
        if best.is_none_or(|(d, _)| dt < d) {
            best = Some((dt, i));
        }
    }
    best
}

/// Power iterations at most: the Rayleigh quotient is within a few per cent of λ_max by then on
/// the lattices tested (see the tests), and it only rises with more.
const SPECTRAL_ITERATIONS: usize = 200;
/// Nonzero 3×3 blocks of the tangent above which [`spectral_time_step`] is not computed.
const MAX_SPECTRAL_BLOCKS: usize = 20_000_000;

/// The stable step of central differences on the model's own linearised stiffness: 2/√λ_max
/// of M⁻¹K, with K = −∂f/∂u (the analytic tangent) at the world's state and M the lumped mass ρ_i V_i,
/// λ_max from the power iteration's Rayleigh quotient (a lower bound of λ_max that rises to it,
/// so the step it gives is never below the true one). `None` when some material has no analytic
/// tangent ([`super::tangent::analytic_available`]) or the model has no bonds.
///
/// Peridigm's estimate ([`critical_time_step`]) takes the bond-based micromodulus whatever the
/// model; for an `Elastic` (LPS) layer of one row of points it grows as the layer thins (the
/// point volumes shrink with the thickness, the LPS stiffness K V_j / m_i does not), so it can
/// exceed this bound, which is the one a step must stay under.
pub fn spectral_time_step(world: &mut bevy_ecs::world::World) -> Option<f64> {
    use super::tangent::{analytic_available, assemble_analytic, pattern_of};
    if !analytic_available(world) {
        return None;
    }
    let n = world.resource::<PointData>().len();
    {
        let mut lps = world.resource_mut::<crate::material::elastic::LpsState>();
        if lps.dilatation.len() < n {
            lps.dilatation.resize(n, 0.0);
        }
    }
    if world.resource::<BondFamily>().n_bonds() == 0 {
        return None;
    }
    let pattern = std::sync::Arc::new(pattern_of(world));
    // A start-up check must not cost more than a few steps of a large run.
    if pattern.cols.len() > MAX_SPECTRAL_BLOCKS {
        return None;
    }
    let k = assemble_analytic(world, &pattern);
    let points = world.resource::<PointData>();
    let blocks = world.resource::<Blocks>();
    let mass: Vec<f64> = (0..3 * n)
        .map(|d| blocks.0[points.block[d / 3] as usize].density * points.volume[d / 3])
        .collect();
    // A fixed start vector (no RNG: the warning must not depend on the run), rich in every mode.
    let mut x: Vec<f64> = (0..3 * n)
        .map(|d| ((d as f64 + 1.0) * 0.618_033_988_749_895).fract() - 0.5)
        .collect();
    let mut kx = vec![0.0; 3 * n];
    let mut lambda = 0.0_f64;
    for _ in 0..SPECTRAL_ITERATIONS {
        k.mul_vec(&x, &mut kx);
        let (xkx, xmx) = (0..3 * n).fold((0.0, 0.0), |(a, b), d| {
            (a + x[d] * kx[d], b + x[d] * mass[d] * x[d])
        });
        // The tangent is ∂f/∂u, the stiffness its negative.
        let next = -xkx / xmx;
        let converged = (next - lambda).abs() <= 1e-7 * next.abs();
        lambda = next;
        if converged || !lambda.is_finite() {
            break;
        }
        for d in 0..3 * n {
            x[d] = -kx[d] / mass[d];
        }
        let norm = super::sparse::norm2(&x);
        if norm == 0.0 || !norm.is_finite() {
            break;
        }
        x.iter_mut().for_each(|v| *v /= norm);
    }
    (lambda.is_finite() && lambda > 0.0).then(|| 2.0 / lambda.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use components::DVec3;
    use components::blocks::Block;

    /// A one-layer square lattice of `n` x `n` points, spacing `s`, layer thickness `t`.
    fn layer(n: usize, s: f64, t: f64, delta: f64) -> (PointData, BondFamily) {
        let mut x = Vec::new();
        for j in 0..n {
            for i in 0..n {
                x.push(DVec3::new(i as f64 * s, j as f64 * s, 0.0));
            }
        }
        let mut offsets = vec![0usize];
        let (mut neighbors, mut length) = (Vec::new(), Vec::new());
        for a in 0..x.len() {
            for b in 0..x.len() {
                let d = (x[a] - x[b]).length();
                if a != b && d <= delta {
                    neighbors.push(b as u32);
                    length.push(d);
                }
            }
            offsets.push(neighbors.len());
        }
        let len = x.len();
        let points = PointData {
            reference: x,
            volume: vec![s * s * t; len],
            block: vec![0; len],
            global_id: (0..len as u64).collect(),
            horizon: vec![delta; len],
            density: vec![7800.0; len],
        };
        let bonds = BondFamily {
            offsets,
            neighbors,
            length,
            ..Default::default()
        };
        (points, bonds)
    }

    fn block() -> Blocks {
        Blocks(vec![Block {
            name: "block_1".into(),
            id: 1,
            density: 7800.0,
            bulk_modulus: 1.5e11,
            material_name: "m".into(),
            damage_name: None,
            points: Vec::new(),
        }])
    }

    fn planar_pmb(h: f64) -> BlockMaterials {
        BlockMaterials(vec![MaterialModel::ElasticBondBased(
            ElasticBondBasedParams {
                bulk_modulus: 1.5e11,
                thickness: Some(h),
            },
        )])
    }

    #[test]
    fn peridigm_estimate_over_the_planar_bound_is_sqrt_of_two_delta_over_three_h() {
        // δ = 4 mm on a 1 mm grid, one layer 1 mm thick with Height 1 mm: the ratio is
        // sqrt(2·4/3) = 1.633 for every point, so for the minimum too.
        let (points, bonds) = layer(9, 1e-3, 1e-3, 4e-3);
        let (peridigm, _) = critical_time_step(&points, &bonds, &block());
        let (planar, _) = planar_time_step(&points, &bonds, &block(), &planar_pmb(1e-3)).unwrap();
        let ratio = peridigm / planar;
        assert!((ratio - (8.0f64 / 3.0).sqrt()).abs() < 1e-12, "{ratio}");
        // A ten times thinner layer (Height with it): Peridigm's step grows by sqrt(10), the
        // planar bound does not change.
        let (points, bonds) = layer(9, 1e-3, 1e-4, 4e-3);
        let (thin, _) = critical_time_step(&points, &bonds, &block());
        let (planar_thin, _) =
            planar_time_step(&points, &bonds, &block(), &planar_pmb(1e-4)).unwrap();
        assert!((thin / peridigm - 10f64.sqrt()).abs() < 1e-12);
        assert!((planar_thin / planar - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_three_dimensional_model_has_no_planar_bound() {
        let (points, bonds) = layer(3, 1.0, 1.0, 1.5);
        let materials = BlockMaterials(vec![MaterialModel::ElasticBondBased(
            ElasticBondBasedParams {
                bulk_modulus: 1.0,
                thickness: None,
            },
        )]);
        assert_eq!(
            planar_time_step(&points, &bonds, &block(), &materials),
            None
        );
    }
}
