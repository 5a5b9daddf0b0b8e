#!/usr/bin/python3
"""fem-plot-map: deformed mesh coloured by a Gauss-point field (the paper's Fig. 6).

Reads a libfem results.h5 (fem-run, or any ResultsWriter output: docs/formats.md) and draws,
at the saved increment whose axial strain is closest to --eps11, every element in its deformed
shape (x = X + scale u, curved Q8/T6 edges through their mid-side nodes) filled with the
element average of a Gauss-point field. The default field is the second invariant of the
strain deviator, shown as sqrt(J2) = sqrt(e:e/2) (e the 3D deviator of the Green-Lagrange or
small strain, libfem's `strain_deviator_J2`); any /increments/*/cell/<field> can be chosen.

eps11 = -(mean vertical displacement of the top nodes) / (initial height), compression
positive, with the top nodes those at the largest initial y.
Prints `increment=.. eps11=.. field=.. min=.. max=..`. Exit 0 success, 1 runtime failure, 2
usage error.
"""
import argparse
import os
import sys

import numpy as np

# Boundary node order of one element, corner and mid-side nodes alternating (gmsh numbering).
OUTLINE = {4: [0, 1, 2, 3], 8: [0, 4, 1, 5, 2, 6, 3, 7], 6: [0, 3, 1, 4, 2, 5], 3: [0, 1, 2]}


def pick_increment(h5, nodes, eps_target):
    ys = nodes[:, 1]
    height = ys.max() - ys.min()
    top = np.abs(ys - ys.max()) < 1e-9 * max(1.0, height)
    best = None
    for key in sorted(h5["increments"].keys()):
        u = h5["increments"][key]["displacement"][()]
        eps = -u[top, 1].mean() / height
        if best is None or abs(eps - eps_target) < abs(best[1] - eps_target):
            best = (key, eps)
    if best is None:
        raise RuntimeError("no saved increment in /increments")
    return best


def main(argv=None):
    p = argparse.ArgumentParser(prog="fem-plot-map", description=__doc__.split("\n")[0])
    p.add_argument("--results", required=True, help="results.h5 of a FEM run")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--eps11", type=float, default=0.03,
                   help="axial strain of the increment shown (default 0.03)")
    p.add_argument("--field", default="strain_deviator_J2",
                   help="cell field of /increments/*/cell (default strain_deviator_J2, "
                        "drawn as sqrt(J2))")
    p.add_argument("--scale", type=float, default=1.0, help="displacement magnification")
    p.add_argument("--title", default=None)
    p.add_argument("--dpi", type=int, default=150)
    a = p.parse_args(argv)
    try:
        import h5py
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import PolyCollection

        if not os.path.isfile(a.results):
            raise RuntimeError(f"{a.results}: no such file")
        with h5py.File(a.results, "r") as h5:
            if "mesh" not in h5 or "connectivity" not in h5["mesh"]:
                raise RuntimeError(f"{a.results}: no /mesh/connectivity (a mesh of one element "
                                   "type is needed)")
            nodes = h5["mesh"]["nodes"][()]
            conn = h5["mesh"]["connectivity"][()].astype(int)
            key, eps = pick_increment(h5, nodes, a.eps11)
            inc = h5["increments"][key]
            if a.field not in inc["cell"]:
                raise RuntimeError(f"{a.results}: increment {key} has no cell field '{a.field}' "
                                   f"(have: {', '.join(inc['cell'].keys())})")
            u = inc["displacement"][()]
            values = inc["cell"][a.field][()].reshape(-1)
            time = float(inc.attrs["time"]) if "time" in inc.attrs else float("nan")
        if conn.shape[1] not in OUTLINE:
            raise RuntimeError(f"{a.results}: elements of {conn.shape[1]} nodes not supported")
        label = a.field
        if a.field == "strain_deviator_J2":
            values = np.sqrt(np.maximum(values, 0.0))
            label = r"$\sqrt{J_2(e)}$ (strain deviator, -)"
        x = nodes + a.scale * u
        polys = [x[el[OUTLINE[conn.shape[1]]]] for el in conn]
        fig, ax = plt.subplots(figsize=(4.6, 6.4))
        pc = PolyCollection(polys, array=values, cmap="viridis", edgecolors="0.25",
                            linewidths=0.3)
        ax.add_collection(pc)
        ax.autoscale_view()
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)" if np.ptp(nodes[:, 0]) < 10 else "x")
        ax.set_ylabel("y (m)" if np.ptp(nodes[:, 1]) < 10 else "y")
        scale = "" if a.scale == 1 else f", displacement x{a.scale:g}"
        ax.set_title(a.title or f"deformed mesh at $\\varepsilon_{{11}}$ = {100 * eps:.2f} %"
                     f"{scale}", fontsize=10)
        cb = fig.colorbar(pc, ax=ax, shrink=0.8)
        cb.set_label(label)
        fig.tight_layout()
        tmp = a.out + ".tmp.png"
        fig.savefig(tmp, dpi=a.dpi)
        os.replace(tmp, a.out)
        print(f"increment={int(key)} eps11={eps:.6g} time={time:.6g} field={a.field} "
              f"min={values.min():.6g} max={values.max():.6g}")
    except (OSError, RuntimeError, ValueError, KeyError) as e:
        print(f"fem-plot-map: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
