#!/usr/bin/python3
"""Checks of the plotting tools (run by ctest, see CMakeLists.txt here).

  check_plot.py draw --tool DEM_DRAW --rev REV.h5 --out PNG --segments CSV
      runs dem-draw and checks, against an independent reading of the REV file, that the
      contacts it reports and the force lines it draws are the touching contacts, with the
      right colours, pieces inside the cell and piece lengths adding up to the branch length;
      and that the PNG is a real picture.
  check_plot.py biaxial --tool REV_PLOT_BIAXIAL --csv A.csv [--csv B.csv] --out PNG --micro PNG
      runs rev-plot-biaxial and checks its pictures and the peaks it reports.
  check_plot.py png FILE...
      checks that each file is a non-trivial PNG.
  check_plot.py usage --tool TOOL
      checks the exit codes: 2 without arguments, 1 on a missing input file.
"""
import argparse
import os
import re
import subprocess
import sys

import numpy as np


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def check_png(path, min_colours=3):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg

    if not os.path.isfile(path):
        fail(f"{path} was not written")
    if os.path.getsize(path) < 5000:
        fail(f"{path}: only {os.path.getsize(path)} bytes")
    img = mpimg.imread(path)
    if img.ndim != 3 or img.shape[0] < 200 or img.shape[1] < 200:
        fail(f"{path}: unexpected image shape {img.shape}")
    rgb = img[..., :3]
    if float(rgb.std()) < 0.02:
        fail(f"{path}: image is (nearly) uniform, std {rgb.std():.4f}")
    background = np.all(rgb > 0.97, axis=-1).mean()
    if background > 0.995:
        fail(f"{path}: {100 * background:.2f} % of the pixels are white")
    colours = np.unique((rgb * 15).round().astype(np.int32).reshape(-1, 3), axis=0).shape[0]
    if colours < min_colours:
        fail(f"{path}: only {colours} distinct colours")
    print(f"ok {path}: {img.shape[1]}x{img.shape[0]}, std {rgb.std():.3f}, "
          f"{100 * (1 - background):.1f} % not white, {colours} colour bins")
    return rgb


def colour_pixels(rgb, which):
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    if which == "red":
        m = (r > 0.7) & (g < 0.35) & (b < 0.35)
    elif which == "green":
        m = (g > 0.45) & (r < 0.35) & (b < 0.4)
    else:
        m = (b > 0.6) & (r < 0.35) & (g < 0.5)
    return int(m.sum())


def reference_contacts(path):
    """Independent reading of the REV: touching pairs, branch vectors, f_n, cement."""
    import h5py

    with h5py.File(path, "r") as f:
        g = f["rev"]
        r = g["radius"][()]
        s = np.vstack([g["sx"][()], g["sy"][()]])
        h = g["h"][()].reshape(2, 2)
        i = g["pair_first"][()].astype(int)
        j = g["pair_second"][()].astype(int)
        flags = g["pair_flags"][()]
        kn, fc = g["scalars"][0], g["scalars"][3]
    ds = s[:, j] - s[:, i]
    ds -= np.round(ds)
    l = h @ ds
    delta = r[i] + r[j] - np.hypot(l[0], l[1])
    touching = (flags & 1) != 0
    if np.any(touching != (delta > 0)):
        fail(f"{path}: touching flag and overlap disagree at "
             f"{int(np.sum(touching != (delta > 0)))} pairs")
    cemented = (flags & 2) != 0
    fn = kn * delta - np.where(cemented, fc, 0.0)
    t = touching
    return {"i": i[t], "j": j[t], "length": np.hypot(l[0], l[1])[t], "fn": fn[t],
            "cemented": cemented[t], "h": h, "n": r.size}


def run_tool(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(p.stdout)
    sys.stderr.write(p.stderr)
    if p.returncode != 0:
        fail(f"{' '.join(cmd)} exited with {p.returncode}")
    return p.stdout


def cmd_draw(a):
    out = run_tool([a.tool, "--rev", a.rev, "--out", a.out, "--segments-out", a.segments,
                    "--title", "test picture"])
    m = re.search(r"^red=(\d+) green=(\d+) blue=(\d+)$", out, re.M)
    if not m:
        fail("no `red=.. green=.. blue=..` line on stdout")
    red, green, blue = map(int, m.groups())
    m = re.search(r"touching=(\d+) lines=(\d+) pieces=(\d+)", out)
    if not m:
        fail("no `touching=.. lines=.. pieces=..` line on stdout")
    touching, lines, pieces = map(int, m.groups())

    ref = reference_contacts(a.rev)
    n_touch = ref["fn"].size
    exp_red = int(np.sum(ref["cemented"] & (ref["fn"] >= 0)))
    exp_blue = int(np.sum(ref["cemented"] & (ref["fn"] < 0)))
    exp_green = int(np.sum(~ref["cemented"]))
    if n_touch == 0:
        fail("the test REV has no contacts")
    if touching != n_touch:
        fail(f"dem-draw reports {touching} touching contacts, the file has {n_touch}")
    if (red, green, blue) != (exp_red, exp_green, exp_blue):
        fail(f"colour counts {(red, green, blue)}, expected {(exp_red, exp_green, exp_blue)}")
    if red + green + blue != touching:
        fail("colour counts do not add up to the touching contacts")
    if lines != touching:
        fail(f"{lines} force lines drawn for {touching} touching contacts")

    seg = np.genfromtxt(a.segments, delimiter=",", names=True, dtype=None, encoding="utf-8")
    seg = np.atleast_1d(seg)
    if seg.size != pieces:
        fail(f"{seg.size} pieces in {a.segments}, stdout says {pieces}")
    contacts = np.unique(seg["contact"])
    if contacts.size != touching or contacts.min() != 0 or contacts.max() != touching - 1:
        fail(f"the drawn lines cover {contacts.size} contacts, not the {touching} touching ones")
    # Each contact once at least; a contact across the boundary in two or more pieces.
    if pieces < touching:
        fail("fewer pieces than contacts")
    # Colour of each line against the reference classification.
    exp_colour = np.where(~ref["cemented"], "green", np.where(ref["fn"] >= 0, "red", "blue"))
    bad = seg["colour"] != exp_colour[seg["contact"]]
    if np.any(bad):
        fail(f"{int(bad.sum())} pieces have the wrong colour")
    if np.any(seg["grain_first"] != ref["i"][seg["contact"]]) or \
            np.any(seg["grain_second"] != ref["j"][seg["contact"]]):
        fail("pieces name the wrong grains")
    if not np.allclose(seg["f_n"], ref["fn"][seg["contact"]], rtol=1e-6, atol=1e-9):
        fail("f_n of the pieces differ from the file's")
    # Pieces are the minimum-image segment clipped to the cell: their lengths add up to |l|.
    length = np.hypot(seg["x2_end"] - seg["x2_start"], seg["x1_end"] - seg["x1_start"])
    total = np.bincount(seg["contact"], weights=length, minlength=touching)
    err = np.abs(total - ref["length"]).max()
    if err > 1e-6:
        fail(f"piece lengths differ from the branch lengths by up to {err:.3g}")
    # Every end point inside the cell (reduced coordinates in [0,1], plot coords are x2, x1).
    hinv = np.linalg.inv(ref["h"])
    for end in ("start", "end"):
        x = np.vstack([seg[f"x1_{end}"], seg[f"x2_{end}"]])
        sr = hinv @ x
        if sr.min() < -1e-7 or sr.max() > 1 + 1e-7:
            fail(f"a piece {end} lies outside the cell (reduced {sr.min():.3g}..{sr.max():.3g})")
    crossing = int(np.sum(np.bincount(seg["contact"]) > 1))
    print(f"ok contacts: {touching} touching = {lines} lines ({pieces} pieces, {crossing} "
          f"across the boundary); red={red} green={green} blue={blue}")

    check_png(a.out)
    # Without the legend (which shows every colour), a colour is in the picture iff some
    # contact has it.
    bare = os.path.splitext(a.out)[0] + "-nolegend.png"
    run_tool([a.tool, "--rev", a.rev, "--out", bare, "--no-legend", "--min-width", "1"])
    rgb = check_png(bare)
    for name, count in (("red", red), ("green", green), ("blue", blue)):
        px = colour_pixels(rgb, name)
        if (count > 0) != (px > 0):
            fail(f"{count} {name} contacts but {px} {name} pixels in {bare}")
        print(f"ok {name}: {count} contacts, {px} pixels")


def cmd_biaxial(a):
    cmd = [a.tool]
    for k, c in enumerate(a.csv):
        cmd += ["--csv", c, "--label", f"run {k + 1}"]
    cmd += ["--out", a.out, "--micro-out", a.micro]
    out = run_tool(cmd)
    peaks = re.findall(r"^run=(\S+) points=(\d+) peak_q=(\S+) at_eps11=(\S+)", out, re.M)
    if len(peaks) != len(a.csv):
        fail(f"{len(peaks)} run lines on stdout for {len(a.csv)} CSV files")
    for (label, points, q, e), path in zip(peaks, a.csv):
        data = np.genfromtxt(path, delimiter=",", names=True)
        k = int(np.argmax(data["q_over_s2"]))
        if int(points) != data.size or abs(float(q) - data["q_over_s2"][k]) > 1e-5 * max(
                1.0, abs(float(q))):
            fail(f"{label}: reported peak {q} ({points} points), file has "
                 f"{data['q_over_s2'][k]} ({data.size} points)")
        if float(q) <= 0.0:
            fail(f"{label}: no deviatoric stress (peak q/sigma2 = {q})")
    check_png(a.out)
    check_png(a.micro)
    for layout in ("twin",):
        twin = os.path.splitext(a.out)[0] + f"-{layout}.png"
        run_tool([a.tool, "--csv", a.csv[0], "--out", twin, "--layout", layout])
        check_png(twin)


def cmd_png(a):
    for f in a.files:
        check_png(f)


def cmd_usage(a):
    p = subprocess.run([a.tool], capture_output=True, text=True)
    if p.returncode != 2:
        fail(f"{a.tool} without arguments exited with {p.returncode}, not 2")
    p = subprocess.run([a.tool, "--help"], capture_output=True, text=True)
    if p.returncode != 0 or "usage" not in p.stdout:
        fail(f"{a.tool} --help: exit {p.returncode}")
    missing = "/nonexistent/missing-file"
    args = {"dem-draw": ["--rev", missing + ".h5", "--out", missing + ".png"],
            "rev-plot-biaxial": ["--csv", missing + ".csv", "--out", missing + ".png"],
            "fem-plot-map": ["--results", missing + ".h5", "--out", missing + ".png"],
            "plot-newton": ["--log", missing + ".log", "--out", missing + ".png"],
            "plot-error-time": ["--csv", missing + ".csv", "--out", missing + ".png"]}
    name = os.path.basename(a.tool)
    p = subprocess.run([a.tool] + args[name], capture_output=True, text=True)
    if p.returncode != 1 or not p.stderr.startswith(name + ":"):
        fail(f"{name} on a missing file exited with {p.returncode} ({p.stderr.strip()!r})")
    print(f"ok {name}: exit codes 2 (usage), 0 (--help), 1 (missing input)")


def main():
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("draw")
    d.add_argument("--tool", required=True)
    d.add_argument("--rev", required=True)
    d.add_argument("--out", required=True)
    d.add_argument("--segments", required=True)
    b = sub.add_parser("biaxial")
    b.add_argument("--tool", required=True)
    b.add_argument("--csv", action="append", required=True)
    b.add_argument("--out", required=True)
    b.add_argument("--micro", required=True)
    g = sub.add_parser("png")
    g.add_argument("files", nargs="+")
    u = sub.add_parser("usage")
    u.add_argument("--tool", required=True)
    a = p.parse_args()
    {"draw": cmd_draw, "biaxial": cmd_biaxial, "png": cmd_png, "usage": cmd_usage}[a.cmd](a)
    print("PASS")


if __name__ == "__main__":
    main()
