//! Issue 22's models under `mpirun` (docs/MPI.md): the `ImplicitDiffusion` solver (the
//! temperature of `Diffusion` blocks, its flux divergence and Jacobian rows split over the
//! ranks) and `Multiphysics: 1` (QuasiStatic over displacement and fluid pressure, the flux
//! gathered and the 4-unknown tangent assembled by row owner) give, on 2 and 3 ranks, the serial
//! run's bits in every frame for every variable but `Proc_Num`; the shared
//! SimpleImplicitDiffusion case also passes its gold.
//!
//! Needs the `mpi` feature and `mpirun` on the PATH:
//! `cargo test --release --features mpi --test mpi_model_library`.
#![cfg(feature = "mpi")]

mod common;
#[path = "common/mpi_runs.rs"]
mod mpi_runs;

use std::path::Path;

use mpi_runs::{assert_every_rank_owns_points, check_cases, first_difference, run_ok};
use peridigm::exodus::{ExodusFile, read_exodus};

/// The 1-based numbers of the points of an nx × ny × nz lattice (numbered x fastest) whose
/// cell indices (i, j) satisfy `pick`, as a node-set string.
fn node_set(n: [usize; 3], pick: impl Fn(usize, usize) -> bool) -> String {
    let ids: Vec<String> = (0..n[0] * n[1] * n[2])
        .filter(|p| pick(p % n[0], (p / n[0]) % n[1]))
        .map(|p| (p + 1).to_string())
        .collect();
    ids.join(" ")
}

/// Nodal variable `name` of point `point` in frame `step`.
fn value_at(file: &ExodusFile, step: usize, name: &str, point: usize) -> f64 {
    let k = file.nodal_var_names.iter().position(|v| v == name);
    file.nodal_values(step, k.unwrap_or_else(|| panic!("no {name}")))[point]
}

/// Runs `deck` (in `dir`, its output `stem.e`) serially and on 2 and 3 ranks, demands the
/// serial bits on both and that every rank owns points; returns the serial result.
fn serial_bits_on_two_and_three_ranks(deck: &str, dir: &Path, stem: &str) -> ExodusFile {
    let serial = dir.join("serial");
    run_ok(1, deck, dir, &serial);
    let one = read_exodus(&serial.join(format!("{stem}.e"))).expect("serial output reads");
    for n in [2, 3] {
        let out = dir.join(format!("np{n}"));
        run_ok(n, deck, dir, &out);
        let many = read_exodus(&out.join(format!("{stem}.e"))).expect("distributed output reads");
        assert_eq!(first_difference(&one, &many), None, "{deck} on {n} ranks");
        assert_every_rank_owns_points(&many, n);
    }
    one
}

/// The shared SimpleImplicitDiffusion case (an Exodus bar, prescribed temperatures at both
/// ends, ten load steps) on 2 and 3 ranks: the serial bits and the gold.
#[test]
fn simple_implicit_diffusion_on_two_and_three_ranks_gives_the_serial_bits_and_its_gold() {
    check_cases(
        &[("SimpleImplicitDiffusion", "SimpleImplicitDiffusion.xml")],
        true,
    );
}

/// Two ImplicitDiffusion solvers in a sequence on a 12 × 3 × 3 lattice, with prescribed
/// temperatures at both ends and on an inner plane (so prescribed and free rows lie on every
/// rank and the cut runs between prescribed points): 2 and 3 ranks give the serial bits, and
/// the inner points' temperatures move (the solve iterates).
#[test]
fn an_implicit_diffusion_sequence_on_two_and_three_ranks_gives_the_serial_bits() {
    let n = [12, 3, 3];
    // A Text File lattice of unit cells (x fastest), each point nudged by a few percent of the
    // spacing so no two bonds have the same length.
    let mut mesh = String::new();
    for p in 0..n[0] * n[1] * n[2] {
        let (i, j, k) = (p % n[0], (p / n[0]) % n[1], p / (n[0] * n[1]));
        let nudge = 0.03 * ((7 * p % 11) as f64 / 11.0 - 0.5);
        let (x, y, z) = (i as f64 + nudge, j as f64 - nudge, k as f64 + 0.5 * nudge);
        mesh += &format!("{x} {y} {z} 1 1.0\n");
    }
    let deck = format!(
        r#"Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "bar.txt"
  Materials:
    Conductor:
      Material Model: "Diffusion"
      Coefficient: 2.5
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Conductor"
      Horizon: 1.75
  Boundary Conditions:
    Left Node Set: "{}"
    Right Node Set: "{}"
    Inner Node Set: "{}"
    Everywhere Node Set: "{}"
    Start:
      Type: "Initial Temperature"
      Node Set: "Everywhere Node Set"
      Value: "273.0 + 0.5*x"
    Left:
      Type: "Prescribed Temperature"
      Node Set: "Left Node Set"
      Value: "273.0"
    Right:
      Type: "Prescribed Temperature"
      Node Set: "Right Node Set"
      Value: "273.0 + 100.0*t"
    Inner:
      Type: "Prescribed Temperature"
      Node Set: "Inner Node Set"
      Value: "273.0 + 40.0*t*t + y"
  Solver1:
    Initial Time: 0.0
    Final Time: 1.0
    Solve For Displacement: false
    Solve For Temperature: true
    ImplicitDiffusion:
      Number of Load Steps: 3
      Relative Tolerance: 1.0e-10
      Maximum Solver Iterations: 10
  Solver2:
    Initial Time: 1.0
    Final Time: 2.0
    ImplicitDiffusion:
      Number of Load Steps: 2
      Absolute Tolerance: 1.0e-8
  Output:
    Output Filename: "heat"
    Output Frequency: 1
    Output Variables:
      Temperature: true
      Flux_Divergence: true
      Number_Of_Neighbors: true
      Proc_Num: true
"#,
        node_set(n, |i, _| i == 0),
        node_set(n, |i, _| i == 11),
        node_set(n, |i, _| i == 6),
        node_set(n, |_, _| true),
    );
    let dir = tempfile::tempdir().expect("temporary directory");
    std::fs::write(dir.path().join("bar.txt"), mesh).expect("mesh");
    std::fs::write(dir.path().join("heat.yaml"), deck).expect("deck");
    let one = serial_bits_on_two_and_three_ranks("heat.yaml", dir.path(), "heat");
    assert_eq!(
        one.num_steps(),
        7,
        "the two solvers' initial and load-step frames"
    );
    // Point (3, 1, 1): free, between the left end and the inner plane.
    let free = 3 + 12 * (1 + 3);
    let first = value_at(&one, 0, "Temperature", free);
    let last = value_at(&one, one.num_steps() - 1, "Temperature", free);
    assert!(
        (last - first).abs() > 1.0,
        "the free points' temperature moves: {first} → {last}"
    );
}

/// Upstream's Multiphysics_QS_3x2x2 deck (`tests/decks`) made a 9 × 2 × 2 bar of a soft,
/// permeable rock (K = 100, permeability 0.02: a pressure gradient that the free points'
/// pressures must follow, p = 0.1 at the left end and 0 at the right at the last load step),
/// three QuasiStatic load steps and then a Verlet solver of ten steps, which runs the coupled
/// force at the pressure the QuasiStatic solver left.
fn multiphysics_bar_deck() -> String {
    let upstream = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/Multiphysics_QS_3x2x2.xml"
    ))
    .expect("the upstream deck");
    let value = |name: &str, v: &str| format!("name=\"{name}\" type=\"double\" value=\"{v}\"");
    let set = |name: &str, v: &str| format!("name=\"{name}\" type=\"string\" value=\"{v}\"");
    let verlet = concat!(
        "  <ParameterList name=\"Solver2\">\n",
        "    <Parameter name=\"Initial Time\" type=\"double\" value=\"0.00005\"/>\n",
        "    <Parameter name=\"Final Time\" type=\"double\" value=\"0.01055\"/>\n",
        "    <ParameterList name=\"Verlet\">\n",
        "      <Parameter name=\"Fixed dt\" type=\"double\" value=\"1.0e-3\"/>\n",
        "    </ParameterList>\n",
        "  </ParameterList>\n\n",
        "  <ParameterList name=\"Output\">",
    );
    let changes = [
        (value("X Length", "3.0"), value("X Length", "9.0")),
        (
            "\"Number Points X\" type=\"int\" value=\"3\"".into(),
            "\"Number Points X\" type=\"int\" value=\"9\"".into(),
        ),
        (value("Density", "7800.0"), value("Density", "1.0")),
        (
            value("Bulk Modulus", "130.0e9"),
            value("Bulk Modulus", "100.0"),
        ),
        (
            value("Shear Modulus", "78.0e9"),
            value("Shear Modulus", "60.0"),
        ),
        (
            value("Permeability", "1.e-12"),
            value("Permeability", "0.02"),
        ),
        (
            value("Fluid density", "1.e-9"),
            value("Fluid density", "1.0"),
        ),
        (
            value("Fluid dynamic viscosity", "1.e-8"),
            value("Fluid dynamic viscosity", "0.5"),
        ),
        (
            value("Max permeability", "1.0"),
            value("Max permeability", "0.01"),
        ),
        (
            value("Absolute Tolerance", "1.0e-2"),
            value("Absolute Tolerance", "1.0e-10"),
        ),
        (
            "\"Number of Load Steps\" type=\"int\" value=\"20\"".into(),
            "\"Number of Load Steps\" type=\"int\" value=\"3\"".into(),
        ),
        (
            set("Min X Node Set", "1 4 7 10"),
            set("Min X Node Set", "1 10 19 28"),
        ),
        (
            set("Max X Node Set", "3 6 9 12"),
            set("Max X Node Set", "9 18 27 36"),
        ),
        (
            set("Y Axis Node Set", "1 4"),
            set("Y Axis Node Set", "1 10"),
        ),
        (
            set("Z Axis Node Set", "1 7"),
            set("Z Axis Node Set", "1 19"),
        ),
        (
            set("Value", "-0.1*t/0.00005"),
            set("Value", "-1.0e-3*t/0.00005"),
        ),
        (
            "<ParameterList name=\"Solver\">".into(),
            "<ParameterList name=\"Solver1\">".into(),
        ),
        ("  <ParameterList name=\"Output\">".into(), verlet.into()),
    ];
    let mut deck = upstream;
    for (from, to) in changes {
        assert_eq!(
            deck.matches(&from).count(),
            1,
            "{from} once in the upstream deck"
        );
        deck = deck.replace(&from, &to);
    }
    deck
}

/// [`multiphysics_bar_deck`] on 2 and 3 ranks: the serial bits in every frame (displacement,
/// velocity, force, dilatation, pressure and flux), and the middle point's pressure at the last
/// load step lies well inside the end pressures (the pressure unknowns are solved for).
#[test]
fn multiphysics_quasi_static_then_verlet_on_two_and_three_ranks_gives_the_serial_bits() {
    let dir = tempfile::tempdir().expect("temporary directory");
    std::fs::write(dir.path().join("rock.xml"), multiphysics_bar_deck()).expect("deck");
    let one = serial_bits_on_two_and_three_ranks("rock.xml", dir.path(), "Multiphysics_QS_3x2x2");
    assert_eq!(
        one.num_steps(),
        1 + 3 + 1 + 10,
        "QuasiStatic and Verlet frames"
    );
    // Point (4, 0, 0), midway between the prescribed ends.
    let middle = value_at(&one, 3, "Fluid_Pressure_U", 4);
    assert!(
        middle > 0.01 && middle < 0.09,
        "the middle pressure follows the gradient: {middle}"
    );
}

/// Upstream's Multiphysics_QS_3x2x2 deck (`tests/decks`, 12 points, 20 load steps) on 2 and 3
/// ranks: the serial bits.
#[test]
fn upstream_multiphysics_deck_on_two_and_three_ranks_gives_the_serial_bits() {
    let deck = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/decks/Multiphysics_QS_3x2x2.xml"
    );
    let dir = tempfile::tempdir().expect("temporary directory");
    let one = serial_bits_on_two_and_three_ranks(deck, dir.path(), "Multiphysics_QS_3x2x2");
    assert_eq!(one.num_steps(), 21, "frames written");
}

/// [`multiphysics_bar_deck`] with its QuasiStatic solver replaced by `solver` (an XML
/// `ParameterList`).
fn multiphysics_bar_deck_with(solver: &str) -> String {
    let deck = multiphysics_bar_deck();
    let start = deck
        .find("<ParameterList name=\"QuasiStatic\">")
        .expect("QuasiStatic");
    let end = start + deck[start..].find("</ParameterList>").expect("its end") + 16;
    format!("{}{solver}{}", &deck[..start], &deck[end..])
}

/// [`multiphysics_bar_deck`] with NOXQuasiStatic (three load steps: Newton on the assembled
/// tangent, Jacobian-free Newton preconditioned by the tangent's LU, NonlinearCG with the
/// AztecOO-style preconditioner of 48 GMRES steps, the unknowns' count) and with Implicit (five steps of backward Euler for the
/// pressure) before its Verlet solver, on 2 and 3 ranks: the serial bits in every frame, and
/// the middle pressure solved for.
#[test]
fn multiphysics_nox_and_implicit_then_verlet_on_two_and_three_ranks_give_the_serial_bits() {
    let nox = concat!(
        "<ParameterList name=\"NOXQuasiStatic\">\n",
        "      <Parameter name=\"Nonlinear Solver\" type=\"string\" value=\"Line Search Based\"/>\n",
        "      <Parameter name=\"Number of Load Steps\" type=\"int\" value=\"3\"/>\n",
        "      <Parameter name=\"Absolute Tolerance\" type=\"double\" value=\"1.0e-10\"/>\n",
        "      <Parameter name=\"Max Solver Iterations\" type=\"int\" value=\"10\"/>\n",
        "      <ParameterList name=\"Direction\">\n",
        "        <Parameter name=\"Method\" type=\"string\" value=\"Newton\"/>\n",
        "      </ParameterList>\n",
        "    </ParameterList>",
    );
    let implicit = concat!(
        "<ParameterList name=\"Implicit\">\n",
        "      <Parameter name=\"Fixed dt\" type=\"double\" value=\"1.0e-5\"/>\n",
        "      <Parameter name=\"Absolute Tolerance\" type=\"double\" value=\"1.0e-6\"/>\n",
        "      <Parameter name=\"Maximum Solver Iterations\" type=\"int\" value=\"10\"/>\n",
        "    </ParameterList>",
    );
    let matrix_free = nox.replace(
        "        <Parameter name=\"Method\" type=\"string\" value=\"Newton\"/>\n",
        concat!(
            "        <Parameter name=\"Method\" type=\"string\" value=\"Newton\"/>\n",
            "        <ParameterList name=\"Newton\">\n",
            "          <ParameterList name=\"Linear Solver\">\n",
            "            <Parameter name=\"Jacobian Operator\" type=\"string\" value=\"Matrix-Free\"/>\n",
            "            <Parameter name=\"Preconditioner\" type=\"string\" value=\"AztecOO\"/>\n",
            "            <Parameter name=\"Tolerance\" type=\"double\" value=\"1.0e-10\"/>\n",
            "          </ParameterList>\n",
            "        </ParameterList>\n",
        ),
    );
    let matrix_free = format!(
        "<Parameter name=\"Peridigm Preconditioner\" type=\"string\" value=\"Full Tangent\"/>\n    {matrix_free}"
    );
    let nonlinear_cg = nox
        .replace(
            "        <Parameter name=\"Method\" type=\"string\" value=\"Newton\"/>\n",
            concat!(
                "        <Parameter name=\"Method\" type=\"string\" value=\"NonlinearCG\"/>\n",
                "        <ParameterList name=\"Nonlinear CG\">\n",
                "          <Parameter name=\"Precondition\" type=\"string\" value=\"On\"/>\n",
                "          <ParameterList name=\"Linear Solver\">\n",
                "            <Parameter name=\"Preconditioner\" type=\"string\" value=\"AztecOO\"/>\n",
                "            <Parameter name=\"AztecOO Preconditioner Iterations\" type=\"int\" value=\"48\"/>\n",
                "          </ParameterList>\n",
                "        </ParameterList>\n",
            ),
        )
        .replace(
            "value=\"10\"/>\n      <ParameterList name=\"Direction\">",
            "value=\"200\"/>\n      <ParameterList name=\"Line Search\">\n        <Parameter name=\"Method\" type=\"string\" value=\"NonlinearCG\"/>\n      </ParameterList>\n      <ParameterList name=\"Direction\">",
        );
    for (solver, steps) in [
        (nox, 3),
        (matrix_free.as_str(), 3),
        (nonlinear_cg.as_str(), 3),
        (implicit, 5),
    ] {
        let dir = tempfile::tempdir().expect("temporary directory");
        std::fs::write(
            dir.path().join("rock.xml"),
            multiphysics_bar_deck_with(solver),
        )
        .expect("deck");
        let one =
            serial_bits_on_two_and_three_ranks("rock.xml", dir.path(), "Multiphysics_QS_3x2x2");
        assert_eq!(one.num_steps(), 1 + steps + 1 + 10, "{solver}: frames");
        let middle = value_at(&one, steps, "Fluid_Pressure_U", 4);
        assert!(
            middle > 0.0 && middle < 0.1,
            "{solver}: the middle pressure lies between the ends: {middle}"
        );
    }
}
