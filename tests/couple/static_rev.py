#!/usr/bin/env python3
"""FEM x DEM with REVs in static equilibrium (law.rev_solver: static): Newton converges.

    static_rev.py FEMDEM SCENE OUT

Runs SCENE (tests/couple/data/tiny_static.yaml) and checks, from history.csv:
* every increment converged to the scene's tolerance (1e-6 of the force scale) without a cut
  and without acceptance at a noise floor, in at most 6 Newton iterations (quadratic
  convergence with the consistent condensed tangent takes 3-5 here);
* the macro work equals the REVs' work on their cells to 1 % over the run (the sums of
  work_macro and work_rev; measured 0.5 %). Per increment they differ by up to 1.2 % where bonds
  break inside the increment: the macro work is the trapezoid of P over the increment, the REVs'
  the trapezoid over their 2.5e-4 sub-steps, and a stress drop inside an increment is seen by
  the second only;
* q rises over the increments (a cemented REV before its peak).
"""
import csv
import subprocess
import sys

femdem, scene, out = sys.argv[1:4]
result = subprocess.run([femdem, "run", "--scene", scene, "--out", out, "--overwrite"],
                        capture_output=True, text=True)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


check(result.returncode == 0, f"femdem run exits 0 (exit {result.returncode}: "
      f"{result.stderr.strip()[-300:]})")
if result.returncode == 0:
    rows = list(csv.DictReader(open(f"{out}/history.csv")))[1:]
    iterations = [int(r["newton_iterations"]) for r in rows]
    check(all(0 < n <= 6 for n in iterations), f"Newton iterations per increment {iterations}")
    check(all(int(r["cuts"]) == 0 for r in rows), "no step cut")
    check(all(int(r["accepted_at_floor"]) == 0 for r in rows), "no increment accepted at a floor")
    macro = sum(float(r["work_macro"]) for r in rows)
    rev = sum(float(r["work_rev"]) for r in rows)
    check(abs(macro - rev) < 1e-2 * abs(rev),
          f"work over the run: macro {macro:.6g}, REVs {rev:.6g} (relative gap "
          f"{(macro - rev) / rev:.2e})")
    q = [float(r["q_over_s2"]) for r in rows]
    check(all(b > a for a, b in zip(q, q[1:])), f"q/sigma2 rises: {q}")
print("static REVs: all checks passed" if not failures else f"{len(failures)} check(s) failed")
sys.exit(1 if failures else 0)
