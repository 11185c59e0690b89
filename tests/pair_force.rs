//! The pair-force path (`systems::material::pair_force`) against Peridigm's order, end to end:
//! `tests/decks/determinism.yaml` (3456 points, fracture from a velocity jump, a prescribed
//! displacement, a body force) run by the binary with and without `--peridigm-order`, as LPS
//! (`Elastic`) and as PMB (`Elastic Bond Based`), both with `Critical Stretch`.
//!
//! The two paths round the force densities differently (≈ 1e-15 relative per evaluation), so
//! over 200 steps of fracture a bond near its critical stretch can break a step earlier or later
//! and move the rounding difference into a physical one near it. What is asserted, with the
//! figures measured when the test was written:
//! - the summary line names the path each run took;
//! - in frame 2 the displacements agree to rounding: max |Δu| / max |u| measured 3.4e-15 (LPS)
//!   and 2.7e-15 (PMB), asserted ≤ 1e-12;
//! - over all 21 frames: measured 6.3e-14 (LPS) and 8.5e-14 (PMB), asserted ≤ 1e-9, which
//!   leaves room for a bond that breaks a step apart;
//! - `Damage` of the last frame (62.5 % of the points damaged): measured identical at every
//!   point, asserted to differ at no more than 0.5 % of them.
use std::path::Path;
use std::process::Command;

use peridigm::exodus::{ExodusFile, read_exodus};

/// The binary under test.
const BIN: &str = env!("CARGO_BIN_EXE_peridigm");
/// The deck.
const DECK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/decks/determinism.yaml");

/// Writes `deck` into `dir`, runs it there (with `flags`), and returns the summary line and
/// the result.
fn run(deck: &str, dir: &Path, flags: &[&str]) -> (String, ExodusFile) {
    let stdout = run_named(deck, dir, flags);
    let file = read_exodus(&dir.join("determinism.e")).expect("the output reads back");
    (stdout, file)
}

/// Displacement magnitudes |u| of every node in frame `s`.
fn displacements(f: &ExodusFile, s: usize) -> Vec<[f64; 3]> {
    let k = |name: &str| {
        f.nodal_var_names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("{name} is written"))
    };
    let (x, y, z) = (
        f.nodal_var(s, k("DisplacementX")),
        f.nodal_var(s, k("DisplacementY")),
        f.nodal_var(s, k("DisplacementZ")),
    );
    (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect()
}

/// max over nodes of |u_a − u_b| in frame `s`, over max |u_b| over all frames.
fn relative_difference(a: &ExodusFile, b: &ExodusFile, s: usize) -> f64 {
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let scale = (0..b.num_steps())
        .flat_map(|t| displacements(b, t))
        .map(norm)
        .fold(0.0, f64::max);
    let (ua, ub) = (displacements(a, s), displacements(b, s));
    ua.iter()
        .zip(&ub)
        .map(|(p, q)| norm([p[0] - q[0], p[1] - q[1], p[2] - q[2]]))
        .fold(0.0, f64::max)
        / scale
}

/// Fraction of points whose `Damage` differs between `a` and `b` in the last frame.
fn damage_mismatch(a: &ExodusFile, b: &ExodusFile) -> (f64, f64) {
    let k = a
        .element_var_names
        .iter()
        .position(|n| n == "Damage")
        .expect("Damage is written");
    let last = a.num_steps() - 1;
    let (da, db) = (a.element_var(last, k), b.element_var(last, k));
    let differ = da.iter().zip(&db).filter(|(p, q)| p != q).count();
    let damaged = db.iter().filter(|d| d.unwrap_or(0.0) > 0.0).count();
    (
        differ as f64 / da.len() as f64,
        damaged as f64 / db.len() as f64,
    )
}

/// Runs `deck` both ways and checks the agreement described in the module docs.
fn compare_paths(deck: &str, label: &str) {
    let (dir_pair, dir_order) = (
        tempfile::tempdir().expect("temporary directory"),
        tempfile::tempdir().expect("temporary directory"),
    );
    let (said_pair, pair) = run(deck, dir_pair.path(), &[]);
    let (said_order, order) = run(deck, dir_order.path(), &["--peridigm-order"]);
    assert!(said_pair.contains("(pair-force evaluation)"), "{said_pair}");
    assert!(
        said_order.contains("(Peridigm's force order)"),
        "{said_order}"
    );
    assert_eq!(pair.num_steps(), order.num_steps());
    let early = relative_difference(&pair, &order, 2);
    let whole = (0..pair.num_steps())
        .map(|s| relative_difference(&pair, &order, s))
        .fold(0.0, f64::max);
    let (mismatch, damaged) = damage_mismatch(&pair, &order);
    eprintln!(
        "{label}: frame 2 max |Δu| / max |u| = {early:.3e}, whole run {whole:.3e}; Damage differs \
         at {:.2} % of the points ({:.1} % damaged)",
        100.0 * mismatch,
        100.0 * damaged
    );
    assert!(damaged > 0.2, "the run breaks bonds: {damaged}");
    assert!(
        early <= 1e-12,
        "{label}: early frames agree to rounding: {early:e}"
    );
    assert!(whole <= 1e-9, "{label}: the runs agree: {whole:e}");
    assert!(mismatch <= 0.005, "{label}: damage agrees: {mismatch}");
}

#[test]
fn lps_with_critical_stretch_agrees_with_peridigm_order() {
    let deck = std::fs::read_to_string(DECK).expect("deck reads");
    compare_paths(&deck, "LPS");
}

#[test]
fn pmb_with_critical_stretch_agrees_with_peridigm_order() {
    let deck = pmb_deck();
    assert!(deck.contains("Elastic Bond Based") && !deck.contains("Shear Modulus"));
    compare_paths(&deck, "PMB");
}

/// A model the path does not cover runs in Peridigm's order without being asked.
#[test]
fn other_models_take_peridigm_order() {
    let deck = std::fs::read_to_string(DECK).expect("deck reads").replace(
        "Material Model: \"Elastic\"",
        "Material Model: \"Elastic Plastic\"\n      Yield Stress: 1.0e12",
    );
    let dir = tempfile::tempdir().expect("temporary directory");
    let (said, _) = run(&deck, dir.path(), &[]);
    assert!(said.contains("(Peridigm's force order)"), "{said}");
}

/// The lane kernels (the default, `systems::material::pair_force::simd`) against
/// `--scalar-kernels` on the same deck: the summation order of each point differs, so the
/// files differ, but frame 2 agrees to rounding (≤ 1e-12, as above) and the last frame's
/// `Damage` (bonds breaking) is asserted the same at every point.
fn compare_kernels(deck: &str, label: &str) {
    let (dir_lanes, dir_scalar) = (
        tempfile::tempdir().expect("temporary directory"),
        tempfile::tempdir().expect("temporary directory"),
    );
    let (_, lanes) = run(deck, dir_lanes.path(), &[]);
    let (said, scalar) = run(deck, dir_scalar.path(), &["--scalar-kernels"]);
    assert!(said.contains("(pair-force evaluation)"), "{said}");
    let early = relative_difference(&lanes, &scalar, 2);
    let whole = (0..lanes.num_steps())
        .map(|s| relative_difference(&lanes, &scalar, s))
        .fold(0.0, f64::max);
    let (mismatch, damaged) = damage_mismatch(&lanes, &scalar);
    eprintln!("{label} lanes vs scalar: frame 2 {early:.3e}, whole run {whole:.3e}");
    assert!(damaged > 0.2, "the run breaks bonds: {damaged}");
    assert!(early > 0.0, "{label}: the lanes reorder the sums");
    assert!(
        early <= 1e-12,
        "{label}: frame 2 agrees to rounding: {early:e}"
    );
    assert_eq!(mismatch, 0.0, "{label}: the same damage");
}

#[test]
fn lps_lane_kernels_agree_with_the_scalar_kernels() {
    let deck = std::fs::read_to_string(DECK).expect("deck reads");
    compare_kernels(&deck, "LPS");
}

#[test]
fn pmb_lane_kernels_agree_with_the_scalar_kernels() {
    compare_kernels(&pmb_deck(), "PMB");
}

/// The deck as `Elastic Bond Based` (no shear modulus).
fn pmb_deck() -> String {
    std::fs::read_to_string(DECK)
        .expect("deck reads")
        .replace(
            "Material Model: \"Elastic\"",
            "Material Model: \"Elastic Bond Based\"",
        )
        .replace("      Shear Modulus: 78.0e9\n", "")
}

/// The sequence deck with its solvers.
fn sequence_deck(solvers: &str) -> String {
    let deck = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/sequence_pair_force.yaml"
    ))
    .expect("deck reads");
    deck.replace("SOLVERS\n", solvers)
}

/// QuasiStatic to t = 1 (2 load steps), then 40 Verlet steps.
const QS_THEN_VERLET: &str = "  Solver1:
    Initial Time: 0.0
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 2
      Absolute Tolerance: 1.0
      Maximum Solver Iterations: 100
  Solver2:
    Initial Time: 1.0
    Final Time: 1.004
    Verlet:
      Safety Factor: 0.5
";

/// Runs the sequence deck both ways; the results and the summary lines.
fn sequence_runs(solvers: &str) -> (ExodusFile, ExodusFile, String, String) {
    let deck = sequence_deck(solvers);
    let (dir_pair, dir_order) = (
        tempfile::tempdir().expect("temporary directory"),
        tempfile::tempdir().expect("temporary directory"),
    );
    let read = |dir: &Path| read_exodus(&dir.join("sequence.e")).expect("the output reads back");
    let said_pair = run_named(&deck, dir_pair.path(), &[]);
    let said_order = run_named(&deck, dir_order.path(), &["--peridigm-order"]);
    (
        read(dir_pair.path()),
        read(dir_order.path()),
        said_pair,
        said_order,
    )
}

/// Writes `deck` into `dir` and runs it there (with `flags`); the summary line.
fn run_named(deck: &str, dir: &Path, flags: &[&str]) -> String {
    let path = dir.join("deck.yaml");
    std::fs::write(&path, deck).expect("deck written");
    let out = Command::new(BIN)
        .arg(&path)
        .args(flags)
        .arg("-o")
        .arg(dir)
        .current_dir(dir)
        .output()
        .expect("the binary starts");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "peridigm {flags:?} failed ({}): {stdout}{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The frames of `a` and `b` that differ in any bit, and the largest max |Δu| / max |u| of
/// any frame.
fn frame_differences(a: &ExodusFile, b: &ExodusFile) -> (Vec<usize>, f64) {
    assert_eq!(a.num_steps(), b.num_steps());
    let differ = (0..a.num_steps())
        .filter(|&s| displacements(a, s) != displacements(b, s))
        .collect();
    let whole = (0..a.num_steps())
        .map(|s| relative_difference(a, b, s))
        .fold(0.0, f64::max);
    (differ, whole)
}

/// QuasiStatic then Verlet (as `twist_and_pull`): the initial frame is Peridigm's order's bit
/// for bit, the Verlet solver takes the pair-force path (the summary names it; its frames
/// differ from Peridigm's order in their last bits) and agrees to rounding: measured max
/// |Δu| / max |u| = 4.1e-13, asserted ≤ 1e-12.
#[test]
fn verlet_after_quasi_static_takes_the_path() {
    let (pair, order, said_pair, said_order) = sequence_runs(QS_THEN_VERLET);
    assert!(said_pair.contains("(pair-force evaluation)"), "{said_pair}");
    assert!(
        said_order.contains("(Peridigm's force order)"),
        "{said_order}"
    );
    let (differ, whole) = frame_differences(&pair, &order);
    eprintln!("QuasiStatic then Verlet: frames {differ:?} differ, max {whole:.3e}");
    // Frame 0 is the initial state (Output Frequency 5: the 2 load steps write no frame).
    assert!(differ.first().is_some_and(|&s| s >= 1), "{differ:?}");
    assert!(
        !differ.is_empty(),
        "the Verlet part took another evaluation"
    );
    assert!(whole <= 1e-12, "the runs agree to rounding: {whole:e}");
}

/// Verlet then QuasiStatic: the path during Verlet, Peridigm's order again for the
/// QuasiStatic solver (its tangent reads the restored force states): the runs agree to
/// rounding, asserted ≤ 1e-10.
#[test]
fn quasi_static_after_verlet_returns_to_peridigm_order() {
    let solvers = "  Solver1:
    Initial Time: 0.0
    Final Time: 0.004
    Verlet:
      Safety Factor: 0.5
  Solver2:
    Initial Time: 0.004
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 2
      Absolute Tolerance: 1.0
      Maximum Solver Iterations: 100
";
    let (pair, order, said_pair, _) = sequence_runs(solvers);
    assert!(
        said_pair.contains("(Peridigm's force order)"),
        "{said_pair}"
    );
    let (differ, whole) = frame_differences(&pair, &order);
    eprintln!("Verlet then QuasiStatic: frames {differ:?} differ, max {whole:.3e}");
    assert!(
        !differ.is_empty(),
        "the Verlet part took another evaluation"
    );
    assert!(whole <= 1e-10, "the runs agree: {whole:e}");
}
