//! DLR fork's Text File columns (PeriHub/Peridigm `Peridigm_TextFileDiscretization.cpp`):
//! `x y z block volume [time] [αx αy αz]`. A 9-column mesh's point times and angles must come
//! back unchanged as `Point_Time` and `Local_AnglesX/Y/Z`, and `Orientations` as R e_x.
//! The mesh is a 3×3×3 unit lattice of `Linear Elastic Correspondence` points rotated about z,
//! so the run also exercises the model that reads the angles (at rest: every force is 0).
#[path = "common/forces.rs"]
mod forces;

use std::path::Path;

use peridigm::exodus::read_exodus;
use peridigm::run::Simulation;

const DECK: &str = r#"Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "mesh.txt"
  Materials:
    Ply:
      Material Model: "Linear Elastic Correspondence"
      Density: 1.0
      Young's Modulus: 10.0
      Poisson's Ratio: 0.3
      Material Symmetry: "Anisotropic"
      C11: 150.0
      C12: 4.0
      C13: 4.0
      C22: 12.0
      C23: 5.0
      C33: 12.0
      C44: 3.5
      C55: 5.0
      C66: 5.0
      Stabilizaton Type: "Global Stiffness"
      Hourglass Coefficient: 1.0
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Ply"
      Horizon: 1.75
  Solver:
    Final Time: 0.02
    Verlet:
      Fixed dt: 0.01
  Output:
    Output Filename: "cols"
    Output Frequency: 1
    Output Variables:
      Point_Time: true
      Local_Angles: true
      Orientations: true
      Force_Density: true
"#;

fn mesh() -> (String, Vec<(f64, [f64; 3])>) {
    let mut s = String::from("# x y z block volume time ax ay az\n");
    let mut extras = Vec::new();
    let mut n = 0;
    for z in 0..3 {
        for y in 0..3 {
            for x in 0..3 {
                let time = 0.125 * n as f64;
                let angles = [0.0, 15.0 * (n % 3) as f64, 30.0 + n as f64];
                s.push_str(&format!(
                    "{x}.0 {y}.0 {z}.0 1 1.0 {time} {} {} {}\n",
                    angles[0], angles[1], angles[2]
                ));
                extras.push((time, angles));
                n += 1;
            }
        }
    }
    (s, extras)
}

#[test]
fn a_nine_column_text_file_writes_its_point_times_and_angles_back() {
    let dir = tempfile::tempdir().unwrap();
    let (text, extras) = mesh();
    std::fs::write(dir.path().join("mesh.txt"), text).unwrap();
    let deck = peridigm::deck::parse_yaml(DECK, Path::new("cols.yaml")).unwrap();
    let mut sim = Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let e = read_exodus(&dir.path().join("cols.e")).unwrap();
    let last = e.num_steps() - 1;
    let k = e
        .element_var_names
        .iter()
        .position(|n| n == "Point_Time")
        .expect("Point_Time is written");
    let times: Vec<f64> = e
        .element_var(last, k)
        .into_iter()
        .map(|v| v.unwrap())
        .collect();
    let nodal = |name: &str| {
        let k = e
            .nodal_var_names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("{name} in {:?}", e.nodal_var_names));
        e.nodal_var(last, k)
    };
    let (ax, ay, az) = (
        nodal("Local_AnglesX"),
        nodal("Local_AnglesY"),
        nodal("Local_AnglesZ"),
    );
    let (ox, oy) = (nodal("OrientationsX"), nodal("OrientationsY"));
    for (i, (time, angles)) in extras.iter().enumerate() {
        assert_eq!(times[i], *time, "point {}", i + 1);
        assert_eq!([ax[i], ay[i], az[i]], *angles, "point {}", i + 1);
        // R e_x of R_x(0) R_y(β) R_z(γ) = (cos β cos γ, sin γ, −sin β cos γ).
        let (b, g) = (angles[1].to_radians(), angles[2].to_radians());
        assert!((ox[i] - b.cos() * g.cos()).abs() < 1e-14);
        assert!((oy[i] - g.sin()).abs() < 1e-14);
    }
    // At rest nothing deforms: the rotated stiffness gives no force.
    for c in ["Force_DensityX", "Force_DensityY", "Force_DensityZ"] {
        assert!(nodal(c).iter().all(|f| f.abs() < 1e-12), "{c}");
    }
}

#[test]
fn a_mesh_line_of_seven_numbers_is_rejected_as_the_fork_rejects_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.txt"), "0 0 0 1 1 0.5 7\n").unwrap();
    let deck = peridigm::deck::parse_yaml(DECK, Path::new("cols.yaml")).unwrap();
    let err = match Simulation::prepare(&deck, dir.path(), dir.path()) {
        Ok(_) => panic!("a 7-column line must be rejected"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("found 7 field(s)"), "{err}");
}

#[test]
fn anisotropic_elastic_bond_associated_correspondence_runs_on_the_angles() {
    // The fork's bond-associated model with the same stiffness reads the same angles; at rest
    // no bond deforms, so every force is 0. `Stabilizaton Type`, which its base class never
    // reads, is accepted with a warning.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.txt"), mesh().0).unwrap();
    let deck = DECK.replace(
        "\"Linear Elastic Correspondence\"",
        "\"Anisotropic Elastic Bond Associated Correspondence\"",
    );
    let deck = peridigm::deck::parse_yaml(&deck, Path::new("cols.yaml")).unwrap();
    let mut sim = Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    assert!(
        sim.warnings()
            .iter()
            .chain(sim.notes())
            .any(|w| w.contains("`Stabilizaton Type` has no effect")),
        "{:?}",
        sim.warnings()
    );
    sim.run(&mut |_| {}).unwrap();
    let e = read_exodus(&dir.path().join("cols.e")).unwrap();
    let last = e.num_steps() - 1;
    for c in ["Force_DensityX", "Force_DensityY", "Force_DensityZ"] {
        let k = e.nodal_var_names.iter().position(|n| n == c).unwrap();
        assert!(e.nodal_var(last, k).iter().all(|f| f.abs() < 1e-12), "{c}");
    }
}

/// Force_Density after one step of the lattice with the initial displacement
/// u_x = 1e-3 x y z (non-uniform, so η − F ξ ≠ 0) under `Stabilizaton Type` `stab` with
/// coefficient `c_hg`.
fn stabilized_forces(stab: &str, c_hg: f64) -> Vec<[f64; 3]> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.txt"), mesh().0).unwrap();
    let deck = DECK
        .replace("\"Global Stiffness\"", &format!("\"{stab}\""))
        .replace("Hourglass Coefficient: 1.0", &format!("Hourglass Coefficient: {c_hg:?}"))
        .replace(
            "  Solver:",
            "  Boundary Conditions:\n    Push:\n      Type: \"Initial Displacement\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: \"0.001*x*y*z\"\n  Solver:",
        )
        .replace("Final Time: 0.02", "Final Time: 0.01");
    let deck = peridigm::deck::parse_yaml(&deck, Path::new("cols.yaml")).unwrap();
    let mut sim = Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let e = read_exodus(&dir.path().join("cols.e")).unwrap();
    forces::last_force_densities(&e)
}

#[test]
fn each_stabilization_of_the_fork_adds_balanced_bond_forces() {
    let plain = stabilized_forces("Global Stiffness", 0.0);
    let scale = plain.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0);
    for stab in ["Global Stiffness", "State Based", "Bond Based"] {
        let f = stabilized_forces(stab, 1.0);
        // Pairwise forces: the total (unit volumes) vanishes.
        for c in 0..3 {
            let total: f64 = f.iter().map(|v| v[c]).sum();
            assert!(
                total.abs() < 1e-12 * scale * f.len() as f64,
                "{stab} {c}: {total}"
            );
        }
        let change = f
            .iter()
            .zip(&plain)
            .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
            .fold(0.0f64, f64::max);
        assert!(
            change > 1e-3 * scale,
            "{stab} changes the forces by {change} of {scale}"
        );
    }
}

#[test]
fn an_hourglass_coefficient_without_a_stabilization_type_runs_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.txt"), mesh().0).unwrap();
    let deck = DECK.replace("      Stabilizaton Type: \"Global Stiffness\"\n", "");
    std::fs::write(dir.path().join("deck.yaml"), deck).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let line = stderr
        .lines()
        .find(|l| l.starts_with("warning: ") && l.contains("Stabilizaton Type"))
        .unwrap_or_else(|| panic!("no warning in {stderr}"));
    assert!(line.contains("deck.yaml:"), "{line}");
}
