//! Which rank owns which point: recursive coordinate bisection of the reference positions,
//! weighted by bond count (issue 13; Berger & Bokhari, "A partitioning strategy for nonuniform
//! problems on multiprocessors", IEEE Trans. Computers 36, 1987).
//!
//! The work of a point in a step is one pass over its bonds, so a point weighs `1 + bonds`
//! (the 1 keeps a point without bonds from being free). A set of points that `p` ranks share is
//! cut across the longest side of its bounding box, at the weight fraction `⌊p/2⌋ / p`; each
//! half goes on to its share of the ranks. Points are ordered along the cut axis by coordinate,
//! then by index, so the result depends on nothing but the input: every rank computes the same
//! decomposition without talking to the others.
//!
//! Balance: every cut places the split so the lower side's weight is within one point's weight
//! of its target, so after the ⌈log₂ p⌉ levels every rank's weight differs from W/p by at most
//! ⌈log₂ p⌉ · w_max (W the total weight, w_max the heaviest point); [`balance_bound`] states it.
use components::DVec3;

/// The owning rank of every point, for `ranks` ranks (at least 1). Point `i` has reference
/// position `positions[i]` and weight `weights[i]` (finite, ≥ 0).
pub fn recursive_bisection(positions: &[DVec3], weights: &[f64], ranks: usize) -> Vec<u32> {
    assert_eq!(positions.len(), weights.len(), "one weight per point");
    let ranks = ranks.max(1);
    let mut owner = vec![0u32; positions.len()];
    let mut points: Vec<u32> = (0..positions.len() as u32).collect();
    bisect(positions, weights, &mut points, 0, ranks, &mut owner);
    owner
}

/// The weights the decomposition balances: `1 + bonds` per point, from CSR offsets.
pub fn bond_weights(offsets: &[usize]) -> Vec<f64> {
    offsets
        .windows(2)
        .map(|w| (1 + w[1] - w[0]) as f64)
        .collect()
}

/// The largest |weight of a rank − W/p| that [`recursive_bisection`] can leave (module docs).
pub fn balance_bound(weights: &[f64], ranks: usize) -> f64 {
    let w_max = weights.iter().copied().fold(0.0, f64::max);
    let levels = usize::BITS - (ranks.max(1) - 1).leading_zeros();
    f64::from(levels) * w_max
}

fn bisect(
    x: &[DVec3],
    w: &[f64],
    points: &mut [u32],
    first_rank: usize,
    ranks: usize,
    owner: &mut [u32],
) {
    if ranks == 1 || points.is_empty() {
        for &i in points.iter() {
            owner[i as usize] = first_rank as u32;
        }
        return;
    }
    let (lo, hi) = points.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), &i| (lo.min(x[i as usize]), hi.max(x[i as usize])),
    );
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    points.sort_unstable_by(|&a, &b| {
        x[a as usize][axis]
            .total_cmp(&x[b as usize][axis])
            .then(a.cmp(&b))
    });
    let lower_ranks = ranks / 2;
    let total: f64 = points.iter().map(|&i| w[i as usize]).sum();
    let target = total * lower_ranks as f64 / ranks as f64;
    // The first k points go to the lower half: the k whose cumulative weight is closest to the
    // target (ties to the smaller k), so the lower side is within half a point of it.
    let mut k = 0;
    let mut sum = 0.0;
    while k < points.len() {
        let next = sum + w[points[k] as usize];
        if (next - target).abs() >= (sum - target).abs() {
            break;
        }
        sum = next;
        k += 1;
    }
    let (lower, upper) = points.split_at_mut(k);
    bisect(x, w, lower, first_rank, lower_ranks, owner);
    bisect(
        x,
        w,
        upper,
        first_rank + lower_ranks,
        ranks - lower_ranks,
        owner,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An n×n×n lattice with a spacing of 1, and weights that vary (a denser corner).
    fn lattice(n: usize) -> (Vec<DVec3>, Vec<f64>) {
        let mut x = Vec::new();
        let mut w = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    x.push(DVec3::new(i as f64, j as f64, k as f64));
                    w.push(1.0 + ((i + 2 * j + 3 * k) % 7) as f64);
                }
            }
        }
        (x, w)
    }

    fn rank_weights(owner: &[u32], w: &[f64], ranks: usize) -> Vec<f64> {
        let mut out = vec![0.0; ranks];
        for (&r, &wi) in owner.iter().zip(w) {
            out[r as usize] += wi;
        }
        out
    }

    #[test]
    fn every_point_is_owned_once_and_every_rank_gets_points() {
        let (x, w) = lattice(9);
        for ranks in 1..=9 {
            let owner = recursive_bisection(&x, &w, ranks);
            assert_eq!(owner.len(), x.len());
            assert!(owner.iter().all(|&r| (r as usize) < ranks));
            for r in 0..ranks {
                assert!(
                    owner.contains(&(r as u32)),
                    "rank {r} of {ranks} owns no point"
                );
            }
        }
    }

    #[test]
    fn ranks_are_balanced_within_the_stated_bound() {
        let (x, w) = lattice(12);
        let total: f64 = w.iter().sum();
        for ranks in [2, 3, 4, 5, 7, 8, 16] {
            let owner = recursive_bisection(&x, &w, ranks);
            let bound = balance_bound(&w, ranks);
            for (r, &rw) in rank_weights(&owner, &w, ranks).iter().enumerate() {
                let ideal = total / ranks as f64;
                assert!(
                    (rw - ideal).abs() <= bound,
                    "{ranks} ranks: rank {r} has weight {rw}, ideal {ideal}, bound {bound}"
                );
            }
        }
    }

    #[test]
    fn the_decomposition_depends_only_on_the_input() {
        let (x, w) = lattice(7);
        let a = recursive_bisection(&x, &w, 5);
        let b = recursive_bisection(&x, &w, 5);
        assert_eq!(a, b);
        // Two equal halves of a bar split at the middle, lower coordinates on rank 0.
        let bar: Vec<DVec3> = (0..10).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let owner = recursive_bisection(&bar, &[1.0; 10], 2);
        assert_eq!(owner, vec![0, 0, 0, 0, 0, 1, 1, 1, 1, 1]);
    }

    #[test]
    fn the_cut_follows_the_weights() {
        // The right half is three times as heavy: the cut moves right, to weights 7 and 9.
        let bar: Vec<DVec3> = (0..8).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let w = [1.0, 1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 3.0];
        let owner = recursive_bisection(&bar, &w, 2);
        assert_eq!(owner, vec![0, 0, 0, 0, 0, 1, 1, 1]);
    }

    #[test]
    fn bond_weights_count_the_point_and_its_bonds() {
        assert_eq!(bond_weights(&[0, 3, 3, 5]), vec![4.0, 1.0, 3.0]);
        assert_eq!(balance_bound(&[1.0, 4.0], 1), 0.0);
        assert_eq!(balance_bound(&[1.0, 4.0], 2), 4.0);
        assert_eq!(balance_bound(&[1.0, 4.0], 3), 8.0);
    }
}
