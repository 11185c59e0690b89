//! `Multiphysics: 1` with `NOXQuasiStatic` and `Implicit` (issue 22 item 4):
//! `systems::solver::multiphysics_nox` (NOX's load-stepped solve of the QuasiStatic residual
//! over displacement and fluid pressure) and `systems::solver::multiphysics_implicit`
//! (Newmark-β for u, backward Euler for the pressure, r_U = (U − Uₙ)/Δt − F/(ρ_f c_f)),
//! checked against the limits of `tests/multiphysics.rs`, against the QuasiStatic solve, a hand
//! solve of one backward-Euler step and plain Implicit.
use peridigm::exodus::ExodusFile;

#[path = "common/multiphysics_grid.rs"]
mod grid;
use grid::{
    all_displacements_held, assert_drained, assert_linear_bar, condition, drained_block_conditions,
    ends_at_pressure, grid_deck, grid_set, linear_bar_conditions, nodal, run_grid, run_grid_with,
    with_solver,
};

/// A `NOXQuasiStatic` list of `steps` load steps converging to ‖F‖₂ ≤ 1e-11, with `extra`
/// lines (the nonlinear solver's choices).
fn nox(steps: usize, extra: &str) -> String {
    format!(
        "    NOXQuasiStatic:\n      Number of Load Steps: {steps}\n      Absolute Tolerance: 1.0e-11\n      Max Solver Iterations: 20\n      Direction:\n        Method: \"Newton\"\n{extra}"
    )
}

/// An `Implicit` list with Δt = `dt`, converging to ‖r‖₂ ≤ 1e-12.
fn implicit(dt: &str) -> String {
    format!(
        "    Implicit:\n      Fixed dt: {dt}\n      Absolute Tolerance: 1.0e-12\n      Maximum Solver Iterations: 20\n"
    )
}

/// The NOX choices the multiphysics solve takes.
const NOX_CHOICES: [&str; 4] = [
    "      Nonlinear Solver: \"Line Search Based\"\n",
    "      Nonlinear Solver: \"Line Search Based\"\n      Line Search:\n        Method: \"Polynomial\"\n",
    "      Nonlinear Solver: \"Line Search Based\"\n      Line Search:\n        Method: \"Backtrack\"\n",
    "      Nonlinear Solver: \"Inexact Trust Region Based\"\n",
];

/// The drained block and the steady bar of `tests/multiphysics.rs` under NOXQuasiStatic, with
/// every line search and the trust region: the same limits to the same tolerances.
#[test]
fn nox_quasi_static_gives_the_drained_block_and_the_linear_bar() {
    for choice in NOX_CHOICES {
        let deck = grid_deck([4, 4, 4], 1.75, &drained_block_conditions(), 4);
        let file = run_grid(&with_solver(&deck, &nox(4, choice), "1.0"));
        assert_eq!(file.times, vec![0.0, 0.25, 0.5, 0.75, 1.0], "{choice}");
        assert_drained(&file);
    }
    let deck = grid_deck([12, 3, 3], 1.75, &linear_bar_conditions(), 2);
    assert_linear_bar(&run_grid(&with_solver(
        &deck,
        &nox(2, NOX_CHOICES[0]),
        "1.0",
    )));
}

/// A coupled problem with no closed form: a 6 × 2 × 2 bar held on its first layer, the pressure
/// 1 + 5xt prescribed on its two end layers, free to swell in between.
fn swelling_bar() -> String {
    let n = [6, 2, 2];
    let mut bcs = format!(
        "    Ends Node Set: \"{}\"\n    First Node Set: \"{}\"\n",
        grid_set(n, |i, _, _| i == 0 || i == 5),
        grid_set(n, |i, _, _| i == 0)
    );
    bcs += &condition(
        "Pressure",
        "Prescribed Fluid Pressure U",
        "Ends Node Set",
        "x",
        "1.0 + 5.0*x*t",
    );
    for c in ["x", "y", "z"] {
        bcs += &condition(
            &format!("Hold {c}"),
            "Prescribed Displacement",
            "First Node Set",
            c,
            "0.0",
        );
    }
    grid_deck(n, 1.75, &bcs, 3)
}

/// max |a − b| over the displacement and pressure of every step, and the largest |a|.
fn difference(a: &ExodusFile, b: &ExodusFile, names: &[&str]) -> (f64, f64) {
    assert_eq!(a.times, b.times);
    let (mut diff, mut scale) = (0.0_f64, 0.0_f64);
    for step in 0..a.times.len() {
        for name in names {
            for (x, y) in nodal(a, step, name).iter().zip(nodal(b, step, name)) {
                diff = diff.max((x - y).abs());
                scale = scale.max(x.abs());
            }
        }
    }
    (diff, scale)
}

/// NOXQuasiStatic and QuasiStatic solve the same residual: on the swelling bar (nonlinear in
/// u, coupled to p) their answers agree to the Newton tolerance (both 1e-11 on the residual).
#[test]
fn nox_quasi_static_agrees_with_quasi_static_on_a_coupled_problem() {
    let qs = swelling_bar();
    let reference = run_grid(&qs);
    for choice in NOX_CHOICES {
        let file = run_grid(&with_solver(&qs, &nox(3, choice), "1.0"));
        for names in [
            &["DisplacementX", "DisplacementY", "DisplacementZ"][..],
            &["Fluid_Pressure_U"][..],
        ] {
            let (diff, scale) = difference(&file, &reference, names);
            assert!(scale > 1e-3, "{names:?}: the bar responds ({scale:e})");
            assert!(
                diff <= 1e-9 * scale,
                "{choice}{names:?}: NOX and QuasiStatic differ by {diff:e} (scale {scale:e})"
            );
        }
    }
}

/// A `NOXQuasiStatic` list of `steps` load steps to ‖F‖₂ ≤ `tolerance` within `max_iterations`,
/// `solver_level` the `Solver` list's lines before it (`Peridigm Preconditioner`) and `lines`
/// its `Direction` and `Line Search` lists.
fn nox_list(
    steps: usize,
    max_iterations: u32,
    tolerance: f64,
    solver_level: &str,
    lines: &str,
) -> String {
    format!(
        "{solver_level}    NOXQuasiStatic:\n      Nonlinear Solver: \"Line Search Based\"\n      Number of Load Steps: {steps}\n      Absolute Tolerance: {tolerance:e}\n      Max Solver Iterations: {max_iterations}\n      Max Age Of Prec: 3\n{lines}"
    )
}

/// The NOX choices that use the tangent in their directions: Jacobian-free Newton with each
/// `Peridigm Preconditioner` (the tangent's LU, the inverses of the points' 4×4 diagonal
/// blocks, none; the first also under the `NonlinearCG` line search) and `NonlinearCG`
/// preconditioned by AztecOO-style GMRES steps on the tangent (20 of them with
/// Fletcher–Reeves, 15 with Polak–Ribière), each with its iteration cap.
const TANGENT_DIRECTIONS: [(&str, &str, u32); 6] = [
    (
        "    Peridigm Preconditioner: \"Full Tangent\"\n",
        "      Direction:\n        Method: \"Newton\"\n        Newton:\n          Linear Solver:\n            Jacobian Operator: \"Matrix-Free\"\n            Preconditioner: \"AztecOO\"\n            Tolerance: 1.0e-10\n      Line Search:\n        Method: \"Polynomial\"\n",
        20,
    ),
    (
        "    Peridigm Preconditioner: \"Block 3x3\"\n",
        "      Direction:\n        Method: \"Newton\"\n        Newton:\n          Linear Solver:\n            Jacobian Operator: \"Matrix-Free\"\n            Preconditioner: \"User Defined\"\n            Tolerance: 1.0e-10\n",
        20,
    ),
    (
        "    Peridigm Preconditioner: \"None\"\n",
        "      Direction:\n        Method: \"Newton\"\n        Newton:\n          Linear Solver:\n            Jacobian Operator: \"Matrix-Free\"\n            Preconditioner: \"None\"\n            Tolerance: 1.0e-10\n",
        20,
    ),
    (
        "    Peridigm Preconditioner: \"Full Tangent\"\n",
        "      Direction:\n        Method: \"Newton\"\n        Newton:\n          Linear Solver:\n            Jacobian Operator: \"Matrix-Free\"\n            Preconditioner: \"AztecOO\"\n            Tolerance: 1.0e-10\n      Line Search:\n        Method: \"NonlinearCG\"\n",
        20,
    ),
    (
        "    Peridigm Preconditioner: \"Full Tangent\"\n",
        "      Direction:\n        Method: \"NonlinearCG\"\n        Nonlinear CG:\n          Restart Frequency: 10\n          Precondition: \"On\"\n          Orthogonalize: \"Fletcher-Reeves\"\n          Update Jacobian: 1\n          Linear Solver:\n            Preconditioner: \"AztecOO\"\n            AztecOO Preconditioner Iterations: 20\n      Line Search:\n        Method: \"NonlinearCG\"\n",
        3000,
    ),
    (
        "    Peridigm Preconditioner: \"Block 3x3\"\n",
        "      Direction:\n        Method: \"NonlinearCG\"\n        Nonlinear CG:\n          Precondition: \"On\"\n          Orthogonalize: \"Polak-Ribiere\"\n          Update Jacobian: 2\n          Linear Solver:\n            Preconditioner: \"AztecOO\"\n            AztecOO Preconditioner Iterations: 15\n      Line Search:\n        Method: \"NonlinearCG\"\n",
        3000,
    ),
];

/// `Steepest Descent` with three `Scaling Type`s and three line searches: slow (thousands of
/// iterations a step here), as NOX's is. Unpreconditioned `NonlinearCG`, whose line search
/// assumes a symmetric Jacobian, is not among them: on this coupled (unsymmetric) problem it
/// ends on a folded equilibrium of the line (u = 2, also a root of F); the plain solve's tests
/// take it on a symmetric one (`tests/nox_options.rs`).
const GRADIENT_DIRECTIONS: [(&str, &str, u32); 3] = [
    (
        "",
        "      Direction:\n        Method: \"Steepest Descent\"\n      Line Search:\n        Method: \"Backtrack\"\n        Backtrack:\n          Minimum Step: 1.0e-30\n",
        20000,
    ),
    (
        "",
        "      Direction:\n        Method: \"Steepest Descent\"\n        Steepest Descent:\n          Scaling Type: \"Quadratic Model Min\"\n      Line Search:\n        Method: \"Full Step\"\n",
        20000,
    ),
    (
        "",
        "      Direction:\n        Method: \"Steepest Descent\"\n        Steepest Descent:\n          Scaling Type: \"F 2-Norm\"\n      Line Search:\n        Method: \"Polynomial\"\n",
        20000,
    ),
];

/// `directions` on `deck`, each converged to ‖F‖₂ ≤ `tolerance`, reach `reference`: u and U
/// within `agreement` of their largest.
fn assert_nox_directions_reach(
    deck: &str,
    reference: &ExodusFile,
    directions: &[(&str, &str, u32)],
    (tolerance, agreement): (f64, f64),
) {
    for (solver_level, lines, max_iterations) in directions {
        let deck = with_solver(
            deck,
            &nox_list(3, *max_iterations, tolerance, solver_level, lines),
            "1.0",
        );
        let file = run_grid(&deck);
        for names in [
            &["DisplacementX", "DisplacementY", "DisplacementZ"][..],
            &["Fluid_Pressure_U"][..],
        ] {
            let (diff, scale) = difference(&file, reference, names);
            assert!(scale > 1e-3, "{names:?}: the problem responds ({scale:e})");
            assert!(
                diff <= agreement * scale,
                "{solver_level}{lines}{names:?}: NOX and QuasiStatic differ by {diff:e} (scale {scale:e})"
            );
        }
    }
}

/// A swelling line of three points (nearest-neighbour bonds), held at its first point and in
/// y and z, the pressure 1 + xt/2 on its two ends: three unknowns, permeable enough that the
/// flux rows are about as large as the force rows, so that the gradient directions, which
/// converge at a rate set by J's condition number squared, get there.
fn swelling_line() -> String {
    let n = [3, 1, 1];
    let mut bcs = "    Ends Node Set: \"1 3\"\n    First Node Set: \"1\"\n".to_string();
    bcs += &condition(
        "Pressure",
        "Prescribed Fluid Pressure U",
        "Ends Node Set",
        "x",
        "1.0 + 0.5*x*t",
    );
    bcs += &condition(
        "Hold x",
        "Prescribed Displacement",
        "First Node Set",
        "x",
        "0.0",
    );
    for c in ["y", "z"] {
        bcs += &condition(
            &format!("Hold {c}"),
            "Prescribed Displacement",
            "Full Domain",
            c,
            "0.0",
        );
    }
    grid_deck(n, 1.75, &bcs, 3).replace("Permeability: 0.02", "Permeability: 1000.0")
}

/// Every NOX direction, Jacobian operator and line search reaches the QuasiStatic answer:
/// those that use the tangent on the swelling bar (‖F‖₂ ≤ 1e-11, u and U within 1e-8 of their
/// largest; measured ≤ 2.3e-12), steepest descent on the swelling line (‖F‖₂ ≤ 1e-6, within
/// 1e-6; measured ≤ 1.1e-7).
#[test]
fn every_nox_direction_and_matrix_free_newton_reach_the_quasi_static_answer() {
    let bar = swelling_bar();
    assert_nox_directions_reach(&bar, &run_grid(&bar), &TANGENT_DIRECTIONS, (1e-11, 1e-8));
    let line = swelling_line();
    assert_nox_directions_reach(&line, &run_grid(&line), &GRADIENT_DIRECTIONS, (1e-6, 1e-6));
}

/// Every point's sums run in a fixed order: NOXQuasiStatic and Implicit give the same bits on
/// one thread and on three.
#[test]
fn multiphysics_nox_and_implicit_do_not_depend_on_the_thread_count() {
    let qs = swelling_bar();
    for deck in [
        with_solver(&qs, &nox(3, NOX_CHOICES[0]), "1.0"),
        with_solver(&qs, &implicit("0.25"), "1.0"),
    ] {
        let one = run_grid_with(&deck, &["--threads", "1"]);
        let three = run_grid_with(&deck, &["--threads", "3"]);
        for name in &one.nodal_var_names {
            for step in 0..one.times.len() {
                assert_eq!(
                    nodal(&one, step, name),
                    nodal(&three, step, name),
                    "{name} at step {step}"
                );
            }
        }
    }
}

/// Transient diffusion: the 12 × 3 × 3 bar with every displacement held starts at U = 0; its
/// two end layers step to U = x/2 at the first step and are held there. Backward Euler relaxes the inside towards
/// the linear steady profile U = x/2 (the steady state of
/// `steady_fluid_pressure_between_two_prescribed_pressures_is_linear`): the error falls every
/// step (down to the solve's rounding) and ends below 1e-10 of the end pressure.
#[test]
fn implicit_pressure_diffuses_to_the_linear_steady_profile() {
    let n = [12, 3, 3];
    // A constant value: the first step sets U = g (the increment rule's g − U when g does
    // not change), a step change from 0, and the later ones hold it.
    let bcs = ends_at_pressure(n, "0.5*x") + &all_displacements_held();
    let deck = with_solver(&grid_deck(n, 1.75, &bcs, 1), &implicit("200.0"), "20000.0");
    let file = run_grid(&deck);
    assert_eq!(file.times.len(), 101);
    let mut previous = f64::INFINITY;
    for step in 1..file.times.len() {
        let p = nodal(&file, step, "Fluid_Pressure_U");
        let error = p
            .iter()
            .zip(&file.coords)
            .fold(0.0_f64, |m, (p, x)| m.max((p - 0.5 * x[0]).abs()));
        // Until it reaches the rounding of the solve (~1e-12).
        assert!(
            error < previous || previous < 1e-10,
            "step {step}: error {error:e} after {previous:e}"
        );
        previous = error;
        if step == 1 {
            assert!(error > 0.1, "the first step is far from steady: {error:e}");
        }
    }
    assert!(previous <= 1e-10 * 5.75, "final error {previous:e}");
}

/// One backward-Euler step by hand on a line of three unit points (horizon 1.5: nearest
/// neighbours, |η| = 1, V = 1), displacements held, U = 0 at the start, U₀ stepped to 1 (held),
/// `Fluid compressibility` 2 (so ρ_f c_f = 2 and the division matters). Every bond carries
/// q = cκ(p_j − p_i), c = (ρ_f/μ)·4/(πδ²), κ = κ₀ + (κ_max − κ₀)/(1 + exp(a(0 − d_c))),
/// κ₀ = k/4, and F_i = 2cκ Σ_j (p_j − p_i); with s = 2cκ/(ρ_f c_f) the step is
/// (I/Δt − A)U = Uₙ/Δt + b, A = s[[−2, 1], [1, −1]], b = (s·1, 0).
#[test]
fn one_implicit_step_is_the_backward_euler_solve_by_hand() {
    let n = [3, 1, 1];
    let mut bcs = "    First Node Set: \"1\"\n".to_string();
    bcs += &condition(
        "Step",
        "Prescribed Fluid Pressure U",
        "First Node Set",
        "x",
        "1.0",
    );
    bcs += &all_displacements_held();
    let dt = 0.7;
    let deck = with_solver(
        &grid_deck(n, 1.5, &bcs, 1),
        &implicit(&format!("{dt}")),
        &format!("{dt}"),
    )
    .replace("Fluid compressibility: 1.0", "Fluid compressibility: 2.0");
    let file = run_grid(&deck);
    assert_eq!(file.times.len(), 2);
    let (k, rho_f, mu, horizon) = (0.02, 1.0, 0.5, 1.5);
    let (kappa_max, alpha, d_c): (f64, f64, f64) = (0.01, 0.25, 0.1);
    let c = (rho_f / mu) * 4.0 / (std::f64::consts::PI * horizon * horizon);
    let kappa0 = k / 4.0;
    let kappa = kappa0 + (kappa_max - kappa0) / (1.0 + (alpha * (0.0 - d_c)).exp());
    let s = 2.0 * c * kappa / (rho_f * 2.0);
    // [[1/Δt + 2s, −s], [−s, 1/Δt + s]] (U₁, U₂) = (s, 0).
    let (a11, a12, a22) = (1.0 / dt + 2.0 * s, -s, 1.0 / dt + s);
    let det = a11 * a22 - a12 * a12;
    let expected = [1.0, s * a22 / det, -a12 * s / det];
    let p = nodal(&file, 1, "Fluid_Pressure_U");
    for i in 0..3 {
        assert!(
            (p[i] - expected[i]).abs() <= 1e-10 * expected[i].abs(),
            "point {i}: U = {}, hand {}",
            p[i],
            expected[i]
        );
    }
    // V = (U − Uₙ)/Δt at the step's end.
    let v = nodal(&file, 1, "Fluid_Pressure_V");
    for i in 1..3 {
        assert!(
            (v[i] - expected[i] / dt).abs() <= 1e-10 * expected[i] / dt,
            "point {i}: V = {}",
            v[i]
        );
    }
}

/// With the fluid at rest (U = 0 everywhere and no flow) the coupling term −3ωpζ/m vanishes
/// and the mechanical part of a multiphysics Implicit run is plain Implicit of the same LPS
/// block (`Elastic`, same moduli and density): a 4 × 2 × 2 block pulled at one end, 20 steps.
#[test]
fn implicit_with_the_fluid_at_rest_is_plain_implicit() {
    let n = [4, 2, 2];
    let mut bcs = format!(
        "    Left Node Set: \"{}\"\n    Right Node Set: \"{}\"\n",
        grid_set(n, |i, _, _| i == 0),
        grid_set(n, |i, _, _| i == 3)
    );
    bcs += &condition(
        "Fix",
        "Prescribed Displacement",
        "Left Node Set",
        "x",
        "0.0",
    );
    bcs += &condition(
        "Pull",
        "Prescribed Displacement",
        "Right Node Set",
        "x",
        "0.01*t",
    );
    let coupled = with_solver(&grid_deck(n, 1.75, &bcs, 1), &implicit("0.05"), "1.0");
    let plain: String = coupled
        .replace("  Multiphysics: 1\n", "")
        .replace("Multiphysics Rock", "Rock")
        .replace("\"Multiphysics Elastic\"", "\"Elastic\"")
        .lines()
        .filter(|l| {
            let l = l.trim_start();
            !(l.starts_with("Permeability")
                || l.starts_with("Fluid")
                || l.starts_with("Max permeability")
                || l.starts_with("Flux_Density"))
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let a = run_grid(&coupled);
    let b = run_grid(&plain);
    let names = ["DisplacementX", "DisplacementY", "DisplacementZ"];
    let (diff, scale) = difference(&a, &b, &names);
    assert!(scale > 1e-3, "the block moves: {scale:e}");
    assert!(
        diff <= 1e-12 * scale,
        "multiphysics and plain Implicit differ by {diff:e} (scale {scale:e})"
    );
    let p = nodal(&a, a.times.len() - 1, "Fluid_Pressure_U");
    assert!(p.iter().all(|&v| v == 0.0), "{p:?}");
}
