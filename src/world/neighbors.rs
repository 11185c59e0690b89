//! Neighbour search for point clouds (Text File, later Exodus): j ∈ H_i iff
//! |X_j − X_i|² ≤ δ_i² (inclusive, no tolerance), j ≠ i, with i's own horizon, so families can be
//! asymmetric when horizons differ (Peridigm `src/io/pdneigh/NeighborhoodList.cxx`; spec §1.5).
//!
//! Candidates come from a kiddo k-d tree radius query with a slightly enlarged radius; the exact
//! test above then decides, so the result does not depend on kiddo's boundary convention.
//! Families are sorted ascending. O(N log N), parallel over points, deterministic.
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;

/// Neighbour lists of `points` with per-point horizons.
///
/// # Errors
/// A message when the tree cannot be built (e.g. non-finite coordinates).
pub fn neighbor_lists(points: &[[f64; 3]], horizon: &[f64]) -> Result<Vec<Vec<u32>>, String> {
    if points.is_empty() {
        return Ok(Vec::new());
    }
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(points)
        .map_err(|e| format!("cannot build the neighbour search tree: {e:?}"))?;
    Ok(points
        .par_iter()
        .enumerate()
        .map_init(Vec::new, |scratch: &mut Vec<u32>, (i, xi)| {
            let d2 = horizon[i] * horizon[i];
            scratch.clear();
            tree.query(xi)
                .within::<SquaredEuclidean<f64>>(d2 * (1.0 + 1e-9) + 1e-300)
                .unsorted()
                .visit(|r| {
                    let j = r.item;
                    let xj = points[j as usize];
                    let (dx, dy, dz) = (xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]);
                    if j as usize != i && dx * dx + dy * dy + dz * dz <= d2 {
                        scratch.push(j);
                    }
                });
            scratch.sort_unstable();
            scratch.to_vec()
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force reference of the same rule.
    fn brute(points: &[[f64; 3]], horizon: &[f64]) -> Vec<Vec<u32>> {
        (0..points.len())
            .map(|i| {
                (0..points.len())
                    .filter(|&j| {
                        let d: f64 = (0..3).map(|c| (points[j][c] - points[i][c]).powi(2)).sum();
                        j != i && d <= horizon[i] * horizon[i]
                    })
                    .map(|j| j as u32)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn matches_brute_force_on_a_lattice_with_ties_and_mixed_horizons() {
        let mut pts = Vec::new();
        for k in 0..6 {
            for j in 0..5 {
                for i in 0..7 {
                    pts.push([i as f64, j as f64 * 1.0, k as f64]);
                }
            }
        }
        // Horizon exactly 1.0 and 2.0: ties at lattice distances must be included.
        let h: Vec<f64> = (0..pts.len())
            .map(|i| if i % 3 == 0 { 2.0 } else { 1.0 })
            .collect();
        assert_eq!(neighbor_lists(&pts, &h).unwrap(), brute(&pts, &h));
    }
}
