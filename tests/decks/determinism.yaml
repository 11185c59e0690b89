# tests/determinism.rs: a deck that exercises every parallel kernel and breaks bonds, run on
# 1 and 2 threads. 24 x 12 x 12 unit cells (3456 points), horizon 3.015 cells (spherical), LPS
# with Critical Stretch 1.0e-3. The two halves are thrown apart at +-20 m/s: the tensile
# wave from the velocity jump has a strain of about 40/(2 c_p) = 3.7e-3 > 1.0e-3 and breaks
# bonds wherever it passes (about 60 % of the points end up damaged). The face x < 1 (node
# set: i = 0, node numbers 1 + 24 (j + 12 k)) is pulled by a prescribed displacement, the
# block swirls (v_z varies with y), and a body force varying in z and t pushes along y.
# Safety Factor 0.5 of the critical 1.744e-4 s gives 200 steps; output every 10 steps.
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      Type: "PdQuickGrid"
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 24.0
      Y Length: 12.0
      Z Length: 12.0
      Number Points X: 24
      Number Points Y: 12
      Number Points Z: 12
  Materials:
    Steel:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Damage Models:
    Brittle:
      Damage Model: "Critical Stretch"
      Critical Stretch: 1.0e-3
  Blocks:
    Block:
      Block Names: "block_1"
      Material: "Steel"
      Damage Model: "Brittle"
      Horizon: 3.015
  Boundary Conditions:
    Min X Node Set: "1 25 49 73 97 121 145 169 193 217 241 265 289 313 337 361 385 409 433 457 481 505 529 553 577 601 625 649 673 697 721 745 769 793 817 841 865 889 913 937 961 985 1009 1033 1057 1081 1105 1129 1153 1177 1201 1225 1249 1273 1297 1321 1345 1369 1393 1417 1441 1465 1489 1513 1537 1561 1585 1609 1633 1657 1681 1705 1729 1753 1777 1801 1825 1849 1873 1897 1921 1945 1969 1993 2017 2041 2065 2089 2113 2137 2161 2185 2209 2233 2257 2281 2305 2329 2353 2377 2401 2425 2449 2473 2497 2521 2545 2569 2593 2617 2641 2665 2689 2713 2737 2761 2785 2809 2833 2857 2881 2905 2929 2953 2977 3001 3025 3049 3073 3097 3121 3145 3169 3193 3217 3241 3265 3289 3313 3337 3361 3385 3409 3433"
    Pull Min X:
      Type: "Prescribed Displacement"
      Node Set: "Min X Node Set"
      Coordinate: "x"
      Value: "-0.1*t"
    Throw Apart:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "20.0*((x>12.0)-(x<12.0))"
    Swirl:
      Type: "Initial Velocity"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "0.5*sin(3.141592653589793*y/12.0)"
    Push Y:
      Type: "Body Force"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "1.0e5*cos(3.141592653589793*z/12.0)*(1.0+100.0*t)"
  Solver:
    Initial Time: 0.0
    Final Time: 1.75e-2
    Verlet:
      Safety Factor: 0.5
  Output:
    Output Filename: "determinism"
    Output Frequency: 10
    Output Variables:
      Displacement: true
      Velocity: true
      Acceleration: true
      Force: true
      Force_Density: true
      External_Force_Density: true
      Coordinates: true
      Model_Coordinates: true
      Volume: true
      Element_Id: true
      Block_Id: true
      Proc_Num: true
      Dilatation: true
      Weighted_Volume: true
      Damage: true
      Number_Of_Neighbors: true
      Horizon: true
      Stored_Elastic_Energy: true
      Stored_Elastic_Energy_Density: true
      Radius: true
      Neighborhood_Volume: true
