# tests/physics.rs, pmb_energy_*: a free PMB (Elastic Bond Based) block set in motion by a
# smooth initial velocity v_x = V0 sin(pi (x - 6)/12) (no net momentum, V0 = 1 m/s) and a smooth
# shear displacement u_y = A exp(-((x - 6)^2 + (z - 6)^2)/9) (A = 1.0e-4 m), then 10,000
# Verlet steps of 4.0e-6 s (Final Time = 10,000.5 steps, so that N = floor(10,000.5) = 10,000).
# 12 x 12 x 12 unit cells, horizon 1.5 cells (spherical, 18 neighbours).
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      Type: "PdQuickGrid"
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 12.0
      Y Length: 12.0
      Z Length: 12.0
      Number Points X: 12
      Number Points Y: 12
      Number Points Z: 12
  Materials:
    Steel:
      Material Model: "Elastic Bond Based"
      Density: 7800.0
      Bulk Modulus: 130.0e9
  Blocks:
    Block:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.5
  Boundary Conditions:
    Velocity X:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "1.0*sin(3.141592653589793*(x-6.0)/12.0)"
    Shear Y:
      Type: "Initial Displacement"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "1.0e-4*exp(-(((x-6.0)^2+(z-6.0)^2)/9.0))"
  Solver:
    Initial Time: 0.0
    Final Time: 0.040002
    Verlet:
      Fixed dt: 4.0e-6
  Output:
    Output Filename: "pmb_energy"
    Output Frequency: 100
    Output Variables:
      Velocity: true
      Volume: true
      Displacement: true
