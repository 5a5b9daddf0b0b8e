#!/usr/bin/env python3
"""Asserts the physics of the quick FEMxDEM biaxial case (workflows/paper-biaxial, quick.yaml:
2 x 4 Q8, 80-grain REVs, 5 %, the weak cell [0, 1] = element 3) from its output folder.

  check_paper_quick.py OUT     (OUT: workflows/paper-biaxial/out-quick)

Checks, each a range around the value measured on the code of 22 Dec 2026 (commit 4ecad43,
THREADS=2, 63 increments, 73 s on 2 shared cores):
* the run reached the loading's 5 %;
* a peak before 2 %: the largest q/sigma2 up to eps11 = 2 % (measured 1.714 at 0.625 %) lies in
  [0.3 %, 1.2 %] and is in [1.55, 1.90] (+-10 %: the 80-grain REVs' response moves by a few
  per cent with any change of the path; a hardening or purely elastic response fails both);
* below the single REV's own peak (dem-run on the same REV, measured 2.159): the weak element
  and the band make the structure weaker than its material, by a factor in [0.70, 0.90]
  (measured 0.794);
* softening: after that peak and before 2 %, q/sigma2 falls below 0.9 of the peak (measured
  minimum 1.201 = 0.701 of it, at 1 %); the minimum is above 0.5 of the peak (not a collapse);
* the band through the weak element, at the increment nearest eps11 = 2 % (fields/results.h5,
  sqrt(J2) of the strain deviator at the Gauss points): the two elements with the largest mean
  are the weak element and one of its eight neighbours (measured: elements 3 and 6, the weak
  element and its diagonal neighbour above-right, an inclined band), the largest Gauss-point
  value lies in those two, and their mean is [2.5, 5.0] times the other six elements' mean
  (measured 3.61; a diffuse field gives about 1).
Exit 0 with 'paper-biaxial-quick: all checks passed', else 1 with a FAIL line per failed check.
"""
import csv
import sys
from pathlib import Path

import h5py
import numpy as np

NX = 2          # quick.yaml: geometry nx (elements numbered row by row from 1)
WEAK = 3        # imperfection.cells [[0, 1]]: column 0, row 1
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"check_paper_quick: {path}: no rows")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def neighbours(e):
    row, col = divmod(e - 1, NX)
    return {r * NX + c + 1 for r in (row - 1, row, row + 1) for c in (col - 1, col, col + 1)
            if 0 <= c < NX and r >= 0 and (r, c) != (row, col)}


def main(out):
    h = read_csv(out / "history.csv")
    rev = read_csv(out / "rev-biaxial.csv")
    eps, q = h["eps11"], h["q_over_s2"]
    check(abs(eps[-1] - 0.05) < 1e-9, f"the run reached eps11 = 5 % (last row {100 * eps[-1]:.3f} %)")

    pre = eps <= 0.02
    i = int(np.argmax(np.where(pre, q, -np.inf)))
    peak = q[i]
    check(0.003 <= eps[i] <= 0.012, f"peak before 2 %: at eps11 = {100 * eps[i]:.3f} % in [0.3, 1.2] %")
    check(1.55 <= peak <= 1.90, f"peak q/s2 = {peak:.4f} in [1.55, 1.90]")
    ratio = peak / rev["q_over_s2"].max()
    check(0.70 <= ratio <= 0.90,
          f"peak / single-REV peak ({rev['q_over_s2'].max():.4f}) = {ratio:.3f} in [0.70, 0.90]")
    after = pre & (np.arange(len(q)) > i)
    low = q[after].min() / peak if after.any() else 1.0
    check(0.5 <= low < 0.9, f"softening: minimum q/s2 after the peak, before 2 %, = {low:.3f} of "
          "the peak, in [0.5, 0.9)")

    k = int(h["increment"][np.argmin(abs(eps - 0.02))])
    with h5py.File(out / "fields" / "results.h5", "r") as f:
        element = f["gauss/element_id"][:]
        j2 = np.sqrt(f[f"increments/{k:06d}/gauss/strain_deviator_J2"][:])
    ids = sorted(set(element.tolist()))
    mean = {e: j2[element == e].mean() for e in ids}
    band = sorted(ids, key=lambda e: -mean[e])[:2]
    print(f"increment {k} (eps11 = {100 * eps[h['increment'] == k][0]:.3f} %): mean sqrt(J2) per "
          "element " + ", ".join(f"{e}: {100 * mean[e]:.2f} %" for e in ids))
    check(WEAK in band and (set(band) - {WEAK}) <= neighbours(WEAK),
          f"the band: the two most strained elements {band} are the weak element {WEAK} and a "
          "neighbour")
    check(element[int(np.argmax(j2))] in band, "the most strained Gauss point lies in the band")
    rest = np.mean([mean[e] for e in ids if e not in band])
    contrast = np.mean([mean[e] for e in band]) / rest
    check(2.5 <= contrast <= 5.0, f"band / other elements sqrt(J2) = {contrast:.2f} in [2.5, 5.0]")

    if failures:
        print(f"paper-biaxial-quick: {len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print("paper-biaxial-quick: all checks passed")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: check_paper_quick.py OUT (the quick case's output folder)")
    sys.exit(main(Path(sys.argv[1])))
