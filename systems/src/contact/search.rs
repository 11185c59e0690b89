//! Contact search: the pairs |y_j − y_i| ≤ r_s on current positions (inclusive, as the
//! neighbour search of spec §1.5), minus pairs bonded in the reference configuration and pairs
//! of blocks that do not interact (spec §5). Rebuilt at initialisation and every `Search
//! Frequency` steps; between searches the list is frozen.
//!
//! Peridigm misses contact silently when points move farther than the search margin between
//! searches. Here the largest movement since the last search is checked every step: once two
//! points could have closed more than r_s − r_c between them, a warning says so.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::BondFamily;
use components::point::{Kinematics, PointData};
use components::time::SimTime;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;

use super::{ContactPairs, ContactSettings};
use crate::status::RunStatus;

/// Pair lists for the current positions `y` (see module docs).
pub fn search(
    settings: &ContactSettings,
    y: &[DVec3],
    block: &[u32],
    bonds: &BondFamily,
) -> (Vec<usize>, Vec<u32>, Vec<u16>) {
    let n = y.len();
    if n == 0 {
        return (vec![0], Vec::new(), Vec::new());
    }
    let coords: Vec<[f64; 3]> = y.iter().map(|p| p.to_array()).collect();
    let lists: Vec<Vec<(u32, u16)>> = match ImmutableKdTree::<f64, 3>::new_from_slice(&coords) {
        Ok(tree) => {
            let r2 = settings.search_radius * settings.search_radius;
            coords
                .par_iter()
                .enumerate()
                .map(|(i, yi)| {
                    let reference = &bonds.neighbors[bonds.range(i)];
                    let mut list = Vec::new();
                    tree.query(yi)
                        .within::<SquaredEuclidean<f64>>(r2 * (1.0 + 1e-9) + 1e-300)
                        .unsorted()
                        .visit(|r| {
                            let j = r.item;
                            if j as usize == i || (y[j as usize] - y[i]).length_squared() > r2 {
                                return;
                            }
                            let Some(m) = settings.model_for(block[i], block[j as usize]) else {
                                return;
                            };
                            if reference.binary_search(&j).is_err() {
                                list.push((j, m));
                            }
                        });
                    list.sort_unstable();
                    list
                })
                .collect()
        }
        // Non-finite positions: the run stops at the next finite-force check anyway.
        Err(_) => vec![Vec::new(); n],
    };
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0);
    for l in &lists {
        offsets.push(offsets.last().copied().unwrap_or(0) + l.len());
    }
    let neighbors = lists.iter().flatten().map(|p| p.0).collect();
    let model = lists.iter().flatten().map(|p| p.1).collect();
    (offsets, neighbors, model)
}

/// Per pair (i, j) of the CSR lists: whether j's list holds i.
pub fn mutual_pairs(offsets: &[usize], neighbors: &[u32]) -> Vec<bool> {
    (0..offsets.len().saturating_sub(1))
        .into_par_iter()
        .flat_map_iter(|i| {
            neighbors[offsets[i]..offsets[i + 1]].iter().map(move |&j| {
                let j = j as usize;
                neighbors[offsets[j]..offsets[j + 1]]
                    .binary_search(&(i as u32))
                    .is_ok()
            })
        })
        .collect()
}

/// Rebuilds the pair list at initialisation (step 0) and every `Search Frequency` steps, from
/// the positions at the start of the step (spec §6.2 step 2).
pub fn search_contact_pairs(
    settings: Option<Res<ContactSettings>>,
    time: Res<SimTime>,
    points: Res<PointData>,
    kin: Res<Kinematics>,
    bonds: Res<BondFamily>,
    mut pairs: ResMut<ContactPairs>,
) {
    let Some(settings) = settings else { return };
    let due = time.step == 0 || time.step.is_multiple_of(settings.search_frequency.max(1));
    if !due && !pairs.offsets.is_empty() {
        return;
    }
    let _timed = crate::timing::Phase::ContactSearch.start();
    let (offsets, neighbors, model) = search(&settings, &kin.current, &points.block, &bonds);
    pairs.mutual = mutual_pairs(&offsets, &neighbors);
    pairs.offsets = offsets;
    pairs.neighbors = neighbors;
    pairs.model = model;
    pairs.positions_at_search.clone_from(&kin.current);
    pairs.searched_at = time.step;
}

/// Warns once when points have moved far enough since the last search that a contact could
/// have been missed: two points each moving by half of r_s − r_c close the whole margin.
pub fn check_contact_margin(
    settings: Option<Res<ContactSettings>>,
    time: Res<SimTime>,
    kin: Res<Kinematics>,
    mut pairs: ResMut<ContactPairs>,
    mut status: ResMut<RunStatus>,
) {
    let Some(settings) = settings else { return };
    if pairs.warned || pairs.positions_at_search.len() != kin.current.len() {
        return;
    }
    let margin = settings.search_radius - settings.max_contact_radius();
    let moved = kin
        .current
        .par_iter()
        .zip(&pairs.positions_at_search)
        .map(|(a, b)| (*a - *b).length())
        .reduce(|| 0.0, f64::max);
    if 2.0 * moved > margin {
        pairs.warned = true;
        status.warnings.push(format!(
            "contact: at step {} a point has moved {moved:e} since the search at step {}, more than half the search margin (Search Radius − Contact Radius = {margin:e}); contacts may be missed: raise \"Search Radius\" or lower \"Search Frequency\"",
            time.step, pairs.searched_at
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Friction, ShortRangeForce};

    fn settings(interaction: Vec<Option<u16>>, n_blocks: usize) -> ContactSettings {
        ContactSettings {
            search_radius: 1.5,
            search_frequency: 1,
            models: vec![ShortRangeForce {
                name: "m".into(),
                contact_radius: 0.5,
                spring_constant: 1.0,
                friction: Friction::Constant(0.0),
            }],
            interaction,
            n_blocks,
        }
    }

    #[test]
    fn search_skips_reference_bonds_and_non_interacting_blocks() {
        // Four points on a line, 1 apart; 0–1 bonded; blocks 0, 0, 1, 1; only blocks 0–1 interact.
        let x: Vec<DVec3> = (0..4).map(|i| DVec3::X * i as f64).collect();
        let bonds = BondFamily::from_lists(&[vec![1], vec![0], vec![], vec![]], &x);
        let s = settings(vec![None, Some(0), Some(0), None], 2);
        let (offsets, neighbors, _) = search(&s, &x, &[0, 0, 1, 1], &bonds);
        let lists: Vec<&[u32]> = (0..4)
            .map(|i| &neighbors[offsets[i]..offsets[i + 1]])
            .collect();
        // 0: 1 bonded, 2 at distance 2 > 1.5; 1: 2; 2: 1 (3 is its own block); 3: none within 1.5 of block 0.
        assert_eq!(lists, vec![&[][..], &[2][..], &[1][..], &[][..]]);
    }
}
