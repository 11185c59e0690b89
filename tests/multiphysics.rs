//! The `Multiphysics` deck section (issue 22 item 4): Peridigm's own checks of the key
//! (`src/core/Peridigm.cpp`, the constructor) give exit 2 where Peridigm rejects the deck; a
//! deck Peridigm runs solves for the displacement and the fluid pressure in QuasiStatic
//! (`systems::solver::multiphysics_quasi_static`, `systems::material::multiphysics_elastic`),
//! checked here against limits computed by hand from the material law as Peridigm's code
//! writes it (`nonlocal_diffusion.cxx`).
use std::process::Command;

use peridigm::exodus::read_exodus;

#[path = "common/multiphysics_grid.rs"]
mod grid;
use grid::{
    all_displacements_held, assert_drained, assert_linear_bar, drained_block_conditions,
    ends_at_pressure, grid_deck, linear_bar_conditions, nodal, run_deck, run_grid,
};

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
    run_text(&deck_of(c), &[])
}

/// The deck text of a case.
fn deck_of(c: &Case) -> String {
    DECK.replace("{TOP}", c.top)
        .replace("{NAME}", c.name)
        .replace("{MODEL}", c.model)
        .replace("{FLUID}", c.fluid)
        .replace("{BC}", c.bc)
}

/// Runs a YAML deck with extra arguments; (exit code, stderr).
fn run_text(deck: &str, args: &[&str]) -> (Option<i32>, String) {
    let (_dir, out) = run_deck(deck, args);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn upstream_multiphysics_deck_runs_and_keeps_its_prescribed_pressures() {
    let (code, stderr) = run(&UPSTREAM);
    assert_eq!(code, Some(0), "{stderr}");
    // The upstream deck itself (tests/decks, XML as upstream has it).
    let dir = tempfile::tempdir().unwrap();
    let deck = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/Multiphysics_QS_3x2x2.xml"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg(deck)
        .current_dir(dir.path())
        .output()
        .expect("the peridigm binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = read_exodus(&dir.path().join("Multiphysics_QS_3x2x2.e")).unwrap();
    assert_eq!(file.times.len(), 21);
    let last = file.times.len() - 1;
    let p = nodal(&file, last, "Fluid_Pressure_U");
    // Min X face (nodes 1 4 7 10) at 0.1 t/5e-5 = 0.1, Max X face (3 6 9 12) at 0.
    for i in [0, 3, 6, 9] {
        assert!((p[i] - 0.1).abs() < 1e-15, "node {}: {}", i + 1, p[i]);
    }
    for i in [2, 5, 8, 11] {
        assert_eq!(p[i], 0.0, "node {}", i + 1);
    }
    // The middle plane lies between them; its flux balances to the absolute tolerance.
    let flux = nodal(&file, last, "Flux_Density");
    for i in [1, 4, 7, 10] {
        assert!(p[i] > 0.0 && p[i] < 0.1, "node {}: {}", i + 1, p[i]);
        assert!(flux[i].abs() < 1e-2, "node {}: {}", i + 1, flux[i]);
    }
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

/// Drained limit. With the pressure p on every point and y = (1 + ε)X, θ = 3ε at every point
/// (its own truncated family included) and the force state of `nonlocal_diffusion.cxx` is
/// t = ωζ(9Kε − 3p)/m, zero for every bond at ε = p/(3K): a saturated block free to deform
/// takes the volumetric strain p/K and carries no effective stress, whatever its shape. Here
/// p = t is prescribed on the outer points of a 4 × 4 × 4 block only; the inner points' pressure
/// is unknown (uniform p is their steady flow) and the displacement is held only on three
/// symmetry planes (u_x on i = 0, u_y on j = 0, u_z on k = 0), so the solve must find both.
#[test]
fn a_drained_saturated_block_expands_by_p_over_3k_with_uniform_pressure() {
    let file = run_grid(&grid_deck([4, 4, 4], 1.75, &drained_block_conditions(), 4));
    assert_eq!(file.times, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    assert_drained(&file);
}

/// Undrained (confined) limit: with every displacement held, the block cannot change volume
/// and the constraint carries the whole pore pressure. On a line of six unit points with
/// horizon 1.5 (nearest neighbours, ω = 1, V = 1: m = 2 inside, 1 at the ends), pressure 2t at
/// both ends and unknown inside: the steady flow makes it uniform, p = 2t, and the force state
/// −3ωpζ/m gives (`f_i = Σ_j (t_ij + t_ji) M_ij V_j`) f_1 = −3p(1/1 + 1/2) = −4.5p at the
/// first point, f_2 = 4.5p − 3p(1/2 + 1/2) = 1.5p at the second, 0 at the inner two, and the
/// mirror at the other end.
#[test]
fn a_confined_saturated_line_carries_the_pore_pressure_on_its_constraints() {
    let n = [6, 1, 1];
    let bcs = ends_at_pressure(n, "2.0*t") + &all_displacements_held();
    let file = run_grid(&grid_deck(n, 1.5, &bcs, 2));
    for (step, &t) in file.times.iter().enumerate().skip(1) {
        let p_end = 2.0 * t;
        let p = nodal(&file, step, "Fluid_Pressure_U");
        let f = nodal(&file, step, "Force_DensityX");
        let flux = nodal(&file, step, "Flux_Density");
        let expected = [-4.5, 1.5, 0.0, 0.0, -1.5, 4.5];
        for i in 0..6 {
            assert!(
                (p[i] - p_end).abs() <= 1e-12 * p_end,
                "point {i}: p = {}",
                p[i]
            );
            assert!(
                (f[i] - expected[i] * p_end).abs() <= 1e-12 * p_end,
                "point {i}: f = {}, hand {}",
                f[i],
                expected[i] * p_end
            );
        }
        for (i, q) in flux.iter().enumerate().take(5).skip(1) {
            assert!(q.abs() <= 1e-11, "point {i}: flux {q:e}");
        }
    }
}

/// Steady 1-D flow: on a 12 × 3 × 3 bar with every displacement held, p = 1 + x t/2 prescribed
/// on the two end layers. Every inner point's family is symmetric under x-reflection (horizon
/// 1.75 < 2) and its bond permeabilities depend on η², so Σ_j q_ij V_j vanishes for a pressure
/// linear in x: the steady state is the linear profile between the two prescribed pressures.
#[test]
fn steady_fluid_pressure_between_two_prescribed_pressures_is_linear() {
    let file = run_grid(&grid_deck([12, 3, 3], 1.75, &linear_bar_conditions(), 2));
    assert_linear_bar(&file);
}

/// The solvers a multiphysics deck runs with: QuasiStatic, NOXQuasiStatic and Implicit (which
/// solve for the pressure, `tests/multiphysics_solvers.rs`) and Verlet (which, as Peridigm's
/// `executeExplicit`, leaves the fluid pressure alone); ImplicitDiffusion is exit 3.
#[test]
fn multiphysics_runs_with_every_mechanical_solver_and_refuses_implicit_diffusion() {
    let deck = deck_of(&UPSTREAM);
    let qs = "    QuasiStatic:\n      Number of Load Steps: 20\n      Absolute Tolerance: 1.0e-2\n      Maximum Solver Iterations: 10\n";
    assert!(deck.contains(qs));
    let verlet = deck.replace(qs, "    Verlet:\n      Fixed dt: 1.0e-7\n");
    let (code, stderr) = run_text(&verlet, &[]);
    assert_eq!(code, Some(0), "{stderr}");
    let nox = |extra: &str| {
        deck.replace(
            qs,
            &format!("    NOXQuasiStatic:\n      Nonlinear Solver: \"Line Search Based\"\n      Number of Load Steps: 2\n      Absolute Tolerance: 1.0e-2\n{extra}"),
        )
    };
    let (code, stderr) = run_text(&nox("      Direction:\n        Method: \"Newton\"\n"), &[]);
    assert_eq!(code, Some(0), "{stderr}");
    // ρ_f c_f = 1e-18 here, so the pressure rows (U − Uₙ)/Δt − F/(ρ_f c_f) hold terms of
    // ~1e15 Pa/s and Newton stalls at their rounding, ~1e-2: the default 1e-6 is out of reach.
    let implicit = deck.replace(
        qs,
        "    Implicit:\n      Fixed dt: 1.0e-5\n      Absolute Tolerance: 1.0\n",
    );
    let (code, stderr) = run_text(&implicit, &[]);
    assert_eq!(code, Some(0), "{stderr}");
    // Implicit divides the flux by ρ_f c_f: zero is refused (exit 2), QuasiStatic never reads it.
    let incompressible =
        implicit.replace("Fluid compressibility: 1.e-9", "Fluid compressibility: 0.0");
    let (code, stderr) = run_text(&incompressible, &[]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("must be positive"), "{stderr}");
    // Every NOX choice runs (`tests/multiphysics_solvers.rs` checks their answers); upstream's
    // ImplicitDiffusion solves the temperature only, with no multiphysics branch: exit 3.
    let diffusion = deck.replace(
        qs,
        "    ImplicitDiffusion:\n      Number of Load Steps: 2\n      Absolute Tolerance: 1.0e-2\n",
    );
    let (code, stderr) = run_text(&diffusion, &[]);
    assert_eq!(code, Some(3), "{stderr}");
    assert!(stderr.contains("ImplicitDiffusion"), "{stderr}");
}

/// What the model and the conditions refuse: Peridigm's own "supports only AD jacobian"
/// (exit 2), a pressure condition on y (a scalar: Peridigm would pin the next point's
/// displacement, exit 2), a block of another model under `Multiphysics: 1` (exit 3).
#[test]
fn multiphysics_inputs_that_peridigm_rejects_or_this_build_lacks_are_refused() {
    let no_ad = FLUID.replace(
        "Apply Automatic Differentiation Jacobian: true",
        "Apply Automatic Differentiation Jacobian: false",
    );
    let (code, stderr) = run(&Case {
        fluid: &no_ad,
        ..UPSTREAM
    });
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("supports only AD jacobian"), "{stderr}");
    let on_y = PRESSURE_BC.replace("Coordinate: \"x\"", "Coordinate: \"y\"");
    let (code, stderr) = run(&Case {
        bc: &on_y,
        ..UPSTREAM
    });
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("fluid pressure is a scalar"), "{stderr}");
    let (code, stderr) = run(&Case {
        model: "Elastic",
        fluid: "",
        ..UPSTREAM
    });
    assert_eq!(code, Some(3), "{stderr}");
    assert!(
        stderr.contains("Multiphysics with a model other than Multiphysics Elastic"),
        "{stderr}"
    );
}

/// Every point's sums run in a fixed order: the upstream deck gives the same numbers on one
/// thread and on four.
#[test]
fn multiphysics_results_do_not_depend_on_the_thread_count() {
    let deck = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/Multiphysics_QS_3x2x2.xml"
    ))
    .unwrap();
    let mut files = Vec::new();
    for threads in ["1", "4"] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("deck.xml"), &deck).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
            .args(["deck.xml", "--threads", threads])
            .current_dir(dir.path())
            .output()
            .expect("the peridigm binary runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        files.push(read_exodus(&dir.path().join("Multiphysics_QS_3x2x2.e")).unwrap());
    }
    for name in [
        "DisplacementX",
        "Fluid_Pressure_U",
        "Flux_Density",
        "Force_DensityX",
    ] {
        for step in 0..files[0].times.len() {
            assert_eq!(
                nodal(&files[0], step, name),
                nodal(&files[1], step, name),
                "{name} at step {step}"
            );
        }
    }
}
