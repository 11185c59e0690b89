//! Shared lattice builders for the benches.
use peridigm::run::Simulation;

/// A PdQuickGrid cube of `n`³ unit cells, horizon 3.015 cells (spherical), with the given
/// material list (YAML, indented for the `Materials` map) and a small initial velocity field so
/// bonds are stretched.
pub fn cube(n: usize, material: &str) -> Simulation {
    let deck = format!(
        r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {n}.0
      Y Length: {n}.0
      Z Length: {n}.0
      Number Points X: {n}
      Number Points Y: {n}
      Number Points Z: {n}
  Materials:
    Bench Material:
{material}
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Bench Material"
      Horizon: 3.015
  Boundary Conditions:
    Kick:
      Type: "Initial Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "0.001"
  Solver:
    Final Time: 1.0
    Verlet:
      Fixed dt: 1.0e-5
"#
    );
    let deck = peridigm::deck::parse_yaml(&deck, std::path::Path::new("bench.yaml"))
        .expect("bench deck parses");
    Simulation::prepare(&deck, std::path::Path::new("."), std::path::Path::new("."))
        .expect("bench deck builds")
}

/// `Elastic` (LPS) with steel-like constants.
pub const ELASTIC: &str = r#"      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9"#;

/// `Elastic Bond Based` (PMB) with the same bulk modulus.
pub const BOND_BASED: &str = r#"      Material Model: "Elastic Bond Based"
      Density: 7800.0
      Bulk Modulus: 130.0e9"#;

/// `Elastic Correspondence` with the same constants and hourglass coefficient 0.02.
pub const ELASTIC_CORRESPONDENCE: &str = r#"      Material Model: "Elastic Correspondence"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Hourglass Coefficient: 0.02"#;
