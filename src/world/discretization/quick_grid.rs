//! PdQuickGrid: tensor-product points with Peridigm's exact placement, ids and neighbourhoods
//! (Peridigm `src/io/mesh_input/quick_grid/QuickGrid.cxx`, `QuickGrid.h`; spec §1.1).
//!
//! Points are cell centres; global id = i + j nx + k nx ny (i fastest). The neighbourhood of a
//! cell is the box of cells with |i'−i| ≤ n_x, |j'−j| ≤ n_y, |k'−k| ≤ n_z, where
//! n_d = ⌊δ/Δ_d⌋, plus one if the fractional part is ≥ ½, capped at the number of cells.
//! `NeighborhoodType: Spherical` keeps only |ξ|² − δ² < 0 (strict); without it **the whole
//! box is kept** (spec Appendix A.1), which is why BondBreakingInitialVelocity has one bond per
//! point at distance 1.0 > δ = 0.51.
use rayon::prelude::*;

use super::{Discretized, HorizonOf, MeshBlock, Points};
use crate::deck::{DeckError, ParamList};
use crate::world::resources::MemoryEstimate;

/// Keys of `TensorProduct3DMeshGenerator` (`Type` appears in decks and is ignored by Peridigm).
const GRID_KEYS: &[&str] = &[
    "Type",
    "X Origin",
    "Y Origin",
    "Z Origin",
    "X Length",
    "Y Length",
    "Z Length",
    "Number Points X",
    "Number Points Y",
    "Number Points Z",
];

/// Keys of `TensorProductCylinderMeshGenerator`.
const CYLINDER_KEYS: &[&str] = &[
    "Type",
    "Inner Radius",
    "Outer Radius",
    "Cylinder Length",
    "Number Points Radius",
    "Ring Center x",
    "Ring Center y",
    "Z Origin",
];

/// Largest grid we build (beyond it the run would not fit in memory anyway).
const MAX_POINTS: u64 = 2_000_000_000;

/// n_d = ⌊δ/Δ⌋ (+1 if the fractional part ≥ ½), capped at `cells` (`Spec1D::getCellNeighborhoodSize`).
pub fn half_width(horizon: f64, cell: f64, cells: usize) -> usize {
    let q = horizon / cell;
    let mut n = q.floor();
    if q - n >= 0.5 {
        n += 1.0;
    }
    (n.max(0.0) as usize).min(cells)
}

pub(super) fn discretize(
    list: &ParamList,
    horizon_of: HorizonOf,
) -> Result<Discretized, DeckError> {
    let spherical = match list.str("NeighborhoodType")? {
        Some(s) => s.eq_ignore_ascii_case("Spherical"),
        None => false,
    };
    let horizon = horizon_of("block_1")?;
    let grid = list.sublist("TensorProduct3DMeshGenerator")?;
    let cylinder = list.sublist("TensorProductCylinderMeshGenerator")?;
    let (points, neighbors) = match (grid, cylinder) {
        (Some(g), None) => tensor_product(g, horizon, spherical)?,
        (None, Some(c)) => cylinder_grid(c, horizon, spherical)?,
        _ => {
            return Err(DeckError::invalid(
                &list.span,
                "TensorProduct3DMeshGenerator",
                "PdQuickGrid needs exactly one generator sublist: TensorProduct3DMeshGenerator or TensorProductCylinderMeshGenerator",
            ));
        }
    };
    Ok(Discretized {
        warnings: Vec::new(),
        points,
        neighbors: Some(neighbors),
        blocks: vec![MeshBlock::numbered(1)],
        node_sets: Vec::new(),
        element_hexes: None,
        interface_mesh: None,
    })
}

/// A required double that must be finite.
pub(crate) fn finite(list: &ParamList, key: &str) -> Result<f64, DeckError> {
    let v = list.req_f64(key)?;
    if !v.is_finite() {
        return Err(DeckError::invalid(
            list.span_of(key),
            key,
            format!("must be finite, found {v}"),
        ));
    }
    Ok(v)
}

fn count(list: &ParamList, key: &str) -> Result<usize, DeckError> {
    let n = list.req_i64(key)?;
    if n < 1 {
        return Err(DeckError::invalid(
            list.span_of(key),
            key,
            format!("must be at least 1, found {n}"),
        ));
    }
    Ok(n as usize)
}

/// Counts as floats: a deck may ask for more cells than any integer holds.
fn check_size(list: &ParamList, key: &str, n: f64) -> Result<(), DeckError> {
    if n.is_nan() || n > MAX_POINTS as f64 {
        return Err(DeckError::invalid(
            &list.span,
            key,
            format!("the grid would have {n:e} points; at most {MAX_POINTS} are supported"),
        ));
    }
    Ok(())
}

/// One axis: n cells on [x0, x0 + L], Δ = L/n, centres x0 + (k + ½)Δ.
fn axis(x0: f64, length: f64, n: usize) -> (f64, Vec<f64>) {
    let d = length / n as f64;
    (d, (0..n).map(|k| x0 + (k as f64 + 0.5) * d).collect())
}

fn tensor_product(
    g: &ParamList,
    horizon: f64,
    spherical: bool,
) -> Result<(Points, Vec<Vec<u32>>), DeckError> {
    g.check_keys(GRID_KEYS)?;
    let origin = [
        finite(g, "X Origin")?,
        finite(g, "Y Origin")?,
        finite(g, "Z Origin")?,
    ];
    let length = [
        g.req_positive_f64("X Length")?,
        g.req_positive_f64("Y Length")?,
        g.req_positive_f64("Z Length")?,
    ];
    let n = [
        count(g, "Number Points X")?,
        count(g, "Number Points Y")?,
        count(g, "Number Points Z")?,
    ];
    let cells: [f64; 3] = std::array::from_fn(|d| length[d] / n[d] as f64);
    let box_cells: f64 = (0..3)
        .map(|d| (2 * half_width(horizon, cells[d], n[d]) + 1).min(n[d]) as f64)
        .product();
    MemoryEstimate::quick_grid(
        n.iter().map(|&k| k as f64).product(),
        box_cells,
        horizon,
        cells.iter().product(),
        spherical,
    )
    .check(&g.span, "Number Points X")?;
    check_size(g, "Number Points X", n.iter().map(|&k| k as f64).product())?;
    let axes: Vec<(f64, Vec<f64>)> = (0..3).map(|d| axis(origin[d], length[d], n[d])).collect();
    let volume = axes[0].0 * axes[1].0 * axes[2].0;
    let total = n[0] * n[1] * n[2];
    let mut points = Points::default();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                points
                    .reference
                    .push([axes[0].1[i], axes[1].1[j], axes[2].1[k]]);
            }
        }
    }
    points.volume = vec![volume; total];
    points.block = vec![0; total];
    points.global_id = (0..total as u64).collect();
    let hw: Vec<usize> = (0..3)
        .map(|d| half_width(horizon, axes[d].0, n[d]))
        .collect();
    let x = &points.reference;
    let neighbors = (0..total)
        .into_par_iter()
        // One scratch list per worker and one exact-size copy per point: no regrowth of
        // every family while it is filled, and no spare capacity kept (issue 24).
        .map_init(Vec::new, |list: &mut Vec<u32>, me| {
            let (i, j, k) = (me % n[0], (me / n[0]) % n[1], me / (n[0] * n[1]));
            let range = |c: usize, d: usize| c.saturating_sub(hw[d])..(c + hw[d] + 1).min(n[d]);
            list.clear();
            for kk in range(k, 2) {
                for jj in range(j, 1) {
                    for ii in range(i, 0) {
                        let other = ii + jj * n[0] + kk * n[0] * n[1];
                        if other != me && (!spherical || inside(x[me], x[other], horizon)) {
                            list.push(other as u32);
                        }
                    }
                }
            }
            list.to_vec()
        })
        .collect();
    Ok((points, neighbors))
}

/// The `Spherical` norm test |ξ|² − δ² < 0 (`SphericalNormFunction`).
fn inside(a: [f64; 3], b: [f64; 3], horizon: f64) -> bool {
    let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    dx * dx + dy * dy + dz * dz - horizon * horizon < 0.0
}

/// `TensorProductCylinderMeshGenerator` (spec §1.1, `SpecRing2D`). Global ids run radius
/// fastest, then angle, then axis (Peridigm's own ordering is unverified in the spec).
fn cylinder_grid(
    c: &ParamList,
    horizon: f64,
    spherical: bool,
) -> Result<(Points, Vec<Vec<u32>>), DeckError> {
    c.check_keys(CYLINDER_KEYS)?;
    let r_in = c.req_f64("Inner Radius")?;
    let r_out = c.req_positive_f64("Outer Radius")?;
    if !(r_in.is_finite() && r_in >= 0.0 && r_in < r_out) {
        return Err(DeckError::invalid(
            c.span_of("Inner Radius"),
            "Inner Radius",
            format!("must lie in [0, Outer Radius = {r_out}), found {r_in}"),
        ));
    }
    let length = c.req_positive_f64("Cylinder Length")?;
    let n_r = count(c, "Number Points Radius")?;
    let center = [finite(c, "Ring Center x")?, finite(c, "Ring Center y")?];
    let z0 = finite(c, "Z Origin")?;
    let dr = (r_out - r_in) / n_r as f64;
    let r_mean = 0.5 * (r_in + r_out);
    // Counts as floats first: a deck may ask for more cells than any integer holds.
    let n_theta_f = (2.0 * std::f64::consts::PI / (dr / r_mean)).floor() + 1.0;
    let n_z_f = (length / dr).floor() + 1.0;
    let cells = n_r as f64 * n_theta_f * n_z_f;
    let box_cells = (2.0 * (horizon / dr).round() + 1.0).min(n_r as f64)
        * (2.0 * (horizon / (r_mean * 2.0 * std::f64::consts::PI / n_theta_f)).round() + 1.0)
            .min(n_theta_f)
        * (2.0 * (horizon / (length / n_z_f)).round() + 1.0).min(n_z_f);
    MemoryEstimate::quick_grid(cells, box_cells, horizon, dr.powi(3), spherical)
        .check(&c.span, "Number Points Radius")?;
    check_size(c, "Number Points Radius", cells)?;
    let (n_theta, n_z) = (n_theta_f as usize, n_z_f as usize);
    let d_theta = 2.0 * std::f64::consts::PI / n_theta as f64;
    let dz = length / n_z as f64;
    let total = n_r * n_theta * n_z;
    let mut points = Points::default();
    for cz in 0..n_z {
        for b in 0..n_theta {
            for a in 0..n_r {
                let r = r_in + (a as f64 + 0.5) * dr;
                let theta = (b as f64 + 0.5) * d_theta;
                let z = z0 + (cz as f64 + 0.5) * dz;
                points.reference.push([
                    r * theta.cos() + center[0],
                    r * theta.sin() + center[1],
                    z,
                ]);
                points.volume.push(r * dr * d_theta * dz);
            }
        }
    }
    points.block = vec![0; total];
    points.global_id = (0..total as u64).collect();
    let hr = half_width(horizon, dr, n_r);
    let ht = half_width(horizon, r_mean * d_theta, n_theta).min((n_theta - 1) / 2);
    let hz = half_width(horizon, dz, n_z);
    let x = &points.reference;
    let neighbors = (0..total)
        .into_par_iter()
        .map(|me| {
            let (a, b, cz) = (me % n_r, (me / n_r) % n_theta, me / (n_r * n_theta));
            let mut list = Vec::new();
            for zz in cz.saturating_sub(hz)..(cz + hz + 1).min(n_z) {
                for db in 0..=2 * ht {
                    let bb = (b + n_theta + db - ht) % n_theta;
                    for aa in a.saturating_sub(hr)..(a + hr + 1).min(n_r) {
                        let other = aa + bb * n_r + zz * n_r * n_theta;
                        if other != me && (!spherical || inside(x[me], x[other], horizon)) {
                            list.push(other as u32);
                        }
                    }
                }
            }
            list.sort_unstable();
            list.dedup();
            list
        })
        .collect();
    Ok((points, neighbors))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_width_rounds_half_up_and_caps() {
        // BondBreakingInitialVelocity: δ = 0.51 on cells 1.05 × 1.0 (spec §1.1).
        assert_eq!(half_width(0.51, 1.05, 2), 0);
        assert_eq!(half_width(0.51, 1.0, 2), 1);
        assert_eq!(half_width(3.015, 1.0, 40), 3);
        assert_eq!(half_width(10.0, 1.0, 4), 4);
    }

    fn grid_list(yaml: &str) -> crate::deck::ParamList {
        let deck = crate::deck::parse_yaml(yaml, std::path::Path::new("t.yaml")).unwrap();
        deck.req_sublist("Discretization").unwrap().clone()
    }

    #[test]
    fn cylinder_volumes_sum_to_the_annulus_and_families_are_symmetric() {
        let list = grid_list(
            "Peridigm:\n  Discretization:\n    Type: \"PdQuickGrid\"\n    NeighborhoodType: \"Spherical\"\n    TensorProductCylinderMeshGenerator:\n      Inner Radius: 0.020\n      Outer Radius: 0.025\n      Cylinder Length: 0.0105\n      Number Points Radius: 5\n      Ring Center x: 0.5\n      Ring Center y: -0.5\n      Z Origin: 0.0\n",
        );
        let (points, nbrs) = cylinder_grid(
            list.req_sublist("TensorProductCylinderMeshGenerator")
                .unwrap(),
            0.0031,
            true,
        )
        .unwrap();
        // The midpoint rule is exact for Σ r Δr, so ΣV = π (r_o² − r_i²) L (spec §1.1).
        let exact = std::f64::consts::PI * (0.025f64.powi(2) - 0.020f64.powi(2)) * 0.0105;
        let total: f64 = points.volume.iter().sum();
        assert!((total - exact).abs() < 1e-12 * exact, "{total} vs {exact}");
        // Δr = 0.001, N_θ = ⌊2π/(0.001/0.0225)⌋ + 1 = 142, N_z = ⌊0.0105/0.001⌋ + 1 = 11.
        assert_eq!(points.reference.len(), 5 * 142 * 11);
        for x in &points.reference {
            let r = ((x[0] - 0.5).powi(2) + (x[1] + 0.5).powi(2)).sqrt();
            assert!(r > 0.020 && r < 0.025);
        }
        for (i, l) in nbrs.iter().enumerate() {
            assert!(!l.is_empty());
            for &j in l {
                assert!(
                    nbrs[j as usize].binary_search(&(i as u32)).is_ok(),
                    "{i} -> {j} not mutual"
                );
                assert!(inside(
                    points.reference[i],
                    points.reference[j as usize],
                    0.0031
                ));
            }
        }
    }

    #[test]
    fn tensor_product_places_cell_centres_with_peridigm_ids() {
        let list = grid_list(
            "Peridigm:\n  Discretization:\n    Type: \"PdQuickGrid\"\n    TensorProduct3DMeshGenerator:\n      X Origin: 0.0\n      Y Origin: 0.0\n      Z Origin: 0.0\n      X Length: 2.1\n      Y Length: 2.0\n      Z Length: 1.0\n      Number Points X: 2\n      Number Points Y: 2\n      Number Points Z: 1\n",
        );
        let g = list.req_sublist("TensorProduct3DMeshGenerator").unwrap();
        let (points, nbrs) = tensor_product(g, 0.51, false).unwrap();
        // id = i + j nx: (0.525, 0.5), (1.575, 0.5), (0.525, 1.5), (1.575, 1.5); V = 1.05.
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|c| (a[c] - b[c]).abs() < 1e-15);
        assert!(close(points.reference[1], [1.575, 0.5, 0.5]));
        assert!(close(points.reference[2], [0.525, 1.5, 0.5]));
        assert!((points.volume[0] - 1.05).abs() < 1e-15);
        // The box rule keeps one neighbour per point, along y (BondBreakingInitialVelocity).
        assert_eq!(nbrs, vec![vec![2], vec![3], vec![0], vec![1]]);
    }
}
