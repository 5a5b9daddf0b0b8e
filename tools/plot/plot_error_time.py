#!/usr/bin/python3
"""plot-error-time: error against run time of parameter studies (log-log).

Reads CSV files with the columns study,parameter,value,error_metric,error,wall_s (one line a
run; more columns are ignored) and draws error against wall-clock time, one series per
(study, parameter), points labelled with the parameter value and joined in the order of the
value (a run with error 0 is taken as the study's reference and named in the legend, not
drawn); the error metric names the y axis (one metric per figure: --metric picks it when the
files hold several). Prints one line per series: `series=.. points=.. best_error=.. at_wall_s=..`.
Exit 0 success, 1 runtime failure (file, line and column named), 2 usage error.
"""
import argparse
import csv
import math
import sys

# Checked input and output files, the same for every plotting tool.
from femdem_plot_files import FileError, check_input, check_output, write_atomic, run_main
# --- End of the checked-files block. ---

COLUMNS = ("study", "parameter", "value", "error_metric", "error", "wall_s")


CSV_EXPECTED = "a study CSV with the columns " + ",".join(COLUMNS) + ", one line a run"


def read(paths):
    rows = []
    for path in paths:
        rows += read_one(path)
    return rows


def read_one(path):
    """The lines of one study CSV, checked: a complete line, error and wall_s numbers with
    wall_s > 0 and a finite error >= 0; a bad file gives a FileError naming the line."""
    check_input(path, CSV_EXPECTED)
    try:
        with open(path, newline="") as f:
            lines = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise FileError(f"{path}: cannot read: {getattr(e, 'strerror', None) or e}") from None
    header = [c.strip() for c in lines[0]]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise FileError(f"{path}: line 1: missing column(s) {', '.join(missing)} "
                        f"(expected {CSV_EXPECTED})")
    rows = []
    for n, cells in enumerate(lines[1:], start=2):
        if not cells:
            continue
        if len(cells) != len(header):
            raise FileError(f"{path}: line {n}: {len(cells)} values, expected {len(header)} "
                            "(one per header column; a truncated file?)")
        r = dict(zip(header, cells))
        try:
            err, wall = float(r["error"]), float(r["wall_s"])
        except ValueError:
            raise FileError(f"{path}: line {n}: error '{r['error']}', wall_s '{r['wall_s']}' "
                            "(expected numbers)") from None
        if not (wall > 0 and math.isfinite(wall) and err >= 0 and math.isfinite(err)):
            raise FileError(f"{path}: line {n}: error {err:g}, wall_s {wall:g} (expected "
                            "wall_s > 0 and a finite error >= 0)")
        rows.append(dict(r, error=err, wall_s=wall))
    if not rows:
        raise FileError(f"{path}: no data lines (expected {CSV_EXPECTED})")
    return rows


def sort_key(v):
    try:
        return (0, float(v))
    except ValueError:
        return (1, v)


def main(argv=None):
    p = argparse.ArgumentParser(prog="plot-error-time", description=__doc__.split("\n")[0])
    p.add_argument("--csv", action="append", required=True, help="study CSV (repeatable)")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--metric", help="error_metric to plot (default: the only one)")
    p.add_argument("--title", default="Error against run time")
    p.add_argument("--dpi", type=int, default=150)
    a = p.parse_args(argv)
    if a.dpi <= 0:
        p.error(f"--dpi {a.dpi}: expected a positive integer")
    return run_main("plot-error-time", lambda: plot_studies(a))


def plot_studies(a):
    rows = read(a.csv)
    metrics = sorted({r["error_metric"] for r in rows})
    metric = a.metric or (metrics[0] if len(metrics) == 1 else None)
    if metric is None:
        raise FileError(f"{', '.join(a.csv)}: several error metrics ({', '.join(metrics)}) "
                        "(expected one, or --metric to pick one)")
    rows = [r for r in rows if r["error_metric"] == metric]
    if not rows:
        raise FileError(f"{', '.join(a.csv)}: no line with error_metric {metric} "
                        f"(expected one of {', '.join(metrics)})")
    check_output(a.out)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = {}
    for r in rows:
        series.setdefault((r["study"], r["parameter"]), []).append(r)
    fig, ax = plt.subplots(figsize=(6.8, 4.8))
    markers = "osD^v<>p*h"
    for k, ((study, param), pts) in enumerate(sorted(series.items())):
        pts.sort(key=lambda r: sort_key(r["value"]))
        # An error of exactly 0 is the reference run of the study: no point on a log axis.
        refs = [r["value"] for r in pts if r["error"] == 0]
        shown = [r for r in pts if r["error"] > 0]
        if not shown:
            raise FileError(f"{', '.join(a.csv)}: series {study}: {param}: every error is 0")
        label = f"{study}: {param}" + (f" (reference {', '.join(refs)})" if refs else "")
        ax.loglog([r["wall_s"] for r in shown], [r["error"] for r in shown],
                  "-" + markers[k % len(markers)], label=label)
        for r in shown:
            ax.annotate(r["value"], (r["wall_s"], r["error"]), fontsize=7,
                        textcoords="offset points", xytext=(4, 3))
        best = min(shown, key=lambda r: r["error"])
        print(f"series={study}:{param} points={len(shown)} best_error={best['error']:.4g} "
              f"at_wall_s={best['wall_s']:.4g}")
    # Within one decade the default log labels (1.25x10^-1) are hard to read: plain numbers.
    from matplotlib.ticker import FuncFormatter

    plain = FuncFormatter(lambda v, _: f"{v:g}")
    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        if hi < 10 * lo:
            axis.set_major_formatter(plain)
            axis.set_minor_formatter(plain)
    ax.set_xlabel("run time (s, wall clock)")
    ax.set_ylabel(f"error: {metric}")
    ax.set_title(a.title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    write_atomic(a.out, lambda tmp: fig.savefig(tmp, dpi=a.dpi))
    return 0

if __name__ == "__main__":
    sys.exit(main())
