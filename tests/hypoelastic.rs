//! The hypoelastic correspondence models end to end in the static solvers (Peridigm
//! `Peridigm_HypoelasticCorrespondenceMaterial.cpp`): a 7×3×3 bar in uniaxial strain under
//! `QuasiStatic`, `NOXQuasiStatic` and `Implicit`, its ends driven to u_x = ε x and its
//! interior solved for. Their explicit gold is the shared case
//! ElasticHypoelasticCorrespondenceFullyPrescribedTension (`tests/acceptance.rs`).
use std::path::Path;

use peridigm::exodus::{ExodusFile, read_exodus};

const K: f64 = 130.0e9;
const G: f64 = 78.0e9;
const STRAIN: f64 = 1.0e-4;

fn deck(model: &str, solver: &str) -> String {
    let extra = match model {
        "Elastic Hypoelastic Correspondence" => "",
        "Elastic Plastic Hypoelastic Correspondence" => "      Yield Stress: 1.0e12\n",
        _ => {
            "      Yield Stress: 1.0e12\n      Hardening Characteristic Strain: 2.0e-3\n      Hardening Exponent: 0.3\n"
        }
    };
    format!(
        r#"Peridigm:
  Enable Bond-Associated Hypoelastic Model: true
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 7.0
      Y Length: 3.0
      Z Length: 3.0
      Number Points X: 7
      Number Points Y: 3
      Number Points Z: 3
  Materials:
    Steel:
      Material Model: "{model}"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Actual Horizon: 1.75
{extra}  Blocks:
    All:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Min X Node Set: "1 8 15 22 29 36 43 50 57"
    Max X Node Set: "7 14 21 28 35 42 49 56 63"
    Left X:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "{STRAIN}*x*t"
    Right X:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "x"
      Value: "{STRAIN}*x*t"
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
{solver}
  Output:
    Output File Type: "ExodusII"
    Output Filename: "bar"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Unrotated_Cauchy_Stress: true
      Jacobian_Determinant: true
      Velocity_Gradient: true
"#
    )
}

const QUASI_STATIC: &str = r#"    QuasiStatic:
      Number of Load Steps: 2
      Absolute Tolerance: 1.0e-2
      Maximum Solver Iterations: 50"#;

const NOX: &str = r#"    NOXQuasiStatic:
      Number of Load Steps: 2
      Absolute Tolerance: 1.0e-2
      Max Solver Iterations: 50
      Direction:
        Method: "Newton"
        Newton:
          Linear Solver:
            Jacobian Operator: "Matrix-Free"
            Preconditioner: "None"
      Line Search:
        Method: "Polynomial""#;

const IMPLICIT: &str = r#"    Implicit:
      Fixed dt: 0.5
      Beta: 0.25
      Gamma: 0.5
      Absolute Tolerance: 1.0e-2
      Maximum Solver Iterations: 50"#;

/// Runs a deck's text; returns its Exodus file.
fn run_text(text: &str) -> ExodusFile {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(text, Path::new("deck.yaml")).unwrap();
    let mut s = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path()).unwrap();
    s.run(&mut |_| {}).unwrap();
    read_exodus(&dir.path().join("bar.e")).unwrap()
}

/// The last frame's element variable `name` (None on the points of blocks not holding it).
fn last_element_var(f: &ExodusFile, name: &str) -> Vec<Option<f64>> {
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name} is written"));
    f.element_var(f.times.len() - 1, k)
}

/// Runs the deck; returns the x displacements and the centre's σ̂_xx at the last frame.
fn run(model: &str, solver: &str) -> (Vec<f64>, f64) {
    let f = run_text(&deck(model, solver));
    let last = f.times.len() - 1;
    let k = f
        .nodal_var_names
        .iter()
        .position(|n| n == "DisplacementX")
        .unwrap();
    let ux = f.nodal_var(last, k);
    // Point 31 (id 32) is the centre of the 7×3×3 bar.
    let sxx = last_element_var(&f, "Unrotated_Cauchy_StressXX")[31].unwrap();
    (ux, sxx)
}

/// The quasi-static answer of the elastic model, to compare the other runs with.
fn reference() -> (Vec<f64>, f64) {
    run("Elastic Hypoelastic Correspondence", QUASI_STATIC)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

#[test]
fn quasi_static_bar_converges_to_the_uniaxial_strain_state() {
    // The interior is free in x: the solve finds u_x close to ε x (the free y and z faces
    // make the discrete equilibrium non-homogeneous in this formulation: measured 6.6e-2 of
    // the end displacement at worst), and σ̂_xx at the centre near (K + 4G/3) ε (measured
    // 1.103 of it).
    let (ux, sxx) = reference();
    let mut worst = 0.0_f64;
    for (i, u) in ux.iter().enumerate() {
        let x = (i % 7) as f64 + 0.5;
        worst = worst.max((u - STRAIN * x).abs());
    }
    let end = STRAIN * 6.5;
    eprintln!("u_x off by {:e} of the end displacement", worst / end);
    assert!(worst < 0.1 * end, "u_x off by {worst:e}");
    assert!(worst > 0.0);
    let expected = (K + 4.0 * G / 3.0) * STRAIN;
    eprintln!("centre σ̂_xx / (K + 4G/3)ε = {}", sxx / expected);
    assert!(
        (sxx / expected - 1.0).abs() < 0.15,
        "σ̂_xx = {sxx}, expected {expected}"
    );
}

fn check(model: &str, solver: &str, tolerance: f64) {
    let (ux_ref, s_ref) = reference();
    let (ux, sxx) = run(model, solver);
    let end = STRAIN * 6.5;
    let du = max_diff(&ux, &ux_ref) / end;
    let ds = (sxx / s_ref - 1.0).abs();
    eprintln!("{model}: u_x within {du:e} of the quasi-static answer, σ̂_xx within {ds:e}");
    assert!(du < tolerance, "{model} {solver}: u_x off by {du:e}");
    assert!(ds < tolerance, "{model} {solver}: σ̂_xx off by {ds:e}");
}

#[test]
fn quasi_static_bar_plastic_models_below_yield_are_elastic() {
    // Far below yield the plastic models are the elastic one (same iterates, 1e-12).
    check(
        "Elastic Plastic Hypoelastic Correspondence",
        QUASI_STATIC,
        1e-12,
    );
    check(
        "Isotropic Hardening Hypoelastic Correspondence",
        QUASI_STATIC,
        1e-12,
    );
}

#[test]
fn nox_quasi_static_bar_matches_quasi_static() {
    // Both solve the same equilibrium to their absolute tolerance 1e-2 N.
    check("Elastic Hypoelastic Correspondence", NOX, 1e-6);
}

#[test]
fn implicit_bar_matches_quasi_static() {
    // Newmark with Δt = 0.5 s, far above the bar's periods (~1e-4 s): the inertia terms are
    // ~1e-7 of the stiffness, but the rate form integrates σ̂ along Newmark's velocities, not
    // Δu/Δt: measured 3.7e-6 (u_x) and 2.0e-5 (σ̂_xx) from the quasi-static answer. It
    // converges only with the velocity probes scaled by γ/(βΔt) (`solver::implicit`).
    check("Elastic Hypoelastic Correspondence", IMPLICIT, 1e-4);
}

fn prepare_error(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(text, Path::new("deck.yaml")).unwrap();
    match peridigm::run::Simulation::prepare(&d, dir.path(), dir.path()) {
        Ok(_) => panic!("the deck was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn keys_peridigm_rejects_and_restart_are_errors() {
    let base = deck("Elastic Hypoelastic Correspondence", QUASI_STATIC);
    // Peridigm's constructor aborts on the key whatever its value.
    let with_alpha = base.replace(
        "      Actual Horizon: 1.75\n",
        "      Actual Horizon: 1.75\n      Thermal Expansion Coefficient: 1.0e-5\n",
    );
    let message = prepare_error(&with_alpha);
    assert!(
        message.contains("Thermal Expansion Coefficient"),
        "{message}"
    );
    // `Actual Horizon` is required.
    let message = prepare_error(&base.replace("      Actual Horizon: 1.75\n", ""));
    assert!(message.contains("Actual Horizon"), "{message}");
    // The bond state is not in restart files: refused rather than resumed unloaded.
    let explicit = base.replace(QUASI_STATIC, "    Verlet:\n      Fixed dt: 1.0e-8");
    let with_restart = explicit.replace("Peridigm:\n", "Peridigm:\n  Restart: true\n");
    let message = prepare_error(&with_restart);
    assert!(message.contains("hypoelastic"), "{message}");
}

/// The last frame of a QuasiStatic run of `model` with the triaxiality, von Mises and
/// unrotated stress outputs.
fn triaxiality_run(model: &str) -> impl Fn(&str) -> Vec<Option<f64>> {
    // A yield stress the uniaxial strain state of the bar exceeds (σ_vm ≈ 2Gε = 1.56e7).
    let text = deck(model, QUASI_STATIC)
        .replace("Yield Stress: 1.0e12", "Yield Stress: 1.0e7")
        .replace(
            "      Velocity_Gradient: true\n",
            "      Velocity_Gradient: true\n      Von_Mises_Stress: true\n      \
             Stress_Triaxiality: true\n",
        );
    let f = run_text(&text);
    move |name: &str| last_element_var(&f, name)
}

#[test]
fn plastic_models_output_the_stress_triaxiality_of_their_points() {
    // Peridigm's plastic hypoelastic models write η = tr σ̂ / (3 σ_vm) of every point after
    // the return (`updateElasticPerfectlyPlasticCauchyStress` and its hardening twin): the
    // output equals that of the written stress (1e-12); in the yielded uniaxial strain state
    // η is well above uniaxial tension's 1/3 (measured 1.49 at the centre). The elastic
    // model's block does not hold the field (Peridigm registers it only in the plastic ones).
    for model in [
        "Elastic Plastic Hypoelastic Correspondence",
        "Isotropic Hardening Hypoelastic Correspondence",
    ] {
        let var = triaxiality_run(model);
        let eta = var("Stress_Triaxiality");
        let vm = var("Von_Mises_Stress");
        let diag: Vec<_> = ["XX", "YY", "ZZ"]
            .iter()
            .map(|c| var(&format!("Unrotated_Cauchy_Stress{c}")))
            .collect();
        for i in 0..eta.len() {
            let tr: f64 = diag.iter().map(|d| d[i].unwrap()).sum();
            let expected = tr / (3.0 * vm[i].unwrap().max(1e-20));
            let got = eta[i].unwrap();
            assert!(
                (got - expected).abs() <= 1e-12 * expected.abs(),
                "{model} point {i}: η {got} against {expected}"
            );
        }
        eprintln!("{model}: centre η = {}", eta[31].unwrap());
        assert!(eta[31].unwrap() > 0.5, "{model}: centre η {:?}", eta[31]);
    }
    let var = triaxiality_run("Elastic Hypoelastic Correspondence");
    assert!(var("Stress_Triaxiality").iter().all(Option::is_none));
}

#[test]
fn isotropic_hardening_reads_the_power_law_keys_peridigm_requires() {
    // Peridigm's constructor `get`s `Yield Stress`, `Hardening Characteristic Strain` and
    // `Hardening Exponent` (a missing one aborts it); `Hardening Modulus` is not among them.
    let base = deck(
        "Isotropic Hardening Hypoelastic Correspondence",
        QUASI_STATIC,
    );
    for key in ["Hardening Characteristic Strain", "Hardening Exponent"] {
        let line = base
            .lines()
            .find(|l| l.trim_start().starts_with(key))
            .expect("the deck has the key");
        let message = prepare_error(&base.replace(&format!("{line}\n"), ""));
        assert!(message.contains(key), "{key}: {message}");
    }
    let message = prepare_error(&base.replace(
        "Hardening Characteristic Strain: 2.0e-3",
        "Hardening Characteristic Strain: 0.0",
    ));
    assert!(message.contains("must be positive"), "{message}");
    // A linear-hardening deck written for `Isotropic Hardening Correspondence` keeps running
    // on the power law it states, with a warning that the modulus is not read.
    peridigm::deck::take_ignored_entry_warnings();
    let with_modulus = base.replace(
        "      Hardening Exponent: 0.3\n",
        "      Hardening Exponent: 0.3\n      Hardening Modulus: 1.0e9\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(&with_modulus, Path::new("deck.yaml")).unwrap();
    let s = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path()).unwrap();
    assert!(
        s.warnings()
            .iter()
            .any(|w| w.contains("Hardening Modulus") && w.contains("Hardening Exponent")),
        "{:?}",
        s.warnings()
    );
}
