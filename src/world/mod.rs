//! Deck → world: points, bond families, blocks, node sets and conditions, validated once at
//! this boundary so kernels never see bad input.
//!
//! The order follows Peridigm's constructor (spec §7.1): discretization → node sets and
//! conditions → blocks with their materials and damage models.
use std::path::Path;

use components::DVec3;
use components::blocks::{Block, Blocks};
use components::bonds::BondFamily;
use components::point::PointData;
use systems::bc::BoundaryConditions;
use systems::damage::{BlockDamageModels, DamageModel};
use systems::material::{BlockMaterials, MaterialModel};

use crate::deck::{DeckError, ParamList};

pub mod blocks;
pub mod boundary_conditions;
pub mod discretization;
pub mod neighbors;
pub mod node_sets;

pub use node_sets::NodeSet;

/// Everything the run needs that is fixed once the deck is read.
#[derive(Debug, Clone)]
pub struct Model {
    /// Constant point data.
    pub points: PointData,
    /// Bond families.
    pub bonds: BondFamily,
    /// Blocks in output order.
    pub blocks: Blocks,
    /// Material per block.
    pub materials: BlockMaterials,
    /// Damage model per block.
    pub damage: BlockDamageModels,
    /// Node sets defined in the deck.
    pub node_sets: Vec<NodeSet>,
    /// Conditions in deck order.
    pub conditions: BoundaryConditions,
}

/// Builds the model from a deck. Relative file names resolve against `base` (the current
/// directory, as Peridigm does).
///
/// # Errors
/// Any deck problem, as a [`DeckError`] that names the keyword and its location.
pub fn build_model(deck: &ParamList, base: &Path) -> Result<Model, DeckError> {
    let blocks_list = deck.req_sublist("Blocks")?;
    let entries = blocks::block_entries(blocks_list)?;
    let horizon_of = |name: &str| -> Result<f64, DeckError> {
        blocks::entry_for(&entries, name)
            .map(|e| e.horizon)
            .ok_or_else(|| {
                DeckError::invalid(
                    &blocks_list.span,
                    "Block Names",
                    format!("no entry of `Blocks` covers {name}"),
                )
            })
    };
    let disc = discretization::discretize(deck.req_sublist("Discretization")?, base, &horizon_of)?;
    let resolved = blocks::resolve(
        &entries,
        &disc.block_ids,
        deck.req_sublist("Materials")?,
        deck.sublist("Damage Models")?,
        &blocks_list.span,
    )?;

    let p = &disc.points;
    let n = p.reference.len();
    let block_index_of_id = |id: i64| {
        resolved
            .iter()
            .position(|b| b.id == id)
            .expect("invariant: every mesh block is resolved") as u32
    };
    let block: Vec<u32> = p.block_id.iter().map(|&id| block_index_of_id(id)).collect();
    let reference: Vec<DVec3> = p.reference.iter().map(|&x| DVec3::from_array(x)).collect();
    let horizon: Vec<f64> = block
        .iter()
        .map(|&b| resolved[b as usize].horizon)
        .collect();
    let density: Vec<f64> = block
        .iter()
        .map(|&b| resolved[b as usize].density)
        .collect();

    let lists = match disc.neighbors {
        Some(l) => l,
        None => neighbors::neighbor_lists(&p.reference, &horizon)
            .map_err(|m| DeckError::invalid(&deck.span, "Discretization", m))?,
    };
    let bonds = BondFamily::from_lists(&lists, &reference);

    // 1-based node numbers map to global id − 1 (spec §8.1).
    let mut by_gid: Vec<(u64, u32)> = p
        .global_id
        .iter()
        .enumerate()
        .map(|(i, &g)| (g, i as u32))
        .collect();
    by_gid.sort_unstable();
    let point_of = |num: i64| -> Option<u32> {
        let gid = (num - 1) as u64;
        by_gid
            .binary_search_by_key(&gid, |&(g, _)| g)
            .ok()
            .map(|k| by_gid[k].1)
    };
    let bc = match deck.sublist("Boundary Conditions")? {
        Some(list) => boundary_conditions::read(list, base, n, &point_of)?,
        None => Default::default(),
    };

    let mut block_points: Vec<Vec<u32>> = vec![Vec::new(); resolved.len()];
    for (i, &b) in block.iter().enumerate() {
        block_points[b as usize].push(i as u32);
    }
    let blocks = Blocks(
        resolved
            .iter()
            .zip(block_points)
            .map(|(r, points)| Block {
                name: r.name.clone(),
                id: r.id,
                horizon: r.horizon,
                density: r.density,
                bulk_modulus: r.material.bulk_modulus(),
                material_name: r.material_name.clone(),
                material_model: match r.material {
                    MaterialModel::Elastic(_) => "Elastic",
                    MaterialModel::ElasticBondBased(_) => "Elastic Bond Based",
                },
                damage_name: r.damage_name.clone(),
                points,
            })
            .collect(),
    );
    let materials = BlockMaterials(resolved.iter().map(|r| r.material.clone()).collect());
    let damage = BlockDamageModels(
        resolved
            .iter()
            .map(|r| r.damage.clone())
            .collect::<Vec<DamageModel>>(),
    );
    Ok(Model {
        points: PointData {
            reference,
            volume: p.volume.clone(),
            block,
            global_id: p.global_id.clone(),
            horizon,
            density,
        },
        bonds,
        blocks,
        materials,
        damage,
        node_sets: bc.node_sets,
        conditions: BoundaryConditions(bc.conditions),
    })
}
