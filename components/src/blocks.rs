//! Blocks: groups of points sharing a material, a damage model and a horizon (spec §0, §1.4).
//! The horizon of each point is `PointData::horizon` (a block's horizon may vary with position),
//! and the material itself is `systems::material::BlockMaterials`.
use bevy_ecs::prelude::*;

/// One Peridigm block (`block_<N>`).
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// Block name as written to the output (`block_1`).
    pub name: String,
    /// Block id: the integer after the last `_` of the name (spec §0).
    pub id: i64,
    /// Material density ρ.
    pub density: f64,
    /// Bulk modulus K of the block material (used by the critical time step, spec §6.3).
    pub bulk_modulus: f64,
    /// Name of the material entry in the deck.
    pub material_name: String,
    /// Name of the damage-model entry in the deck, if any.
    pub damage_name: Option<String>,
    /// Point indices of the block, ascending.
    pub points: Vec<u32>,
}

/// All blocks, in deck order (the order of Peridigm's block vector and of the output).
#[derive(Resource, Debug, Default, Clone)]
pub struct Blocks(pub Vec<Block>);
