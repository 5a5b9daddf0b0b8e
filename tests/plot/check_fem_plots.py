#!/usr/bin/python3
"""Checks of fem-plot-map, plot-newton and plot-error-time (run by ctest, tests/plot).

  check_fem_plots.py map --tool FEM_PLOT_MAP --results results.h5 --out PNG
      homogeneous ex2 block: the picked increment is the last (eps11 = 1 %), sqrt(J2) is the
      same in every element and equals the value computed here from the closed-form strain.
  check_fem_plots.py newton --tool PLOT_NEWTON --fem-run FEM_RUN --scene S.yaml --work DIR
      runs fem-run --log-level debug, then plot-newton on its log: the counts it reports
      match history.csv (one line per iteration 0..k of every increment, no cut).
  check_fem_plots.py error --tool PLOT_ERROR_TIME --work DIR
      a synthetic study: the best error per series, the reference run left out, exit 1 on a
      missing column.
"""
import argparse
import os
import re
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_plot import check_png, fail, run_tool  # noqa: E402


def cmd_map(a):
    out = run_tool([a.tool, "--results", a.results, "--eps11", "0.01", "--out", a.out])
    m = re.search(r"eps11=(\S+) time=\S+ field=strain_deviator_J2 min=(\S+) max=(\S+)", out)
    if not m:
        fail("fem-plot-map printed no summary line")
    eps, lo, hi = map(float, m.groups())
    if abs(eps - 0.01) > 1e-9:
        fail(f"picked eps11 {eps}, expected the last increment at 0.01")
    # ex2: E = 1000, nu = 0.3, p = 5, eps_yy = -0.01, plane strain, small strain.
    E, nu, p, eyy = 1000.0, 0.3, 5.0, -0.01
    sxx = -p
    syy = (E * eyy + nu * (1 + nu) * sxx) / (1 - nu * nu)
    exx = ((1 - nu * nu) * sxx - nu * (1 + nu) * syy) / E
    tr = exx + eyy
    dev = np.array([exx - tr / 3, eyy - tr / 3, -tr / 3])
    sqrt_j2 = np.sqrt(0.5 * (dev**2).sum())
    if abs(hi - lo) > 1e-6 * sqrt_j2 or abs(hi - sqrt_j2) > 1e-5 * sqrt_j2:
        fail(f"sqrt(J2) in [{lo}, {hi}], closed form {sqrt_j2:.6g} everywhere")
    print(f"ok sqrt(J2) = {hi:.6g} everywhere, closed form {sqrt_j2:.6g}")
    check_png(a.out)


def cmd_newton(a):
    os.makedirs(a.work, exist_ok=True)
    run_dir = os.path.join(a.work, "newton-run")
    log = os.path.join(a.work, "newton-run.log")
    with open(log, "w") as f:
        p = subprocess.run([a.fem_run, "--scene", a.scene, "--out", run_dir, "--overwrite", "--log-level",
                            "debug"], stderr=f, stdout=subprocess.DEVNULL)
    if p.returncode != 0:
        fail(f"fem-run exited {p.returncode}")
    png = os.path.join(a.work, "newton.png")
    hist = os.path.join(run_dir, "history.csv")
    out = run_tool([a.tool, "--log", log, "--history", hist, "--out", png, "--tolerance", "1e-8"])
    m = re.search(r"increments=(\d+) iterations=(\d+) cut_attempts=(\d+) "
                  r"worst_final_residual=(\S+)", out)
    if not m:
        fail("plot-newton printed no summary line")
    incs, its, cuts, worst = int(m[1]), int(m[2]), int(m[3]), float(m[4])
    h = np.atleast_1d(np.genfromtxt(hist, delimiter=",", names=True))
    if incs != h.size or its != int((h["newton_iterations"] + 1).sum()) or cuts != 0:
        fail(f"plot-newton counted {incs} increments / {its} iterations / {cuts} cuts; "
             f"history.csv says {h.size} / {int((h['newton_iterations'] + 1).sum())} / 0")
    if not worst <= 1e-8:
        fail(f"worst final residual {worst} above the scene's tolerance 1e-8")
    print(f"ok {incs} increments, {its} iteration lines, final residuals <= {worst:g}")
    check_png(png)


def cmd_error(a):
    os.makedirs(a.work, exist_ok=True)
    good = os.path.join(a.work, "study.csv")
    with open(good, "w") as f:
        f.write("study,parameter,value,error_metric,error,wall_s\n"
                "rev,inertial number,4e-3,peak error,0.08,1.0\n"
                "rev,inertial number,1e-3,peak error,0.02,4.0\n"
                "rev,inertial number,2.5e-4,peak error,0,16.0\n"
                "fem,mesh,8x16,peak error,0.05,2.0\n"
                "fem,mesh,16x32,peak error,0.012,9.0\n")
    png = os.path.join(a.work, "error-time.png")
    out = run_tool([a.tool, "--csv", good, "--out", png])
    want = {"rev:inertial number": ("2", "0.02", "4"), "fem:mesh": ("2", "0.012", "9")}
    for series, (n, err, wall) in want.items():
        if f"series={series} points={n} best_error={err} at_wall_s={wall}" not in out:
            fail(f"series {series}: expected {n} points, best error {err} at {wall} s")
    check_png(png)
    bad = os.path.join(a.work, "bad.csv")
    with open(bad, "w") as f:
        f.write("study,parameter,value,error,wall_s\nrev,I,1e-3,0.1,1\n")
    p = subprocess.run([a.tool, "--csv", bad, "--out", png], capture_output=True, text=True)
    if p.returncode != 1 or "error_metric" not in p.stderr or "bad.csv" not in p.stderr:
        fail(f"a CSV without error_metric: exit {p.returncode}, stderr {p.stderr!r}")
    print("ok a CSV without error_metric is refused (exit 1, file and column named)")


def main():
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("map")
    m.add_argument("--tool", required=True)
    m.add_argument("--results", required=True)
    m.add_argument("--out", required=True)
    n = sub.add_parser("newton")
    n.add_argument("--tool", required=True)
    n.add_argument("--fem-run", required=True)
    n.add_argument("--scene", required=True)
    n.add_argument("--work", required=True)
    e = sub.add_parser("error")
    e.add_argument("--tool", required=True)
    e.add_argument("--work", required=True)
    a = ap.parse_args()
    {"map": cmd_map, "newton": cmd_newton, "error": cmd_error}[a.cmd](a)
    print("PASS")


if __name__ == "__main__":
    main()
