//! The pairs of the contact list that can touch before the points move by a skin (issue 27).
//!
//! Peridigm's contact force visits every pair of the last search at every evaluation
//! (`Peridigm_ShortRangeForceContactModel.cpp`: `computeForce` loops over the search's
//! neighbour list and skips the pairs at distance ≥ r_c). The search radius r_s is usually
//! many contact radii (`disk_impact`: r_s = 0.01, r_c = 0.000775, so about 2,000 candidates per
//! touching pair), and the distance test of the far pairs is most of the contact force's time.
//!
//! Here the force loops over the pairs of the last search whose distance was under
//! r_c,max + skin (skin = r_c,max) when the sub-list was taken; the sub-list is taken again after
//! a search, and as soon as any point has moved by 0.45 skin since it was taken. A pair left out
//! was at d ≥ r_c,max + skin; its two points have since moved less than 0.9 skin together, so
//! d > r_c,max ≥ r_c and the full loop would skip it too. The kept pairs keep their order, and a
//! skipped pair adds nothing to a point's sum: the force densities are the same bits as the
//! full loop's (`tests`), on any thread count.
use components::DVec3;
use rayon::prelude::*;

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
    /// The kept pairs, CSR by point as the search's (`positions_at_search` unused).
    pub pairs: ContactPairs,
    /// Positions when the sub-list was taken; empty before the first.
    at: Vec<DVec3>,
    /// Per point, its kept pairs' indices in the search's list (scratch, kept between takes).
    kept: Vec<usize>,
    /// How many times the sub-list was taken (for tests and the bench).
    pub takes: u64,
}

impl ActivePairs {
    /// The pairs of `all` that can touch at positions `y`: the sub-list, taken again where
    /// `searched` (a new search since the last call) or points moved too far.
    pub fn refresh(
        &mut self,
        settings: &ContactSettings,
        all: &ContactPairs,
        y: &[DVec3],
        searched: bool,
    ) -> &ContactPairs {
        let skin = settings.max_contact_radius();
        let stale = searched
            || self.at.len() != y.len()
            || self.pairs.offsets.len() != all.offsets.len()
            || max_move(y, &self.at) >= MOVE_SHARE * skin;
        if stale {
            self.take(all, y, settings.max_contact_radius() + skin);
        }
        &self.pairs
    }

    /// Keeps the pairs of `all` at distance < `reach` at positions `y`, in their order.
    fn take(&mut self, all: &ContactPairs, y: &[DVec3], reach: f64) {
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
    use crate::contact::search::{mutual_pairs, search};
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

    /// Over 60 evaluations in which the upper body moves 0.03 a step into the lower (a search
    /// every 25): the sub-list's force densities are the full list's bits on 1 and 3 threads,
    /// contacts happen, and the sub-list is taken far less often than every evaluation.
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
                let mut all = ContactPairs::default();
                let mut active = ActivePairs::default();
                let (mut touching, mut out) = (0, Vec::new());
                for step in 0..60u32 {
                    let y: Vec<DVec3> = x
                        .iter()
                        .zip(&v)
                        .map(|(p, w)| *p + *w * (0.03 * f64::from(step)))
                        .collect();
                    let searched = step % 25 == 0;
                    if searched {
                        let (offsets, neighbors, model) = search(&settings, &y, &block, &bonds);
                        all.mutual = mutual_pairs(&offsets, &neighbors);
                        (all.offsets, all.neighbors, all.model) = (offsets, neighbors, model);
                    }
                    let mut full = vec![DVec3::ZERO; n];
                    contact_force_density(
                        &settings, &all, 0.0, &horizon, &volume, &y, &v, &mut full,
                    );
                    let near = active.refresh(&settings, &all, &y, searched);
                    assert!(near.neighbors.len() < all.neighbors.len() / 4);
                    let mut f = vec![DVec3::ZERO; n];
                    contact_force_density(&settings, near, 0.0, &horizon, &volume, &y, &v, &mut f);
                    assert_eq!(f, full, "step {step}: the same bits");
                    touching += f.iter().filter(|g| **g != DVec3::ZERO).count();
                    out.push(f);
                }
                (out, touching, active.takes)
            })
        };
        let (one, touching, takes) = run(1);
        assert!(touching > 500, "{touching} point-steps in contact");
        assert!((4..=30).contains(&takes), "{takes} takes");
        assert!(one == run(3).0, "independent of the thread count");
    }

    /// A point that jumps by more than the share of the skin forces a new take, so a pair left
    /// out at the last take still acts as soon as it touches.
    #[test]
    fn a_jump_past_the_skin_takes_the_sub_list_again() {
        let (settings, x, block, bonds, v) = two_bodies();
        let (offsets, neighbors, model) = search(&settings, &x, &block, &bonds);
        let all = ContactPairs {
            mutual: mutual_pairs(&offsets, &neighbors),
            offsets,
            neighbors,
            model,
            ..ContactPairs::default()
        };
        let mut active = ActivePairs::default();
        active.refresh(&settings, &all, &x, true);
        let mut y = x.clone();
        active.refresh(&settings, &all, &y, false);
        assert_eq!(active.takes, 1, "no move, no take");
        // Point 215 (top corner of the lower body) meets point 216 + 35 (above it, 1.3 away).
        let (i, j) = (215, 216 + 35);
        y[j] = y[i] + DVec3::new(0.0, 0.0, 0.5);
        let (horizon, volume) = (vec![1.5; x.len()], vec![1.0; x.len()]);
        let mut full = vec![DVec3::ZERO; x.len()];
        contact_force_density(&settings, &all, 0.0, &horizon, &volume, &y, &v, &mut full);
        let near = active.refresh(&settings, &all, &y, false);
        let mut f = vec![DVec3::ZERO; x.len()];
        contact_force_density(&settings, near, 0.0, &horizon, &volume, &y, &v, &mut f);
        assert_eq!(active.takes, 2);
        assert!(full[i] != DVec3::ZERO);
        assert_eq!(f, full);
    }
}
