//! `Adaptive Load-Stepping` of the QuasiStatic solver (Peridigm `executeQuasiStatic`, spec
//! §6.6): which step is redone, the frame times that halving and `Reduce all remaining load
//! steps` give, the output frequency `Adaptive output frequency` doubles, and `Switch to
//! Verlet` (where the explicit run takes over, with which Δt and output frequency), on a
//! small pulled grid whose steps fail with 2 Newton iterations; and the AdaptiveQuasiStaticSolver
//! gold of Peridigm's regression suite.
mod common;

use peridigm::exodus::{ExodusFile, read_exodus};

/// A 4×2×2 grid pulled to u_x = 0.6 t⁶ in `steps` load steps of t ∈ [0, 1], at most 2 Newton
/// iterations per step, each Newton direction solved to 10⁻¹² (`Belos Relative Tolerance`; at
/// Peridigm's 10⁻⁴ other steps fail): the early steps converge, the later ones need halving. `adaptive` is
/// the body of the `Adaptive Load-Stepping` list.
fn deck(steps: u32, adaptive: &str) -> String {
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
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 4
      Number Points Y: 2
      Number Points Z: 2
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.75
  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
  Boundary Conditions:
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
      Value: "0.6*t^6"
  Solver:
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: {steps}
      Maximum Solver Iterations: 2
      Relative Tolerance: 1.0e-9
      Belos Relative Tolerance: 1.0e-12
      Adaptive Load-Stepping:
{adaptive}
  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Velocity: true
"#
    )
}

struct Run {
    file: ExodusFile,
    warnings: Vec<String>,
    critical_dt: f64,
    result: Result<(), peridigm::Error>,
}

fn run(text: &str) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let deck = peridigm::deck::parse_yaml(text, std::path::Path::new("adaptive.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    let warnings = std::rc::Rc::new(std::cell::RefCell::new(Vec::<String>::new()));
    let w = std::rc::Rc::clone(&warnings);
    sim.set_warning_handler(move |m| w.borrow_mut().push(m.to_string()));
    let critical_dt = sim.plan().critical_dt.0;
    let result = sim.run(&mut |_| {}).map(|_| ());
    let file = read_exodus(&dir.path().join("run.e")).unwrap();
    let warnings = warnings.borrow().clone();
    Run {
        file,
        warnings,
        critical_dt,
        result,
    }
}

fn nodal(file: &ExodusFile, step: usize, name: &str) -> Vec<f64> {
    let k = file.nodal_var_names.iter().position(|n| n == name).unwrap();
    file.nodal_var(step, k)
}

fn halvings(r: &Run) -> usize {
    r.warnings.iter().filter(|w| w.contains("halving")).count()
}

const LIMITS: &str = "        Maximum load step reductions in one step: 6\n        Maximum total load step reductions: 20\n";

#[test]
fn a_failed_step_is_redone_to_its_midpoint_and_the_failed_target_comes_next() {
    let r = run(&deck(4, LIMITS));
    // 0 → 0.25 converges; 0.25 → 0.5 fails and is redone to 0.375, 0.3125, 0.28125; each
    // accepted midpoint is followed by the target that failed before it, the step growing
    // back to the original 0.5 (Peridigm inserts t_{k−1} + Δt/2 before t_k).
    assert_eq!(
        r.file.times[..6],
        [0.0, 0.25, 0.28125, 0.3125, 0.375, 0.5],
        "{:?}",
        r.file.times
    );
    // The run ends where the 21st reduction exceeds "Maximum total load step reductions"
    // (20), with the error Peridigm's "Aborting analysis" becomes here and the frames kept.
    let err = r.result.as_ref().unwrap_err();
    assert_eq!(err.exit_code(), 1, "{err}");
    assert_eq!(halvings(&r), 20);
    // Every frame is at a prescribed u_x = 0.6 t⁶ of its own time: no failed trial leaked.
    for (k, &t) in r.file.times.iter().enumerate() {
        let ux = nodal(&r.file, k, "DisplacementX");
        assert!((ux[3] - 0.6 * t.powi(6)).abs() < 1e-15, "t = {t}");
    }
}

#[test]
fn the_per_step_limit_stops_the_run() {
    // One halving allowed per step: 0.25 → 0.5 fails, 0.25 → 0.375 fails too: stop.
    let r = run(&deck(
        4,
        "        Maximum load step reductions in one step: 1\n        Maximum total load step reductions: 20\n",
    ));
    assert_eq!(r.result.as_ref().unwrap_err().exit_code(), 1);
    assert_eq!(r.file.times, vec![0.0, 0.25]);
    assert_eq!(halvings(&r), 1);
}

#[test]
fn a_total_below_the_per_step_limit_is_refused_as_peridigm_does() {
    let text = deck(
        4,
        "        Maximum load step reductions in one step: 3\n        Maximum total load step reductions: 2\n",
    );
    let deck = peridigm::deck::parse_yaml(&text, std::path::Path::new("adaptive.yaml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let err = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path())
        .err()
        .unwrap();
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("cannot be smaller"), "{err}");
}

/// The run with `Reduce all remaining load steps`, and `Adaptive output frequency` if `double`.
fn reduced(double: bool) -> Run {
    let r = run(&deck(
        4,
        &format!(
            "{LIMITS}        Reduce all remaining load steps: true\n        Adaptive output frequency: {double}\n"
        ),
    ));
    assert!(r.result.is_ok());
    r
}

#[test]
fn reduce_all_remaining_load_steps_keeps_the_smallest_step_to_the_end() {
    let r = reduced(false);
    let times = &r.file.times;
    // After each reduction every later step has the length of the first step accepted after
    // it: 1/32 from 0.25 (five halvings of 0.25 → 0.5... back to 1/32), 1/64 after the one
    // at t = 0.75, 1/128 after the one at 0.90625, ending on 1.0 exactly.
    let step = |k: usize| times[k + 1] - times[k];
    assert_eq!(times[1], 0.25);
    let mut lengths: Vec<f64> = (1..times.len() - 1).map(step).collect();
    lengths.dedup();
    assert_eq!(
        lengths,
        vec![1.0 / 32.0, 1.0 / 64.0, 1.0 / 128.0],
        "{times:?}"
    );
    assert_eq!(*times.last().unwrap(), 1.0);
    assert_eq!(halvings(&r), 5);
}

/// The load step (1-based) in which each halving happened, from the warnings.
fn halving_steps(r: &Run) -> Vec<u64> {
    r.warnings
        .iter()
        .filter(|w| w.contains("halving"))
        .map(|w| {
            let rest = w.strip_prefix("load step ").unwrap();
            rest.split_whitespace().next().unwrap().parse().unwrap()
        })
        .collect()
}

#[test]
fn adaptive_output_frequency_doubles_the_frequency_per_halving() {
    let all = reduced(false);
    let r = reduced(true);
    let halved = halving_steps(&all);
    assert_eq!(halving_steps(&r), halved);
    // Peridigm's write counter: the initial frame is call 1, step k call k + 1, written when
    // (call − 1) % frequency = 0, the frequency (1 in the deck) doubled by every halving
    // before step k was accepted, that is by every halving in steps 1 … k.
    let expected: Vec<f64> = all
        .file
        .times
        .iter()
        .enumerate()
        .filter(|&(k, _)| {
            let doublings = halved.iter().filter(|&&s| s <= k as u64).count();
            (k as u64).is_multiple_of(1u64 << doublings)
        })
        .map(|(_, &t)| t)
        .collect();
    assert!(expected.len() < all.file.times.len() / 2, "{expected:?}");
    assert_eq!(r.file.times, expected);
}

#[test]
fn switch_to_verlet_continues_from_the_last_converged_step_with_its_velocity() {
    let r = run(&deck(
        4,
        "        Maximum load step reductions in one step: 1\n        Maximum total load step reductions: 1\n        Switch to Verlet:\n          Fixed dt: 0.01\n          Output Frequency: 10\n",
    ));
    assert!(
        r.result.is_ok(),
        "{:?}",
        r.result.as_ref().err().map(|e| e.to_string())
    );
    // 0 → 0.25 converges (frame 2); 0.25 → 0.5 and 0.25 → 0.375 fail: the explicit run
    // takes over at 0.25 and goes to 1.0 in ⌊0.75/0.01⌋ = 75 steps at 0.25 + k·0.01. Its
    // start is write call 3 and step k call k + 3, every output now at frequency 10: frames
    // at k = 8, 18, …, 68.
    let mut expected = vec![0.0, 0.25];
    expected.extend((0..7).map(|j| 0.25 + (8 + 10 * j) as f64 * 0.01));
    assert_eq!(r.file.times.len(), expected.len(), "{:?}", r.file.times);
    for (a, b) in r.file.times.iter().zip(&expected) {
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("switching to explicit"))
    );
    // The explicit run prescribes u_x = 0.6 t⁶ at its own times.
    for k in 2..r.file.times.len() {
        let t = r.file.times[k];
        let ux = nodal(&r.file, k, "DisplacementX");
        assert!((ux[3] - 0.6 * t.powi(6)).abs() < 1e-14, "t = {t}");
    }
}

#[test]
fn switch_to_verlet_starts_from_the_converged_state_and_velocity() {
    // The switch's `Output Frequency` 1 writes the explicit run's start (call 3): it must
    // be the last converged step's state, velocity Δu/Δt of that step included, not the
    // failed trial's (Peridigm sets y = X + u and v = predictor before `executeExplicit`).
    let r = run(&deck(
        4,
        "        Maximum load step reductions in one step: 1\n        Maximum total load step reductions: 1\n        Switch to Verlet:\n          Safety Factor: 0.5\n          Output Frequency: 1\n",
    ));
    assert!(
        r.result.is_ok(),
        "{:?}",
        r.result.as_ref().err().map(|e| e.to_string())
    );
    assert_eq!(r.file.times[..3], [0.0, 0.25, 0.25]);
    for name in ["DisplacementX", "DisplacementY", "VelocityX", "VelocityY"] {
        assert_eq!(nodal(&r.file, 1, name), nodal(&r.file, 2, name), "{name}");
    }
    assert!(nodal(&r.file, 2, "VelocityX")[3] > 0.0);
    // Δt = Safety Factor × the critical time step, ⌊0.75/Δt⌋ steps.
    let dt = 0.5 * r.critical_dt;
    let steps = (0.75 / dt).floor() as usize;
    assert_eq!(r.file.times.len(), 3 + steps);
    for k in 1..=steps {
        let t = r.file.times[2 + k];
        assert!((t - (0.25 + k as f64 * dt)).abs() < 1e-15, "{t}");
    }
}

/// Peridigm's test runs `../AdaptiveQuasiStaticSolver.xml` (np1/AdaptiveQuasiStaticSolver.py),
/// the deck one folder above the `np1/` one the shared case holds; that deck differs from it in
/// five values, made here: Final Time 5e-3, one reduction per step, `Reduce all remaining load
/// steps` and `Adaptive output frequency` on. Its run halves 0 → 5e-3 once, fails again and
/// switches to Verlet (Safety Factor 0.6, Output Frequency 10) from t = 0 to 5e-3: the gold.
#[test]
fn adaptive_quasi_static_solver_gold() {
    let Some(case) = common::case("AdaptiveQuasiStaticSolver") else {
        return;
    };
    let np1 = std::fs::read_to_string(case.join("AdaptiveQuasiStaticSolver.xml")).unwrap();
    let edits = [
        (
            r#"<Parameter name="Final Time" type="double" value="1.0e-3"/>"#,
            r#"<Parameter name="Final Time" type="double" value="5.0e-3"/>"#,
        ),
        (
            r#"<Parameter name="Maximum load step reductions in one step" type="int" value="2"/>"#,
            r#"<Parameter name="Maximum load step reductions in one step" type="int" value="1"/>"#,
        ),
        (
            r#"<Parameter name="Maximum total load step reductions" type="int" value="5"/>"#,
            r#"<Parameter name="Maximum total load step reductions" type="int" value="5"/>
      <Parameter name="Reduce all remaining load steps" type="bool" value="true"/>
      <Parameter name="Adaptive output frequency" type="bool" value="true"/>"#,
        ),
    ];
    // The shared (np1) deck itself: 0 → 1e-3 is halved twice, fails a third time and switches
    // to Verlet to 1e-3: its 3 frames are the gold's first 3 (the same explicit run, cut at
    // 1e-3; exodiff only warns about the step count, our compare calls it a problem).
    let dir = tempfile::tempdir().unwrap();
    let deck =
        peridigm::deck::parse_xml(&np1, std::path::Path::new("AdaptiveQuasiStaticSolver.xml"))
            .unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, &case, dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let report = peridigm::compare::compare_files(
        &dir.path().join("AdaptiveQuasiStaticSolver.e"),
        &case.join("AdaptiveQuasiStaticSolver_gold.e"),
        &case.join("AdaptiveQuasiStaticSolver.comp"),
        &Default::default(),
    )
    .unwrap();
    assert!(report.rows.iter().all(|r| r.passed), "{report}");
    assert_eq!(
        report.problems,
        vec!["time steps: the result has 3, the gold 12 (the first 3 are compared)".to_string()]
    );

    let mut text = np1.clone();
    for (from, to) in edits {
        assert_eq!(
            text.matches(from).count(),
            1,
            "the shared deck changed: {from}"
        );
        text = text.replace(from, to);
    }
    let dir = tempfile::tempdir().unwrap();
    let deck =
        peridigm::deck::parse_xml(&text, std::path::Path::new("AdaptiveQuasiStaticSolver.xml"))
            .unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, &case, dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let report = peridigm::compare::compare_files(
        &dir.path().join("AdaptiveQuasiStaticSolver.e"),
        &case.join("AdaptiveQuasiStaticSolver_gold.e"),
        &case.join("AdaptiveQuasiStaticSolver.comp"),
        &Default::default(),
    )
    .unwrap();
    assert!(report.passed, "{report}");
}
