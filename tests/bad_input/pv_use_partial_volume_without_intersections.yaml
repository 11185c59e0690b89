# expect: Compute Element-Horizon Intersections: true
# expect: Peridigm stops here too
# line: 23
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 4.0
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 4
      Number Points Y: 2
      Number Points Z: 2
  Materials:
    Steel:
      Material Model: "Linear LPS Partial Volume"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
      Use Partial Volume: true
  Blocks:
    Bar:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Left Node Set: "1 5 9 13"
    Push:
      Type: "Initial Velocity"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "1.0"
  Solver:
    Final Time: 1.0e-5
    Verlet:
      Fixed dt: 1.0e-6
  Output:
    Output Filename: "bar"
    Output Frequency: 5
    Output Variables:
      Displacement: true
      Velocity: true
