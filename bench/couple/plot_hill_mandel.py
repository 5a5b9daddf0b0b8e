"""Figure of bench/couple/hill_mandel.sh: the Hill-Mandel gap of the whole model against the
REVs' inertial number and the increment size.

    python3 bench/couple/plot_hill_mandel.py OUT FIGURE.png

Left: the cumulative gap (sum work_macro - sum work_rev) / |sum work_rev| against eps11 for
each run of OUT. Right: the gap over the run and up to the peak against I, for each number of
nominal increments (OUT/hill_mandel.csv).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out, figure):
    summary = list(csv.DictReader(open(os.path.join(out, "hill_mandel.csv"))))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for row in summary:
        run = f"I{row['inertial_number']}-n{row['nominal_increments']}"
        rows = list(csv.DictReader(open(os.path.join(out, run, "history.csv"))))[1:]
        macro = rev = 0.0
        eps, gap = [], []
        for r in rows:
            macro += float(r["work_macro"])
            rev += float(r["work_rev"])
            eps.append(100 * float(r["eps11"]))
            gap.append(100 * (macro - rev) / abs(rev))
        style = "-" if row["nominal_increments"] == "16" else "--"
        left.plot(eps, gap, style, marker=".",
                  label=f"I = {row['inertial_number']}, {row['nominal_increments']} increments")
    left.axhline(0, color="k", lw=0.5)
    left.set_xlabel("ε11 (%)")
    left.set_ylabel("cumulative Hill–Mandel gap (%)")
    left.legend(fontsize=8)
    for nominal, marker in (("8", "o"), ("16", "s")):
        rows = sorted((r for r in summary if r["nominal_increments"] == nominal),
                      key=lambda r: float(r["inertial_number"]))
        inertial = [float(r["inertial_number"]) for r in rows]
        right.plot(inertial, [100 * float(r["gap_run"]) for r in rows], "-" + marker,
                   label=f"over the run, {nominal} increments")
        right.plot(inertial, [100 * float(r["gap_to_peak"]) for r in rows], ":" + marker,
                   label=f"up to the peak, {nominal} increments")
    right.axhline(0, color="k", lw=0.5)
    right.set_xscale("log")
    right.set_xlabel("REV inertial number I")
    right.set_ylabel("Hill–Mandel gap (%)")
    right.legend(fontsize=8)
    fig.suptitle("quick paper case (2 × 4 Q8, 32 REVs of 80 grains) to ε11 = 2 %")
    fig.tight_layout()
    fig.savefig(figure, dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
