#!/usr/bin/env python3
"""Asserts the numbers of the quick REV study (workflows/rev-study, `make quick`: 100 grains,
seeds 1 2 3, biaxial to 4 %, dt fractions 0.1 0.2 0.3, inertial numbers 2e-3 1e-3 5e-4) from its
runs.csv (one line per dem-run: seed, dt_fraction, inertial, peak, peak_error, curve_error,
wall_s, epsv_end, p_star; errors against the reference run, dt_fraction 0.1 and I = 5e-4).

  check_rev_study.py OUT     (OUT: the study's OUT_QUICK folder)

Checks, each a range around the value measured on the code of 22 Dec 2026 (commit 4ecad43):
* every run of the grid is there (3 seeds x 7 settings with cohesion, 3 without);
* the REV peak: the mean over seeds of the cemented peak q/sigma2 at the default setting
  (dt 0.2, I = 1e-3; measured 2.217, seeds 1.74 / 2.40 / 2.51) in [1.9, 2.5] (the seed-to-seed
  scatter is 0.41, its 3-seed standard error 0.24: a range of about +-1.3 of it);
* cohesion: the cemented peak above the uncemented one on average, by [0.05, 0.5] (0.195);
* error against run time, the quasi-static limit: at every dt fraction the mean per-seed peak
  error grows with the inertial number (measured 0 < 0.048 at dt 0.1; 0.019 < 0.043 < 0.057 at
  0.2; 0.009 < 0.037 at 0.3), and it is 0 at the reference;
The wall times of runs.csv are not checked: timings belong in benchmarks, and a loaded machine
would make such a check fail for no fault of the code.
Exit 0 with 'rev-study-quick: all checks passed', else 1 with a FAIL line per failed check.
"""
import csv
import sys
from collections import defaultdict
from pathlib import Path

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def main(out):
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    runs = defaultdict(list)  # (p_star, dt_fraction, inertial) -> rows over seeds
    for r in rows:
        runs[(float(r["p_star"]), float(r["dt_fraction"]), float(r["inertial"]))].append(r)
    mean = lambda key, col: sum(float(r[col]) for r in runs[key]) / len(runs[key])

    grid = [(0.1, 5e-4), (0.1, 1e-3), (0.2, 5e-4), (0.2, 1e-3), (0.2, 2e-3), (0.3, 5e-4),
            (0.3, 1e-3)]
    complete = all(len(runs[(1.0, dt, i)]) == 3 for dt, i in grid) and len(runs[(0.0, 0.2, 1e-3)]) == 3
    check(complete and len(rows) == 24, f"the grid: {len(rows)} runs (3 seeds x 7 settings + 3)")
    if not complete:
        return 1

    peak = mean((1.0, 0.2, 1e-3), "peak")
    check(1.9 <= peak <= 2.5, f"mean cemented peak q/s2 at dt 0.2, I 1e-3 = {peak:.3f} in [1.9, 2.5]")
    margin = peak - mean((0.0, 0.2, 1e-3), "peak")
    check(0.05 <= margin <= 0.5, f"cohesion raises the mean peak by {margin:.3f}, in [0.05, 0.5]")

    for dt in (0.1, 0.2, 0.3):
        inertial = sorted(i for d, i in grid if d == dt)
        errors = [mean((1.0, dt, i), "peak_error") for i in inertial]
        check(all(a < b for a, b in zip(errors, errors[1:])),
              f"dt {dt}: the peak error grows with I ({', '.join(f'{e:.4f}' for e in errors)} "
              f"at I = {', '.join(f'{i:g}' for i in inertial)})")
    check(mean((1.0, 0.1, 5e-4), "peak_error") == 0.0, "zero error at the reference")

    if failures:
        print(f"rev-study-quick: {len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print("rev-study-quick: all checks passed")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: check_rev_study.py OUT (the quick study's output folder)")
    sys.exit(main(Path(sys.argv[1])))
