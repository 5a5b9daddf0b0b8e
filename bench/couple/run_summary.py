#!/usr/bin/python3
"""One CSV row that sums up a femdem run directory (the benchmarks of bench/couple/):

    HEAD,increments,newton_iterations[,at_floor],evaluations,dem_steps,peak_q_over_s2,
    final_eps11,final_q_over_s2

usage: run_summary.py RUN_DIR HEAD [--at-floor]
(history.csv without its increment 0; evaluations and DEM steps from timing.csv)
"""
import csv
import sys

if len(sys.argv) < 3:
    sys.exit(__doc__)
run, head = sys.argv[1], sys.argv[2]
history = list(csv.DictReader(open(run + "/history.csv")))[1:]
timing = list(csv.DictReader(open(run + "/timing.csv")))
row = [head, str(len(history)), str(sum(int(r["newton_iterations"]) for r in history))]
if "--at-floor" in sys.argv[3:]:
    row.append(str(sum(int(r["accepted_at_floor"]) for r in history)))
row += [str(sum(int(r["evaluations"]) for r in timing)),
        str(sum(int(r["dem_steps"]) for r in timing)),
        "%.4f" % max(float(r["q_over_s2"]) for r in history), history[-1]["eps11"],
        "%.4f" % float(history[-1]["q_over_s2"])]
print(",".join(row))
