//! The material keywords of issue 7 end to end: each deck is run through the library and its
//! Exodus output read back, or its error checked (spec §3.3–3.5, §3.9, §3.10, §8.2).
use std::path::Path;

use peridigm::exodus::{ExodusFile, read_exodus};

/// Runs a YAML deck in a fresh directory, returning the directory and the outcome.
fn run_yaml(deck: &str) -> (tempfile::TempDir, Result<(), String>) {
    let dir = tempfile::tempdir().unwrap();
    let result = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml"))
        .map_err(|e| e.to_string())
        .and_then(|d| {
            peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
                .map_err(|e| e.to_string())
        })
        .and_then(|mut s| s.run(&mut |_| {}).map(|_| ()).map_err(|e| e.to_string()));
    (dir, result)
}

fn element(f: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no {name} in {:?}", f.element_var_names));
    f.element_var(step, k)
        .into_iter()
        .map(|v| v.unwrap())
        .collect()
}

fn nodal(f: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = f
        .nodal_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no {name} in {:?}", f.nodal_var_names));
    f.nodal_var(step, k)
}

/// A 4×4×4 cube of unit cells, horizon 1.75, with `material` as the material body (indented
/// six spaces), the right face (x > 3) pulled in x at 0.01 per unit time, 20 Verlet steps and
/// the given output variables.
fn cube_deck(material: &str, outputs: &[&str], extra_bc: &str) -> String {
    let outputs: String = outputs
        .iter()
        .map(|o| format!("      {o}: true\n"))
        .collect();
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 4.0
      Y Length: 4.0
      Z Length: 4.0
      Number Points X: 4
      Number Points Y: 4
      Number Points Z: 4
  Materials:
    M:
{material}
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.75
  Boundary Conditions:
    Right Node Set: "4 8 12 16 20 24 28 32 36 40 44 48 52 56 60 64"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Right Node Set"
      Coordinate: "x"
      Value: "0.01*t"
{extra_bc}
  Solver:
    Final Time: 0.2
    Verlet:
      Fixed dt: 0.01
  Output:
    Output File Type: "ExodusII"
    Output Filename: "out"
    Output Frequency: 10
    Output Variables:
      Displacement: true
{outputs}"#
    )
}

/// Steel's moduli with a density 10⁴ times steel's, so that the decks' `Fixed dt` of 0.01 is
/// below the stable time step (1.01e-2): a larger step moves points more than a horizon per
/// step, which stops the run (`run::stop`).
const STEEL: &str =
    "      Density: 7.8e7\n      Bulk Modulus: 130.0e9\n      Shear Modulus: 78.0e9\n";

/// A complete `Viscoplastic Needleman Correspondence` parameter set (Peridigm's
/// ViscoplasticNeedlemanFullyPrescribedTension values).
const NEEDLEMAN: &str = "      Hourglass Coefficient: 0.0\n      Yield Stress: 460.0e6\n      Strain Hardening Exponent: 0.1\n      Rate Hardening Exponent: 0.01\n      Reference Strain Rate: 0.001\n      Reference Strain 0: 0.00218\n      Reference Strain 1: 0.436\n";

fn material(model: &str, extra: &str) -> String {
    format!("      Material Model: \"{model}\"\n{STEEL}{extra}")
}

#[test]
fn elastic_plastic_runs_and_writes_lambda() {
    // A low yield stress so the pulled face yields: λ > 0 somewhere, never negative.
    let m = material("Elastic Plastic", "      Yield Stress: 1.0e3\n");
    let (dir, r) = run_yaml(&cube_deck(&m, &["Lambda", "Dilatation"], ""));
    r.unwrap();
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    let lambda = element(&f, 2, "Lambda");
    assert!(lambda.iter().all(|l| *l >= 0.0));
    assert!(lambda.iter().any(|l| *l > 0.0), "{lambda:?}");
    // Disable Plasticity: never plastic, whatever the yield stress.
    let m = material(
        "Elastic Plastic",
        "      Yield Stress: 1.0e3\n      Disable Plasticity: true\n      Apply Shear Correction Factor: true\n",
    );
    let (dir, r) = run_yaml(&cube_deck(&m, &["Lambda"], ""));
    r.unwrap();
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    assert!(element(&f, 2, "Lambda").iter().all(|l| *l == 0.0));
}

#[test]
fn elastic_plastic_hardening_writes_its_correction_factor() {
    let m = material(
        "Elastic Plastic Hardening",
        "      Yield Stress: 1.0e3\n      Hardening Modulus: 1.0e9\n",
    );
    let (dir, r) = run_yaml(&cube_deck(&m, &["Lambda", "Surface_Correction_Factor"], ""));
    r.unwrap();
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    let s = element(&f, 0, "Surface_Correction_Factor");
    // Surface points lack neighbours, so their shear response is corrected upwards.
    assert!(s.iter().all(|v| v.is_finite() && *v > 0.0));
    assert!(s.iter().any(|v| (*v - 1.0).abs() > 0.05), "{s:?}");
    assert!(element(&f, 2, "Lambda").iter().any(|l| *l > 0.0));
    // Without the correction it is 1 everywhere.
    let m = material(
        "Elastic Plastic Hardening",
        "      Yield Stress: 1.0e3\n      Hardening Modulus: 1.0e9\n      Apply Shear Correction Factor: false\n",
    );
    let (dir, r) = run_yaml(&cube_deck(&m, &["Surface_Correction_Factor"], ""));
    r.unwrap();
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    assert!(
        element(&f, 0, "Surface_Correction_Factor")
            .iter()
            .all(|v| *v == 1.0)
    );
}

#[test]
fn viscoelastic_runs_with_either_spelling_of_tau_b() {
    for tau in ["tau b", "tau_b"] {
        let m = material(
            "Viscoelastic",
            &format!("      lambda_i: 0.5\n      {tau}: 0.05\n"),
        );
        let (dir, r) = run_yaml(&cube_deck(&m, &["Dilatation"], ""));
        r.unwrap();
        let f = read_exodus(&dir.path().join("out.e")).unwrap();
        assert!(element(&f, 2, "Dilatation").iter().any(|d| *d != 0.0));
    }
}

#[test]
fn pals_writes_its_multipliers_and_normalizations() {
    let m = material(
        "Pals",
        "      Dilatation Influence Function: \"One\"\n      Deviatoric Influence Function: \"Gaussian\"\n",
    );
    let outputs = [
        "Dilatation_Normalization",
        "Deviatoric_Normalization",
        "Lagrange_Multiplier_Dilatation_1",
        "Lagrange_Multiplier_Deviatoric_6",
        "Pals_Pressure",
        "Stored_Elastic_Energy_Density",
        "Weighted_Volume",
    ];
    let (dir, r) = run_yaml(&cube_deck(&m, &outputs, ""));
    r.unwrap();
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    assert!(
        element(&f, 0, "Dilatation_Normalization")
            .iter()
            .all(|v| *v == 1.0)
    );
    assert!(
        element(&f, 0, "Deviatoric_Normalization")
            .iter()
            .all(|v| *v == 1.0)
    );
    assert!(
        element(&f, 0, "Lagrange_Multiplier_Dilatation_1")
            .iter()
            .all(|v| v.is_finite() && *v != 0.0)
    );
    assert!(
        element(&f, 2, "Stored_Elastic_Energy_Density")
            .iter()
            .any(|v| *v > 0.0)
    );
    assert!(
        element(&f, 0, "Weighted_Volume")
            .iter()
            .all(|v| v.is_finite() && *v > 0.0)
    );
}

#[test]
fn temperature_conditions_set_temperature_and_its_change() {
    // Initial Temperature sets T once; Prescribed Temperature sets T = g(t) and
    // ΔT = g(t) − g(0), not relative to the initial temperature (spec §8.2).
    let bc = r#"    All Node Set: "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64"
    Start:
      Type: "Initial Temperature"
      Node Set: "All Node Set"
      Value: "300.0"
    Heat:
      Type: "Prescribed Temperature"
      Node Set: "Right Node Set"
      Value: "500.0 + 1000.0*t""#;
    let m = material("Elastic", "      Thermal Expansion Coefficient: 1.0e-5\n");
    let (dir, r) = run_yaml(&cube_deck(&m, &["Temperature", "Temperature_Change"], bc));
    r.unwrap();
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    let right = |i: usize| (i + 1).is_multiple_of(4);
    for (step, t) in [(0, 0.0), (2, 0.2)] {
        let temp = nodal(&f, step, "Temperature");
        let change = nodal(&f, step, "Temperature_Change");
        for i in 0..64 {
            if right(i) {
                assert!((temp[i] - (500.0 + 1000.0 * t)).abs() < 1e-9, "{step} {i}");
                assert!((change[i] - 1000.0 * t).abs() < 1e-9);
            } else {
                assert_eq!((temp[i], change[i]), (300.0, 0.0));
            }
        }
    }
}

fn error_of(material_body: &str) -> String {
    let (_, r) = run_yaml(&cube_deck(material_body, &[], ""));
    r.expect_err("the deck is rejected")
}

#[test]
fn a_parameter_a_model_does_not_take_is_an_error() {
    let cases = [
        (
            material(
                "Elastic Plastic",
                "      Yield Stress: 1.0e6\n      Thermal Expansion Coefficient: 1.0e-5\n",
            ),
            "Thermal Expansion Coefficient",
        ),
        (
            material(
                "Viscoelastic",
                "      lambda_i: 0.5\n      tau b: 1.0\n      Apply Shear Correction Factor: false\n",
            ),
            "Apply Shear Correction Factor",
        ),
        (
            material(
                "Viscoelastic",
                "      lambda_i: 0.5\n      tau b: 1.0\n      Apply Automatic Differentiation Jacobian: false\n",
            ),
            "Apply Automatic Differentiation Jacobian",
        ),
        (
            material("Viscoelastic", "      lambda_i: 1.5\n      tau b: 1.0\n"),
            "lambda_i",
        ),
        (material("Viscoelastic", "      lambda_i: 0.5\n"), "tau b"),
        (material("Elastic Plastic", ""), "Yield Stress"),
        (
            material("Elastic Plastic Hardening", "      Yield Stress: 1.0e6\n"),
            "Hardening Modulus",
        ),
        (
            material("Pals", "      Deviatoric Influence Function: \"zeta*2\"\n"),
            "Deviatoric Influence Function",
        ),
        // Every Needleman parameter is required (Peridigm reads each with no default).
        (
            material(
                "Viscoplastic Needleman Correspondence",
                &NEEDLEMAN.replace("      Reference Strain Rate: 0.001\n", ""),
            ),
            "Reference Strain Rate",
        ),
        (
            material(
                "Viscoplastic Needleman Correspondence",
                &NEEDLEMAN.replace("Reference Strain 1: 0.436", "Reference Strain 1: 0.0"),
            ),
            "Reference Strain 1",
        ),
    ];
    for (body, key) in cases {
        let e = error_of(&body);
        assert!(e.contains(key), "expected an error naming {key}, got: {e}");
        assert!(
            e.contains("deck.yaml:"),
            "the error names the deck line: {e}"
        );
    }
}

/// The warnings of preparing `deck` (it must prepare).
fn warnings_of(deck: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml")).unwrap();
    let sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .unwrap_or_else(|e| panic!("the deck prepares: {e}"));
    sim.warnings().to_vec()
}

/// A key a model does not read, and that is no misspelling of one it reads, is ignored by
/// Peridigm (its materials read their keys with `get` and never look at the rest): the deck
/// runs, with a warning naming the key, its line and what the list reads.
#[test]
fn a_parameter_a_model_does_not_read_is_ignored_with_a_warning() {
    let cases = [
        (
            material(
                "Elastic Plastic",
                "      Yield Stress: 1.0e6\n      Hardening Modulus: 1.0e9\n",
            ),
            "Hardening Modulus",
        ),
        (
            material(
                "Elastic Plastic",
                "      Yield Stress: 1.0e6\n      Thickness: 0.1\n",
            ),
            "Thickness",
        ),
        (
            material("Elastic", "      Yield Stress: 1.0e6\n"),
            "Yield Stress",
        ),
        (
            material("Pals", "      Yield Stress: 1.0e6\n"),
            "Yield Stress",
        ),
        (
            material(
                "Isotropic Hardening Correspondence",
                "      Hourglass Coefficient: 0.0\n      Yield Stress: 1.0e6\n      Hardening Modulus: 1.0e9\n      Rate Hardening Exponent: 0.01\n",
            ),
            "Rate Hardening Exponent",
        ),
        // Viscoplastic Needleman Correspondence reads no Hardening Modulus, and Isotropic
        // Hardening Correspondence none of Needleman's parameters.
        (
            material(
                "Viscoplastic Needleman Correspondence",
                &format!("{NEEDLEMAN}      Hardening Modulus: 1.0e9\n"),
            ),
            "Hardening Modulus",
        ),
        // What PeriHub writes on every material.
        (
            material("Elastic", "      Stabilizaton Type: \"Global Stiffness\"\n"),
            "Stabilizaton Type",
        ),
    ];
    for (body, key) in cases {
        let warnings = warnings_of(&cube_deck(&body, &[], ""));
        let w = warnings
            .iter()
            .find(|w| w.contains(key))
            .unwrap_or_else(|| panic!("a warning naming {key}: {warnings:?}"));
        assert!(
            w.starts_with("deck.yaml:") && w.contains("has no effect"),
            "{w}"
        );
    }
    // A misspelling of a key the model reads stays an error (Peridigm would drop the setting).
    let e = error_of(&material("Elastic Plastic", "      Yeild Stress: 1.0e6\n"));
    assert!(e.contains("did you mean 'Yield Stress'"), "{e}");
}

#[test]
fn out_of_scope_models_are_not_supported() {
    for model in [
        "LCM",
        "Vector Poisson",
        "Pressure Dependent Elastic Plastic",
    ] {
        let e = error_of(&material(model, ""));
        assert!(
            e.contains(model) && e.contains("not supported"),
            "{model}: {e}"
        );
    }
}

#[test]
fn bond_fields_are_not_output_variables() {
    let m = material("Viscoelastic", "      lambda_i: 0.5\n      tau b: 1.0\n");
    let (_, r) = run_yaml(&cube_deck(&m, &["Deviatoric_Back_Extension"], ""));
    let e = r.unwrap_err();
    assert!(
        e.contains("Deviatoric_Back_Extension") && e.contains("bond field"),
        "{e}"
    );
}

#[test]
fn two_lps_models_in_one_deck_each_keep_their_dilatation() {
    // A line of six points, the left three `Elastic`, the right three `Elastic Plastic` with
    // plasticity disabled (the same force as `Elastic` with ω = 1), under a uniform stretch:
    // on a line every bond is along x, so θ = 3ε at every point of both blocks, and neither
    // model may overwrite the other's θ.
    let dir = tempfile::tempdir().unwrap();
    let mesh: String = (0..6)
        .map(|i| format!("{i}.0 0.0 0.0 {} 1.0\n", if i < 3 { 1 } else { 2 }))
        .collect();
    std::fs::write(dir.path().join("line.txt"), mesh).unwrap();
    let deck = format!(
        r#"Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "line.txt"
  Materials:
    E:
      Material Model: "Elastic"
{STEEL}    EP:
      Material Model: "Elastic Plastic"
{STEEL}      Yield Stress: 1.0
      Disable Plasticity: true
  Blocks:
    Left:
      Block Names: "block_1"
      Material: "E"
      Horizon: 1.5
    Right:
      Block Names: "block_2"
      Material: "EP"
      Horizon: 1.5
  Boundary Conditions:
    All Node Set: "1 2 3 4 5 6"
    Stretch:
      Type: "Initial Displacement"
      Node Set: "All Node Set"
      Coordinate: "x"
      Value: "0.001*x"
  Solver:
    Final Time: 1.0e-9
    Verlet:
      Fixed dt: 1.0e-9
  Output:
    Output File Type: "ExodusII"
    Output Filename: "out"
    Output Frequency: 1
    Output Variables:
      Dilatation: true
      Lambda: true
"#
    );
    let result = peridigm::deck::parse_yaml(&deck, Path::new("deck.yaml"))
        .map_err(|e| e.to_string())
        .and_then(|d| {
            peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
                .map_err(|e| e.to_string())
        })
        .and_then(|mut s| s.run(&mut |_| {}).map(|_| ()).map_err(|e| e.to_string()));
    result.unwrap();
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    let theta = element(&f, 0, "Dilatation");
    assert!(theta.iter().all(|t| (t - 0.003).abs() < 1e-12), "{theta:?}");
    // Lambda is held by the Elastic Plastic block only (truth table), as in the Bar gold.
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == "Lambda")
        .unwrap();
    let lambda = f.element_var(0, k);
    assert!(lambda[..3].iter().all(Option::is_none) && lambda[3..].iter().all(Option::is_some));
}

#[test]
fn material_state_carries_over_a_restart() {
    // 32 steps of Δt = 2⁻⁷ in one run, or 16 + 16 with a restart between: the plastic
    // multiplier, the plastic and back extensions (through the force) and the temperatures
    // must carry over, so the last frames agree to the bit.
    let heat = r#"    All Node Set: "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64"
    Heat:
      Type: "Prescribed Temperature"
      Node Set: "All Node Set"
      Value: "100.0*t""#;
    for (model, extra, outputs) in [
        (
            "Elastic Plastic",
            "      Yield Stress: 1.0e3\n",
            vec!["Lambda", "Force_Density"],
        ),
        (
            "Viscoelastic",
            "      lambda_i: 0.5\n      tau b: 0.05\n",
            vec!["Dilatation", "Force_Density", "Temperature"],
        ),
    ] {
        let m = material(model, extra);
        let base = cube_deck(
            &m,
            &outputs,
            if model == "Viscoelastic" { heat } else { "" },
        )
        .replace("Fixed dt: 0.01", "Fixed dt: 0.0078125")
        .replace("Output Frequency: 10", "Output Frequency: 16");
        let timed = |t0: &str, tf: &str, restart: bool| {
            let mut d = base.replace(
                "    Final Time: 0.2\n",
                &format!("    Initial Time: {t0}\n    Final Time: {tf}\n"),
            );
            if restart {
                d.push_str("  Restart:\n    Restart: true\n");
            }
            d
        };
        let (full_dir, r) = run_yaml(&timed("0.0", "0.25", false));
        r.unwrap();
        let dir = tempfile::tempdir().unwrap();
        for (t0, tf) in [("0.0", "0.125"), ("0.125", "0.25")] {
            let deck =
                peridigm::deck::parse_yaml(&timed(t0, tf, true), Path::new("deck.yaml")).unwrap();
            let mut sim =
                peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
            sim.run(&mut |_| {}).unwrap();
        }
        let full = read_exodus(&full_dir.path().join("out.e")).unwrap();
        let split = read_exodus(&dir.path().join("out.e")).unwrap();
        let last = full.num_steps() - 1;
        assert_eq!(split.num_steps(), full.num_steps(), "{model}");
        for name in &full.element_var_names {
            let (a, b) = (element(&full, last, name), element(&split, last, name));
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{model}: {name}"
            );
        }
        for name in &full.nodal_var_names {
            let (a, b) = (nodal(&full, last, name), nodal(&split, last, name));
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{model}: {name}"
            );
        }
        if model == "Elastic Plastic" {
            assert!(element(&full, last, "Lambda").iter().any(|l| *l > 0.0));
        }
    }
}
