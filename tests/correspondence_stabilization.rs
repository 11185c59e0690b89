//! The DLR fork's `Stabilizaton Type` (sic) on the classic correspondence models end to end
//! (PeriHub/Peridigm `Peridigm_CorrespondenceMaterial.cpp`, the base class of every one of
//! them): each stabilisation adds balanced bond forces to `Elastic Correspondence` and
//! `Elastic Plastic Correspondence`, none for an affine deformation, `Bond Based` is Peridigm's
//! hourglass force; every classic model runs with it and the fork's checks hold.
#[path = "common/forces.rs"]
mod forces;

use std::path::Path;

use peridigm::exodus::read_exodus;
use peridigm::run::Simulation;

/// A 4³ lattice of `model` (with `extra` keys), one Verlet step of 10⁻³ from rest at the
/// reference positions with the initial velocity v_x = 1000 `ux`, so the step displaces by
/// u_x = `ux` (the rate-form models see the rate of that displacement; the density is so large
/// that the step's own forces change nothing measurably).
fn deck(model: &str, extra: &str, ux: &str) -> String {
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
      Y Length: 4.0
      Z Length: 4.0
      Number Points X: 4
      Number Points Y: 4
      Number Points Z: 4
  Materials:
    M:
      Material Model: "{model}"
      Density: 1.0e12
      Bulk Modulus: 100.0
      Shear Modulus: 60.0
{extra}  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.75
  Boundary Conditions:
    Push:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "1000.0*({ux})"
  Solver:
    Final Time: 0.001
    Verlet:
      Fixed dt: 0.001
  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Force_Density: true
"#
    )
}

/// The force densities of the last step, or the error and its exit code.
fn forces(text: &str) -> Result<Vec<[f64; 3]>, (String, u8)> {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(text, Path::new("deck.yaml")).unwrap();
    let mut sim = Simulation::prepare(&d, dir.path(), dir.path())
        .map_err(|e| (e.to_string(), e.exit_code()))?;
    sim.run(&mut |_| {})
        .map_err(|e| (e.to_string(), e.exit_code()))?;
    let e = read_exodus(&dir.path().join("run.e")).unwrap();
    Ok(forces::last_force_densities(&e))
}

const MODELS: [(&str, &str); 2] = [
    ("Elastic Correspondence", ""),
    (
        "Elastic Plastic Correspondence",
        "      Yield Stress: 0.05\n",
    ),
];

fn stabilized(model: &str, extra: &str, stab: &str, c_hg: f64, ux: &str) -> Vec<[f64; 3]> {
    let keys = format!(
        "{extra}      Stabilizaton Type: \"{stab}\"\n      Hourglass Coefficient: {c_hg:?}\n"
    );
    forces(&deck(model, &keys, ux)).unwrap_or_else(|e| panic!("{model} {stab}: {e:?}"))
}

fn max_abs(f: &[[f64; 3]]) -> f64 {
    f.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()))
}

fn max_diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
        .fold(0.0f64, f64::max)
}

/// u_x = 1e-3 x y z is not affine, so η − F ξ ≠ 0: every stabilisation changes the forces by
/// bond forces that balance (unit volumes: the total vanishes).
#[test]
fn each_stabilization_adds_balanced_bond_forces_to_elastic_and_plastic_correspondence() {
    let ux = "0.001*x*y*z";
    for (model, extra) in MODELS {
        let plain = stabilized(model, extra, "Global Stiffness", 0.0, ux);
        let scale = max_abs(&plain);
        assert!(scale > 0.0, "{model}");
        for stab in ["Global Stiffness", "State Based", "Bond Based"] {
            let f = stabilized(model, extra, stab, 1.0, ux);
            for c in 0..3 {
                let total: f64 = f.iter().map(|v| v[c]).sum();
                assert!(
                    total.abs() < 1e-12 * scale * f.len() as f64,
                    "{model} {stab} {c}: {total}"
                );
            }
            let change = max_diff(&f, &plain);
            assert!(
                change > 1e-3 * scale,
                "{model} {stab} changes the forces by {change} of {scale}"
            );
        }
    }
}

/// For an affine displacement η = F ξ on every bond: `Global Stiffness` and `State Based` add
/// nothing (to rounding of the stress forces), on both models.
#[test]
fn the_stiffness_stabilizations_vanish_for_an_affine_deformation() {
    let ux = "0.001*x + 0.002*y - 0.0005*z";
    for (model, extra) in MODELS {
        let plain = stabilized(model, extra, "Global Stiffness", 0.0, ux);
        let scale = max_abs(&plain);
        assert!(scale > 0.0, "{model}");
        for stab in ["Global Stiffness", "State Based"] {
            let f = stabilized(model, extra, stab, 1.0, ux);
            let change = max_diff(&f, &plain);
            assert!(
                change < 1e-10 * scale,
                "{model} {stab}: {change} of {scale}"
            );
        }
    }
}

/// `Bond Based` is the fork's `computeHourglassForce`, Peridigm's hourglass force: the same
/// forces, bit for bit, as the model without `Stabilizaton Type` and the same `Hourglass
/// Coefficient`.
#[test]
fn bond_based_is_peridigms_hourglass_force() {
    let ux = "0.001*x*y*z";
    for (model, extra) in MODELS {
        let bond_based = stabilized(model, extra, "Bond Based", 0.7, ux);
        let plain = forces(&deck(
            model,
            &format!("{extra}      Hourglass Coefficient: 0.7\n"),
            ux,
        ))
        .unwrap();
        assert_eq!(bond_based, plain, "{model}");
    }
}

/// Every classic correspondence model runs with each `Stabilizaton Type`; as in the fork, the
/// type must be one it knows and `Hourglass Coefficient` is then required (exit 2).
#[test]
fn every_classic_correspondence_model_takes_the_forks_stabilization() {
    let models = [
        ("Elastic Correspondence", ""),
        (
            "Elastic Plastic Correspondence",
            "      Yield Stress: 0.05\n",
        ),
        (
            "Isotropic Hardening Correspondence",
            "      Yield Stress: 0.05\n      Hardening Modulus: 10.0\n",
        ),
        (
            "Viscoplastic Needleman Correspondence",
            "      Yield Stress: 0.05\n      Strain Hardening Exponent: 0.1\n      Rate Hardening Exponent: 0.01\n      Reference Strain Rate: 1.0\n      Reference Strain 0: 0.001\n      Reference Strain 1: 0.001\n",
        ),
        ("Linear Elastic Correspondence", ""),
    ];
    for (model, extra) in models {
        for stab in ["Global Stiffness", "State Based", "Bond Based"] {
            let f = stabilized(model, extra, stab, 1.0, "0.001*x*y*z");
            assert!(f.iter().flatten().all(|v| v.is_finite()), "{model} {stab}");
        }
        let missing = format!("{extra}      Stabilizaton Type: \"State Based\"\n");
        let (e, code) = forces(&deck(model, &missing, "0.0")).unwrap_err();
        assert_eq!(code, 2, "{model}: {e}");
        assert!(e.contains("Hourglass Coefficient"), "{model}: {e}");
        let unknown = format!(
            "{extra}      Stabilizaton Type: \"Sub Horizon\"\n      Hourglass Coefficient: 1.0\n"
        );
        let (e, code) = forces(&deck(model, &unknown, "0.0")).unwrap_err();
        assert_eq!(code, 2, "{model}: {e}");
        assert!(e.contains("Sub Horizon"), "{model}: {e}");
    }
}
