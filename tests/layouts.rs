//! Per-bond layouts (`--layout`, `systems::material::pair_force::compact`), end to end on
//! `tests/decks/determinism.yaml` (3456 points, fracture, a prescribed displacement, a body
//! force; LPS, and PMB by replacing the material), both with `Critical Stretch`:
//! - `compact` (the default) and `pair-force` write byte-identical Exodus files: damage updated
//!   in place, unit ω read from a slice of ones and no reverse index change no bit;
//! - `--layout peridigm-order` is `--peridigm-order`, byte for byte;
//! - the summary line names the layout taken; a model the path does not cover takes
//!   `peridigm-order` whatever is asked;
//! - restart states round-trip between layouts (the compact layout writes d^N = d^NP1 as the
//!   full layouts do, as f64 from its one byte per bond, and reads either);
//! - the compact layout holds one byte of damage per bond.
use std::path::Path;
use std::process::Command;

use peridigm::run::{Layout, Simulation};
use systems::schedule::VerletStep;

/// The binary under test.
const BIN: &str = env!("CARGO_BIN_EXE_peridigm");
/// The deck.
const DECK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/decks/determinism.yaml");

fn lps() -> String {
    std::fs::read_to_string(DECK).expect("deck reads")
}

fn pmb() -> String {
    lps()
        .replace(
            "Material Model: \"Elastic\"",
            "Material Model: \"Elastic Bond Based\"",
        )
        .replace("      Shear Modulus: 78.0e9\n", "")
}

/// Runs `deck` with `flags` in a fresh directory (outputs go to the current directory): the
/// summary line and the Exodus bytes.
fn run(deck: &str, flags: &[&str]) -> (String, Vec<u8>) {
    let dir = tempfile::tempdir().expect("temporary directory");
    std::fs::write(dir.path().join("deck.yaml"), deck).expect("deck written");
    let out = Command::new(BIN)
        .args(std::iter::once(&"deck.yaml").chain(flags))
        .current_dir(dir.path())
        .env("SOURCE_DATE_EPOCH", "0")
        .output()
        .expect("the binary starts");
    let said = String::from_utf8_lossy(&out.stdout).into_owned();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "peridigm {flags:?}: {said}{err}");
    let bytes = std::fs::read(dir.path().join("determinism.e")).expect("the output is written");
    (said, bytes)
}

fn layouts_agree(deck: &str, label: &str) {
    let (said_compact, compact) = run(deck, &[]);
    let (said_pair, pair) = run(deck, &["--layout", "pair-force"]);
    assert!(
        said_compact.contains("(pair-force evaluation), compact layout"),
        "{said_compact}"
    );
    assert!(said_pair.contains(", pair-force layout"), "{said_pair}");
    assert!(
        compact == pair,
        "{label}: compact and pair-force write the same bytes"
    );
    let (said_order, order) = run(deck, &["--layout", "peridigm-order"]);
    let (_, alias) = run(deck, &["--peridigm-order"]);
    assert!(
        said_order.contains("(Peridigm's force order), peridigm-order layout"),
        "{said_order}"
    );
    assert!(
        order == alias,
        "{label}: --peridigm-order is --layout peridigm-order"
    );
    assert!(
        order != compact,
        "{label}: the force orders round differently"
    );
}

#[test]
fn lps_layouts_write_the_same_bytes() {
    layouts_agree(&lps(), "LPS");
}

#[test]
fn pmb_layouts_write_the_same_bytes() {
    layouts_agree(&pmb(), "PMB");
}

/// A model the pair-force path does not cover runs in Peridigm's order whatever is asked, and
/// an unknown layout is a usage error (exit 2) listing the layouts.
#[test]
fn other_models_take_peridigm_order_and_unknown_layouts_are_refused() {
    let deck = lps().replace(
        "Material Model: \"Elastic\"",
        "Material Model: \"Elastic Plastic\"\n      Yield Stress: 1.0e12",
    );
    let (said, _) = run(&deck, &["--layout", "compact"]);
    assert!(said.contains("peridigm-order layout"), "{said}");
    let out = Command::new(BIN)
        .args([DECK, "--layout", "aos"])
        .output()
        .expect("the binary starts");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("compact") && stderr.contains("pair-force"),
        "{stderr}"
    );
}

/// `deck` prepared in `layout` and run for 40 steps (bonds break from about step 10).
fn stepped(deck: &str, layout: Layout) -> Simulation {
    let deck = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml")).expect("deck parses");
    let dir = tempfile::tempdir().expect("temporary directory");
    let mut sim = Simulation::prepare(&deck, dir.path(), dir.path()).expect("deck builds");
    sim.use_layout(layout);
    assert_eq!(sim.layout(), layout);
    sim.world_mut()
        .resource_mut::<components::time::SimTime>()
        .dt = 8.0e-5;
    for _ in 0..40 {
        sim.world_mut().run_schedule(VerletStep);
    }
    sim
}

/// A restart state captured in one layout restores into every other: the same damage and
/// kinematics, d^N = d^NP1, a zero force state where the layout keeps none, and the compact
/// layout's one byte of damage per bond (restored as bytes).
#[test]
fn restart_states_round_trip_between_layouts() {
    use components::bonds::{BondDamage, BondForces};
    let deck = lps();
    for from in Layout::ALL {
        let sim = stepped(&deck, from);
        let arrays = peridigm::restart::capture(sim.world());
        let held = sim.world().resource::<BondDamage>();
        assert_eq!(held.is_binary(), from == Layout::Compact, "{from:?}");
        let damage = held.np1_values().into_owned();
        assert!(damage.contains(&1.0), "{from:?}: bonds break");
        let get = |name: &str| &arrays.iter().find(|(n, _)| n == name).unwrap().1;
        assert_eq!(get("Bond_Damage_NP1"), &damage, "{from:?}: written as f64");
        assert_eq!(get("Bond_Damage_N"), &damage, "{from:?}: d^N = d^NP1");
        assert_eq!(get("Bond_Force_State").len(), damage.len());
        for to in Layout::ALL {
            let mut other = stepped(&deck, to);
            let forces_before = other.world().resource::<BondForces>().t.len();
            peridigm::restart::restore(other.world_mut(), &arrays).expect("restores");
            let d = other.world().resource::<BondDamage>();
            assert_eq!(d.np1_values().as_ref(), &damage[..], "{from:?} → {to:?}");
            assert_eq!(d.is_binary(), to == Layout::Compact, "{from:?} → {to:?}");
            let expected_n = if to == Layout::Compact {
                Vec::new()
            } else {
                damage.clone()
            };
            assert_eq!(d.n, expected_n, "{from:?} → {to:?}");
            assert_eq!(
                other.world().resource::<BondForces>().t.len(),
                forces_before,
                "{from:?} → {to:?}: the force state stays as the layout keeps it"
            );
            // The same state written again, but for the force state a pair-force layout
            // keeps none of (it writes zeros; every evaluation recomputes it).
            let zeros = vec![0.0; damage.len()];
            let expected: Vec<_> = arrays
                .iter()
                .map(|(name, v)| match name.as_str() {
                    "Bond_Force_State" if to != Layout::PeridigmOrder => {
                        (name.clone(), zeros.clone())
                    }
                    _ => (name.clone(), v.clone()),
                })
                .collect();
            assert!(
                peridigm::restart::capture(other.world()) == expected,
                "{from:?} → {to:?}"
            );
            // The restored run goes on in that layout: back in the pair-force layout, f64.
            other.use_layout(Layout::PairForce);
            let d = other.world().resource::<BondDamage>();
            assert_eq!((&d.np1, &d.n), (&damage, &damage), "{from:?} → {to:?}");
        }
    }
}

/// The compact layout holds d^NP1 as one byte per bond (capacities: what is allocated) and
/// no other damage array; a restart state with damage a byte cannot hold restores as f64,
/// every bit kept.
#[test]
fn compact_layout_holds_one_byte_of_damage_per_bond() {
    use components::bonds::{BondDamage, BondFamily};
    for deck in [lps(), pmb()] {
        let sim = stepped(&deck, Layout::Compact);
        let n_bonds = sim.world().resource::<BondFamily>().n_bonds();
        let d = sim.world().resource::<BondDamage>();
        assert!(d.binary.contains(&1), "bonds break");
        assert_eq!((d.n.capacity(), d.np1.capacity()), (0, 0));
        assert_eq!(d.binary.capacity(), n_bonds);
        assert_eq!(d.heap_bytes(), n_bonds, "one byte a bond");
        let mut arrays = peridigm::restart::capture(sim.world());
        for (name, values) in &mut arrays {
            if name.starts_with("Bond_Damage_") {
                values[7] = 0.25;
            }
        }
        let mut other = stepped(&deck, Layout::Compact);
        peridigm::restart::restore(other.world_mut(), &arrays).expect("restores");
        let d = other.world().resource::<BondDamage>();
        assert!(!d.is_binary() && d.np1[7] == 0.25);
        assert!(peridigm::restart::capture(other.world()) == arrays);
    }
}
