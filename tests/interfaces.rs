//! `Construct Interfaces` (Peridigm `Peridigm_ExodusDiscretization.cpp::constructInterfaceData`,
//! `Peridigm_InterfaceData.cpp`): the faces against the gold of the Interfaces regression case
//! beyond what its `.comp` checks (connectivity, element order, numbering), and the apertures
//! against the closed form of a uniform expansion.
mod common;

use std::path::Path;
use std::process::Command;

use peridigm::exodus::read_exodus;

/// The shared deck run in a fresh folder: the interfaces file holds the gold's faces, in the
/// gold's order, block by block, and its apertures (no load: all 0) at the gold's two times.
#[test]
fn interfaces_file_is_the_gold_face_by_face() {
    let Some(case) = common::case("Interfaces") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(case.join("Interfaces.g"), dir.path().join("Interfaces.g")).unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg(case.join("Interfaces.xml"))
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(status.status.success(), "{status:?}");
    assert!(dir.path().join("output.e").is_file());
    let ours = read_exodus(&dir.path().join("Interfaces.e")).unwrap();
    let gold = read_exodus(&case.join("Interfaces_gold.e")).unwrap();
    assert_eq!(ours.node_num_map, gold.node_num_map);
    assert_eq!(ours.elem_num_map, gold.elem_num_map);
    assert_eq!(ours.blocks.len(), 2);
    for (a, b) in ours.blocks.iter().zip(&gold.blocks) {
        assert_eq!(
            (a.id, &a.elem_type, a.num_elems, a.nodes_per_elem),
            (b.id, &b.elem_type, b.num_elems, b.nodes_per_elem)
        );
        assert_eq!(a.connectivity, b.connectivity, "block {}", a.id);
    }
    // Coordinates as floats, exactly the gold's.
    assert_eq!(ours.coords, gold.coords);
    assert_eq!(ours.times, gold.times);
    assert_eq!(ours.element_var_names, ["interface_aperture"]);
    for step in 0..2 {
        assert_eq!(ours.element_var(step, 0), gold.element_var(step, 0));
    }
}

/// A uniform expansion v = a x starting from rest in the reference state: the first Verlet
/// step has no internal force, so after it every centroid distance is (1 + a dt) times the
/// reference one and each aperture is a dt |ΔX|. Peridigm writes the apertures of the
/// previous frame: frames 1 and 2 hold 0, frame 3 the expansion of step 1. The hexes of the
/// mesh are 2.5 apart, so every quad's aperture is 2.5 a dt.
#[test]
fn apertures_lag_one_frame_and_measure_a_uniform_expansion() {
    let Some(case) = common::case("Interfaces") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(case.join("Interfaces.g"), dir.path().join("Interfaces.g")).unwrap();
    let (a, dt) = (0.1, 0.001);
    let kick = |c: &str| {
        format!(
            "    Kick {c}:\n      Type: \"Initial Velocity\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"{c}\"\n      Value: \"{a}*{c}\"\n"
        )
    };
    let text = format!(
        r#"Peridigm:
  Discretization:
    Type: "Exodus"
    Input Mesh File: "Interfaces.g"
    Construct Interfaces: true
  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 66.667e3
      Shear Modulus: 40.0e3
  Blocks:
    B:
      Block Names: "block_1 block_2"
      Material: "M"
      Horizon: 5.0
  Boundary Conditions:
{}{}{}  Solver:
    Initial Time: 0.0
    Final Time: {}
    Verlet:
      Fixed dt: {dt}
  Output:
    Output Filename: "run"
    Output Frequency: 1
    Output Variables:
      Displacement: true
"#,
        kick("x"),
        kick("y"),
        kick("z"),
        2.0 * dt
    );
    let deck = peridigm::deck::parse_yaml(&text, Path::new("expansion.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let f = read_exodus(&dir.path().join("Interfaces.e")).unwrap();
    assert_eq!(f.times.len(), 3);
    let quads = f.blocks[0].num_elems;
    assert_eq!(quads, 144);
    for step in 0..2 {
        assert!(f.element_var(step, 0).iter().all(|v| *v == Some(0.0)));
    }
    let third: Vec<f64> = f
        .element_var(2, 0)
        .into_iter()
        .map(Option::unwrap)
        .collect();
    let expected = 2.5 * a * dt;
    for (k, v) in third[..quads].iter().enumerate() {
        // Written as floats, as Peridigm writes them; |ΔX| = 2.5 to rounding of the mesh.
        assert!(
            (v - expected).abs() <= 1e-6 * expected,
            "quad {k}: {v} vs {expected}"
        );
    }
    // The triangles' centroids are closer than the horizon, and the expansion stretches them.
    let triangles = &third[quads..];
    assert_eq!(triangles.len(), 116);
    assert!(triangles.iter().all(|&v| v > 0.0 && v <= 5.0 * a * dt));
}

/// Only Peridigm's Exodus discretization reads `Construct Interfaces`: elsewhere the run goes
/// on without an interfaces file, with a warning naming the deck line.
#[test]
fn other_discretizations_ignore_it_with_a_warning() {
    let text = r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    Construct Interfaces: true
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 3.0
      Y Length: 1.0
      Z Length: 1.0
      Number Points X: 3
      Number Points Y: 1
      Number Points Z: 1
  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 1.0
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.5
  Solver:
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 1
      Absolute Tolerance: 1.0
  Output:
    Output Filename: "run"
    Output Variables:
      Displacement: true
"#;
    let dir = tempfile::tempdir().unwrap();
    let deck = peridigm::deck::parse_yaml(text, Path::new("grid.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    let warned: Vec<&String> = sim
        .warnings()
        .iter()
        .filter(|w| w.contains("Construct Interfaces"))
        .collect();
    assert_eq!(warned.len(), 1, "{:?}", sim.warnings());
    assert!(warned[0].contains("grid.yaml:4:"), "{}", warned[0]);
    sim.run(&mut |_| {}).unwrap();
    assert!(dir.path().join("run.e").is_file());
    assert!(!dir.path().join("Interfaces.e").exists());
}
