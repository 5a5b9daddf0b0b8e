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
import sys

import numpy as np

# Checked input and output files, the same for every plotting tool.
from femdem_plot_files import FileError, check_input, check_output, write_atomic, run_main
# --- End of the checked-files block. ---

# Boundary node order of one element, corner and mid-side nodes alternating (gmsh numbering).
OUTLINE = {4: [0, 1, 2, 3], 8: [0, 4, 1, 5, 2, 6, 3, 7], 6: [0, 3, 1, 4, 2, 5], 3: [0, 1, 2]}


def pick_increment(h5, nodes, eps_target):
    ys = nodes[:, 1]
    height = ys.max() - ys.min()
    if not height > 0:
        raise RuntimeError("/mesh/nodes: the mesh has no height")
    top = np.abs(ys - ys.max()) < 1e-9 * max(1.0, height)
    best = None
    for key in sorted(h5["increments"].keys()):
        u = h5["increments"][key]["displacement"][()]
        if u.shape != nodes.shape:
            raise RuntimeError(f"/increments/{key}/displacement: shape {u.shape}, expected "
                               f"{nodes.shape} (one row per node)")
        eps = -u[top, 1].mean() / height
        if best is None or abs(eps - eps_target) < abs(best[1] - eps_target):
            best = (key, eps)
    if best is None:
        raise RuntimeError("no saved increment in /increments")
    return best


RESULTS_FORMAT, RESULTS_VERSION = "femdem-fem-results", 1
RESULTS_EXPECTED = "a results.h5 of fem-run or femdem run"


def read_results(h5py, path, eps_target, field):
    """The mesh and the increment closest to eps_target, checked (shapes, types, finiteness,
    node indices): a malformed file gives a RuntimeError naming the file and the dataset."""
    check_input(path, RESULTS_EXPECTED)
    try:
        h5 = h5py.File(path, "r")
    except OSError:
        raise FileError(f"{path}: not an HDF5 file (truncated or another format; expected "
                        f"{RESULTS_EXPECTED})") from None
    try:
        with h5:
            # libfem's ResultsWriter marks its files (docs/formats.md).
            fmt = h5.attrs.get("format")
            fmt = fmt.decode() if isinstance(fmt, bytes) else fmt
            if fmt != RESULTS_FORMAT:
                raise RuntimeError(f"attribute 'format' is {fmt!r}, expected '{RESULTS_FORMAT}' "
                                   "(not a results file of fem-run / femdem run)")
            version = h5.attrs.get("version")
            if version is None or np.ndim(version) != 0 or float(version) != RESULTS_VERSION:
                raise RuntimeError(f"format version {version}, this fem-plot-map reads "
                                   f"{RESULTS_VERSION}")
            if "mesh" not in h5 or "connectivity" not in h5["mesh"]:
                raise RuntimeError("no /mesh/connectivity (a mesh of one element type is needed)")
            if "nodes" not in h5["mesh"]:
                raise RuntimeError("no /mesh/nodes")
            nodes = np.asarray(h5["mesh"]["nodes"][()])
            conn = np.asarray(h5["mesh"]["connectivity"][()])
            if nodes.ndim != 2 or nodes.shape[1] != 2 or nodes.dtype.kind != "f":
                raise RuntimeError(f"/mesh/nodes: expected n x 2 floats, got {nodes.shape} "
                                   f"{nodes.dtype}")
            if not np.isfinite(nodes).all():
                raise RuntimeError("/mesh/nodes has non-finite values")
            if conn.ndim != 2 or conn.dtype.kind not in "iu" or conn.shape[1] not in OUTLINE:
                raise RuntimeError(f"/mesh/connectivity: expected e x (3, 4, 6 or 8) integers, "
                                   f"got {conn.shape} {conn.dtype}")
            if conn.size and (conn.min() < 0 or conn.max() >= len(nodes)):
                raise RuntimeError("/mesh/connectivity refers to nodes outside /mesh/nodes")
            conn = conn.astype(int)
            if "increments" not in h5:
                raise RuntimeError("no /increments")
            key, eps = pick_increment(h5, nodes, eps_target)
            inc = h5["increments"][key]
            if "cell" not in inc or field not in inc["cell"]:
                have = ", ".join(inc["cell"].keys()) if "cell" in inc else "none"
                raise RuntimeError(f"increment {key} has no cell field '{field}' (have: {have})")
            u = np.asarray(inc["displacement"][()])
            values = np.asarray(inc["cell"][field][()]).reshape(-1)
            if u.shape != nodes.shape or u.dtype.kind != "f" or not np.isfinite(u).all():
                raise RuntimeError(f"/increments/{key}/displacement: expected {nodes.shape} "
                                   "finite floats")
            if len(values) != len(conn) or values.dtype.kind != "f" or \
                    not np.isfinite(values).all():
                raise RuntimeError(f"/increments/{key}/cell/{field}: expected {len(conn)} "
                                   "finite floats")
            time = float(inc.attrs["time"]) if "time" in inc.attrs else float("nan")
    except RuntimeError as e:
        raise FileError(f"{path}: {e}") from None
    except (OSError, KeyError, ValueError, TypeError, IndexError) as e:  # h5py's, numpy's
        raise FileError(f"{path}: cannot read: {e} (expected {RESULTS_EXPECTED})") from None
    return nodes, conn, key, eps, u, values, time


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
    if a.dpi <= 0:
        p.error(f"--dpi {a.dpi}: expected a positive integer")
    return run_main("fem-plot-map", lambda: plot_map(a))


def plot_map(a):
    import h5py

    # The file is checked before matplotlib is imported (a second): a bad file fails fast.
    nodes, conn, key, eps, u, values, time = read_results(h5py, a.results, a.eps11, a.field)
    check_output(a.out)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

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
    write_atomic(a.out, lambda tmp: fig.savefig(tmp, dpi=a.dpi))
    print(f"increment={int(key)} eps11={eps:.6g} time={time:.6g} field={a.field} "
          f"min={values.min():.6g} max={values.max():.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
