//! The implicit and quasi-static solvers against closed forms and against each other: the
//! analytic tangents against finite differences (coloured and point by point), a static bar
//! whose interior strain is the applied strain, an explicit and a quasi-static run of the same
//! slow loading, and failure to converge (spec §6.5–6.7, §6.9).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::BondDamage;
use components::point::{Kinematics, PointData};
use peridigm::exodus::{ExodusFile, read_exodus};
use systems::schedule::ModelEvaluation;
use systems::solver::sparse::BlockMatrix;
use systems::solver::tangent;

fn grid(nx: usize, ny: usize, nz: usize, horizon: f64) -> String {
    format!(
        r#"  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {nx}.0
      Y Length: {ny}.0
      Z Length: {nz}.0
      Number Points X: {nx}
      Number Points Y: {ny}
      Number Points Z: {nz}
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: {horizon}
"#
    )
}

const ELASTIC: &str = r#"  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
"#;

const BOND_BASED: &str = r#"  Materials:
    M:
      Material Model: "Elastic Bond Based"
      Density: 1.0
      Bulk Modulus: 1.0
"#;

fn prepare(text: &str, dir: &std::path::Path) -> peridigm::run::Simulation {
    let deck = peridigm::deck::parse_yaml(text, std::path::Path::new("implicit.yaml")).unwrap();
    peridigm::run::Simulation::prepare(&deck, dir, dir).unwrap()
}

fn run(text: &str) -> (ExodusFile, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(text, dir.path());
    sim.run(&mut |_| {}).unwrap();
    (read_exodus(&dir.path().join("run.e")).unwrap(), dir)
}

fn nodal(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file.nodal_var_names.iter().position(|n| n == name).unwrap();
    file.nodal_var(step, k)
}

const OUTPUT: &str = r#"  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Velocity: true
"#;

/// A world on a 4×3×3 grid with δ = 1.75, deformed by a smooth nonlinear field and with some
/// bonds broken or half damaged, evaluated there.
fn deformed_world(material: &str) -> (World, tempfile::TempDir) {
    let text = format!(
        "Peridigm:\n{}{}  Solver:\n    Final Time: 1.0\n    QuasiStatic:\n      Number of Load Steps: 1\n{OUTPUT}",
        grid(4, 3, 3, 1.75),
        material
    );
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(&text, dir.path());
    let mut world = std::mem::take(sim.world_mut());
    {
        let reference = world.resource::<PointData>().reference.clone();
        let mut kin = world.resource_mut::<Kinematics>();
        for (i, x) in reference.iter().enumerate() {
            let u = DVec3::new(
                0.01 * x.x * x.y + 0.003 * (x.z * 1.3).sin(),
                -0.02 * x.y + 0.004 * x.x * x.x,
                0.015 * x.z * x.x - 0.002 * x.y,
            );
            kin.displacement[i] = u;
            kin.current[i] = *x + u;
        }
    }
    {
        let mut d = world.resource_mut::<BondDamage>();
        for b in (0..d.np1.len()).step_by(7) {
            d.np1[b] = if b % 2 == 0 { 1.0 } else { 0.5 };
        }
        d.n = d.np1.clone();
    }
    world.run_schedule(ModelEvaluation);
    (world, dir)
}

fn max_abs(k: &BlockMatrix) -> f64 {
    k.values
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
}

fn max_diff(a: &BlockMatrix, b: &BlockMatrix) -> f64 {
    a.values
        .iter()
        .flatten()
        .zip(b.values.iter().flatten())
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

fn check_tangents(material: &str) {
    let (mut world, _dir) = deformed_world(material);
    let pattern = std::sync::Arc::new(tangent::pattern_of(&world));
    let analytic = tangent::assemble_analytic(&world, &pattern);
    let (colours, n_colours) =
        tangent::colouring(world.resource::<components::bonds::BondFamily>());
    let n = colours.len();
    assert!(n_colours < n, "{n_colours} colours for {n} points");
    let eps = 1.0e-6;
    let coloured =
        tangent::assemble_finite_difference(&mut world, &pattern, &colours, n_colours, eps, 1.0);
    let one_by_one: Vec<u32> = (0..n as u32).collect();
    let pointwise =
        tangent::assemble_finite_difference(&mut world, &pattern, &one_by_one, n, eps, 1.0);
    let scale = max_abs(&analytic);
    assert!(scale > 0.0);
    let d_fd = max_diff(&analytic, &coloured) / scale;
    let d_col = max_diff(&coloured, &pointwise) / scale;
    eprintln!(
        "{} colours for {n} points; analytic vs coloured FD {d_fd:e}, coloured vs point-by-point FD {d_col:e} (relative to max |K| = {scale:e})",
        n_colours
    );
    // Central differences with ε = 1e-6: truncation O(ε²), rounding O(1e-16/ε).
    assert!(d_fd < 1e-7, "analytic vs FD: {d_fd:e}");
    // Colouring changes nothing but rounding.
    assert!(d_col < 1e-8, "coloured vs point by point: {d_col:e}");
}

#[test]
fn elastic_analytic_tangent_matches_finite_differences() {
    check_tangents(ELASTIC);
}

#[test]
fn bond_based_analytic_tangent_matches_finite_differences() {
    check_tangents(BOND_BASED);
}

/// A chain of 30 points along x with δ = 2.5 (two neighbours each side); u_x = ε x on the 4
/// points at each end, y and z held: every free point has two hops of full families, so the
/// linear field is the exact discrete equilibrium.
fn bar_deck(material: &str, strain: f64) -> String {
    format!(
        r#"Peridigm:
{}{}  Boundary Conditions:
    Left Node Set: "1 2 3 4"
    Right Node Set: "27 28 29 30"
    Left X:
      Type: "Prescribed Displacement"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "{strain}*x*t"
    Right X:
      Type: "Prescribed Displacement"
      Node Set: "Right Node Set"
      Coordinate: "x"
      Value: "{strain}*x*t"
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
  Solver:
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 2
      Relative Tolerance: 1.0e-12
{OUTPUT}"#,
        grid(30, 1, 1, 2.5),
        material
    )
}

fn check_static_bar(material: &str) {
    let strain = 1.0e-3;
    let (file, _dir) = run(&bar_deck(material, strain));
    let last = file.times.len() - 1;
    let ux = nodal(&file, last, "DisplacementX");
    let mut worst = 0.0_f64;
    for i in 4..25 {
        // Points are 1 apart.
        let e = ux[i + 1] - ux[i];
        worst = worst.max((e - strain).abs() / strain);
    }
    eprintln!("interior strain: worst relative error {worst:e}");
    assert!(worst < 1e-8, "interior strain off by {worst:e}");
}

#[test]
fn static_bar_interior_strain_is_the_applied_strain_elastic() {
    check_static_bar(ELASTIC);
}

#[test]
fn static_bar_interior_strain_is_the_applied_strain_bond_based() {
    check_static_bar(BOND_BASED);
}

/// A 10×2×2 bar, min-x face fixed, max-x face pulled to U by a cosine ramp over T = 2000
/// (about 100 periods of its lowest mode), then the final displacements compared.
fn slow_pull(solver: &str) -> Vec<f64> {
    let text = format!(
        r#"Peridigm:
{}{}  Boundary Conditions:
    Min X Node Set: "1 11 21 31"
    Max X Node Set: "10 20 30 40"
    Fix X:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.0"
    Fix Y:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "y"
      Value: "0.0"
    Fix Z:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "z"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "x"
      Value: "0.005*(1.0-cos(3.141592653589793*t/2000.0))"
  Solver:
    Final Time: 2000.0
{solver}
  Output:
    Output Filename: "run"
    Output Frequency: 100000
    Output Variables:
      Displacement: true
"#,
        grid(10, 2, 2, 1.75),
        ELASTIC
    );
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(&text, dir.path());
    sim.run(&mut |_| {}).unwrap();
    sim.world()
        .resource::<Kinematics>()
        .displacement
        .iter()
        .map(|u| u.x)
        .collect()
}

#[test]
fn explicit_and_quasi_static_agree_on_a_slow_pull() {
    let qs = slow_pull(
        "    QuasiStatic:\n      Number of Load Steps: 4\n      Relative Tolerance: 1.0e-10\n",
    );
    let ex = slow_pull("    Verlet:\n      Safety Factor: 0.5\n");
    let mut worst = 0.0_f64;
    for i in 0..qs.len() {
        if qs[i].abs() > 1e-4 {
            worst = worst.max((ex[i] - qs[i]).abs() / qs[i].abs());
        }
    }
    eprintln!("explicit vs quasi-static final u_x: worst relative difference {worst:e}");
    assert!(
        worst < 0.01,
        "explicit and quasi-static differ by {worst:e}"
    );
}

fn pull_in_one_step(max_iterations: u32, extra: &str) -> String {
    format!(
        r#"Peridigm:
{}{}  Boundary Conditions:
    Min X Node Set: "1 5 9 13"
    Max X Node Set: "4 8 12 16"
    Fix:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "x"
      Value: "0.6*t"
  Solver:
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 1
      Maximum Solver Iterations: {max_iterations}
      Relative Tolerance: 1.0e-9
{extra}
{OUTPUT}"#,
        grid(4, 2, 2, 1.75),
        ELASTIC
    )
}

#[test]
fn a_load_step_that_does_not_converge_is_an_error_and_keeps_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(&pull_in_one_step(1, ""), dir.path());
    let err = sim.run(&mut |_| {}).unwrap_err();
    let msg = err.to_string();
    eprintln!("{msg}");
    assert_eq!(err.exit_code(), 1);
    assert!(msg.contains("step 1") && msg.contains("residual") && msg.contains("1 iterations"));
    let file = read_exodus(&dir.path().join("run.e")).unwrap();
    assert_eq!(file.times, vec![0.0]);
}

#[test]
fn adaptive_load_stepping_halves_the_failing_step() {
    // Two Newton iterations to 1e-9 need directions solved well past Peridigm's 1e-4.
    let extra = "      Belos Relative Tolerance: 1.0e-12\n      Adaptive Load-Stepping:\n        Maximum load step reductions in one step: 6\n        Maximum total load step reductions: 20";
    let dir = tempfile::tempdir().unwrap();
    let mut sim = prepare(&pull_in_one_step(2, extra), dir.path());
    let warnings = std::rc::Rc::new(std::cell::RefCell::new(Vec::<String>::new()));
    let w = std::rc::Rc::clone(&warnings);
    sim.set_warning_handler(move |m| w.borrow_mut().push(m.to_string()));
    sim.run(&mut |_| {}).unwrap();
    let file = read_exodus(&dir.path().join("run.e")).unwrap();
    assert!(file.times.len() > 2, "{:?}", file.times);
    assert_eq!(*file.times.last().unwrap(), 1.0);
    let ux = nodal(&file, file.times.len() - 1, "DisplacementX");
    assert!((ux[3] - 0.6).abs() < 1e-12);
    assert!(warnings.borrow().iter().any(|w| w.contains("halving")));
}

/// The 4×2×2 pull in two load steps, as one QuasiStatic solver or as two in sequence (the
/// second starting its predictor from the first's velocity, or not).
fn two_steps(solvers: &str) -> (Vec<f64>, Vec<f64>) {
    let text = format!(
        r#"Peridigm:
{}{}  Boundary Conditions:
    Min X Node Set: "1 5 9 13"
    Max X Node Set: "4 8 12 16"
    Fix:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "x"
      Value: "0.01*t"
{solvers}{OUTPUT}"#,
        grid(4, 2, 2, 1.75),
        ELASTIC
    );
    let (file, _dir) = run(&text);
    let last = file.times.len() - 1;
    (nodal(&file, last, "DisplacementX"), file.times.clone())
}

#[test]
fn a_solver_sequence_carries_the_state_and_the_predictor() {
    let (one, times) = two_steps(
        "  Solver:\n    Final Time: 2.0\n    QuasiStatic:\n      Number of Load Steps: 2\n      Relative Tolerance: 1.0e-10\n",
    );
    assert_eq!(times, vec![0.0, 1.0, 2.0]);
    for predictor in ["true", "false"] {
        let (seq, times) = two_steps(&format!(
            "  Solver1:\n    Final Time: 1.0\n    QuasiStatic:\n      Number of Load Steps: 1\n      Relative Tolerance: 1.0e-10\n  Solver2:\n    Initial Time: 1.0\n    Final Time: 2.0\n    Initialize Predictor From Previous Solver: {predictor}\n    QuasiStatic:\n      Number of Load Steps: 1\n      Relative Tolerance: 1.0e-10\n"
        ));
        // Each solver writes its initial frame, so the hand-over time appears twice (spec §6.1).
        assert_eq!(times, vec![0.0, 1.0, 1.0, 2.0]);
        // A QuasiStatic solver starts from rest: the hand-over frame has v = 0 (as
        // Peridigm, whose PredictorFromPreviousSolver golds show it).
        let (file, _dir) = pull(&format!(
            "  Solver1:\n    Final Time: 1.0\n    QuasiStatic:\n      Number of Load Steps: 1\n      Relative Tolerance: 1.0e-10\n  Solver2:\n    Initial Time: 1.0\n    Final Time: 2.0\n    Initialize Predictor From Previous Solver: {predictor}\n    QuasiStatic:\n      Number of Load Steps: 1\n      Relative Tolerance: 1.0e-10\n"
        ));
        assert!(nodal(&file, 1, "VelocityX").iter().any(|v| *v != 0.0));
        assert!(nodal(&file, 2, "VelocityX").iter().all(|v| *v == 0.0));
        assert!(nodal(&file, 3, "VelocityX").iter().any(|v| *v != 0.0));
        assert!((seq[3] - 0.02).abs() < 1e-15, "{}", seq[3]);
        for (a, b) in one.iter().zip(&seq) {
            assert!((a - b).abs() < 1e-12, "predictor {predictor}: {a} vs {b}");
        }
    }
}

/// The 4×2×2 pull of `two_steps` with any solver list: the file.
fn pull(solvers: &str) -> (ExodusFile, tempfile::TempDir) {
    let text = format!(
        r#"Peridigm:
{}{}  Boundary Conditions:
    Min X Node Set: "1 5 9 13"
    Max X Node Set: "4 8 12 16"
    Fix:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "x"
      Value: "0.01*t"
{solvers}{OUTPUT}      Nonlinear_Solver_Iterations: true
"#,
        grid(4, 2, 2, 1.75),
        ELASTIC
    );
    run(&text)
}

fn nox(nonlinear_solver: &str) -> String {
    format!(
        "  Solver:\n    Final Time: 2.0\n    NOXQuasiStatic:\n      Nonlinear Solver: \"{nonlinear_solver}\"\n      Number of Load Steps: 2\n      Absolute Tolerance: 1.0e-12\n      Direction:\n        Method: \"Newton\"\n"
    )
}

#[test]
fn nox_trust_region_and_line_search_agree_with_quasi_static_and_carry_no_rigid_motion() {
    // Only x is prescribed, on two faces: y- and z-translation and the rotation about x are
    // free, so every tangent is singular. The solvers solve in the complement of those
    // modes, as Peridigm's Krylov solves from zero do, and agree.
    let (qs, _d1) = pull(
        "  Solver:\n    Final Time: 2.0\n    QuasiStatic:\n      Number of Load Steps: 2\n      Absolute Tolerance: 1.0e-12\n",
    );
    let (tr, _d2) = pull(&nox("Inexact Trust Region Based"));
    let (ls, _d3) = pull(&nox("Line Search Based"));
    let last = qs.times.len() - 1;
    assert_eq!(tr.times, qs.times);
    let mut worst = 0.0_f64;
    for name in ["DisplacementX", "DisplacementY", "DisplacementZ"] {
        let a = nodal(&qs, last, name);
        for other in [&tr, &ls] {
            for (x, y) in a.iter().zip(&nodal(other, last, name)) {
                worst = worst.max((x - y).abs());
            }
        }
        // No rigid motion: the free components sum to zero.
        if name != "DisplacementX" {
            for f in [&qs, &tr, &ls] {
                let s: f64 = nodal(f, last, name).iter().sum();
                assert!(s.abs() < 1e-14, "{name} sums to {s:e}");
            }
        }
    }
    eprintln!("QuasiStatic vs NOX (trust region, line search): worst {worst:e}");
    assert!(worst < 1e-12, "solvers differ by {worst:e}");
    let iterations = |f: &ExodusFile| {
        let k = f
            .global_var_names
            .iter()
            .position(|n| n == "Nonlinear_Solver_Iterations");
        k.map(|k| f.global_vars(last)[k])
    };
    // A linear elastic pull: the trust region takes whole Newton steps from the maximum
    // radius, as line search does.
    assert!(iterations(&tr).is_some_and(|n| n >= 1.0));
    assert_eq!(iterations(&tr), iterations(&ls));
}

#[test]
fn the_trust_region_solver_needs_the_assembled_jacobian() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "Peridigm:\n{}{}  Boundary Conditions:\n    Fix Node Set: \"1 2\"\n    Fix:\n      Type: \"Prescribed Displacement\"\n      Node Set: \"Fix Node Set\"\n      Coordinate: \"x\"\n      Value: \"0.0\"\n  Solver:\n    Final Time: 1.0\n    NOXQuasiStatic:\n      Nonlinear Solver: \"Inexact Trust Region Based\"\n      Number of Load Steps: 1\n      Direction:\n        Method: \"Newton\"\n        Newton:\n          Linear Solver:\n            Jacobian Operator: \"Matrix-Free\"\n{OUTPUT}",
        grid(4, 2, 2, 1.75),
        ELASTIC
    );
    let deck = peridigm::deck::parse_yaml(&text, std::path::Path::new("implicit.yaml")).unwrap();
    let err = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path())
        .err()
        .expect("refused");
    let msg = err.to_string();
    assert!(
        msg.contains("Inexact Trust Region Based") && msg.contains("transpose"),
        "{msg}"
    );
    assert_eq!(err.exit_code(), 3_u8, "{msg}");
}

/// `Prescribed Temperature` is applied at every step of every implicit solver: T = g(X, t) in
/// every frame, and the thermal strain it causes moves the free block.
#[test]
fn implicit_solvers_apply_the_prescribed_temperature_at_every_step() {
    let material = r#"  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
      Thermal Expansion Coefficient: 1.0e-4
"#;
    let solvers = [
        // No prescribed displacement, so no reaction to scale a relative tolerance by.
        "    QuasiStatic:\n      Number of Load Steps: 4\n      Absolute Tolerance: 1.0e-10\n",
        "    Implicit:\n      Fixed dt: 0.25\n      Beta: 0.25\n      Gamma: 0.5\n      Absolute Tolerance: 1.0e-12\n",
    ];
    for solver in solvers {
        let text = format!(
            "Peridigm:\n{}{material}  Boundary Conditions:\n    Heat:\n      Type: \"Prescribed Temperature\"\n      Node Set: \"Full Domain\"\n      Value: \"100.0*t\"\n  Solver:\n    Final Time: 1.0\n{solver}  Output:\n    Output Filename: \"run\"\n    Output Frequency: 1\n    Output Variables:\n      Displacement: true\n      Temperature: true\n",
            grid(4, 2, 2, 1.75)
        );
        let (file, _dir) = run(&text);
        assert_eq!(file.times.len(), 5, "{solver}");
        for (k, t) in file.times.iter().enumerate() {
            for temperature in nodal(&file, k, "Temperature") {
                assert!(
                    (temperature - 100.0 * t).abs() < 1e-12,
                    "{solver}: {t} {temperature}"
                );
            }
        }
        let ux = nodal(&file, 4, "DisplacementX");
        let spread = ux.iter().cloned().fold(f64::MIN, f64::max)
            - ux.iter().cloned().fold(f64::MAX, f64::min);
        assert!(
            spread > 1e-5,
            "{solver}: the heated block did not expand ({spread:e})"
        );
    }
}

/// A `Body Force` whose value depends on x, y, z and t is evaluated at the reference
/// coordinates X (Peridigm's `BoundaryCondition::evaluateParser` reads `getX()`), and every
/// implicit solver applies it at its initial time before its first frame (`executeQuasiStatic`,
/// `executeNOXQuasiStatic`, `executeImplicit`: "Apply BC at time zero"), so frame 0 shows
/// b(X, t₀) with t₀ = 1, not zero. QuasiStatic and NOXQuasiStatic evaluate load step k at its
/// end time t_k; Implicit at the step's start t_{k−1} (its `timeCurrent` is advanced after
/// the step). The initial displacement (a shift of 0.25 in x) makes the current coordinates
/// differ from X, so a value read at y = X + u would be off by 0.25·c·(y + z)·(1 + t).
#[test]
fn position_dependent_body_force_is_evaluated_at_the_reference_coordinates() {
    // b_x = c (x − 2)(y + z)(1 + t): self-equilibrated on the 4×2×2 grid (x̄ = 2), so no
    // support is needed and the tangents' rigid modes stay free.
    let c = 1.0e-3;
    let bc = "  Boundary Conditions:\n    Shift:\n      Type: \"Initial Displacement\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: \"0.25\"\n    Spin:\n      Type: \"Body Force\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: \"1.0e-3*(x - 2.0)*(y + z)*(1.0 + t)\"\n";
    let solvers = [
        (
            "    QuasiStatic:\n      Number of Load Steps: 2\n      Absolute Tolerance: 1.0e-12\n",
            [1.0, 2.0, 3.0],
        ),
        (
            "    NOXQuasiStatic:\n      Nonlinear Solver: \"Line Search Based\"\n      Number of Load Steps: 2\n      Absolute Tolerance: 1.0e-12\n      Direction:\n        Method: \"Newton\"\n",
            [1.0, 2.0, 3.0],
        ),
        (
            "    Implicit:\n      Fixed dt: 1.0\n      Absolute Tolerance: 1.0e-12\n",
            [1.0, 1.0, 2.0],
        ),
    ];
    for (solver, load_times) in solvers {
        let text = format!(
            "Peridigm:\n{}{ELASTIC}{bc}  Solver:\n    Initial Time: 1.0\n    Final Time: 3.0\n{solver}  Output:\n    Output Filename: \"run\"\n    Output Frequency: 1\n    Output Variables:\n      Displacement: true\n      External_Force_Density: true\n",
            grid(4, 2, 2, 1.75)
        );
        let (file, _dir) = run(&text);
        assert_eq!(file.times, vec![1.0, 2.0, 3.0], "{solver}");
        for (k, t) in load_times.iter().enumerate() {
            let bx = nodal(&file, k, "External_Force_DensityX");
            let ux = nodal(&file, k, "DisplacementX");
            for (i, x) in file.coords.iter().enumerate() {
                let expected = c * (x[0] - 2.0) * (x[1] + x[2]) * (1.0 + t);
                assert!(
                    (bx[i] - expected).abs() <= 1e-15,
                    "{solver}frame {k}, point {i}: {} against {expected}",
                    bx[i]
                );
                assert!(ux[i] > 0.2, "{solver}frame {k}: the shift is kept");
            }
            for name in ["External_Force_DensityY", "External_Force_DensityZ"] {
                assert!(nodal(&file, k, name).iter().all(|&v| v == 0.0));
            }
        }
    }
}

/// In a solver sequence each solver applies the conditions at its own initial time before its
/// first frame: a second QuasiStatic that starts at t = 2 after a first that ended at t = 1
/// shows b(X, 2) and T = g(X, 2) in its initial frame, not the values of t = 1 left by the
/// first (Peridigm's `executeQuasiStatic` applies them at `timeSteps[0]` of every solver).
#[test]
fn a_later_solver_applies_body_force_and_temperature_at_its_own_initial_time() {
    let bc = "  Boundary Conditions:\n    Spin:\n      Type: \"Body Force\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: \"1.0e-3*(x - 2.0)*(1.0 + t)\"\n    Heat:\n      Type: \"Prescribed Temperature\"\n      Node Set: \"Full Domain\"\n      Value: \"100.0*t + x\"\n";
    let qs = |name: &str, t0: f64, t1: f64| {
        format!(
            "  {name}:\n    Initial Time: {t0:?}\n    Final Time: {t1:?}\n    QuasiStatic:\n      Number of Load Steps: 1\n      Absolute Tolerance: 1.0e-12\n"
        )
    };
    let text = format!(
        "Peridigm:\n{}{ELASTIC}{bc}{}{}  Output:\n    Output Filename: \"run\"\n    Output Frequency: 1\n    Output Variables:\n      Temperature: true\n      External_Force_Density: true\n",
        grid(4, 2, 2, 1.75),
        qs("Solver1", 0.0, 1.0),
        qs("Solver2", 2.0, 3.0)
    );
    let (file, _dir) = run(&text);
    assert_eq!(file.times, vec![0.0, 1.0, 2.0, 3.0]);
    for (k, &t) in file.times.iter().enumerate() {
        let bx = nodal(&file, k, "External_Force_DensityX");
        let temperature = nodal(&file, k, "Temperature");
        for (i, x) in file.coords.iter().enumerate() {
            let b = 1.0e-3 * (x[0] - 2.0) * (1.0 + t);
            assert!((bx[i] - b).abs() <= 1e-15, "t = {t}, point {i}: {}", bx[i]);
            let g = 100.0 * t + x[0];
            assert!(
                (temperature[i] - g).abs() <= 1e-12,
                "t = {t}, point {i}: T = {}",
                temperature[i]
            );
        }
    }
}

/// The per-owner tangent of the rate-form correspondence models (`tangent_correspondence`)
/// against point-by-point finite differences of whole-model evaluations (Peridigm's
/// `Material::computeJacobian`), at a deformed state reached over Δt = 1 with v = u/Δt, for an
/// elastic and a plastic law (yield below the state's stress, so the return map is active).
fn check_correspondence_tangent(material: &str) {
    let (mut world, _dir) = deformed_world(material);
    *world.resource_mut::<components::time::SimTime>() = components::time::SimTime {
        t: 1.0,
        t_prev: 0.0,
        dt: 1.0,
        step: 1,
    };
    {
        let mut kin = world.resource_mut::<Kinematics>();
        kin.velocity = kin.displacement.clone();
    }
    world.run_schedule(ModelEvaluation);
    assert!(systems::solver::tangent_correspondence::available(&world));
    let pattern = std::sync::Arc::new(tangent::pattern_of(&world));
    let owners = systems::solver::tangent_correspondence::assemble(&world, &pattern, 1.0);
    let n = world.resource::<PointData>().len();
    let one_by_one: Vec<u32> = (0..n as u32).collect();
    let pointwise =
        tangent::assemble_finite_difference(&mut world, &pattern, &one_by_one, n, 1.0e-6, 1.0);
    let scale = max_abs(&pointwise);
    assert!(scale > 0.0);
    let d = max_diff(&owners, &pointwise) / scale;
    eprintln!("per-owner vs point-by-point FD {d:e} (relative to max |K| = {scale:e})");
    // Both central differences (ε = 1e-6 in y, 1e-6 in F): truncation and rounding ~1e-9.
    assert!(d < 1e-6, "per-owner vs FD: {d:e}");
}

#[test]
fn elastic_correspondence_tangent_owner_by_owner_matches_finite_differences() {
    check_correspondence_tangent(
        r#"  Materials:
    M:
      Material Model: "Elastic Correspondence"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
      Hourglass Coefficient: 0.05
"#,
    );
}

#[test]
fn plastic_correspondence_tangent_owner_by_owner_matches_finite_differences() {
    check_correspondence_tangent(
        r#"  Materials:
    M:
      Material Model: "Elastic Plastic Correspondence"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
      Hourglass Coefficient: 0.05
      Yield Stress: 0.004
"#,
    );
}
