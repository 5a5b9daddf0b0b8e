#!/usr/bin/python3
"""The increments after a common checkpoint of runs resumed from it side by side, one CSV row per
increment (the FROM= modes of bench/couple/stall_at_floor.sh and time_step_scale.sh):

    COLUMN,increment,eps11,q_over_s2,newton_iterations,accepted_at_floor,increment_s,
    evaluations,dem_steps

usage: resumed_rows.py OUT START_DIR COLUMN DIR_PREFIX LABEL...
(run LABEL is OUT/DIR_PREFIX + LABEL; the rows go to OUT/from.csv; START_DIR's checkpoint
manifest says from which increment)
"""
import csv
import sys

if len(sys.argv) < 6:
    sys.exit(__doc__)
out, start_dir, column, prefix, labels = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]
manifest = dict(l.split(" = ", 1) for l in open(start_dir + "/checkpoints/manifest.txt")
                if " = " in l and not l.startswith("#"))
start = int(manifest["increment"])
with open(out + "/from.csv", "w") as f:
    f.write(column + ",increment,eps11,q_over_s2,newton_iterations,accepted_at_floor,increment_s,"
            "evaluations,dem_steps\n")
    for label in labels:
        d = out + "/" + prefix + label
        h = {r["increment"]: r for r in csv.DictReader(open(d + "/history.csv"))}
        for t in csv.DictReader(open(d + "/timing.csv")):
            if int(t["increment"]) <= start:
                continue
            r = h[t["increment"]]
            f.write(",".join([label, t["increment"], r["eps11"], r["q_over_s2"],
                              r["newton_iterations"], r["accepted_at_floor"], t["increment_s"],
                              t["evaluations"], t["dem_steps"]]) + "\n")
print("from increment %d of %s: wrote %s/from.csv" % (start, start_dir, out))
