//! `Diffusion`: the peridynamic heat-conduction model (Peridigm
//! `src/materials/Peridigm_DiffusionMaterial.cpp`, `computeFluxDivergence`).
//!
//! The flux divergence of point i is
//!
//! ```text
//! q_i = Σ_{j∈H_i} c · 6/(π δ⁴ |ξ_ij|) · (T_j − T_i) · V_j
//! ```
//!
//! with c the deck's `Coefficient`, δ the block's horizon and |ξ_ij| the reference bond length.
//! The kernel 6/(π δ⁴ |ξ|) makes the sum converge to c ∇²T in three dimensions for a smooth
//! T (∫_{|ξ|<δ} ξ_x² / |ξ| dV = π δ⁴/3, so ½ ∫ k ξ_x² dV = 1). Upstream only point i's entry
//! is written (no reaction on j), so each point's sum is one loop over its own family, taken
//! here in the family's order on one thread per point: the result does not depend on the
//! thread count.
//!
//! The model has no mechanics: its `computeForce` writes nothing, so it runs only with the
//! `ImplicitDiffusion` solver (`crate::solver::implicit_diffusion`), which is Peridigm's only
//! solver that reads the flux divergence.
use bevy_ecs::prelude::Resource;
use components::bonds::BondFamily;
use components::point::PointData;

use super::{BlockMaterials, MaterialModel};

/// The output name of the flux divergence (Peridigm's `Flux_Divergence` field).
pub const FLUX_DIVERGENCE: &str = "Flux_Divergence";

/// Parameters of `Diffusion`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffusionParams {
    /// `Coefficient` c (the conductivity over the heat capacity per volume, as upstream).
    pub coefficient: f64,
}

/// q_i of every point (Peridigm's `Flux_Divergence`, per unit volume); 0 on points whose block
/// is not a `Diffusion` block (upstream the mechanical models' `computeFluxDivergence` is a
/// no-op).
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct FluxDivergence(pub Vec<f64>);

/// c of the point's block, or `None` when the block is not a `Diffusion` block.
fn coefficient(materials: &BlockMaterials, points: &PointData, i: usize) -> Option<f64> {
    match materials.0.get(points.block[i] as usize) {
        Some(MaterialModel::Diffusion(p)) => Some(p.coefficient),
        _ => None,
    }
}

/// The bond conductance c · 6/(π δ⁴ |ξ|) of bond `b` of point i with horizon δ
/// (`Peridigm_DiffusionMaterial.cpp`: `kernel = 6/(π δ⁴ |ξ|)`, times the coefficient).
fn conductance(c: f64, horizon: f64, length: f64) -> f64 {
    let d2 = horizon * horizon;
    c * (6.0 / (std::f64::consts::PI * d2 * d2 * length))
}

/// Fills `out` with q_i for the temperatures `t` (see the module docs).
pub fn flux_divergence(
    points: &PointData,
    bonds: &BondFamily,
    materials: &BlockMaterials,
    t: &[f64],
    out: &mut [f64],
) {
    crate::par::fill_per_point(out, |i| {
        let Some(c) = coefficient(materials, points, i) else {
            return 0.0;
        };
        let horizon = points.horizon[i];
        let ti = t[i];
        let mut q = 0.0;
        for b in bonds.range(i) {
            let j = bonds.neighbors[b] as usize;
            // Upstream's order of operations: ((c · kernel) · ΔT) · V_j.
            q += conductance(c, horizon, bonds.length[b]) * (t[j] - ti) * points.volume[j];
        }
        q
    });
}

/// The nonzero entries ∂q_i/∂T_p V_i of row i of the Jacobian of the volume-weighted residual
/// R_i = q_i V_i, as (column, value) pairs: the diagonal first, then one entry per bond in the
/// family's order (a neighbour that appears twice gives two entries, which the caller adds).
/// Peridigm's finite-difference Jacobian (`Material::computeJacobian`, spec §6.9) of this
/// linear residual is the same matrix up to rounding.
pub fn jacobian_row(
    points: &PointData,
    bonds: &BondFamily,
    materials: &BlockMaterials,
    i: usize,
    row: &mut Vec<(usize, f64)>,
) {
    row.clear();
    row.push((i, 0.0));
    let Some(c) = coefficient(materials, points, i) else {
        return;
    };
    let horizon = points.horizon[i];
    let vi = points.volume[i];
    let mut diagonal = 0.0;
    for b in bonds.range(i) {
        let j = bonds.neighbors[b] as usize;
        let k = conductance(c, horizon, bonds.length[b]) * points.volume[j] * vi;
        diagonal -= k;
        row.push((j, k));
    }
    row[0].1 = diagonal;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conductance_is_six_over_pi_delta_to_the_fourth_over_length() {
        let k = conductance(2.0, 0.5, 0.25);
        let expected = 2.0 * 6.0 / (std::f64::consts::PI * 0.0625 * 0.25);
        assert!(
            (k - expected).abs() <= 1e-14 * expected,
            "{k} vs {expected}"
        );
    }
}
