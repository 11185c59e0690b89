//! Contact search: the pairs |y_j − y_i| ≤ r_s on current positions (inclusive, as the
//! neighbour search of spec §1.5), minus pairs bonded in the reference configuration and pairs
//! of blocks that do not interact (spec §5). Peridigm rebuilds this list at initialisation and
//! every `Search Frequency` steps and keeps it frozen between (`Peridigm_ContactManager.cpp`).
//!
//! A serial run never builds the whole list (issue 27): with r_s several horizons it holds
//! thousands of pairs per point, of which a handful touch. A search here records the positions
//! it is taken at ([`LastSearch`]); the force loops over the pairs near enough to touch that
//! the list *would* hold, found from the current positions and tested against the recorded
//! ones by exactly the list's tests (`super::active`), which is the same set in the same order.
//! [`search`] builds the whole list: a distributed run's ranks search as it does, and the tests
//! prove the two the same bits.
//!
//! Peridigm misses contact silently when points move farther than the search margin between
//! searches. Here the largest movement since the last search is checked every step: once two
//! points could have closed more than r_s − r_c between them, a warning says so.
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::BondFamily;
use components::point::Kinematics;
use components::time::SimTime;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;

use super::{ContactPairs, ContactSettings};
use crate::status::RunStatus;

/// Whether pair (i, j) is in the list of a search at positions `y`: |y_j − y_i|² ≤ r_s²,
/// blocks that interact, not bonded in the reference configuration. Gives the pair's model.
/// A point whose position is not finite lists nothing (its d² is NaN or ∞).
#[inline]
pub fn listed(
    settings: &ContactSettings,
    y: &[DVec3],
    block: &[u32],
    bonds: &BondFamily,
    i: usize,
    j: usize,
) -> Option<u16> {
    let r2 = settings.search_radius * settings.search_radius;
    let d2 = (y[j] - y[i]).length_squared();
    if i == j || d2.is_nan() || d2 > r2 {
        return None;
    }
    let m = settings.model_for(block[i], block[j])?;
    bonds.neighbors[bonds.range(i)]
        .binary_search(&(j as u32))
        .is_err()
        .then_some(m)
}

/// The pairs of point `i` within `reach` of it among the finite points `finite` (kd-tree
/// `tree` over their positions `y`) that `keep` gives a value for, ascending by the other
/// point (the list order every contact sum follows).
pub(crate) fn pairs_near<T: Ord>(
    tree: &ImmutableKdTree<f64, 3>,
    finite: &[u32],
    y: &[DVec3],
    i: usize,
    reach: f64,
    mut keep: impl FnMut(usize) -> Option<T>,
) -> Vec<(u32, T)> {
    let mut list = Vec::new();
    if !y[i].is_finite() {
        return list;
    }
    tree.query(&y[i].to_array())
        .within::<SquaredEuclidean<f64>>(reach * reach * (1.0 + 1e-9) + 1e-300)
        .unsorted()
        .visit(|r| {
            let j = finite[r.item as usize];
            if let Some(value) = keep(j as usize) {
                list.push((j, value));
            }
        });
    list.sort_unstable();
    list
}

/// A kd-tree over the finite positions of `y`, and their indices.
pub(crate) fn finite_tree(y: &[DVec3]) -> Option<(ImmutableKdTree<f64, 3>, Vec<u32>)> {
    let finite: Vec<u32> = (0..y.len() as u32)
        .filter(|&i| y[i as usize].is_finite())
        .collect();
    let coords: Vec<[f64; 3]> = finite.iter().map(|&i| y[i as usize].to_array()).collect();
    let tree = ImmutableKdTree::<f64, 3>::new_from_slice(&coords).ok()?;
    Some((tree, finite))
}

/// CSR pairs from per-point lists of (other point, (model, mutual)).
pub(crate) fn to_csr(lists: &[Vec<(u32, (u16, bool))>]) -> ContactPairs {
    let mut offsets = Vec::with_capacity(lists.len() + 1);
    offsets.push(0);
    for l in lists {
        offsets.push(offsets.last().copied().unwrap_or(0) + l.len());
    }
    let all = || lists.iter().flatten();
    ContactPairs {
        offsets,
        neighbors: all().map(|p| p.0).collect(),
        model: all().map(|p| p.1.0).collect(),
        mutual: all().map(|p| p.1.1).collect(),
    }
}

/// The whole pair list of a search at positions `y` (see the module docs), with per pair
/// whether the other point's list holds it too.
pub fn search(
    settings: &ContactSettings,
    y: &[DVec3],
    block: &[u32],
    bonds: &BondFamily,
) -> ContactPairs {
    let Some((tree, finite)) = finite_tree(y) else {
        return to_csr(&vec![Vec::new(); y.len()]);
    };
    let lists: Vec<_> = (0..y.len())
        .into_par_iter()
        .map(|i| {
            pairs_near(&tree, &finite, y, i, settings.search_radius, |j| {
                let m = listed(settings, y, block, bonds, i, j)?;
                let mutual = listed(settings, y, block, bonds, j, i).is_some();
                Some((m, mutual))
            })
        })
        .collect();
    to_csr(&lists)
}

/// The last contact search: the current positions it was taken at and its step (a resource
/// of a serial world; a distributed run's ranks keep their own).
#[derive(Resource, Debug, Default, Clone)]
pub struct LastSearch {
    /// Current positions at the search; empty before the first.
    pub positions: Vec<DVec3>,
    /// Step of the search.
    pub step: u64,
    /// Whether the margin warning was already given.
    pub warned: bool,
}

/// The contact search at initialisation (step 0) and every `Search Frequency` steps, on the
/// positions at the start of the step (spec §6.2 step 2): records them (see the module docs).
pub fn search_contact_pairs(
    settings: Option<Res<ContactSettings>>,
    time: Res<SimTime>,
    kin: Res<Kinematics>,
    mut last: ResMut<LastSearch>,
) {
    let Some(settings) = settings else { return };
    let due = time.step == 0 || time.step.is_multiple_of(settings.search_frequency.max(1));
    if !due && !last.positions.is_empty() {
        return;
    }
    let _timed = crate::timing::Phase::ContactSearch.start();
    let last = &mut *last;
    last.positions.clone_from(&kin.current);
    last.step = time.step;
}

/// Warns once when points have moved far enough since the last search that a contact could
/// have been missed: two points each moving by half of r_s − r_c close the whole margin.
pub fn check_contact_margin(
    settings: Option<Res<ContactSettings>>,
    time: Res<SimTime>,
    kin: Res<Kinematics>,
    mut last: ResMut<LastSearch>,
    mut status: ResMut<RunStatus>,
) {
    let Some(settings) = settings else { return };
    if last.warned || last.positions.len() != kin.current.len() {
        return;
    }
    let margin = settings.search_radius - settings.max_contact_radius();
    let moved = kin
        .current
        .par_iter()
        .zip(&last.positions)
        .map(|(a, b)| (*a - *b).length())
        .reduce(|| 0.0, f64::max);
    if 2.0 * moved > margin {
        last.warned = true;
        status.warnings.push(format!(
            "contact: at step {} a point has moved {moved:e} since the search at step {}, more than half the search margin (Search Radius − Contact Radius = {margin:e}); contacts may be missed: raise \"Search Radius\" or lower \"Search Frequency\"",
            time.step, last.step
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
        let pairs = search(&s, &x, &[0, 0, 1, 1], &bonds);
        let lists: Vec<&[u32]> = (0..4)
            .map(|i| &pairs.neighbors[pairs.offsets[i]..pairs.offsets[i + 1]])
            .collect();
        // 0: 1 bonded, 2 at distance 2 > 1.5; 1: 2; 2: 1 (3 is its own block); 3: none within 1.5 of block 0.
        assert_eq!(lists, vec![&[][..], &[2][..], &[1][..], &[][..]]);
    }
}
