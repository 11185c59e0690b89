//! `User Correspondence` (DLR's Peridigm fork) end to end: user routines written in C
//! (`tests/user_material/`), built with the system's `cc`, loaded at run time.
//!
//! A routine that reproduces `Elastic Correspondence` gives the same displacements, velocities,
//! forces and stresses as the built-in model to 1e-12 (relative to each field's largest value)
//! over a 100-step free vibration; so does one that keeps its stress in its state variables
//! (which holds only if every call gets the state of the last accepted step). Broken input is
//! a clear error: a missing library or routine is exit 2 naming both, a routine returning NaN
//! exit 1 naming the library, the symbol and the point.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use peridigm::exodus::read_exodus;

#[path = "common/user_material.rs"]
mod user_material;

const BIN: &str = env!("CARGO_BIN_EXE_peridigm");

/// A 5×5×5 cube set vibrating by an initial velocity (shear, stretch and spin), 100 Verlet
/// steps, a frame every 10; `material` is the body of the material list.
fn deck(material: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 5.0
      Y Length: 5.0
      Z Length: 5.0
      Number Points X: 5
      Number Points Y: 5
      Number Points Z: 5
  Materials:
    My Material:
{material}
  Blocks:
    All:
      Block Names: "block_1"
      Material: "My Material"
      Horizon: 1.75
  Boundary Conditions:
    Spin And Shear X:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "2.0*(y-2.5) + 0.5*z"
    Stretch Y:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "-2.0*(x-2.5) + 1.0*(y-2.5)"
    Shear Z:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "0.3*x*y"
  Solver:
    Final Time: 2.0e-4
    Verlet:
      Fixed dt: 2.0e-6
  Output:
    Output File Type: "ExodusII"
    Output Filename: "cube"
    Output Frequency: 10
    Output Variables:
      Displacement: true
      Velocity: true
      Force: true
      Unrotated_Cauchy_Stress: true
      Cauchy_Stress: true
"#
    )
}

const K: f64 = 130.0e9;
const G: f64 = 78.0e9;

fn elastic() -> String {
    format!(
        "      Material Model: \"Elastic Correspondence\"\n      Density: 7800.0\n      \
         Bulk Modulus: {K:e}\n      Shear Modulus: {G:e}\n      Hourglass Coefficient: 0.0"
    )
}

fn user(library: &Path, extra: &str) -> String {
    format!(
        "      Material Model: \"User Correspondence\"\n      Density: 7800.0\n      \
         Bulk Modulus: {K:e}\n      Shear Modulus: {G:e}\n      Number of Properties: 2\n      \
         Prop_1: {K:e}\n      Prop_2: {G:e}\n      User Library: \"{}\"\n{extra}",
        library.display()
    )
}

/// Writes `text` as `deck.yaml` in a fresh folder and runs the binary there.
fn run(text: &str) -> (tempfile::TempDir, Output) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), text).unwrap();
    let out = Command::new(BIN)
        .arg("deck.yaml")
        .current_dir(dir.path())
        .env_remove("PERIDIGM_USER_LIBRARY")
        .output()
        .unwrap();
    (dir, out)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn library(name: &str) -> PathBuf {
    user_material::build(name).unwrap_or_else(|e| panic!("{e}"))
}

/// Every frame of every nodal and element variable of `a` equals `b`'s to `tol` times the
/// variable's largest magnitude; returns the number of values compared.
fn assert_same_results(a: &Path, b: &Path, tol: f64) -> usize {
    let fa = read_exodus(a).unwrap();
    let fb = read_exodus(b).unwrap();
    assert_eq!(fa.times, fb.times);
    assert!(fa.times.len() >= 11, "{} frames", fa.times.len());
    let mut compared = 0;
    let mut check = |name: &str, va: Vec<Vec<f64>>, vb: Vec<Vec<f64>>| {
        let scale = va.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            scale > 0.0,
            "{name} is zero everywhere: the test would prove nothing"
        );
        for (step, (ra, rb)) in va.iter().zip(&vb).enumerate() {
            for (i, (x, y)) in ra.iter().zip(rb).enumerate() {
                assert!(
                    (x - y).abs() <= tol * scale,
                    "{name} of point {} at frame {step}: {x} vs {y} (scale {scale})",
                    i + 1
                );
                compared += 1;
            }
        }
    };
    for (k, name) in fa.nodal_var_names.iter().enumerate() {
        let kb = fb.nodal_var_names.iter().position(|n| n == name).unwrap();
        let steps = fa.times.len();
        check(
            name,
            (0..steps).map(|s| fa.nodal_var(s, k)).collect(),
            (0..steps).map(|s| fb.nodal_var(s, kb)).collect(),
        );
    }
    for (k, name) in fa.element_var_names.iter().enumerate() {
        let kb = fb.element_var_names.iter().position(|n| n == name).unwrap();
        let steps = fa.times.len();
        let values = |f: &peridigm::exodus::ExodusFile, k: usize, s: usize| -> Vec<f64> {
            f.element_var(s, k)
                .into_iter()
                .map(|v| v.unwrap())
                .collect()
        };
        check(
            name,
            (0..steps).map(|s| values(&fa, k, s)).collect(),
            (0..steps).map(|s| values(&fb, kb, s)).collect(),
        );
    }
    compared
}

#[test]
fn a_user_routine_reproducing_elastic_correspondence_matches_it_over_100_steps() {
    let lib = library("elastic_umat");
    let (builtin, out) = run(&deck(&elastic()));
    assert!(out.status.success(), "{}", stderr(&out));
    let (by_user, out) = run(&deck(&user(&lib, "")));
    assert!(out.status.success(), "{}", stderr(&out));
    let n = assert_same_results(
        &by_user.path().join("cube.e"),
        &builtin.path().join("cube.e"),
        1e-12,
    );
    assert!(n > 10_000, "{n}");
}

/// The fork's correspondence base class stabilises `User Correspondence` as every other
/// classic correspondence model (`Peridigm_CorrespondenceMaterial.cpp`): with each
/// `Stabilizaton Type` the routine that reproduces `Elastic Correspondence` still matches the
/// built-in model given the same stabilisation.
#[test]
fn each_stabilization_type_stabilizes_a_user_routine_as_the_built_in_model() {
    let lib = library("elastic_umat");
    // A non-affine velocity (x y z), so the stabilisations have something to resist.
    let cube = |material: &str| {
        deck(material).replace(
            "Value: \"2.0*(y-2.5) + 0.5*z\"",
            "Value: \"2.0*(y-2.5) + 0.5*z + 0.2*(x-2.5)*(y-2.5)*(z-2.5)\"",
        )
    };
    let last_force_x = |dir: &Path| {
        let f = read_exodus(&dir.join("cube.e")).unwrap();
        let k = f
            .nodal_var_names
            .iter()
            .position(|n| n == "ForceX")
            .unwrap();
        f.nodal_var(f.times.len() - 1, k)
    };
    let (plain, out) = run(&cube(&elastic()));
    assert!(out.status.success(), "{}", stderr(&out));
    let plain = last_force_x(plain.path());
    let scale = plain.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for stab in ["Global Stiffness", "State Based", "Bond Based"] {
        let keys =
            format!("      Stabilizaton Type: \"{stab}\"\n      Hourglass Coefficient: 0.5\n");
        let builtin_material = elastic().replace("      Hourglass Coefficient: 0.0", &keys);
        let (builtin, out) = run(&cube(builtin_material.trim_end()));
        assert!(out.status.success(), "{stab}: {}", stderr(&out));
        let change = last_force_x(builtin.path())
            .iter()
            .zip(&plain)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            change > 1e-6 * scale,
            "{stab} changes nothing: {change} of {scale}"
        );
        let (by_user, out) = run(&cube(user(&lib, &keys).trim_end()));
        assert!(out.status.success(), "{stab}: {}", stderr(&out));
        assert!(!stderr(&out).contains("has no effect"), "{}", stderr(&out));
        assert_same_results(
            &by_user.path().join("cube.e"),
            &builtin.path().join("cube.e"),
            1e-12,
        );
    }
}

#[test]
fn state_variables_carry_the_state_of_the_last_accepted_step() {
    // The routine ignores STRESS and integrates its own copy in STATEV(1..6): wrong or stale
    // state variables (N and NP1 mixed up, or not kept) would change every later stress.
    let lib = library("elastic_state_umat");
    let (builtin, out) = run(&deck(&elastic()));
    assert!(out.status.success(), "{}", stderr(&out));
    let (by_user, out) = run(&deck(&user(&lib, "      Number of State Vars: 7")));
    assert!(out.status.success(), "{}", stderr(&out));
    assert_same_results(
        &by_user.path().join("cube.e"),
        &builtin.path().join("cube.e"),
        1e-12,
    );
}

#[test]
fn a_routine_returning_nan_stops_the_run_naming_library_symbol_and_point() {
    let lib = library("nan_umat");
    let material = format!(
        "      Material Model: \"User Correspondence\"\n      Density: 7800.0\n      \
         Young's Modulus: 2.0e9\n      Poisson's Ratio: 0.25\n      Number of Properties: 2\n      \
         Prop_1: 1.0e-5\n      Prop_2: 17.0\n      User Library: \"{}\"",
        lib.display()
    );
    let (_dir, out) = run(&deck(&material));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("`umat_`"), "{err}");
    assert!(err.contains(&lib.display().to_string()), "{err}");
    // NOEL 17 is the 18th point of the block (the fork's NOEL counts from 0).
    assert!(err.contains("STRESS(2) at point 18"), "{err}");
}

#[test]
fn a_missing_library_or_routine_is_a_deck_error_naming_it() {
    let missing = Path::new("/nonexistent/libnothing.so");
    let (_dir, out) = run(&deck(&user(missing, "")));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("/nonexistent/libnothing.so"), "{err}");
    assert!(err.contains("User Library"), "{err}");

    let lib = library("no_umat");
    let (_dir, out) = run(&deck(&user(&lib, "")));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("`umat_`"), "{err}");
    assert!(err.contains(&lib.display().to_string()), "{err}");
}

#[test]
fn the_library_comes_from_the_environment_when_the_deck_names_none() {
    let lib = library("elastic_umat");
    let material = user(&lib, "");
    let material: String = material
        .lines()
        .filter(|l| !l.contains("User Library"))
        .collect::<Vec<_>>()
        .join("\n");
    let (_dir, out) = run(&deck(&material));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("PERIDIGM_USER_LIBRARY"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), deck(&material)).unwrap();
    let out = Command::new(BIN)
        .arg("deck.yaml")
        .current_dir(dir.path())
        .env("PERIDIGM_USER_LIBRARY", &lib)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn property_and_state_counts_are_checked_as_the_fork_checks_them() {
    let lib = library("elastic_umat");
    let cases = [
        // The fork: "The number properties must be greater than zero".
        (
            user(&lib, "").replace("Number of Properties: 2", "Number of Properties: 0"),
            2,
            "Number of Properties",
        ),
        // Prop_3 is required once N = 3 (params.get<double> throws in the fork).
        (
            user(&lib, "").replace("Number of Properties: 2", "Number of Properties: 3"),
            2,
            "Prop_3",
        ),
        (
            user(&lib, "      Number of State Vars: 0"),
            2,
            "Number of State Vars",
        ),
        (user(&lib, "      Plane Stress: true"), 3, "Plane Stress"),
        // Not a key of the model and no misspelling of one: ignored with a warning, as the
        // fork ignores it.
        (user(&lib, "      Yield Stress: 1.0e8"), 0, "Yield Stress"),
    ];
    for (material, code, needle) in cases {
        let (_dir, out) = run(&deck(&material));
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(code), "{needle}: {err}");
        assert!(err.contains(needle), "{needle}: {err}");
    }
}

#[test]
fn properties_beyond_the_count_are_accepted_with_a_warning() {
    let lib = library("elastic_umat");
    let (_dir, out) = run(&deck(&user(&lib, "      Prop_3: 5.0")));
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: deck.yaml:") && err.contains("`Prop_3` is not passed"),
        "{err}"
    );
}

#[test]
fn the_forks_other_models_are_unsupported_naming_the_fork() {
    for model in ["FEM Elastic Material", "Thermal Elastic"] {
        let material = format!(
            "      Material Model: \"{model}\"\n      Density: 7800.0\n      \
             Bulk Modulus: 1.0e9\n      Shear Modulus: 1.0e9"
        );
        let (_dir, out) = run(&deck(&material));
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(3), "{model}: {err}");
        assert!(err.contains(model), "{err}");
        assert!(err.contains("PeriHub/Peridigm"), "{err}");
        assert!(!err.contains("did you mean"), "{err}");
    }
}
