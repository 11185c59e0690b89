# tests/physics.rs, lps_plane_wave_*: a smooth right-going longitudinal pulse in an LPS
# (Elastic) block. 56 x 41 x 41 unit cells, horizon 1.5 cells (spherical, 18 neighbours).
# u_x(x, 0) = A g(x), v_x(x, 0) = -c_p A g'(x) with g = exp(-((x - x0)/w)^2), A = 1.0e-4,
# x0 = 20, w = 6 (the 1/e wavenumber 2/w has wavelength pi*w = 18.8 cells = 12.6 horizons),
# c_p = sqrt((K + 4G/3)/rho). RTC's unary minus binds tighter than ^, hence -((...)^2).
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      Type: "PdQuickGrid"
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 56.0
      Y Length: 41.0
      Z Length: 41.0
      Number Points X: 56
      Number Points Y: 41
      Number Points Z: 41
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
      Horizon: 1.5
  Boundary Conditions:
    Pulse Displacement:
      Type: "Initial Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "1.0e-4*exp(-(((x-20.0)/6.0)^2))"
    Pulse Velocity:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "sqrt((130.0e9+4.0*78.0e9/3.0)/7800.0)*1.0e-4*2.0*(x-20.0)/36.0*exp(-(((x-20.0)/6.0)^2))"
  Solver:
    Initial Time: 0.0
    Final Time: 3.2e-3
    Verlet:
      Safety Factor: 0.5
  Output:
    Output Filename: "lps_plane_wave"
    Output Frequency: 2
    Output Variables:
      Displacement: true
