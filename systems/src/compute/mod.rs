//! Compute classes: quantities evaluated from the state only when an output frame is written
//! (Peridigm `src/core/Peridigm_ComputeManager.cpp`, `src/compute/*.cpp`; spec §9.1: they are
//! not part of model evaluation, so no schedule runs them).
//!
//! * [`block_data`], [`node_set_data`], [`nearest_point_data`]: the parameterised reductions
//!   of `Compute Class Parameters` (Users Guide §3.8, spec §9.3).
//! * [`energy`]: kinetic and strain energies and momenta, per point and global (spec §9.2).
//!
//! Every reduction runs sequentially in point order (the order of the block's or node set's
//! point list), so its result is the same for every thread count; per-point fields are filled
//! with [`crate::par::fill_per_point`], one point per closure call.
use components::DVec3;

pub mod block_data;
pub mod energy;
pub mod nearest_point_data;
pub mod node_set_data;

/// `Calculation Type` of `Block_Data` and `Node_Set_Data` (Users Guide §3.8.1, §3.8.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Calculation {
    /// The smallest value.
    Minimum,
    /// The largest value.
    Maximum,
    /// The sum, in point order.
    Sum,
}

/// Deck spelling of each calculation, for parsing and messages.
pub const CALCULATIONS: &[(&str, Calculation)] = &[
    ("Minimum", Calculation::Minimum),
    ("Maximum", Calculation::Maximum),
    ("Sum", Calculation::Sum),
];

/// Reduces `values[i]` over `points` in their order.
///
/// `Maximum` and `Minimum` are the true extremes of the data: they start from the first value,
/// not from Peridigm's seeds (`Peridigm_Compute_Block_Data.cpp` starts `Maximum` from
/// `DBL_MIN` ≈ 2.2e-308, the smallest *positive* double, so Peridigm reports 2.2e-308 as the
/// maximum of non-positive data; spec §9.3, Appendix A.19). `None` for an empty point list
/// with `Maximum` or `Minimum` (the extreme of nothing does not exist); the sum of nothing is 0.
/// A NaN value makes the extreme NaN, so a broken state is not hidden.
pub fn reduce(values: &[f64], points: &[u32], calculation: Calculation) -> Option<f64> {
    let mut it = points.iter().map(|&i| values[i as usize]);
    match calculation {
        Calculation::Sum => Some(it.fold(0.0, |s, v| s + v)),
        Calculation::Maximum => {
            let first = it.next()?;
            Some(it.fold(first, |m, v| if v > m || v.is_nan() { v } else { m }))
        }
        Calculation::Minimum => {
            let first = it.next()?;
            Some(it.fold(first, |m, v| if v < m || v.is_nan() { v } else { m }))
        }
    }
}

/// [`reduce`] of each component of a vector field (Peridigm reduces vectors per component).
pub fn reduce_vector(values: &[DVec3], points: &[u32], calculation: Calculation) -> Option<DVec3> {
    let mut out = [0.0; 3];
    let mut component = Vec::with_capacity(values.len());
    for (c, o) in out.iter_mut().enumerate() {
        component.clear();
        component.extend(values.iter().map(|v| v[c]));
        *o = reduce(&component, points, calculation)?;
    }
    Some(DVec3::from_array(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maximum_of_negative_data_is_the_true_maximum() {
        let v = [-3.0, -1.5, -2.0];
        let all = [0, 1, 2];
        assert_eq!(reduce(&v, &all, Calculation::Maximum), Some(-1.5));
        assert_eq!(reduce(&v, &all, Calculation::Minimum), Some(-3.0));
        assert_eq!(reduce(&v, &all, Calculation::Sum), Some(-6.5));
        assert_eq!(reduce(&v, &[2], Calculation::Maximum), Some(-2.0));
    }

    #[test]
    fn empty_sets_have_a_sum_but_no_extremes() {
        assert_eq!(reduce(&[1.0], &[], Calculation::Sum), Some(0.0));
        assert_eq!(reduce(&[1.0], &[], Calculation::Maximum), None);
        assert_eq!(reduce(&[1.0], &[], Calculation::Minimum), None);
    }

    #[test]
    fn nan_is_not_hidden_by_an_extreme() {
        let v = [1.0, f64::NAN, 3.0];
        assert!(
            reduce(&v, &[0, 1, 2], Calculation::Maximum)
                .unwrap()
                .is_nan()
        );
        assert!(
            reduce(&v, &[0, 1, 2], Calculation::Minimum)
                .unwrap()
                .is_nan()
        );
    }

    #[test]
    fn vectors_reduce_per_component() {
        let v = [DVec3::new(1.0, -5.0, 0.0), DVec3::new(-1.0, 2.0, 7.0)];
        assert_eq!(
            reduce_vector(&v, &[0, 1], Calculation::Maximum),
            Some(DVec3::new(1.0, 2.0, 7.0))
        );
        assert_eq!(
            reduce_vector(&v, &[0, 1], Calculation::Sum),
            Some(DVec3::new(0.0, -3.0, 7.0))
        );
    }
}
