# An N³ PdQuickGrid cube of PMB glass, horizon 3.03 cells, Critical Stretch, 10 steps;
# tests/setup.rs prepends `#{N = …}`.
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: {N}.0e-3
      Y Length: {N}.0e-3
      Z Length: {N}.0e-3
      Number Points X: {N}
      Number Points Y: {N}
      Number Points Z: {N}
  Materials:
    Glass:
      Material Model: "Elastic Bond Based"
      Density: 2440.0
      Bulk Modulus: 48.0e9
  Damage Models:
    Brittle:
      Damage Model: "Critical Stretch"
      Critical Stretch: 0.02
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Glass"
      Damage Model: "Brittle"
      Horizon: 3.03e-3
  Boundary Conditions:
    Kick:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "10.0*x"
  Solver:
    Final Time: 1.05e-6
    Verlet:
      Fixed dt: 1.0e-7
