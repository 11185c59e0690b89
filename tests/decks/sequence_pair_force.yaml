# tests/pair_force.rs: a solver sequence (issue 27) whose Verlet solver takes the pair-force
# path while its QuasiStatic solver runs in Peridigm's order. 10 x 5 x 5 unit cells (250
# points), horizon 2.015 cells, LPS. The face x < 1 is held, the face x > 9 pulled along x and
# twisted; SOLVERS is replaced by the test (QuasiStatic then Verlet, or the reverse).
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      Type: "PdQuickGrid"
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 10.0
      Y Length: 5.0
      Z Length: 5.0
      Number Points X: 10
      Number Points Y: 5
      Number Points Z: 5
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
      Horizon: 2.015
  Boundary Conditions:
    Min X Node Set: "1 11 21 31 41 51 61 71 81 91 101 111 121 131 141 151 161 171 181 191 201 211 221 231 241"
    Max X Node Set: "10 20 30 40 50 60 70 80 90 100 110 120 130 140 150 160 170 180 190 200 210 220 230 240 250"
    Hold x:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.0"
    Hold y:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "y"
      Value: "0.0"
    Hold z:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "z"
      Value: "0.0"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "x"
      Value: "1.0e-3*t"
    Twist:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "y"
      Value: "2.0e-3*t*(z-2.5)"
SOLVERS
  Output:
    Output Filename: "sequence"
    Output Frequency: 5
    Output Variables:
      Displacement: true
      Velocity: true
      Force: true
      Dilatation: true
