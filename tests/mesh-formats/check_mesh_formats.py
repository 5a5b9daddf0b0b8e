#!/usr/bin/python3
"""The same mesh in every MSH format that libfem accepts gives the same results.

  check_mesh_formats.py --gmsh GMSH --fem-run FEM_RUN --work DIR

One .geo (a Q8 block and a T6 block, two materials, boundary and point groups) is meshed by
fem-run itself (the reference) and exported by the gmsh binary as ASCII 4.1, binary 4.1,
ASCII 4.0, ASCII 2.2 and binary 2.2; fem-run then runs the same elastic compression on each.
Every export must give the reference's nodes (matched by position, as MSH 2.2 renumbers them),
its nodal displacements and its history.csv (reactions, mean displacements, Newton iterations)
to 1e-10 of their largest values: ASCII files round coordinates to 16 digits, so the results
agree to round-off, not bit for bit. MSH 1 (no physical names) and an unknown version must be
refused with exit 1 and a message naming the file. Prints one line per case, PASS at the end.
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

GEO = """// Two materials (a Q8 part and a T6 part) with boundary and point groups.
Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0}; Point(4) = {0, 1, 0};
Point(5) = {1, 2.2, 0}; Point(6) = {0, 2, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {3, 5}; Line(6) = {5, 6}; Line(7) = {6, 4};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {-3, 5, 6, 7}; Plane Surface(2) = {2};
Transfinite Curve{1, 2, 3, 4} = 4; Transfinite Surface{1}; Recombine Surface{1};
Mesh.CharacteristicLengthMax = 0.3;
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
Physical Curve("bottom") = {1};
Physical Curve("top") = {6};
Physical Point("corner") = {1};
Physical Surface("stiff") = {1};
Physical Surface("soft") = {2};
"""
SCENE = """mesh: {{file: {mesh}}}
kinematics: small
materials:
  stiff: {{law: linear_elastic, young: 10.0, poisson: 0.3}}
  soft: {{law: linear_elastic, young: 1.0, poisson: 0.25}}
stages:
  - name: load
    increments: 2
    displacements:
      - {{group: bottom, uy: 0}}
      - {{group: corner, ux: 0}}
      - {{group: top, uy: -0.02, ux: 0.005}}
"""
FORMATS = [("ascii 4.1", ["-format", "msh41"]), ("binary 4.1", ["-format", "msh41", "-bin"]),
           ("ascii 4.0", ["-format", "msh40"]), ("ascii 2.2", ["-format", "msh22"]),
           ("binary 2.2", ["-format", "msh22", "-bin"])]
TOLERANCE = 1e-10
failures = []


def report(ok, what, detail):
    print(f"{'ok  ' if ok else 'FAIL'} {what}: {detail}")
    if not ok:
        failures.append(f"{what}: {detail}")


def run_scene(fem_run, work, name, mesh):
    scene = os.path.join(work, f"{name}.yaml")
    with open(scene, "w") as f:
        f.write(SCENE.format(mesh=mesh))
    out = os.path.join(work, f"out-{name}")
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.run([fem_run, "--scene", scene, "--out", out, "--quiet"],
                       capture_output=True, text=True, timeout=120)
    return p, out


def read_results(out):
    with open(os.path.join(out, "history.csv"), newline="") as f:
        rows = list(csv.reader(f))
    history = (rows[0], np.array(rows[1:], float))
    with h5py.File(os.path.join(out, "results.h5"), "r") as h5:
        nodes = h5["mesh/nodes"][()]
        last = sorted(h5["increments"].keys())[-1]
        u = h5["increments"][last]["displacement"][()]
    order = np.lexsort((nodes[:, 1], nodes[:, 0]))  # nodes by position: numbering may differ
    return history, nodes[order], u[order]


def compare(name, ref, got):
    (ref_head, ref_h), ref_x, ref_u = ref
    (head, h), x, u = got
    if head != ref_head or h.shape != ref_h.shape:
        return report(False, name, f"history.csv columns {head} ({h.shape}), expected "
                                   f"{ref_head} ({ref_h.shape})")
    it = ref_head.index("newton_iterations")
    # Each column against its own scale (a reaction near 0 is round-off: the file's scale).
    scale = np.maximum(np.abs(ref_h).max(axis=0), 1e-3 * np.abs(ref_h).max())
    dh = (np.abs(h - ref_h) / scale).max()
    report(np.array_equal(h[:, it], ref_h[:, it]) and dh <= TOLERANCE, f"{name} history.csv",
           f"max difference {dh:.2e} of the column's largest value (limit {TOLERANCE:g}), "
           f"Newton iterations {h[:, it].astype(int).tolist()}")
    if x.shape != ref_x.shape:
        return report(False, f"{name} nodes", f"{len(x)} nodes, expected {len(ref_x)}")
    dx = np.abs(x - ref_x).max()
    du = np.abs(u - ref_u).max() / np.abs(ref_u).max()
    report(dx <= TOLERANCE and du <= TOLERANCE, f"{name} nodes and displacement",
           f"{len(x)} nodes, positions within {dx:.2e}, displacement within {du:.2e} of the "
           f"largest (limit {TOLERANCE:g})")


def refused(fem_run, work, name, mesh_file, text, expected):
    with open(os.path.join(work, mesh_file), "w") as f:
        f.write(text)
    p, _ = run_scene(fem_run, work, name, mesh_file)
    err = p.stderr.strip()
    report(p.returncode == 1 and mesh_file in err and expected in err, f"{name} refused",
           f"exit {p.returncode}: {err}")


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--gmsh", required=True)
    a.add_argument("--fem-run", required=True)
    a.add_argument("--work", required=True)
    args = a.parse_args()
    work = args.work
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    with open(os.path.join(work, "block.geo"), "w") as f:
        f.write(GEO)
    p, out = run_scene(args.fem_run, work, "reference-geo", "block.geo")
    if p.returncode != 0:
        print(f"FAIL reference (.geo meshed by fem-run): exit {p.returncode}: {p.stderr}")
        return 1
    ref = read_results(out)
    print(f"ok   reference: block.geo meshed by fem-run, {len(ref[1])} nodes")
    for name, flags in FORMATS:
        mesh = name.replace(" ", "-").replace(".", "") + ".msh"
        g = subprocess.run([args.gmsh, "-2", *flags, "block.geo", "-o", mesh], cwd=work,
                           capture_output=True, text=True, timeout=120)
        if g.returncode != 0 or not os.path.getsize(os.path.join(work, mesh)):
            report(False, f"{name} export", f"gmsh exit {g.returncode}: {g.stderr.strip()}")
            continue
        p, out = run_scene(args.fem_run, work, mesh[:-4], mesh)
        if p.returncode != 0:
            report(False, f"{name} read", f"fem-run exit {p.returncode}: {p.stderr.strip()}")
            continue
        compare(name, ref, read_results(out))
    g = subprocess.run([args.gmsh, "-2", "-format", "msh1", "block.geo", "-o", "msh1.msh"],
                       cwd=work, capture_output=True, text=True, timeout=120)
    p, _ = run_scene(args.fem_run, work, "msh1", "msh1.msh")
    report(g.returncode == 0 and p.returncode == 1 and "msh1.msh: MSH 1 format" in p.stderr,
           "MSH 1 refused", f"exit {p.returncode}: {p.stderr.strip()}")
    refused(args.fem_run, work, "version-3", "version3.msh",
            "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n", "MSH version 3.0")
    refused(args.fem_run, work, "not-msh", "text.msh", "hello\n", "not a gmsh mesh file")
    if failures:
        print(f"FAILED: {len(failures)} case(s):\n  " + "\n  ".join(failures))
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
