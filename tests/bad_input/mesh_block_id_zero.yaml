# A stray block id 0 is block_0 (Peridigm's static_cast<int>), which no Blocks entry names:
# Peridigm stops too.
# expect: block_0 of the discretization has no entry in `Blocks`
# line: 15
Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "meshes/zero_block.txt"
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    Bar:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Left Node Set: "1"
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
