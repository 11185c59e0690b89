//! Live progress of the implicit solvers (issue 27, item 4): with `Verbose: true` every Newton
//! iteration of QuasiStatic, NOXQuasiStatic and Implicit is a line on stderr ("Load step k,
//! iteration i, residual = r (tolerance t), n linear-solver iterations", as Peridigm prints
//! them in `executeQuasiStatic`/`executeImplicit`), and the run ends with where its time went;
//! without `Verbose` (and without a terminal, as here) none of it is printed.
use std::process::Command;

/// A chain of 30 points along x (δ = 2.5), its 4 end points on each side pulled apart to a
/// strain of 5 % over the solver, y and z held: large enough a stretch that the Elastic
/// model's geometric nonlinearity takes Newton several iterations.
fn deck(solver: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 30.0
      Y Length: 1.0
      Z Length: 1.0
      Number Points X: 30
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
      Horizon: 2.5
  Boundary Conditions:
    Left Node Set: "1 2 3 4"
    Right Node Set: "27 28 29 30"
    Left X:
      Type: "Prescribed Displacement"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "0.05*x*t"
    Right X:
      Type: "Prescribed Displacement"
      Node Set: "Right Node Set"
      Coordinate: "x"
      Value: "0.05*x*t"
    Hold Y:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "0.0"
    Hold Z:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "0.0"
{solver}  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Displacement: true
"#
    )
}

const QUASI_STATIC: &str = "  Solver:\n    Verbose: VERBOSE\n    Final Time: 1.0\n    QuasiStatic:\n      Number of Load Steps: 2\n      Relative Tolerance: 1.0e-10\n";
const NOX: &str = "  Solver:\n    Verbose: VERBOSE\n    Final Time: 2.0\n    NOXQuasiStatic:\n      Nonlinear Solver: \"Line Search Based\"\n      Number of Load Steps: 2\n      Absolute Tolerance: 1.0e-10\n      Direction:\n        Method: \"Newton\"\n";
const IMPLICIT: &str = "  Solver:\n    Verbose: VERBOSE\n    Final Time: 2.0\n    Implicit:\n      Fixed dt: 1.0\n      Absolute Tolerance: 1.0e-10\n";

/// One iteration line: (step, iteration, residual, tolerance, linear-solver iterations).
type Line = (u64, u32, f64, f64, Option<u64>);

/// Runs the deck (stderr is a pipe, not a terminal) and returns stderr, the iteration lines
/// (whose step word must be `stepping`) and the `time:` lines.
fn run(solver: &str, verbose: bool, stepping: &str) -> (String, Vec<Line>, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let text = deck(&solver.replace("VERBOSE", if verbose { "true" } else { "false" }));
    std::fs::write(dir.path().join("run.yaml"), text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("run.yaml")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stderr}");
    let mut lines = Vec::new();
    for l in stderr.lines().filter(|l| l.contains(", iteration ")) {
        let rest = l
            .strip_prefix(stepping)
            .unwrap_or_else(|| panic!("`{l}` does not start with {stepping}"));
        let num = |s: &str| s.trim().to_string();
        let (step, rest) = rest.split_once(", iteration ").unwrap();
        let (iteration, rest) = rest.split_once(", residual = ").unwrap();
        let (residual, rest) = rest.split_once(" (tolerance ").unwrap();
        let (tolerance, rest) = rest.split_once(')').unwrap();
        let linear = rest
            .strip_prefix(", ")
            .and_then(|r| r.split_once(" linear-solver iteration"))
            .map(|(n, _)| n.parse().unwrap());
        lines.push((
            num(step).parse().unwrap(),
            num(iteration).parse().unwrap(),
            num(residual).parse().unwrap(),
            num(tolerance).parse().unwrap(),
            linear,
        ));
    }
    let times = stderr
        .lines()
        .filter(|l| l.starts_with("time:"))
        .map(str::to_string)
        .collect();
    (stderr, lines, times)
}

/// Every step's iterations are numbered 0, 1, … with falling residuals, every one but the last
/// above the tolerance and the last below it (a step whose predictor is already converged has
/// its iteration 0 only); every iteration after 0 names its linear-solver iterations (0 for
/// QuasiStatic's predictor step, which solves nothing, and never "tangent reused"), and the run
/// solved at least once.
fn check_iterations(stderr: &str, lines: &[Line], steps: u64) {
    for step in 1..=steps {
        let of: Vec<&Line> = lines.iter().filter(|l| l.0 == step).collect();
        assert!(!of.is_empty(), "step {step}: no iteration\n{stderr}");
        for (k, l) in of.iter().enumerate() {
            assert_eq!(l.1 as usize, k, "step {step}: numbering\n{stderr}");
            let last = k + 1 == of.len();
            assert_eq!(
                l.2 <= l.3,
                last,
                "step {step} iteration {k} against tolerance\n{stderr}"
            );
            if k > 0 {
                assert!(l.2 < of[k - 1].2, "step {step}: residual rose\n{stderr}");
                assert!(l.4.is_some(), "no linear iterations\n{stderr}");
            } else {
                assert_eq!(l.4, None);
            }
        }
    }
    let solves: Vec<u64> = lines
        .iter()
        .filter_map(|l| l.4)
        .filter(|&n| n > 0)
        .collect();
    assert!(!solves.is_empty(), "no linear solve\n{stderr}");
    for l in stderr
        .lines()
        .filter(|l| l.contains(" 0 linear-solver iterations"))
    {
        assert!(
            !l.contains("tangent reused"),
            "a step that solved nothing: {l}"
        );
    }
}

fn check_breakdown(stderr: &str, times: &[String], phases: &[&str]) {
    assert!(times[0].contains(" s run after a "), "{stderr}");
    for phase in phases {
        assert!(
            times.iter().any(|t| t.contains(phase)),
            "no `{phase}` line\n{stderr}"
        );
    }
    assert!(times.last().unwrap().contains("other"), "{stderr}");
}

#[test]
fn quasi_static_verbose_prints_every_newton_iteration_and_where_the_time_went() {
    let (stderr, lines, times) = run(QUASI_STATIC, true, "Load step ");
    check_iterations(&stderr, &lines, 2);
    check_breakdown(
        &stderr,
        &times,
        &[
            "model evaluation",
            "tangent assembly",
            "linear solves",
            "preconditioner",
            "output",
        ],
    );
    assert!(
        times.iter().any(|t| t.contains("CG/GMRES iterations")),
        "{stderr}"
    );
}

#[test]
fn nox_quasi_static_verbose_prints_every_newton_iteration() {
    let (stderr, lines, times) = run(NOX, true, "Load step ");
    check_iterations(&stderr, &lines, 2);
    check_breakdown(&stderr, &times, &["model evaluation", "linear solves"]);
}

#[test]
fn implicit_verbose_prints_every_newton_iteration() {
    let (stderr, lines, times) = run(IMPLICIT, true, "Time step ");
    check_iterations(&stderr, &lines, 2);
    check_breakdown(&stderr, &times, &["model evaluation", "tangent assembly"]);
}

#[test]
fn without_verbose_nothing_new_is_printed() {
    for (solver, stepping) in [
        (QUASI_STATIC, "Load step "),
        (NOX, "Load step "),
        (IMPLICIT, "Time step "),
    ] {
        let (stderr, lines, times) = run(solver, false, stepping);
        assert!(lines.is_empty() && times.is_empty(), "{stderr}");
        assert!(
            !stderr
                .lines()
                .any(|l| l.starts_with(stepping) || l.starts_with("step ")),
            "no progress lines without Verbose: {stderr}"
        );
    }
}
