#!/usr/bin/env python3
"""Writes the text mesh of Peridigm's fragmenting-cylinder example (examples/fragmenting_cylinder,
whose 4 MB `fragmenting_cylinder.txt` upstream makes with a script and does not ship here).

The geometry, as shared/peridigm-examples/README.md states it: a tube of height 0.100, outer
radius 0.025, inner radius 0.020; 5 cells through the wall (cell size 0.001), 141 around the mean
circumference (round(2*pi*0.0225/0.001)), 100 along the height: 70,500 points. Each point is the
centroid of its ring-sector cell (radial centroid of an annular sector of half-angle a:
2 sin a/(3a) * (ro^3 - ri^3)/(ro^2 - ri^2)), at angle (j+1/2)*2*pi/141 and height (k+1/2)*0.001,
with the cell's exact volume a*(ro^2 - ri^2)*dz, block 1; every coordinate is then perturbed by a
uniform random amount in +-1e-6 to break symmetry (fixed seed: the same file every time).

Usage: python3 fragmenting_cylinder_mesh.py OUT.txt   (one line "x y z block volume" a point,
the Text File discretization; the deck's node set file lists points 1..70500).
"""
import math
import random
import sys

HEIGHT, R_OUT, R_IN, CELL = 0.100, 0.025, 0.020, 0.001
N_R = round((R_OUT - R_IN) / CELL)  # 5
N_THETA = round(2.0 * math.pi * 0.5 * (R_OUT + R_IN) / CELL)  # 141
N_Z = round(HEIGHT / CELL)  # 100
PERTURBATION = 1.0e-6


def points(seed=0):
    rng = random.Random(seed)
    half = math.pi / N_THETA  # half-angle of one sector
    dr = (R_OUT - R_IN) / N_R
    dz = HEIGHT / N_Z
    rings = []
    for i in range(N_R):
        ri, ro = R_IN + i * dr, R_IN + (i + 1) * dr
        centroid = 2.0 * math.sin(half) / (3.0 * half) * (ro**3 - ri**3) / (ro**2 - ri**2)
        rings.append((centroid, half * (ro**2 - ri**2) * dz))
    for k in range(N_Z):
        z = (k + 0.5) * dz
        for j in range(N_THETA):
            theta = (j + 0.5) * 2.0 * half
            for r, volume in rings:
                x, y = r * math.cos(theta), r * math.sin(theta)
                jitter = [rng.uniform(-PERTURBATION, PERTURBATION) for _ in range(3)]
                yield x + jitter[0], y + jitter[1], z + jitter[2], volume


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    n = 0
    with open(sys.argv[1], "w") as out:
        out.write("# x y z block volume\n")
        for x, y, z, v in points():
            out.write(f"{x:.10e} {y:.10e} {z:.10e} 1 {v:.10e}\n")
            n += 1
    total = sum(v for *_, v in points())
    exact = math.pi * (R_OUT**2 - R_IN**2) * HEIGHT
    print(f"{sys.argv[1]}: {n} points, volume {total:.6e} (tube {exact:.6e})")


if __name__ == "__main__":
    main()
