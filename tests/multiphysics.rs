//! The `Multiphysics` deck section (issue 22 item 4), as far as this build goes: Peridigm's
//! own checks of the key (`src/core/Peridigm.cpp`, the constructor) give exit 2 where Peridigm
//! rejects the deck, and a deck Peridigm would run stops with exit 3 naming `Multiphysics`
//! (its coupled fluid-pressure QuasiStatic solve is not implemented; see
//! `src/world/multiphysics.rs`).
use std::process::Command;

/// Upstream's Multiphysics_QS_3x2x2 problem (`test/regression/Multiphysics_QS_3x2x2`) as YAML,
/// with `{TOP}` added at the top level and `{NAME}` as the material entry's name.
const DECK: &str = r#"Peridigm:
{TOP}  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: -1.5
      Y Origin: -1.0
      Z Origin: -1.0
      X Length: 3.0
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 3
      Number Points Y: 2
      Number Points Z: 2
  Materials:
    {NAME}:
      Material Model: "{MODEL}"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
{FLUID}  Blocks:
    My Group of Blocks:
      Block Names: "block_1"
      Material: "{NAME}"
      Horizon: 1.75
  Boundary Conditions:
    Min X Node Set: "1 4 7 10"
    Max X Node Set: "3 6 9 12"
    Prescribed Displacement Min X Face:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.0"
{BC}  Solver:
    Initial Time: 0.0
    Final Time: 0.00005
    QuasiStatic:
      Number of Load Steps: 20
      Absolute Tolerance: 1.0e-2
      Maximum Solver Iterations: 10
  Output:
    Output File Type: "ExodusII"
    Output Filename: "Multiphysics_QS_3x2x2"
    Output Frequency: 1
    Output Variables:
      Displacement: true
"#;

const FLUID: &str = r#"      Multiphysics: 1
      Apply Automatic Differentiation Jacobian: true
      Permeability: 1.e-12
      Fluid density: 1.e-9
      Fluid dynamic viscosity: 1.e-8
      Fluid compressibility: 1.e-9
      Fluid Reynolds viscosity temperature effect: 0.0
      Fluid linear thermal expansion: 0.0
      Permeability curve inflection damage: 0.10
      Max permeability: 1.0
      Permeability alpha: 0.25
"#;

const PRESSURE_BC: &str = r#"    Prescribed Pressure Min X Face:
      Type: "Prescribed Fluid Pressure U"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.1*t/0.00005"
"#;

struct Case<'a> {
    top: &'a str,
    name: &'a str,
    model: &'a str,
    fluid: &'a str,
    bc: &'a str,
}

const UPSTREAM: Case = Case {
    top: "  Multiphysics: 1\n",
    name: "My Multiphysics Elastic Material",
    model: "Multiphysics Elastic",
    fluid: FLUID,
    bc: PRESSURE_BC,
};

/// Runs the deck; (exit code, stderr).
fn run(c: &Case) -> (Option<i32>, String) {
    let deck = DECK
        .replace("{TOP}", c.top)
        .replace("{NAME}", c.name)
        .replace("{MODEL}", c.model)
        .replace("{FLUID}", c.fluid)
        .replace("{BC}", c.bc);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), deck).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(dir.path())
        .output()
        .expect("the peridigm binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn upstream_multiphysics_deck_is_not_implemented_naming_the_key() {
    let (code, stderr) = run(&UPSTREAM);
    assert_eq!(code, Some(3), "{stderr}");
    assert!(
        stderr.contains("unsupported: Multiphysics") && stderr.contains("deck.yaml:2:"),
        "{stderr}"
    );
    assert!(stderr.contains("four unknowns per point"), "{stderr}");
}

#[test]
fn multiphysics_dofs_other_than_one_are_rejected_as_peridigm_rejects_them() {
    let (code, stderr) = run(&Case {
        top: "  Multiphysics: 2\n",
        ..UPSTREAM
    });
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("Multiphysics") && stderr.contains("cannot be accomodated"),
        "{stderr}"
    );
    // `Multiphysics` is an int in Peridigm (`get<int>`).
    let (code, stderr) = run(&Case {
        top: "  Multiphysics: 1.0\n",
        ..UPSTREAM
    });
    assert_eq!(code, Some(2), "{stderr}");
}

#[test]
fn multiphysics_needs_multiphysics_in_every_material_entry_name() {
    // Peridigm tests the `Materials` entry's name, not its model.
    let (code, stderr) = run(&Case {
        name: "Steel",
        ..UPSTREAM
    });
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("'Steel'") && stderr.contains("not multiphysics compatible"),
        "{stderr}"
    );
}

#[test]
fn a_multiphysics_entry_name_without_the_top_level_key_is_rejected() {
    let (code, stderr) = run(&Case {
        top: "",
        model: "Elastic",
        fluid: "",
        bc: "",
        ..UPSTREAM
    });
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("must be enabled at the top level"),
        "{stderr}"
    );
    // The same deck with another entry name runs (plain Elastic).
    let (code, stderr) = run(&Case {
        top: "",
        name: "Steel",
        model: "Elastic",
        fluid: "",
        bc: "",
    });
    assert_eq!(code, Some(0), "{stderr}");
}

#[test]
fn restart_with_multiphysics_is_rejected() {
    let (code, stderr) = run(&Case {
        top: "  Multiphysics: 1\n  Restart: true\n",
        ..UPSTREAM
    });
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("Restart for Multiphysics is not implemented yet"),
        "{stderr}"
    );
}

#[test]
fn fluid_pressure_conditions_and_the_model_without_the_key_are_not_implemented() {
    let (code, stderr) = run(&Case {
        top: "",
        name: "Steel",
        model: "Elastic",
        fluid: "",
        ..UPSTREAM
    });
    assert_eq!(code, Some(3), "{stderr}");
    assert!(
        stderr.contains("Prescribed Fluid Pressure U") && stderr.contains("multiphysics"),
        "{stderr}"
    );
    let (code, stderr) = run(&Case {
        top: "",
        name: "Steel",
        bc: "",
        ..UPSTREAM
    });
    assert_eq!(code, Some(3), "{stderr}");
    assert!(
        stderr.contains("Multiphysics Elastic") && stderr.contains("fluid pressure"),
        "{stderr}"
    );
}
