#!/usr/bin/python3
"""The paper case's q/sigma2 and the wall time against eps11 for runs with different Newton
settings, on the same axes (docs/benchmarks.md, "Newton at the noise floor").

usage: plot_settings_curves.py OUT.png LABEL=HISTORY.csv[:TIMING.csv] ...

Each history.csv is femdem run's (or a chain of runs' rows, as the data files in docs/data/);
with a timing.csv (or a `seconds_2threads` column in the history) the second panel shows the
cumulated seconds of the increments against eps11.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(spec):
    label, files = spec.split("=", 1)
    history_path, _, timing_path = files.partition(":")
    rows = list(csv.DictReader(open(history_path)))
    eps = [100 * float(r["eps11"]) for r in rows]
    q = [float(r["q_over_s2"]) for r in rows]
    seconds = None
    if timing_path:
        per = {r["increment"]: float(r["increment_s"]) for r in csv.DictReader(open(timing_path))}
        seconds = [per.get(r["increment"], 0.0) for r in rows]
    elif rows and "seconds_2threads" in rows[0]:
        seconds = [float(r["seconds_2threads"]) for r in rows]
    if seconds is not None:
        total, cumulated = 0.0, []
        for s in seconds:
            total += s
            cumulated.append(total / 60)
        seconds = cumulated
    return label, eps, q, seconds


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    runs = [read(spec) for spec in sys.argv[2:]]
    fig, (ax_q, ax_t) = plt.subplots(1, 2, figsize=(11, 4.2))
    for index, (label, eps, q, minutes) in enumerate(runs):
        colour = "C%d" % index  # the same run in the same colour on both panels
        ax_q.plot(eps, q, lw=1.2, color=colour, label=label)
        if minutes is not None:
            ax_t.plot(eps, minutes, lw=1.2, color=colour, label=label)
    ax_q.set_xlabel(r"$\varepsilon_{11}$ (%)")
    ax_q.set_ylabel(r"$q/\sigma_2$")
    ax_q.grid(alpha=0.3)
    ax_q.legend(fontsize=8)
    ax_t.set_xlabel(r"$\varepsilon_{11}$ (%)")
    ax_t.set_ylabel("cumulated increment time, 2 threads (min)")
    ax_t.axhline(15, color="grey", ls=":", lw=1)
    ax_t.text(0.2, 16, "15-minute target", color="grey", fontsize=8)
    ax_t.grid(alpha=0.3)
    ax_t.legend(fontsize=8, loc="upper left")
    fig.suptitle("Paper case (8 x 16 Q8, 512 REVs of 400 grains): Newton settings", fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[1], dpi=120)
    print("wrote", sys.argv[1])


if __name__ == "__main__":
    main()
