//! RKPM kernels (Peridigm `src/rkpm/`): the five upstream regression decks of the family
//! (`tests/decks/rkpm/`, on the shared Body_Force mesh, read where it lies), the smoothing
//! end to end on an affine and a curved deformation, and the deck errors.
//!
//! Upstream's gold files of these decks (`test/regression/RKPM*/…_gold.e`) are binary and not
//! readable here, so the decks are checked to run; how far they land from the shared gold of
//! the same problem without RKPM (Body_Force_*) is printed, not asserted.
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use peridigm::exodus::read_exodus;

const BIN: &str = env!("CARGO_BIN_EXE_peridigm");

fn deck_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/decks/rkpm/{name}.xml"))
}

/// Each deck runs to its Final Time (exit 0) from the shared mesh's folder.
#[test]
fn the_five_upstream_rkpm_decks_run() {
    let Some(case) = common::case("Body_Force") else {
        return;
    };
    for (name, gold) in [
        ("RKPM_Explicit", Some("Body_Force_Explicit_gold.e")),
        ("RKPM_Implicit", Some("Body_Force_Implicit_gold.e")),
        ("RKPM_QS", Some("Body_Force_QS_gold.e")),
        ("RKPM_QS_NOX", Some("Body_Force_QS_NOX_gold.e")),
        ("RKPM_UserDefinedKernel", None),
    ] {
        let out = tempfile::tempdir().unwrap();
        let run = Command::new(BIN)
            .arg(deck_path(name))
            .arg("-o")
            .arg(out.path())
            .current_dir(&case)
            .output()
            .unwrap();
        assert_eq!(
            run.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let result = out.path().join(format!("{name}.e"));
        let f = read_exodus(&result).unwrap();
        assert!(f.times.len() >= 2, "{name}: {} frames", f.times.len());
        if let Some(gold) = gold {
            let cmp = Command::new(BIN)
                .arg("compare")
                .arg(&result)
                .arg(case.join(gold))
                .arg(case.join("Body_Force.comp"))
                .output()
                .unwrap();
            eprintln!(
                "{name} against {gold} (the problem without RKPM):\n{}",
                String::from_utf8_lossy(&cmp.stdout)
            );
        }
    }
}

/// A 5×5×5 lattice held at u = `u` everywhere, one Verlet step; `kernel` adds an RKPM kernel.
fn lattice_deck(u: &str, kernel: bool, extra_block: &str, material: &str) -> String {
    let (kernels, block) = if kernel {
        (
            r#"  RKPM Kernels:
    K:
      RKPM Kernel: "Cubic Spline"
      RKPM Support: 2.2
      RKPM Basis Order: 1
"#,
            "      RKPM Kernel: \"K\"\n",
        )
    } else {
        ("", "")
    };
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
    M:
{material}      Density: 1000.0
      Bulk Modulus: 66.667e3
      Shear Modulus: 40.0e3
{kernels}  Blocks:
    All:
      Block Names: "block_1"
      Material: "M"
      Horizon: 2.1
{block}{extra_block}  Boundary Conditions:
    Hold X:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "{u}"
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
    Final Time: 1.0e-6
    Verlet:
      Fixed dt: 1.0e-6
  Output:
    Output File Type: "ExodusII"
    Output Filename: "lattice"
    Output Frequency: 1
    Output Variables:
      Force_Density: true
      Dilatation: true
"#
    )
}

const ELASTIC: &str = "      Material Model: \"Elastic\"\n";

/// Runs a deck in a fresh folder: (exit code, stderr, the folder).
fn run_yaml(deck: &str) -> (Option<i32>, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), deck).unwrap();
    let out = Command::new(BIN)
        .arg("deck.yaml")
        .current_dir(dir.path())
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        dir,
    )
}

fn last_force_x(dir: &Path) -> Vec<f64> {
    let f = read_exodus(&dir.join("lattice.e")).unwrap();
    let k = f
        .nodal_var_names
        .iter()
        .position(|n| n == "Force_DensityX")
        .unwrap();
    f.nodal_var(f.times.len() - 1, k)
}

/// Order-1 shape functions reproduce linear fields, so smoothing an affine deformation leaves
/// it as it is and the forces match the run without a kernel; a curved deformation is
/// smoothed, and its forces change. The bound: the smoothed positions (≈ 5) agree to a few
/// ulps, ≈ 1e-15, so the extensions (≈ 1e-3) agree to ≈ 1e-12 of themselves; 1e-10 of the
/// largest force leaves room for the sums.
#[test]
fn smoothing_keeps_affine_forces_and_changes_curved_ones() {
    let force = |u: &str, kernel: bool| {
        let (code, err, dir) = run_yaml(&lattice_deck(u, kernel, "", ELASTIC));
        assert_eq!(code, Some(0), "{err}");
        last_force_x(dir.path())
    };
    let affine = "1.0e-3*x + 2.0e-4";
    let (plain, smoothed) = (force(affine, false), force(affine, true));
    let scale = plain.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(scale > 0.0);
    for (i, (a, b)) in plain.iter().zip(&smoothed).enumerate() {
        assert!((a - b).abs() <= 1e-10 * scale, "point {i}: {a} vs {b}");
    }
    let curved = "1.0e-3*x*x";
    let (plain, smoothed) = (force(curved, false), force(curved, true));
    let diff = plain
        .iter()
        .zip(&smoothed)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff > 1e-6 * scale, "{diff}");
}

#[test]
fn deck_errors_say_what_peridigm_does() {
    // A block naming a kernel the list does not have: Peridigm's `sublist(name, true)` throws.
    let deck =
        lattice_deck("0.0", true, "", ELASTIC).replace("RKPM Kernel: \"K\"", "RKPM Kernel: \"Q\"");
    let (code, err, _d) = run_yaml(&deck);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("`Q` is not an entry of `RKPM Kernels`"),
        "{err}"
    );
    // An unknown kernel type (upstream `RKPMKernelFactory`).
    let deck = lattice_deck("0.0", true, "", ELASTIC).replace("Cubic Spline", "Quintic");
    let (code, err, _d) = run_yaml(&deck);
    assert_eq!(code, Some(2), "{err}");
    // A user kernel that does not compile.
    let deck = lattice_deck("0.0", true, "", ELASTIC).replace(
        "RKPM Kernel: \"Cubic Spline\"",
        "RKPM Kernel: \"User Defined\"\n      User Defined Kernel: \"phi = ((\"",
    );
    let (code, err, _d) = run_yaml(&deck);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("User Defined Kernel"), "{err}");
    // What is not implemented is exit 3, naming it.
    let damage = "      Damage Model: \"D\"\n  Damage Models:\n    D:\n      Damage Model: \"Critical Stretch\"\n      Critical Stretch: 0.1\n";
    let (code, err, _d) = run_yaml(&lattice_deck("0.0", true, damage, ELASTIC));
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("RKPM Kernel with a Damage Model"), "{err}");
    let plastic = "      Material Model: \"Elastic Plastic\"\n      Yield Stress: 1.0e9\n";
    let (code, err, _d) = run_yaml(&lattice_deck("0.0", true, "", plastic));
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("RKPM Kernel"), "{err}");
}
