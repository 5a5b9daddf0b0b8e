#!/usr/bin/env python3
"""Cook's membrane in CalculiX: the independent reference of tests/fem/test_fem_cook.cpp.

The same mesh as the test's: the bilinear (transfinite) map of an n x n grid onto the quadrangle
(0,0), (48,44), (48,60), (0,44), 8-node serendipity elements (mid-side nodes at the mid-points
of the straight edges), left edge clamped, a uniform vertical traction 1/16 on the right edge
(total 1) as consistent nodal loads (L/6, 2L/3, L/6 per edge of length L), E = 1, nu = 1/3,
thickness 1. Element CPE8R (plane strain) / CPS8R (plane stress): 2 x 2 Gauss points, as
libfem's Q8; CPE4 (plane strain, 2 x 2 Gauss points, as libfem's Q4; loads L/2, L/2). CalculiX expands CPS8R into a 3D slab of the section's thickness, which is plane
stress only as the slab gets thin: the plane-stress runs use a thickness of 1e-4 with the loads
scaled by it (the displacements are then those per unit thickness; 1e-3 and 1e-4 agree to the
7 digits CalculiX prints). Prints the vertical displacement of the tip (48, 60).

  python3 bench/calculix/cook_ccx.py [--ccx ccx] [--keep DIR] N [N ...]
Needs CalculiX (apt-get install calculix-ccx); the test does not.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

CORNERS = [(0.0, 0.0), (48.0, 44.0), (48.0, 60.0), (0.0, 44.0)]


def point(s, t):
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = CORNERS
    return ((1 - s) * (1 - t) * x0 + s * (1 - t) * x1 + s * t * x2 + (1 - s) * t * x3,
            (1 - s) * (1 - t) * y0 + s * (1 - t) * y1 + s * t * y2 + (1 - s) * t * y3)


def write_input(path, n, element):
    thickness = 1e-4 if element.startswith("CPS") else 1.0
    m = 2 * n  # half-grid: corners at even (i, j), mid-sides where one index is odd
    linear = element == "CPE4"
    ids = {}
    lines = ["*HEADING", f"Cook membrane {n}x{n} {element}", "*NODE"]
    for j in range(m + 1):
        for i in range(m + 1):
            if (i % 2 and j % 2) or (linear and (i % 2 or j % 2)):
                continue  # no centre node (serendipity); corners only for CPE4
            ids[(i, j)] = len(ids) + 1
            x, y = point(i / m, j / m)
            lines.append(f"{ids[(i, j)]}, {x:.15g}, {y:.15g}, 0.0")
    lines.append(f"*ELEMENT, TYPE={element}, ELSET=EALL")
    e = 0
    for j in range(0, m, 2):
        for i in range(0, m, 2):
            e += 1
            c = [(i, j), (i + 2, j), (i + 2, j + 2), (i, j + 2),
                 (i + 1, j), (i + 2, j + 1), (i + 1, j + 2), (i, j + 1)]
            if element == "CPE4":
                c = c[:4]
            lines.append(f"{e}, " + ", ".join(str(ids[k]) for k in c))
    lines.append("*NSET, NSET=CLAMPED")
    lines += [str(ids[(0, j)]) for j in range(m + 1) if (0, j) in ids]
    lines.append("*NSET, NSET=TIP")
    lines.append(str(ids[(m, m)]))
    lines += ["*MATERIAL, NAME=EL", "*ELASTIC", "1.0, 0.3333333333333333",
              "*SOLID SECTION, ELSET=EALL, MATERIAL=EL", repr(thickness),
              "*BOUNDARY", "CLAMPED, 1, 2", "*STEP", "*STATIC", "*CLOAD"]
    edge = 16.0 / n  # the right edge is straight and evenly divided
    load = {}
    for j in range(0, m, 2):
        weights = ((j, 1 / 2), (j + 2, 1 / 2)) if linear else ((j, 1 / 6), (j + 1, 2 / 3), (j + 2, 1 / 6))
        for k, w in weights:
            load[k] = load.get(k, 0.0) + w * edge / 16.0 * thickness
    lines += [f"{ids[(m, k)]}, 2, {f:.14g}" for k, f in sorted(load.items())]
    lines += ["*NODE PRINT, NSET=TIP", "U", "*END STEP"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def tip_displacement(ccx, n, element, folder):
    job = os.path.join(folder, f"cook_{element.lower()}_{n}")
    write_input(job + ".inp", n, element)
    subprocess.run([ccx, "-i", os.path.basename(job)], cwd=folder, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(job + ".dat") as f:
        text = f.read()
    rows = re.findall(r"^\s*\d+\s+(\S+)\s+(\S+)\s+(\S+)\s*$", text, re.M)
    if len(rows) != 1:
        sys.exit(f"{job}.dat: expected one displacement row for the tip, found {len(rows)}")
    return float(rows[0][1])


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("n", type=int, nargs="+")
    p.add_argument("--ccx", default="ccx")
    p.add_argument("--keep", help="write the CalculiX files here (kept)")
    a = p.parse_args()
    folder = a.keep or tempfile.mkdtemp(prefix="cook_ccx_")
    os.makedirs(folder, exist_ok=True)
    for element in ("CPE8R", "CPE4", "CPS8R"):
        for n in a.n:
            print(f"{element} {n}x{n} tip_uy {tip_displacement(a.ccx, n, element, folder):.10g}")


if __name__ == "__main__":
    main()
