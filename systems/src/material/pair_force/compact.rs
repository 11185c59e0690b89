//! Per-bond layouts of a run (issues 24, 25) and the compact one of the pair-force path.
//!
//! Peridigm stores per directed bond: the neighbour (4 B), the reference length ζ (8 B), the
//! damage in states N and NP1 (16 B), the force state (8 B), and the influence weight ω (8 B);
//! this code adds the index of the reverse copy (4 B). The pair-force path (`super`) already
//! stores no force state. [`compact`] releases, once the path is chosen, what it never reads:
//!
//! - **d^N**: the path's damage test writes d^NP1 = 1 if s > s_c else d^N, bond by bond, reading
//!   d^N of the same bond just before; updated in place on one array it reads the same value
//!   (at the start of every step d^NP1 = d^N, as `accept_step` left them), and the end-of-step
//!   copy d^N ← d^NP1 becomes nothing to do. The DLR fork's `Adapt dt`, which abandons a step and
//!   redoes it from d^N, keeps it ([`keep_previous_damage`]).
//! - **ω** where every weight is exactly 1 (influence function `One`, Peridigm's default): the
//!   LPS kernels then read a slice of ones as long as the longest family, and ×1 is exact, so
//!   the bits do not change; outputs that read ω get the ones through
//!   [`crate::influence::BondInfluence::weights`].
//! - **the reverse index**, which the path reads only in its setup check
//!   ([`super::PairForcePlan::of_model`]: every bond has a reverse copy with equal damage and ω).
//! - **seven of d^NP1's eight bytes**: with d^N gone, d^NP1 is held as one byte per bond
//!   (`BondDamage::binary`, `components::binary_damage`). The path's damage is only ever 0 or
//!   1: a run starts intact (`BondDamage::intact`, 0.0), `Initial Damage` marks pre-cracked
//!   bonds 1.0 (`damage::initial_damage`), and the only damage model the path takes,
//!   `Critical Stretch` (`PairForcePlan::of_model`), writes 1.0 or keeps d^N
//!   (`bond_based::evaluate`, `lps::damage_and_dilatation`); nothing else on the path writes
//!   bond damage. [`compact`] checks it anyway (every value exactly 0.0 or 1.0) and keeps
//!   `f64` otherwise, as a restored restart state a byte cannot hold stays (`crate::restart`).
//!   The kernels read a byte as `f64::from(u8)`, exactly 0.0 or 1.0, so (1 − d) is the same
//!   `f64` and the bits do not change; outputs, restart files and the distributed gathers
//!   convert to `f64` at their boundary (`BondDamage::np1_values`).
//!
//! Per bond that leaves neighbour 4 + ζ 8 + damage 1 = 13 B (`benches/memory.rs`,
//! `docs/PERFORMANCE.md` "Memory per bond"). [`expand`] restores every array, for
//! `--layout pair-force` and `--layout peridigm-order`.
use bevy_ecs::prelude::*;
use components::bonds::{BondDamage, BondFamily, NO_REVERSE};

use super::PairForceEvaluation;
use crate::influence::BondInfluence;

/// The per-bond layout a run takes (`--layout`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Peridigm's order: force states stored, the reverse copy's state gathered.
    PeridigmOrder,
    /// The pair-force path with every per-bond array of Peridigm's order but the force state.
    PairForce,
    /// The pair-force path with d^N, unit ω and the reverse index released (the default where
    /// the path applies).
    Compact,
}

impl Layout {
    /// Every layout, in `--layout` order.
    pub const ALL: [Layout; 3] = [Layout::PeridigmOrder, Layout::PairForce, Layout::Compact];

    /// The name `--layout` takes and the run summary prints.
    pub fn name(self) -> &'static str {
        match self {
            Layout::PeridigmOrder => "peridigm-order",
            Layout::PairForce => "pair-force",
            Layout::Compact => "compact",
        }
    }

    /// The layout called `name`.
    pub fn from_name(name: &str) -> Option<Layout> {
        Layout::ALL.into_iter().find(|l| l.name() == name)
    }
}

/// What [`compact`] released; present in the world exactly when the run's layout is
/// [`Layout::Compact`].
#[derive(Resource, Debug, Clone, Default, PartialEq, Eq)]
pub struct CompactBonds {
    /// d^N released: damage is updated in place in `BondDamage::np1`.
    pub damage_in_place: bool,
    /// ω released (every weight was 1).
    pub unit_omega: bool,
    /// The reverse index released.
    pub no_reverse: bool,
    /// d^NP1 held as one byte per bond (`BondDamage::binary`).
    pub binary_damage: bool,
}

/// The layout `world` runs in.
pub fn layout_of(world: &World) -> Layout {
    let pair = super::takes_pair_forces(world);
    match (pair, world.contains_resource::<CompactBonds>()) {
        (false, _) => Layout::PeridigmOrder,
        (true, false) => Layout::PairForce,
        (true, true) => Layout::Compact,
    }
}

/// Releases what the pair-force path does not read (see the module docs). Nothing without
/// the path's plan in the world.
pub fn compact(world: &mut World) {
    if layout_of(world) != Layout::PairForce {
        return;
    }
    let longest = {
        let bonds = world.resource::<BondFamily>();
        (0..bonds.n_points())
            .map(|i| bonds.count(i))
            .max()
            .unwrap_or(0)
    };
    let unit_omega = world
        .resource::<BondInfluence>()
        .0
        .iter()
        .all(|&w| w == 1.0);
    if unit_omega {
        world.resource_mut::<BondInfluence>().0 = Vec::new();
        if let Some(plan) = world.resource_mut::<PairForceEvaluation>().0.as_mut() {
            plan.unit_omega = vec![1.0; longest];
        }
    }
    let binary_damage = {
        let damage = &mut *world.resource_mut::<BondDamage>();
        damage.n = Vec::new();
        // Always binary here (see the module docs); anything else stays f64, still exact.
        damage.make_binary()
    };
    world.resource_mut::<BondFamily>().reverse = Vec::new();
    world.insert_resource(CompactBonds {
        damage_in_place: true,
        unit_omega,
        no_reverse: true,
        binary_damage,
    });
}

/// Restores what [`compact`] released: d^NP1 as `f64`, d^N = d^NP1 (equal between steps),
/// ω = 1, and the reverse index found again in the (symmetric, sorted) families.
pub fn expand(world: &mut World) {
    let Some(released) = world.remove_resource::<CompactBonds>() else {
        return;
    };
    if released.damage_in_place {
        let damage = &mut *world.resource_mut::<BondDamage>();
        damage.make_real();
        damage.n = damage.np1.clone();
    }
    let n_bonds = world.resource::<BondFamily>().n_bonds();
    if released.unit_omega {
        world.resource_mut::<BondInfluence>().0 = vec![1.0; n_bonds];
        if let Some(plan) = world.resource_mut::<PairForceEvaluation>().0.as_mut() {
            plan.unit_omega = Vec::new();
        }
    }
    if released.no_reverse {
        let reverse = reverse_bonds(world.resource::<BondFamily>());
        world.resource_mut::<BondFamily>().reverse = reverse;
    }
}

/// Keeps d^N as a second array (a copy of d^NP1, both `f64` again) for a solver that may
/// abandon a step and redo it from d^N (the DLR fork's `Adapt dt`, `run/adaptive_verlet.rs`,
/// whose count of the bonds broken in a step reads both).
pub fn keep_previous_damage(world: &mut World) {
    if let Some(mut released) = world.get_resource_mut::<CompactBonds>()
        && std::mem::take(&mut released.damage_in_place)
    {
        released.binary_damage = false;
        let damage = &mut *world.resource_mut::<BondDamage>();
        damage.make_real();
        damage.n = damage.np1.clone();
    }
}

/// For bond i → j, the index of j → i in j's family (ascending, so a binary search), or
/// [`NO_REVERSE`].
fn reverse_bonds(bonds: &BondFamily) -> Vec<u32> {
    let mut reverse = vec![NO_REVERSE; bonds.n_bonds()];
    for i in 0..bonds.n_points() {
        for (b, &j) in bonds.range(i).zip(&bonds.neighbors[bonds.range(i)]) {
            let theirs = bonds.range(j as usize);
            if let Ok(k) = bonds.neighbors[theirs.clone()].binary_search(&(i as u32)) {
                reverse[b] = (theirs.start + k) as u32;
            }
        }
    }
    reverse
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::pair_force::test_lattice::{broken_every, lattice};
    use crate::material::pair_force::{PairForcePlan, PairLaw};

    fn world(omega: f64) -> World {
        let (_, bonds, _, _) = lattice(4, 1.2);
        let n = bonds.n_bonds();
        let d = broken_every(&bonds, 5);
        let mut world = World::new();
        world.insert_resource(BondDamage {
            n: d.clone(),
            np1: d,
            binary: Vec::new(),
        });
        world.insert_resource(BondInfluence(vec![omega; n]));
        world.insert_resource(bonds);
        world.insert_resource(PairForceEvaluation(Some(PairForcePlan {
            law: PairLaw::BondBased {
                micromodulus: Vec::new(),
            },
            critical_stretch: Some(super::super::CriticalStretches::uniform(0.01, 64)),
            unit_omega: Vec::new(),
            lanes: None,
        })));
        world
    }

    /// Compact releases d^N, unit ω and the reverse index; expand gives back the same arrays.
    #[test]
    fn compact_then_expand_restores_every_array() {
        let mut w = world(1.0);
        let (bonds, damage) = (
            w.resource::<BondFamily>().clone(),
            w.resource::<BondDamage>().clone(),
        );
        assert_eq!(layout_of(&w), Layout::PairForce);
        compact(&mut w);
        assert_eq!(layout_of(&w), Layout::Compact);
        let held = w.resource::<BondDamage>();
        assert!(
            held.n.is_empty() && held.np1.is_empty() && w.resource::<CompactBonds>().binary_damage
        );
        assert_eq!(held.heap_bytes(), bonds.n_bonds(), "one byte a bond");
        assert_eq!(held.np1_values().as_ref(), &damage.np1[..]);
        assert!(w.resource::<BondInfluence>().0.is_empty());
        assert!(w.resource::<BondFamily>().reverse.is_empty());
        let plan = w.resource::<PairForceEvaluation>().0.clone().unwrap();
        assert_eq!(
            plan.unit_omega,
            vec![1.0; 6],
            "ones as long as the longest family"
        );
        expand(&mut w);
        assert_eq!(layout_of(&w), Layout::PairForce);
        assert_eq!(w.resource::<BondFamily>().reverse, bonds.reverse);
        assert_eq!(w.resource::<BondDamage>().n, damage.n);
        assert_eq!(w.resource::<BondDamage>().np1, damage.np1);
        assert!(!w.resource::<BondDamage>().is_binary());
        assert_eq!(w.resource::<BondInfluence>().0, vec![1.0; bonds.n_bonds()]);
        // Weights other than 1 stay stored.
        let mut w = world(0.5);
        compact(&mut w);
        assert_eq!(w.resource::<BondInfluence>().0.len(), bonds.n_bonds());
        assert!(!w.resource::<CompactBonds>().unit_omega);
        // An adaptive step keeps d^N, both f64.
        keep_previous_damage(&mut w);
        assert_eq!(w.resource::<BondDamage>().n, damage.n);
        assert_eq!(w.resource::<BondDamage>().np1, damage.np1);
        let released = w.resource::<CompactBonds>();
        assert!(!released.damage_in_place && !released.binary_damage);
        // Damage a byte cannot hold stays f64 (exact whatever the damage).
        let mut w = world(1.0);
        w.resource_mut::<BondDamage>().np1[0] = 0.5;
        compact(&mut w);
        assert!(!w.resource::<CompactBonds>().binary_damage);
        assert_eq!(w.resource::<BondDamage>().np1[0], 0.5);
        // Peridigm's order (no plan) is left alone.
        let mut w = world(1.0);
        w.remove_resource::<PairForceEvaluation>();
        compact(&mut w);
        assert_eq!(layout_of(&w), Layout::PeridigmOrder);
        assert_eq!(w.resource::<BondFamily>().reverse, bonds.reverse);
    }

    #[test]
    fn names_round_trip() {
        for l in Layout::ALL {
            assert_eq!(Layout::from_name(l.name()), Some(l));
        }
        assert_eq!(Layout::from_name("aos"), None);
    }
}
