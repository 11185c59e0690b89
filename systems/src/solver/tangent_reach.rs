//! The finite-difference tangent's pattern and colouring for owners whose bond force vectors
//! depend on their two-ring (the bond-associated correspondence models: T_b of bond o → j
//! reads F_o, F_j and the stress integral of o, i.e. the point gradients of every neighbour of
//! o, each built on that neighbour's family; Peridigm
//! `Peridigm_BondAssociatedCorrespondenceMaterial.cpp`).
//!
//! With D_o the points g_b of o's bonds depend on (o's family for a state-based owner, its
//! two-ring for a bond-associated one), row r of K couples to D_r and to D_o of every owner o
//! with r in its family; the colouring gives the points of every D_o distinct colours, so
//! perturbing one colour changes each g_b through one point of D_o, which
//! [`perturbed_in_two_ring`] finds.
use components::bonds::{BondFamily, NO_REVERSE};

use super::sparse::BlockPattern;

/// o, its neighbours and their neighbours.
fn push_two_ring(bonds: &BondFamily, o: usize, row: &mut Vec<u32>) {
    row.push(o as u32);
    for b in bonds.range(o) {
        let k = bonds.neighbors[b] as usize;
        row.push(k as u32);
        row.extend_from_slice(&bonds.neighbors[bonds.range(k)]);
    }
}

/// o and its neighbours.
fn push_family(bonds: &BondFamily, o: usize, row: &mut Vec<u32>) {
    row.push(o as u32);
    row.extend_from_slice(&bonds.neighbors[bonds.range(o)]);
}

/// D_o: the points owner o's bond force vectors depend on.
fn push_dependencies(
    bonds: &BondFamily,
    o: usize,
    two_ring: &[bool],
    state_based: &impl Fn(usize) -> bool,
    row: &mut Vec<u32>,
) {
    if two_ring[o] {
        push_two_ring(bonds, o, row);
    } else if state_based(o) {
        push_family(bonds, o, row);
    } else {
        row.push(o as u32);
    }
}

/// The block sparsity of K when the owners flagged in `two_ring` reach their two-ring (see
/// module docs); `state_based(o)` as in `tangent::pattern`.
pub fn pattern_with_two_ring(
    bonds: &BondFamily,
    two_ring: &[bool],
    state_based: impl Fn(usize) -> bool,
) -> BlockPattern {
    let n = bonds.n_points();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0);
    let mut cols: Vec<u32> = Vec::new();
    let mut row: Vec<u32> = Vec::new();
    for r in 0..n {
        row.clear();
        push_family(bonds, r, &mut row);
        if two_ring[r] {
            push_two_ring(bonds, r, &mut row);
        }
        for b in bonds.range(r) {
            if bonds.reverse[b] != NO_REVERSE {
                let o = bonds.neighbors[b] as usize;
                push_dependencies(bonds, o, two_ring, &state_based, &mut row);
            }
        }
        for &b in bonds.incoming(r) {
            let o = bonds.owner(b as usize);
            push_dependencies(bonds, o, two_ring, &state_based, &mut row);
        }
        row.sort_unstable();
        row.dedup();
        cols.extend_from_slice(&row);
        offsets.push(cols.len());
    }
    BlockPattern { offsets, cols }
}

/// Rows of conflicts for the colouring: row p holds every point q that shares some D_o with
/// p (so `colour_rows` keeps the points of every D_o apart). The owners o with p in D_o lie in
/// p's two-ring, or own one of the incoming bonds of p or of its neighbours; every D_o of those
/// candidates is taken, which can only add conflicts.
pub fn conflict_rows(bonds: &BondFamily, two_ring: &[bool]) -> BlockPattern {
    let n = bonds.n_points();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0);
    let mut cols: Vec<u32> = Vec::new();
    let mut owners: Vec<u32> = Vec::new();
    let mut row: Vec<u32> = Vec::new();
    for p in 0..n {
        owners.clear();
        push_two_ring(bonds, p, &mut owners);
        for &b in bonds.incoming(p) {
            owners.push(bonds.owner(b as usize) as u32);
        }
        for b in bonds.range(p) {
            let k = bonds.neighbors[b] as usize;
            for &bk in bonds.incoming(k) {
                owners.push(bonds.owner(bk as usize) as u32);
            }
        }
        owners.sort_unstable();
        owners.dedup();
        row.clear();
        for &o in &owners {
            push_dependencies(bonds, o as usize, two_ring, &|_| true, &mut row);
        }
        row.sort_unstable();
        row.dedup();
        cols.extend_from_slice(&row);
        offsets.push(cols.len());
    }
    BlockPattern { offsets, cols }
}

/// The point of colour `c` in o's two-ring (at most one, by the colouring), or `u32::MAX`.
pub fn perturbed_in_two_ring(bonds: &BondFamily, colours: &[u32], c: usize, o: usize) -> u32 {
    for b in bonds.range(o) {
        let k = bonds.neighbors[b] as usize;
        if colours[k] as usize == c {
            return k as u32;
        }
        if let Some(&q) = bonds.neighbors[bonds.range(k)]
            .iter()
            .find(|&&q| colours[q as usize] as usize == c)
        {
            return q;
        }
    }
    u32::MAX
}
