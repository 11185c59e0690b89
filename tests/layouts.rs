//! Per-bond layouts (`--layout`, `systems::material::pair_force::compact`), end to end on
//! `tests/decks/determinism.yaml` (3456 points, fracture, a prescribed displacement, a body
//! force; LPS, and PMB by replacing the material), both with `Critical Stretch`:
//! - `compact` (the default) and `pair-force` write byte-identical Exodus files: damage updated
//!   in place, unit ω read from a slice of ones and no reverse index change no bit;
//! - `--layout peridigm-order` is `--peridigm-order`, byte for byte;
//! - the summary line names the layout taken; a model the path does not cover takes
//!   `peridigm-order` whatever is asked;
//! - restart states round-trip between layouts (the compact layout writes d^N = d^NP1 as the
//!   full layouts do, and reads either).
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
/// kinematics, d^N = d^NP1, a zero force state where the layout keeps none.
#[test]
fn restart_states_round_trip_between_layouts() {
    use components::bonds::BondDamage;
    let deck = lps();
    for from in Layout::ALL {
        let sim = stepped(&deck, from);
        let arrays = peridigm::restart::capture(sim.world());
        let damage = sim.world().resource::<BondDamage>().np1.clone();
        assert!(damage.contains(&1.0), "{from:?}: bonds break");
        let get = |name: &str| &arrays.iter().find(|(n, _)| n == name).unwrap().1;
        assert_eq!(get("Bond_Damage_N"), &damage, "{from:?}: d^N = d^NP1");
        assert_eq!(get("Bond_Force_State").len(), damage.len());
        for to in Layout::ALL {
            let mut other = stepped(&deck, to);
            peridigm::restart::restore(other.world_mut(), &arrays).expect("restores");
            let d = other.world().resource::<BondDamage>();
            assert_eq!(d.np1, damage, "{from:?} → {to:?}");
            let expected_n = if to == Layout::Compact {
                Vec::new()
            } else {
                damage.clone()
            };
            assert_eq!(d.n, expected_n, "{from:?} → {to:?}");
            assert!(
                peridigm::restart::capture(other.world()) == arrays,
                "{from:?} → {to:?}"
            );
        }
    }
}
