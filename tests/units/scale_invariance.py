#!/usr/bin/env python3
"""Scaling a scene's stress unit scales nothing but the units.

  scale_invariance.py femdem SCENE WORK SIGMA2...   (a femdem run scene)
  scale_invariance.py fem-run SCENE WORK FACTOR...  (a fem-run scene)

femdem: the scene is run at each sigma2 (one thread); q/sigma2, sigma1/sigma2, the volumetric
strain, the Newton iterations and the cuts of history.csv, and sigma_ij/sigma2 of gauss.csv,
must equal those of the first sigma2. fem-run: Young's moduli, pressures and tractions are
multiplied by each factor; the Newton iterations and the displacements must equal those of the
first factor, the reaction forces divided by the factor too. Equal means within REL relative to
the column's largest value (fem-run: the largest displacement, the largest force) (the CSVs print 9 to 12 significant digits). Exit 1 on a difference.
"""
import csv
import pathlib
import re
import shutil
import subprocess
import sys

REL = 1e-8


def run(cmd):
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {done.returncode}:\n{done.stdout}{done.stderr}")


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def compare(label, base, other, columns, scale=lambda c: 1.0, common=False):
    """Largest difference of each column relative to its largest value (common: to the largest
    value of all the columns, for round-off-sized columns such as the displacement of a fixed
    edge); fails above REL."""
    if len(base) != len(other):
        sys.exit(f"FAIL {label}: {len(other)} rows, expected {len(base)}")
    worst = 0.0
    overall = max(abs(float(r[c])) for r in base for c in columns)
    for c in columns:
        a = [float(r[c]) for r in base]
        b = [float(r[c]) / scale(c) for r in other]
        size = (overall if common else max(abs(x) for x in a)) or 1.0
        diff = max(abs(x - y) for x, y in zip(a, b)) / size
        worst = max(worst, diff)
        if diff > REL:
            sys.exit(f"FAIL {label}: column {c} differs by {diff:.3g} (relative), above {REL}")
    return worst


def exact(label, base, other, columns):
    for c in columns:
        if [r[c] for r in base] != [r[c] for r in other]:
            sys.exit(f"FAIL {label}: column {c}: {[r[c] for r in other]}, "
                     f"expected {[r[c] for r in base]}")


def femdem(exe, scene, work, values):
    text = pathlib.Path(scene).read_text()
    text = re.sub(r"(?m)^threads:.*$", "threads: 1", text)
    runs = {}
    for v in values:
        s = work / f"sigma2_{v}.yaml"
        s.write_text(re.sub(r"(?m)^sigma2:.*$", f"sigma2: {v}", text))
        out = work / f"sigma2_{v}"
        shutil.rmtree(out, ignore_errors=True)  # a fresh run, not a resumed or refused one
        run([exe, "run", "--scene", str(s), "--out", str(out)])
        runs[v] = (rows(out / "history.csv"), rows(out / "gauss.csv"))
    base = runs[values[0]]
    for v in values[1:]:
        label = f"sigma2 {v} vs {values[0]}"
        exact(label, base[0], runs[v][0], ["newton_iterations", "cuts"])
        h = compare(label, base[0], runs[v][0], ["q_over_s2", "sigma1_over_s2", "epsv"])
        g = compare(label, base[1], runs[v][1], ["sigma11", "sigma22", "sigma12"],
                    scale=lambda c: float(v) / float(values[0]))
        print(f"sigma2 {v}: iterations equal; history differs by {h:.3g}, gauss by {g:.3g}")


def fem_run(exe, scene, work, factors):
    text = pathlib.Path(scene).read_text()
    runs = {}
    for k in factors:
        def scaled(m):
            return f"{m.group(1)}{float(m.group(2)) * float(k)!r}"
        # young: E, value: p, start: p0, tx/ty/start_tx/start_ty: t (the stress-carrying keys).
        s = re.sub(r"\b(young: |value: |start: |tx: |ty: |start_tx: |start_ty: )"
                   r"([-+0-9.eE]+)", scaled, text)
        # The mesh file stays where the scene is.
        folder = pathlib.Path(scene).resolve().parent
        s = re.sub(r"(?m)(\bfile: )(\S+?)([,}\s])",
                   lambda m: f"{m.group(1)}{folder / m.group(2)}{m.group(3)}", s)
        path = work / f"factor_{k}.yaml"
        path.write_text(s)
        out = work / f"factor_{k}"
        shutil.rmtree(out, ignore_errors=True)
        run([exe, "--scene", str(path), "--out", str(out), "--quiet"])
        runs[k] = rows(out / "history.csv")
    base = runs[factors[0]]
    forces = [c for c in base[0] if c.endswith(("_fx", "_fy"))]
    disps = [c for c in base[0] if c.endswith(("_ux", "_uy"))]
    for k in factors[1:]:
        label = f"factor {k} vs {factors[0]}"
        exact(label, base, runs[k], ["newton_iterations"])
        u = compare(label, base, runs[k], disps, common=True)
        f = compare(label, base, runs[k], forces, scale=lambda c: float(k) / float(factors[0]),
                    common=True)
        print(f"factor {k}: iterations equal; displacements differ by {u:.3g}, forces by {f:.3g}")


if __name__ == "__main__":
    if len(sys.argv) < 6 or sys.argv[1] not in ("femdem", "fem-run"):
        sys.exit(__doc__)
    kind, exe, scene, work = sys.argv[1], sys.argv[2], sys.argv[3], pathlib.Path(sys.argv[4])
    work.mkdir(parents=True, exist_ok=True)
    if kind == "femdem":
        femdem(exe, scene, work, sys.argv[5:])
    else:
        fem_run(exe, scene, work, sys.argv[5:])
    print("PASS")
