//! `Block_Data`: a reduction of one point variable over the points of one block (Peridigm
//! `src/compute/Peridigm_Compute_Block_Data.cpp`; Users Guide §3.8.2; spec §9.3).
use components::DVec3;
use components::blocks::Block;

use super::{Calculation, reduce, reduce_vector};

/// The reduction of a scalar field over `block` (`None`: extreme of an empty block).
pub fn block_data(values: &[f64], block: &Block, calculation: Calculation) -> Option<f64> {
    reduce(values, &block.points, calculation)
}

/// The per-component reduction of a vector field over `block`.
pub fn block_data_vector(
    values: &[DVec3],
    block: &Block,
    calculation: Calculation,
) -> Option<DVec3> {
    reduce_vector(values, &block.points, calculation)
}
