#!/usr/bin/python3
"""dem-draw: picture of a femdem REV state with its contact forces (the paper's Fig. 2).

Grains are thin circle outlines, with their periodic images wherever they cross the cell
boundary; the cell is the parallelogram spanned by the columns of h; each touching contact is a
line between the two centres along the minimum-image branch vector (a contact that crosses the
boundary is drawn from both ends, pieces clipped to the cell), of width proportional to the
normal force |f_n| (f_n = kn delta - f_c if cemented, damping left out):

  red    f_n > 0, cemented     (compressive with cohesion)
  green  f_n > 0, not cemented (cohesionless)
  blue   f_n < 0, cemented     (attractive)

Axis 1 is vertical in femdem: x1 (first row of x = h s) is drawn upwards, x2 to the right.
Lengths are in mean grain diameters a (the REV length unit).

Prints `red=.. green=.. blue=..` and a summary line to stdout; exit 0 on success, 1 on a
runtime failure, 2 on a usage error.
"""
import argparse
import os
import sys

import numpy as np

# Checked input and output files, the same for every plotting tool.
from femdem_plot_files import FileError, check_input, check_output, write_atomic, run_main
# --- End of the checked-files block. ---

TOUCHING, CEMENTED, SLIDING = 1, 2, 4
COLOURS = {"red": "#e0201b", "green": "#1e9a2e", "blue": "#1f4fd8"}


REV_EXPECTED = "a femdem REV state: an HDF5 file with a /rev group, from dem-pack or dem-run --out"
REV_FORMAT, REV_VERSION = "femdem-rev", 1
REV_DATASETS = ("radius", "sx", "sy", "h", "h_reference", "remap", "pair_first", "pair_second",
                "pair_flags", "scalars")


def read_rev(path):
    """The datasets of /rev that the drawing needs, checked (format, shapes, finiteness, grain
    indices): a bad file gives a FileError naming the file and the dataset."""
    check_input(path, REV_EXPECTED)
    import h5py

    try:
        f = h5py.File(path, "r")
    except OSError:
        raise FileError(f"{path}: not an HDF5 file (truncated or another format; expected "
                        f"{REV_EXPECTED})") from None
    try:
        with f:
            rev = read_rev_group(h5py, f)
    except FileError as e:
        raise FileError(f"{path}: {e}") from None
    except (OSError, KeyError, ValueError, TypeError, IndexError) as e:  # h5py's, numpy's
        raise FileError(f"{path}: cannot read: {e} (expected {REV_EXPECTED})") from None
    try:
        check_rev(rev)
    except FileError as e:
        raise FileError(f"{path}: {e}") from None
    return rev


def read_rev_group(h5py, f):
    if "rev" not in f or not isinstance(f["rev"], h5py.Group):
        raise FileError(f"no /rev group (expected {REV_EXPECTED})")
    g = f["rev"]
    fmt = g.attrs.get("format")
    fmt = fmt.decode() if isinstance(fmt, bytes) else fmt
    if fmt != REV_FORMAT:
        raise FileError(f"/rev: attribute 'format' is {fmt!r} (expected '{REV_FORMAT}', "
                        f"{REV_EXPECTED})")
    version = g.attrs.get("format_version")
    if version is None or np.ndim(version) != 0 or int(version) != REV_VERSION:
        raise FileError(f"/rev: format version {version} (expected {REV_VERSION})")
    rev = {}
    for k in REV_DATASETS:
        if k not in g or not isinstance(g[k], h5py.Dataset):
            raise FileError(f"no dataset /rev/{k} (expected {REV_EXPECTED})")
        rev[k] = np.asarray(g[k][()])
    return rev


def check_rev(rev):
    def numbers(k, size=None, kind="f"):
        v = rev[k]
        if v.ndim != 1 or v.dtype.kind not in kind or (size is not None and v.size != size):
            want = f"{size} " if size is not None else ""
            raise FileError(f"/rev/{k}: shape {v.shape} {v.dtype} (expected {want}numbers)")
        if v.dtype.kind == "f" and not np.isfinite(v).all():
            raise FileError(f"/rev/{k}: non-finite values (expected finite numbers)")
        return v

    n = numbers("radius").size
    if n == 0 or not (rev["radius"] > 0).all():
        raise FileError("/rev/radius: expected at least one grain, every radius > 0")
    numbers("sx", n)
    numbers("sy", n)
    for k in ("h", "h_reference"):
        numbers(k, 4)
        rev[k] = rev[k].astype(float).reshape(2, 2)
        if not abs(np.linalg.det(rev[k])) > 0:
            raise FileError(f"/rev/{k}: a singular cell matrix (expected det h != 0)")
    numbers("remap", 4, "iuf")
    rev["remap"] = rev["remap"].astype(float).reshape(2, 2)
    if not abs(np.linalg.det(rev["remap"])) > 0:
        raise FileError("/rev/remap: a singular matrix (expected an integer unimodular one)")
    m = numbers("pair_first", kind="iu").size
    numbers("pair_second", m, "iu")
    numbers("pair_flags", m, "iu")
    for k in ("pair_first", "pair_second"):
        if m and rev[k].max() >= n:
            raise FileError(f"/rev/{k}: grain index {rev[k].max()} (expected < {n} grains)")
    if numbers("scalars").size < 4:
        raise FileError("/rev/scalars: expected at least 4 values (kn, kt, mu, f_c, ...)")


def minimum_image(ds):
    """Same wrap as libdem: ties at +-0.5 go to zero."""
    return ds - (ds > 0.5) + (ds < -0.5)


def contact_forces(rev):
    """Touching contacts: indices, reduced branch vectors, f_n, cemented flags."""
    kn, fc = rev["scalars"][0], rev["scalars"][3]
    s = np.vstack([rev["sx"], rev["sy"]])
    i = rev["pair_first"].astype(np.int64)
    j = rev["pair_second"].astype(np.int64)
    flags = rev["pair_flags"].astype(np.uint8)
    touching = (flags & TOUCHING) != 0
    i, j, flags = i[touching], j[touching], flags[touching]
    ds = minimum_image(s[:, j] - s[:, i])
    branch = rev["h"] @ ds
    overlap = rev["radius"][i] + rev["radius"][j] - np.linalg.norm(branch, axis=0)
    cemented = (flags & CEMENTED) != 0
    fn = kn * overlap - np.where(cemented, fc, 0.0)
    return {"i": i, "j": j, "ds": ds, "overlap": overlap, "fn": fn, "cemented": cemented,
            "sliding": (flags & SLIDING) != 0}


def classify(fn, cemented):
    red = cemented & (fn >= 0.0)
    blue = cemented & (fn < 0.0)
    green = ~cemented
    return {"red": red, "green": green, "blue": blue}


def clip_segments_unit_square(p0, p1):
    """Liang-Barsky clip of segments p0->p1 (2 x M, reduced coordinates) to [0,1]^2.

    Returns (keep mask, clipped p0, clipped p1)."""
    d = p1 - p0
    t0 = np.zeros(p0.shape[1])
    t1 = np.ones(p0.shape[1])
    keep = np.ones(p0.shape[1], bool)
    for axis in range(2):
        for p, q in ((-d[axis], p0[axis]), (d[axis], 1.0 - p0[axis])):
            parallel = p == 0.0
            keep &= ~(parallel & (q < 0.0))
            with np.errstate(divide="ignore", invalid="ignore"):
                r = np.where(parallel, 0.0, q / np.where(parallel, 1.0, p))
            entering = (~parallel) & (p < 0.0)
            leaving = (~parallel) & (p > 0.0)
            t0 = np.where(entering, np.maximum(t0, r), t0)
            t1 = np.where(leaving, np.minimum(t1, r), t1)
    keep &= t1 - t0 > 1e-12
    return keep, p0 + t0 * d, p0 + t1 * d


def segment_pieces(s, contacts):
    """Pieces of every contact line inside the cell, over the periodic images.

    The line of contact k runs from s_i to s_i + ds; for each integer shift m in {-1,0,1}^2 the
    shifted line is clipped to the unit cell. Returns (contact index, a, b) in reduced coords."""
    a = s[:, contacts["i"]]
    b = a + contacts["ds"]
    idx, pa, pb = [], [], []
    for m1 in (-1, 0, 1):
        for m2 in (-1, 0, 1):
            shift = np.array([[m1], [m2]], float)
            keep, ca, cb = clip_segments_unit_square(a + shift, b + shift)
            idx.append(np.nonzero(keep)[0])
            pa.append(ca[:, keep])
            pb.append(cb[:, keep])
    idx = np.concatenate(idx)
    order = np.argsort(idx, kind="stable")
    return idx[order], np.hstack(pa)[:, order], np.hstack(pb)[:, order]


def grain_images(rev, draw_images=True):
    """Centres (2 x K, real coordinates), radii and grain index of every drawn circle: the grain
    itself and each periodic image whose disk reaches into the cell."""
    h = rev["h"]
    s = np.vstack([rev["sx"], rev["sy"]])
    r = rev["radius"]
    area = abs(np.linalg.det(h))
    # Perpendicular widths of the cell across the faces s1 = const and s2 = const.
    w1 = area / np.linalg.norm(h[:, 1])
    w2 = area / np.linalg.norm(h[:, 0])
    centres, radii, index = [h @ s], [r], [np.arange(r.size)]
    if draw_images:
        for m1 in (-1, 0, 1):
            for m2 in (-1, 0, 1):
                if m1 == 0 and m2 == 0:
                    continue
                t = s + np.array([[m1], [m2]], float)
                # Distance (in reduced units scaled by the widths) from the image to the cell:
                # an exact point-parallelogram distance is bounded below by this per-axis test,
                # and the clip path removes whatever of a near miss falls outside.
                g1 = np.maximum(0.0, np.maximum(-t[0], t[0] - 1.0)) * w1
                g2 = np.maximum(0.0, np.maximum(-t[1], t[1] - 1.0)) * w2
                near = (g1 < r) & (g2 < r)
                centres.append(h @ t[:, near])
                radii.append(r[near])
                index.append(np.nonzero(near)[0])
    return np.hstack(centres), np.concatenate(radii), np.concatenate(index)


def deformation(rev):
    F = rev["h"] @ np.linalg.inv(rev["remap"]) @ np.linalg.inv(rev["h_reference"])
    return 1.0 - F[0, 0], 1.0 - np.linalg.det(F)


def write_segments(path, h, idx, pa, pb, contacts, classes, fn, to_plot):
    with open(path, "w") as f:
        f.write("contact,grain_first,grain_second,colour,f_n,x2_start,x1_start,x2_end,x1_end\n")
        xa, xb = (to_plot(h @ pa), to_plot(h @ pb)) if idx.size else (np.zeros((2, 0)),) * 2
        for k in range(idx.size):
            c = idx[k]
            f.write(f"{c},{contacts['i'][c]},{contacts['j'][c]},"
                    f"{[n for n, m in classes.items() if m[c]][0]},{fn[c]:.9g},"
                    f"{xa[0, k]:.9g},{xa[1, k]:.9g},{xb[0, k]:.9g},{xb[1, k]:.9g}\n")


def draw(rev, out, title=None, max_width_fraction=0.30, min_width=0.25, dpi=160,
         draw_images=True, size=7.5, segments_out=None, source_name="", legend=True):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Polygon

    h = rev["h"]
    a = 1.0  # REV length unit: the mean grain diameter
    s = np.vstack([rev["sx"], rev["sy"]])
    contacts = contact_forces(rev)
    classes = classify(contacts["fn"], contacts["cemented"])
    counts = {c: int(m.sum()) for c, m in classes.items()}

    # Plot coordinates: horizontal = x2, vertical = x1.
    def to_plot(x):
        return np.vstack([x[1], x[0]]) / a

    corners = to_plot(h @ np.array([[0, 1, 1, 0], [0, 0, 1, 1]], float))
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    pad = 0.04 * (hi - lo).max()
    span = hi - lo + 2 * pad

    # Lay the figure out in inches: the axes box has the aspect of the data (equal scales).
    left, right, top, bottom = 0.85, 0.25, 0.45, (1.3 if legend else 0.6)
    ax_w = size - left - right
    ax_hgt = ax_w * span[1] / span[0]
    fig_h = ax_hgt + top + bottom
    fig = plt.figure(figsize=(size, fig_h))
    ax = fig.add_axes([left / size, bottom / fig_h, ax_w / size, ax_hgt / fig_h])
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal", adjustable="box")
    fig.canvas.draw()
    bbox = ax.get_window_extent()
    points_per_unit = bbox.width / fig.dpi * 72.0 / (ax.get_xlim()[1] - ax.get_xlim()[0])

    cell = Polygon(corners.T, closed=True, fill=False, edgecolor="black", linewidth=1.2,
                   zorder=4)
    ax.add_patch(cell)
    clip = Polygon(corners.T, closed=True, transform=ax.transData)

    centres, radii, _ = grain_images(rev, draw_images)
    pc = to_plot(centres)
    grains = EllipseCollection(2 * radii / a, 2 * radii / a, np.zeros_like(radii), units="xy",
                               offsets=pc.T, offset_transform=ax.transData,
                               facecolors="none", edgecolors="0.35", linewidths=0.45,
                               zorder=1)
    grains.set_clip_path(clip)
    ax.add_collection(grains)

    idx, pa, pb = segment_pieces(s, contacts)
    fn = contacts["fn"]
    fmax = float(np.abs(fn).max()) if fn.size else 1.0
    if fmax <= 0.0:
        fmax = 1.0
    width_per_force = max_width_fraction * points_per_unit / fmax
    colour_of = np.empty(fn.size, dtype=object)
    for c, m in classes.items():
        colour_of[m] = COLOURS[c]
    lines_drawn = 0
    if idx.size:
        xa, xb = to_plot(h @ pa), to_plot(h @ pb)
        segs = np.stack([xa.T, xb.T], axis=1)
        widths = np.maximum(min_width, np.abs(fn[idx]) * width_per_force)
        # Draw weak forces first so strong chains stay on top.
        order = np.argsort(np.abs(fn[idx]), kind="stable")
        lc = LineCollection(segs[order], linewidths=widths[order],
                            colors=list(colour_of[idx][order]), capstyle="round", zorder=3)
        lc.set_clip_path(clip)
        ax.add_collection(lc)
        lines_drawn = int(np.unique(idx).size)

    if segments_out:
        write_atomic(segments_out, lambda tmp: write_segments(tmp, h, idx, pa, pb, contacts,
                                                              classes, fn, to_plot))

    ax.set_xlabel(r"$x_2 / a$  (horizontal)")
    ax.set_ylabel(r"$x_1 / a$  (vertical: axis 1, the loading axis)")
    eps11, epsv = deformation(rev)
    if title is None:
        name = os.path.basename(source_name) if source_name else "REV"
        title = (f"{name}: {rev['radius'].size} grains, "
                 rf"$\varepsilon_{{11}}$ = {100 * eps11:.2f} %, "
                 rf"$\varepsilon_v$ = {100 * epsv:.2f} %")
    ax.set_title(title, fontsize=11)

    handles = [
        Line2D([], [], color=COLOURS["red"], lw=3,
               label=rf"$f_n>0$, cemented ({counts['red']})"),
        Line2D([], [], color=COLOURS["green"], lw=3,
               label=rf"$f_n>0$, cohesionless ({counts['green']})"),
        Line2D([], [], color=COLOURS["blue"], lw=3,
               label=rf"$f_n<0$, cemented, attractive ({counts['blue']})"),
        Line2D([], [], color="0.35", lw=0, marker="o", markerfacecolor="none",
               markersize=8, label="grain (and periodic image)"),
    ]
    if legend:
        fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=8.5, frameon=False,
                   bbox_to_anchor=(0.5, 0.0),
                   title=(rf"line width $\propto |f_n|$ (widest: $|f_n|$ = {fmax:.3g} "
                          r"$\sigma_2 a$); $a$ = mean grain diameter; $x_1$ drawn vertically"),
                   title_fontsize=8.5)
    write_atomic(out, lambda tmp: fig.savefig(tmp, dpi=dpi))
    plt.close(fig)
    return counts, int(fn.size), lines_drawn, int(idx.size), fmax


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="dem-draw",
        description="Draw a femdem REV state with its contact forces (the paper's Fig. 2). "
                    "Red: f_n > 0 cemented; green: f_n > 0 cohesionless; blue: f_n < 0 "
                    "(attractive, cemented). Line width proportional to |f_n|. x1 (axis 1, "
                    "the loading axis) is drawn vertically, lengths in mean grain diameters.")
    p.add_argument("--rev", required=True, help="REV state (HDF5, group /rev), e.g. from "
                   "dem-pack --out or dem-run --out")
    p.add_argument("--out", required=True, help="output picture (PNG; .pdf/.svg also work)")
    p.add_argument("--title", default=None, help="figure title [default: file name, N, strains]")
    p.add_argument("--max-width", type=float, default=0.30,
                   help="width of the line of the largest |f_n|, in mean grain diameters "
                        "[default: 0.30]")
    p.add_argument("--min-width", type=float, default=0.25,
                   help="thinnest line drawn, in points, so that every contact shows "
                        "[default: 0.25]")
    p.add_argument("--no-images", action="store_true",
                   help="do not draw the periodic images of the grains")
    p.add_argument("--size", type=float, default=7.5, help="figure width in inches [7.5]")
    p.add_argument("--dpi", type=int, default=160, help="resolution [160]")
    p.add_argument("--no-legend", action="store_true", help="leave the legend out")
    p.add_argument("--segments-out", default=None,
                   help="also write the drawn line pieces (CSV: contact, grains, colour, f_n, "
                        "end points in plot coordinates x2, x1)")
    args = p.parse_args(argv)
    if args.dpi <= 0 or not args.size > 0 or not args.max_width > 0 or not args.min_width >= 0:
        p.error("--dpi, --size and --max-width must be positive, --min-width >= 0")
    return run_main("dem-draw", lambda: draw_file(args))


def draw_file(args):
    # The REV is read and checked, and the outputs' folders checked, before anything is drawn.
    rev = read_rev(args.rev)
    check_output(args.out)
    if args.segments_out:
        check_output(args.segments_out, picture=False)
    counts, touching, lines, pieces, fmax = draw(
        rev, args.out, title=args.title, max_width_fraction=args.max_width,
        min_width=args.min_width, dpi=args.dpi, draw_images=not args.no_images,
        size=args.size, segments_out=args.segments_out, source_name=args.rev,
        legend=not args.no_legend)
    print(f"red={counts['red']} green={counts['green']} blue={counts['blue']}")
    print(f"grains={rev['radius'].size} touching={touching} lines={lines} pieces={pieces} "
          f"max_abs_fn={fmax:.6g}")
    return 0

if __name__ == "__main__":
    sys.exit(main())
