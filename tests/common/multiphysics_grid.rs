//! The `Multiphysics: 1` grid decks of `tests/multiphysics.rs` and
//! `tests/multiphysics_solvers.rs`: a PdQuickGrid box of `Multiphysics Elastic`, its node sets
//! and conditions, and the reading of its results.
#![allow(dead_code, reason = "each test file uses part of these helpers")]
use std::process::Command;

use peridigm::exodus::{ExodusFile, read_exodus};

/// Nodal variable `name` at `step`.
pub fn nodal(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file
        .nodal_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no {name} in {:?}", file.nodal_var_names));
    file.nodal_var(step, k)
}

/// Bulk and shear modulus of the blocks of [`grid_deck`].
pub const K: f64 = 100.0;

/// A `Multiphysics: 1` YAML deck on a PdQuickGrid box of n = (nx, ny, nz) unit cells from the
/// origin (points at the cell centres, numbered x fastest from 1), with the node sets and
/// conditions `bcs` and `steps` QuasiStatic load steps from t = 0 to 1.
pub fn grid_deck(n: [usize; 3], horizon: f64, bcs: &str, steps: usize) -> String {
    format!(
        r#"Peridigm:
  Multiphysics: 1
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {}.0
      Y Length: {}.0
      Z Length: {}.0
      Number Points X: {}
      Number Points Y: {}
      Number Points Z: {}
  Materials:
    Multiphysics Rock:
      Material Model: "Multiphysics Elastic"
      Density: 1.0
      Bulk Modulus: {K:?}
      Shear Modulus: 60.0
      Permeability: 0.02
      Fluid density: 1.0
      Fluid compressibility: 1.0
      Fluid dynamic viscosity: 0.5
      Fluid Reynolds viscosity temperature effect: 0.0
      Fluid linear thermal expansion: 0.0
      Permeability curve inflection damage: 0.1
      Max permeability: 0.01
      Permeability alpha: 0.25
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Multiphysics Rock"
      Horizon: {horizon}
  Boundary Conditions:
{bcs}  Solver:
    Initial Time: 0.0
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: {steps}
      Absolute Tolerance: 1.0e-11
      Maximum Solver Iterations: 20
  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Force_Density: true
      Fluid_Pressure_U: true
      Fluid_Pressure_Y: true
      Fluid_Pressure_V: true
      Flux_Density: true
"#,
        n[0], n[1], n[2], n[0], n[1], n[2]
    )
}

/// Runs a YAML deck in a temporary folder and reads its `run.e`.
pub fn run_grid(text: &str) -> ExodusFile {
    run_grid_with(text, &[])
}

/// Runs YAML deck `text` with extra arguments in a new temporary folder (returned with the
/// process's output).
pub fn run_deck(text: &str, args: &[&str]) -> (tempfile::TempDir, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .args(args)
        .current_dir(dir.path())
        .output()
        .expect("the peridigm binary runs");
    (dir, out)
}

/// [`run_grid`] with extra command-line arguments.
pub fn run_grid_with(text: &str, args: &[&str]) -> ExodusFile {
    let (dir, out) = run_deck(text, args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    read_exodus(&dir.path().join("run.e")).unwrap()
}

/// `deck` (of [`grid_deck`]) with its QuasiStatic list replaced by `solver` (the lines of a
/// solver list, indented by four spaces) and its final time by `final_time`.
pub fn with_solver(deck: &str, solver: &str, final_time: &str) -> String {
    let start = deck.find("    QuasiStatic:\n").expect("a grid deck");
    let end = deck.find("  Output:\n").expect("a grid deck");
    let deck = format!("{}{solver}{}", &deck[..start], &deck[end..]);
    deck.replace(
        "    Final Time: 1.0\n",
        &format!("    Final Time: {final_time}\n"),
    )
}

/// The 1-based numbers of the grid points (i, j, k) where `pick` holds, as a node-set string.
pub fn grid_set(n: [usize; 3], pick: impl Fn(usize, usize, usize) -> bool) -> String {
    let mut ids = Vec::new();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                if pick(i, j, k) {
                    ids.push((1 + i + n[0] * (j + n[1] * k)).to_string());
                }
            }
        }
    }
    ids.join(" ")
}

/// A condition list entry.
pub fn condition(name: &str, ty: &str, set: &str, coordinate: &str, value: &str) -> String {
    format!(
        "    {name}:\n      Type: \"{ty}\"\n      Node Set: \"{set}\"\n      Coordinate: \"{coordinate}\"\n      Value: \"{value}\"\n"
    )
}

/// The conditions of the drained block (see
/// `tests/multiphysics.rs::a_drained_saturated_block_expands_by_p_over_3k_with_uniform_pressure`):
/// p = t on the outer points of the 4 × 4 × 4 grid, u held on three symmetry planes.
pub fn drained_block_conditions() -> String {
    let n = [4, 4, 4];
    let outer = |i: usize, j: usize, k: usize| [i, j, k].contains(&0) || [i, j, k].contains(&3);
    let mut bcs = format!(
        "    Outer Node Set: \"{}\"\n    X0 Node Set: \"{}\"\n    Y0 Node Set: \"{}\"\n    Z0 Node Set: \"{}\"\n",
        grid_set(n, outer),
        grid_set(n, |i, _, _| i == 0),
        grid_set(n, |_, j, _| j == 0),
        grid_set(n, |_, _, k| k == 0),
    );
    bcs += &condition(
        "Pressure",
        "Prescribed Fluid Pressure U",
        "Outer Node Set",
        "x",
        "t",
    );
    for (name, set, c) in [
        ("Fix X", "X0", "x"),
        ("Fix Y", "Y0", "y"),
        ("Fix Z", "Z0", "z"),
    ] {
        bcs += &condition(
            name,
            "Prescribed Displacement",
            &format!("{set} Node Set"),
            c,
            "0.0",
        );
    }
    bcs
}

/// The drained state at every output time t of `file`: p = t to 1e-12 t and
/// u = (t/3K)(X − 0.5) to 1e-9 of the strain.
pub fn assert_drained(file: &ExodusFile) {
    for (step, &t) in file.times.iter().enumerate().skip(1) {
        let eps = t / (3.0 * K);
        let p = nodal(file, step, "Fluid_Pressure_U");
        let u = [
            nodal(file, step, "DisplacementX"),
            nodal(file, step, "DisplacementY"),
            nodal(file, step, "DisplacementZ"),
        ];
        for i in 0..p.len() {
            assert!(
                (p[i] - t).abs() <= 1e-12 * t,
                "step {step} point {i}: p = {}",
                p[i]
            );
            for (c, u_c) in u.iter().enumerate() {
                // Expansion about the fixed planes, the cell centres at 0.5.
                let expected = eps * (file.coords[i][c] - 0.5);
                assert!(
                    (u_c[i] - expected).abs() <= 1e-9 * eps,
                    "step {step} point {i} u{c} = {:e}, drained {expected:e}",
                    u_c[i]
                );
            }
        }
    }
}

/// Every displacement of the grid held (three `Prescribed Displacement` on `Full Domain`).
pub fn all_displacements_held() -> String {
    ["x", "y", "z"]
        .iter()
        .map(|c| {
            condition(
                &format!("Hold {c}"),
                "Prescribed Displacement",
                "Full Domain",
                c,
                "0.0",
            )
        })
        .collect()
}

/// The conditions of the steady bar: the 12 × 3 × 3 grid's two end layers at p = 1 + x t/2,
/// every displacement held.
pub fn linear_bar_conditions() -> String {
    ends_at_pressure([12, 3, 3], "1.0 + 0.5*x*t") + &all_displacements_held()
}

/// The `Ends Node Set` of grid `n` (its layers i = 0 and i = n_x − 1) with a `Prescribed Fluid
/// Pressure U` of `value` on it.
pub fn ends_at_pressure(n: [usize; 3], value: &str) -> String {
    let mut bcs = format!(
        "    Ends Node Set: \"{}\"\n",
        grid_set(n, |i, _, _| i == 0 || i == n[0] - 1)
    );
    bcs += &condition(
        "Pressure",
        "Prescribed Fluid Pressure U",
        "Ends Node Set",
        "x",
        value,
    );
    bcs
}

/// The steady bar at every output time t of `file`: U = x t/2 to 1e-10 (the increment rule:
/// U(t) = g(t) − g(0) at the prescribed points), the inner flux 0 to 1e-9 of the largest.
pub fn assert_linear_bar(file: &ExodusFile) {
    for (step, &t) in file.times.iter().enumerate().skip(1) {
        let p = nodal(file, step, "Fluid_Pressure_U");
        let flux = nodal(file, step, "Flux_Density");
        let scale = flux.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(
            scale > 1e-6,
            "the end layers carry the flow: max |F| = {scale:e}"
        );
        for i in 0..p.len() {
            let x = file.coords[i][0];
            let linear = 0.5 * x * t;
            assert!(
                (p[i] - linear).abs() <= 1e-10,
                "step {step} point {i} (x = {x}): p = {}, linear {linear}",
                p[i]
            );
            if x > 1.0 && x < 11.0 {
                assert!(
                    flux[i].abs() <= 1e-9 * scale,
                    "point {i}: F = {:e}",
                    flux[i]
                );
            }
        }
    }
}
