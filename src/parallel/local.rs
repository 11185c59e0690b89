//! The model one rank runs: the global model restricted to the rank's local points
//! ([`super::ghosts::LocalPoints`]), renumbered in global order.
//!
//! Points with a family (owned and layer-1) keep their whole family in its global order, so
//! every per-bond array (influence weights, initial damage, partial volumes) maps bond for
//! bond; layer-2 points get an empty family. Blocks, node sets and conditions keep the local
//! points they list, in the order they list them.
use components::blocks::{Block, Blocks};
use components::bonds::{BondDamage, BondFamily, PartialVolumes};
use components::point::PointData;
use systems::bc::{BoundaryCondition, BoundaryConditions};
use systems::damage::DamageDisplay;
use systems::influence::BondInfluence;

use super::ghosts::LocalPoints;
use crate::world::{Model, NodeSet};

/// For every local bond, the index of the same bond in the global arrays.
pub fn global_bonds(global: &BondFamily, local: &LocalPoints) -> Vec<usize> {
    let mut out = Vec::new();
    for (l, &g) in local.global.iter().enumerate() {
        if local.has_family(l) {
            out.extend(global.range(g as usize));
        }
    }
    out
}

/// The rank's model.
pub fn local_model(model: &Model, local: &LocalPoints) -> Model {
    let p = &model.points;
    let pick = |g: &[u32]| -> Vec<u32> { g.iter().filter_map(|&i| local.local_of(i)).collect() };
    let take = |l: usize| local.global[l] as usize;
    let n = local.global.len();
    let points = PointData {
        reference: (0..n).map(|l| p.reference[take(l)]).collect(),
        volume: (0..n).map(|l| p.volume[take(l)]).collect(),
        block: (0..n).map(|l| p.block[take(l)]).collect(),
        global_id: (0..n).map(|l| p.global_id[take(l)]).collect(),
        horizon: (0..n).map(|l| p.horizon[take(l)]).collect(),
        density: (0..n).map(|l| p.density[take(l)]).collect(),
    };
    let lists: Vec<Vec<u32>> = (0..n)
        .map(|l| {
            if !local.has_family(l) {
                return Vec::new();
            }
            model.bonds.neighbors[model.bonds.range(take(l))]
                .iter()
                .map(|&j| {
                    local
                        .local_of(j)
                        .expect("invariant: the family of a layer-0/1 point is local")
                })
                .collect()
        })
        .collect();
    let mut bonds = BondFamily::from_lists(&lists, &points.reference);
    let map = global_bonds(&model.bonds, local);
    debug_assert_eq!(map.len(), bonds.n_bonds());
    // The lengths were computed from the same positions by the same expression; the global
    // ones are taken anyway, so the bond data is the global data whatever `from_lists` does.
    bonds.length = map.iter().map(|&b| model.bonds.length[b]).collect();
    if let Some(pv) = &model.bonds.partial {
        bonds.partial = Some(PartialVolumes {
            neighbor: map.iter().map(|&b| pv.neighbor[b]).collect(),
        });
    }
    let per_bond = |v: &[f64]| -> Vec<f64> { map.iter().map(|&b| v[b]).collect() };
    let blocks = Blocks(
        model
            .blocks
            .0
            .iter()
            .map(|b| Block {
                points: pick(&b.points),
                ..b.clone()
            })
            .collect(),
    );
    let damage_display = DamageDisplay {
        weighting: model.damage_display.weighting.clone(),
        precrack: if model.damage_display.precrack.is_empty() {
            Vec::new()
        } else {
            (0..n)
                .map(|l| model.damage_display.precrack[take(l)])
                .collect()
        },
    };
    Model {
        points,
        influence: BondInfluence(per_bond(&model.influence.0)),
        bond_damage: BondDamage {
            n: per_bond(&model.bond_damage.n),
            np1: per_bond(&model.bond_damage.np1),
            // The model's damage is f64 (only a run's world compacts it to bytes).
            binary: Vec::new(),
        },
        bonds,
        blocks,
        materials: model.materials.clone(),
        damage: model.damage.clone(),
        damage_display,
        node_sets: model
            .node_sets
            .iter()
            .map(|s| NodeSet {
                name: s.name.clone(),
                points: pick(&s.points),
            })
            .collect(),
        conditions: BoundaryConditions(
            model
                .conditions
                .0
                .iter()
                .map(|c| BoundaryCondition {
                    points: pick(&c.points),
                    ..c.clone()
                })
                .collect(),
        ),
        contact: model.contact.clone(),
        notes: model.notes.clone(),
        data_loader: model.data_loader.clone(),
        // A distributed run refuses RKPM kernels (`run::distributed`).
        rkpm: None,
        warnings: model.warnings.clone(),
        // The interfaces file is written by the run as a whole, not by a rank's share.
        interfaces: None,
        orientation: model.orientation.select(n, take),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parallel::ghosts::local_points;

    #[test]
    fn a_rank_model_keeps_the_families_and_bond_data_of_its_points() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/decks/bar_impact.yaml");
        let deck = crate::deck::load(std::path::Path::new(path)).expect("deck parses");
        let model = crate::world::build_model(&deck, std::path::Path::new(".")).expect("model");
        let n = model.points.len();
        let owner: Vec<u32> = (0..n).map(|i| u32::from(2 * i >= n)).collect();
        let all = local_points(&model.bonds, &owner, 2);
        for local in &all {
            let m = local_model(&model, local);
            assert_eq!(m.points.len(), local.global.len());
            for (l, &g) in local.global.iter().enumerate() {
                let g = g as usize;
                assert_eq!(m.points.global_id[l], model.points.global_id[g]);
                if local.has_family(l) {
                    let mine: Vec<u32> = m.bonds.neighbors[m.bonds.range(l)]
                        .iter()
                        .map(|&j| local.global[j as usize])
                        .collect();
                    assert_eq!(mine, &model.bonds.neighbors[model.bonds.range(g)]);
                    let lb = m.bonds.range(l).start;
                    let gb = model.bonds.range(g).start;
                    assert_eq!(m.influence.0[lb], model.influence.0[gb]);
                    assert_eq!(m.bonds.length[lb], model.bonds.length[gb]);
                } else {
                    assert_eq!(m.bonds.count(l), 0);
                }
            }
            let in_blocks: usize = m.blocks.0.iter().map(|b| b.points.len()).sum();
            assert_eq!(in_blocks, local.global.len());
            // A condition lists the local points of its global node set, in its order.
            let mine: Vec<u32> = m.conditions.0[0]
                .points
                .iter()
                .map(|&l| local.global[l as usize])
                .collect();
            let global: Vec<u32> = model.conditions.0[0]
                .points
                .iter()
                .copied()
                .filter(|&g| local.local_of(g).is_some())
                .collect();
            assert_eq!(mine, global);
            assert!(!mine.is_empty() || local.rank == 1);
        }
    }
}
