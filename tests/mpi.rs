//! Distributed runs (issue 13, docs/MPI.md): `mpirun -np 2` and `-np 3` of the `peridigm`
//! binary give, in every frame, the same bits as the serial run for every variable but
//! `Proc_Num` (which holds the owning rank): on a deck that breaks bonds under prescribed
//! displacements, body force and initial velocity, on the same deck with Critical Energy,
//! Time Dependent Critical Stretch and Initial Damage, and on every shared Peridigm case that passes
//! serially (explicit, quasi-static, implicit and NOX solvers, contact, restart across rank
//! counts), each of which also passes its gold under the case's `.comp` tolerances.
//! `Bond_Damage` output writes the serial files, and a `Rerun` recording holds what the serial
//! run's holds (with the `rerun` feature).
//!
//! Needs the `mpi` feature and `mpirun` (OpenMPI or MPICH) on the PATH:
//! `cargo test --release --features mpi --test mpi`.
#![cfg(feature = "mpi")]

mod common;
#[path = "common/mpi_runs.rs"]
mod mpi_runs;

use std::path::Path;

use mpi_runs::{
    assert_every_rank_owns_points, check_cases, check_cases_on, first_difference, run_ok,
    run_ok_with, run_with, workspace,
};
use peridigm::exodus::{ExodusFile, read_exodus};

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
        assert_every_rank_owns_points(&many, n);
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
    // `Data Loader`: every rank reads its points' share of the field.
    (
        "Notched_Plate_Data_Loader",
        "Notched_Plate_Data_Loader.yaml",
    ),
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
    // Contact: every shared contact case runs in tests/mpi_contact.rs, its files compared whole.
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

/// The four PredictorFromPreviousSolver decks (Verlet → QuasiStatic / NOXQuasiStatic
/// sequences of a correspondence material, about 30 s a run on the CI machine, most of it the
/// finite-difference tangent of 343 colours): each on one rank count, the QuasiStatic pair on
/// 2 ranks and the NOX pair on 3, against their gold only (`tests/acceptance.rs` runs them
/// serially), to keep CI inside its hour; `check_cases` runs all four on both.
const LARGE_IMPLICIT_CASES: &[(&str, &str, usize)] = &[
    (
        "PredictorFromPreviousSolver",
        "PredictorFromPreviousSolverQSTrue.yaml",
        2,
    ),
    (
        "PredictorFromPreviousSolver",
        "PredictorFromPreviousSolverQSFalse.yaml",
        2,
    ),
    (
        "PredictorFromPreviousSolver",
        "PredictorFromPreviousSolverNOXTrue.yaml",
        3,
    ),
    (
        "PredictorFromPreviousSolver",
        "PredictorFromPreviousSolverNOXFalse.yaml",
        3,
    ),
];

#[test]
fn shared_explicit_cases_on_two_and_three_ranks_give_the_serial_bits_and_pass_their_gold() {
    check_cases(EXPLICIT_CASES, true);
}

#[test]
fn shared_implicit_cases_on_two_and_three_ranks_give_the_serial_bits_and_pass_their_gold() {
    check_cases(IMPLICIT_CASES, true);
}

#[test]
fn large_implicit_cases_on_two_or_three_ranks_pass_their_gold() {
    let cases: Vec<(&str, &str, &[usize])> = LARGE_IMPLICIT_CASES
        .iter()
        .map(|(c, d, n)| (*c, *d, std::slice::from_ref(n)))
        .collect();
    check_cases_on(&cases, false);
}

/// Contact_Perforation_With_Restart (a projectile through a plate, contact pairs moving
/// across ranks): Run1 on 2 ranks writes a restart state in two parts, Run2 resumes it on 3
/// ranks and gives the bits of the serial Run1 + Run2, its last frame passes against the
/// serial FullSimulation under the case's tolerances (as `tests/acceptance.rs` checks the
/// serial pair), and a serial Run2 resumes the 2-rank state with the same bits.
#[test]
fn a_restart_written_on_two_ranks_resumes_on_three_and_on_one_with_the_serial_bits() {
    let Some(dir) = common::case("Contact_Perforation_With_Restart") else {
        return;
    };
    let (run1, run2, full) = (
        "Contact_Perforation_Run1.xml",
        "Contact_Perforation_Run2.xml",
        "Contact_Perforation_FullSimulation.xml",
    );
    let (_serial_ws, serial) = workspace(&dir);
    run_ok(1, run1, &serial, &serial);
    run_ok(1, run2, &serial, &serial);
    run_ok(1, full, &serial, &serial);
    let (_ws, many) = workspace(&dir);
    run_ok(2, run1, &many, &many);
    let parts: Vec<String> = std::fs::read_dir(many.join("restart-000001"))
        .expect("the restart directory")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.starts_with("state-part-"))
        .collect();
    assert_eq!(parts.len(), 2, "one part per rank: {parts:?}");
    let summary = run_ok(3, run2, &many, &many);
    assert!(summary.contains("restart-000002"), "{summary}");
    let read = |d: &Path| read_exodus(&d.join("Contact_Perforation_Run2.e")).expect("Run2 reads");
    let reference = read(&serial);
    assert_eq!(
        first_difference(&reference, &read(&many)),
        None,
        "Run2 on 3 ranks"
    );
    let report = peridigm::compare::compare_files(
        &many.join("Contact_Perforation_Run2.e"),
        &serial.join("Contact_Perforation_FullSimulation.e"),
        &dir.join("Contact_Perforation.comp"),
        &peridigm::compare::CompareOptions {
            last_step_only: true,
        },
    )
    .expect("the comparison runs");
    assert!(report.passed, "{report}");
    // The 2-rank state again, resumed by a serial run (restart-000001 is at Run2's start).
    std::fs::remove_dir_all(many.join("restart-000002")).expect("Run2's own state removed");
    run_ok(1, run2, &many, &many);
    assert_eq!(
        first_difference(&reference, &read(&many)),
        None,
        "Run2 on 1 rank"
    );
}

/// The determinism deck (45 steps) with `Critical Energy` damage (Tension 100 J/m²; about a
/// third of the points end damaged; the ranks hold a second ghost layer with families, so
/// the layer-1 bonds' damage reads its far end's dilatation as the owner does) and with a
/// `Time Dependent Critical Stretch` that drops from 2e-3 to 1e-3 at t = 2 ms, and with
/// `Initial Damage` cutting every bond across the plane x = 12: 2 and 3 ranks give the serial
/// bits.
#[test]
fn critical_energy_time_dependent_and_initial_damage_on_two_and_three_ranks_give_the_serial_bits() {
    let deck = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/determinism.yaml"
    ))
    .expect("the determinism deck");
    let critical_stretch = "Damage Model: \"Critical Stretch\"\n      Critical Stretch: 1.0e-3";
    for (name, damage) in [
        (
            "energy.yaml",
            "Damage Model: \"Critical Energy\"\n      Critical Energy Tension: 100.0",
        ),
        (
            "time.yaml",
            "Damage Model: \"Time Dependent Critical Stretch\"\n      Time Dependent Critical \
             Stretch: \"if(t <= 2.0e-3){ value = 2.0e-3; } else { value = 1.0e-3; }\"",
        ),
        (
            "initial.yaml",
            "Damage Model: \"Initial Damage\"\n      Bond Filters:\n        Cut:\n          \
             Type: \"Rectangular_Plane\"\n          Normal_X: 1.0\n          Normal_Y: 0.0\n          \
             Normal_Z: 0.0\n          Lower_Left_Corner_X: 12.0\n          Lower_Left_Corner_Y: -1.0\n          \
             Lower_Left_Corner_Z: 13.0\n          Bottom_Unit_Vector_X: 0.0\n          \
             Bottom_Unit_Vector_Y: 1.0\n          Bottom_Unit_Vector_Z: 0.0\n          \
             Bottom_Length: 14.0\n          Side_Length: 14.0",
        ),
    ] {
        let deck = deck
            .replace(critical_stretch, damage)
            .replace("Final Time: 1.75e-2", "Final Time: 4.0e-3");
        assert!(deck.contains(damage), "{name}: the damage model replaced");
        let dir = tempfile::tempdir().expect("temporary directory");
        std::fs::write(dir.path().join(name), deck).expect("deck written");
        let serial = dir.path().join("serial");
        run_ok(1, name, dir.path(), &serial);
        let one = read_exodus(&serial.join("determinism.e")).expect("serial output reads");
        let k = one
            .element_var_names
            .iter()
            .position(|v| v == "Damage")
            .expect("the deck writes Damage");
        let last = one.num_steps() - 1;
        let damaged = one
            .element_var(last, k)
            .into_iter()
            .filter(|d| d.is_some_and(|d| d > 0.0))
            .count();
        assert!(
            damaged > 100,
            "{name}: bonds break: {damaged} damaged points"
        );
        for n in [2, 3] {
            let out = dir.path().join(format!("np{n}"));
            run_ok(n, name, dir.path(), &out);
            let many = read_exodus(&out.join("determinism.e")).expect("distributed output reads");
            assert_eq!(first_difference(&one, &many), None, "{name} on {n} ranks");
        }
    }
}

/// `Bond_Damage` output: rank 0 writes the bonds' VTP series from the gathered bond damage
/// and positions, the same files byte for byte as a serial run, for an explicit run (the
/// determinism deck, 45 steps) and a quasi-static one (Compression_QS_3x2x2).
#[test]
fn bond_damage_output_on_two_ranks_writes_the_serial_files() {
    let determinism = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/determinism.yaml"
    ))
    .expect("the determinism deck")
    .replace(
        "      Damage: true\n",
        "      Damage: true\n      Bond_Damage: true\n",
    )
    .replace("Final Time: 1.75e-2", "Final Time: 4.0e-3");
    let tmp = tempfile::tempdir().expect("temporary directory");
    std::fs::write(tmp.path().join("bonds.yaml"), determinism).expect("deck written");
    let mut runs = vec![(tmp.path().to_path_buf(), "bonds.yaml", "determinism")];
    let _ws = common::case("Compression_QS_3x2x2").map(|dir| {
        let (ws, np1) = workspace(&dir);
        let deck = "Compression_QS_3x2x2.xml";
        let text = std::fs::read_to_string(np1.join(deck)).expect("the case deck");
        let text = text.replace(
            "<ParameterList name=\"Output Variables\">",
            "<ParameterList name=\"Output Variables\">\n<Parameter name=\"Bond_Damage\" type=\"bool\" value=\"true\"/>",
        );
        std::fs::remove_file(np1.join(deck)).expect("the link removed");
        std::fs::write(np1.join(deck), text).expect("deck written");
        runs.push((np1, deck, "Compression_QS_3x2x2"));
        ws
    });
    for (dir, deck, stem) in runs {
        let (one, two) = (dir.join("one"), dir.join("two"));
        run_ok(1, deck, &dir, &one);
        run_ok(2, deck, &dir, &two);
        let frames = |d: &Path| -> Vec<(String, Vec<u8>)> {
            let bonds = d.join(format!("{stem}_bonds"));
            let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&bonds)
                .expect("the bonds folder")
                .map(|e| {
                    let path = e.expect("an entry").path();
                    let name = path
                        .file_name()
                        .expect("a name")
                        .to_string_lossy()
                        .into_owned();
                    (name, std::fs::read(&path).expect("a frame reads"))
                })
                .collect();
            files.sort();
            files.push((
                "pvd".into(),
                std::fs::read(d.join(format!("{stem}_bonds.pvd"))).expect("the collection"),
            ));
            files
        };
        let serial = frames(&one);
        assert!(serial.len() > 2, "{deck}: frames written");
        assert!(serial == frames(&two), "{deck}: the VTP series differ");
    }
}

/// The determinism deck (explicit, bonds breaking) and a QuasiStatic → Verlet sequence on a
/// small bar, with a `Rerun` section: recording, point scalars and arrows, a global, and the
/// bonds of one point.
fn rerun_decks() -> [(&'static str, String); 2] {
    let rerun = "  Rerun:\n    Recording File: \"run.rrd\"\n    Frequency: 20\n    Bonds Of Point: 100\n    Variables:\n      Velocity: true\n      Dilatation: true\n      Global_Kinetic_Energy: true\n";
    let determinism = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/determinism.yaml"
    ))
    .expect("the determinism deck")
    .replace("  Output:\n", &format!("{rerun}  Output:\n"));
    let bar = r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 12.0
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 12
      Number Points Y: 2
      Number Points Z: 2
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    Bar:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Left Node Set: "1 13 25 37"
    Right Node Set: "12 24 36 48"
    Fixed:
      Type: "Prescribed Displacement"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Right Node Set"
      Coordinate: "x"
      Value: "1.0e-3*t"
  Solver1:
    Initial Time: 0.0
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 3
      Absolute Tolerance: 1.0e-2
  Solver2:
    Initial Time: 1.0
    Final Time: 1.00001
    Verlet:
      Fixed dt: 2.5e-6
  Rerun:
    Recording File: "run.rrd"
    Frequency: 1
    Color By: "Displacement"
    Bonds Of Point: 5
    Variables:
      Force_Density: true
      Global_Strain_Energy: true
"#;
    [("determinism", determinism), ("bar", bar.to_string())]
}

/// `Rerun` on two ranks: rank 0 logs the frames gathered from the ranks, so the recording
/// holds what the serial run's holds (rerun's own Python reader compares every entity, row
/// by row, `tests/rerun/check_rrd.py --same-as`); the summary counts the same frames.
#[cfg(feature = "rerun")]
#[test]
fn rerun_on_two_ranks_records_what_the_serial_run_records() {
    let python = std::env::var_os("PERIDIGM_RERUN_PYTHON");
    assert!(
        python.is_some() || std::env::var("CI").as_deref() != Ok("true"),
        "PERIDIGM_RERUN_PYTHON must name a Python with rerun-sdk==0.36.3 under CI"
    );
    let entities: [&[&str]; 2] = [
        &[
            "/points",
            "/bonds/point_100",
            "/arrows/Velocity",
            "/fields/Dilatation",
            "/globals/Global_Kinetic_Energy",
        ],
        &[
            "/points",
            "/bonds/point_5",
            "/arrows/Force_Density",
            "/globals/Global_Strain_Energy",
        ],
    ];
    for ((name, deck), entities) in rerun_decks().into_iter().zip(entities) {
        let dir = tempfile::tempdir().expect("temporary directory");
        std::fs::write(dir.path().join("rerun.yaml"), deck).expect("deck written");
        let (serial, ranks) = (dir.path().join("serial"), dir.path().join("ranks"));
        let summary = |out: String| -> String {
            let at = out
                .find("run.rrd (")
                .unwrap_or_else(|| panic!("{name}: {out}"));
            out[at..].lines().next().unwrap_or_default().to_string()
        };
        let one = summary(run_ok(1, "rerun.yaml", dir.path(), &serial));
        let two = summary(run_ok(2, "rerun.yaml", dir.path(), &ranks));
        assert_eq!(one, two, "{name}: frames recorded");
        let Some(python) = &python else {
            eprintln!("note: PERIDIGM_RERUN_PYTHON is not set, so the recordings are not compared");
            continue;
        };
        let frames: String = one
            .trim_start_matches("run.rrd (")
            .chars()
            .take_while(char::is_ascii_digit)
            .collect();
        let points = if name == "bar" { "48" } else { "3456" };
        let checked = std::process::Command::new(python)
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/rerun/check_rrd.py"
            ))
            .arg(ranks.join("run.rrd"))
            .args(["--points", points, "--frames", &frames])
            .args(entities.iter().flat_map(|&e| ["--entity", e]))
            .arg("--same-as")
            .arg(serial.join("run.rrd"))
            .output()
            .expect("python starts");
        let report = String::from_utf8_lossy(&checked.stdout);
        assert!(
            checked.status.success() && report.trim_end().ends_with("ok"),
            "{name}: {report}{}",
            String::from_utf8_lossy(&checked.stderr)
        );
        eprintln!("{name}: {report}");
    }
}

/// Without the `rerun` feature a `Rerun` section is refused on two ranks as on one: exit
/// code 3 naming the feature, reported once.
#[cfg(not(feature = "rerun"))]
#[test]
fn rerun_without_the_feature_is_refused_on_two_ranks_as_on_one() {
    let [(_, deck), _] = rerun_decks();
    let dir = tempfile::tempdir().expect("temporary directory");
    std::fs::write(dir.path().join("rerun.yaml"), deck).expect("deck written");
    for n in [1, 2] {
        let o = run_with(n, "rerun.yaml", dir.path(), dir.path(), &[]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{n} rank(s): {stderr}");
        assert!(stderr.contains("rerun"), "{n} rank(s): {stderr}");
        assert_eq!(stderr.matches("error:").count(), 1, "{n} rank(s): {stderr}");
    }
}

/// `Construct Interfaces` on 2 ranks: rank 0 writes `Interfaces.e` from the gathered positions,
/// bit for bit the serial file, under a uniform expansion v = a x that gives every quad of the
/// Interfaces mesh the aperture 2.5 a dt at the third frame (`tests/interfaces.rs`).
#[test]
fn construct_interfaces_on_two_ranks_writes_the_serial_interfaces_file() {
    let Some(case) = common::case("Interfaces") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temporary directory");
    std::fs::copy(case.join("Interfaces.g"), dir.path().join("Interfaces.g")).expect("mesh");
    let kick = |c: &str| {
        format!(
            "    Kick {c}:\n      Type: \"Initial Velocity\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"{c}\"\n      Value: \"0.1*{c}\"\n"
        )
    };
    let deck = format!(
        "Peridigm:\n  Discretization:\n    Type: \"Exodus\"\n    Input Mesh File: \"Interfaces.g\"\n    Construct Interfaces: true\n  Materials:\n    M:\n      Material Model: \"Elastic\"\n      Density: 1.0\n      Bulk Modulus: 66.667e3\n      Shear Modulus: 40.0e3\n  Blocks:\n    B:\n      Block Names: \"block_1 block_2\"\n      Material: \"M\"\n      Horizon: 5.0\n  Boundary Conditions:\n{}{}{}  Solver:\n    Final Time: 0.002\n    Verlet:\n      Fixed dt: 0.001\n  Output:\n    Output Filename: \"run\"\n    Output Frequency: 1\n    Output Variables:\n      Displacement: true\n",
        kick("x"),
        kick("y"),
        kick("z")
    );
    std::fs::write(dir.path().join("expansion.yaml"), deck).expect("deck");
    let files: Vec<ExodusFile> = [1, 2]
        .into_iter()
        .map(|n| {
            let out = dir.path().join(format!("out{n}"));
            run_ok(n, "expansion.yaml", dir.path(), &out);
            read_exodus(&out.join("Interfaces.e")).expect("the interfaces file reads")
        })
        .collect();
    assert_eq!(files[1].times.len(), 3);
    let third = files[1].element_var(2, 0);
    assert!(
        third[..144]
            .iter()
            .all(|v| v.is_some_and(|a| (a - 2.5e-4).abs() <= 1e-6 * 2.5e-4)),
        "{third:?}"
    );
    assert_eq!(first_difference(&files[0], &files[1]), None);
}

/// The bond-level correspondence models' deck of `tests/mpi.rs`: two bars 4 × 4 in section,
/// points at the cell centres with a spacing of 1 and a horizon of 1.51: block 1 of `model`
/// on 0 < x < 11 (176 points) and block 2 of `Elastic` (LPS) on 14 < x < 23 (144 points), 3
/// apart (unbonded). On 2 ranks the cut crosses block 1 near its end; on 3 ranks it crosses
/// block 1 and block 2, and the last rank owns and holds only LPS points (it still takes part
/// in the exchanges of the bond-level state). Both bars' end layers (x = ½, 10½, 14½, 22½)
/// are driven along x; `verlet`: 20 explicit steps in which the bars fly apart at ±5 m/s and
/// swirl along z (2 m/s at most), so every point moves and the plastic models yield (σ_Y =
/// 10⁸ Pa); otherwise two QuasiStatic load steps to a 10⁻³ stretch, ends held in y and z.
/// Returns (mesh text file, deck).
fn bond_level_deck(model: &str, verlet: bool) -> (String, String) {
    let mut mesh = String::from("# x y z block volume\n");
    let mut ends = Vec::new();
    let mut id = 0;
    for k in 0..4 {
        for j in 0..4 {
            for i in (0..11).chain(14..23) {
                id += 1;
                let block = if i < 11 { 1 } else { 2 };
                mesh.push_str(&format!("{i}.5 {j}.5 {k}.5 {block} 1.0\n"));
                if [0, 10, 14, 22].contains(&i) {
                    ends.push(id.to_string());
                }
            }
        }
    }
    let extra = match model {
        "Elastic Plastic Bond Associated Correspondence" => "      Yield Stress: 1.0e8\n",
        "Elastic Hypoelastic Correspondence" => "      Actual Horizon: 1.51\n",
        "Isotropic Hardening Hypoelastic Correspondence" => {
            "      Actual Horizon: 1.51\n      Yield Stress: 1.0e8\n      Hardening Characteristic Strain: 2.0e-3\n      Hardening Exponent: 0.3\n"
        }
        _ => "",
    };
    let (stretch, rest) = if verlet {
        (
            "-10.0",
            r#"    Throw:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "5.0*((x>6.0)-(x<6.0))"
    Swirl:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "2.0*sin(3.141592653589793*y/4.0)"
  Solver:
    Final Time: 4.0e-4
    Verlet:
      Fixed dt: 2.0e-5
"#,
        )
    } else {
        (
            "1.0e-3",
            r#"    Hold Y:
      Type: "Prescribed Displacement"
      Node Set: "Ends Node Set"
      Coordinate: "y"
      Value: "0.0"
    Hold Z:
      Type: "Prescribed Displacement"
      Node Set: "Ends Node Set"
      Coordinate: "z"
      Value: "0.0"
  Solver:
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 2
      Absolute Tolerance: 1.0
      Maximum Solver Iterations: 12
"#,
        )
    };
    let deck = format!(
        r#"Peridigm:
  Enable Bond-Associated Hypoelastic Model: true
  Discretization:
    Type: "Text File"
    Input Mesh File: "bar.txt"
  Materials:
    Level:
      Material Model: "{model}"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
{extra}    Lps:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    One:
      Block Names: "block_1"
      Material: "Level"
      Horizon: 1.51
    Two:
      Block Names: "block_2"
      Material: "Lps"
      Horizon: 1.51
  Boundary Conditions:
    Ends Node Set: "{}"
    Stretch:
      Type: "Prescribed Displacement"
      Node Set: "Ends Node Set"
      Coordinate: "x"
      Value: "{stretch}*(x-11.0)*t"
{rest}  Output:
    Output Filename: "bar"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Velocity: true
      Force: true
      Cauchy_Stress: true
      Proc_Num: true
"#,
        ends.join(" ")
    );
    (mesh, deck)
}

/// The bond-level correspondence models (bond-associated and hypoelastic: their force reads
/// the gradients of every neighbour's neighbours, so the ranks hold a second ghost layer with
/// families, exchange the hypoelastic J and the bond-associated weighted volume) on 2 and 3
/// ranks give the serial bits in every frame: four models in Verlet, one of each kind in
/// QuasiStatic (the distributed implicit path, J exchanged before every evaluation).
#[test]
fn bond_level_correspondence_models_on_two_and_three_ranks_give_the_serial_bits() {
    let runs = [
        ("Elastic Bond Associated Correspondence", true),
        ("Elastic Plastic Bond Associated Correspondence", true),
        ("Elastic Hypoelastic Correspondence", true),
        ("Isotropic Hardening Hypoelastic Correspondence", true),
        ("Elastic Bond Associated Correspondence", false),
        ("Elastic Hypoelastic Correspondence", false),
    ];
    let mut failures = Vec::new();
    for (model, verlet) in runs {
        let (mesh, deck) = bond_level_deck(model, verlet);
        let dir = tempfile::tempdir().expect("temporary directory");
        std::fs::write(dir.path().join("bar.txt"), mesh).expect("mesh written");
        std::fs::write(dir.path().join("bar.yaml"), deck).expect("deck written");
        // No warning anywhere: a ghost at the edge of the held layers must not report a
        // non-finite bond force of its own (the weighted volumes are exchanged for that).
        let run = |n: usize, out: &Path| {
            let o = run_with(n, "bar.yaml", dir.path(), out, &[]);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(
                o.status.success() && !err.contains("warning:"),
                "{model} (Verlet: {verlet}) on {n} rank(s): {err}"
            );
            read_exodus(&out.join("bar.e")).expect("the output reads")
        };
        let one = run(1, &dir.path().join("serial"));
        // Every point moved: the ghosts' values matter everywhere.
        let k = one
            .nodal_var_names
            .iter()
            .position(|v| v == "DisplacementX")
            .expect("the deck writes Displacement");
        let last = one.nodal_var(one.num_steps() - 1, k);
        assert!(
            last.iter().all(|u| *u != 0.0 && u.is_finite()),
            "{model} (Verlet: {verlet}): every point moves"
        );
        for n in [2, 3] {
            let many = run(n, &dir.path().join(format!("np{n}")));
            if let Some(d) = first_difference(&one, &many) {
                failures.push(format!("{model} (Verlet: {verlet}) on {n} ranks: {d}"));
            }
            // The decomposition is the one the deck is laid out for: every rank owns points,
            // the cut crosses block 1 (11 of every row of 20 points in mesh order, the element numbers), and on
            // 3 ranks one rank owns no block-1 point.
            let k = many
                .element_var_names
                .iter()
                .position(|v| v == "Proc_Num")
                .expect("the deck writes Proc_Num");
            let rank: Vec<usize> = many
                .element_var(0, k)
                .into_iter()
                .map(|r| r.expect("every point has a rank") as usize)
                .collect();
            let mut level = vec![false; n];
            let mut any = vec![false; n];
            for (e, &r) in rank.iter().enumerate() {
                let p = many.elem_num_map[e] as usize - 1;
                any[r] = true;
                level[r] |= p % 20 < 11;
            }
            assert!(any.iter().all(|&a| a), "{model}: every rank owns points");
            assert!(
                level.iter().filter(|&&l| l).count() >= 2,
                "{model}: the cut crosses the bond-level bar on {n} ranks"
            );
            assert_eq!(
                level.iter().filter(|&&l| !l).count(),
                n - 2,
                "{model}: a rank without bond-level points on {n} ranks"
            );
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Peridigm's hypoelastic gold case (fully prescribed tension) on 2 and 3 ranks: the serial
/// bits, and its gold under the case's `.comp` tolerances.
#[test]
fn elastic_hypoelastic_gold_case_on_two_and_three_ranks_gives_the_serial_bits_and_its_gold() {
    check_cases(
        &[(
            "ElasticHypoelasticCorrespondenceFullyPrescribedTension",
            "ElasticHypoelasticCorrespondenceFullyPrescribedTension.xml",
        )],
        true,
    );
}
