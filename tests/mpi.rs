//! Distributed runs (issue 13, docs/MPI.md): `mpirun -np 2` and `-np 3` of the `peridigm`
//! binary give, in every frame, the same bits as the serial run for every variable but
//! `Proc_Num` (which holds the owning rank), on a deck that breaks bonds under prescribed
//! displacements, body force and initial velocity, and on the shared explicit Peridigm cases
//! that a distributed run supports; the distributed result of each case also passes its gold
//! under the case's `.comp` tolerances. What is not distributed yet ends with exit code 3.
//!
//! Needs the `mpi` feature and `mpirun` (OpenMPI or MPICH) on the PATH:
//! `cargo test --release --features mpi --test mpi`.
#![cfg(feature = "mpi")]

mod common;

use std::path::Path;
use std::process::{Command, Output};

use peridigm::exodus::{ExodusFile, read_exodus};

const BIN: &str = env!("CARGO_BIN_EXE_peridigm");

/// `mpirun -np n peridigm deck -o out` in `dir` (n = 1: the binary alone), one thread per
/// rank: the CI machine has 2 cores.
fn run(n: usize, deck: &str, dir: &Path, out: &Path) -> Output {
    run_with(n, deck, dir, out, &[])
}

/// [`run`] with extra command-line arguments.
fn run_with(n: usize, deck: &str, dir: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut command = if n == 1 {
        Command::new(BIN)
    } else {
        let mut c = Command::new("mpirun");
        // OpenMPI refuses root without these (CI runs as root) and more ranks than cores
        // without --oversubscribe.
        c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .args(["--oversubscribe", "-np", &n.to_string(), BIN]);
        c
    };
    command
        .arg(deck)
        .arg("-o")
        .arg(out)
        .args(["--threads", "1"])
        .args(extra)
        .current_dir(dir)
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("mpirun (or the binary) starts")
}

fn run_ok(n: usize, deck: &str, dir: &Path, out: &Path) -> String {
    run_ok_with(n, deck, dir, out, &[])
}

/// [`run_ok`] with extra command-line arguments; the run's summary line (stdout).
fn run_ok_with(n: usize, deck: &str, dir: &Path, out: &Path, extra: &[&str]) -> String {
    let o = run_with(n, deck, dir, out, extra);
    assert!(
        o.status.success(),
        "{deck} on {n} rank(s) failed ({}): {}{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The first value whose bits differ between the two files, described, or `None`. Compares
/// frame times, coordinates, maps, every global, nodal and element variable in every frame,
/// except `Proc_Num`.
fn first_difference(a: &ExodusFile, b: &ExodusFile) -> Option<String> {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    if bits(&a.times) != bits(&b.times) {
        return Some(format!("frame times {:?} vs {:?}", a.times, b.times));
    }
    let coords = |f: &ExodusFile| -> Vec<f64> { f.coords.iter().flatten().copied().collect() };
    if bits(&coords(a)) != bits(&coords(b)) {
        return Some("coordinates".into());
    }
    if a.elem_num_map != b.elem_num_map || a.node_num_map != b.node_num_map {
        return Some("maps".into());
    }
    if a.global_var_names != b.global_var_names
        || a.nodal_var_names != b.nodal_var_names
        || a.element_var_names != b.element_var_names
    {
        return Some("variable names".into());
    }
    let differ = |what: &str, s: usize, x: &[f64], y: &[f64]| -> Option<String> {
        (0..x.len())
            .find(|&i| x[i].to_bits() != y[i].to_bits())
            .map(|i| format!("{what}, frame {s}, entry {i}: {:e} vs {:e}", x[i], y[i]))
    };
    for s in 0..a.num_steps() {
        if let Some(d) = differ("globals", s, &a.global_vars(s), &b.global_vars(s)) {
            return Some(d);
        }
        for (k, name) in a.nodal_var_names.iter().enumerate() {
            if let Some(d) = differ(name, s, &a.nodal_var(s, k), &b.nodal_var(s, k)) {
                return Some(d);
            }
        }
        for (k, name) in a.element_var_names.iter().enumerate() {
            if name.eq_ignore_ascii_case("Proc_Num") {
                continue;
            }
            let values = |f: &ExodusFile| -> Vec<f64> {
                f.element_var(s, k)
                    .into_iter()
                    .map(|v| v.unwrap_or(f64::NAN))
                    .collect()
            };
            if let Some(d) = differ(name, s, &values(a), &values(b)) {
                return Some(d);
            }
        }
    }
    None
}

/// The deck of `tests/determinism.rs`: 3456 points, LPS with Critical Stretch, Prescribed
/// Displacement, Body Force and Initial Velocity; bonds break, so damage, dilatation and the
/// force gather run on a changing bond state on both sides of every cut.
#[test]
fn two_and_three_ranks_give_the_serial_bits_on_a_breaking_bar() {
    let deck = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/decks/determinism.yaml");
    let dir = tempfile::tempdir().expect("temporary directory");
    let serial = dir.path().join("serial");
    run_ok(1, deck, dir.path(), &serial);
    let one = read_exodus(&serial.join("determinism.e")).expect("serial output reads");
    assert_eq!(one.num_steps(), 21, "frames written");
    for n in [2, 3] {
        let out = dir.path().join(format!("np{n}"));
        // The pair-force path (one ghost layer, θ and m exchanged between the passes).
        let summary = run_ok(n, deck, dir.path(), &out);
        assert!(summary.contains("(pair-force evaluation)"), "{summary}");
        let many = read_exodus(&out.join("determinism.e")).expect("distributed output reads");
        assert_eq!(first_difference(&one, &many), None, "{n} ranks");
        // Proc_Num holds the owning rank: every rank owns points.
        let k = many
            .element_var_names
            .iter()
            .position(|v| v == "Proc_Num")
            .expect("the deck writes Proc_Num");
        let mut ranks: Vec<i64> = many
            .element_var(0, k)
            .into_iter()
            .map(|v| v.expect("one block") as i64)
            .collect();
        ranks.sort_unstable();
        ranks.dedup();
        assert_eq!(
            ranks,
            (0..n as i64).collect::<Vec<_>>(),
            "{n} ranks own points"
        );
        let csv = |d: &Path| std::fs::read_to_string(d.join("determinism.csv")).expect("csv");
        assert_eq!(csv(&serial), csv(&out), "the CSV globals on {n} ranks");
    }
}

/// `--peridigm-order` on 2 ranks (two ghost layers, layer-1 families evaluated again) gives
/// the bits of `--peridigm-order` on one.
#[test]
fn peridigm_order_on_two_ranks_gives_its_serial_bits() {
    let deck = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/decks/determinism.yaml");
    let dir = tempfile::tempdir().expect("temporary directory");
    let (serial, two) = (dir.path().join("serial"), dir.path().join("np2"));
    let order = ["--peridigm-order"];
    run_ok_with(1, deck, dir.path(), &serial, &order);
    let summary = run_ok_with(2, deck, dir.path(), &two, &order);
    assert!(summary.contains("(Peridigm's force order)"), "{summary}");
    let one = read_exodus(&serial.join("determinism.e")).expect("serial output reads");
    let many = read_exodus(&two.join("determinism.e")).expect("distributed output reads");
    assert_eq!(first_difference(&one, &many), None);
}

/// Shared explicit cases: (case folder, deck); the output is named after the deck.
const EXPLICIT_CASES: &[(&str, &str)] = &[
    (
        "BondBreakingInitialVelocity",
        "BondBreakingInitialVelocity.xml",
    ),
    (
        "BondBreakingInitialVelocity-EP",
        "BondBreakingInitialVelocity.xml",
    ),
    ("Body_Force", "Body_Force_Explicit.xml"),
    ("Compression_2x1x1", "Compression_2x1x1.yaml"),
    ("ElasticBondBased3D", "ElasticBondBased3D.yaml"),
    ("ElasticBondBased2D", "ElasticBondBased2DPlaneStrain.yaml"),
    ("ElasticBondBased2D", "ElasticBondBased2DPlaneStress.yaml"),
    ("ep_cube", "ep_cube.xml"),
    (
        "ThermalExpansionBondFailure",
        "ThermalExpansionBondFailure.xml",
    ),
    ("WaveInBar_MultiBlock", "WaveInBar_MultiBlock.xml"),
    (
        "DeformationGradient",
        "DeformationGradient_NoDeformation.xml",
    ),
    ("DeformationGradient", "DeformationGradient_NoLoad.xml"),
    (
        "DeformationGradient",
        "DeformationGradient_PlaneStrainCompression.xml",
    ),
    ("DeformationGradient", "DeformationGradient_PureShear.xml"),
    ("DeformationGradient", "DeformationGradient_SimpleShear.xml"),
    (
        "DeformationGradient",
        "DeformationGradient_SolidRotation.xml",
    ),
    // Correspondence materials: the ghosts' velocities are exchanged too.
    (
        "IsotropicHardeningPlasticFullyPrescribedTension_NoFlaw",
        "IsotropicHardeningPlasticFullyPrescribedTension_NoFlaw.xml",
    ),
    ("NeighborhoodVolume", "NeighborhoodVolume.xml"),
];

/// Shared cases with QuasiStatic, NOXQuasiStatic or Implicit solvers (some in a sequence
/// with Verlet), which run on the solver world of every rank with the model on the ranks.
const IMPLICIT_CASES: &[(&str, &str)] = &[
    ("Bar_TwoBlocks_TwoDifferentMaterial_QS", "Bar.xml"),
    ("Body_Force", "Body_Force_Implicit.xml"),
    ("Body_Force", "Body_Force_QS.xml"),
    ("Body_Force", "Body_Force_QS_NOX.xml"),
    ("CompressionImplicit_2x1x1", "CompressionImplicit_2x1x1.xml"),
    ("Compression_QS_3x2x2", "Compression_QS_3x2x2.xml"),
    (
        "Compression_QS_3x2x2_TextFile",
        "Compression_QS_3x2x2_TextFile.xml",
    ),
    (
        "Compression_QS_Explicit_3x2x2",
        "Compression_QS_Explicit_3x2x2.xml",
    ),
    (
        "ElasticCorrespondenceQSTension",
        "ElasticCorrespondenceQSTension.xml",
    ),
    (
        "InterfaceAwareDamageModel",
        "InterfaceAwareDamageModelOneBlock.yaml",
    ),
    (
        "InterfaceAwareDamageModel",
        "InterfaceAwareDamageModelTwoBlocksDifferentValues.yaml",
    ),
    (
        "InterfaceAwareDamageModel",
        "InterfaceAwareDamageModelTwoBlocksSameValues.yaml",
    ),
    ("NOX_QS", "NOX_QS_MatrixFree_FullTangentPrec.yaml"),
    ("NOX_QS", "NOX_QS_MatrixFree_NoPrec.yaml"),
    ("NOX_QS", "NOX_QS_Newton_AztecOOPrec.yaml"),
    ("NOX_QS", "NOX_QS_Newton_NoPrec.yaml"),
    ("Pals_Simple_Shear", "Pals_Simple_Shear.xml"),
    ("PrecrackedPlate", "PrecrackedPlate.xml"),
    ("ThermalExpansionCube", "ThermalExpansionCube.xml"),
];

/// The four 51,200-point PredictorFromPreviousSolver decks (about 30 s a run on the CI
/// machine): on 2 and 3 ranks against their gold only, without a serial run of their own
/// (`tests/acceptance.rs` runs them serially).
const LARGE_IMPLICIT_CASES: &[(&str, &str)] = &[
    (
        "PredictorFromPreviousSolver",
        "PredictorFromPreviousSolverQSTrue.yaml",
    ),
    (
        "PredictorFromPreviousSolver",
        "PredictorFromPreviousSolverQSFalse.yaml",
    ),
    (
        "PredictorFromPreviousSolver",
        "PredictorFromPreviousSolverNOXTrue.yaml",
    ),
    (
        "PredictorFromPreviousSolver",
        "PredictorFromPreviousSolverNOXFalse.yaml",
    ),
];

/// A copy of case folder `case` with the `np1/` subfolder of links Peridigm's test harness
/// runs in (some decks read `./../mesh.csv`); the decks run in the returned `np1/`.
fn workspace(case: &Path) -> (tempfile::TempDir, std::path::PathBuf) {
    let tmp = tempfile::tempdir().expect("temporary directory");
    let np1 = tmp.path().join("np1");
    std::fs::create_dir(&np1).expect("np1/");
    for entry in std::fs::read_dir(case).expect("the case folder reads") {
        let name = entry.expect("a folder entry").file_name();
        std::fs::copy(case.join(&name), tmp.path().join(&name)).expect("a case file copies");
        std::os::unix::fs::symlink(Path::new("..").join(&name), np1.join(&name))
            .expect("a link in np1/");
    }
    (tmp, np1)
}

/// Runs each case on 2 and 3 ranks (and, with `serial`, on one, demanding the serial bits)
/// and compares every distributed result with its gold under the case's `.comp` tolerances.
fn check_cases(cases: &[(&str, &str)], serial: bool) {
    let mut failures = Vec::new();
    for &(case, deck) in cases {
        let Some(dir) = common::case(case) else {
            return;
        };
        let stem = deck.rsplit_once('.').map_or(deck, |(s, _)| s);
        let (tmp, np1) = workspace(&dir);
        let one = serial.then(|| {
            let out = tmp.path().join("serial");
            run_ok(1, deck, &np1, &out);
            read_exodus(&out.join(format!("{stem}.e"))).expect("serial output reads")
        });
        for n in [2, 3] {
            let out = tmp.path().join(format!("out{n}"));
            run_ok(n, deck, &np1, &out);
            let result = out.join(format!("{stem}.e"));
            let many = read_exodus(&result).expect("distributed output reads");
            if let Some(d) = one.as_ref().and_then(|one| first_difference(one, &many)) {
                failures.push(format!("{case}/{deck} on {n} ranks: {d}"));
            }
            // The gold comparison, under the case's tolerances, as the acceptance runner does.
            let gold = dir.join(format!("{stem}_gold.e"));
            let comps: Vec<_> = std::fs::read_dir(&dir)
                .expect("the case folder reads")
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "comp"))
                .collect();
            let comp = match comps.as_slice() {
                [only] => only.clone(),
                _ => dir.join(format!("{stem}.comp")),
            };
            assert!(
                gold.is_file() && comp.is_file(),
                "{case}/{deck}: gold and .comp"
            );
            let report = peridigm::compare::compare_files(
                &result,
                &gold,
                &comp,
                &peridigm::compare::CompareOptions::default(),
            )
            .expect("the comparison runs");
            if !report.passed {
                failures.push(format!("{case}/{deck} on {n} ranks against gold: {report}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn shared_explicit_cases_on_two_and_three_ranks_give_the_serial_bits_and_pass_their_gold() {
    check_cases(EXPLICIT_CASES, true);
}

#[test]
fn shared_implicit_cases_on_two_and_three_ranks_give_the_serial_bits_and_pass_their_gold() {
    check_cases(IMPLICIT_CASES, true);
}

#[test]
fn large_implicit_cases_on_two_and_three_ranks_pass_their_gold() {
    check_cases(LARGE_IMPLICIT_CASES, false);
}

/// What is not distributed yet is refused, naming the feature, with exit code 3; the same
/// deck runs on one rank.
#[test]
fn features_not_yet_distributed_end_with_exit_code_3_naming_the_feature() {
    for (case, deck, feature) in [
        ("Contact_2x1x1", "Contact_2x1x1.xml", "Contact"),
        ("Contact_Cubes", "Contact_Cubes.xml", "Contact"),
    ] {
        let Some(dir) = common::case(case) else {
            return;
        };
        let tmp = tempfile::tempdir().expect("temporary directory");
        let o = run(2, deck, &dir, tmp.path());
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{case}: {stderr}");
        assert!(
            stderr.contains(feature)
                && stderr.contains("is not yet supported with more than one MPI rank"),
            "{case}: {stderr}"
        );
        // Reported once, by rank 0.
        assert_eq!(stderr.matches("error:").count(), 1, "{case}: {stderr}");
    }
}
