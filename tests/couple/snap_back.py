"""A FEM x DEM snap-back followed by path following (docs/couple.md, "Path following").

    snap_back.py FEMDEM_BINARY SCENE OUT_DIR [--threads N] [--plot PNG] [--nx N]
                 [--q-fraction F] [--title TEXT]

Runs SCENE (a column of nx x 16 Q8 with its middle row weak, path_following.control weak_zone:
tests/couple/data/snap_back_column.yaml, the slender one, nx = 1, or snap_back_stocky.yaml,
nx = 2) and the same scene under displacement control, and checks:

* the path-controlled run reaches the end of the loading (tau = 1);
* it goes through a snap-back: after the peak of q/sigma2 the top's displacement goes back
  (tau decreases) by at least 10 % of its value at the peak while q falls below F times the
  peak (--q-fraction, 0.5 by default);
* the snap-back starts as a localization through the weak row: over the first backward
  increment the weak elements shorten, and so do at most --band-size elements in all (default:
  the weak ones alone), while every other element lengthens (unloads);
* the weak zone's shortening (the control) grows at every increment;
* displacement control cannot follow it (its tau only grows): the run stops with "no
  convergence" at its peak, no converged point below 0.9 of its peak q.

With --follows GAP the scene is expected to soften without a snap-back instead: the
path-controlled run ends below --q-fraction of its peak q, displacement control follows to the
end, and the two curves are within GAP of each other (q/sigma2, at displacement control's
increments). With the consistent condensed tangent (22 Dec 2026) the slender column does that
(docs/couple.md, "Path following").

With --plot, q/sigma2 against eps11 of both runs (docs/img/femdem-snap-back.png).
"""
import argparse
import csv
import pathlib
import subprocess

import h5py
import numpy as np

parser = argparse.ArgumentParser()
parser.add_argument("femdem")
parser.add_argument("scene", type=pathlib.Path)
parser.add_argument("out", type=pathlib.Path)
parser.add_argument("--threads", default="2")
parser.add_argument("--plot", type=pathlib.Path)
parser.add_argument("--nx", type=int, default=1)
parser.add_argument("--q-fraction", type=float, default=0.5)
# At most this many elements shorten over the first backward increment (default: the weak ones
# alone): the localization.
parser.add_argument("--band-size", type=int)
# What the scene must show: a snap-back (default), or, with --follows GAP, a softening that
# displacement control follows to the end, both controls within GAP (in q/sigma2) of each other.
parser.add_argument("--follows", type=float)
parser.add_argument("--title", default="slender column with a weak element: a snap-back")
args = parser.parse_args()
args.out.mkdir(parents=True, exist_ok=True)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(scene, out):
    result = subprocess.run([args.femdem, "run", "--scene", str(scene), "--out", str(out),
                             "--overwrite", "--threads", args.threads], capture_output=True,
                            text=True)
    (out.parent / (out.name + ".log")).write_text(result.stdout + result.stderr)
    history = list(csv.DictReader(open(out / "history.csv")))
    return result, history


path_run = args.out / "weak_zone"
result, history = run(args.scene, path_run)
check(result.returncode == 0, f"path-controlled run ends normally (exit {result.returncode})")
tau = np.array([float(r["time"]) for r in history])
eps11 = np.array([float(r["eps11"]) for r in history])
q = np.array([float(r["q_over_s2"]) for r in history])
check(abs(tau[-1] - 1.0) < 1e-12, f"reaches tau = 1 (last {tau[-1]:.6g})")

peak = int(np.argmax(q))
after = range(peak + 1, len(tau))
back = [k for k in after if tau[k] < tau[k - 1]]
if args.follows is None:
    check(len(back) > 0, f"tau goes back after the peak ({len(back)} increments backwards)")
    low = min(after, key=lambda k: tau[k]) if back else peak
    check(tau[low] < 0.9 * tau[peak],
          f"snap-back: tau {tau[peak]:.4f} at the peak (q/s2 {q[peak]:.3f}) back to {tau[low]:.4f}")
    check(q[low] < args.q_fraction * q[peak],
          f"q/s2 falls to {q[low]:.3f} < {args.q_fraction} x the peak on the way back")
else:
    check(q[-1] < args.q_fraction * q[peak],
          f"it softens: q/s2 {q[-1]:.3f} at the end < {args.q_fraction} x the peak {q[peak]:.3f}")

# The elements' axial shortening, -E_yy of the Green strain (rotation-free: the column also sways),
# mean over their Gauss points, per increment.
fields = h5py.File(path_run / "fields" / "results.h5", "r")
element = fields["gauss/element_id"][:]
# The imperfection's cells [i, 8], i < nx, of an nx x 16 mesh: element ids 8 nx + i + 1.
weak = {8 * args.nx + i + 1 for i in range(args.nx)}
if args.band_size is None:
    args.band_size = len(weak)
shortening = {}
for name in fields["increments"]:
    F = fields["increments"][name]["gauss"]["deformation_gradient"][:].reshape(len(element), 4)
    green_yy = 0.5 * (F[:, 1] ** 2 + F[:, 3] ** 2 - 1.0)
    shortening[int(name)] = {e: float(-np.mean(green_yy[element == e])) for e in set(element)}
increments = [int(r["increment"]) for r in history]
if back:
    k = back[0]
    before, now = shortening[increments[k - 1]], shortening[increments[k]]
    change = {e: now[e] - before[e] for e in now}
    band = sorted(e for e in change if change[e] > 0)
    where = ", ".join(f"{e} (row {(e - 1) // args.nx}, column {(e - 1) % args.nx})" for e in band)
    check(weak <= set(band) and len(band) <= args.band_size,
          f"first backward increment {increments[k]}: the elements that shorten, {where}, "
          f"include the weak row and number at most {args.band_size}; the other "
          f"{len(change) - len(band)} lengthen (unload)")
# The control itself: mean u_y of the weak element's lower side minus its upper side's.
nodes = fields["mesh/nodes"][:]
dy = 0.1 / 16
lower = np.abs(nodes[:, 1] - 8 * dy) < 1e-9
upper = np.abs(nodes[:, 1] - 9 * dy) < 1e-9
control = []
for i in increments[1:]:
    u = fields["increments"][f"{i:06d}"]["displacement"][:]
    control.append(float(u[lower, 1].mean() - u[upper, 1].mean()))
check(all(b > a for a, b in zip(control, control[1:])),
      f"the weak zone's shortening (the control) grows at every increment, to {control[-1]:.3e} m")

# The same scene under displacement control.
disp_scene = args.out / "displacement.yaml"
disp_scene.write_text(args.scene.read_text().replace("control: weak_zone", "control: none"))
disp, disp_history = run(disp_scene, args.out / "displacement")
log = disp.stdout + disp.stderr
disp_eps = [float(r["eps11"]) for r in disp_history]
disp_q = np.array([float(r["q_over_s2"]) for r in disp_history])
disp_peak = int(np.argmax(disp_q))
if args.follows is None:
    check(disp.returncode != 0 and "no convergence" in log,
          f"displacement control stops (exit {disp.returncode}) with 'no convergence'")
    check(disp_q[-1] >= 0.9 * disp_q[disp_peak],
          f"at its peak: the last converged point at eps11 = {disp_eps[-1]:.5f}, q/s2 "
          f"{disp_q[-1]:.3f} against the peak's {disp_q[disp_peak]:.3f}")
else:
    check(disp.returncode == 0 and abs(disp_eps[-1] - eps11[-1]) < 1e-12,
          f"displacement control follows to the end (exit {disp.returncode}, eps11 "
          f"{disp_eps[-1]:.5f})")
    gap = np.abs(disp_q - np.interp(disp_eps, eps11, q))
    check(gap.max() < args.follows,
          f"the two controls give the same curve: largest gap in q/s2 {gap.max():.4f} at eps11 = "
          f"{disp_eps[int(np.argmax(gap))]:.5f} < {args.follows}")

if args.plot:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(100 * eps11, q, "o-", ms=3, label="path following (weak_zone)")
    ax.plot(100 * np.array(disp_eps), disp_q, "s-", ms=3,
            label="displacement control" + (" (stops)" if args.follows is None else ""))
    ax.set_xlabel("axial strain eps11 (%)")
    ax.set_ylabel("q / sigma2")
    ax.set_title(args.title)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.plot, dpi=120)
    print(f"wrote {args.plot}")

print("all checks passed" if not failures else f"{len(failures)} check(s) failed")
raise SystemExit(1 if failures else 0)
