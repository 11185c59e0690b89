//! The pairs of the contact list that can touch before the points move by a skin (issue 27).
//!
//! Peridigm's contact force visits every pair of the last search at every evaluation
//! (`Peridigm_ShortRangeForceContactModel.cpp`: `computeForce` loops over the search's
//! neighbour list and skips the pairs at distance ≥ r_c). The search radius r_s is usually
//! many contact radii (`disk_impact`: r_s = 0.01, r_c = 0.000775, so about 4,500 candidates
//! per point and a few that touch), and building that list and testing the far pairs' distance
//! was most of a contact run's time.
//!
//! Here the force loops over a sub-list: the pairs of the search's list whose distance was under
//! r_c,max + skin (skin = r_c,max) when the sub-list was taken. It is taken again after a search
//! and as soon as any point has moved by 0.45 skin since it was taken. A pair left out was at
//! d ≥ r_c,max + skin; its two points have since moved less than 0.9 skin together, so
//! d > r_c,max ≥ r_c and the full loop would skip it too. The kept pairs keep the list's
//! order, and a skipped pair adds nothing to a point's sum: the force densities are the same
//! bits as the full loop's (`tests`), on any thread count.
//!
//! The sub-list is taken either from the whole list ([`ActivePairs::refresh_from_list`], a
//! distributed run's ranks, which search as Peridigm does to know their contact ghosts) or,
//! in a serial run, without the whole list ([`ActivePairs::refresh_from_search`]): the pairs
//! within r_c,max + skin at the current positions, from a kd-tree of radius a few lattice
//! spacings, kept where the search's list holds them (`search::listed` at the positions the
//! search recorded: the list's own tests, so the same set, ascending as the list is).
use components::DVec3;
use components::bonds::BondFamily;
use rayon::prelude::*;

use super::search::{LastSearch, finite_tree, listed, pairs_near, to_csr};
use super::{ContactPairs, ContactSettings};
use crate::par;

/// The share of the skin a point may move before the sub-list is taken again: two points
/// closing by 0.45 skin each stay 0.1 skin (far above any rounding of the distances) outside
/// the contact radius.
const MOVE_SHARE: f64 = 0.45;

/// The sub-list of the pairs that can touch (see the module docs) and the positions it was
/// taken at.
#[derive(Debug, Default, Clone)]
pub struct ActivePairs {
    /// The kept pairs, CSR by point as the search's.
    pub pairs: ContactPairs,
    /// Positions when the sub-list was taken; empty before the first.
    at: Vec<DVec3>,
    /// Per point, its kept pairs' indices in the search's list (scratch, kept between takes).
    kept: Vec<usize>,
    /// How many times the sub-list was taken (for tests and the bench).
    pub takes: u64,
}

impl ActivePairs {
    /// Whether the sub-list must be taken again at positions `y`: after a search, before the
    /// first take, or once a point has moved by the share of the skin.
    fn stale(&self, settings: &ContactSettings, y: &[DVec3], searched: bool) -> bool {
        let skin = settings.max_contact_radius();
        searched
            || self.at.len() != y.len()
            // With no contact radius nothing ever touches, whatever moves.
            || (skin > 0.0 && max_move(y, &self.at) >= MOVE_SHARE * skin)
    }

    /// The pairs of the whole list `all` that can touch at positions `y`: the sub-list, taken
    /// again where `searched` (a new list since the last call) or points moved too far.
    pub fn refresh_from_list(
        &mut self,
        settings: &ContactSettings,
        all: &ContactPairs,
        y: &[DVec3],
        searched: bool,
    ) -> &ContactPairs {
        if self.stale(settings, y, searched) || self.pairs.offsets.len() != all.offsets.len() {
            self.take_from_list(all, y, 2.0 * settings.max_contact_radius());
        }
        &self.pairs
    }

    /// The pairs of the list of the search `last` that can touch at positions `y`, without
    /// that list (see the module docs): taken again where `searched` (a new search since the
    /// last call) or points moved too far.
    pub fn refresh_from_search(
        &mut self,
        settings: &ContactSettings,
        last: &LastSearch,
        y: &[DVec3],
        block: &[u32],
        bonds: &BondFamily,
        searched: bool,
    ) -> &ContactPairs {
        if self.stale(settings, y, searched) {
            let reach = 2.0 * settings.max_contact_radius();
            let at = &last.positions;
            let lists: Vec<_> = match finite_tree(y) {
                Some((tree, finite)) => (0..y.len())
                    .into_par_iter()
                    .map(|i| {
                        pairs_near(&tree, &finite, y, i, reach, |j| {
                            let m = listed(settings, at, block, bonds, i, j)?;
                            let mutual = listed(settings, at, block, bonds, j, i).is_some();
                            Some((m, mutual))
                        })
                    })
                    .collect(),
                None => vec![Vec::new(); y.len()],
            };
            self.pairs = to_csr(&lists);
            self.taken_at(y);
        }
        &self.pairs
    }

    /// Keeps the pairs of `all` at distance < `reach` at positions `y`, in their order.
    fn take_from_list(&mut self, all: &ContactPairs, y: &[DVec3], reach: f64) {
        let n = all.offsets.len().saturating_sub(1);
        let near = |i: usize, p: usize| {
            let d = (y[all.neighbors[p] as usize] - y[i]).length();
            // NaN distances never touch (the force skips them); keep them all the same.
            d < reach || d.is_nan()
        };
        let offsets = &mut self.pairs.offsets;
        offsets.clear();
        offsets.resize(n + 1, 0);
        par::fill_per_point(&mut offsets[1..], |i| {
            (all.offsets[i]..all.offsets[i + 1])
                .filter(|&p| near(i, p))
                .count()
        });
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        self.kept.clear();
        self.kept.resize(offsets[n], 0);
        par::for_each_family_mut(offsets, &mut self.kept, |i, kept| {
            let mine = (all.offsets[i]..all.offsets[i + 1]).filter(|&p| near(i, p));
            for (slot, p) in kept.iter_mut().zip(mine) {
                *slot = p;
            }
        });
        let kept = &self.kept;
        self.pairs.neighbors.clear();
        self.pairs
            .neighbors
            .extend(kept.iter().map(|&p| all.neighbors[p]));
        self.pairs.model.clear();
        self.pairs.model.extend(kept.iter().map(|&p| all.model[p]));
        self.pairs.mutual.clear();
        self.pairs
            .mutual
            .extend(kept.iter().map(|&p| all.mutual[p]));
        self.taken_at(y);
    }

    fn taken_at(&mut self, y: &[DVec3]) {
        self.at.clear();
        self.at.extend_from_slice(y);
        self.takes += 1;
    }
}

/// The largest |y_i − at_i| (∞ where one is not finite, so that NaN never passes the test).
fn max_move(y: &[DVec3], at: &[DVec3]) -> f64 {
    y.par_iter()
        .zip(at)
        .map(|(a, b)| {
            let d = (*a - *b).length();
            if d.is_nan() { f64::INFINITY } else { d }
        })
        .reduce(|| 0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::search::search;
    use crate::contact::short_range_force::contact_force_density;
    use crate::contact::{Friction, ShortRangeForce};
    use components::bonds::BondFamily;

    /// Two 6³ lattices of spacing 1 (blocks 0 and 1), the second above the first and moving
    /// down through it; r_s = 4, r_c = 0.6 with friction, no reference bonds.
    fn two_bodies() -> (
        ContactSettings,
        Vec<DVec3>,
        Vec<u32>,
        BondFamily,
        Vec<DVec3>,
    ) {
        let mut x = Vec::new();
        let mut block = Vec::new();
        for b in 0..2u32 {
            for k in 0..6 {
                for j in 0..6 {
                    for i in 0..6 {
                        // A small irrational offset so that no two distances tie.
                        let p = DVec3::new(i as f64, j as f64, k as f64)
                            + DVec3::new(0.013, 0.007, 0.011) * f64::from(b)
                            + DVec3::new(0.0, 0.0, 6.3) * f64::from(b);
                        x.push(p);
                        block.push(b);
                    }
                }
            }
        }
        let v: Vec<DVec3> = block
            .iter()
            .enumerate()
            .map(|(i, &b)| DVec3::new(0.01 * (i % 3) as f64, 0.0, -(f64::from(b))))
            .collect();
        let bonds = BondFamily::from_lists(&vec![Vec::new(); x.len()], &x);
        let settings = ContactSettings {
            search_radius: 4.0,
            search_frequency: 100,
            models: vec![ShortRangeForce {
                name: "m".into(),
                contact_radius: 0.6,
                spring_constant: 1.0,
                friction: Friction::Constant(0.3),
            }],
            interaction: vec![Some(0); 4],
            n_blocks: 2,
        };
        (settings, x, block, bonds, v)
    }

    /// The whole list of a search at `y` and that search's record.
    fn searched(
        settings: &ContactSettings,
        y: &[DVec3],
        block: &[u32],
        bonds: &BondFamily,
    ) -> (ContactPairs, LastSearch) {
        let last = LastSearch {
            positions: y.to_vec(),
            ..LastSearch::default()
        };
        (search(settings, y, block, bonds), last)
    }

    /// Over 60 evaluations in which the upper body moves 0.03 a step into the lower (a search
    /// every 25): the sub-lists' force densities, taken from the whole list and from the
    /// search's record, are the whole list's bits on 1 and 3 threads, contacts happen, and the
    /// sub-lists are taken far less often than every evaluation.
    #[test]
    fn the_pairs_that_can_touch_give_the_full_lists_bits() {
        let (settings, x, block, bonds, v) = two_bodies();
        let (n, horizon, volume) = (x.len(), vec![1.5; x.len()], vec![1.0; x.len()]);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let (mut all, mut last) = (ContactPairs::default(), LastSearch::default());
                let (mut from_list, mut from_search) =
                    (ActivePairs::default(), ActivePairs::default());
                let (mut touching, mut out) = (0, Vec::new());
                for step in 0..60u32 {
                    let y: Vec<DVec3> = x
                        .iter()
                        .zip(&v)
                        .map(|(p, w)| *p + *w * (0.03 * f64::from(step)))
                        .collect();
                    let is_search = step % 25 == 0;
                    if is_search {
                        (all, last) = searched(&settings, &y, &block, &bonds);
                    }
                    let force = |pairs: &ContactPairs| {
                        let mut f = vec![DVec3::ZERO; n];
                        contact_force_density(
                            &settings, pairs, 0.0, &horizon, &volume, &y, &v, &mut f,
                        );
                        f
                    };
                    let full = force(&all);
                    let near = from_list.refresh_from_list(&settings, &all, &y, is_search);
                    assert!(near.neighbors.len() < all.neighbors.len() / 4);
                    assert_eq!(
                        force(near),
                        full,
                        "step {step}: from the list, the same bits"
                    );
                    let near = from_search
                        .refresh_from_search(&settings, &last, &y, &block, &bonds, is_search);
                    let f = force(near);
                    assert_eq!(f, full, "step {step}: from the search, the same bits");
                    touching += f.iter().filter(|g| **g != DVec3::ZERO).count();
                    out.push(f);
                }
                (out, touching, from_list.takes, from_search.takes)
            })
        };
        let (one, touching, takes, takes_from_search) = run(1);
        assert!(touching > 500, "{touching} point-steps in contact");
        assert!((4..=30).contains(&takes), "{takes} takes");
        assert_eq!(takes_from_search, takes);
        assert!(one == run(3).0, "independent of the thread count");
    }

    /// Families that are not symmetric (j bonded to i, i not to j) and blocks that do not
    /// interact: the sub-list from the search's record holds the pairs, models and mutual flags
    /// of the whole list's pairs that are near.
    #[test]
    fn the_sub_list_from_the_search_keeps_the_lists_asymmetric_pairs() {
        let (mut settings, x, block, _, _) = two_bodies();
        settings.n_blocks = 3;
        settings.interaction = vec![
            Some(0),
            Some(0),
            None,
            Some(0),
            Some(0),
            None,
            None,
            None,
            None,
        ];
        // Points at the two bodies' interface, 0.3 apart, block 2 never interacts.
        let mut y = x.clone();
        let (i, j) = (215, 216 + 35);
        y[j] = y[i] + DVec3::new(0.0, 0.0, 0.3);
        let mut lists = vec![Vec::new(); x.len()];
        lists[j] = vec![i as u32];
        let bonds = BondFamily::from_lists(&lists, &x);
        let mut block = block.clone();
        block[214] = 2;
        let (all, last) = searched(&settings, &y, &block, &bonds);
        let mut active = ActivePairs::default();
        let near = active.refresh_from_search(&settings, &last, &y, &block, &bonds, true);
        let row = |p: &ContactPairs, k: usize| {
            (p.offsets[k]..p.offsets[k + 1])
                .map(|q| (p.neighbors[q], p.model[q], p.mutual[q]))
                .collect::<Vec<_>>()
        };
        // i lists j (j is not in i's family), j's list holds no i (bonded), so not mutual.
        assert!(row(near, i).contains(&(j as u32, 0, false)));
        assert!(row(&all, i).contains(&(j as u32, 0, false)));
        assert!(row(near, j).iter().all(|p| p.0 != i as u32));
        assert!(
            row(near, i).iter().any(|p| p.2),
            "lattice neighbours are mutual"
        );
        assert!(row(near, 214).is_empty() && row(&all, 214).is_empty());
        for k in 0..x.len() {
            let whole: Vec<_> = row(&all, k)
                .into_iter()
                .filter(|&(o, _, _)| (y[o as usize] - y[k]).length() < 1.2)
                .collect();
            assert_eq!(row(near, k), whole, "point {k}");
        }
    }

    /// A point that jumps by more than the share of the skin forces a new take, so a pair left
    /// out at the last take still acts as soon as it touches.
    #[test]
    fn a_jump_past_the_skin_takes_the_sub_list_again() {
        let (settings, x, block, bonds, v) = two_bodies();
        let (all, last) = searched(&settings, &x, &block, &bonds);
        let (mut from_list, mut from_search) = (ActivePairs::default(), ActivePairs::default());
        from_list.refresh_from_list(&settings, &all, &x, true);
        from_search.refresh_from_search(&settings, &last, &x, &block, &bonds, true);
        let mut y = x.clone();
        from_list.refresh_from_list(&settings, &all, &y, false);
        from_search.refresh_from_search(&settings, &last, &y, &block, &bonds, false);
        assert_eq!(
            (from_list.takes, from_search.takes),
            (1, 1),
            "no move, no take"
        );
        // Point 215 (top corner of the lower body) meets point 216 + 35 (above it, 1.3 away).
        let (i, j) = (215, 216 + 35);
        y[j] = y[i] + DVec3::new(0.0, 0.0, 0.5);
        let (horizon, volume) = (vec![1.5; x.len()], vec![1.0; x.len()]);
        let force = |pairs: &ContactPairs| {
            let mut f = vec![DVec3::ZERO; x.len()];
            contact_force_density(&settings, pairs, 0.0, &horizon, &volume, &y, &v, &mut f);
            f
        };
        let full = force(&all);
        assert!(full[i] != DVec3::ZERO);
        assert_eq!(
            force(from_list.refresh_from_list(&settings, &all, &y, false)),
            full
        );
        let near = from_search.refresh_from_search(&settings, &last, &y, &block, &bonds, false);
        assert_eq!(force(near), full);
        assert_eq!((from_list.takes, from_search.takes), (2, 2));
    }
}
