# tests/physics.rs, lps_uniaxial_stretch_*: a homogeneous uniaxial stretch u_x = eps*x
# (eps = 1.0e-3) of an LPS (Elastic) block, evaluated once at the initial time (0 steps).
# 16x16x16 unit cells, horizon 3.015 cells (spherical): 64 points lie farther than two
# horizons from every face.
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      Type: "PdQuickGrid"
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 16.0
      Y Length: 16.0
      Z Length: 16.0
      Number Points X: 16
      Number Points Y: 16
      Number Points Z: 16
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    Block:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 3.015
  Boundary Conditions:
    Stretch X:
      Type: "Initial Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "1.0e-3*x"
  Solver:
    Initial Time: 0.0
    Final Time: 0.0
    Verlet:
      Fixed dt: 1.0e-5
  Output:
    Output Filename: "lps_uniaxial_stretch"
    Output Frequency: 1
    Output Variables:
      Force_Density: true
      Dilatation: true
      Weighted_Volume: true
      Stored_Elastic_Energy_Density: true
