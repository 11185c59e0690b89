# A steel bar (40 x 5 x 5 mm) struck at its left end: the left face starts at 10 m/s and the
# compression wave runs along the bar at the P-wave speed sqrt((K + 4G/3)/rho) ~ 5.9 km/s.
# Linear peridynamic solid (Elastic), PdQuickGrid points, spherical families of 3.015 spacings.
# Open bar_impact.e in ParaView and colour by DisplacementX or Dilatation.
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: -0.0025
      Z Origin: -0.0025
      X Length: 0.040
      Y Length: 0.005
      Z Length: 0.005
      Number Points X: 40
      Number Points Y: 5
      Number Points Z: 5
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
      Horizon: 0.003015
  Boundary Conditions:
    Struck Face Node Set: "1 41 81 121 161 201 241 281 321 361 401 441 481 521 561 601 641 681 721 761 801 841 881 921 961"
    Strike:
      Type: "Initial Velocity"
      Node Set: "Struck Face Node Set"
      Coordinate: "x"
      Value: "10.0"
  Solver:
    Initial Time: 0.0
    Final Time: 1.0e-5
    Verlet:
      Safety Factor: 0.8
  Output:
    Output File Type: "ExodusII"
    Output Filename: "bar_impact"
    Output Frequency: 10
    Output Variables:
      Displacement: true
      Velocity: true
      Force_Density: true
      Dilatation: true
      Stored_Elastic_Energy: true
      Element_Id: true
      Global_Kinetic_Energy: true
      Global_Strain_Energy: true
