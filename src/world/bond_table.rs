//! The bond family's CSR table built in parallel (issue 24): the same table as
//! [`BondFamily::from_lists`] (neighbours in family order, ζ, reverse bonds, incoming-only
//! bonds), bit for bit, in a fraction of the time and with the neighbour lists freed as soon
//! as they are copied.
//!
//! Peridigm builds its neighbourhood list once per discretization
//! (`src/io/pdneigh/NeighborhoodList.cxx`) and its reverse look-ups are per bond; nothing here
//! changes what a bond is, only how fast the table is filled. Each bond's entries are
//! computed from data the fill only reads, by one thread, so the table does not depend on how
//! the points are split between threads.
use components::bonds::{BondFamily, NO_REVERSE};
use glam::DVec3;
use rayon::prelude::*;
use systems::par::for_each_family_mut;

/// The bond family of the neighbour `lists` (each ascending) at the reference positions; the
/// lists are consumed, and freed once their entries are in the table.
pub fn bond_family(lists: Vec<Vec<u32>>, reference: &[DVec3]) -> BondFamily {
    let n = lists.len();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0);
    for l in &lists {
        offsets.push(offsets[offsets.len() - 1] + l.len());
    }
    let n_bonds = offsets[n];
    let mut neighbors = vec![0u32; n_bonds];
    let mut length = vec![0.0f64; n_bonds];
    let mut reverse = vec![NO_REVERSE; n_bonds];
    for_each_family_mut(&offsets, &mut neighbors, |i, family| {
        family.copy_from_slice(&lists[i]);
    });
    drop(lists);
    let (o, nb) = (&offsets, &neighbors);
    // The expression of `from_lists`, so ζ keeps its bits.
    for_each_family_mut(o, &mut length, |i, family| {
        for (z, &j) in family.iter_mut().zip(&nb[o[i]..o[i + 1]]) {
            *z = (reference[j as usize] - reference[i]).length();
        }
    });
    // Bond i → j is the k-th of i's family; where i and j have the same symmetric stencil (a
    // lattice away from its faces) j → i is the mirror entry, count − 1 − k, of j's family.
    // That one look is checked, and only a miss searches j's family: the binary searches were
    // the largest part of the setup (issue 24). The families hold no repeated entry, so the
    // result is the search's.
    for_each_family_mut(o, &mut reverse, |i, family| {
        let count = family.len();
        for (k, (r, &j)) in family.iter_mut().zip(&nb[o[i]..o[i + 1]]).enumerate() {
            let j = j as usize;
            let theirs = &nb[o[j]..o[j + 1]];
            let mirror = count - 1 - k;
            if theirs.get(mirror) == Some(&(i as u32)) {
                *r = (o[j] + mirror) as u32;
            } else if let Ok(m) = theirs.binary_search(&(i as u32)) {
                *r = (o[j] + m) as u32;
            }
        }
    });
    // Incoming-only bonds k → i (asymmetric families, different horizons), grouped by i in
    // ascending bond order, as `from_lists` pushes them. Symmetric families have none, and
    // this pass is then one parallel scan.
    let mut family = BondFamily {
        incoming_offsets: vec![0; n + 1],
        offsets,
        neighbors,
        length,
        reverse,
        ..BondFamily::default()
    };
    if family.reverse.par_iter().any(|&r| r == NO_REVERSE) {
        let f = &mut family;
        for (b, &r) in f.reverse.iter().enumerate() {
            if r == NO_REVERSE {
                f.incoming_offsets[f.neighbors[b] as usize + 1] += 1;
            }
        }
        for i in 0..n {
            f.incoming_offsets[i + 1] += f.incoming_offsets[i];
        }
        f.incoming_bonds = vec![0; f.incoming_offsets[n]];
        let mut next = f.incoming_offsets.clone();
        for (b, &r) in f.reverse.iter().enumerate() {
            if r == NO_REVERSE {
                let j = f.neighbors[b] as usize;
                f.incoming_bonds[next[j]] = b as u32;
                next[j] += 1;
            }
        }
    }
    family
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(a: &BondFamily, b: &BondFamily) {
        assert_eq!(a.offsets, b.offsets);
        assert_eq!(a.neighbors, b.neighbors);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.length), bits(&b.length));
        assert_eq!(a.reverse, b.reverse);
        assert_eq!(a.incoming_offsets, b.incoming_offsets);
        assert_eq!(a.incoming_bonds, b.incoming_bonds);
    }

    /// A jittered lattice with two horizons (so some families are asymmetric), more points
    /// than one task holds, against the serial reference, on 1 and 3 threads.
    #[test]
    fn matches_from_lists_bit_for_bit_with_asymmetric_families() {
        let mut x = Vec::new();
        for k in 0..12 {
            for j in 0..12 {
                for i in 0..12 {
                    let s = (i * 7 + j * 13 + k * 29) as f64;
                    x.push(DVec3::new(
                        i as f64 + 0.01 * s.sin(),
                        j as f64 + 0.01 * s.cos(),
                        k as f64,
                    ));
                }
            }
        }
        let horizon: Vec<f64> = (0..x.len())
            .map(|i| if i % 5 == 0 { 2.2 } else { 1.5 })
            .collect();
        let arrays: Vec<[f64; 3]> = x.iter().map(|p| p.to_array()).collect();
        let lists = crate::world::neighbors::neighbor_lists(&arrays, &horizon).unwrap();
        let reference = BondFamily::from_lists(&lists, &x);
        assert!(!reference.incoming_bonds.is_empty());
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let built = pool.install(|| bond_family(lists.clone(), &x));
            same(&built, &reference);
        }
    }

    #[test]
    fn symmetric_and_empty_families() {
        let x = [DVec3::ZERO, DVec3::X, 2.0 * DVec3::X, 5.0 * DVec3::X];
        let lists = vec![vec![1], vec![0, 2], vec![1], vec![]];
        same(
            &bond_family(lists.clone(), &x),
            &BondFamily::from_lists(&lists, &x),
        );
        let none = bond_family(Vec::new(), &[]);
        assert_eq!(none.offsets, vec![0]);
        assert_eq!(none.n_bonds(), 0);
    }
}
