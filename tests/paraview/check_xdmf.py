#!/usr/bin/python3
"""Schema check of an XDMF 3 file and the HDF5 data it references (run by ctest).

  check_xdmf.py FILE.xdmf [--rev-series REV.h5,...]

Checks, with xml.etree and h5py (a real HDF5 reader, independent of femdem's writer):
  * every DataItem with Format="HDF" names an existing file and dataset, whose shape equals
    the Dimensions attribute and whose type matches NumberType (Int / Float);
  * every Uniform grid: topology connectivity indices lie inside its geometry; Node attributes
    have one value per geometry point, Cell attributes one per element;
  * every temporal collection has strictly increasing Time values.
With --rev-series (the REV files rev-paraview read, in order), the rev-paraview output is also
checked against an independent reading of the REV files: the grains' positions x = h s, one
contact line per touching pair, from the first grain's centre to the minimum image of the
second (length < r_i + r_j), the elastic normal force kn (r_i + r_j - |l|) - f_c [cemented]
and the cement flag.
Prints PASS on success, FAIL: ... (exit 1) otherwise.
"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def read_item(base, item):
    if item.get("Format") != "HDF":
        fail(f"DataItem with Format {item.get('Format')} (only HDF expected)")
    ref = item.text.strip()
    if ":" not in ref:
        fail(f"DataItem '{ref}' is not FILE:/path")
    name, path = ref.split(":", 1)
    file = os.path.join(base, name)
    if not os.path.isfile(file):
        fail(f"DataItem '{ref}': {file} does not exist")
    with h5py.File(file, "r") as f:
        if path not in f:
            fail(f"DataItem '{ref}': no dataset {path}")
        data = f[path][()]
    dims = tuple(int(d) for d in item.get("Dimensions").split())
    if data.shape != dims:
        fail(f"DataItem '{ref}': shape {data.shape}, Dimensions say {dims}")
    kind = item.get("NumberType", "Float")
    if kind == "Int" and not np.issubdtype(data.dtype, np.integer):
        fail(f"DataItem '{ref}': NumberType Int but dataset type {data.dtype}")
    if kind == "Float" and not np.issubdtype(data.dtype, np.floating):
        fail(f"DataItem '{ref}': NumberType Float but dataset type {data.dtype}")
    if kind == "Float" and not np.all(np.isfinite(data)):
        fail(f"DataItem '{ref}': non-finite values")
    return data


def check_uniform(base, grid):
    geometry = grid.find("Geometry")
    topology = grid.find("Topology")
    if geometry is None or topology is None:
        fail(f"grid {grid.get('Name')}: no Geometry or Topology")
    points = read_item(base, geometry.find("DataItem"))
    n_points = points.shape[0]
    n_elements = int(topology.get("NumberOfElements"))
    conn_item = topology.find("DataItem")
    if conn_item is not None:
        conn = read_item(base, conn_item)
        if conn.shape[0] != n_elements:
            fail(f"grid {grid.get('Name')}: {conn.shape[0]} elements, NumberOfElements "
                 f"{n_elements}")
        if conn.size and (conn.min() < 0 or conn.max() >= n_points):
            fail(f"grid {grid.get('Name')}: connectivity outside the {n_points} points")
    elif topology.get("TopologyType") == "Polyvertex" and n_elements != n_points:
        fail(f"grid {grid.get('Name')}: Polyvertex of {n_elements} elements, {n_points} points")
    fields = {}
    for attr in grid.findall("Attribute"):
        data = read_item(base, attr.find("DataItem"))
        want = n_points if attr.get("Center") == "Node" else n_elements
        if data.shape[0] != want:
            fail(f"grid {grid.get('Name')}: attribute {attr.get('Name')} has {data.shape[0]} "
                 f"rows, expected {want} ({attr.get('Center')})")
        fields[attr.get("Name")] = data
    return points, fields, n_elements


def check_file(xdmf):
    base = os.path.dirname(os.path.abspath(xdmf))
    root = ET.parse(xdmf).getroot()
    if root.tag != "Xdmf" or root.get("Version") != "3.0":
        fail(f"{xdmf}: root <{root.tag} Version={root.get('Version')}>, expected Xdmf 3.0")
    domain = root.find("Domain")
    collections = domain.findall("Grid")
    if not collections:
        fail(f"{xdmf}: no grid")
    series = {}
    for coll in collections:
        if coll.get("CollectionType") != "Temporal":
            fail(f"{xdmf}: grid {coll.get('Name')} is not a temporal collection")
        times, frames = [], []
        for grid in coll.findall("Grid"):
            t = grid.find("Time")
            if t is None:
                fail(f"grid {grid.get('Name')}: no Time")
            times.append(float(t.get("Value")))
            frames.append(check_uniform(base, grid))
        if len(times) == 0:
            fail(f"collection {coll.get('Name')} is empty")
        if np.any(np.diff(times) <= 0):
            fail(f"collection {coll.get('Name')}: times do not increase: {times}")
        series[coll.get("Name")] = (times, frames)
        print(f"ok collection {coll.get('Name')}: {len(times)} steps, t = {times[0]:g} .. "
              f"{times[-1]:g}")
    return series


def check_rev_series(xdmf, series, rev_files):
    base = os.path.dirname(os.path.abspath(xdmf))
    if set(series) != {"grains", "contacts", "cell"}:
        fail(f"rev series blocks {sorted(series)}")
    with h5py.File(os.path.join(base, "rev.h5"), "r") as out:
        for k, path in enumerate(rev_files):
            with h5py.File(path, "r") as f:
                g = f["rev"]
                r = g["radius"][()]
                s = np.vstack([g["sx"][()], g["sy"][()]])
                h = g["h"][()].reshape(2, 2)
                i = g["pair_first"][()].astype(int)
                j = g["pair_second"][()].astype(int)
                flags = g["pair_flags"][()]
                kn, fc = g["scalars"][0], g["scalars"][3]
            x = h @ s
            frame = out[f"/frames/{k:06d}"]
            pts = frame["points"][()]
            if np.abs(pts[:, :2] - x.T).max() > 1e-12 or np.abs(pts[:, 2]).max() != 0:
                fail(f"frame {k}: grain positions differ from h s of {path}")
            if np.abs(frame["radius"][()] - r).max() != 0:
                fail(f"frame {k}: radii differ from {path}")
            touching = (flags & 1) != 0
            pairs = frame["contact_grains"][()]
            if not np.array_equal(pairs, np.vstack([i[touching], j[touching]]).T):
                fail(f"frame {k}: contacts are not the touching pairs of {path}")
            cp = frame["contact_points"][()][:, :2]
            start, end = cp[0::2], cp[1::2]
            if np.abs(start - x.T[pairs[:, 0]]).max() > 1e-12:
                fail(f"frame {k}: a contact line does not start at its first grain")
            # The end is a periodic image of the second grain: h^-1 (end - x_j) is integer.
            shift = np.linalg.solve(h, (end - x.T[pairs[:, 1]]).T)
            if np.abs(shift - np.round(shift)).max() > 1e-9:
                fail(f"frame {k}: a contact line does not end at an image of its second grain")
            length = np.hypot(*(end - start).T)
            overlap = r[pairs[:, 0]] + r[pairs[:, 1]] - length
            if np.any(overlap <= 0):
                fail(f"frame {k}: a contact line longer than the sum of the radii")
            cemented = ((flags[touching] & 2) != 0).astype(int)
            if not np.array_equal(frame["cemented"][()], cemented):
                fail(f"frame {k}: cement flags differ from {path}")
            fn = kn * overlap - fc * cemented
            if np.abs(frame["normal_force"][()] - fn).max() > 1e-9 * max(1.0, np.abs(fn).max()):
                fail(f"frame {k}: normal forces differ from kn overlap - fc [cemented]")
            print(f"ok frame {k}: {r.size} grains, {pairs.shape[0]} contacts "
                  f"({cemented.sum()} cemented), max f_n {fn.max():.4g} match {path}")


def main():
    args = sys.argv[1:]
    if not args:
        print(__doc__)
        sys.exit(2)
    xdmf = args[0]
    series = check_file(xdmf)
    if len(args) >= 3 and args[1] == "--rev-series":
        check_rev_series(xdmf, series, args[2].split(","))
    print("PASS")


if __name__ == "__main__":
    main()
