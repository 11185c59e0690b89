//! A geometric nested-dissection ordering of the points of a tangent's block pattern, for the
//! sparse Cholesky factorisation of `sparse_direct` (issue 27).
//!
//! Minimum degree (AMD) orders a 3-D peridynamic body with far more fill than dissection: on
//! the 51,200-point bar of `benches/implicit.rs` AMD's factor would hold 1.3 × 10⁹ values, too
//! many to factor. Nested dissection (George 1973, "Nested dissection of a regular finite
//! element mesh", SIAM J. Numer. Anal. 10) cuts the body in two halves by a plane, orders both
//! halves first (recursively) and the points that couple them (the separator) last, so the
//! fill is confined to the separators: O(N^{4/3}) values in 3-D instead of AMD's growth.
//!
//! The cut is geometric, which suits a point cloud whose bonds reach a fixed horizon: the plane
//! halves the points across the longest side of their bounding box (the median coordinate), and
//! the separator is the points of the first half that have a neighbour in the second (a layer
//! about one horizon thick). No bond then joins the two remainders, so each is ordered on its
//! own. Below [`LEAF`] points a part keeps its points in ascending index order (the fill within
//! such a part is small next to the separators'). Everything is a fixed function of the
//! coordinates and the pattern (ties broken by the point index), so the ordering, and with it
//! the factorisation's bits, never depend on the thread count or the rank count.
use glam::DVec3;

use super::sparse::BlockPattern;

/// Parts of at most this many points are not cut further.
pub const LEAF: usize = 64;

/// The points of `pattern` in elimination order (`order[k]` is the point eliminated k-th), or
/// `None` where the coordinates do not match the pattern.
pub fn order(pattern: &BlockPattern, points: &[DVec3]) -> Option<Vec<usize>> {
    let n = pattern.n_points();
    if points.len() != n {
        return None;
    }
    let mut order = Vec::with_capacity(n);
    // part[p]: the label of the part p is in while it is cut (points of other parts never
    // match the label of the part being cut).
    let mut part = vec![0u32; n];
    let mut next_label = 1u32;
    let mut stack: Vec<Task> = vec![Task::Cut((0..n).collect())];
    while let Some(task) = stack.pop() {
        match task {
            Task::Emit(separator) => order.extend(separator),
            Task::Cut(mut members) => {
                if members.len() <= LEAF {
                    members.sort_unstable();
                    order.extend(members);
                    continue;
                }
                let (first, second) = halves(&mut members, points);
                let (a, b) = (next_label, next_label + 1);
                next_label += 2;
                for &p in first {
                    part[p] = a;
                }
                for &p in second {
                    part[p] = b;
                }
                let (mut kept, mut separator) = (Vec::new(), Vec::new());
                for &p in first {
                    let row = &pattern.cols[pattern.offsets[p]..pattern.offsets[p + 1]];
                    if row.iter().any(|&q| part[q as usize] == b) {
                        separator.push(p);
                    } else {
                        kept.push(p);
                    }
                }
                separator.sort_unstable();
                let second = second.to_vec();
                // Popped in reverse: the first half, then the second, then the separator.
                stack.push(Task::Emit(separator));
                stack.push(Task::Cut(second));
                stack.push(Task::Cut(kept));
            }
        }
    }
    (order.len() == n).then_some(order)
}

/// Work of the ordering: cut a part, or append a separator once both halves are ordered.
enum Task {
    Cut(Vec<usize>),
    Emit(Vec<usize>),
}

/// Splits `members` at the median of the longest side of their bounding box (ties by index).
fn halves<'a>(members: &'a mut [usize], points: &[DVec3]) -> (&'a [usize], &'a [usize]) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for &p in members.iter() {
        lo = lo.min(points[p]);
        hi = hi.max(points[p]);
    }
    let side = hi - lo;
    let axis = if side.x >= side.y && side.x >= side.z {
        0
    } else if side.y >= side.z {
        1
    } else {
        2
    };
    let mid = members.len() / 2;
    members.select_nth_unstable_by(mid, |&p, &q| {
        points[p][axis].total_cmp(&points[q][axis]).then(p.cmp(&q))
    });
    members.split_at(mid)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pattern of an nx × ny × nz lattice whose points couple within `reach` cells (the
    /// diagonal included), with its coordinates.
    fn lattice(nx: usize, ny: usize, nz: usize, reach: f64) -> (BlockPattern, Vec<DVec3>) {
        let mut points = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    points.push(DVec3::new(i as f64, j as f64, k as f64));
                }
            }
        }
        let mut offsets = vec![0];
        let mut cols = Vec::new();
        for p in &points {
            for (q, r) in points.iter().enumerate() {
                if p.distance(*r) <= reach {
                    cols.push(q as u32);
                }
            }
            offsets.push(cols.len());
        }
        (BlockPattern { offsets, cols }, points)
    }

    #[test]
    fn every_point_is_ordered_once_and_separators_follow_the_parts_they_join() {
        let (pattern, points) = lattice(12, 9, 7, 1.5);
        let order = order(&pattern, &points).expect("coordinates match");
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..points.len()).collect::<Vec<_>>());
        // The last points eliminated form the top separator: a plane across the longest (x)
        // side, one layer of 9 × 7 points, all at one x.
        let top = &order[order.len() - 63..];
        let x = points[top[0]].x;
        assert!(top.iter().all(|&p| points[p].x == x), "{top:?}");
    }

    #[test]
    fn the_ordering_is_a_function_of_the_points_alone() {
        let (pattern, points) = lattice(10, 10, 10, 1.8);
        assert_eq!(order(&pattern, &points), order(&pattern, &points));
        assert_eq!(order(&pattern, &points[1..]), None);
    }
}
