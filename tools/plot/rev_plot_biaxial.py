#!/usr/bin/python3
"""rev-plot-biaxial: stress-strain response of REV biaxial tests (the paper's Fig. 3).

Reads one or more dem-run CSV files (compression positive, stresses in units of sigma2) and
draws q/sigma2 and the volumetric strain eps_v against the axial strain eps11, every run
overlaid; optionally a second figure with the micro-structure: fraction of the reference
cement bonds still intact, coordination number (with and without rattlers) and fraction of
sliding contacts.

Prints one line per run with its peak: `run=LABEL peak_q=.. at_eps11=.. final_q=.. final_epsv=..`.
Exit 0 on success, 1 on a runtime failure, 2 on a usage error.
"""
import argparse
import os
import sys

import numpy as np

# Checked input and output files, the same for every plotting tool.
from femdem_plot_files import FileError, check_input, check_output, write_atomic, run_main
# --- End of the checked-files block. ---

NEEDED = ("eps11", "epsv", "q_over_s2")
MICRO = ("cemented_fraction", "coordination", "sliding_fraction")


CSV_EXPECTED = ("a dem-run --csv file: a header line with the columns " + ",".join(NEEDED) +
                ", then one line of numbers per output")


def read_csv(path):
    """The columns of a dem-run CSV file, checked: every line complete, every cell a number,
    the plotted columns finite; a bad file gives a FileError naming the line and the column."""
    check_input(path, CSV_EXPECTED)
    try:
        with open(path, newline="") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise FileError(f"{path}: cannot read: {getattr(e, 'strerror', None) or e} "
                        f"(expected {CSV_EXPECTED})") from None
    header = [c.strip() for c in lines[0].split(",")]
    missing = [c for c in NEEDED if c not in header]
    if missing:
        raise FileError(f"{path}: line 1: no column {', '.join(missing)} in the header "
                        f"(expected {CSV_EXPECTED})")
    if len(set(header)) != len(header):
        raise FileError(f"{path}: line 1: a column named twice in the header")
    rows, numbers = [], []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != len(header):
            raise FileError(f"{path}: line {n}: {len(cells)} values, expected {len(header)} "
                            "(one per header column; a truncated file?)")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            k = next(k for k, c in enumerate(cells) if not is_number(c))
            raise FileError(f"{path}: line {n}, column {header[k]}: '{cells[k].strip()}' is "
                            "not a number") from None
        numbers.append(n)
    if not rows:
        raise FileError(f"{path}: no data lines (expected {CSV_EXPECTED})")
    data = np.array(rows)
    run = {name: data[:, k] for k, name in enumerate(header)}
    run["_path"], run["_lines"] = path, numbers
    check_finite(run, NEEDED)
    return run


def is_number(cell):
    try:
        float(cell)
        return True
    except ValueError:
        return False


def check_finite(run, columns):
    for name in columns:
        bad = np.nonzero(~np.isfinite(run[name]))[0]
        if bad.size:
            k = bad[0]
            raise FileError(f"{run['_path']}: line {run['_lines'][k]}, column {name}: "
                            f"{run[name][k]} (expected a finite number)")


def peak(run):
    k = int(np.nanargmax(run["q_over_s2"]))
    return run["q_over_s2"][k], run["eps11"][k]


def plot_macro(runs, labels, out, layout="panels", title=None, dpi=160, mark_peak=True):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    if layout == "twin":
        fig, ax_q = plt.subplots(figsize=(7.0, 4.6), constrained_layout=True)
        ax_v = ax_q.twinx()
    else:
        fig, (ax_q, ax_v) = plt.subplots(2, 1, figsize=(6.4, 7.0), sharex=True,
                                         constrained_layout=True,
                                         gridspec_kw={"height_ratios": [3, 2]})
    handles = []
    for n, (run, label) in enumerate(zip(runs, labels)):
        c = colours[n % len(colours)]
        e = 100.0 * run["eps11"]
        (hq,) = ax_q.plot(e, run["q_over_s2"], color=c, lw=1.6, label=label)
        lv = label + r" ($\varepsilon_v$)" if layout == "twin" else label
        (hv,) = ax_v.plot(e, 100.0 * run["epsv"], color=c, lw=1.3,
                          ls="--" if layout == "twin" else "-", label=lv)
        if mark_peak:
            qp, ep = peak(run)
            ax_q.plot([100.0 * ep], [qp], marker="o", ms=5, color=c, mfc="white", zorder=5)
        handles.append(hq)
        if layout == "twin":
            handles.append(hv)
    ax_q.set_ylabel(r"deviatoric stress $q/\sigma_2 = (\sigma_1-\sigma_2)/\sigma_2$")
    ax_v.set_ylabel(r"volumetric strain $\varepsilon_v$ (%)" "\n" r"($>0$ contraction)")
    ax_v.set_xlabel(r"axial strain $\varepsilon_{11}$ (%)")
    if layout == "twin":
        ax_q.set_xlabel(r"axial strain $\varepsilon_{11}$ (%)")
    for ax in (ax_q, ax_v):
        ax.set_xlim(left=0.0)
        if layout != "twin":  # in one panel two zero lines at different heights would confuse
            ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)
    if layout != "twin":
        ax_q.grid(alpha=0.3)
        ax_v.grid(alpha=0.3)
    legend_title = "solid: $q$, dashed: $\\varepsilon_v$" if layout == "twin" else None
    if mark_peak:
        legend_title = (legend_title + "; " if legend_title else "") + "o: peak of $q$"
    ax_q.legend(handles=handles, fontsize=8.5, title=legend_title, title_fontsize=8.5,
                loc="lower left" if layout == "twin" else "best",
                bbox_to_anchor=(0.04, 0.02, 0.9, 0.9) if layout == "twin" else None)
    ax_q.set_title(title or r"REV biaxial test ($\sigma_{22} = \sigma_2$, compression positive)",
                   fontsize=11)
    write_atomic(out, lambda tmp: fig.savefig(tmp, dpi=dpi))
    plt.close(fig)


def check_micro(run):
    missing = [c for c in MICRO if c not in run]
    if missing:
        raise FileError(f"{run['_path']}: line 1: no column {', '.join(missing)} (expected "
                        f"the micro-structure columns {','.join(MICRO)} for --micro-out)")
    check_finite(run, MICRO)


def plot_micro(runs, labels, out, title=None, dpi=160):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 8.0), sharex=True, constrained_layout=True)
    for n, (run, label) in enumerate(zip(runs, labels)):
        c = colours[n % len(colours)]
        e = 100.0 * run["eps11"]
        axes[0].plot(e, run["cemented_fraction"], color=c, lw=1.5, label=label)
        axes[1].plot(e, run["coordination"], color=c, lw=1.5)
        if "coordination_without_rattlers" in run:
            axes[1].plot(e, run["coordination_without_rattlers"], color=c, lw=1.1, ls="--")
        axes[2].plot(e, 100.0 * run["sliding_fraction"], color=c, lw=1.2, label=label)
    axes[0].set_ylabel("intact cement bonds\n(fraction of the reference)")
    axes[0].set_ylim(0.0, 1.05)
    axes[1].set_ylabel("coordination number $z$")
    axes[2].set_ylabel("sliding contacts (%)")
    axes[2].set_xlabel(r"axial strain $\varepsilon_{11}$ (%)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.set_xlim(left=0.0)
    from matplotlib.lines import Line2D

    axes[0].legend(fontsize=8.5)
    axes[1].legend(handles=[Line2D([], [], color="0.2", lw=1.5, label="all grains"),
                            Line2D([], [], color="0.2", lw=1.1, ls="--",
                                   label="without rattlers (grains with < 2 contacts, removed iteratively)")],
                   fontsize=8.5)
    axes[0].set_title(title or "REV biaxial test: micro-structure", fontsize=11)
    write_atomic(out, lambda tmp: fig.savefig(tmp, dpi=dpi))
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="rev-plot-biaxial",
        description="Plot q/sigma2 and eps_v against eps11 for dem-run biaxial CSV files "
                    "(the paper's Fig. 3), runs overlaid; optionally the micro-structure "
                    "(intact cement, coordination, sliding) in a second figure.")
    p.add_argument("--csv", action="append", required=True,
                   help="dem-run --csv file; repeat for several runs")
    p.add_argument("--label", action="append", default=None,
                   help="legend label of each run, in --csv order [default: file names]")
    p.add_argument("--out", required=True, help="stress-strain figure (PNG, PDF, SVG)")
    p.add_argument("--micro-out", default=None, help="also draw the micro-structure figure")
    p.add_argument("--layout", choices=("panels", "twin"), default="panels",
                   help="panels: q above, eps_v below [default]; twin: one panel, eps_v on "
                        "the right axis")
    p.add_argument("--title", default=None, help="title of the stress-strain figure")
    p.add_argument("--no-peak", action="store_true", help="do not mark the peak of q")
    p.add_argument("--dpi", type=int, default=160, help="resolution [160]")
    args = p.parse_args(argv)
    labels = args.label or []
    if labels and len(labels) != len(args.csv):
        p.error(f"{len(labels)} --label for {len(args.csv)} --csv")
    if args.dpi <= 0:
        p.error(f"--dpi {args.dpi}: expected a positive integer")
    if not labels:
        labels = [os.path.splitext(os.path.basename(c))[0] for c in args.csv]
    return run_main("rev-plot-biaxial", lambda: plot_all(args, labels))


def plot_all(args, labels):
    # Everything is read and checked before anything is drawn or written.
    runs = [read_csv(c) for c in args.csv]
    outs = [args.out] + ([args.micro_out] if args.micro_out else [])
    for out in outs:
        check_output(out)
    if args.micro_out:
        for run in runs:
            check_micro(run)
    plot_macro(runs, labels, args.out, layout=args.layout, title=args.title, dpi=args.dpi,
               mark_peak=not args.no_peak)
    if args.micro_out:
        plot_micro(runs, labels, args.micro_out, dpi=args.dpi)
    for run, label in zip(runs, labels):
        qp, ep = peak(run)
        print(f"run={label.replace(' ', '_')} points={run['eps11'].size} peak_q={qp:.6g} "
              f"at_eps11={ep:.6g} final_q={run['q_over_s2'][-1]:.6g} "
              f"final_epsv={run['epsv'][-1]:.6g}")
    return 0

if __name__ == "__main__":
    sys.exit(main())
