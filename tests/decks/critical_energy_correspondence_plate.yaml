# tests/mpi_fork_models.rs: the DLR fork's Critical Energy Correspondence on several ranks.
# A 24 x 12 x 2 plate of unit cells (576 points, horizon 3.015) of Elastic Correspondence
# with a notch of 8 cells on the plane y = 0 from the left edge; its bottom and top three rows
# are pulled apart at 0.002 per unit time, so bonds break from the notch tip (step 15 of 120)
# and the crack runs along x across the ranks' cut (x = 0 on 2 ranks). The test adds
# Stable Bond Difference, Detached Nodes Check and Plastic to the damage entry.
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: -12.0
      Y Origin: -6.0
      Z Origin: -1.0
      X Length: 24.0
      Y Length: 12.0
      Z Length: 2.0
      Number Points X: 24
      Number Points Y: 12
      Number Points Z: 2
    Bond Filters:
      Notch:
        Type: "Rectangular_Plane"
        Normal_X: 0.0
        Normal_Y: 1.0
        Normal_Z: 0.0
        Lower_Left_Corner_X: -13.0
        Lower_Left_Corner_Y: 0.0
        Lower_Left_Corner_Z: -2.0
        Bottom_Unit_Vector_X: 1.0
        Bottom_Unit_Vector_Y: 0.0
        Bottom_Unit_Vector_Z: 0.0
        Bottom_Length: 9.0
        Side_Length: 4.0
  Materials:
    Solid:
      Material Model: "Elastic Correspondence"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
      Hourglass Coefficient: 0.02
  Damage Models:
    Energy:
      Damage Model: "Critical Energy Correspondence"
      Critical Energy: 1.0e-4
      Hourglass Coefficient: 0.02
  Blocks:
    Plate:
      Block Names: "block_1"
      Material: "Solid"
      Damage Model: "Energy"
      Horizon: 3.015
  Boundary Conditions:
    Bottom Node Set: "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 289 290 291 292 293 294 295 296 297 298 299 300 301 302 303 304 305 306 307 308 309 310 311 312 313 314 315 316 317 318 319 320 321 322 323 324 325 326 327 328 329 330 331 332 333 334 335 336 337 338 339 340 341 342 343 344 345 346 347 348 349 350 351 352 353 354 355 356 357 358 359 360"
    Top Node Set: "217 218 219 220 221 222 223 224 225 226 227 228 229 230 231 232 233 234 235 236 237 238 239 240 241 242 243 244 245 246 247 248 249 250 251 252 253 254 255 256 257 258 259 260 261 262 263 264 265 266 267 268 269 270 271 272 273 274 275 276 277 278 279 280 281 282 283 284 285 286 287 288 505 506 507 508 509 510 511 512 513 514 515 516 517 518 519 520 521 522 523 524 525 526 527 528 529 530 531 532 533 534 535 536 537 538 539 540 541 542 543 544 545 546 547 548 549 550 551 552 553 554 555 556 557 558 559 560 561 562 563 564 565 566 567 568 569 570 571 572 573 574 575 576"
    Pull Down:
      Type: "Prescribed Displacement"
      Node Set: "Bottom Node Set"
      Coordinate: "y"
      Value: "-0.002*t"
    Pull Up:
      Type: "Prescribed Displacement"
      Node Set: "Top Node Set"
      Coordinate: "y"
      Value: "0.002*t"
  Solver:
    Initial Time: 0.0
    Final Time: 60.0
    Verlet:
      Fixed dt: 0.5
  Output:
    Output Filename: "plate"
    Output Frequency: 5
    Output Variables:
      Displacement: true
      Velocity: true
      Force_Density: true
      Damage: true
      Bond_Damage_Diff: true
      Detached_Nodes: true
