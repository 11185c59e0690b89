# tests/nox_options.rs: after upstream Peridigm's regression deck
# test/regression/Compression_NLCGQS_3x2x2 (written here from its XML, with today's 1-based
# node numbers): a 3x2x2 elastic block compressed by 0.1 in x over 20 load steps by
# NOXQuasiStatic with NOX's nonlinear conjugate-gradient direction (Fletcher-Reeves, restart
# every 15, preconditioned by 15 AztecOO GMRES iterations) and NonlinearCG line search, every
# NOX list the deck passes on (Printing, an unused More'-Thuente sublist, AztecOO linear solver
# details, Solver Options) included. It is the Compression_QS_3x2x2 problem solved another way.
Peridigm:
  Verbose: false
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      Type: "PdQuickGrid"
      X Origin: -1.5
      Y Origin: -1.0
      Z Origin: -1.0
      X Length: 3.0
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 3
      Number Points Y: 2
      Number Points Z: 2
  Materials:
    My Elastic Material:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    My Group of Blocks:
      Block Names: "block_1"
      Material: "My Elastic Material"
      Horizon: 1.75
  Boundary Conditions:
    Min X Node Set: "1 4 7 10"
    Max X Node Set: "3 6 9 12"
    Y Axis Node Set: "1 4"
    Z Axis Node Set: "1 7"
    Prescribed Displacement Min X Face:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "0.0"
    Prescribed Displacement Max X Face:
      Type: "Prescribed Displacement"
      Node Set: "Max X Node Set"
      Coordinate: "x"
      Value: "-0.1*t/0.00005"
    Prescribed Displacement Y Axis:
      Type: "Prescribed Displacement"
      Node Set: "Y Axis Node Set"
      Coordinate: "z"
      Value: "0.0"
    Prescribed Displacement Z Axis:
      Type: "Prescribed Displacement"
      Node Set: "Z Axis Node Set"
      Coordinate: "y"
      Value: "0.0"
  Solver:
    Verbose: true
    Initial Time: 0.0
    Final Time: 5.0e-5
    NOXQuasiStatic:
      Nonlinear Solver: "Line Search Based"
      Number of Load Steps: 20
      Max Solver Iterations: 50
      Printing:
        Output Precision: 20
        Output Processor: 0
      Line Search:
        Method: "NonlinearCG"
        More'-Thuente:
          Sufficient Decrease: 1.0e-4
          Curvature Condition: 0.1
          Interval Width: 1.0e-20
          Minimum Step: 1.0e-20
          Maximum Step: 1.0
          Max Iters: 1000
          Default Step: 1.0e-10
      Direction:
        Method: "NonlinearCG"
        Nonlinear CG:
          Restart Frequency: 15
          Precondition: "On"
          Orthogonalize: "Fletcher-Reeves"
          Linear Solver:
            Aztec Solver: "GMRES"
            Preconditioner: "AztecOO"
            AztecOO Preconditioner Iterations: 15
            Max Iterations: 40
            Preconditioner Reuse Policy: "Recompute"
            Preconditioner Operator: "Use Jacobian"
            Zero Initial Guess: false
            Compute Scaling Manually: true
            Output Solver Details: true
            Throw Error on Prec Failure: true
            Aztec Preconditioner: "Jacobi"
            Overlap: 0
            Graph Fill: 0
            RCM Reordering: "Enabled"
            Orthogonalization: "Classical"
            Size of Krylov Subspace: 300
            Convergence Test: "r0"
            Output Frequency: 0
            Max Age Of Prec: 1
      Solver Options:
        Status Test Check Type: "Complete"
  Output:
    Output File Type: "ExodusII"
    Output Format: "BINARY"
    Output Filename: "Compression_NLCGQS_3x2x2"
    Output Frequency: 1
    Parallel Write: true
    Output Variables:
      Displacement: true
      Velocity: true
      Element_Id: true
      Proc_Num: true
      Dilatation: true
      Force_Density: true
      Weighted_Volume: true
      Nonlinear_Solver_Iterations: true
