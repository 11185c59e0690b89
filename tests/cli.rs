//! The `peridigm` command on good and bad input: every bad deck gets one clear message naming
//! the problem and a non-zero exit, never a panic (exit code 101).
use std::path::Path;
use std::process::{Command, Output};

/// A small valid deck: a 4×2×2 PdQuickGrid bar with an initial velocity; `{...}` markers are
/// replaced by the tests to break it in one place.
const GOOD: &str = r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 4.0
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 4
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
    Left Node Set: "1 5 9 13"
    Push:
      Type: "Initial Velocity"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "1.0"
  Solver:
    Final Time: 1.0e-5
    Verlet:
      Fixed dt: 1.0e-6
  Output:
    Output Filename: "bar"
    Output Frequency: 5
    Output Variables:
      Displacement: true
      Velocity: true
      Dilatation: true
"#;

fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the peridigm binary runs")
}

/// Writes `deck` to a temp dir as `deck.yaml` (or the given name) and runs it.
fn run_deck(name: &str, deck: &str) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), deck).unwrap();
    (run_in(dir.path(), &[name]), dir)
}

/// Asserts a failed run with exit `code`, one `error:` line containing every fragment.
fn assert_error(out: &Output, code: i32, fragments: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "stderr: {stderr}");
    assert!(stderr.starts_with("error: "), "stderr: {stderr}");
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with("error")).count(),
        1,
        "stderr: {stderr}"
    );
    for f in fragments {
        assert!(stderr.contains(f), "missing {f:?} in: {stderr}");
    }
}

#[test]
fn good_deck_runs_and_writes_the_exodus_file() {
    let (out, dir) = run_deck("deck.yaml", GOOD);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    // 16 points, 10 steps of 1e-6 to 1e-5 (spec §6.2), frames 0, 5, 10 (spec §10.4).
    assert!(
        stdout.contains("16 points") && stdout.contains("10 steps"),
        "{stdout}"
    );
    let file = peridigm::exodus::read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(file.times.len(), 3);
}

#[test]
fn output_dir_option_writes_elsewhere() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), GOOD).unwrap();
    let out = run_in(
        dir.path(),
        &["deck.yaml", "-o", "results", "--threads", "1"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("results/bar.e").exists());
}

#[test]
fn malformed_yaml_names_the_line() {
    // An unclosed quote on line 18.
    let bad = GOOD.replace("      Density: 7800.0", "      Density: \"7800.0");
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(&out, 2, &["deck.yaml:"]);
}

#[test]
fn malformed_xml_names_the_line() {
    let (out, _d) = run_deck(
        "deck.xml",
        "<ParameterList>\n  <Parameter name=\"Verbose\" type=\"bool\" value=\"false\">\n</ParameterList>\n",
    );
    assert_error(&out, 2, &["deck.xml:"]);
}

#[test]
fn misspelled_key_suggests_the_right_one() {
    let bad = GOOD.replace("Bulk Modulus", "Bulk Modulos");
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(&out, 2, &["Bulk Modulos", "Bulk Modulus", "deck.yaml:19:"]);
}

#[test]
fn misspelled_material_model_suggests_the_right_one() {
    let bad = GOOD.replace("\"Elastic\"", "\"Elastik\"");
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(
        &out,
        2,
        &["Elastik", "did you mean 'Elastic'", "deck.yaml:17:"],
    );
}

#[test]
fn missing_mesh_file_is_named() {
    let bad = GOOD.replace(
        "    Type: \"PdQuickGrid\"\n",
        "    Type: \"Text File\"\n    Input Mesh File: \"nowhere.txt\"\n",
    );
    let bad = bad.replace("    NeighborhoodType: \"Spherical\"\n", "");
    let cut = bad.find("    TensorProduct3DMeshGenerator:").unwrap();
    let end = bad.find("  Materials:").unwrap();
    let bad = format!("{}{}", &bad[..cut], &bad[end..]);
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(&out, 2, &["nowhere.txt", "Input Mesh File"]);
}

#[test]
fn missing_deck_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["absent.yaml"]);
    assert_error(&out, 2, &["absent.yaml"]);
}

#[test]
fn negative_horizon_is_rejected() {
    let bad = GOOD.replace("Horizon: 1.75", "Horizon: -1.75");
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(&out, 2, &["Horizon", "must be positive", "-1.75"]);
}

#[test]
fn zero_density_is_rejected() {
    let bad = GOOD.replace("Density: 7800.0", "Density: 0.0");
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(&out, 2, &["Density", "must be positive"]);
}

#[test]
fn unknown_node_set_suggests_the_defined_one() {
    let bad = GOOD.replace(
        "Node Set: \"Left Node Set\"",
        "Node Set: \"Left Nodes Set\"",
    );
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(&out, 2, &["Left Nodes Set", "LEFT_NODE_SET"]);
}

#[test]
fn unimplemented_keyword_exits_3_and_names_it() {
    let bad = GOOD.replace("\"Elastic\"", "\"LCM\"");
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(&out, 3, &["unsupported: Material Model: LCM", "deck.yaml:"]);
}

#[test]
fn unstable_time_step_stops_with_a_hint_and_keeps_frames_under_stop_on_instability() {
    // dt = 1e-3 is about 10^3 times the stable step of this bar (spec §6.3), so the run blows up.
    let bad = GOOD
        .replace("Fixed dt: 1.0e-6", "Fixed dt: 1.0e-3")
        .replace("Final Time: 1.0e-5", "Final Time: 10.0")
        .replace("Output Frequency: 5", "Output Frequency: 1");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), &bad).unwrap();
    let out = run_in(dir.path(), &["deck.yaml", "--stop-on-instability"]);
    // The energy check (src/run/stop.rs) sees the unloaded bar's kinetic energy pass twice its
    // starting value after one step, before anything turns NaN.
    assert_error(&out, 1, &["kinetic energy", "unstable", "Safety Factor"]);
    let file = peridigm::exodus::read_exodus(&dir.path().join("bar.e")).unwrap();
    assert!(!file.times.is_empty(), "frames before the blow-up are kept");
}

#[test]
fn unstable_time_step_warns_once_by_default_and_stops_at_the_nan() {
    // The same deck without the flag: one `warning:` line from the energy check, the run goes
    // on as Peridigm's would until the forces overflow, and the non-finite force ends it with
    // exit 1, the frames written so far readable.
    let bad = GOOD
        .replace("Fixed dt: 1.0e-6", "Fixed dt: 1.0e-3")
        .replace("Final Time: 1.0e-5", "Final Time: 10.0")
        .replace("Output Frequency: 5", "Output Frequency: 1");
    let (out, dir) = run_deck("deck.yaml", &bad);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr: {stderr}");
    let warnings: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning: "))
        .collect();
    assert_eq!(warnings.len(), 1, "stderr: {stderr}");
    assert!(
        warnings[0].contains("kinetic energy") && warnings[0].contains("--stop-on-instability"),
        "stderr: {stderr}"
    );
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(errors.len(), 1, "stderr: {stderr}");
    assert!(errors[0].contains("is not finite"), "stderr: {stderr}");
    let file = peridigm::exodus::read_exodus(&dir.path().join("bar.e")).unwrap();
    assert!(file.times.len() > 2, "frames before the blow-up are kept");
}

#[test]
fn expression_error_shows_a_caret_and_suggests_a_function() {
    let bad = GOOD.replace("Value: \"1.0\"", "Value: \"0.5*sinn(t) + 1\"");
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(
        &out,
        2,
        &[
            "deck.yaml:32:7: invalid value for parameter 'Value': cannot compile the expression: \
             unknown function 'sinn' (did you mean 'sin'?)\n    0.5*sinn(t) + 1\n        ^",
        ],
    );
}

#[test]
fn deck_variable_error_shows_a_caret() {
    let bad = format!(
        "#{{RHO = 7800}}\n{}",
        GOOD.replace("Density: 7800.0", "Density: {RH0}")
    );
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(
        &out,
        2,
        &[
            "deck.yaml:19:17: syntax error: in {RH0}: unknown variable 'RH0' (did you mean \
             'RHO'?)\n          Density: {RH0}\n                    ^",
        ],
    );
}

/// [`GOOD`] in the free format (Users Guide §2.2.2.2), with deck variables (§2.2.4.3).
const GOOD_FREE: &str = r#"# The same bar as GOOD, free format
#{RHO = 7800}
#{N = 4}
Discretization
  Type "PdQuickGrid"
  NeighborhoodType "Spherical"
  TensorProduct3DMeshGenerator
    X Origin 0.0
    Y Origin 0.0
    Z Origin 0.0
    X Length {N}.0
    Y Length 2.0
    Z Length 2.0
    Number Points X {N}
    Number Points Y 2
    Number Points Z 2
Materials
  Steel
    Material Model "Elastic"
    Density {RHO}
    Bulk Modulus 130.0e9
    Shear Modulus 78.0e9
Blocks
  Bar
    Block Names "block_1"
    Material "Steel"
    Horizon {1.75}
Boundary Conditions
  Left Node Set "1 5 9 13"
  Push
    Type "Initial Velocity"
    Node Set "Left Node Set"
    Coordinate "x"
    Value "{RHO/RHO}.0"
Solver
  Final Time 1.0e-5
  Verlet
    Fixed dt 1.0e-6
Output
  Output Filename "bar"
  Output Frequency 5
  Output Variables
    Displacement true
    Velocity true
    Dilatation true
"#;

#[test]
fn free_format_deck_with_variables_runs() {
    let (out, dir) = run_deck("deck.peridigm", GOOD_FREE);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = peridigm::exodus::read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(file.times.len(), 3);
}

#[test]
fn convert_writes_an_equivalent_yaml_deck() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.peridigm"), GOOD_FREE).unwrap();
    let out = run_in(dir.path(), &["convert", "deck.peridigm", "--to", "yaml"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let yaml = String::from_utf8(out.stdout).unwrap();
    assert!(
        yaml.starts_with("# Converted from deck.peridigm by `peridigm convert`.\n"),
        "{yaml}"
    );
    assert!(yaml.contains("\n      Density: {7800}\n"), "{yaml}");
    assert!(yaml.contains("\n      Horizon: 1.75\n"), "{yaml}");
    let out = run_in(
        dir.path(),
        &[
            "convert",
            "deck.peridigm",
            "--to",
            "yaml",
            "-o",
            "deck.yaml",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty());
    assert_eq!(
        std::fs::read_to_string(dir.path().join("deck.yaml")).unwrap(),
        yaml
    );
    let run = run_in(dir.path(), &["deck.yaml"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );

    let out = run_in(dir.path(), &["convert", "deck.peridigm", "--to", "json"]);
    assert_eq!(out.status.code(), Some(2));
    let out = run_in(dir.path(), &["convert", "absent.xml", "--to", "yaml"]);
    assert_error(&out, 2, &["absent.xml"]);
}

#[test]
fn non_finite_initial_condition_names_the_condition_point_and_time() {
    // sqrt(x - 1) is NaN at x = 0.5, the first point of the left face.
    let bad = GOOD.replace("Value: \"1.0\"", "Value: \"sqrt(x - 1)\"");
    let (out, dir) = run_deck("deck.yaml", &bad);
    assert_error(
        &out,
        2,
        &[
            "boundary condition 'Push' is NaN at point 1 (x = 0.5, y = 0.5, z = 0.5) at time \
             t = 0e0: its Value divides by zero",
        ],
    );
    assert!(
        !dir.path().join("bar.e").exists(),
        "stopped before any output"
    );
}

#[test]
fn non_finite_prescribed_displacement_is_reported_with_its_time() {
    let bad = GOOD.replace(
        "      Type: \"Initial Velocity\"\n",
        "      Type: \"Prescribed Displacement\"\n",
    );
    let bad = bad.replace("Value: \"1.0\"", "Value: \"sqrt(5.5e-6 - t)\"");
    let (out, _d) = run_deck("deck.yaml", &bad);
    // Steps of 1e-6: t = 6e-6 is the first time past 5.5e-6.
    assert_error(
        &out,
        2,
        &[
            "boundary condition 'Push' is NaN at point 1 (x = 0.5",
            "at time t = 6e-6",
        ],
    );
}

#[test]
fn infinite_body_force_is_reported() {
    let bad = GOOD.replace(
        "      Type: \"Initial Velocity\"\n",
        "      Type: \"Body Force\"\n",
    );
    let bad = bad.replace("Value: \"1.0\"", "Value: \"1/(y - 1.5)\"");
    let (out, _d) = run_deck("deck.yaml", &bad);
    assert_error(
        &out,
        2,
        &[
            "boundary condition 'Push' is inf at point 5 (x = 0.5, y = 1.5, z = 0.5) at time t = 0e0",
        ],
    );
}

/// Under `mpirun -np 2` a build without the `mpi` feature would run the whole deck twice into
/// the same files: it refuses, names the feature and writes nothing. (OpenMPI's launcher
/// tells each rank the rank count in `OMPI_COMM_WORLD_SIZE`, MPICH's and Slurm's in
/// `PMI_SIZE`.)
#[cfg(not(feature = "mpi"))]
#[test]
fn mpirun_without_the_mpi_feature_is_refused() {
    for var in ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE"] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("deck.yaml"), GOOD).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
            .arg("deck.yaml")
            .current_dir(dir.path())
            .env(var, "2")
            .output()
            .expect("the peridigm binary runs");
        assert_error(&out, 3, &["2 MPI ranks", "--features mpi"]);
        assert!(!dir.path().join("bar.e").exists(), "{var}: nothing written");
        // One rank is a serial run.
        let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
            .arg("deck.yaml")
            .current_dir(dir.path())
            .env(var, "1")
            .output()
            .expect("the peridigm binary runs");
        assert!(out.status.success(), "{var}=1: {out:?}");
    }
}
