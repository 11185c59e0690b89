//! The DLR fork's `Anisotropic Elastic Bond Associated Correspondence` and `User Bond
//! Associated Correspondence` end to end (PeriHub/Peridigm
//! `Peridigm_AnisotropicElasticBondAssociatedCorrespondenceMaterial.cpp`,
//! `Peridigm_UserBondAssociatedCorrespondenceMaterial.cpp`), on an 8³ `Text File` lattice
//! whose points carry `Local_Angles` (0, 0, 90°): QuasiStatic settles the free interior of a
//! cube in uniaxial strain with the rotated stiffness's stress by hand; Verlet runs both, the
//! user model equal to `Elastic Bond Associated Correspondence` and the anisotropic one with
//! isotropic constants equal to it to rounding; the keys are checked as the fork reads them.
use std::path::Path;

use peridigm::exodus::{ExodusFile, read_exodus};

const N: usize = 8;
/// Uniaxial strain ε of u_x = ε x t.
const EPS: f64 = 1.0e-4;
const GPA: f64 = 1.0e9;

/// A transversely isotropic stiffness (fibre along local x), as deck keys.
const ORTHOTROPIC: &str = r#"      Material Symmetry: "Anisotropic"
      C11: 150.0e9
      C12: 4.0e9
      C13: 4.0e9
      C22: 12.0e9
      C23: 5.0e9
      C33: 12.0e9
      C44: 3.5e9
      C55: 5.0e9
      C66: 5.0e9
"#;

/// The lattice x y z block volume time αx αy αz, points at the cell centres i + 0.5.
fn mesh(angles: [f64; 3]) -> String {
    let mut s = String::new();
    for k in 0..N {
        for j in 0..N {
            for i in 0..N {
                s.push_str(&format!(
                    "{}.5 {}.5 {}.5 1 1.0 0.0 {} {} {}\n",
                    i, j, k, angles[0], angles[1], angles[2]
                ));
            }
        }
    }
    s
}

/// A deck of `model` (with `extra` keys) on the lattice, `bcs` and `solver`.
fn deck(model: &str, extra: &str, bcs: &str, solver: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Input Mesh File: "mesh.txt"
    Type: "Text File"
  Materials:
    M:
      Material Model: "{model}"
      Bulk Modulus: 1.3e11
      Shear Modulus: 7.8e10
      Density: 7800.0
{extra}  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.75
{bcs}  Solver:
{solver}  Output:
    Output Variables:
      Von_Mises_Stress: true
      Cauchy_Stress: true
      Displacement: true
    Output Frequency: 1
    Output Filename: "run"
"#
    )
}

/// Runs `text` in a fresh folder holding the lattice of `angles`: the output, or the error
/// with its exit code; and the run's notes and warnings.
fn run(text: &str, angles: [f64; 3]) -> Result<(ExodusFile, Vec<String>), (String, u8)> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.txt"), mesh(angles)).unwrap();
    let d = peridigm::deck::parse_yaml(text, Path::new("deck.yaml")).unwrap();
    let fail = |e: peridigm::Error| (e.to_string(), e.exit_code());
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path()).map_err(fail)?;
    sim.run(&mut |_| {}).map_err(fail)?;
    let mut said = sim.notes().to_vec();
    said.extend(sim.warnings().iter().cloned());
    let file = read_exodus(&dir.path().join("run.e")).map_err(|e| (e.to_string(), 0))?;
    Ok((file, said))
}

/// The last frame's values of the nodal or element variable `name`.
fn last(file: &ExodusFile, name: &str) -> Vec<f64> {
    let step = file.times.len() - 1;
    if let Some(k) = file.nodal_var_names.iter().position(|n| n == name) {
        return file.nodal_var(step, k);
    }
    let k = file
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name} not in the output"));
    file.element_var(step, k).into_iter().flatten().collect()
}

/// Every point outside the central 2³ held to u = (ε x t, 0, 0), so the affine field is the
/// exact discrete equilibrium of the free points (each has a complete three-ring).
fn uniaxial_strain() -> String {
    let ids: Vec<String> = (0..N * N * N)
        .filter(|p| {
            let c = [p % N, (p / N) % N, p / (N * N)];
            !c.iter().all(|&c| c == 3 || c == 4)
        })
        .map(|p| (p + 1).to_string())
        .collect();
    let mut s = format!(
        "  Boundary Conditions:\n    Outer Node Set: \"{}\"\n",
        ids.join(" ")
    );
    for (axis, value) in [
        ("x", format!("{EPS:e}*x*t")),
        ("y", "0.0".into()),
        ("z", "0.0".into()),
    ] {
        s.push_str(&format!(
            "    U{axis}:\n      Type: \"Prescribed Displacement\"\n      Node Set: \"Outer Node Set\"\n      Coordinate: \"{axis}\"\n      Value: \"{value}\"\n"
        ));
    }
    s
}

#[test]
fn quasi_static_uniaxial_strain_gives_the_rotated_stiffness_stress_inside() {
    // The fibre (local x) turned 90° about z lies along global y, so global x is transverse:
    // σ_xx = C22 δ, σ_yy = C12 δ, σ_zz = C23 δ with δ = ε/(1 + ε) (the rate form's
    // increment of one load step), no shear. User Bond Associated gets Hooke's
    // (K + 4G/3, K − 2G/3, K − 2G/3) δ.
    let delta = EPS / (1.0 + EPS);
    let (k, g) = (1.3e11, 7.8e10);
    let cases = [
        (
            "Anisotropic Elastic Bond Associated Correspondence",
            ORTHOTROPIC,
            [12.0 * GPA, 4.0 * GPA, 5.0 * GPA],
        ),
        (
            "User Bond Associated Correspondence",
            "",
            [k + 4.0 * g / 3.0, k - 2.0 * g / 3.0, k - 2.0 * g / 3.0],
        ),
    ];
    let solver = "    Final Time: 1.0\n    QuasiStatic:\n      Number of Load Steps: 1\n      Relative Tolerance: 1.0e-10\n";
    for (model, extra, diagonal) in cases {
        let (file, _) = run(
            &deck(model, extra, &uniaxial_strain(), solver),
            [0.0, 0.0, 90.0],
        )
        .unwrap_or_else(|e| panic!("{model}: {e:?}"));
        let names = ["XX", "XY", "XZ", "YX", "YY", "YZ", "ZX", "ZY", "ZZ"];
        let sigma: Vec<Vec<f64>> = names
            .iter()
            .map(|c| last(&file, &format!("Cauchy_Stress{c}")))
            .collect();
        let ux = last(&file, "DisplacementX");
        let scale = diagonal[0].max(diagonal[1]) * delta;
        let (mut worst_s, mut worst_u) = (0.0f64, 0.0f64);
        for p in (0..N * N * N).filter(|p| {
            [p % N, (p / N) % N, p / (N * N)]
                .iter()
                .all(|&c| c == 3 || c == 4)
        }) {
            let x = (p % N) as f64 + 0.5;
            worst_u = worst_u.max((ux[p] - EPS * x).abs() / (EPS * N as f64));
            for (c, s) in sigma.iter().enumerate() {
                let exact = match c {
                    0 => diagonal[0] * delta,
                    4 => diagonal[1] * delta,
                    8 => diagonal[2] * delta,
                    _ => 0.0,
                };
                worst_s = worst_s.max((s[p] - exact).abs() / scale);
            }
        }
        eprintln!("{model}: interior u off by {worst_u:e}, stress by {worst_s:e}");
        assert!(worst_u < 1.0e-6, "{model}: displacement off by {worst_u:e}");
        assert!(worst_s < 1.0e-9, "{model}: stress off by {worst_s:e}");
    }
}

/// The displacements after 20 Verlet steps of the free lattice from a non-affine initial
/// velocity, and what the run said.
fn verlet(model: &str, extra: &str) -> (Vec<f64>, Vec<String>) {
    let bcs = "  Boundary Conditions:\n    Kick:\n      Type: \"Initial Velocity\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: \"0.5*y*z - 0.3*x\"\n";
    let solver = "    Final Time: 2.0e-4\n    Verlet:\n      Fixed dt: 1.0e-5\n";
    let (file, said) = run(&deck(model, extra, bcs, solver), [0.0, 0.0, 90.0])
        .unwrap_or_else(|e| panic!("{model}: {e:?}"));
    let mut u = last(&file, "DisplacementX");
    u.extend(last(&file, "DisplacementY"));
    u.extend(last(&file, "DisplacementZ"));
    assert!(u.iter().all(|v| v.is_finite()), "{model}");
    (u, said)
}

#[test]
fn verlet_runs_both_and_they_reduce_to_the_elastic_model() {
    let (elastic, _) = verlet("Elastic Bond Associated Correspondence", "");
    let (user, _) = verlet("User Bond Associated Correspondence", "");
    assert_eq!(user, elastic, "User Bond Associated is the elastic update");
    let (isotropic, _) = verlet(
        "Anisotropic Elastic Bond Associated Correspondence",
        "      Material Symmetry: \"Isotropic\"\n      C11: 2.34e11\n      C44: 7.8e10\n",
    );
    let scale = elastic.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = isotropic
        .iter()
        .zip(&elastic)
        .fold(0.0f64, |m, (a, e)| m.max((a - e).abs()));
    // C11 = K + 4G/3 = 2.34e11, C44 = G: the isotropic stiffness of (K, G).
    assert!(worst <= 1.0e-10 * scale, "{worst:e} of {scale:e}");
    let (rotated, _) = verlet(
        "Anisotropic Elastic Bond Associated Correspondence",
        ORTHOTROPIC,
    );
    let apart = rotated
        .iter()
        .zip(&elastic)
        .fold(0.0f64, |m, (a, e)| m.max((a - e).abs()));
    assert!(
        apart > 1.0e-3 * scale,
        "the stiffness must matter: {apart:e}"
    );
}

#[test]
fn keys_are_read_as_the_fork_reads_them() {
    let statics = "    Final Time: 1.0e-5\n    Verlet:\n      Fixed dt: 1.0e-5\n";
    let anisotropic = "Anisotropic Elastic Bond Associated Correspondence";
    let user = "User Bond Associated Correspondence";
    let plane = format!("{ORTHOTROPIC}      Plane Strain: true\n");
    let refused = [
        // The planar form of the anisotropic model is not here: exit 3 naming the key.
        (anisotropic, plane.as_str(), 3, "Plane Strain"),
        // The base class's rejected keys.
        (
            user,
            "      Thermal Expansion Coefficient: 1.0e-5\n",
            2,
            "Peridigm rejects",
        ),
        // A stiffness without a positive diagonal.
        (
            anisotropic,
            "      Material Symmetry: \"Anisotropic\"\n      C11: 1.0e9\n",
            2,
            "positive diagonal",
        ),
    ];
    for (model, extra, exit, says) in refused {
        let (e, code) = run(&deck(model, extra, "", statics), [0.0; 3]).unwrap_err();
        assert_eq!(code, exit, "{e}");
        assert!(e.contains(says), "{e}");
    }
    // What the fork never reads runs, with a warning naming it.
    let (_, said) = run(
        &deck(
            user,
            "      Number of Properties: 1\n      Prop_1: 3.0\n      Stabilizaton Type: \"Global Stiffness\"\n",
            "",
            statics,
        ),
        [0.0; 3],
    )
    .unwrap_or_else(|e| panic!("{e:?}"));
    for key in ["Number of Properties", "Prop_1", "Stabilizaton Type"] {
        assert!(
            said.iter()
                .any(|s| s.starts_with("warning: deck.yaml:") && s.contains(&format!("`{key}`"))),
            "{key}: {said:?}"
        );
    }
}

#[test]
fn a_distributed_run_refuses_them_like_the_other_bond_level_models() {
    for model in [
        "Anisotropic Elastic Bond Associated Correspondence",
        "User Bond Associated Correspondence",
    ] {
        let text = deck(
            model,
            "",
            "",
            "    Final Time: 1.0\n    Verlet:\n      Fixed dt: 0.1\n",
        );
        let d = peridigm::deck::parse_yaml(&text, Path::new("deck.yaml")).unwrap();
        let list = peridigm::world::bond_associated_params::bond_level_list(&d)
            .unwrap()
            .unwrap_or_else(|| panic!("{model} is a bond-level model"));
        assert_eq!(list.str("Material Model").unwrap(), Some(model));
    }
}
