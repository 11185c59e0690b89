//! The points a rank holds and what it exchanges each step (docs/MPI.md, "redundant two-layer
//! ghosts").
//!
//! A rank holds its owned points and two layers of ghosts:
//! * layer 1: every point that an owned point's force reads a bond force state of: the
//!   points of the owned points' families, and the owners of the bonds k → i that point in at
//!   an owned point i without i holding k (asymmetric families, `BondFamily::incoming`).
//!   Layer-1 points keep their whole family, so their force states (t_ji of the reverse bonds,
//!   θ_j, the damage of their bonds) are evaluated on this rank, redundantly, exactly as their
//!   owner evaluates them;
//! * layer 2: the points of the layer-1 families that are in neither of the above, held
//!   without a family, for their positions only.
//!
//! Points are numbered locally in ascending global order, so every per-point sum that adds
//! terms in global point order (the force gather of `systems::material`) adds the same terms in
//! the same order as the serial run, and a family keeps its (ascending) order.
//!
//! Everything here is a pure function of the global bond family and the owner array, so every
//! rank computes every rank's layers, and so its own send lists, without communicating.
use components::bonds::BondFamily;

/// The points one rank holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LocalPoints {
    /// The rank.
    pub rank: u32,
    /// Global index of every local point, ascending.
    pub global: Vec<u32>,
    /// Per local point: 0 owned, 1 ghost with its family, 2 ghost without.
    pub layer: Vec<u8>,
}

impl LocalPoints {
    /// The local index of global point `g`, if this rank holds it.
    pub fn local_of(&self, g: u32) -> Option<u32> {
        self.global.binary_search(&g).ok().map(|l| l as u32)
    }

    /// Local indices of the owned points, ascending.
    pub fn owned(&self) -> Vec<u32> {
        self.with_layer(0)
    }

    /// Local indices of the points of one layer.
    pub fn with_layer(&self, layer: u8) -> Vec<u32> {
        (0..self.global.len() as u32)
            .filter(|&l| self.layer[l as usize] == layer)
            .collect()
    }

    /// Whether local point `l` holds its family.
    pub fn has_family(&self, l: usize) -> bool {
        self.layer[l] <= 1
    }
}

/// What a rank sends and receives at every exchange, per partner rank in ascending rank order.
/// Both sides list the exchanged points in ascending global order, so the receiver's list
/// matches the sender's element by element.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ExchangePlan {
    /// (rank, local indices of owned points whose values go to that rank).
    pub sends: Vec<(u32, Vec<u32>)>,
    /// (rank, local indices of ghosts whose values come from that rank).
    pub receives: Vec<(u32, Vec<u32>)>,
}

impl ExchangePlan {
    /// Number of ghost values received per exchange.
    pub fn received(&self) -> usize {
        self.receives.iter().map(|(_, l)| l.len()).sum()
    }

    /// Number of values sent per exchange.
    pub fn sent(&self) -> usize {
        self.sends.iter().map(|(_, l)| l.len()).sum()
    }
}

/// The points of every rank, from the global families and the owner of each point.
pub fn local_points(bonds: &BondFamily, owner: &[u32], ranks: usize) -> Vec<LocalPoints> {
    layered_points(bonds, owner, ranks, 1)
}

/// [`local_points`] with `family_layers` ≥ 1 layers of ghosts that keep their families: the
/// families of layer-1 points are held too when `family_layers` is 2, for a damage model
/// that reads, for a bond, a state of the far end's family (`Critical Energy` reads the far
/// end's dilatation), so that layer-1 bond states come out as their owner's, or for a material
/// whose force states read the gradients of the far end's family (the bond-level
/// correspondence models, `run::distributed::bond_level`). The outermost
/// layer, without families, holds the remaining points of the last family layer's families.
pub fn layered_points(
    bonds: &BondFamily,
    owner: &[u32],
    ranks: usize,
    family_layers: usize,
) -> Vec<LocalPoints> {
    let n = owner.len();
    let mut owned_by: Vec<Vec<u32>> = vec![Vec::new(); ranks];
    for (i, &r) in owner.iter().enumerate() {
        owned_by[r as usize].push(i as u32);
    }
    // Per rank: a mark per global point would cost n per rank; a sorted, deduplicated list
    // costs the rank's own work only.
    let mut out = Vec::with_capacity(ranks);
    for (rank, owned) in owned_by.iter().enumerate() {
        let rank = rank as u32;
        let mut layer1: Vec<u32> = Vec::new();
        for &i in owned {
            let i = i as usize;
            layer1.extend_from_slice(&bonds.neighbors[bonds.range(i)]);
            layer1.extend(
                bonds
                    .incoming(i)
                    .iter()
                    .map(|&b| bonds.owner(b as usize) as u32),
            );
        }
        layer1.retain(|&j| owner[j as usize] != rank);
        layer1.sort_unstable();
        layer1.dedup();
        // Further layers with families: the rest of the last layer's families.
        let mut frontier = layer1.clone();
        for _ in 1..family_layers.max(1) {
            let mut next: Vec<u32> = frontier
                .iter()
                .flat_map(|&j| bonds.neighbors[bonds.range(j as usize)].iter().copied())
                .filter(|&k| owner[k as usize] != rank && layer1.binary_search(&k).is_err())
                .collect();
            next.sort_unstable();
            next.dedup();
            layer1.extend_from_slice(&next);
            layer1.sort_unstable();
            frontier = next;
        }
        let mut layer2: Vec<u32> = Vec::new();
        for &j in &frontier {
            layer2.extend_from_slice(&bonds.neighbors[bonds.range(j as usize)]);
        }
        layer2.retain(|&k| owner[k as usize] != rank && layer1.binary_search(&k).is_err());
        layer2.sort_unstable();
        layer2.dedup();
        let mut all: Vec<(u32, u8)> = owned
            .iter()
            .map(|&i| (i, 0))
            .chain(layer1.iter().map(|&j| (j, 1)))
            .chain(layer2.iter().map(|&k| (k, 2)))
            .collect();
        all.sort_unstable();
        debug_assert!(all.windows(2).all(|w| w[0].0 < w[1].0));
        debug_assert!(all.iter().all(|&(g, _)| (g as usize) < n));
        out.push(LocalPoints {
            rank,
            global: all.iter().map(|&(g, _)| g).collect(),
            layer: all.iter().map(|&(_, l)| l).collect(),
        });
    }
    out
}

/// The points every rank holds when only positions (and, for `Elastic`, θ and m) of other
/// points are read: the pair-force path (`systems::material::pair_force`), where an owned
/// point's force needs of a neighbour only its position, volume and per-point constants, and
/// no bond state of the neighbour's family. Each rank keeps its owned points with their
/// families and their families' other points as ghosts without a family (layer 2), so no
/// family is evaluated twice. Needs symmetric families (no incoming-only bonds), as the path
/// does.
pub fn neighbour_ghosts(bonds: &BondFamily, owner: &[u32], ranks: usize) -> Vec<LocalPoints> {
    let mut owned_by: Vec<Vec<u32>> = vec![Vec::new(); ranks];
    for (i, &r) in owner.iter().enumerate() {
        owned_by[r as usize].push(i as u32);
    }
    owned_by
        .iter()
        .enumerate()
        .map(|(rank, owned)| {
            let rank = rank as u32;
            let mut ghosts: Vec<u32> = owned
                .iter()
                .flat_map(|&i| bonds.neighbors[bonds.range(i as usize)].iter().copied())
                .filter(|&j| owner[j as usize] != rank)
                .collect();
            ghosts.sort_unstable();
            ghosts.dedup();
            let mut all: Vec<(u32, u8)> = owned
                .iter()
                .map(|&i| (i, 0))
                .chain(ghosts.iter().map(|&j| (j, 2)))
                .collect();
            all.sort_unstable();
            LocalPoints {
                rank,
                global: all.iter().map(|&(g, _)| g).collect(),
                layer: all.iter().map(|&(_, l)| l).collect(),
            }
        })
        .collect()
}

/// The exchange plan of `rank`: every ghost it holds comes from the ghost's owner; every owned
/// point that another rank holds as a ghost goes to it.
pub fn exchange_plan(all: &[LocalPoints], owner: &[u32], rank: u32) -> ExchangePlan {
    let me = &all[rank as usize];
    let mut plan = ExchangePlan::default();
    for other in all {
        if other.rank == rank {
            continue;
        }
        let receives: Vec<u32> = (0..me.global.len() as u32)
            .filter(|&l| {
                me.layer[l as usize] != 0 && owner[me.global[l as usize] as usize] == other.rank
            })
            .collect();
        if !receives.is_empty() {
            plan.receives.push((other.rank, receives));
        }
        let sends: Vec<u32> = other
            .global
            .iter()
            .zip(&other.layer)
            .filter(|&(&g, &layer)| layer != 0 && owner[g as usize] == rank)
            .map(|(&g, _)| {
                me.local_of(g)
                    .expect("invariant: a point this rank owns is one of its local points")
            })
            .collect();
        if !sends.is_empty() {
            plan.sends.push((other.rank, sends));
        }
    }
    plan
}

#[cfg(test)]
mod tests {
    use super::*;
    use components::DVec3;

    /// A bar of n points with a spacing of 1 and the given horizon (in spacings).
    fn bar(n: usize, reach: usize) -> BondFamily {
        let x: Vec<DVec3> = (0..n).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let lists: Vec<Vec<u32>> = (0..n)
            .map(|i| {
                (i.saturating_sub(reach)..(i + reach + 1).min(n))
                    .filter(|&j| j != i)
                    .map(|j| j as u32)
                    .collect()
            })
            .collect();
        BondFamily::from_lists(&lists, &x)
    }

    #[test]
    fn neighbour_ghosts_hold_one_layer_without_families() {
        // 12 points, horizon 2 spacings, ranks own 0..6 and 6..12: rank 0 reads 6 and 7.
        let bonds = bar(12, 2);
        let owner: Vec<u32> = (0..12).map(|i| u32::from(i >= 6)).collect();
        let all = neighbour_ghosts(&bonds, &owner, 2);
        assert_eq!(all[0].global, (0..8).collect::<Vec<u32>>());
        assert_eq!(all[0].layer, vec![0, 0, 0, 0, 0, 0, 2, 2]);
        assert!(!all[0].has_family(6));
        assert_eq!(all[1].global, (4..12).collect::<Vec<u32>>());
        assert_eq!(all[1].layer, vec![2, 2, 0, 0, 0, 0, 0, 0]);
        let plan = exchange_plan(&all, &owner, 0);
        assert_eq!(plan.receives, vec![(1, vec![6, 7])]);
        assert_eq!(plan.sends, vec![(1, vec![4, 5])]);
    }

    #[test]
    fn a_bar_split_in_two_holds_two_layers_of_ghosts() {
        // 12 points, horizon 2 spacings, ranks own 0..6 and 6..12.
        let bonds = bar(12, 2);
        let owner: Vec<u32> = (0..12).map(|i| u32::from(i >= 6)).collect();
        let all = local_points(&bonds, &owner, 2);
        assert_eq!(all[0].global, (0..10).collect::<Vec<u32>>());
        assert_eq!(all[0].layer, vec![0, 0, 0, 0, 0, 0, 1, 1, 2, 2]);
        assert_eq!(all[1].global, (2..12).collect::<Vec<u32>>());
        assert_eq!(all[1].layer, vec![2, 2, 1, 1, 0, 0, 0, 0, 0, 0]);
        let plan = exchange_plan(&all, &owner, 0);
        // Rank 0 receives globals 6..10 (locals 6..10) and sends globals 2..6 (locals 2..6).
        assert_eq!(plan.receives, vec![(1, vec![6, 7, 8, 9])]);
        assert_eq!(plan.sends, vec![(1, vec![2, 3, 4, 5])]);
        let plan1 = exchange_plan(&all, &owner, 1);
        assert_eq!(plan1.receives, vec![(0, vec![0, 1, 2, 3])]);
        assert_eq!(plan1.sends, vec![(0, vec![4, 5, 6, 7])]);
    }

    #[test]
    fn a_second_family_layer_holds_the_layer_1_families_points_with_their_families() {
        // As above, with two layers keeping families (Critical Energy): rank 0 holds 6..10
        // with families and 10, 11 without.
        let bonds = bar(12, 2);
        let owner: Vec<u32> = (0..12).map(|i| u32::from(i >= 6)).collect();
        let all = layered_points(&bonds, &owner, 2, 2);
        assert_eq!(all[0].global, (0..12).collect::<Vec<u32>>());
        assert_eq!(all[0].layer, vec![0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2]);
        assert_eq!(all[1].layer, vec![2, 2, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0]);
        assert_eq!(
            layered_points(&bonds, &owner, 2, 1),
            local_points(&bonds, &owner, 2)
        );
    }

    #[test]
    fn every_send_matches_a_receive_of_the_same_points() {
        let bonds = bar(40, 3);
        let owner: Vec<u32> = (0..40).map(|i| [0, 2, 1, 1, 0][i / 8]).collect();
        let all = local_points(&bonds, &owner, 3);
        let plans: Vec<ExchangePlan> = (0..3).map(|r| exchange_plan(&all, &owner, r)).collect();
        for (r, plan) in plans.iter().enumerate() {
            for (q, sends) in &plan.sends {
                let theirs = &plans[*q as usize]
                    .receives
                    .iter()
                    .find(|(p, _)| *p as usize == r)
                    .expect("a send has a matching receive")
                    .1;
                let sent: Vec<u32> = sends.iter().map(|&l| all[r].global[l as usize]).collect();
                let got: Vec<u32> = theirs
                    .iter()
                    .map(|&l| all[*q as usize].global[l as usize])
                    .collect();
                assert_eq!(sent, got, "rank {r} → rank {q}");
            }
            // Every ghost is received exactly once.
            let ghosts = all[r].layer.iter().filter(|&&l| l != 0).count();
            assert_eq!(plan.received(), ghosts);
        }
        // Every point is owned by exactly one rank.
        let mut owned: Vec<u32> = all
            .iter()
            .flat_map(|p| p.owned().into_iter().map(|l| p.global[l as usize]))
            .collect();
        owned.sort_unstable();
        assert_eq!(owned, (0..40).collect::<Vec<u32>>());
    }

    #[test]
    fn incoming_bonds_bring_their_owner_in_with_its_family() {
        // Point 0 sees 1 and 2; 1 sees 0; 2 sees nobody; 3 sees 2 (asymmetric families).
        let x: Vec<DVec3> = (0..4).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let bonds = BondFamily::from_lists(&[vec![1, 2], vec![0], vec![], vec![2]], &x);
        // Rank 1 owns point 2 alone; bonds 0 → 2 and 3 → 2 act on it.
        let owner = vec![0, 0, 1, 0];
        let all = local_points(&bonds, &owner, 2);
        assert_eq!(all[1].global, vec![0, 1, 2, 3]);
        assert_eq!(all[1].layer, vec![1, 2, 0, 1]);
        assert!(all[1].has_family(0) && !all[1].has_family(1));
    }
}
