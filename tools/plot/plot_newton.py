#!/usr/bin/python3
"""plot-newton: Newton convergence history, relative residual against iteration per increment.

Reads the log of a run with per-iteration lines: `fem-run --log-level debug` or
`femdem run --log-level debug` written to a file (`2> run.log`), or the scenes' own iteration
log (`    it K  |R| = ..  |R|/ref = ..`). An increment's iterations are the lines between two
increment lines; a restart at iteration 0 without an increment line in between is a cut step
(drawn dashed). Optionally --history (history.csv of fem-run or femdem run) adds a panel with
the Newton iterations of every increment.
Prints `increments=.. iterations=.. cut_attempts=.. worst_final_residual=..`. Exit 0 success,
1 runtime failure, 2 usage error.
"""
import argparse
import csv
import math
import re
import sys

import numpy as np

# Checked input and output files, the same for every plotting tool.
from femdem_plot_files import FileError, check_input, check_output, write_atomic, run_main
# --- End of the checked-files block. ---

PROGRESS = re.compile(r"newton (\d+)\s+\|R\| (\S+)\s+\|R\|/ref (\S+)")
SCENE_LOG = re.compile(r"^\s+it (\d+)\s+\|R\| = (\S+)\s+\|R\|/ref = (\S+)")
INCREMENT = re.compile(r"(?:^|: )increment\s+(\d+)\b")


def parse_log(path):
    """Returns [(increment, [relative residuals], cut)] in log order."""
    attempts, current = [], []

    def close(increment):
        if current:
            attempts.append([increment, list(current), False])
            current.clear()

    with open(path, errors="replace") as f:
        for n, line in enumerate(f, start=1):
            m = PROGRESS.search(line) or SCENE_LOG.search(line)
            if m:
                it = int(m.group(1))
                if it == 0 and current:  # restarted without converging: a cut attempt
                    attempts.append([None, list(current), True])
                    current.clear()
                try:  # nan or inf (a diverged attempt) is kept: it is what the run did
                    current.append(float(m.group(3)))
                except ValueError:
                    raise FileError(f"{path}: line {n}: relative residual '{m.group(3)}' is not "
                                    "a number") from None
                continue
            m = INCREMENT.search(line)
            if m and current and ("iterations" in line or "newton" in line):
                close(int(m.group(1)))
    if current:
        attempts.append([None, list(current), True])
    # Cut attempts belong to the increment that follows them.
    nxt = None
    for a in reversed(attempts):
        if a[0] is not None:
            nxt = a[0]
        elif nxt is not None:
            a[0] = nxt
    return [a for a in attempts if a[0] is not None]


LOG_EXPECTED = ("a run log with Newton iteration lines (fem-run or femdem run --log-level debug, "
                "stderr redirected to the file)")
HISTORY_EXPECTED = ("a history.csv of fem-run or femdem run, with columns "
                    "increment,newton_iterations")


def read_history(path):
    """The numeric columns increment, newton_iterations (and cuts, if present) of a history.csv,
    checked line by line: a truncated or malformed file gives a FileError naming the line."""
    check_input(path, HISTORY_EXPECTED)
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise FileError(f"{path}: cannot read: {getattr(e, 'strerror', None) or e}") from None
    header = [c.strip() for c in rows[0]]
    wanted = [c for c in ("increment", "newton_iterations", "cuts") if c in header]
    if "increment" not in wanted or "newton_iterations" not in wanted:
        raise FileError(f"{path}: line 1: no column increment or newton_iterations "
                        f"(expected {HISTORY_EXPECTED})")
    columns = {c: [] for c in wanted}
    for n, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            raise FileError(f"{path}: line {n}: {len(row)} values, expected {len(header)} "
                            "(one per header column; a truncated file?)")
        for c in wanted:
            cell = row[header.index(c)].strip()
            try:
                v = float(cell)
            except ValueError:
                v = float("nan")
            if not math.isfinite(v):
                raise FileError(f"{path}: line {n}, column {c}: '{cell}' (expected a finite "
                                "number)")
            columns[c].append(v)
    if not columns["increment"]:
        raise FileError(f"{path}: no data lines (expected {HISTORY_EXPECTED})")
    return {c: np.array(v) for c, v in columns.items()}


def main(argv=None):
    p = argparse.ArgumentParser(prog="plot-newton", description=__doc__.split("\n")[0])
    p.add_argument("--log", required=True, help="run log with Newton iteration lines")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--history", help="history.csv with a newton_iterations column")
    p.add_argument("--tolerance", type=float, help="residual tolerance, drawn as a line")
    p.add_argument("--title", default="Newton convergence")
    p.add_argument("--dpi", type=int, default=150)
    a = p.parse_args(argv)
    if a.dpi <= 0:
        p.error(f"--dpi {a.dpi}: expected a positive integer")
    return run_main("plot-newton", lambda: plot_log(a))


def plot_log(a):
    # Every input read and checked, and the output's folder, before anything is drawn.
    check_input(a.log, LOG_EXPECTED)
    try:
        attempts = parse_log(a.log)
    except OSError as e:
        raise FileError(f"{a.log}: cannot read: {e.strerror or e}") from None
    if not attempts:
        raise FileError(f"{a.log}: no Newton iteration lines (expected {LOG_EXPECTED})")
    hist = read_history(a.history) if a.history else None
    check_output(a.out)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ncols = 2 if hist is not None else 1
    fig, axes = plt.subplots(1, ncols, figsize=(6.2 * ncols, 4.4), squeeze=False)
    ax = axes[0, 0]
    increments = sorted({a_[0] for a_ in attempts})
    cmap = plt.get_cmap("viridis")
    lo, hi = min(increments), max(increments)
    for inc, res, cut in attempts:
        colour = cmap(0.0 if hi == lo else (inc - lo) / (hi - lo))
        ax.semilogy(range(len(res)), res, "--" if cut else "-o", color=colour, ms=3,
                    lw=0.9 if cut else 1.2, alpha=0.6 if cut else 0.9)
    if a.tolerance:
        ax.axhline(a.tolerance, color="crimson", lw=1, ls=":", label="tolerance")
        ax.legend(loc="upper right", fontsize=8)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(lo, hi))
    fig.colorbar(sm, ax=ax).set_label("increment")
    ax.set_xlabel("Newton iteration")
    ax.set_ylabel(r"relative residual $\|R\| / \|f\|$ (-)")
    ax.set_title(a.title + " (dashed: attempts cut)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    if hist is not None:
        ax2 = axes[0, 1]
        ax2.bar(hist["increment"], hist["newton_iterations"], color="steelblue",
                label="Newton iterations")
        if "cuts" in hist and hist["cuts"].sum() > 0:
            ax2.bar(hist["increment"], hist["cuts"], bottom=hist["newton_iterations"],
                    color="orange", label="step cuts")
        ax2.set_xlabel("increment")
        ax2.set_ylabel("iterations per increment")
        ax2.legend(fontsize=8)
        ax2.set_title("iterations per converged increment", fontsize=10)
    fig.tight_layout()
    write_atomic(a.out, lambda tmp: fig.savefig(tmp, dpi=a.dpi))
    finals = [res[-1] for _, res, cut in attempts if not cut]
    print(f"increments={len(increments)} iterations={sum(len(r) for _, r, _ in attempts)} "
          f"cut_attempts={sum(1 for *_, c in attempts if c)} "
          f"worst_final_residual={max(finals) if finals else float('nan'):.3g}")
    return 0

if __name__ == "__main__":
    sys.exit(main())
