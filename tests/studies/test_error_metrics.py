#!/usr/bin/env python3
"""Checks of the studies driver's error measures on curves with known answers (issue 6), and of
the outputs a study run leaves (--check DIR). Exits 1 on the first failure."""
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "workflows", "studies"))
import studies  # noqa: E402


def check(condition, what):
    if not condition:
        print("FAILED:", what)
        sys.exit(1)
    print("ok:", what)


def metrics():
    x = np.linspace(0.0, 0.05, 101)
    # y = 1.1 x against y = x: relative L2 = 0.1 exactly, whatever the grid.
    e = studies.relative_l2(x, 1.1 * x, x, x)
    check(abs(e - 0.1) < 1e-12, f"relative L2 of a 10 % scaled curve is 0.1 (got {e})")
    # Only the common strain range counts: a reference twice as long changes nothing.
    x_long = np.linspace(0.0, 0.1, 201)
    e = studies.relative_l2(x, 1.1 * x, x_long, x_long)
    check(abs(e - 0.1) < 1e-12, f"relative L2 over the common range (got {e})")
    # Seed-mean errors: two seeds whose mean is the reference have zero bias, even though each
    # seed alone is 20 % off; the peak error is that of the means.
    def run(scale, peak):
        return {"eps11": x, "q": scale * np.sin(40 * x) + 1.0, "epsv": scale * x, "peak": peak}
    ref = [run(1.0, 2.0), run(1.0, 2.0)]
    pair = [run(0.8, 1.6), run(1.2, 2.4)]
    e = studies.rev_errors(pair, ref)
    check(e["peak_q"] < 1e-12 and e["curve_q_L2"] < 1e-12 and e["epsv_L2"] < 1e-12,
          f"errors of the seed mean cancel symmetric scatter ({e})")
    e = studies.rev_errors([run(1.0, 2.2)], ref)
    check(abs(e["peak_q"] - 0.1) < 1e-12, f"peak error is relative to the reference peak ({e['peak_q']})")
    # Scene keys: dotted paths with list indices, and several keys swept together.
    scene = {"a": {"b": 1}, "stages": [{"n": 1}, {"n": 2}]}
    studies.assign(scene, ["a.b", "stages.1.n"], [5, 7])
    check(scene == {"a": {"b": 5}, "stages": [{"n": 1}, {"n": 7}]}, "dotted scene keys are set")


def outputs(folder):
    path = os.path.join(folder, "error_vs_time.csv")
    rows = list(csv.DictReader(open(path)))
    need = {"study", "parameter", "value", "error_metric", "error", "wall_s"}
    check(need <= set(rows[0].keys()), f"{path} has the columns {sorted(need)}")
    check(all(r["status"] in ("completed", "failed") for r in rows), "every row completed or failed")
    done = [r for r in rows if r["status"] == "completed" and r["error"] != ""]
    check(all(math.isfinite(float(r["error"])) and float(r["error"]) >= 0 for r in done),
          "errors are finite and non-negative")
    refs = [r for r in done if r["value"] == r["reference"]]
    check(refs and all(float(r["error"]) == 0.0 for r in refs), "the reference setting has error 0")
    metrics_seen = {r["error_metric"] for r in done}
    check({"peak_q", "curve_q_L2", "epsv_L2", "reaction_L2"} <= metrics_seen,
          f"peak, curve, volumetric and reaction errors present ({sorted(metrics_seen)})")
    check(all(float(r["wall_s"]) > 0 for r in rows), "every run has a wall time")
    check(os.path.getsize(os.path.join(folder, "pareto.png")) > 10000, "pareto.png written")
    summary = open(os.path.join(folder, "summary.md")).read()
    check("## second_gradient_D (femdem: regularization.D)" in summary, "the D sweep is in the summary")
    # The second-gradient modulus sweep runs (femdem scenes with regularization.D): every setting
    # completed, zero error at its reference (the smallest D), finite errors elsewhere.
    d_rows = [r for r in rows if r["study"] == "second_gradient_D"]
    check(len({r["value"] for r in d_rows}) >= 3 and all(r["status"] == "completed" for r in d_rows),
          f"the D sweep ran {len({r['value'] for r in d_rows})} settings, all completed")
    check(all(float(r["error"]) == 0.0 for r in d_rows if r["value"] == r["reference"]) and
          any(float(r["error"]) > 0.0 for r in d_rows if r["value"] != r["reference"]),
          "the D sweep: error 0 at the smallest D, non-zero at the others")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--check":
        outputs(sys.argv[2])
    else:
        metrics()
