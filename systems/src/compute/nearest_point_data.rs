//! `Nearest_Point_Data`: the value of one point variable at the point nearest to a given
//! position (Peridigm `src/compute/Peridigm_Compute_Nearest_Point_Data.cpp`; Users Guide
//! §3.8.3; spec §9.3).
//!
//! The point is chosen once, at initialisation, by the smallest squared distance
//! |X_i − X*|² of its *reference* coordinates; ties go to the smallest global id.
use components::DVec3;

/// The index of the point nearest to `target`, `None` when there are no points.
pub fn nearest_point(reference: &[DVec3], global_id: &[u64], target: DVec3) -> Option<usize> {
    let mut best: Option<(f64, u64, usize)> = None;
    for (i, x) in reference.iter().enumerate() {
        let d2 = (*x - target).length_squared();
        let better = match best {
            None => true,
            Some((bd, bg, _)) => d2 < bd || (d2 == bd && global_id[i] < bg),
        };
        if better {
            best = Some((d2, global_id[i], i));
        }
    }
    best.map(|(_, _, i)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_nearest_reference_point_and_breaks_ties_by_global_id() {
        let x = [DVec3::ZERO, DVec3::X, DVec3::new(2.0, 0.0, 0.0)];
        assert_eq!(
            nearest_point(&x, &[0, 1, 2], DVec3::new(1.9, 0.1, 0.0)),
            Some(2)
        );
        // Halfway between points 0 and 1: the smaller global id wins, whatever the order.
        let half = DVec3::new(0.5, 0.0, 0.0);
        assert_eq!(nearest_point(&x, &[7, 3, 9], half), Some(1));
        assert_eq!(nearest_point(&x, &[3, 7, 9], half), Some(0));
        assert_eq!(nearest_point(&[], &[], half), None);
    }
}
