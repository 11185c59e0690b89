//! Results do not depend on the thread count: the same deck run by the `peridigm` binary on
//! 1 and on 2 threads gives bitwise-identical values of every output variable in every frame.
//!
//! The deck (`tests/decks/determinism.yaml`: 3456 points, LPS with Critical Stretch, Prescribed
//! Displacement, Body Force and Initial Velocity) breaks bonds, so damage, dilatation and the
//! force assembly all run their parallel paths on a changing bond state. Files are compared
//! through `read_exodus`, not byte for byte: their QA records hold the wall-clock time.
use std::path::Path;
use std::process::Command;

use peridigm::exodus::{ExodusFile, read_exodus};

/// The binary under test.
const BIN: &str = env!("CARGO_BIN_EXE_peridigm");
/// The deck.
const DECK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/decks/determinism.yaml");
/// Its `Output Filename` plus `.e`.
const OUTPUT: &str = "determinism.e";

/// Runs the deck with `--threads n` and `flags` into `dir` (also the working directory) and
/// reads the result.
fn run_with_threads(n: usize, flags: &[&str], dir: &Path) -> ExodusFile {
    let out = Command::new(BIN)
        .arg(DECK)
        .args(flags)
        .arg("--threads")
        .arg(n.to_string())
        .arg("-o")
        .arg(dir)
        .current_dir(dir)
        .output()
        .expect("the binary starts");
    assert!(
        out.status.success(),
        "peridigm --threads {n} failed ({}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    read_exodus(&dir.join(OUTPUT)).expect("the output reads back")
}

/// The first value of frames `0..frames` whose bits differ between `a(frame)` and
/// `b(frame)`, described, or `None`.
fn first_difference(
    what: &str,
    frames: usize,
    a: impl Fn(usize) -> Vec<f64>,
    b: impl Fn(usize) -> Vec<f64>,
) -> Option<String> {
    for s in 0..frames {
        let (va, vb) = (a(s), b(s));
        assert_eq!(va.len(), vb.len(), "{what}: lengths differ at frame {s}");
        if let Some(i) = (0..va.len()).find(|&i| va[i].to_bits() != vb[i].to_bits()) {
            return Some(format!(
                "{what}, frame {s}, entry {i}: {:e} vs {:e}",
                va[i], vb[i]
            ));
        }
    }
    None
}

/// (d) One thread and two threads give the same bits everywhere, on the pair-force path the
/// deck takes by default (`systems::material::pair_force`).
#[test]
fn determinism_one_and_two_threads_give_identical_bits() {
    one_and_two_threads_give_identical_bits(&[]);
}

/// (d) The same in Peridigm's force order.
#[test]
fn determinism_in_peridigm_order_one_and_two_threads_give_identical_bits() {
    one_and_two_threads_give_identical_bits(&["--peridigm-order"]);
}

fn one_and_two_threads_give_identical_bits(flags: &[&str]) {
    let (dir1, dir2) = (
        tempfile::tempdir().expect("temporary directory"),
        tempfile::tempdir().expect("temporary directory"),
    );
    let one = run_with_threads(1, flags, dir1.path());
    let two = run_with_threads(2, flags, dir2.path());

    // Same frames, mesh and variables.
    assert_eq!(
        one.times.iter().map(|t| t.to_bits()).collect::<Vec<_>>(),
        two.times.iter().map(|t| t.to_bits()).collect::<Vec<_>>(),
        "frame times"
    );
    // 200 steps written every 10: frames 0, 10, …, 200 (deck `Output Frequency: 10`).
    assert_eq!(one.num_steps(), 21, "frames written");
    assert_eq!(one.node_num_map, two.node_num_map, "node maps");
    assert_eq!(one.nodal_var_names, two.nodal_var_names, "nodal variables");
    assert_eq!(
        one.element_var_names, two.element_var_names,
        "element variables"
    );
    // 8 vectors × 3 + 13 scalars: every variable this build writes (deck `Output Variables`).
    assert_eq!(one.nodal_var_names.len(), 24, "{:?}", one.nodal_var_names);
    assert_eq!(
        one.element_var_names.len(),
        13,
        "{:?}",
        one.element_var_names
    );
    let coords = |f: &ExodusFile| -> Vec<f64> { f.coords.iter().flatten().copied().collect() };
    assert!(
        coords(&one)
            .iter()
            .zip(coords(&two))
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "coordinates"
    );

    let frames = one.num_steps();
    let mut differences = Vec::new();
    for (k, name) in one.nodal_var_names.iter().enumerate() {
        differences.extend(first_difference(
            name,
            frames,
            |s| one.nodal_var(s, k),
            |s| two.nodal_var(s, k),
        ));
    }
    for (k, name) in one.element_var_names.iter().enumerate() {
        // A `None` (block without the variable) reads as NaN with a fixed payload.
        let values = |f: &ExodusFile, s: usize| -> Vec<f64> {
            f.element_var(s, k)
                .into_iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect()
        };
        differences.extend(first_difference(
            name,
            frames,
            |s| values(&one, s),
            |s| values(&two, s),
        ));
    }
    assert!(
        differences.is_empty(),
        "1 and 2 threads differ:\n  {}",
        differences.join("\n  ")
    );

    // The comparison is not vacuous: bonds broke (damage > 0 somewhere in the last frame)
    // and the points moved.
    let damage = one.element_var_names.iter().position(|n| n == "Damage");
    let damage = one.element_var(frames - 1, damage.expect("Damage is written"));
    let broken = damage.iter().flatten().filter(|&&d| d > 0.0).count();
    println!(
        "{} frames, {} nodal and {} element variables identical; {broken} of {} points damaged",
        frames,
        one.nodal_var_names.len(),
        one.element_var_names.len(),
        damage.len()
    );
    assert!(
        broken > 0,
        "no bond broke: the deck does not exercise damage"
    );
}
