//! NOXQuasiStatic's NOX parameter lists (spec §6.7; `executeNOXQuasiStatic` hands the whole
//! list to `NOX::Solver::buildSolver`) and the `Time Steps` load steps of QuasiStatic and
//! NOXQuasiStatic (Users Guide §3.9.4; `executeQuasiStatic`/`executeNOXQuasiStatic`).
mod common;

use peridigm::exodus::{ExodusFile, read_exodus};

const NLCG_DECK: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/decks/compression_nlcgqs_3x2x2.yaml"
);

fn prepare(
    text: &str,
    dir: &std::path::Path,
) -> Result<peridigm::run::Simulation, peridigm::Error> {
    let deck = peridigm::deck::parse_yaml(text, std::path::Path::new("nox.yaml")).unwrap();
    peridigm::run::Simulation::prepare(&deck, dir, dir)
}

/// Runs `text`, returning the file it writes as `name`.e and the notes.
fn run(text: &str, name: &str) -> (ExodusFile, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(text, dir.path()).unwrap();
    let notes = sim.notes().to_vec();
    sim.run(&mut |_| {}).unwrap();
    (
        read_exodus(&dir.path().join(format!("{name}.e"))).unwrap(),
        notes,
    )
}

fn nodal(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file.nodal_var_names.iter().position(|n| n == name).unwrap();
    file.nodal_var(step, k)
}

fn global(file: &ExodusFile, step: usize, name: &str) -> f64 {
    let k = file
        .global_var_names
        .iter()
        .position(|n| n == name)
        .unwrap();
    file.global_vars(step)[k]
}

/// The largest difference of the displacements of two files' last frames.
fn worst_displacement_difference(a: &ExodusFile, b: &ExodusFile) -> f64 {
    let mut worst = 0.0_f64;
    for name in ["DisplacementX", "DisplacementY", "DisplacementZ"] {
        let (x, y) = (
            nodal(a, a.times.len() - 1, name),
            nodal(b, b.times.len() - 1, name),
        );
        for (p, q) in x.iter().zip(&y) {
            worst = worst.max((p - q).abs());
        }
    }
    worst
}

/// The NLCG deck with its NOX lists (`Printing` … `Solver Options`) replaced by `direction`
/// and `line_search` (YAML at 6 spaces).
fn nlcg_deck_with(direction: &str, line_search: &str) -> String {
    let text = std::fs::read_to_string(NLCG_DECK).unwrap();
    let start = text.find("      Printing:\n").unwrap();
    let end = text.find("  Output:\n").unwrap();
    format!("{}{line_search}{direction}{}", &text[..start], &text[end..])
}

const NEWTON: &str = "      Direction:\n        Method: \"Newton\"\n";

#[test]
fn the_nlcgqs_deck_with_every_nox_list_runs_and_reaches_the_newton_and_quasi_static_answer() {
    let text = std::fs::read_to_string(NLCG_DECK).unwrap();
    let (nlcg, _) = run(&text, "Compression_NLCGQS_3x2x2");
    assert_eq!(nlcg.times.len(), 21);
    let (newton, _) = run(&nlcg_deck_with(NEWTON, ""), "Compression_NLCGQS_3x2x2");
    assert_eq!(nlcg.times, newton.times);
    // Both stop at ‖F‖₂ ≤ 10⁻⁶ of the reaction (about 4e4 N against a stiffness of about
    // 1e11 N/m); the compression is 0.1 m.
    let worst = worst_displacement_difference(&nlcg, &newton);
    eprintln!("NonlinearCG vs Newton: worst displacement difference {worst:e}");
    assert!(worst < 1e-7, "NonlinearCG and Newton differ by {worst:e}");
    let last = nlcg.times.len() - 1;
    let ux = nodal(&nlcg, last, "DisplacementX");
    // The loaded face moved by the prescribed −0.1, the fixed face not at all.
    for (i, u) in ux.iter().enumerate() {
        let want = match i % 3 {
            0 => 0.0,
            2 => -0.1,
            _ => *u,
        };
        assert!((u - want).abs() < 1e-15, "point {} u_x = {u}", i + 1);
    }
    // The interior layer sits between the two faces, where the uniform strain puts it.
    assert!(ux[1] < -0.04 && ux[1] > -0.06, "middle u_x = {}", ux[1]);
    // The first load step needs NLCG iterations (no predictor yet); later ones converge on
    // the previous step's velocity.
    assert!(global(&nlcg, 1, "Nonlinear_Solver_Iterations") >= 2.0);
    // The same problem, solved by QuasiStatic in Peridigm (Compression_QS_3x2x2's gold).
    if let Some(case) = common::case("Compression_QS_3x2x2") {
        let gold = read_exodus(&case.join("Compression_QS_3x2x2_gold.e")).unwrap();
        assert_eq!(gold.times.len(), nlcg.times.len());
        let worst = worst_displacement_difference(&nlcg, &gold);
        eprintln!("NonlinearCG vs the QuasiStatic gold: worst displacement difference {worst:e}");
        assert!(worst < 1e-7, "NonlinearCG and the gold differ by {worst:e}");
    }
}

#[test]
fn unpreconditioned_and_polak_ribiere_nonlinear_cg_reach_the_newton_answer() {
    let (newton, _) = run(&nlcg_deck_with(NEWTON, ""), "Compression_NLCGQS_3x2x2");
    for (orthogonalize, precondition) in [("Fletcher-Reeves", "Off"), ("Polak-Ribiere", "On")] {
        let direction = format!(
            "      Direction:\n        Method: \"NonlinearCG\"\n        Nonlinear CG:\n          Restart Frequency: 30\n          Precondition: \"{precondition}\"\n          Orthogonalize: \"{orthogonalize}\"\n          Update Jacobian: 2\n          Linear Solver:\n            Preconditioner: \"AztecOO\"\n            AztecOO Preconditioner Iterations: 5\n"
        );
        let line_search = "      Line Search:\n        Method: \"NonlinearCG\"\n";
        let text = nlcg_deck_with(&direction, line_search)
            .replace("Max Solver Iterations: 50", "Max Solver Iterations: 400");
        let (cg, _) = run(&text, "Compression_NLCGQS_3x2x2");
        let worst = worst_displacement_difference(&cg, &newton);
        eprintln!("{orthogonalize}, precondition {precondition}: worst {worst:e}");
        assert!(
            worst < 1e-7,
            "{orthogonalize}: differs from Newton by {worst:e}"
        );
    }
}

#[test]
fn every_output_only_nox_list_leaves_the_newton_run_unchanged() {
    let plain = nlcg_deck_with(
        NEWTON,
        "      Line Search:\n        Method: \"Polynomial\"\n",
    );
    let full = nlcg_deck_with(
        concat!(
            "      Direction:\n        Method: \"Newton\"\n        Newton:\n",
            "          Forcing Term Method: \"Constant\"\n          Rescue Bad Newton Solve: true\n",
            "          Linear Solver:\n            Aztec Solver: \"GMRES\"\n",
            "            Tolerance: 1.0e-4\n            Max Iterations: 400\n",
            "            Size of Krylov Subspace: 300\n            Output Frequency: 0\n",
            "            Output Solver Details: false\n            Zero Initial Guess: true\n",
            "        Steepest Descent:\n          Scaling Type: \"Quadratic Model Min\"\n",
            "        Nonlinear CG:\n          Restart Frequency: 5\n",
        ),
        concat!(
            "      Line Search:\n        Method: \"Polynomial\"\n",
            "        Polynomial:\n          Default Step: 1.0\n          Max Iters: 100\n",
            "          Minimum Step: 1.0e-12\n          Alpha Factor: 1.0e-4\n",
            "          Min Bounds Factor: 0.1\n          Max Bounds Factor: 0.5\n",
            "          Interpolation Type: \"Cubic\"\n",
            "          Sufficient Decrease Condition: \"Armijo-Goldstein\"\n",
            "          Use Counters: true\n",
            "        Backtrack:\n          Reduction Factor: 0.25\n",
            "        Full Step:\n          Full Step: 0.5\n",
            "        More'-Thuente:\n          Sufficient Decrease: 1.0e-4\n",
            "      Printing:\n        Output Precision: 3\n        Output Processor: 0\n",
            "        MyPID: 0\n        Output Information:\n          Error: true\n",
            "          Warning: true\n          Outer Iteration: true\n",
            "      Status Tests:\n        Test Type: \"Combo\"\n",
        ),
    );
    let (a, notes_a) = run(&plain, "Compression_NLCGQS_3x2x2");
    let (b, notes_b) = run(&full, "Compression_NLCGQS_3x2x2");
    assert!(!notes_a.iter().any(|n| n.contains("Status Tests")));
    assert!(
        notes_b
            .iter()
            .any(|n| n.starts_with("warning: nox.yaml:")
                && n.contains("\"Status Tests\" has no effect")),
        "{notes_b:?}"
    );
    for name in ["DisplacementX", "DisplacementY", "DisplacementZ"] {
        for step in 0..a.times.len() {
            assert_eq!(
                nodal(&a, step, name),
                nodal(&b, step, name),
                "{name} frame {step}"
            );
        }
    }
}

#[test]
fn steepest_descent_and_backtrack_converge_to_the_newton_answer() {
    // A 6-point bar: four free x unknowns, well enough conditioned for steepest descent.
    let solver = |direction: &str, line_search: &str| {
        bar(
            6,
            &format!(
                "  Solver:\n    Final Time: 1.0\n    NOXQuasiStatic:\n      Number of Load Steps: 1\n      Max Solver Iterations: 2000\n      Absolute Tolerance: 1.0e-11\n{direction}{line_search}"
            ),
        )
    };
    let (newton, _) = run(&solver(NEWTON, ""), "bar");
    let sd = "      Direction:\n        Method: \"Steepest Descent\"\n        Steepest Descent:\n          Scaling Type: \"Quadratic Model Min\"\n";
    let backtrack = "      Line Search:\n        Method: \"Backtrack\"\n        Backtrack:\n          Default Step: 1.0\n          Reduction Factor: 0.5\n";
    let (steepest, _) = run(&solver(sd, backtrack), "bar");
    let worst = worst_displacement_difference(&steepest, &newton);
    eprintln!("steepest descent vs Newton: worst {worst:e}");
    assert!(
        worst < 1e-9,
        "steepest descent differs from Newton by {worst:e}"
    );
    // The bar is symmetric about its middle, so u_i + u_{n−1−i} = the end's 0.01 (the
    // strain is not uniform: the points near the ends have fewer bonds).
    let ux = nodal(&steepest, 1, "DisplacementX");
    assert!((ux[5] - 0.01).abs() < 1e-15 && ux[0].abs() < 1e-15);
    for i in 1..3 {
        assert!(
            (ux[i] + ux[5 - i] - 0.01).abs() < 1e-9,
            "points {} and {}: {ux:?}",
            i + 1,
            6 - i
        );
    }
    assert!(ux[1] > 0.0 && ux[1] < ux[2] && ux[2] < 0.005, "{ux:?}");
}

fn refused(direction: &str, line_search: &str, extra: &str) -> (u8, String) {
    let text = nlcg_deck_with(direction, &format!("{line_search}{extra}"));
    let dir = tempfile::tempdir().unwrap();
    let err = prepare(&text, dir.path()).err().expect("refused");
    (err.exit_code(), err.to_string())
}

#[test]
fn nox_methods_not_implemented_are_exit_3_and_what_nox_rejects_exit_2() {
    let ls = |m: &str| format!("      Line Search:\n        Method: \"{m}\"\n");
    let dir = |m: &str| format!("      Direction:\n        Method: \"{m}\"\n");
    let (code, msg) = refused(NEWTON, &ls("More'-Thuente"), "");
    assert_eq!(code, 3, "{msg}");
    assert!(msg.contains("More'-Thuente"), "{msg}");
    let (code, msg) = refused(&dir("Broyden"), "", "");
    assert_eq!(code, 3, "{msg}");
    assert!(msg.contains("Broyden"), "{msg}");
    let (code, msg) = refused(&dir("User Defined"), "", "");
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("NOX rejects"), "{msg}");
    let (code, msg) = refused(
        NEWTON,
        "",
        "      Solver Options:\n        Status Test Check Type: \"Sometimes\"\n",
    );
    assert_eq!(code, 2, "{msg}");
    let (code, msg) = refused(
        &format!(
            "{}        Nonlinear CG:\n          Restart Frequency: 0\n",
            dir("NonlinearCG")
        ),
        &ls("NonlinearCG"),
        "",
    );
    assert_eq!(code, 2, "{msg}");
    assert!(msg.contains("Restart Frequency"), "{msg}");
}

/// An n×1×1 bar of unit spacing pulled at its far end by u = 0.01 t, solved by `solver`.
fn bar(n: usize, solver: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {n}.0
      Y Length: 1.0
      Z Length: 1.0
      Number Points X: {n}
      Number Points Y: 1
      Number Points Z: 1
  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.5
  Boundary Conditions:
    Left Node Set: "1"
    Right Node Set: "{n}"
    Fix:
      Type: "Prescribed Displacement"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Right Node Set"
      Coordinate: "x"
      Value: "0.01*t"
{solver}  Output:
    Output Filename: "bar"
    Output Frequency: 1
    Output Variables:
      Displacement: true
"#
    )
}

#[test]
fn time_steps_without_final_time_give_the_frame_times_quasi_static_and_nox() {
    let times = "\"0.5 1.0 1.5 2.5\"";
    let qs = format!(
        "  Solver:\n    QuasiStatic:\n      Time Steps: {times}\n      Absolute Tolerance: 1.0e-12\n"
    );
    let nox = format!(
        "  Solver:\n    NOXQuasiStatic:\n      Time Steps: {times}\n      Absolute Tolerance: 1.0e-12\n      Direction:\n        Method: \"Newton\"\n"
    );
    for solver in [&qs, &nox] {
        let (file, notes) = run(&bar(3, solver), "bar");
        // The first time is the start: the initial frame is at 0.5, not at Initial Time 0.
        assert_eq!(file.times, vec![0.5, 1.0, 1.5, 2.5], "{solver}");
        assert!(
            notes.iter().all(|n| !n.starts_with("warning:")),
            "{notes:?}"
        );
        // The pulled end moves by the increments of u = 0.01 t from the first time on (the
        // value at the start is not imposed, spec §8.1): 0.01 (t − 0.5).
        for (k, t) in file.times.iter().enumerate() {
            let ux = nodal(&file, k, "DisplacementX");
            let want = 0.01 * (t - 0.5);
            assert!(
                (ux[2] - want).abs() < 1e-15,
                "frame {k}: {} vs {want}",
                ux[2]
            );
        }
    }
}

#[test]
fn time_steps_override_initial_time_and_final_time_with_load_steps_overrides_time_steps() {
    // Initial and Final Time without Number of Load Steps: Time Steps, with warnings.
    let text = bar(
        3,
        "  Solver:\n    Initial Time: 0.0\n    Final Time: 9.0\n    QuasiStatic:\n      Time Steps: \"1.0 2.0\"\n      Absolute Tolerance: 1.0e-12\n",
    );
    let (file, notes) = run(&text, "bar");
    assert_eq!(file.times, vec![1.0, 2.0]);
    for key in ["Initial Time", "Final Time"] {
        assert!(
            notes.iter().any(|n| n.starts_with("warning: nox.yaml:")
                && n.contains(&format!("\"{key}\" is ignored"))),
            "{key}: {notes:?}"
        );
    }
    // Final Time and Number of Load Steps: those, and Time Steps is ignored with a warning.
    let text = bar(
        3,
        "  Solver:\n    Final Time: 2.0\n    NOXQuasiStatic:\n      Number of Load Steps: 4\n      Time Steps: \"1.0 2.0\"\n      Absolute Tolerance: 1.0e-12\n      Direction:\n        Method: \"Newton\"\n",
    );
    let (file, notes) = run(&text, "bar");
    assert_eq!(file.times, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
    assert!(
        notes
            .iter()
            .any(|n| n.contains("\"Time Steps\" is ignored")),
        "{notes:?}"
    );
    // Number of Load Steps without Final Time or Time Steps: Peridigm stops too.
    let text = bar(
        3,
        "  Solver:\n    QuasiStatic:\n      Number of Load Steps: 4\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let err = prepare(&text, dir.path()).err().expect("refused");
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("No valid time step data"), "{err}");
}
