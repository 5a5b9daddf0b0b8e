#!/usr/bin/python3
"""Bad inputs and outputs of the plotting tools (tools/plot), one tool a run:

  check_bad_inputs.py --bin BIN_DIR --work DIR TOOL

TOOL is dem-draw, rev-plot-biaxial, fem-plot-map, plot-newton, plot-error-time or
make-figures (make-rev-figures and make-all-figures, with --build BUILD_DIR). Every case is run
against files made here (small valid ones, then each broken one way: empty, truncated, wrong
header, a cell that is not a number, NaN, a folder, a missing file, an HDF5 file of another
kind; an output in a missing folder, in /proc, a folder, an unknown picture type) and must:
exit 1 (2 for a usage error), print no traceback, print one line `TOOL: FILE: ...` naming the
file at fault, leave the existing output byte for byte as it was and no temporary beside it.
The valid case must exit 0 and write a PNG. Prints one line per case and PASS at the end.
"""
import argparse
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

SENTINEL = b"an earlier picture that a failed run must leave as it is\n"
failures = []


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def truncated_copy(src, dst, keep):
    with open(src, "rb") as f:
        data = f.read()
    with open(dst, "wb") as f:
        f.write(data[:keep(len(data))])
    return dst


def run_case(tool, name, args, named, out, exit_code=1):
    """Run `tool args`; `named` is the file the message must name; `out` the output that must
    stay untouched (None: no output check)."""
    if out and os.path.isdir(os.path.dirname(out) or "."):
        with open(out, "wb") as f:
            f.write(SENTINEL)
    before = set(os.listdir(os.path.dirname(out) or ".")) if out and os.path.exists(out) else None
    p = subprocess.run([tool] + args, capture_output=True, text=True, timeout=120)
    prog = os.path.basename(tool)
    err = p.stderr.strip()
    problems = []
    if p.returncode != exit_code:
        problems.append(f"exit {p.returncode}, expected {exit_code}")
    if "Traceback" in p.stderr or "Traceback" in p.stdout:
        problems.append("a Python traceback")
    if exit_code == 1:
        lines = err.splitlines()
        if len(lines) != 1 or not lines[0].startswith(prog + ": "):
            problems.append(f"expected one line '{prog}: ...' on stderr")
        if named not in err:
            problems.append(f"the message does not name {named}")
    if out and before is not None:
        with open(out, "rb") as f:
            if f.read() != SENTINEL:
                problems.append(f"{out} was changed")
        after = set(os.listdir(os.path.dirname(out) or "."))
        if after != before:
            problems.append(f"left beside the output: {', '.join(sorted(after - before))}")
    status = "FAIL" if problems else "ok  "
    print(f"{status} {prog} {name}: exit {p.returncode}: {err.splitlines()[-1] if err else ''}")
    if problems:
        failures.append(f"{prog} {name}: {'; '.join(problems)}")
        print(f"     {'; '.join(problems)}\n     stderr: {p.stderr.strip()!r}")


def run_good(tool, args, out):
    p = subprocess.run([tool] + args, capture_output=True, text=True, timeout=300)
    with open(out, "rb") as f:
        png = f.read(8) == b"\x89PNG\r\n\x1a\n"
    ok = p.returncode == 0 and png and "Traceback" not in p.stderr
    print(f"{'ok  ' if ok else 'FAIL'} {os.path.basename(tool)} valid input: exit {p.returncode}, "
          f"{'a PNG' if png else 'no PNG'} in {out}")
    if not ok:
        failures.append(f"{tool} valid input: exit {p.returncode}: {p.stderr.strip()!r}")


def output_cases(tool, args_for, d, good_input):
    """The output-side cases, on a valid input: args_for(input, out) -> arguments."""
    os.makedirs(os.path.join(d, "a-folder.png"), exist_ok=True)
    cases = [("output in a missing folder", os.path.join(d, "missing", "x.png")),
             ("output in /proc", "/proc/femdem-x.png"),
             ("output is a folder", os.path.join(d, "a-folder.png")),
             ("output of unknown type", os.path.join(d, "out.txt"))]
    for name, out in cases:
        keep = out if name == "output of unknown type" else None
        run_case(tool, name, args_for(good_input, out), out, keep)


def input_cases(tool, args_for, d, cases):
    out = os.path.join(d, "out.png")
    for name, path in cases:
        run_case(tool, name, args_for(path, out), path, out)


def common_files(d):
    os.makedirs(os.path.join(d, "a-folder"), exist_ok=True)
    return [("missing file", os.path.join(d, "missing.input")),
            ("a folder", os.path.join(d, "a-folder")),
            ("empty file", write(os.path.join(d, "empty.input"), ""))]


def other_hdf5(d):
    path = os.path.join(d, "other.h5")
    with h5py.File(path, "w") as f:
        f["x"] = np.arange(3.0)
    return path


# ---------------------------------------------------------------- dem-draw
def make_rev(path, nan=False, bad_index=False):
    """Two touching grains in a unit cell, written as libdem writes /rev (format 1)."""
    with h5py.File(path, "w") as f:
        g = f.create_group("rev")
        g.attrs["format"] = "femdem-rev"
        g.attrs["format_version"] = np.int32(1)
        g["radius"] = np.array([0.26, 0.26])
        g["sx"] = np.array([0.25, 0.75 if not nan else np.nan])
        g["sy"] = np.array([0.5, 0.5])
        for k in ("h", "h_reference"):
            g[k] = np.array([1.0, 0.0, 0.0, 1.0])
        g["remap"] = np.array([1, 0, 0, 1], dtype=np.int32)
        g["pair_first"] = np.array([0], dtype=np.uint32)
        g["pair_second"] = np.array([1 if not bad_index else 7], dtype=np.uint32)
        g["pair_flags"] = np.array([3], dtype=np.uint8)
        g["tangential_force"] = np.array([0.0])
        g["scalars"] = np.array([1000.0, 500.0, 0.5, 1.0, 0.1, 1e-3, 0.1, 0.0])
    return path


def check_dem_draw(tool, d):
    good = make_rev(os.path.join(d, "rev.h5"))
    args = lambda rev, out: ["--rev", rev, "--out", out]
    run_good(tool, args(good, os.path.join(d, "good.png")), os.path.join(d, "good.png"))
    nonrev = os.path.join(d, "not-rev-format.h5")
    shutil.copy(good, nonrev)
    with h5py.File(nonrev, "r+") as f:
        f["rev"].attrs["format"] = "something-else"
    no_sx = os.path.join(d, "no-sx.h5")
    shutil.copy(good, no_sx)
    with h5py.File(no_sx, "r+") as f:
        del f["rev/sx"]
    cases = common_files(d) + [
        ("truncated HDF5", truncated_copy(good, os.path.join(d, "truncated.h5"), lambda n: n // 2)),
        ("a CSV, not HDF5", write(os.path.join(d, "text.h5"), "eps11,epsv\n0,0\n")),
        ("HDF5 without /rev", other_hdf5(d)),
        ("/rev of another format", nonrev),
        ("a dataset missing", no_sx),
        ("NaN coordinate", make_rev(os.path.join(d, "nan.h5"), nan=True)),
        ("grain index out of range", make_rev(os.path.join(d, "bad-index.h5"), bad_index=True))]
    input_cases(tool, args, d, cases)
    output_cases(tool, args, d, good)
    seg = os.path.join(d, "segments.csv")
    with open(seg, "wb") as f:
        f.write(SENTINEL)
    run_case(tool, "segments in a missing folder",
             args(good, os.path.join(d, "out.png")) + ["--segments-out",
                                                       os.path.join(d, "missing", "s.csv")],
             os.path.join(d, "missing", "s.csv"), os.path.join(d, "out.png"))
    run_case(tool, "usage: no --out", ["--rev", good], None, None, exit_code=2)


# ---------------------------------------------------------------- CSV tools
def csv_cases(d, header, rows, cell_column):
    """Broken variants of a valid CSV: truncated in the middle of its last line, wrong header,
    a cell that is not a number, a NaN, and an HDF5 file given as a CSV."""
    text = header + "\n" + "\n".join(rows) + "\n"
    good = write(os.path.join(d, "good.csv"), text)
    half = text[: len(text) - len(rows[-1]) // 2 - 1]
    k = header.split(",").index(cell_column)

    def with_cell(value):
        cells = rows[1].split(",")
        cells[k] = value
        return header + "\n" + "\n".join([rows[0], ",".join(cells)] + rows[2:]) + "\n"

    return good, common_files(d) + [
        ("truncated CSV (half a line)", write(os.path.join(d, "truncated.csv"), half)),
        ("wrong header", write(os.path.join(d, "header.csv"),
                               "a,b,c\n" + "\n".join(rows) + "\n")),
        ("non-numeric cell", write(os.path.join(d, "word.csv"), with_cell("abc"))),
        ("NaN cell", write(os.path.join(d, "nan.csv"), with_cell("nan"))),
        ("an HDF5 file as CSV", other_hdf5(d))]


def check_rev_plot_biaxial(tool, d):
    header = "eps11,epsv,q_over_s2,cemented_fraction,coordination,sliding_fraction"
    rows = ["0,0,0,1,4,0", "0.01,0.001,1.2,0.9,3.9,0.1", "0.02,0.002,0.8,0.7,3.5,0.2"]
    good, cases = csv_cases(d, header, rows, "q_over_s2")
    args = lambda csv, out: ["--csv", csv, "--out", out]
    run_good(tool, args(good, os.path.join(d, "good.png")), os.path.join(d, "good.png"))
    input_cases(tool, args, d, cases)
    output_cases(tool, args, d, good)
    # --micro-out on a file without the micro-structure columns: neither figure is written.
    plain = write(os.path.join(d, "no-micro.csv"), "eps11,epsv,q_over_s2\n0,0,0\n0.01,0,1\n")
    micro = os.path.join(d, "micro.png")
    with open(micro, "wb") as f:
        f.write(SENTINEL)
    run_case(tool, "no micro columns for --micro-out",
             args(plain, os.path.join(d, "out.png")) + ["--micro-out", micro], plain,
             os.path.join(d, "out.png"))
    run_case(tool, "usage: --dpi 0", args(good, os.path.join(d, "out.png")) + ["--dpi", "0"],
             None, None, exit_code=2)


def check_plot_error_time(tool, d):
    header = "study,parameter,value,error_metric,error,wall_s"
    rows = ["s,dt,0.1,e,0.5,1.0", "s,dt,0.05,e,0.2,2.0", "s,dt,0.02,e,0.1,5.0"]
    good, cases = csv_cases(d, header, rows, "error")
    args = lambda csv, out: ["--csv", csv, "--out", out]
    run_good(tool, args(good, os.path.join(d, "good.png")), os.path.join(d, "good.png"))
    input_cases(tool, args, d, cases)
    output_cases(tool, args, d, good)


def check_plot_newton(tool, d):
    log = "".join(f"[debug] newton {k}  |R| {r}  |R|/ref {r}\n" for k, r in
                  enumerate((1.0, 1e-2, 1e-5))) + "fem-run: increment 1 converged in 2 newton " \
        "iterations\n"
    good_log = write(os.path.join(d, "run.log"), log)
    header = "increment,time,newton_iterations,cuts"
    rows = ["1,0.1,2,0", "2,0.2,3,0", "3,0.3,2,1"]
    good_hist, hist_cases = csv_cases(d, header, rows, "newton_iterations")
    args = lambda hist, out: ["--log", good_log, "--history", hist, "--out", out]
    run_good(tool, args(good_hist, os.path.join(d, "good.png")), os.path.join(d, "good.png"))
    input_cases(tool, args, d, hist_cases)
    log_args = lambda log_, out: ["--log", log_, "--out", out]
    os.makedirs(os.path.join(d, "log-folder"), exist_ok=True)
    input_cases(tool, log_args, d, [
        ("missing log", os.path.join(d, "missing.log")),
        ("log is a folder", os.path.join(d, "log-folder")),
        ("empty log", write(os.path.join(d, "empty.log"), "")),
        ("log without iteration lines", write(os.path.join(d, "other.log"), "hello\n")),
        ("an HDF5 file as log", other_hdf5(d)),
        ("log with a non-numeric residual",
         write(os.path.join(d, "word.log"), log.replace("|R|/ref 0.01", "|R|/ref abc")))])
    output_cases(tool, log_args, d, good_log)


def make_results(path, nan=False, fmt="femdem-fem-results"):
    """A one-element Q4 results file as libfem's ResultsWriter writes it (docs/formats.md)."""
    with h5py.File(path, "w") as f:
        f.attrs["format"] = fmt
        f.attrs["version"] = np.int32(1)
        f["mesh/nodes"] = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]])
        f["mesh/connectivity"] = np.array([[0, 1, 2, 3]], dtype=np.int64)
        for key, top in (("0", 0.0), ("1", -0.06)):
            inc = f.create_group(f"increments/{key}")
            inc.attrs["time"] = float(key)
            inc["displacement"] = np.array([[0, 0], [0, 0], [0, top], [0, top]], float)
            inc["cell/strain_deviator_J2"] = np.array([np.nan if nan and key == "1" else 1e-4])
    return path


def check_fem_plot_map(tool, d):
    good = make_results(os.path.join(d, "results.h5"))
    args = lambda res, out: ["--results", res, "--out", out]
    run_good(tool, args(good, os.path.join(d, "good.png")), os.path.join(d, "good.png"))
    cases = common_files(d) + [
        ("truncated HDF5", truncated_copy(good, os.path.join(d, "truncated.h5"), lambda n: n // 2)),
        ("a CSV, not HDF5", write(os.path.join(d, "text.h5"), "a,b\n1,2\n")),
        ("HDF5 of another kind", other_hdf5(d)),
        ("a REV, not results", make_rev(os.path.join(d, "rev.h5"))),
        ("NaN field", make_results(os.path.join(d, "nan.h5"), nan=True))]
    input_cases(tool, args, d, cases)
    output_cases(tool, args, d, good)


def check_make_figures(bin_dir, d, build):
    for tool in ("make-rev-figures", "make-all-figures"):
        path = os.path.join(bin_dir, tool)
        run_case(path, "usage: no arguments", [], None, None, exit_code=2)
        run_case(path, "missing build folder", [os.path.join(d, "no-build"), d],
                 os.path.join(d, "no-build"), None)
        run_case(path, "a file as build folder", [write(os.path.join(d, "f"), "x"), d],
                 os.path.join(d, "f"), None)
        run_case(path, "output folder in /proc", [build, "/proc/femdem-figures"],
                 "/proc/femdem-figures", None)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bin", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--build", help="build folder (make-figures)")
    p.add_argument("tool")
    a = p.parse_args()
    d = os.path.join(a.work, a.tool)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    tool = os.path.join(a.bin, a.tool)
    checks = {"dem-draw": check_dem_draw, "rev-plot-biaxial": check_rev_plot_biaxial,
              "fem-plot-map": check_fem_plot_map, "plot-newton": check_plot_newton,
              "plot-error-time": check_plot_error_time}
    if a.tool == "make-figures":
        check_make_figures(a.bin, d, a.build)
    else:
        checks[a.tool](tool, d)
    if failures:
        print(f"FAILED: {len(failures)} case(s):\n  " + "\n  ".join(failures))
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
