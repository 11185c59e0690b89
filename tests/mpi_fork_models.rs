//! The DLR fork's models under `mpirun` (issue 22, docs/MPI.md): `mpirun -np 2` and `-np 3`
//! write the serial run's Exodus file byte for byte (`SOURCE_DATE_EPOCH` fixes the QA
//! record's date; no `Proc_Num` is written).
//!
//! Needs the `mpi` feature and `mpirun` (OpenMPI or MPICH) on the PATH:
//! `cargo test --release --features mpi --test mpi_fork_models`.
#![cfg(feature = "mpi")]

use std::path::Path;
use std::process::Command;

use peridigm::exodus::read_exodus;

const BIN: &str = env!("CARGO_BIN_EXE_peridigm");

/// The deck of the Critical Energy Correspondence runs.
const PLATE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/decks/critical_energy_correspondence_plate.yaml"
);

/// Runs `deck` (a file in `dir`) on `n` ranks (1: the binary alone, one thread a rank) into
/// `dir/np{n}` and returns the bytes of `file` there.
fn run(n: usize, deck: &str, dir: &Path, file: &str) -> Vec<u8> {
    let out = dir.join(format!("np{n}"));
    let mut command = Command::new(if n == 1 { BIN } else { "mpirun" });
    if n > 1 {
        // OpenMPI refuses root without these and more ranks than cores without
        // --oversubscribe.
        command
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .args(["--oversubscribe", "-np", &n.to_string(), BIN]);
    }
    let o = command
        .arg(deck)
        .arg("-o")
        .arg(&out)
        .args(["--threads", "1"])
        .current_dir(dir)
        .env("SOURCE_DATE_EPOCH", "1700000000")
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("mpirun (or the binary) starts");
    assert!(
        o.status.success(),
        "{deck} on {n} rank(s): {}{}{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::read(out.join(file)).expect("the run wrote its output")
}

/// `deck` on 1, 2 and 3 ranks: the same bytes. Returns the serial file's path.
fn same_on_two_and_three_ranks(name: &str, deck: &str, file: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temporary directory");
    std::fs::write(dir.path().join(name), deck).expect("deck written");
    let serial = run(1, name, dir.path(), file);
    for n in [2, 3] {
        let many = run(n, name, dir.path(), file);
        assert!(
            many == serial,
            "{name}: {file} on {n} ranks differs from the serial one"
        );
    }
    dir
}

/// A nodal or element variable of the last frame.
fn last(f: &peridigm::exodus::ExodusFile, name: &str) -> Vec<f64> {
    let s = f.num_steps() - 1;
    if let Some(k) = f.nodal_var_names.iter().position(|n| n == name) {
        return f.nodal_var(s, k);
    }
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name} not written"));
    f.element_var(s, k).into_iter().flatten().collect()
}

/// `Critical Energy Correspondence` (the crack from the notch runs across the ranks' cut at
/// x = 0): plain, with `Stable Bond Difference: 0` (each step breaks bonds at the first point
/// of the block that breaks one, over all ranks), with `Detached Nodes Check` (points cut
/// loose in the last frame), and with `Plastic` (the energy integrated from the last
/// step's positions) and `Stable Bond Difference: 2`: 2 and 3 ranks write the serial bytes.
#[test]
fn critical_energy_correspondence_on_two_and_three_ranks_gives_the_serial_bits() {
    let base = std::fs::read_to_string(PLATE).expect("the plate deck");
    let anchor = "      Hourglass Coefficient: 0.02\n  Blocks:";
    assert!(base.contains(anchor));
    for (name, extra) in [
        ("plain.yaml", ""),
        ("stable.yaml", "      Stable Bond Difference: 0\n"),
        ("detached.yaml", "      Detached Nodes Check: true\n"),
        (
            "plastic.yaml",
            "      Plastic: true\n      Stable Bond Difference: 2\n      Detached Nodes Check: true\n",
        ),
    ] {
        let deck = base.replace(
            anchor,
            &format!("      Hourglass Coefficient: 0.02\n{extra}  Blocks:"),
        );
        let dir = same_on_two_and_three_ranks(name, &deck, "plate.e");
        let f = read_exodus(&dir.path().join("np1/plate.e")).expect("the output reads");
        let damage = last(&f, "Damage");
        let side = |left: bool| {
            (0..damage.len()).any(|p| damage[p] > 0.0 && (f.coords[p][0] < 0.0) == left)
        };
        assert!(
            side(true) && side(false),
            "{name}: damage on both sides of x = 0"
        );
        if name == "detached.yaml" {
            let detached = last(&f, "Detached_Nodes");
            assert!(
                detached.iter().sum::<f64>() > 0.0,
                "{name}: no point was cut loose"
            );
        }
    }
}

/// Whether the frames of `f` are unequally spaced in time (the step changed).
fn steps_changed(f: &peridigm::exodus::ExodusFile) -> bool {
    let lengths: Vec<f64> = f.times.windows(2).map(|w| w[1] - w[0]).collect();
    lengths
        .windows(2)
        .any(|w| (w[1] - w[0]).abs() > 1e-9 * w[0].abs())
}

/// The DLR fork's `Adapt dt` in `Verlet`, with retries (a step that breaks bonds at a point
/// is abandoned and redone with half the step) and raises: on the determinism deck (LPS with
/// Critical Stretch, 3,456 points, every frame written, no `Proc_Num`) and on the Critical Energy
/// Correspondence plate (whose damage model counts `Bond_Damage_Diff` itself): 2 and 3 ranks
/// write the serial bytes.
#[test]
fn adapt_dt_on_two_and_three_ranks_gives_the_serial_bits() {
    let determinism = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/determinism.yaml"
    ))
    .expect("the determinism deck")
    .replace(
        "      Safety Factor: 0.5\n",
        "      Safety Factor: 0.5\n      Adapt dt: true\n      Maximum Bond Difference: 1\n      Stable Bond Difference: 0\n",
    )
    .replace("Final Time: 1.75e-2", "Final Time: 4.0e-3")
    .replace("Output Frequency: 10", "Output Frequency: 1")
    .replace("      Proc_Num: true\n", "");
    let plate = std::fs::read_to_string(PLATE)
        .expect("the plate deck")
        .replace(
            "      Fixed dt: 0.5\n",
            "      Fixed dt: 0.5\n      Adapt dt: true\n      Maximum Bond Difference: 2\n",
        );
    for (name, deck, file) in [
        ("adapt.yaml", &determinism, "determinism.e"),
        ("plate.yaml", &plate, "plate.e"),
    ] {
        assert!(deck.contains("Adapt dt: true"), "{name}");
        let dir = same_on_two_and_three_ranks(name, deck, file);
        let f = read_exodus(&dir.path().join("np1").join(file)).expect("the output reads");
        assert!(
            steps_changed(&f),
            "{name}: the step never changed: {:?}",
            f.times
        );
    }
}
