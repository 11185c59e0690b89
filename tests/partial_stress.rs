//! `Partial_Stress` end to end (issue 22 item 5): `Elastic` with `Compute Partial Stress`
//! (Peridigm `elastic.cxx`) and the correspondence models, which always compute it
//! (`Peridigm_CorrespondenceMaterial.cpp`). A 5×5×5 cube, every point driven by the same
//! homogeneous motion, so the centre point (62) has a complete, symmetric family.
use std::path::Path;

use peridigm::exodus::read_exodus;

/// The cube with `material` (its whole list body) under u = 1e-4 (`ux`, `uy`, `uz`)·t.
fn deck(material: &str, (ux, uy, uz): (&str, &str, &str)) -> String {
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
      Z Length: 5.0
      Number Points X: 5
      Number Points Y: 5
      Number Points Z: 5
  Materials:
    Steel:
{material}
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Move X:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "1.0e-4*({ux})*t"
    Move Y:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "1.0e-4*({uy})*t"
    Move Z:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "1.0e-4*({uz})*t"
  Solver:
    Final Time: 1.0
    Verlet:
      Fixed dt: 0.1
  Output:
    Output File Type: "ExodusII"
    Output Filename: "out"
    Output Frequency: 10
    Output Variables:
      Partial_Stress: true
      Cauchy_Stress: true
      Deformation_Gradient: true
"#
    )
}

const ELASTIC: &str = r#"      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Compute Partial Stress: true"#;

const CORRESPONDENCE: &str = r#"      Material Model: "Elastic Correspondence"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Hourglass Coefficient: 0.0"#;

const K: f64 = 130.0e9;
const EPS: f64 = 1.0e-4;

/// Runs `text`; the last frame's element tensor `name` (9 components) of every point, or `None`
/// where the block does not hold it.
fn run(text: &str) -> impl Fn(&str) -> Vec<Option<[f64; 9]>> + use<> {
    let dir = tempfile::tempdir().unwrap();
    let deck = peridigm::deck::parse_yaml(text, Path::new("deck.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    move |name: &str| {
        let cols: Vec<Vec<Option<f64>>> = ["XX", "XY", "XZ", "YX", "YY", "YZ", "ZX", "ZY", "ZZ"]
            .iter()
            .map(|c| {
                let k = f
                    .element_var_names
                    .iter()
                    .position(|n| *n == format!("{name}{c}"))
                    .unwrap_or_else(|| panic!("{name}{c} is written"));
                f.element_var(1, k)
            })
            .collect();
        (0..cols[0].len())
            .map(|e| {
                let mut t = [0.0; 9];
                for (c, col) in cols.iter().enumerate() {
                    t[c] = col[e]?;
                }
                Some(t)
            })
            .collect()
    }
}

const CENTRE: usize = 62;

#[test]
fn interior_partial_stress_of_elastic_is_the_cauchy_stress_of_elastic_correspondence() {
    // Isotropic stretch y = (1 + ε) X: for the centre's symmetric family e = εζ, θ = 3ε,
    // t = 9Kεζ/m and Σ t M ⊗ ξ V = (9Kε/m) Σ ξ⊗ξ V = 3Kε I exactly (m = Σ ζ² V, cubic
    // symmetry); Elastic Correspondence integrates the same strain at the rate d = ε/(1 + εt) I
    // to 3K ln(1 + ε) ≈ 3Kε(1 − ε/2). State tolerance: 1e-4 relative (the strain itself).
    let motion = ("x", "y", "z");
    let elastic = run(&deck(ELASTIC, motion))("Partial_Stress");
    let cauchy = run(&deck(CORRESPONDENCE, motion))("Cauchy_Stress");
    let ps = elastic[CENTRE].unwrap();
    let sigma = cauchy[CENTRE].unwrap();
    let hooke = 3.0 * K * EPS;
    for c in 0..9 {
        let want = if c % 4 == 0 { hooke } else { 0.0 };
        // The Elastic partial stress is exact up to rounding.
        assert!(
            (ps[c] - want).abs() < 1e-9 * hooke,
            "Partial_Stress[{c}] = {} vs 3Kε {want}",
            ps[c]
        );
        assert!(
            (ps[c] - sigma[c]).abs() < 1e-4 * hooke,
            "component {c}: Partial_Stress {} vs Cauchy_Stress {}",
            ps[c],
            sigma[c]
        );
    }
}

#[test]
fn correspondence_partial_stress_is_the_first_piola_stress_at_every_point() {
    // A general homogeneous motion (stretch and shear). P = J σ F⁻ᵀ from the written σ and F;
    // the partial stress sums ω P K⁻¹ ξ ⊗ ξ V over the same bonds as K, so it is P at every
    // point, boundary points included (1e-10 relative: rounding of K⁻¹ K).
    let get = run(&deck(CORRESPONDENCE, ("x + 0.5*y", "2.0*y", "0.3*x - z")));
    let (ps, sigma, f) = (
        get("Partial_Stress"),
        get("Cauchy_Stress"),
        get("Deformation_Gradient"),
    );
    let scale = K * EPS;
    for i in 0..ps.len() {
        let (p, s, f) = (ps[i].unwrap(), sigma[i].unwrap(), f[i].unwrap());
        // F⁻¹ by cofactors, J = det F.
        let cof = [
            f[4] * f[8] - f[5] * f[7],
            f[5] * f[6] - f[3] * f[8],
            f[3] * f[7] - f[4] * f[6],
            f[2] * f[7] - f[1] * f[8],
            f[0] * f[8] - f[2] * f[6],
            f[1] * f[6] - f[0] * f[7],
            f[1] * f[5] - f[2] * f[4],
            f[2] * f[3] - f[0] * f[5],
            f[0] * f[4] - f[1] * f[3],
        ];
        let j = f[0] * cof[0] + f[1] * cof[1] + f[2] * cof[2];
        // J F⁻ᵀ = cofactor matrix; P_ab = σ_ac (J F⁻ᵀ)_cb.
        for a in 0..3 {
            for b in 0..3 {
                let piola: f64 = (0..3).map(|c| s[3 * a + c] * cof[3 * c + b]).sum();
                assert!(
                    (p[3 * a + b] - piola).abs() < 1e-10 * scale,
                    "point {i} component {a}{b}: {} vs P {piola} (J {j})",
                    p[3 * a + b]
                );
            }
        }
        // And it is not merely zero: the motion loads every point.
        assert!(p.iter().any(|c| c.abs() > 0.1 * scale), "point {i}: {p:?}");
    }
}

#[test]
fn elastic_without_the_flag_does_not_hold_partial_stress() {
    // Peridigm's Elastic registers `Partial_Stress` only with `Compute Partial Stress: true`:
    // without it the block's truth-table entry is false, as for any field a block lacks.
    let off = ELASTIC.replace("true", "false");
    let ps = run(&deck(&off, ("x", "y", "z")))("Partial_Stress");
    assert!(ps.iter().all(Option::is_none));
}

#[test]
fn compute_partial_stress_on_a_correspondence_model_is_a_warning() {
    // Peridigm's correspondence models never read the key (they always compute the field):
    // the deck runs, with one warning naming the key's line.
    let dir = tempfile::tempdir().unwrap();
    let material = format!("{CORRESPONDENCE}\n      Compute Partial Stress: false");
    std::fs::write(
        dir.path().join("deck.yaml"),
        deck(&material, ("x", "y", "z")),
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let warning: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning: ") && l.contains("Compute Partial Stress"))
        .collect();
    assert_eq!(warning.len(), 1, "{stderr}");
    assert!(
        warning[0].contains("deck.yaml:22:") && warning[0].contains("always compute"),
        "{}",
        warning[0]
    );
    // The field is written all the same.
    let f = read_exodus(&dir.path().join("out.e")).unwrap();
    assert!(f.element_var_names.iter().any(|n| n == "Partial_StressXX"));
}

#[test]
fn elastic_correspondence_partial_stress_model_is_unsupported_with_the_reason() {
    let material = CORRESPONDENCE.replace(
        "\"Elastic Correspondence\"",
        "\"Elastic Correspondence Partial Stress\"",
    );
    let deck =
        peridigm::deck::parse_yaml(&deck(&material, ("x", "y", "z")), Path::new("d.yaml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let Err(e) = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()) else {
        panic!("the model is not implemented");
    };
    let message = e.to_string();
    assert!(message.contains("unsupported"), "{message}");
    assert!(message.contains("USE_SANDIA_INTERNAL"), "{message}");
}
