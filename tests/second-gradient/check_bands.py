#!/usr/bin/env python3
"""Asserts the band numbers of the second-gradient workflow tests from their bands.csv (written by
workflows/mesh-dependency/band_study.py report: mesh, element_size, band_width, band_angle_deg,
peak_q_over_s2, wall_s, band_width_over_element, final_q_over_s2, final_eps11, strain_contrast).

  check_bands.py quick CLASSICAL/bands.csv REGULARIZED/bands.csv
      workflow/second-gradient-quick: workflows/mesh-dependency and workflows/regularization
      quick (Drucker-Prager softening, 4x8 and 8x16 Q8 to 6 %; D = 1e-5)
  check_bands.py femdem-smoke bands.csv
      workflow/second-gradient-femdem-smoke: FEMxDEM, 2x4 and 4x8 Q8, 40-grain REVs, D = 10,
      to 0.6 % (the peak and the start of the softening)

The ranges are around the values measured on the code of 22 Dec 2026 (commit 4ecad43), each
with its measured value beside it and why it is that wide. Exit 0 with '<mode>: all checks
passed', else 1 with a FAIL line per failed check.
"""
import csv
import math
import os
import sys

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def read(path, meshes):
    with open(path) as f:
        rows = {r["mesh"]: {k: (v if k == "mesh" else float(v)) for k, v in r.items()}
                for r in csv.DictReader(f)}
    check(sorted(rows) == sorted(meshes), f"{path}: meshes {sorted(rows)} = {sorted(meshes)}")
    if sorted(rows) != sorted(meshes):
        sys.exit(1)
    return rows


def quick(classical_path, regularized_path):
    c = read(classical_path, ["4x8", "8x16"])
    r = read(regularized_path, ["4x8", "8x16"])
    # Classical: the band follows the mesh. Halving the element halves the width (measured
    # 0.0159 -> 0.0090, ratio 0.566; a mesh-independent width gives 1, so [0.4, 0.75] fails it)
    # and the band stays 1-2 elements wide (measured 1.27, 1.44); the strain concentrates more
    # on the finer mesh (contrast 29.3 -> 71.0, x2.43; at least x1.8).
    ratio = c["8x16"]["band_width"] / c["4x8"]["band_width"]
    check(0.4 <= ratio <= 0.75, f"classical: width 8x16 / 4x8 = {ratio:.3f} in [0.4, 0.75]")
    for m in c:
        k = c[m]["band_width_over_element"]
        check(1.0 <= k <= 2.0, f"classical {m}: width = {k:.2f} elements, in [1, 2]")
    grow = c["8x16"]["strain_contrast"] / c["4x8"]["strain_contrast"]
    check(grow >= 1.8, f"classical: strain contrast grows x{grow:.2f} on refinement (>= 1.8)")
    # Second gradient: the width is set by D, not by the mesh (measured 0.0213 -> 0.0222, ratio
    # 1.04; [0.85, 1.2]); on 8x16 it is 0.0222 = 3.6 elements, in [0.018, 0.027] (+-20 %: the
    # width measure's resolution on these meshes); the contrast no longer grows much (17.5 ->
    # 20.6, x1.18; at most x1.4).
    ratio = r["8x16"]["band_width"] / r["4x8"]["band_width"]
    check(0.85 <= ratio <= 1.2, f"second gradient: width 8x16 / 4x8 = {ratio:.3f} in [0.85, 1.2]")
    w = r["8x16"]["band_width"]
    check(0.018 <= w <= 0.027, f"second gradient 8x16: width {w:.4f} in [0.018, 0.027]")
    grow = r["8x16"]["strain_contrast"] / r["4x8"]["strain_contrast"]
    check(grow <= 1.4, f"second gradient: strain contrast x{grow:.2f} on refinement (<= 1.4)")
    # Both: an inclined band (measured 39.2-45.0 deg from x; [35, 50]: neither the horizontal
    # nor the vertical a failed measure gives, with room for the 6 deg the four runs spread
    # over); the same peak with and without the regularization (measured
    # 3.364-3.389, [3.2, 3.55], within 2 % of each other: the second-gradient terms vanish
    # before the band); softening to the end, final / peak in [0.7, 0.9] (measured 0.80-0.85).
    for name, rows in (("classical", c), ("second gradient", r)):
        for m, row in rows.items():
            a = row["band_angle_deg"]
            check(35 <= a <= 50, f"{name} {m}: band angle {a:.1f} deg in [35, 50]")
            p = row["peak_q_over_s2"]
            check(3.2 <= p <= 3.55, f"{name} {m}: peak q/s2 {p:.4f} in [3.2, 3.55]")
            s = row["final_q_over_s2"] / p
            check(0.7 <= s <= 0.9, f"{name} {m}: final / peak q/s2 = {s:.3f} in [0.7, 0.9]")
    for m in c:
        d = abs(r[m]["peak_q_over_s2"] / c[m]["peak_q_over_s2"] - 1)
        check(d <= 0.02, f"{m}: peak with / without regularization differ by {100 * d:.2f} % (<= 2 %)")


def femdem_smoke(path):
    rows = read(path, ["2x4", "4x8"])
    # FEMxDEM to 0.6 % in 3 nominal increments, 40-grain REVs, D = 10. Measured: the peak q/s2
    # 1.490 (2x4) and 1.641 (4x8), both at eps11 = 0.2 %, then softening to 0.700 and 0.650 of
    # it at 0.6 %; band widths 0.0254 and 0.0256 (1.0 and 2.05 elements); strain contrast 10.0
    # and 14.9. Ranges: the peak in [1.3, 1.9] (+-15 %: a 40-grain REV moves by about that with
    # any change of its path) before 0.4 %; the final q in [0.55, 0.85] of the peak (softening
    # below 0.9; above 0.55: no collapse); the width in [0.018, 0.032] (+-25 %, the resolution of
    # the width measure on 2 and 4 elements across); a contrast above 3 (a diffuse field: ~1).
    folder = os.path.dirname(os.path.abspath(path))
    for m, row in rows.items():
        check(all(math.isfinite(v) for k, v in row.items() if k != "mesh"), f"{m}: every number finite")
        with open(os.path.join(folder, m, "history.csv")) as f:
            h = [(float(r["eps11"]), float(r["q_over_s2"])) for r in csv.DictReader(f)]
        check(abs(h[-1][0] - 0.006) < 1e-9, f"{m}: reached eps11 = {h[-1][0]:.4f}")
        eps, p = max(h, key=lambda t: t[1])
        check(1.3 <= p <= 1.9 and eps <= 0.004,
              f"{m}: peak q/s2 {p:.4f} in [1.3, 1.9] at eps11 = {100 * eps:.3f} % (<= 0.4 %)")
        check(abs(row["peak_q_over_s2"] - p) < 1e-3, f"{m}: bands.csv's peak is history.csv's")
        s = h[-1][1] / p
        check(0.55 <= s <= 0.85, f"{m}: softening, final / peak q/s2 = {s:.3f} in [0.55, 0.85]")
        w = row["band_width"]
        check(0.018 <= w <= 0.032, f"{m}: band width {w:.4f} in [0.018, 0.032]")
        c = row["strain_contrast"]
        check(c > 3, f"{m}: strain contrast {c:.1f} > 3")


def main(argv):
    if len(argv) == 4 and argv[1] == "quick":
        quick(argv[2], argv[3])
    elif len(argv) == 3 and argv[1] == "femdem-smoke":
        femdem_smoke(argv[2])
    else:
        sys.exit("usage: check_bands.py quick CLASSICAL.csv REGULARIZED.csv | femdem-smoke BANDS.csv")
    if failures:
        print(f"{argv[1]}: {len(failures)} check(s) failed", file=sys.stderr)
        return 1
    print(f"{argv[1]}: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
