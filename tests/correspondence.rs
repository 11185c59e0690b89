//! Correspondence decks end to end (spec §3.6): a family that cannot give a deformation
//! gradient is a deck error naming the point, and a homogeneous stretch of a cube gives the
//! Hooke stress at its centre.
use std::path::Path;

use peridigm::exodus::read_exodus;

fn deck(nz: usize, horizon: f64, output: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 5.0
      Y Length: 5.0
      Z Length: {nz}.0
      Number Points X: 5
      Number Points Y: 5
      Number Points Z: {nz}
  Materials:
    Steel:
      Material Model: "Elastic Correspondence"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Hourglass Coefficient: 0.02
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: {horizon}
  Boundary Conditions:
    Stretch:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "1.0e-4*x*t"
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
    Verlet:
      Fixed dt: 0.1
{output}
"#
    )
}

fn run(text: &str) -> (tempfile::TempDir, Result<(), String>) {
    let dir = tempfile::tempdir().unwrap();
    let result = peridigm::deck::parse_yaml(text, Path::new("deck.yaml"))
        .map_err(|e| e.to_string())
        .and_then(|d| {
            peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
                .map_err(|e| e.to_string())
        })
        .and_then(|mut s| s.run(&mut |_| {}).map(|_| ()).map_err(|e| e.to_string()));
    (dir, result)
}

#[test]
fn planar_family_is_a_deck_error_naming_the_point() {
    // One layer of points: every family lies in the plane z = 0.5.
    let (_dir, result) = run(&deck(1, 1.5, ""));
    let message = result.unwrap_err();
    assert!(message.contains("point 1 of block_1"), "{message}");
    assert!(
        message.contains("do not span three dimensions"),
        "{message}"
    );
    assert!(!message.contains("NaN"), "{message}");
}

#[test]
fn homogeneous_stretch_gives_hooke_stress_and_exact_deformation_gradient() {
    let output = r#"  Output:
    Output File Type: "ExodusII"
    Output Filename: "stretch"
    Output Frequency: 10
    Output Variables:
      Deformation_Gradient: true
      Unrotated_Cauchy_Stress: true
      Cauchy_Stress: true"#;
    let (dir, result) = run(&deck(5, 1.75, output));
    result.unwrap();
    let f = read_exodus(&dir.path().join("stretch.e")).unwrap();
    let var = |name: &str| {
        let k = f.element_var_names.iter().position(|n| n == name).unwrap();
        f.element_var(1, k)
    };
    // Point 62 is the centre of the 5×5×5 grid (ids ascend x fastest).
    let centre = 62;
    // u_x = 1e-4 x t, so at t = 1 F = diag(1 + 1e-4, 1, 1) at every point (1e-12).
    let fxx = var("Deformation_GradientXX")[centre].unwrap();
    assert!((fxx - 1.0001).abs() < 1e-12, "{fxx}");
    // Uniaxial strain ε_xx = 1e-4: σ_xx = (K + 4G/3) ε, σ_yy = (K − 2G/3) ε. The rate form
    // integrates ln-like strain increments, so allow 1e-4 relative (the strain itself).
    let (k, g, eps) = (130.0e9, 78.0e9, 1.0e-4);
    let sxx = var("Unrotated_Cauchy_StressXX")[centre].unwrap();
    let syy = var("Cauchy_StressYY")[centre].unwrap();
    let (exx, eyy) = ((k + 4.0 * g / 3.0) * eps, (k - 2.0 * g / 3.0) * eps);
    assert!((sxx - exx).abs() < 1e-4 * exx, "{sxx} vs {exx}");
    assert!((syy - eyy).abs() < 1e-4 * eyy, "{syy} vs {eyy}");
}

/// The ViscoplasticNeedlemanFullyPrescribedTension material of Peridigm's verification tests
/// (E = 211 GPa, ν = 0, σ_Y = 460 MPa, n = 0.1, m = 0.01, ε̇₀ = 1e-3/s, ε₀ = 0.00218,
/// ε₁ = 0.436) on the 5×5×5 cube, every point driven in uniaxial strain u_y = ε̇ y t with
/// ε̇ = 100/s to ε = 1 % in 1000 steps, frames every 100 steps.
fn needleman_deck() -> String {
    r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 5.0
      Y Length: 5.0
      Z Length: 5.0
      Number Points X: 5
      Number Points Y: 5
      Number Points Z: 5
  Materials:
    Steel:
      Material Model: "Viscoplastic Needleman Correspondence"
      Density: 7800.0
      Young's Modulus: 211.0e9
      Poisson's Ratio: 0.0
      Hourglass Coefficient: 0.0
      Yield Stress: 460.0e6
      Strain Hardening Exponent: 0.1
      Rate Hardening Exponent: 0.01
      Reference Strain Rate: 0.001
      Reference Strain 0: 0.00218
      Reference Strain 1: 0.436
      Enable Flaw: false
      Flaw Location X: 0.0
      Flaw Location Y: 0.0
      Flaw Location Z: 0.0
      Flaw Size: 0.751
      Flaw Magnitude: 0.2
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Hold X:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "0.0"
    Stretch Y:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "100.0*y*t"
    Hold Z:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "0.0"
  Solver:
    Final Time: 1.0e-4
    Verlet:
      Fixed dt: 1.0e-7
  Output:
    Output File Type: "ExodusII"
    Output Filename: "needleman"
    Output Frequency: 100
    Output Variables:
      Unrotated_Cauchy_Stress: true
      Von_Mises_Stress: true
      Equivalent_Plastic_Strain: true
"#
    .to_string()
}

#[test]
fn viscoplastic_needleman_deck_flows_at_the_needleman_flow_stress() {
    let (dir, result) = run(&needleman_deck());
    result.unwrap();
    let f = read_exodus(&dir.path().join("needleman.e")).unwrap();
    let var = |step: usize, name: &str| {
        let k = f.element_var_names.iter().position(|n| n == name).unwrap();
        f.element_var(step, k)[62].unwrap()
    };
    let (e, g) = (211.0e9, 105.5e9);
    // Frame 1, step 100: ε = 1e-3, below the yield strain σ_Y/2G = 2.18e-3 of uniaxial strain:
    // σ_yy = (K + 4G/3) ln(1 + ε) = E ln(1 + ε) for ν = 0 (the rate form integrates the true
    // strain rate). Each step adds Δε/(1 + ε_{n+1}) where ln gains Δε/(1 + ε_n + Δε/2): after
    // 100 steps of Δε = 1e-5 that is 5e-9 of 1e-3 (5e-6 relative, measured), so 1e-5.
    let eps = 1.0e-3f64;
    let syy = var(1, "Unrotated_Cauchy_StressYY");
    let hooke = e * (1.0 + eps).ln();
    assert!((syy - hooke).abs() < 1e-5 * hooke, "{syy} vs {hooke}");
    assert_eq!(var(1, "Equivalent_Plastic_Strain"), 0.0);
    // Frame 10, step 1000: ε = 1 %, several yield strains. The flow stress is
    // g(ε̄ᵖ)(ε̄̇ᵖ/ε̇₀)ᵐ with g = σ_Y (1 + ε̄ᵖ/ε₀)ⁿ/(1 + (ε̄ᵖ/ε₁)²); in uniaxial strain
    // ε̄̇ᵖ = (2/3) ε̇_true/(1 + c h/3G), ε̇_true = ε̇/(1 + ε), h = dσ/dε̄ᵖ, and c = √(3/2)
    // because Peridigm's bisection hardens at ε̄ᵖ_n + Δλ, not ε̄ᵖ_n + √(2/3)Δλ (the unit tests
    // in systems/src/material/correspondence/tests.rs derive and measure it).
    let (sy, n, m, rate0, e0, e1): (f64, f64, f64, f64, f64, f64) =
        (460.0e6, 0.1, 0.01, 1.0e-3, 0.00218, 0.436);
    let hardening = |p: f64| sy * (1.0f64 + p / e0).powf(n) / (1.0 + (p / e1) * (p / e1));
    let eqps = var(10, "Equivalent_Plastic_Strain");
    let vm = var(10, "Von_Mises_Stress");
    let true_rate = 100.0 / 1.01;
    let dp = 1.0e-7 * eqps;
    let h = (hardening(eqps + dp) - hardening(eqps - dp)) / (2.0 * dp);
    // h carries the rate factor; two fixed-point passes settle it against ε̄̇ᵖ.
    let mut plastic_rate = 2.0 / 3.0 * true_rate;
    for _ in 0..3 {
        let factor = (plastic_rate / rate0).powf(m);
        plastic_rate = 2.0 / 3.0 * true_rate / (1.0 + 1.5f64.sqrt() * h * factor / (3.0 * g));
    }
    let expected = hardening(eqps) * (plastic_rate / rate0).powf(m);
    // Measured 1.9e-6 (the steady-state estimate's second-order terms); without the √(3/2)
    // it would be 5.9e-5, and without the rate term 12 %.
    assert!(
        (vm - expected).abs() < 1e-5 * expected,
        "vm {vm} vs {expected} at eqps {eqps}"
    );
    // ε̄ᵖ = (2/3)(ε_true − σ_vm/2G) on this proportional path, less Peridigm's projection
    // deficit (spec §3.7, under 1 % here).
    let plastic = 2.0 / 3.0 * (1.01f64.ln() - vm / (2.0 * g));
    assert!(
        (eqps - plastic).abs() < 1e-2 * plastic,
        "eqps {eqps} vs {plastic}"
    );
}

/// The cube of [`deck`] held still (every displacement zero) while its temperature rises by
/// ΔT = 100 t, with `Thermal Expansion Coefficient` α = 1e-5 on the model `model` (and its
/// extra parameters).
fn thermal_deck(model: &str, extra: &str) -> String {
    let output = r#"  Output:
    Output File Type: "ExodusII"
    Output Filename: "heated"
    Output Frequency: 10
    Output Variables:
      Temperature_Change: true
      Unrotated_Cauchy_Stress: true"#;
    deck(5, 1.75, output)
        .replace("\"1.0e-4*x*t\"", "\"0.0\"")
        .replace(
            "Material Model: \"Elastic Correspondence\"",
            &format!("Material Model: \"{model}\"\n      Thermal Expansion Coefficient: 1.0e-5{extra}"),
        )
        .replace(
            "  Solver:",
            "    Heat:\n      Type: \"Prescribed Temperature\"\n      Node Set: \"Full Domain\"\n      Value: \"273.0 + 100.0*t\"\n  Solver:",
        )
}

#[test]
fn held_heated_elastic_correspondence_cube_carries_the_thermal_pressure() {
    let (dir, result) = run(&thermal_deck("Elastic Correspondence", ""));
    result.unwrap();
    let f = read_exodus(&dir.path().join("heated.e")).unwrap();
    let var = |name: &str| {
        let k = f.element_var_names.iter().position(|n| n == name).unwrap();
        f.element_var(1, k)
    };
    // Every point is held, so d = 0 and σ̂ = −3Kα ΔT I at t = 1 (ΔT = 100 K), at every point:
    // −3.9e8 Pa, to the rounding of ten increments (1e-9 relative is ample). A ΔT_n not carried
    // between steps would give the sum of the step values, 5.5 times too much.
    let expected = -3.0 * 130.0e9 * 1.0e-5 * 100.0;
    for name in ["XX", "YY", "ZZ"] {
        for (i, s) in var(&format!("Unrotated_Cauchy_Stress{name}"))
            .iter()
            .enumerate()
        {
            let s = s.unwrap();
            assert!(
                (s - expected).abs() < 1e-9 * expected.abs(),
                "{name} at {i}: {s}"
            );
        }
    }
    for name in ["XY", "YZ", "ZX"] {
        for s in var(&format!("Unrotated_Cauchy_Stress{name}")) {
            assert!(s.unwrap().abs() < 1e-6, "{name}: {s:?}");
        }
    }
}

#[test]
fn thermal_expansion_on_other_correspondence_models_is_as_peridigm_takes_it() {
    // Elastic Plastic Correspondence: Peridigm aborts on the key.
    let (_dir, result) = run(&thermal_deck(
        "Elastic Plastic Correspondence",
        "\n      Yield Stress: 1.0e9",
    ));
    let message = result.unwrap_err();
    assert!(
        message.contains("Thermal Expansion Coefficient") && message.contains("Peridigm rejects"),
        "{message}"
    );
    // Isotropic Hardening Correspondence: Peridigm never reads it, so the block is heated
    // without stress; a note names the key.
    let text = thermal_deck(
        "Isotropic Hardening Correspondence",
        "\n      Yield Stress: 1.0e9\n      Hardening Modulus: 1.0e9",
    );
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(&text, Path::new("deck.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path()).unwrap();
    assert!(
        sim.notes().iter().any(|n| n.contains("deck.yaml:")
            && n.contains("`Thermal Expansion Coefficient` has no effect")),
        "{:?}",
        sim.notes()
    );
    sim.run(&mut |_| {}).unwrap();
    let f = read_exodus(&dir.path().join("heated.e")).unwrap();
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == "Unrotated_Cauchy_StressXX")
        .unwrap();
    assert!(f.element_var(1, k).iter().all(|s| s.unwrap().abs() < 1e-6));
}
