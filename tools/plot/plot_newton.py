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
import os
import re
import sys

import numpy as np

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
        for line in f:
            m = PROGRESS.search(line) or SCENE_LOG.search(line)
            if m:
                it = int(m.group(1))
                if it == 0 and current:  # restarted without converging: a cut attempt
                    attempts.append([None, list(current), True])
                    current.clear()
                current.append(float(m.group(3)))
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


def main(argv=None):
    p = argparse.ArgumentParser(prog="plot-newton", description=__doc__.split("\n")[0])
    p.add_argument("--log", required=True, help="run log with Newton iteration lines")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--history", help="history.csv with a newton_iterations column")
    p.add_argument("--tolerance", type=float, help="residual tolerance, drawn as a line")
    p.add_argument("--title", default="Newton convergence")
    p.add_argument("--dpi", type=int, default=150)
    a = p.parse_args(argv)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        if not os.path.isfile(a.log):
            raise RuntimeError(f"{a.log}: no such file")
        attempts = parse_log(a.log)
        if not attempts:
            raise RuntimeError(f"{a.log}: no Newton iteration lines (run with --log-level "
                               "debug, redirecting stderr to the log)")
        hist = None
        if a.history:
            hist = np.genfromtxt(a.history, delimiter=",", names=True)
            if hist.dtype.names is None or "newton_iterations" not in hist.dtype.names:
                raise RuntimeError(f"{a.history}: no column newton_iterations")
            hist = np.atleast_1d(hist)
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
            if "cuts" in hist.dtype.names and hist["cuts"].sum() > 0:
                ax2.bar(hist["increment"], hist["cuts"], bottom=hist["newton_iterations"],
                        color="orange", label="step cuts")
            ax2.set_xlabel("increment")
            ax2.set_ylabel("iterations per increment")
            ax2.legend(fontsize=8)
            ax2.set_title("iterations per converged increment", fontsize=10)
        fig.tight_layout()
        tmp = a.out + ".tmp.png"
        fig.savefig(tmp, dpi=a.dpi)
        os.replace(tmp, a.out)
        finals = [res[-1] for _, res, cut in attempts if not cut]
        print(f"increments={len(increments)} iterations={sum(len(r) for _, r, _ in attempts)} "
              f"cut_attempts={sum(1 for *_, c in attempts if c)} "
              f"worst_final_residual={max(finals) if finals else float('nan'):.3g}")
    except (OSError, RuntimeError, ValueError) as e:
        print(f"plot-newton: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
