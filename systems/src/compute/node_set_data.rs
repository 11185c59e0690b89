//! `Node_Set_Data`: a reduction of one point variable over the points of one node set (Peridigm
//! `src/compute/Peridigm_Compute_Node_Set_Data.cpp`; Users Guide §3.8.1; spec §9.3).
//!
//! The points are taken in the node set's own order; a point listed twice counts twice, as in
//! Peridigm, which loops over the set's list.
use components::DVec3;

use super::{Calculation, reduce, reduce_vector};

/// The reduction of a scalar field over the node set `points`.
pub fn node_set_data(values: &[f64], points: &[u32], calculation: Calculation) -> Option<f64> {
    reduce(values, points, calculation)
}

/// The per-component reduction of a vector field over the node set `points`.
pub fn node_set_data_vector(
    values: &[DVec3],
    points: &[u32],
    calculation: Calculation,
) -> Option<DVec3> {
    reduce_vector(values, points, calculation)
}
