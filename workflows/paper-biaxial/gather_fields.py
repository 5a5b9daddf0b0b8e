"""Gather the per-increment field files of a run that has not finished (femdem run stopped by
SIGTERM, a crash, or still running) into one results.h5, as libfem's ResultsWriter does at the
end of a run, so that fem-plot-map can draw it (docs/couple.md §6).

    gather_fields.py RUN/fields OUT.h5

Reads RUN/fields/increments/mesh.h5 (groups /mesh and /gauss) and every
RUN/fields/increments/NNNNNN.h5 (group /increments/NNNNNN); writes OUT.h5 with the attributes
format = femdem-fem-results, version = 1 (docs/formats.md).
"""
import glob
import os
import sys

import h5py

fields, out = sys.argv[1], sys.argv[2]
increments = os.path.join(fields, "increments")
mesh_file = os.path.join(increments, "mesh.h5")
if not os.path.exists(mesh_file):
    sys.exit(f"{mesh_file}: missing (expected the field folder of a femdem run / fem-run)")
tmp = out + ".tmp"
with h5py.File(tmp, "w") as f:
    f.attrs["format"] = "femdem-fem-results"
    f.attrs["version"] = 1.0
    with h5py.File(mesh_file, "r") as m:
        m.copy("/mesh", f, "mesh")
        m.copy("/gauss", f, "gauss")
    group = f.create_group("increments")
    for path in sorted(glob.glob(os.path.join(increments, "[0-9]*.h5"))):
        name = os.path.basename(path)[:-3]
        with h5py.File(path, "r") as s:
            s.copy("/increments/" + name, group, name)
os.replace(tmp, out)  # nothing half-written under the final name
print("wrote", out)
