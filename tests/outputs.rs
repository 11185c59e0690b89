//! Each output variable against its definition (spec §9.2, §10.2), on a 3×2×2 Elastic block with
//! an initial displacement field, read back from the Exodus file.
use peridigm::exodus::{ExodusFile, read_exodus};

const DECK: &str = r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 3.0
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 3
      Number Points Y: 2
      Number Points Z: 2
  Materials:
    M:
      Material Model: "Elastic"
      Density: 4.0
      Bulk Modulus: 10.0
      Shear Modulus: 5.0
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.75
  Boundary Conditions:
    Stretch:
      Type: "Initial Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "0.01*x*x"
  Solver:
    Final Time: 0.0
    Verlet:
      Fixed dt: 1.0e-3
  Output:
    Output Filename: "all"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Coordinates: true
      Model_Coordinates: true
      Force_Density: true
      Force: true
      Acceleration: true
      Volume: true
      Element_Id: true
      Block_Id: true
      Proc_Num: true
      Horizon: true
      Number_Of_Neighbors: true
      Radius: true
      Neighborhood_Volume: true
      Stored_Elastic_Energy: true
      Stored_Elastic_Energy_Density: true
"#;

fn output() -> ExodusFile {
    let dir = tempfile::tempdir().unwrap();
    let deck = peridigm::deck::parse_yaml(DECK, std::path::Path::new("outputs.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, dir.path(), dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    read_exodus(&dir.path().join("all.e")).unwrap()
}

fn nodal(f: &ExodusFile, name: &str) -> Vec<f64> {
    let k = f
        .nodal_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name}"));
    f.nodal_var(0, k)
}

fn element(f: &ExodusFile, name: &str) -> Vec<f64> {
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name}"));
    f.element_var(0, k)
        .into_iter()
        .map(|v| v.unwrap())
        .collect()
}

#[test]
fn output_variables_match_their_definitions() {
    let f = output();
    assert_eq!(
        f.times,
        vec![0.0],
        "Final Time = Initial Time: only the initial frame"
    );
    let n = f.coords.len();
    assert_eq!(n, 12);
    let (ux, x) = (nodal(&f, "DisplacementX"), nodal(&f, "Model_CoordinatesX"));
    let (cx, fx) = (nodal(&f, "CoordinatesX"), nodal(&f, "Force_DensityX"));
    let (force, acc) = (nodal(&f, "ForceX"), nodal(&f, "AccelerationX"));
    let volume = element(&f, "Volume");
    for i in 0..n {
        // Mesh coordinates are the reference positions (spec §10.2).
        assert_eq!(x[i], f.coords[i][0]);
        assert!((ux[i] - 0.01 * x[i] * x[i]).abs() < 1e-15);
        assert_eq!(cx[i], x[i] + ux[i]);
        // Force = f V, Acceleration = f/ρ (spec §9.2); unit cells, ρ = 4.
        assert_eq!(volume[i], 1.0);
        assert_eq!(force[i], fx[i] * volume[i]);
        assert_eq!(acc[i], fx[i] / 4.0);
    }
    // A non-uniform stretch loads the block: the force densities are not all zero but sum to
    // zero (internal forces are pairwise balanced, and all volumes are equal).
    assert!(fx.iter().any(|v| v.abs() > 1e-6));
    assert!(fx.iter().sum::<f64>().abs() < 1e-12);
    let ids = element(&f, "Element_Id");
    assert_eq!(ids, (1..=12).map(f64::from).collect::<Vec<_>>());
    assert_eq!(f.node_num_map, (1..=12).collect::<Vec<i64>>());
    assert!(element(&f, "Block_Id").iter().all(|&b| b == 1.0));
    assert!(element(&f, "Proc_Num").iter().all(|&p| p == 0.0));
    assert!(element(&f, "Horizon").iter().all(|&h| h == 1.75));
    // Spherical families keep |ξ|² − δ² < 0 (spec §1.1): count them directly from the mesh.
    let neighbors = element(&f, "Number_Of_Neighbors");
    for (i, &count) in neighbors.iter().enumerate() {
        let inside = (0..n)
            .filter(|&j| {
                let d2: f64 = (0..3)
                    .map(|c| (f.coords[j][c] - f.coords[i][c]).powi(2))
                    .sum();
                j != i && d2 - 1.75 * 1.75 < 0.0
            })
            .count();
        assert_eq!(count, inside as f64);
    }
    // The corner cell sees 3 faces, 3 edges and the far corner (√3 < 1.75).
    assert_eq!(neighbors[0], 7.0);
    let nv = element(&f, "Neighborhood_Volume");
    for i in 0..n {
        // V_i + Σ_j V_j with unit volumes (spec §9.2).
        assert_eq!(nv[i], 1.0 + neighbors[i]);
    }
    // Radius = (3V/4π)^(1/3).
    let r = element(&f, "Radius");
    assert!((r[0] - (3.0 / (4.0 * std::f64::consts::PI)).cbrt()).abs() < 1e-15);
    let (w, e) = (
        element(&f, "Stored_Elastic_Energy_Density"),
        element(&f, "Stored_Elastic_Energy"),
    );
    for i in 0..n {
        assert!(w[i] > 0.0);
        assert_eq!(e[i], w[i] * volume[i]);
    }
}

/// Several output lists at several frequencies across a QuasiStatic → Verlet → Implicit
/// sequence. As in Peridigm (`Peridigm_OutputManager_ExodusII.cpp`), every solver's initial
/// write and every step is one call c = 1, 2, … of every list's counter, which runs on across
/// the sequence, and a list writes call c when (c − 1) mod f = 0 and Initial Output Step ≤ c ≤
/// Final Output Step + 1. Calls: QuasiStatic 1 (t = 0) and 2–5 (0.25 … 1); Verlet 6 (its
/// initial write, t = 1) and 7–14 (1 + k/64); Implicit 15 (t = 1.125) and 16–17 (1.375,
/// 1.625). The times are binary fractions, so ⌊(t_f − t₀)/Δt⌋ counts the steps exactly.
/// `Compression_QS_Explicit_MultiFreqOutput_3x2x2` is this rule's gold.
#[test]
fn several_outputs_count_every_solvers_writes_in_one_sequence() {
    let mesh = DECK.split("  Boundary Conditions:").next().unwrap();
    let list = |name: &str, extra: &str| {
        format!(
            "  Output{name}:\n    Output Filename: \"{name}\"\n{extra}    Output Variables:\n      Displacement: true\n"
        )
    };
    let deck = format!(
        "{mesh}  Solver1:\n    Initial Time: 0.0\n    Final Time: 1.0\n    QuasiStatic:\n      Number of Load Steps: 4\n      Absolute Tolerance: 1.0e-10\n  Solver2:\n    Initial Time: 1.0\n    Final Time: 1.125\n    Verlet:\n      Fixed dt: 0.015625\n  Solver3:\n    Initial Time: 1.125\n    Final Time: 1.625\n    Implicit:\n      Fixed dt: 0.25\n{}{}{}{}",
        list("A", "    Output Frequency: 1\n    Final Output Step: 4\n"),
        list("B", "    Output Frequency: 5\n    Initial Output Step: 6\n"),
        list("C", "    Output Frequency: 4\n"),
        list(
            "D",
            "    Output Frequency: 1\n    Initial Output Step: 15\n"
        ),
    );
    let dir = tempfile::tempdir().unwrap();
    let parsed = peridigm::deck::parse_yaml(&deck, std::path::Path::new("seq.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&parsed, dir.path(), dir.path()).unwrap();
    sim.run(&mut |_| {}).unwrap();
    let expected: [(&str, &[f64]); 4] = [
        ("A", &[0.0, 0.25, 0.5, 0.75, 1.0]),
        ("B", &[1.0, 1.078125, 1.375]),
        ("C", &[0.0, 1.0, 1.046875, 1.109375, 1.625]),
        ("D", &[1.125, 1.375, 1.625]),
    ];
    for (name, times) in expected {
        let file = read_exodus(&dir.path().join(format!("{name}.e"))).unwrap();
        assert_eq!(file.times.len(), times.len(), "{name}: {:?}", file.times);
        for (got, want) in file.times.iter().zip(times) {
            assert!((got - want).abs() < 1e-12, "{name}: {:?}", file.times);
        }
    }
}
